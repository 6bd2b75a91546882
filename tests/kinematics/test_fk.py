"""Forward kinematics: invariants, batch vs single, compiled vs reference, hand-derived poses.

Tolerances: 1e-12 m between the compiled and reference chains (both are exact
formulas in float64; 1e-12 leaves ~1e3 ulp for different operation orders and the
polynomial sin/cos), 1e-15 for pure identities.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import mjws
from helpers import random_q, random_robot, textbook_standard
from mjws.kinematics.robot import Joint, Robot


def textbook_modified(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """A_i of modified DH (Craig 3.6), written out entry by entry."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st, 0.0, a],
            [st * ca, ct * ca, -sa, -sa * d],
            [st * sa, ct * sa, ca, ca * d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def row_matrix(robot: Robot, i: int, qi: float) -> np.ndarray:
    j = robot.joints[i]
    theta = qi + j.offset if j.type == "revolute" else j.theta
    d = j.d if j.type == "revolute" else qi + j.offset
    form = textbook_standard if robot.convention == "standard" else textbook_modified
    return form(j.a, j.alpha, d, theta)


def test_identity_table_gives_identity() -> None:
    zero = Joint("revolute", 0.0, 0.0, 0.0, 0.0, 0.0, (-1.0, 1.0), 0.0)
    robot = Robot(name="identity", convention="standard", joints=(zero,) * 4)
    np.testing.assert_array_equal(robot.fk(np.zeros(4)), np.eye(4))
    np.testing.assert_array_equal(robot.fk_reference(np.zeros(4)), np.eye(4))
    q = np.array([0.1, -0.2, 0.3, 0.25])
    np.testing.assert_allclose(robot.fk(q)[:3, :3], mjws.kinematics.transforms.rot_z(q.sum())[:3, :3], atol=1e-15)


@pytest.mark.parametrize("seed", range(6))
def test_composing_rows_one_at_a_time_equals_chain(seed: int) -> None:
    robot = random_robot(seed)
    q = random_q(robot, 5, seed)
    qf = robot.full_q(q)
    for n in range(len(q)):
        T = robot.base.copy()
        np.testing.assert_allclose(robot.fk(q[n], frame=0), T, atol=1e-15)
        for i in range(robot.n_joints):
            T = T @ row_matrix(robot, i, qf[n, i])
            np.testing.assert_allclose(robot.fk_reference(q[n], frame=i + 1), T, atol=1e-12)
            np.testing.assert_allclose(robot.fk(q[n], frame=i + 1), T, atol=1e-12)
        np.testing.assert_allclose(robot.fk(q[n]), T @ robot.tool, atol=1e-12)


@pytest.mark.parametrize("n", [1, 2, 255, 256, 257, 3000])
def test_batch_equals_single(n: int) -> None:
    robot = mjws.load_robot("wam7")
    q = random_q(robot, n, n)
    batch = robot.fk(q)
    assert batch.shape == (n, 4, 4)
    single = np.stack([robot.fk(qi) for qi in q])
    np.testing.assert_array_equal(batch, single)
    np.testing.assert_array_equal(batch[:, 3], np.broadcast_to([0.0, 0.0, 0.0, 1.0], (n, 4)))


@pytest.mark.parametrize("seed", range(10))
def test_compiled_equals_reference_on_random_tables(seed: int) -> None:
    # Tables 0-5 are test_composing_rows_one_at_a_time_equals_chain's too: their kernels (one per frame) are
    # compiled once for both tests; each test still checks all its tables, at every frame.
    robot = random_robot(seed)
    q = random_q(robot, 2000, seed)
    for frame in [None, *range(robot.n_joints + 1)]:
        np.testing.assert_allclose(robot.fk(q, frame=frame), robot.fk_reference(q, frame=frame), rtol=0, atol=1e-12)


def test_compiled_equals_reference_far_from_zero() -> None:
    """The polynomial sin/cos reduces large angles correctly (|q| up to 2π + offsets)."""
    robot = mjws.load_robot("ur5e")
    q = random_q(robot, 20000, 7)
    q[:10] = np.pi / 2 * np.arange(10)[:, None] - 2 * np.pi  # exact quadrant boundaries
    np.testing.assert_allclose(robot.fk(q), robot.fk_reference(q), rtol=0, atol=1e-12)


@pytest.mark.parametrize("seed", range(8))
def test_standard_table_equals_its_modified_form(seed: int) -> None:
    """Hand derivation: Tx(a)·Rx(α) = Rx(α)·Tx(a), so standard row i's (a, α) is modified row i+1's
    (a_i, α_i), with modified row 1 taking (0, 0) and the last (a_n, α_n) moving into the tool."""
    std = random_robot(200 + seed, convention="standard")
    joints = list(std.joints)
    shifted = []
    for i, j in enumerate(joints):
        prev = joints[i - 1] if i else None
        shifted.append(
            Joint(
                j.type, prev.a if prev else 0.0, prev.alpha if prev else 0.0, j.d, j.theta, j.offset, j.limits, j.home
            )
        )
    last = joints[-1]
    tool = mjws.kinematics.transforms.trans(x=last.a) @ mjws.kinematics.transforms.rot_x(last.alpha) @ std.tool
    mod = Robot(name="mod", convention="modified", joints=tuple(shifted), base=std.base, tool=tool, locked=std.locked)
    q = random_q(std, 500, seed)
    np.testing.assert_allclose(mod.fk(q), std.fk(q), atol=1e-12)


def test_planar_2r_closed_form_both_conventions(write_spec) -> None:
    header = 'name = "planar"\nlength_unit = "m"\nangle_unit = "rad"\n'
    std = mjws.load_robot(
        write_spec(
            header
            + 'convention = "standard"\n'
            + "".join(
                f'[[joint]]\ntype = "revolute"\na = {a}\nd = 0\nalpha = 0\nlimits = [-3, 3]\n' for a in (0.7, 0.4)
            ),
            "std.toml",
        )
    )
    mod = mjws.load_robot(
        write_spec(
            header
            + 'convention = "modified"\n[tool]\nxyz = [0.4, 0, 0]\n'
            + "".join(f'[[joint]]\ntype = "revolute"\na = {a}\nd = 0\nalpha = 0\nlimits = [-3, 3]\n' for a in (0, 0.7)),
            "mod.toml",
        )
    )
    q1, q2 = 0.3, -1.1
    expected = [0.7 * math.cos(q1) + 0.4 * math.cos(q1 + q2), 0.7 * math.sin(q1) + 0.4 * math.sin(q1 + q2), 0.0]
    for robot in (std, mod):
        T = robot.fk(np.array([q1, q2]))
        np.testing.assert_allclose(T[:3, 3], expected, atol=1e-15)
        np.testing.assert_allclose(T[:3, :3], mjws.kinematics.transforms.rot_z(q1 + q2)[:3, :3], atol=1e-15)


def test_prismatic_joint_moves_along_z(write_spec) -> None:
    robot = mjws.load_robot(
        write_spec(
            'name = "p"\nconvention = "standard"\nlength_unit = "mm"\nangle_unit = "deg"\n'
            '[[joint]]\ntype = "prismatic"\na = 100\ntheta = 90\nalpha = 0\noffset = 50\nlimits = [0, 300]\n'
        )
    )
    T = robot.fk(np.array([0.2]))  # d = 0.2 + 0.05 m, then Rz(90°)·Tx(0.1)
    np.testing.assert_allclose(T[:3, 3], [0.0, 0.1, 0.25], atol=1e-15)


# Hand-derived poses of the bundled robots (derivations in the comments).


def test_wam7_zero_pose() -> None:
    # q = 0: A1·A2 = Rx(-π/2)·Rx(π/2) = I; A3·A4 = Tz(.55)·Tx(.045)·Rx(-π/2)·Tx(-.045)·Rx(π/2) = Tz(.55);
    # A5·A6·A7 = Tz(.3)·Rx(-π/2)·Rx(π/2)·Tz(.06) = Tz(.36); plus the 0.346 m base.
    T = mjws.load_robot("wam7").fk(np.zeros(7))
    np.testing.assert_allclose(T[:3, 3], [0.0, 0.0, 0.346 + 0.91], atol=1e-15)
    np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-15)


