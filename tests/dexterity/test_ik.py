"""Inverse kinematics: reachable poses are found, unreachable ones are not, errors are what fk says."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mjws
from helpers import random_q
from mjws.kinematics.transforms import rotation_angle_between


@pytest.mark.parametrize("name", ["wam7", "ur5e", "panda", "smokie", "gen3"])
def test_reachable_poses_are_found_within_limits(name: str) -> None:
    robot = mjws.load_robot(name)
    T = robot.fk(random_q(robot, 300, 11))  # reachable by construction
    res = mjws.solve_ik(robot, T)
    assert res.success.mean() >= 0.97, res.success.mean()
    lo, hi = robot.limits.T
    assert np.all((res.q >= lo) & (res.q <= hi))
    # The reported errors are the errors of the returned q, measured independently of the solver.
    reached = robot.fk_reference(res.q)
    pos = np.linalg.norm(reached[:, :3, 3] - T[:, :3, 3], axis=1)
    rot = rotation_angle_between(reached, T)
    np.testing.assert_allclose(res.pos_err_m, pos, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.rot_err_rad, rot, rtol=0, atol=1e-9)
    assert np.all(pos[res.success] <= 1e-3) and np.all(rot[res.success] <= math.radians(1.0))


def test_unreachable_poses_fail_with_their_distance() -> None:
    robot = mjws.load_robot("wam7")
    T = np.tile(np.eye(4), (20, 1, 1))
    T[:, 0, 3] = np.linspace(1.5, 3.0, 20)  # beyond the 0.915 m reach from the shoulder at z = 0.346
    res = mjws.solve_ik(robot, T, restarts=2)
    assert not res.success.any()
    shoulder = np.array([0.0, 0.0, 0.346])
    gap = np.linalg.norm(T[:, :3, 3] - shoulder, axis=1) - 0.9152
    assert np.all(res.pos_err_m >= gap - 1e-3)


def test_position_only_on_a_planar_arm() -> None:
    """Two links of 0.4 and 0.3 m in the x-y plane: points with 0.15 < r < 0.69 are found, r = 0.8 is not;
    orientation is ignored."""
    J = mjws.Joint
    rows = (
        J("revolute", a=0.4, alpha=0.0, d=0.0, theta=0.0, offset=0.0, limits=(-math.pi, math.pi), home=0.0),
        J("revolute", a=0.3, alpha=0.0, d=0.0, theta=0.0, offset=0.0, limits=(-2.9, 2.9), home=0.5),
    )
    arm = mjws.Robot(name="planar", convention="standard", joints=rows)
    rng = np.random.default_rng(0)
    r, phi = rng.uniform(0.15, 0.69, 50), rng.uniform(-math.pi, math.pi, 50)
    T = np.tile(np.eye(4), (50, 1, 1))
    T[:, 0, 3], T[:, 1, 3] = r * np.cos(phi), r * np.sin(phi)
    res = mjws.solve_ik(arm, T, position_only=True)
    assert res.success.all() and np.all(res.rot_err_rad == 0.0)
    far = T.copy()
    far[:, 0, 3], far[:, 1, 3] = 0.8 * np.cos(phi), 0.8 * np.sin(phi)
    res = mjws.solve_ik(arm, far, position_only=True, restarts=2)
    # Never closer than possible (0.1 m); damped least squares slows down at the stretched singularity,
    # so the closest approach is only approximated.
    assert not res.success.any() and np.all(res.pos_err_m >= 0.1 - 1e-9) and np.median(res.pos_err_m) < 0.105


def test_single_target_and_bad_input() -> None:
    robot = mjws.load_robot("ur5e")
    T = robot.fk(robot.home + 0.3)
    res = mjws.solve_ik(robot, T)
    assert res.q.shape == (6,) and bool(res.success)
    with pytest.raises(mjws.ArgumentError, match="T must be a"):
        mjws.solve_ik(robot, np.eye(3))
    with pytest.raises(mjws.ArgumentError, match="finite"):
        mjws.solve_ik(robot, np.full((4, 4), np.nan))
    with pytest.raises(mjws.ArgumentError, match="orthonormal"):
        mjws.solve_ik(robot, np.diag([2.0, 1.0, 1.0, 1.0]))
    with pytest.raises(mjws.ArgumentError, match="pos_tol"):
        mjws.solve_ik(robot, T, pos_tol=-1.0)


def _write_csv(path, rows) -> None:
    path.write_text("x,y,z,qw,qx,qy,qz\n" + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows))


def test_reach_command_answers_per_pose(tmp_path, capsys) -> None:
    import json

    from mjws.cli import main
    from mjws.kinematics.transforms import matrix_to_quat

    robot = mjws.load_robot("ur5e")
    T = robot.fk(random_q(robot, 3, 21))
    rows = [[*t[:3, 3], *matrix_to_quat(t[:3, :3])] for t in T]
    good = tmp_path / "good.csv"
    _write_csv(good, rows)
    assert main(["reach", "ur5e", str(good), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [p["reachable"] for p in out["poses"]] == [True] * 3
    q = np.array([p["q"] for p in out["poses"]])
    np.testing.assert_allclose(robot.fk(q)[:, :3, 3], T[:, :3, 3], atol=1e-3)
    np.save(tmp_path / "some.npy", np.array([rows[0], [3.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]]))
    assert main(["reach", "ur5e", str(tmp_path / "some.npy")]) == 1  # one of two is out of reach
    assert "1 of 2 poses reachable" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("name", "text", "pattern"),
    [
        ("a.csv", "x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,1\n", "the header must be x,y,z,qw,qx,qy,qz"),
        ("b.csv", "x,y,z,qw,qx,qy,qz\n0,0,nan,1,0,0,0\n", "row 1, column z: not a finite number"),
        ("c.csv", "x,y,z,qw,qx,qy,qz\n0,0,0,0.5,0,0,0\n", "row 1: quaternion .* has norm 0.5"),
        ("d.csv", "x,y,z,qw,qx,qy,qz\n0,0,0,1,0,0\n", "row 1: needs 7 values"),
        ("e.csv", "x,y,z,qw,qx,qy,qz\n", "no poses"),
        ("f.txt", "0 0 0 1 0 0 0\n", "must be a .csv"),
    ],
)
def test_reach_command_bad_poses_exit_2_with_one_line(tmp_path, capsys, name: str, text: str, pattern: str) -> None:
    import re

    from mjws.cli import main

    path = tmp_path / name
    path.write_text(text)
    assert main(["reach", "wam7", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and re.search(pattern, err), err


def test_the_compiled_rotation_error_equals_the_numpy_reference() -> None:
    """The IK's per-iteration rotation error (compiled, Shepperd per row) against the batched numpy version,
    on random pairs and the hard cases: equal rotations (angle 0) and half turns (angle π), where the
    quaternion's largest component changes. Tolerance 1e-14 rad: the same arithmetic, rounding apart."""
    from mjws.dexterity import ik
    from mjws.jit.runtime import kernel_module
    from mjws.jit.streams import random_configurations

    robot = mjws.load_robot("wam7")
    rng = np.random.default_rng(11)
    A = robot.fk(random_configurations(robot, 3000, rng))
    B = robot.fk(random_configurations(robot, 3000, rng))
    B[:100] = A[:100]
    B[100:200, :3, :3] = A[100:200, :3, :3] @ np.diag([1.0, -1.0, -1.0])
    ref = ik._rotation_vector(A[:, :3, :3] @ np.swapaxes(B[:, :3, :3], 1, 2))
    out = np.empty((len(A), 3))
    kernel_module(ik._ROTATION_SOURCE).rotation_error(A, B, out)
    assert np.abs(out - ref).max() <= 1e-14
    assert np.abs(np.linalg.norm(out[100:200], axis=1) - np.pi).max() <= 1e-7  # the half turns are half turns
    assert np.abs(out[:100]).max() <= 1e-15
