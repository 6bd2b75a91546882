"""The URDF export: every link frame against fk, through MuJoCo's URDF compiler and through yourdfpy.

Tolerance 1e-9 m / 1e-9 rad, as for the MJCF (``mjws check``): the file carries every pose at full
precision, so the agreement is rounding (~1e-15); a 1 µm move of one joint origin, or a file
written with 6 significant digits as ``MjSpec.to_xml`` would, fails it (the negative controls).
The comparisons use ``fk_reference`` (the plain-numpy definition, which the compiled ``fk`` is
tested against to 1e-12 elsewhere) so that no kernel is compiled per robot.
"""

from __future__ import annotations

import functools
import re
from pathlib import Path

import mujoco
import numpy as np
import pytest
import yourdfpy

import mjws
from helpers import random_q, random_robot_with_extras
from mjws.formats.mjcf import build_mjcf
from mjws.formats.mjcf.geometry import base_solids, link_solids
from mjws.formats.urdf import build_urdf
from mjws.kinematics.transforms import matrix_to_rpy, rotation_angle_between, rpy_to_matrix
from mjws.spec.catalog import models_dir

BUNDLED = mjws.list_robots()
TOL = 1e-9
N = 10_000  # configurations per robot: one mj_kinematics call each, ~0.3 s per robot


@functools.cache
def _robot(name: str) -> mjws.Robot:
    return mjws.load_robot(name)


def _write(robot: mjws.Robot, tmp_path: Path, text: str | None = None) -> Path:
    path = tmp_path / f"{robot.name}.urdf"
    path.write_text(build_urdf(robot) if text is None else text)
    return path


def _frame_names(robot: mjws.Robot) -> list[str]:
    return [f"frame{i}" for i in range(robot.n_joints + 1)] + ["tool"]


def _expected(robot: mjws.Robot, q: np.ndarray) -> np.ndarray:
    """``(N, frames, 4, 4)``: DH frames 0…n and the tool, by the definition."""
    return np.stack([robot.fk_reference(q, frame=i) for i in range(robot.n_joints + 1)] + [robot.fk_reference(q)], 1)


def mujoco_errors(robot: mjws.Robot, path: Path, q: np.ndarray) -> tuple[float, float, float]:
    """Largest frame position [m] and rotation [rad] error of MuJoCo's compile of the URDF against fk,
    and the largest position error of its link bodies against MuJoCo's compile of the MJCF."""
    mu = mujoco.MjModel.from_xml_path(str(path))
    mm = mujoco.MjModel.from_xml_string(build_mjcf(robot))
    frames = [mu.body(n).id for n in _frame_names(robot)]
    links = ["base"] + [f"link{k + 1}" for k in range(len(robot.joint_rows))]
    lu, lm = [mu.body(n).id for n in links], [mm.body(n).id for n in links]
    du, dm = mujoco.MjData(mu), mujoco.MjData(mm)
    pos = np.zeros((len(q), len(frames), 3))
    rot = np.zeros((len(q), len(frames), 9))
    link_err = 0.0
    for k in range(len(q)):
        du.qpos[:] = dm.qpos[:] = q[k]
        mujoco.mj_kinematics(mu, du)
        mujoco.mj_kinematics(mm, dm)
        pos[k], rot[k] = du.xpos[frames], du.xmat[frames]
        link_err = max(link_err, float(np.abs(du.xpos[lu] - dm.xpos[lm]).max()))
        link_err = max(link_err, float(np.abs(du.xmat[lu] - dm.xmat[lm]).max()))
    T = _expected(robot, q)
    return (
        float(np.abs(pos - T[..., :3, 3]).max()),
        float(rotation_angle_between(rot.reshape(*rot.shape[:2], 3, 3), T).max()),
        link_err,
    )


@pytest.mark.parametrize("name", BUNDLED)
def test_committed_urdf_equals_generator(name: str) -> None:
    assert (models_dir() / name / f"{name}.urdf").read_text() == build_urdf(_robot(name)), f"run: mjws build {name}"


@pytest.mark.parametrize("name", BUNDLED)
def test_mujoco_reads_the_urdf_as_fk(name: str, tmp_path: Path) -> None:
    robot = _robot(name)
    pos, rot, links = mujoco_errors(robot, models_dir() / name / f"{name}.urdf", random_q(robot, N, 1))
    assert pos < TOL and rot < TOL and links < TOL, (pos, rot, links)


