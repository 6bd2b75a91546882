"""Base placement against independent answers: a base the tasks were made from, brute-force IK over a grid
with no map, a fresh MuJoCo model of the cell built without mjws's attachment code, and a task no base reaches.

Tolerances: IK 1 mm / 1° (``solve_ik``'s defaults, the same as ``mjws reach``); contacts count above 0.1 mm of
overlap (:data:`mjws.placement.cell.TOUCH_M`); the map's inverse equals ``reached(B⁻¹·T)`` exactly except
within rounding of a cell boundary (no such pair occurs in these cases).
"""

from __future__ import annotations

import math
import warnings

import mujoco
import numpy as np
import pytest

import mjws
from mjws.dexterity.inverse import base_transforms
from mjws.jit.streams import random_configurations
from mjws.placement.cell import TOUCH_M, Cell, load_cell
from mjws.placement.search import place_base
from mjws.placement.verify import verify_bases

WALL_CELL = """<mujoco model="walled">
  <worldbody>
    <geom name="floor" type="plane" size="4 4 0.05"/>
    <geom name="wall" type="box" pos="{x} 0 0.8" size="0.03 2 0.8"/>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def ur5e_map() -> mjws.DexterityMap:
    return mjws.dexterity_map("ur5e", samples=1 << 23, seed=0)


@pytest.fixture(scope="module")
def wam_map() -> mjws.DexterityMap:
    return mjws.dexterity_map("wam7", samples=1 << 24, seed=0)


def _tasks_from(robot: mjws.Robot, base: np.ndarray, n: int, seed: int, cell: Cell | None = None) -> np.ndarray:
    """World poses of ``n`` random contact-free configurations with the mount at ``base`` (a full-coverage base)."""
    model = (cell or load_cell(None)).model(robot)
    q = random_configurations(robot, 8 * n, np.random.default_rng(seed))
    free = np.array([c is None for c in model.contacts(base, q)])
    T = base_transforms(base[None])[0] @ robot.fk(q[free])
    T = T[T[:, 2, 3] > 0.1]
    assert len(T) >= n
    return T[:n]


def _fresh_contacts(cell_xml: str, robot: mjws.Robot, base: np.ndarray, q: np.ndarray) -> list[tuple[str, str]]:
    """Contacts of the arm at ``base`` and ``q`` in a model built here: the arm's MJCF included under a static
    body posed at the base (no mocap, no mjws cell code), MuJoCo's collision detection."""
    spec = mujoco.MjSpec.from_string(cell_xml)
    arm = mujoco.MjSpec.from_string(mjws.build_mjcf(robot))
    for key in list(arm.keys):
        arm.delete(key)
    arm.nkey = spec.nkey
    yaw = base[3]
    frame = spec.worldbody.add_frame(pos=base[:3], quat=[math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # MuJoCo's note that the cell keeps its own options
        frame.attach_body(arm.worldbody.bodies[0], "a/", "")
        m = spec.compile()
    d = mujoco.MjData(m)
    adr = [m.jnt_qposadr[m.joint(f"a/joint{k + 1}").id] for k in range(robot.dof)]
    d.qpos[adr] = q
    mujoco.mj_forward(m, d)
    out = []
    for c in d.contact[: d.ncon]:
        if c.dist > -TOUCH_M or c.pos[2] <= base[2] + TOUCH_M:  # touching, or the support under the mount
            continue
        out.append((m.body(m.geom_bodyid[c.geom1]).name, m.body(m.geom_bodyid[c.geom2]).name))
    return out


def test_the_inverse_equals_reached_of_the_base_relative_poses(ur5e_map, wam_map) -> None:
    """All three map kinds (rings, sectors, plain voxels): inverse(T, B) == reached(B⁻¹·T), pair by pair."""
    from helpers import box

    boxbot = box((0.0, 0.5), (0.1, 0.4), (-0.2, 0.2))
    boxmap = mjws.dexterity_map(boxbot, samples=1 << 20, seed=0)
    rng = np.random.default_rng(3)
    for m, robot in ((ur5e_map, mjws.load_robot("ur5e")), (wam_map, mjws.load_robot("wam7")), (boxmap, boxbot)):
        bases = np.column_stack([rng.uniform(-0.4, 0.4, (120, 2)), rng.uniform(-0.1, 0.1, 120),
                                 rng.uniform(-np.pi, np.pi, 120)])  # fmt: skip
        if m is boxmap:  # the gantry's tool never turns: the yaw of a base must match the tasks' own
            bases[:, 3] = rng.choice([0.0, 0.3], 120)
        T = base_transforms(bases[:1])[0] @ robot.fk(random_configurations(robot, 40, rng))
        inv = m.inverse(T, bases)
        local = np.matmul(np.linalg.inv(base_transforms(bases))[:, None], T[None]).reshape(-1, 4, 4)
        ref = m.reached(local).reshape(len(bases), len(T))
        assert inv.shape == (120, 40)
        assert np.array_equal(inv, ref), f"{m.robot} ({m.symmetry}): {(inv != ref).sum()} pairs differ"
        assert 0.0 < inv.mean() < 1.0  # neither vacuous nor trivially all held
        assert np.array_equal(m.inverse(T, bases[0]), ref[:1])  # one base: one row


@pytest.mark.slow
@pytest.mark.parametrize(("name", "base"), [("ur5e", (0.35, -0.2, 0.0, 0.6)), ("wam7", (-0.3, 0.25, 0.0, 1.9))])
def test_tasks_made_from_a_known_base_are_reached(name, base, ur5e_map, wam_map) -> None:
    """(a) Tasks from random contact-free configurations at a known base: a base reaching >= 98 % is found."""
    robot = mjws.load_robot(name)
    base = np.asarray(base)
    T = _tasks_from(robot, base, 40, seed=1)
    region = (base[0] - 0.4, base[0] + 0.4, base[1] - 0.4, base[1] + 0.4)
    p = place_base(robot, T, dmap=ur5e_map if name == "ur5e" else wam_map, region=region, yaw_steps=24, top=5)
    assert p.best["coverage"] >= 0.98
    assert p.best["reached"] == int(p.reached.sum()) >= 0.98 * len(T)
    for t in p.per_task:
        if t["reached"]:
            assert t["pos_err_m"] <= 1e-3 and t["rot_err_rad"] <= math.radians(1.0) and t["collision_free"]
    # The verified configurations put the tool on the tasks (FK, independently of the IK's own errors).
    world = base_transforms(p.base[None])[0] @ robot.fk(p.q[p.reached])
    assert np.abs(world[:, :3, 3] - T[p.reached][:, :3, 3]).max() <= 1e-3


@pytest.mark.slow
def test_the_search_finds_what_brute_force_ik_finds(ur5e_map) -> None:
    """(b) No map: IK with contacts at every base of a coarse grid; the search's verified best is as good
    (within one task) as the best of the grid."""
    robot = mjws.load_robot("ur5e")
    base = np.array([0.2, 0.1, 0.0, 0.0])
    T = _tasks_from(robot, base, 12, seed=5)
    T[:3, :3, 3] += [0.45, 0.0, 0.0]  # three tasks moved: no base reaches them all with the rest
    cell = load_cell(None)
    xs = np.linspace(-0.4, 0.8, 7)
    grid = np.array([[x, y, 0.0, 0.0] for x in xs for y in np.linspace(-0.5, 0.7, 7)])
    brute = verify_bases(robot, cell.model(robot), T, grid).reached.sum(axis=1)
    p = place_base(robot, T, dmap=ur5e_map, region=(-0.4, 0.8, -0.5, 0.7), top=10)
    assert p.best["reached"] >= brute.max() - 1
    assert brute.max() < len(T)  # the moved tasks make it a real search


@pytest.mark.slow
def test_a_wall_moves_the_placement_and_every_configuration_is_contact_free(tmp_path, ur5e_map) -> None:
    """(c) A wall through the natural placement: the base moves off it, and each reported configuration has
    no contact in a fresh MuJoCo model of the cell built in this test."""
    robot = mjws.load_robot("ur5e")
    base = np.array([0.0, 0.0, 0.0, 0.0])
    T = _tasks_from(robot, base, 25, seed=2)
    T = T[T[:, 0, 3] > 0.15][:12]  # tasks on the +x side of the natural base
    free = place_base(robot, T, dmap=ur5e_map, region=(-0.6, 0.6, -0.6, 0.6), top=4)
    xml = WALL_CELL.format(x=free.base[0])
    path = tmp_path / "cell.xml"
    path.write_text(xml)
    walled = place_base(robot, T, path, dmap=ur5e_map, region=(-0.6, 0.6, -0.6, 0.6), top=4)
    assert abs(walled.base[0] - free.base[0]) > 0.03 + 0.05  # off the wall (half its thickness plus the column)
    assert walled.best["reached"] >= 1
    for t, q in zip(walled.per_task, walled.q, strict=True):
        if t["reached"]:
            assert _fresh_contacts(xml, robot, walled.base, q) == [], t
    # Negative control: the fresh model does see the wall where the arm stands in it.
    assert _fresh_contacts(xml, robot, np.array([free.base[0], 0.0, 0.0, 0.0]), robot.home)


def test_a_task_beyond_the_reach_is_unreached_everywhere(tmp_path, ur5e_map, capsys) -> None:
    """(d) A task 3 m up: unreached at every verified candidate; the CLI exits 1 and says so."""
    from mjws.cli import main

    robot = mjws.load_robot("ur5e")
    T = _tasks_from(robot, np.zeros(4), 4, seed=4)
    T[0, :3, 3] = [0.0, 0.0, 3.0]
    p = place_base(robot, T, dmap=ur5e_map, region=(-0.5, 0.5, -0.5, 0.5), top=4)
    assert not p.per_task[0]["reached"] and not p.all_reached
    assert all(c["reached"] <= len(T) - 1 for c in p.candidates)
    rows = np.column_stack([T[:, :3, 3], np.tile([1.0, 0, 0, 0], (len(T), 1))])
    rows[1:, 3:] = [mjws.kinematics.transforms.matrix_to_quat(R) for R in T[1:, :3, :3]]
    np.save(tmp_path / "tasks.npy", rows)
    ur5e_map.save(tmp_path / "map.npz")
    out = tmp_path / "result.json"
    code = main(["place", "ur5e", str(tmp_path / "tasks.npy"), "--map", str(tmp_path / "map.npz"), "--region",
                 "-0.5", "0.5", "-0.5", "0.5", "--top", "3", "-o", str(out), "--json"])  # fmt: skip
    assert code == 1
    import json

    j = json.loads(capsys.readouterr().out)
    assert j == json.loads(out.read_text())
    assert set(j) == {"robot", "tasks", "scene", "best", "candidates", "per_task", "map", "candidates_scored",
                      "seconds"}  # fmt: skip
    assert set(j["best"]) >= {"x", "y", "z", "yaw_rad", "coverage", "coverage_at_margin", "reached", "rank_by"}
    assert set(j["per_task"][0]) == {"task", "name", "reached", "q", "pos_err_m", "rot_err_rad", "collision_free",
                                     "contact", "manipulability"}  # fmt: skip
    assert j["per_task"][0]["reached"] is False and j["per_task"][0]["collision_free"] is None


def test_weights_and_names_from_the_task_file(tmp_path) -> None:
    text = "name,x,y,z,qw,qx,qy,qz,weight\nA,0.3,0,0.3,1,0,0,0,3\nB,0.3,0.1,0.3,0,1,0,0,1\n"
    (tmp_path / "t.csv").write_text(text)
    t = mjws.load_tasks(tmp_path / "t.csv")
    assert t.names == ("A", "B") and t.weights.tolist() == [3.0, 1.0]
    assert np.allclose(t.poses[1, :3, :3], np.diag([1.0, -1.0, -1.0]))
    (tmp_path / "u.csv").write_text("x,y,z,qw,qx,qy,qz\n0.3,0,0.3,1,0,0,0\n")
    u = mjws.load_tasks(tmp_path / "u.csv")
    assert u.names == ("task 1",) and u.weights.tolist() == [1.0]


@pytest.mark.parametrize(
    ("files", "extra", "needle"),
    [
        ({"t.csv": "x,y,z,qw,qx,qy,qz\n0.3,0,nan,1,0,0,0\n"}, [], "row 1, column z: not a finite number"),
        ({"t.csv": "x,y,z,qw,qx,qy,qz\n0.3,0,0.3,1,1,0,0\n"}, [], "row 1: quaternion (qw, qx, qy, qz) has norm"),
        ({"t.csv": ""}, [], "no task poses"),
        ({"t.csv": "x,y,z,qw,qx,qy,qz\n"}, [], "no task poses"),
        ({"t.csv": "x,y,z,qw,qx,qy,qz,weight\n0.3,0,0.3,1,0,0,0,-1\n"}, [], "column weight: must be >= 0"),
        ({"t.csv": "x,y,z,qw,qx,qy,qz,colour\n0.3,0,0.3,1,0,0,0,red\n"}, [], "the header must hold"),
        (
            {"t.csv": "x,y,z,qw,qx,qy,qz\n0.3,0,0.3,1,0,0,0\n", "cell.xml": "<mujoco><worldbody><geom"},
            ["--scene", "cell.xml"],
            "cell.xml: MuJoCo cannot read the cell",
        ),
        ({"t.csv": "x,y,z,qw,qx,qy,qz\n0.3,0,0.3,1,0,0,0\n"}, ["--scene", "missing.xml"], "missing.xml: no such file"),
        ({"t.csv": "x,y,z,qw,qx,qy,qz\n0.3,0,0.3,1,0,0,0\n"}, ["--region", "0", "0", "-1", "1"], "an area"),
        ({"t.csv": "x,y,z,qw,qx,qy,qz\n0.3,0,0.3,1,0,0,0\n"}, ["--yaw-steps", "0"], "--yaw-steps"),
        ({"t.csv": "x,y,z,qw,qx,qy,qz\n0.3,0,0.3,1,0,0,0\n"}, ["--margin-m", "-0.1"], "must be a length >= 0"),
        ({"t.csv": "x,y,z,qw,qx,qy,qz\n0.3,0,0.3,1,0,0,0\n"}, ["-o", "result.txt"], "give a path ending in .json"),
        (
            {
                "t.csv": "x,y,z,qw,qx,qy,qz\n0.3,0,0.3,1,0,0,0\n",
                "cell.xml": "<mujoco><worldbody><body><joint/><geom size='0.1'/></body></worldbody></mujoco>",
            },
            ["--scene", "cell.xml"],
            "the cell must be static",
        ),
    ],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, monkeypatch, capsys, files, extra, needle) -> None:
    from mjws.cli import main

    monkeypatch.chdir(tmp_path)
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(["place", "ur5e", "t.csv", "-o", "out.json", *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and needle in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_a_map_of_another_arm_is_refused(tmp_path, ur5e_map, capsys) -> None:
    """The map of a spec named ur5e whose shoulder is 10 cm higher: refused though the name matches."""
    from mjws.cli import main

    spec = (mjws.spec.catalog.bundled_spec("ur5e")).read_text()
    spec = spec.replace("d = 0.1625", "d = 0.2625", 1)
    assert "0.2625" in spec
    (tmp_path / "ur5e.toml").write_text(spec)
    ur5e_map.save(tmp_path / "map.npz")
    (tmp_path / "t.csv").write_text("x,y,z,qw,qx,qy,qz\n0.3,0,0.3,1,0,0,0\n")
    assert (
        main(["place", str(tmp_path / "ur5e.toml"), str(tmp_path / "t.csv"), "--map", str(tmp_path / "map.npz")]) == 2
    )
    err = capsys.readouterr().err
    assert "a map of another 'ur5e'" in err and "0.2625" in err and err.count("\n") == 1
    assert main(["place", "wam7", str(tmp_path / "t.csv"), "--map", str(tmp_path / "map.npz")]) == 2
    err = capsys.readouterr().err
    assert "map.npz" in err and err.count("\n") == 1


def test_a_cell_that_overlaps_the_base_everywhere_is_one_line(tmp_path, ur5e_map) -> None:
    path = tmp_path / "cell.xml"
    path.write_text(
        "<mujoco><worldbody><geom name='block' type='box' pos='0 0 0.5' size='5 5 0.5'/></worldbody></mujoco>"
    )
    with pytest.raises(mjws.ArgumentError, match="overlap the arm's base at every candidate"):
        place_base("ur5e", np.eye(4)[None] + np.diag([0, 0, 0, 0]), path, dmap=ur5e_map, region=(-1, 1, -1, 1))


@pytest.mark.slow
def test_reach_at_a_base_in_a_cell(tmp_path, capsys) -> None:
    """``mjws reach --scene --base``: world-frame poses checked at the given base; a wall in the way is named."""
    from mjws.cli import main

    robot = mjws.load_robot("ur5e")
    base = np.array([0.5, 0.2, 0.0, 1.0])
    T = _tasks_from(robot, base, 6, seed=9)
    rows = np.column_stack([T[:, :3, 3], [mjws.kinematics.transforms.matrix_to_quat(R) for R in T[:, :3, :3]]])
    np.save(tmp_path / "p.npy", rows)
    args = ["reach", "ur5e", str(tmp_path / "p.npy"), "--base", *map(str, base), "--json"]
    assert main(args) == 0
    import json

    poses = json.loads(capsys.readouterr().out)["poses"]
    assert all(p["reachable"] and p["collision_free"] for p in poses)
    (tmp_path / "cell.xml").write_text(WALL_CELL.format(x=base[0]))  # a wall through the mount
    assert main([*args[:-1], "--scene", str(tmp_path / "cell.xml")]) == 1
    out = capsys.readouterr().out
    assert "wall" in out


def test_the_margin_is_the_worst_over_the_displaced_bases(ur5e_map) -> None:
    """``margin_m``: rounded up to grid steps, each candidate's margin score is at most its score, the best's
    verified coverage at the margin is at most its coverage — and equals the worst of the eight displaced
    bases verified here directly."""
    robot = mjws.load_robot("ur5e")
    base = np.array([0.1, 0.0, 0.0, 0.0])
    T = _tasks_from(robot, base, 8, seed=6)
    p = place_base(robot, T, dmap=ur5e_map, region=(-0.3, 0.5, -0.4, 0.4), margin_m=0.06, top=3)
    step = ur5e_map.voxel_m / 2
    assert p.best["margin_m"] == pytest.approx(3 * step) and p.best["margin_m"] >= 0.06
    assert all(c["map_score_at_margin"] <= c["map_score"] + 1e-12 for c in p.candidates)
    assert p.best["coverage_at_margin"] <= p.best["coverage"]
    M = p.best["margin_m"]
    shifted = np.array([p.base + np.array([dx, dy, 0.0, 0.0]) for dx in (-M, 0, M) for dy in (-M, 0, M) if dx or dy])
    direct = verify_bases(robot, load_cell(None).model(robot), T, shifted).reached.mean(axis=1)
    assert p.best["coverage_at_margin"] == pytest.approx(min(direct.min(), p.best["coverage"]))
