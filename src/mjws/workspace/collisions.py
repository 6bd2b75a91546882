"""Collision-aware workspace: configurations whose generated model has a contact are rejected.

Contacts are those of the scene: between links that the model does not exclude (not
neighbours, not structurally touching) and between links and the floor. MuJoCo's
collision detection runs batched over all threads (:class:`mujoco.batch.Batch`,
``forward`` to the position stage, which includes collision detection).
"""

from __future__ import annotations

from typing import Any

import mujoco
import mujoco.batch
import numpy as np

from mjws.formats.mjcf import compile_model
from mjws.jit.streams import draw_configurations
from mjws.kinematics.robot import Robot
from mjws.workspace.grid import grid_geometry

__all__ = ["collision_free", "in_collision"]

_CHUNK = 16384


def in_collision(robot: Robot, q: np.ndarray, *, model: mujoco.MjModel | None = None, nthread: int = 0) -> np.ndarray:
    """``(N,)`` bools: does configuration ``q[i]`` (``(N, dof)``) have any contact in the scene?"""
    model = compile_model(robot) if model is None else model
    q = robot.check_q(q).reshape(-1, robot.dof)
    out = np.zeros(len(q), dtype=bool)
    if not len(q):
        return out
    nsim = min(_CHUNK, len(q))
    batch = mujoco.batch.Batch(model, nsim=nsim, nthread=nthread)
    qpos = batch.bind("qpos")
    ncon = batch.bind("ncon")
    for c0 in range(0, len(q), nsim):
        n = min(nsim, len(q) - c0)
        qpos[:n] = q[c0 : c0 + n]
        batch.forward(np.arange(n), stage=mujoco.mjtStage.mjSTAGE_POS)
        out[c0 : c0 + n] = np.asarray(ncon[:n]).reshape(n) > 0
    return out


def collision_free(robot: Robot, *, seed: int, voxel: float, frame: int | None, samples: int) -> dict[str, Any]:
    """Free and collision-free volume of ``samples`` configurations (the workspace stream's first ones).

    Returns:
        ``samples``, ``rejected`` (count), ``rejected_fraction``, ``volume_m3`` (all of these
        samples) and ``free_volume_m3`` (those without contact), on the same ``voxel`` grid.
    """
    q = draw_configurations(robot, seed, 0, samples)
    hit = in_collision(robot, q)
    p = robot.fk(q, frame=frame)[:, :3, 3]
    keys = grid_geometry(robot, voxel).index(p)  # the same voxels as the fused kernel's

    def volume(mask: np.ndarray) -> float:
        return float(len(np.unique(keys[mask], axis=0))) * voxel**3

    return {
        "samples": int(samples),
        "rejected": int(hit.sum()),
        "rejected_fraction": float(hit.mean()),
        "volume_m3": volume(np.ones(len(q), dtype=bool)),
        "free_volume_m3": volume(~hit),
    }
