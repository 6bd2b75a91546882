"""The dexterity map (first version: plain map, reachability index): closed forms, its own samples,
determinism, files and bad input."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import mjws
from mjws import Joint, Robot
from mjws.dexterity.bins import orientation_bins
from mjws.dexterity.map import DexterityMap
from mjws.dexterity.sampling import COND_EVERY, dexterity_map
from mjws.jit.streams import draw_configurations


def J(kind: str, *, limits: tuple[float, float], **kw: float) -> Joint:
    values = dict(a=0.0, alpha=0.0, d=0.0, theta=0.0, offset=0.0)
    values.update(kw)
    return Joint(type=kind, limits=limits, home=min(max(0.0, limits[0]), limits[1]), **values)  # type: ignore[arg-type]


def gantry_with_wrist() -> Robot:
    """Three slides (z, x, y) over 0.1–0.3 m, then a ZYZ wrist with full ranges and no offsets: every
    orientation at every point of the box."""
    full = (-math.pi, math.pi)
    return Robot(
        name="gantry",
        convention="standard",
        joints=(
            J("prismatic", theta=math.pi / 2, alpha=math.pi / 2, limits=(0.1, 0.3)),
            J("prismatic", theta=math.pi / 2, alpha=math.pi / 2, limits=(0.1, 0.3)),
            J("prismatic", limits=(0.1, 0.3)),
            J("revolute", alpha=-math.pi / 2, limits=full),
            J("revolute", alpha=math.pi / 2, limits=full),
            J("revolute", limits=full),
        ),
    )


def test_partition_is_near_equal_area() -> None:
    part = orientation_bins(200, 12)
    assert abs(part.directions - 200) <= 8 and part.cells == part.directions * 12
    # Uniform random directions fill the cells evenly: each cell's share within 25 % of 1/K.
    rng = np.random.default_rng(0)
    z = rng.normal(size=(400_000, 3))
    z /= np.linalg.norm(z, axis=1, keepdims=True)
    x = np.cross(z, rng.normal(size=(400_000, 3)))
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    share = np.bincount(part.cells_of(z, x) // part.rolls, minlength=part.directions) / len(z)
    assert share.min() > 0.75 / part.directions and share.max() < 1.25 / part.directions


@pytest.mark.slow
def test_gantry_with_a_full_wrist_reaches_every_orientation_inside_its_box() -> None:
    m = dexterity_map(gantry_with_wrist(), 30_000_000, voxel=0.05, directions=50, rolls=4)
    idx = m.index()
    # Voxel centres strictly inside the box [0.1, 0.3]^3 (not its boundary voxels): index 1.
    centres = [np.asarray(m.grid_origin_m)[a] + (np.arange(m.shape[a]) + 0.5) * m.voxel_m for a in range(3)]
    X, Y, Z = np.meshgrid(*centres, indexing="ij")
    inside = (np.abs(X - 0.2) < 0.075) & (np.abs(Y - 0.2) < 0.075) & (np.abs(Z - 0.2) < 0.075)
    outside = (np.abs(X - 0.2) > 0.15) | (np.abs(Y - 0.2) > 0.15) | (np.abs(Z - 0.2) > 0.15)
    assert inside.sum() >= 8 and np.all(idx[inside] == 1.0)
    assert np.all(idx[outside] == 0.0)
    assert m.dexterous_volume_m3()[0.9] >= inside.sum() * m.voxel_m**3


def test_an_arm_without_a_wrist_reaches_few_orientations_per_voxel() -> None:
    """Yaw, pitch and a slide: the orientation follows from the position, so a voxel holds only the
    few orientations its points have."""
    arm = Robot(
        name="shell",
        convention="standard",
        joints=(
            J("revolute", alpha=math.pi / 2, limits=(-math.pi, math.pi)),
            J("revolute", alpha=math.pi / 2, limits=(0.0, math.pi)),
            J("prismatic", limits=(0.3, 0.8)),
        ),
    )
    idx = dexterity_map(arm, 2_000_000, voxel=0.05).index()
    assert idx.max() > 0 and idx.max() < 0.02


def test_the_map_holds_its_own_samples() -> None:
    """The kernel's (voxel, direction, roll) cells equal numpy's for the poses of the same samples."""
    robot = mjws.load_robot("ur5e")
    m = dexterity_map(robot, 20_000, seed=3)
    T = robot.fk(draw_configurations(robot, 3, 0, 20_000))
    assert m.reached(T, margin=0.0).all()
    # Control: the same positions turned by 90° about their approach axis are mostly not held.
    Rz = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    turned = T.copy()
    turned[:, :3, :3] = T[:, :3, :3] @ Rz
    assert m.reached(turned, margin=0.0).mean() < 0.5


def test_same_map_at_any_thread_count(monkeypatch) -> None:
    robot = mjws.load_robot("wam7")
    maps = []
    for threads in ("1", "2", "3"):
        monkeypatch.setenv("MJWS_NUM_THREADS", threads)
        maps.append(dexterity_map(robot, 300_000, seed=1))
    for other in maps[1:]:
        np.testing.assert_array_equal(other.bits, maps[0].bits)
        np.testing.assert_array_equal(other.hits, maps[0].hits)
        np.testing.assert_array_equal(other.manip_max, maps[0].manip_max)
        np.testing.assert_array_equal(other.manip_mean, maps[0].manip_mean)
        # the condition numbers are solved in batches whose make-up depends on the split
        np.testing.assert_array_equal(other.cond_max, maps[0].cond_max)
        np.testing.assert_array_equal(other.cond_mean, maps[0].cond_mean)


def test_batched_eigen_solve_lanes_are_independent_and_exact() -> None:
    """The condition number's batched Jacobi (mjws.jit.vecmath.EIG_RATIOS): a matrix gets the same bits alone
    as beside 63 others (so a map does not depend on how its samples were batched), and sqrt(λmin/λmax)
    within 1e-12 of numpy's eigvalsh (random SPD matrices up to condition number 1e8, 2×2 to 6×6,
    and exactly diagonal ones, which need no rotation)."""
    import math

    import numba

    from mjws.jit.vecmath import EIG_RATIOS

    ns: dict = {"numba": numba, "math": math, "np": np}
    exec(EIG_RATIOS.replace("cache=True", "cache=False"), ns)
    solve = ns["_eig_ratios"]
    rng = np.random.default_rng(3)
    for n in (2, 4, 6):
        mats = []
        for k in range(64):
            Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
            lam = np.diag(10.0 ** rng.uniform(-8, 0, n)) if k % 8 else np.diag(rng.uniform(0.1, 1.0, n))
            mats.append(lam if k % 8 == 0 else Q @ lam @ Q.T)
        lanes = np.ascontiguousarray(np.array(mats).reshape(64, n * n).T).reshape(-1)
        work = [np.empty(64) for _ in range(5)]
        solve(lanes.copy(), 64, n, 64, *work)
        together = work[0].copy()
        for k, A in enumerate(mats):
            solve(A.reshape(-1).copy(), 1, n, 1, *[w[:1] for w in work])
            assert work[0][0] == together[k]
            ev = np.linalg.eigvalsh(A)
            assert abs(together[k] - math.sqrt(max(ev[0], 0.0) / ev[-1])) < 1e-12


def test_save_load_and_index_at(tmp_path) -> None:
    robot = mjws.load_robot("panda")
    m = dexterity_map(robot, 200_000)
    m.save(tmp_path / "map.npz")
    back = DexterityMap.load(tmp_path / "map.npz")
    np.testing.assert_array_equal(back.bits, m.bits)
    assert back.metrics() == {**m.metrics(), "seconds": back.seconds, "samples_per_s": back.metrics()["samples_per_s"]}
    T = robot.fk(robot.home)
    v = np.floor((T[:3, 3] - np.asarray(m.grid_origin_m)) / m.voxel_m).astype(int)
    assert float(back.index_at(T)) == m.index()[tuple(v)] > 0
    far = np.eye(4)
    far[0, 3] = 10.0
    assert float(back.index_at(far)) == 0.0 and not back.reached(far)


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"directions": 0}, "directions must be an integer >= 1"),
        ({"rolls": True}, "rolls must be an integer >= 1"),
        ({"voxel": 0.0}, "voxel must be a positive length"),
        ({"voxel": 0.005}, r"needs \d+(\.\d)? GiB"),
        ({"samples": 1.5}, "samples must be a positive integer"),
    ],
)
def test_bad_arguments(kwargs: dict, pattern: str) -> None:
    with pytest.raises(mjws.ArgumentError, match=pattern):
        dexterity_map(mjws.load_robot("wam7"), **{"samples": 1000, **kwargs})


def test_a_file_that_is_not_a_map(tmp_path) -> None:
    bad = tmp_path / "x.npz"
    np.savez(bad, grid=np.zeros(3))
    with pytest.raises(mjws.ArgumentError, match="not a dexterity map"):
        DexterityMap.load(bad)


def test_dexterity_and_reach_commands(tmp_path, capsys) -> None:
    import json

    from mjws.cli import main

    out = tmp_path / "ur5e.npz"
    assert main(["dexterity", "ur5e", "--samples", "2000000", "--json", "-o", str(out)]) == 0
    m = json.loads(capsys.readouterr().out)
    for key in ("samples", "seed", "voxel_m", "directions", "rolls", "reachable_volume_m3", "dexterous_volume_m3",
                "index_mean", "converged", "est_remaining_rel", "symmetry", "seconds", "samples_per_s"):  # fmt: skip
        assert key in m
    assert m["symmetry"] == "revolution" and m["samples"] == 2_000_000
    robot = mjws.load_robot("ur5e")
    T = robot.fk(robot.home)
    from mjws.kinematics.transforms import matrix_to_quat

    poses = tmp_path / "p.csv"
    poses.write_text("x,y,z,qw,qx,qy,qz\n" + ",".join(repr(float(v)) for v in [*T[:3, 3], *matrix_to_quat(T[:3, :3])]))
    assert main(["reach", "ur5e", str(poses), "--map", str(out), "--json"]) == 0
    (p,) = json.loads(capsys.readouterr().out)["poses"]
    assert p["reachable"] and p["in_map"] and p["index"] > 0
    assert main(["reach", "wam7", str(poses), "--map", str(out)]) == 2  # a map of another robot
    assert "a map of 'ur5e', not of 'wam7'" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ur5e", "smokie", "wam7"])
def test_the_map_against_ik_on_random_poses(name: str) -> None:
    """RM4D's protocol: poses uniform in the reach cylinder about joint 1's axis, uniform orientations;
    IK success (1 mm / 1°) is the truth. The query margin (0.75 voxel) was chosen on seed-0 poses; this
    is a fresh set (seed 2). The issue's goals: accuracy >= 0.97, false-positive rate <= 0.02."""
    from mjws.kinematics.transforms import quat_to_matrix

    robot = mjws.load_robot(name)
    m = dexterity_map(robot)
    assert m.converged
    rng = np.random.default_rng(2)
    n, R = 1500, robot.reach_bound()
    centre = np.asarray(m.axis[:3])
    rho, ph, z = R * np.sqrt(rng.random(n)), rng.uniform(-np.pi, np.pi, n), rng.uniform(-R, R, n)
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, 0, 3], T[:, 1, 3], T[:, 2, 3] = centre[0] + rho * np.cos(ph), centre[1] + rho * np.sin(ph), centre[2] + z
    quats = rng.normal(size=(n, 4))
    T[:, :3, :3] = [quat_to_matrix(q / np.linalg.norm(q)) for q in quats]
    truth = mjws.solve_ik(robot, T).success
    pred = m.reached(T)
    assert truth.mean() > 0.1  # a meaningful share of reachable poses
    assert (pred == truth).mean() >= 0.97
    assert (pred & truth).sum() / truth.sum() >= 0.95  # true-positive rate
    assert (pred & ~truth).sum() / (~truth).sum() <= 0.02  # false-positive rate
    # Control: the pose's own cell alone (margin 0) credits boundary poses, and more false positives show.
    loose = m.reached(T, margin=0.0)
    assert (loose & ~truth).sum() > (pred & ~truth).sum()