@pytest.mark.parametrize("name", BUNDLED)
def test_masses_and_inertias_equal_the_mjcf(name: str) -> None:
    robot = _robot(name)
    mu = mujoco.MjModel.from_xml_path(str(models_dir() / name / f"{name}.urdf"))
    mm = mujoco.MjModel.from_xml_string(build_mjcf(robot))
    for body in ["base"] + [f"link{k + 1}" for k in range(len(robot.joint_rows))]:
        a, b = mu.body(body), mm.body(body)
        # MuJoCo compiles both files' full inertia through the same eigen-decomposition: equal bits.
        assert a.mass == b.mass and np.array_equal(a.ipos, b.ipos), body
        assert np.array_equal(a.inertia, b.inertia) and np.array_equal(a.iquat, b.iquat), body


def _chain_poses(urdf: yourdfpy.URDF, q: np.ndarray) -> dict[str, np.ndarray]:
    """Every link's pose ``(N, 4, 4)`` from yourdfpy's parsed joints (origins, axes, types), batched."""
    poses = {urdf.base_link: np.broadcast_to(np.eye(4), (len(q), 4, 4))}
    names = urdf.actuated_joint_names
    pending = list(urdf.robot.joints)
    while pending:
        j = next(j for j in pending if j.parent in poses)
        pending.remove(j)
        motion = np.broadcast_to(np.eye(4), (len(q), 4, 4)).copy()
        if j.type in ("revolute", "continuous", "prismatic"):
            v = q[:, names.index(j.name)]
            axis = np.asarray(j.axis, dtype=np.float64)
            if j.type == "prismatic":
                motion[:, :3, 3] = v[:, None] * axis
            else:  # Rodrigues about the unit axis
                K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
                motion[:, :3, :3] = np.eye(3) + np.sin(v)[:, None, None] * K + (1 - np.cos(v))[:, None, None] * (K @ K)
        poses[j.child] = poses[j.parent] @ j.origin @ motion
    return poses


@pytest.mark.parametrize("name", BUNDLED)
def test_yourdfpy_reads_the_urdf_as_fk(name: str) -> None:
    robot = _robot(name)
    urdf = yourdfpy.URDF.load(str(models_dir() / name / f"{name}.urdf"), load_meshes=False)
    assert urdf.validate(), urdf.errors
    assert urdf.actuated_joint_names == list(robot.joint_names)
    q = random_q(robot, N, 2)
    poses, T = _chain_poses(urdf, q), _expected(robot, q)
    for k, frame in enumerate(_frame_names(robot)):
        assert np.abs(poses[frame][:, :3, 3] - T[:, k, :3, 3]).max() < TOL, frame
        assert rotation_angle_between(poses[frame], T[:, k]).max() < TOL, frame
    for qk, Tk in zip(q[:20], T[:20], strict=True):  # and yourdfpy's own forward kinematics
        urdf.update_cfg(qk)
        assert np.abs(urdf.get_transform("tool", "base") - Tk[-1]).max() < TOL


@pytest.mark.parametrize("name", ["wam7", "gen3"])
def test_yourdfpy_inertials_and_joints(name: str) -> None:
    robot = _robot(name)
    urdf = yourdfpy.URDF.load(str(models_dir() / name / f"{name}.urdf"), load_meshes=False)
    mm = mujoco.MjModel.from_xml_string(build_mjcf(robot))
    for link in urdf.robot.links:
        if link.inertial is None:
            assert re.fullmatch(r"frame\d+|tool", link.name), link.name
            continue
        b = mm.body(link.name)
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, b.iquat)
        R = R.reshape(3, 3)
        assert link.inertial.mass == pytest.approx(b.mass[0], rel=1e-15)
        assert np.allclose(link.inertial.origin[:3, 3], b.ipos, rtol=0, atol=1e-15)
        assert np.allclose(link.inertial.inertia, R @ np.diag(b.inertia) @ R.T, rtol=1e-12, atol=1e-15)
    joints = {j.name: j for j in urdf.robot.joints}
    for row, jname in zip(robot.free, robot.joint_names, strict=True):
        j = joints[jname]
        assert j.type == ("continuous" if robot.joints[row].continuous else robot.joints[row].type)
        if not robot.joints[row].continuous:
            assert (j.limit.lower, j.limit.upper) == robot.joints[row].limits
        effort = robot.dynamics[row].effort
        assert j.limit.effort == (effort or 0.0) and j.limit.velocity == 0.0