def test_wam7_elbow_at_right_angle() -> None:
    # q4 = π/2: frame 3 at (.045, 0, .55) with z3 = +y, x3 = +x; Rz(π/2) turns x toward y3 = -z, so
    # Tx(-.045) rises 0.045 and z4 = +x: flange = (.045 + .36, 0, .595) + base.
    q = np.array([0, 0, 0, math.pi / 2, 0, 0, 0])
    T = mjws.load_robot("wam7").fk(q)
    np.testing.assert_allclose(T[:3, 3], [0.405, 0.0, 0.346 + 0.595], atol=1e-15)
    np.testing.assert_allclose(T[:3, 2], [1.0, 0.0, 0.0], atol=1e-15)


def test_wam6_is_wam7_with_q1_zero() -> None:
    wam6, wam7 = mjws.load_robot("wam6"), mjws.load_robot("wam7")
    assert wam6.dof == 6 and wam7.dof == 7 and wam6.locked == {0: 0.0}
    assert wam6.joints == wam7.joints
    np.testing.assert_array_equal(wam6.limits, wam7.limits[1:])
    q6 = random_q(wam6, 1000, 3)
    q7 = np.hstack([np.zeros((1000, 1)), q6])
    for frame in (None, 5, 7):
        np.testing.assert_allclose(wam6.fk(q6, frame=frame), wam7.fk(q7, frame=frame), atol=1e-15)