def _with_joint1_range(robot: Robot, lo: float, hi: float, name: str) -> Robot:
    j = robot.joints[robot.free[0]]
    joints = list(robot.joints)
    joints[robot.free[0]] = dataclasses.replace(j, limits=(lo, hi), continuous=False)
    return dataclasses.replace(robot, name=name, joints=tuple(joints))


@pytest.mark.parametrize(("name", "frame"), [("ur5e", None), ("smokie", None), ("gen3", None), ("wam7-full", None),
                                            ("smokie", 5), ("ur5e", 3)])  # fmt: skip
def test_manipulability_per_cell_equals_numpy_over_the_same_samples(name: str, frame: int | None) -> None:
    """Yoshikawa's sqrt(det(J̃ J̃ᵀ)) with J̃ = [J_v / L; J_ω] from Robot.jacobian (itself checked against
    MuJoCo), per cell: the kernel's maximum and mean equal numpy's over exactly its samples; the inverse
    condition number σmin/σmax (numpy's SVD, a second algorithm to the kernel's Jacobi) over the samples
    whose index is a multiple of COND_EVERY. (wam7-full: the WAM with joint 1 turning fully, a 7-joint
    solid of revolution; the partial-turn fold is tested against the rings below.)"""
    robot = mjws.load_robot(name.removesuffix("-full"))
    if name.endswith("-full"):
        robot = _with_joint1_range(robot, -math.pi, math.pi, name)
    n = 300 * COND_EVERY
    m = dexterity_map(robot, n, seed=7, frame=frame)
    q = draw_configurations(robot, 7, 0, n)
    J = robot.jacobian(q, frame=frame)
    J = J[:, :, np.abs(J).max(axis=(0, 1)) > 0]  # the joints that move the frame (a DH frame: those before it)
    J[:, :3] /= m.length_m
    G = J @ np.swapaxes(J, 1, 2) if J.shape[2] >= 6 else np.swapaxes(J, 1, 2) @ J
    w = np.sqrt(np.maximum(np.linalg.det(G), 0.0))
    cells, _, _ = m._cells(robot.fk(q, frame=frame))
    size = int(np.prod(m.cell_shape))

    def per_cell(values, where):
        top, total = np.zeros(size), np.zeros(size)
        np.maximum.at(top, cells[where], values[where])
        np.add.at(total, cells[where], values[where])
        count = np.bincount(cells[where], minlength=size)
        return top, np.where(count > 0, total / np.maximum(count, 1), 0.0)

    wmax, wmean = per_cell(w, np.ones(n, dtype=bool))
    # 1e-9 on values up to ~0.05: near a singularity det(G) ~ 1e-13 is ill-conditioned, and the kernel's
    # Cholesky and numpy's LU round differently there (measured: 3e-12 at w = 7.7e-7).
    np.testing.assert_allclose(m.manip_max.reshape(-1), wmax, rtol=0, atol=1e-9)
    np.testing.assert_allclose(m.manip_mean.reshape(-1), wmean, rtol=0, atol=1e-9)  # 2^-32 fixed point
    assert wmax.max() > 0
    sv = np.linalg.svd(J, compute_uv=False)
    kappa = sv[:, min(6, J.shape[2]) - 1] / sv[:, 0]
    kmax, kmean = per_cell(kappa, np.arange(n) % COND_EVERY == 0)
    # 1e-9: σmin/σmax from the Gram matrix's eigenvalues loses half the digits only where σmin ~ 1e-8,
    # which random samples do not reach; the 2^-32 fixed-point mean is exact to 1e-9.
    np.testing.assert_allclose(m.cond_max.reshape(-1), kmax, rtol=0, atol=1e-9)
    np.testing.assert_allclose(m.cond_mean.reshape(-1), kmean, rtol=0, atol=1e-9)
    assert 0 < kmax.max() < 1


