"""Position-servo gains and armature for each moving joint, chosen from the model's own mechanics."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from mjws.jit.streams import random_configurations

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["TIMESTEP", "Servo", "servos"]

TIMESTEP = 0.002  # [s] of the generated models


@dataclass(frozen=True)
class Servo:
    """Position-servo parameters of one moving joint (SI: N·m/rad or N/m, N·m·s/rad or N·s/m, kg·m² or kg)."""

    kp: float
    kd: float
    armature: float
    effort: float | None


def servos(robot: Robot, spec: mujoco.MjSpec) -> list[Servo]:
    """Gains for each moving joint: the spec's, or chosen from the model (``spec``, no actuators yet).

    From 256 seeded configurations inside the limits: ``kp`` holds the worst gravity
    torque within 0.01 rad and gives at least 2 Hz at the largest joint inertia seen;
    ``kd`` damps critically at that inertia; armature keeps each servo's period above 25
    time steps at the smallest inertia (``ω·dt ≤ 0.25``) so that the integrator stays
    stable. Spec values of kp, kd and effort win.
    """
    model = spec.compile()
    data = mujoco.MjData(model)
    qs = random_configurations(robot, 256, np.random.default_rng(0))
    tau = np.zeros(robot.dof)
    mdiag = np.full(robot.dof, np.inf)
    mmax = np.zeros(robot.dof)
    M = np.zeros((model.nv, model.nv))
    for q in qs:
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        tau = np.maximum(tau, np.abs(data.qfrc_bias))
        mujoco.mj_fullM(model, data, M)
        mdiag = np.minimum(mdiag, np.diag(M))
        mmax = np.maximum(mmax, np.diag(M))
    out = []
    for k, row in enumerate(robot.free):
        dyn = robot.dynamics[row]
        kp = dyn.kp if dyn.kp is not None else float(max(tau[k] / 0.01, mmax[k] * (2 * math.pi * 2.0) ** 2, 1.0))
        armature = max(0.0, kp * (TIMESTEP / 0.25) ** 2 - mdiag[k])
        kd = dyn.kd if dyn.kd is not None else 2.0 * math.sqrt(kp * (mmax[k] + armature))
        out.append(Servo(kp=kp, kd=kd, armature=armature, effort=dyn.effort))
    return out