def test_smokie_zero_pose() -> None:
    # A1 = Rx(90°): z1 = -y. a2 + a3 along x: (0.766, 0, 0). d4 along z1: y = -0.115, then R4 = Rx(180°):
    # z4 = -z, d5: z = -0.145; R5 = Rx(90°): z5 = -y, d6: y = -0.23.
    T = mjws.load_robot("smokie").fk(np.zeros(6))
    np.testing.assert_allclose(T[:3, 3], [0.766, -0.23, -0.145], atol=1e-15)
    np.testing.assert_allclose(T[:3, :3], mjws.kinematics.transforms.rot_x(math.pi / 2)[:3, :3], atol=1e-15)


def test_ur5e_zero_pose() -> None:
    # q = 0: x = a2 + a3, y = -(d4 + d6), z = d1 - d5 (UR's published zero pose).
    T = mjws.load_robot("ur5e").fk(np.zeros(6))
    np.testing.assert_allclose(T[:3, 3], [-0.425 - 0.3922, -(0.1333 + 0.0996), 0.1625 - 0.0997], atol=1e-15)


def test_bundled_tables_equal_the_sources() -> None:
    wam = mjws.load_robot("wam7")
    half = math.pi / 2
    assert [(j.a, j.alpha, j.d) for j in wam.joints] == [
        (0.0, -half, 0.0), (0.0, half, 0.0), (0.045, -half, 0.55), (-0.045, half, 0.0),
        (0.0, -half, 0.3), (0.0, half, 0.0), (0.0, 0.0, 0.06),
    ]  # fmt: skip
    assert [j.limits for j in wam.joints] == [
        (-2.6, 2.6), (-2.0, 2.0), (-2.8, 2.8), (-0.9, 3.1), (-4.8, 1.3), (-1.6, 1.6), (-2.2, 2.2),
    ]  # fmt: skip
    np.testing.assert_array_equal(wam.base[:3, 3], [0.0, 0.0, 0.346])
    barrett = mjws.load_robot("wam7_barrett")
    assert barrett.joints[4].limits == (-4.76, 1.24) and barrett.joints[6].limits == (-3.0, 3.0)
    assert [j.limits for k, j in enumerate(barrett.joints) if k not in (4, 6)] == [
        j.limits for k, j in enumerate(wam.joints) if k not in (4, 6)
    ]
    smokie = mjws.load_robot("smokie")
    assert [(j.a, j.alpha, j.d) for j in smokie.joints] == [
        (0.0, half, 0.0), (0.43, 0.0, 0.0), (0.336, 0.0, 0.0), (0.0, half, 0.115), (0.0, -half, 0.145),
        (0.0, 0.0, 0.115),
    ]  # fmt: skip
    assert all(j.limits == (-math.pi, math.pi) for j in smokie.joints)
    ur = mjws.load_robot("ur5e")
    assert [(j.a, j.alpha, j.d) for j in ur.joints] == [
        (0.0, half, 0.1625), (-0.425, 0.0, 0.0), (-0.3922, 0.0, 0.0), (0.0, half, 0.1333), (0.0, -half, 0.0997),
        (0.0, 0.0, 0.0996),
    ]  # fmt: skip


def test_bad_q_shape_names_the_expected_shape() -> None:
    robot = mjws.load_robot("wam6")
    for bad in (np.zeros(7), np.zeros((3, 7)), np.zeros((2, 3, 6)), 0.0):
        with pytest.raises(mjws.ArgumentError, match=r"q for wam6 must have shape \(6,\) or \(N, 6\), got"):
            robot.fk(bad)
    for frame in (-1, 8, 2.5, True):
        with pytest.raises(mjws.ArgumentError, match=r"frame must be None \(the tool\) or an int in 0..7"):
            robot.fk(np.zeros(6), frame=frame)  # type: ignore[arg-type]


def test_empty_batch() -> None:
    assert mjws.load_robot("wam7").fk(np.zeros((0, 7))).shape == (0, 4, 4)


def test_robot_validates() -> None:
    j = Joint("revolute", 0.0, 0.0, 0.0, 0.0, 0.0, (-1.0, 1.0), 0.0)
    with pytest.raises(mjws.SpecError, match="limits must be"):
        Joint("revolute", 0.0, 0.0, 0.0, 0.0, 0.0, (1.0, -1.0), 0.0)
    with pytest.raises(mjws.SpecError, match="not a rigid transform"):
        Robot(name="x", convention="standard", joints=(j,), base=np.diag([2.0, 1, 1, 1]))
    with pytest.raises(mjws.SpecError, match="every joint is locked"):
        Robot(name="x", convention="standard", joints=(j,), locked={0: 0.0})


