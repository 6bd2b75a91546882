"""The compiled geometric Jacobian against MuJoCo's mj_jacSite and against finite differences of fk.

Tolerances: 1e-9 against MuJoCo (both are exact float64 formulas of the same kinematics; agreement is
~1e-15); 1e-7 against central differences with h = 1e-6 (truncation ~h²·|f'''| ≈ 1e-12, rounding
~1e-16/h = 1e-10, times the arm's size).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import mjws
from helpers import random_q, random_robot, random_robot_with_extras


def mujoco_jacobians(robot: mjws.Robot, q: np.ndarray, site: str) -> np.ndarray:
    """``(N, 6, dof)`` from MuJoCo: jacp then jacr of ``site``, world (= mounting) frame."""
    model = mjws.compile_model(robot, scene=False)
    data = mujoco.MjData(model)
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site)
    out = np.zeros((len(q), 6, model.nv))
    for n, qi in enumerate(q):
        data.qpos[:] = qi
        mujoco.mj_forward(model, data)
        jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        mujoco.mj_jacSite(model, data, jacp, jacr, sid)
        out[n, :3], out[n, 3:] = jacp, jacr
    return out


ROBOTS = [*mjws.list_robots(), "random-3", "random-7-modified", "extras-0", "extras-2", "extras-5"]


def make(name: str) -> mjws.Robot:
    if name.startswith("random-"):
        seed = int(name.split("-")[1])
        return random_robot(seed, convention="modified" if name.endswith("modified") else None)
    if name.startswith("extras-"):
        return random_robot_with_extras(int(name.split("-")[1]))
    return mjws.load_robot(name)


@pytest.mark.parametrize("name", ROBOTS)
def test_jacobian_equals_mujoco(name: str) -> None:
    robot = make(name)
    q = random_q(robot, 40, 3)
    np.testing.assert_allclose(robot.jacobian(q), mujoco_jacobians(robot, q, "attachment_site"), rtol=0, atol=1e-9)
    for k in (1, robot.n_joints // 2, robot.n_joints):
        J = robot.jacobian(q[:10], frame=k)
        np.testing.assert_allclose(J, mujoco_jacobians(robot, q[:10], f"frame{k}"), rtol=0, atol=1e-9)


def _vee(S: np.ndarray) -> np.ndarray:
    return np.stack([S[..., 2, 1], S[..., 0, 2], S[..., 1, 0]], axis=-1)


@pytest.mark.parametrize("name", ["wam7", "ur5e", "panda", "gen3", "extras-3"])
def test_jacobian_equals_finite_differences(name: str) -> None:
    robot = make(name)
    q = random_q(robot, 20, 5)
    J = robot.jacobian(q)
    h = 1e-6
    for k in range(robot.dof):
        e = np.zeros(robot.dof)
        e[k] = h
        Tp, Tm = robot.fk(q + e), robot.fk(q - e)
        np.testing.assert_allclose(J[:, :3, k], (Tp[:, :3, 3] - Tm[:, :3, 3]) / (2 * h), rtol=0, atol=1e-7)
        dR = Tp[:, :3, :3] @ np.swapaxes(Tm[:, :3, :3], 1, 2)  # exp(2h·[ω]×), to first order
        np.testing.assert_allclose(J[:, 3:, k], _vee(dR - np.swapaxes(dR, 1, 2)) / (4 * h), rtol=0, atol=1e-7)


def test_jacobian_shapes_and_frames() -> None:
    robot = mjws.load_robot("wam7")
    q = np.zeros(7)
    assert robot.jacobian(q).shape == (6, 7) and robot.jacobian(np.zeros((3, 7))).shape == (3, 6, 7)
    J3 = robot.jacobian(q, frame=3)
    assert np.all(J3[:, 3:] == 0.0) and np.any(J3[:, :3] != 0.0)  # joints after frame 3 do not move it
    with pytest.raises(mjws.ArgumentError, match="frame must be None"):
        robot.jacobian(q, frame=8)