def test_sector_fold_with_an_almost_full_turn_equals_the_rings() -> None:
    """Joint 1 a hair short of a full turn: the partial-turn map (azimuth sectors folded into voxels over
    the window of joint 1's range) must give every voxel exactly the cells, hits and manipulability of
    the ring through its centre in the full-turn map of the same samples."""
    robot = mjws.load_robot("ur5e")
    near = _with_joint1_range(robot, -math.pi, math.pi * (1 - 1e-9), "ur5e-near")
    full = _with_joint1_range(robot, -math.pi, math.pi, "ur5e-full")
    a, b = dexterity_map(near, 400_000, seed=5), dexterity_map(full, 400_000, seed=5)
    assert (a.symmetry, b.symmetry) == ("sector", "revolution")
    # The stream draws joint 1 in its range, and the ranges differ by 1e-9 rad: positions move by < 1e-8 m.
    ix = np.stack(np.meshgrid(*[np.arange(k) for k in a.shape], indexing="ij"), axis=-1).reshape(-1, 3)
    centres = np.asarray(a.grid_origin_m) + (ix + 0.5) * a.voxel_m
    T = np.tile(np.eye(4), (len(centres), 1, 1))
    T[:, :3, 3] = centres
    ring, _, _ = b._cells(T)
    inside = ring >= 0
    held = a.hits.reshape(-1) > 0
    assert held.sum() > 1000 and not held[~inside].any()
    same = (a.bits[inside] == b.bits[ring[inside]]).all(axis=1)
    assert same.mean() > 0.999  # a sample within 1e-8 m of a ring edge may land in the next ring
    np.testing.assert_array_equal(a.hits.reshape(-1)[inside][same], b.hits.reshape(-1)[ring[inside]][same])
    # Manipulability does not depend on joint 1; the draws of joint 1 differ by < 1e-8 rad, which moves
    # its rounding (measured 7e-15).
    np.testing.assert_allclose(
        a.manip_max.reshape(-1)[inside][same], b.manip_max.reshape(-1)[ring[inside]][same], rtol=0, atol=1e-12
    )
    assert a.index().max() > 0.5


def test_cross_section_pictures(tmp_path) -> None:
    import imageio.v3 as iio

    from mjws.pictures.dexterity_plots import plot_dexterity, section

    robot = mjws.load_robot("ur5e")
    m = dexterity_map(robot, 3_000_000)
    idx = m.index()
    image, extent = section(m, idx)
    # The revolution cross-section is the (ρ, ζ) rings mirrored about the axis, heights as rows.
    np.testing.assert_array_equal(image[:, idx.shape[0] :], idx.T)
    np.testing.assert_array_equal(image[:, : idx.shape[0]], idx[::-1].T)
    assert extent[1] - extent[0] == pytest.approx(2 * idx.shape[0] * m.voxel_m)
    paths = plot_dexterity(robot, m, tmp_path)
    assert [p.name for p in paths] == ["dexterity_index.png", "dexterity_manipulability.png", "dexterity_condition.png"]
    for p in paths:
        img = iio.imread(p)
        assert img.shape[0] >= 700 and len(np.unique(img.reshape(-1, img.shape[-1]), axis=0)) > 50