def test_compiled_kernels_are_cached_between_processes(tmp_path) -> None:
    import os
    import subprocess
    import sys

    code = (
        "import numpy as np, mjws\n"
        "from mjws.jit.runtime import robot_kernel\nfrom mjws.jit.kernels import fk_source\n"
        "r = mjws.load_robot('wam7'); r.fk(np.zeros(7))\n"
        "k = robot_kernel(r, 'fk', None, fk_source)\n"
        "print(sum(k.stats.cache_hits.values()), sum(k.stats.cache_misses.values()))\n"
    )
    env = dict(os.environ, MJWS_CACHE_DIR=str(tmp_path))
    cmd = [sys.executable, "-c", code]
    runs = [subprocess.run(cmd, env=env, capture_output=True, text=True, check=True) for _ in "ab"]
    assert runs[0].stdout.split() == ["0", "1"]  # compiled (a miss), then written to the cache
    assert runs[1].stdout.split() == ["1", "0"]  # loaded, not compiled


def test_unusable_cache_folder_falls_back_to_a_temporary_one(tmp_path) -> None:
    import os
    import subprocess
    import sys

    blocker = tmp_path / "a_file"
    blocker.write_text("")
    env = dict(os.environ, MJWS_CACHE_DIR=str(blocker / "cache"))  # cannot be created: its parent is a file
    code = "import numpy as np, mjws; print(mjws.load_robot('ur5e').fk(np.zeros(6))[0, 3])"
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert float(proc.stdout) == pytest.approx(-0.8172, abs=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_points_carried_back_equal_the_reference_chain(seed: int) -> None:
    """The position kernels' points (mjws.jit.codegen.points_code: each point turned back joint by joint, no
    frame's rotation formed) against the reference chain: random tables with prismatic, locked and fixed
    rows, every frame, a random point in it; 1e-12 m as above (different operation order, polynomial sin/cos)."""
    from helpers import random_robot_with_extras

    robot = random_robot_with_extras(200 + seed)
    rng = np.random.default_rng(seed)
    frames: list[int | None] = [None, *range(robot.n_joints + 1)]
    targets = [(f, [float(v) for v in rng.uniform(-0.3, 0.3, 3)]) for f in frames]
    _check_carried(robot, targets, seed)


def _check_carried(robot: mjws.Robot, targets: list, seed: int, trig_rows: tuple[int, ...] = ()) -> list[str]:
    """The lines of ``points_code`` for ``targets``, after checking their points against the reference chain."""
    from mjws.jit.codegen import SINCOS_CONSTANTS, points_code

    lines, points = points_code(robot, targets, [f"x{k}" for k in range(robot.dof)], trig_rows)
    body = "\n".join("    " + ln for ln in lines) or "    pass"
    outs = ", ".join(f"({p[0].expr()}, {p[1].expr()}, {p[2].expr()})" for p in points)
    args = ", ".join(f"x{k}" for k in range(robot.dof))
    ns: dict = {"math": math, "np": np, **SINCOS_CONSTANTS}
    exec(f"def carried({args}):\n{body}\n    return [{outs}]\n", ns)
    q = random_q(robot, 300, seed)
    got = np.array([ns["carried"](*row) for row in q])  # (n, targets, 3)
    for t, (frame, local) in enumerate(targets):
        T = robot.fk_reference(q, frame=frame)
        want = T[:, :3, :3] @ np.array(local) + T[:, :3, 3]
        np.testing.assert_allclose(got[:, t], want, rtol=0, atol=1e-12)
    return lines


def test_a_joint_that_moves_no_point_gets_no_sin_and_cos() -> None:
    """The WAM's flange is on joint 7's axis (and its wrist centre on joints 5–7's): the points need no sin/cos of
    joint 7, so the workspace kernel does not draw it in its loop; asked for (``trig_rows``, the sweep joint's),
    they are there. The points are the reference chain's either way (1e-12 m)."""
    robot = mjws.load_robot("wam7")
    targets = [(None, [0.0, 0.0, 0.0]), (5, [0.0, 0.0, 0.0])]
    lines = _check_carried(robot, targets, 3)
    assert not any(ln.startswith(("s6 =", "c6 =")) for ln in lines)
    assert all(any(ln.startswith(f"s{i} =") for ln in lines) for i in range(6))
    assert any(ln.startswith("s6 =") for ln in _check_carried(robot, targets, 4, trig_rows=(6,)))
    # Off the axis, joint 7 turns the point: its sin/cos come back.
    assert any(ln.startswith("s6 =") for ln in _check_carried(robot, [(None, [0.01, 0.0, 0.0])], 5))