def test_geometry_is_the_mjcf_solids() -> None:
    """Each capsule is a cylinder between its end points and two spheres; visual = collision."""
    robot = _robot("wam7")
    urdf = yourdfpy.URDF.load(str(models_dir() / "wam7" / "wam7.urdf"), load_meshes=False)
    solids = {"base": base_solids(robot)} | {f"link{k + 1}": link_solids(robot, i) for k, i in enumerate(robot.free)}
    for link in urdf.robot.links:
        if link.name not in solids:
            assert not link.visuals and not link.collisions
            continue
        described = []
        for v, c in zip(link.visuals, link.collisions, strict=True):
            assert np.array_equal(v.origin, c.origin) and v.geometry == c.geometry
            if v.geometry.cylinder is not None:
                half, centre = v.origin[:3, :3] @ [0, 0, v.geometry.cylinder.length / 2], v.origin[:3, 3]
                described.append(("cylinder", v.geometry.cylinder.radius, centre - half, centre + half))
            else:
                described.append(("sphere", v.geometry.sphere.radius, v.origin[:3, 3], v.origin[:3, 3]))
        k = 0
        for kind, size, where in solids[link.name]:
            got = described[k]
            if kind == "cylinder":
                assert np.allclose((got[2] + got[3]) / 2, where, atol=1e-15) and got[1] == size[0]
                assert np.isclose(np.linalg.norm(got[3] - got[2]), 2 * size[1], atol=1e-15)
                k += 1
            else:
                a, b = np.array(where[:3]), np.array(where[3:])
                assert np.allclose(got[2], a, atol=1e-15) and np.allclose(got[3], b, atol=1e-15), link.name
                assert np.allclose(described[k + 1][2], a) and np.allclose(described[k + 2][2], b)
                assert {described[k + 1][0], described[k + 2][0]} == {"sphere"} and got[1] == size[0]
                k += 3
        assert k == len(described)


def test_negative_controls_fail(tmp_path: Path) -> None:
    """A joint origin moved by 1 µm, and a file at 6 significant digits, fail the 1e-9 comparison."""
    robot = _robot("wam7")
    text = build_urdf(robot)
    q = random_q(robot, 200, 3)
    origin = re.search(r'<joint name="joint3" type="revolute">.*?<origin xyz="([^ ]+) ', text, re.S)
    assert origin is not None
    x = float(origin.group(1))
    moved = text[: origin.start(1)] + repr(x + 1e-6) + text[origin.end(1) :]
    pos, _, _ = mujoco_errors(robot, _write(robot, tmp_path, moved), q)
    assert 1e-7 < pos < 1e-5
    six = re.sub(r"-?\d+\.\d+(e-?\d+)?", lambda m: f"{float(m.group(0)):.6g}", text)
    pos, rot, _ = mujoco_errors(robot, _write(robot, tmp_path, six), q)
    assert max(pos, rot) > TOL


@pytest.mark.parametrize("seed", range(6))
def test_random_tables(seed: int, tmp_path: Path) -> None:
    """Fixed rows, locked, prismatic, continuous and reversed joints, base and tool, both conventions."""
    robot = random_robot_with_extras(seed, convention=("standard", "modified")[seed % 2])
    pos, rot, links = mujoco_errors(robot, _write(robot, tmp_path), random_q(robot, 1000, seed))
    assert pos < TOL and rot < TOL and links < TOL, (pos, rot, links)


def test_rpy_keeps_full_precision_near_gimbal_lock() -> None:
    """URDF origins are rpy: the round trip must hold at and near pitch = ±π/2 (the old formula lost 1e-8)."""
    rng = np.random.default_rng(0)
    for pitch in (np.pi / 2, -np.pi / 2, np.pi / 2 - 1e-8, -np.pi / 2 + 1e-10, 0.3):
        for _ in range(100):
            R = rpy_to_matrix([rng.uniform(-3, 3), pitch, rng.uniform(-3, 3)])
            assert np.abs(rpy_to_matrix(matrix_to_rpy(R)) - R).max() < 1e-15
