"""Inverse kinematics: damped least squares on the analytic Jacobian, batched, with seeded restarts.

For each target pose ``T`` (mounting frame) the solver iterates ``Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e`` on
the compiled :meth:`Robot.jacobian`, ``e`` the position error and the rotation error (the rotation
vector of ``R_target · Rᵀ``, its rows weighted by :data:`ROT_WEIGHT_M` so that one radian counts as
that many metres), each step clipped to :data:`MAX_STEP` and the joints to their limits (continuous
joints wrap). Targets not solved from the first start (``q0``, default ``home``) are retried from
seeded random configurations inside the limits; the best attempt is kept. Every target is solved at
once: each iteration is one compiled ``fk`` and ``jacobian`` call over the batch and one batched 6×6
solve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.core.limits import check_int, check_positive, check_seed
from mjws.errors import ArgumentError
from mjws.formats.load import as_robot
from mjws.jit.streams import random_configurations
from mjws.kinematics.transforms import check_poses

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["IKResult", "solve_ik"]

ROT_WEIGHT_M = 0.1  # [m per rad]: a characteristic length that makes rotation rows commensurate
MAX_STEP = 0.3  # [rad or m] per joint per iteration
DAMPING = 1e-2  # λ [m]


@dataclass(frozen=True)
class IKResult:
    """Solutions for a batch of targets (scalars and ``(dof,)`` for a single ``(4, 4)`` target).

    Attributes:
        q: ``(N, dof)`` joint values [rad or m], inside the limits.
        pos_err_m: ``(N,)`` distance of the reached origin from the target's [m].
        rot_err_rad: ``(N,)`` angle between the reached and the target orientation [rad] (0 if position-only).
        success: ``(N,)`` both errors within the tolerances.
        restarts: ``(N,)`` random restarts used.
    """

    q: ArrayF
    pos_err_m: ArrayF
    rot_err_rad: ArrayF
    success: npt.NDArray[np.bool_]
    restarts: npt.NDArray[np.int64]


def _quat_batch(R: ArrayF) -> ArrayF:
    """``(N, 3, 3)`` rotations → ``(N, 4)`` unit quaternions ``(w, x, y, z)``, ``w ≥ 0`` (Shepperd, vectorised)."""
    m = R
    tr = m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]
    cand = np.stack([tr, m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], axis=1)
    k = np.argmax(cand, axis=1)
    q = np.empty((len(R), 4))
    for case in range(4):
        sel = k == case
        if not np.any(sel):
            continue
        a = m[sel]
        if case == 0:
            s = 2.0 * np.sqrt(1.0 + tr[sel])
            q[sel] = np.stack([0.25 * s, (a[:, 2, 1] - a[:, 1, 2]) / s, (a[:, 0, 2] - a[:, 2, 0]) / s,
                               (a[:, 1, 0] - a[:, 0, 1]) / s], axis=1)  # fmt: skip
        else:
            i = case - 1
            j, m2 = (i + 1) % 3, (i + 2) % 3
            s = 2.0 * np.sqrt(1.0 + a[:, i, i] - a[:, j, j] - a[:, m2, m2])
            out = np.empty((len(a), 4))
            out[:, 0] = (a[:, m2, j] - a[:, j, m2]) / s
            out[:, 1 + i] = 0.25 * s
            out[:, 1 + j] = (a[:, j, i] + a[:, i, j]) / s
            out[:, 1 + m2] = (a[:, m2, i] + a[:, i, m2]) / s
            q[sel] = out
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 0] < 0] *= -1.0
    return q


def _rotation_vector(R: ArrayF) -> ArrayF:
    """``(N, 3)`` rotation vectors (axis · angle, angle in [0, π]) of ``(N, 3, 3)`` rotations."""
    q = _quat_batch(R)
    v = q[:, 1:]
    n = np.linalg.norm(v, axis=1)
    angle = 2.0 * np.arctan2(n, q[:, 0])
    scale = np.where(n > 1e-15, angle / np.maximum(n, 1e-300), 2.0)  # small angles: ≈ 2·v
    return v * scale[:, None]


def _errors(robot: Robot, q: ArrayF, target: ArrayF, position_only: bool) -> tuple[ArrayF, ArrayF, ArrayF]:
    T = robot.fk(q)
    dp = target[:, :3, 3] - T[:, :3, 3]
    if position_only:
        return dp, np.zeros_like(dp), np.linalg.norm(dp, axis=1)
    w = _rotation_vector(target[:, :3, :3] @ np.swapaxes(T[:, :3, :3], 1, 2))
    return dp, w, np.linalg.norm(dp, axis=1)


def _check(robot: Robot, T: npt.ArrayLike, pos_tol: float, rot_tol: float, restarts: int, max_iter: int) -> ArrayF:
    target, _ = check_poses(T)
    for name, v in (("pos_tol", pos_tol), ("rot_tol", rot_tol)):
        check_positive(v, name)
    check_int(restarts, "restarts", low=0, high=100_000)
    check_int(max_iter, "max_iter", low=0, high=1_000_000)
    return target


def solve_ik(
    robot: Robot,
    T: npt.ArrayLike,
    *,
    q0: npt.ArrayLike | None = None,
    position_only: bool = False,
    pos_tol: float = 1e-3,
    rot_tol: float = math.radians(1.0),
    restarts: int = 32,
    max_iter: int = 100,
    seed: int = 0,
) -> IKResult:
    """Joint values that put the tool at ``T``.

    Args:
        robot: The robot.
        T: ``(4, 4)`` or ``(N, 4, 4)`` target poses of the tool, mounting frame [m].
        q0: First start, ``(dof,)`` or ``(N, dof)`` (default: ``home``).
        position_only: Match the tool's origin only.
        pos_tol: Success tolerance on position [m] (default 1 mm).
        rot_tol: Success tolerance on orientation [rad] (default 1°).
        restarts: Seeded random restarts for targets not yet solved.
        max_iter: Iterations per start.
        seed: Seed of the restarts.

    Returns:
        :class:`IKResult` (batched arrays; for a single ``(4, 4)`` target, its arrays have no batch axis).
    """
    robot = as_robot(robot)
    target = _check(robot, T, pos_tol, rot_tol, restarts, max_iter)
    seed = check_seed(seed)
    single = np.asarray(T).ndim == 2
    n = len(target)
    lo, hi = robot.limits.T
    wrap = np.array([robot.joints[i].continuous for i in robot.free])
    first = robot.home if q0 is None else robot.check_q(q0)
    if first.ndim == 2 and len(first) != n:
        raise ArgumentError(
            f"q0 must have shape ({robot.dof},) or ({n}, {robot.dof}) for {n} targets, got {first.shape}"
        )
    if n == 0:  # no targets, no answers (the batch shapes kept)
        return IKResult(np.zeros((0, robot.dof)), np.zeros(0), np.zeros(0), np.zeros(0, dtype=bool),
                        np.zeros(0, dtype=np.int64))  # fmt: skip
    start = np.broadcast_to(first, (n, robot.dof)).copy()
    best_q, best_cost = start.copy(), np.full(n, np.inf)
    best_pos, best_rot = np.full(n, np.inf), np.full(n, np.inf)
    used = np.zeros(n, dtype=np.int64)
    rng = np.random.default_rng(seed)
    todo = np.arange(n)
    weight = np.array([1.0, 1.0, 1.0, ROT_WEIGHT_M, ROT_WEIGHT_M, ROT_WEIGHT_M])
    for attempt in range(restarts + 1):
        if attempt:
            start = random_configurations(robot, len(todo), rng)
            used[todo] += 1
        q = np.clip(start[: len(todo)] if attempt else start[todo], lo, hi)
        tgt = target[todo]
        for _ in range(max_iter):
            dp, w, pos = _errors(robot, q, tgt, position_only)
            e = np.concatenate([dp, w * ROT_WEIGHT_M], axis=1)
            J = robot.jacobian(q) * weight[None, :, None]
            if position_only:
                e, J = e[:, :3], J[:, :3]
            A = J @ np.swapaxes(J, 1, 2) + DAMPING**2 * np.eye(e.shape[1])
            dq = np.einsum("nij,ni->nj", J, np.linalg.solve(A, e[..., None])[..., 0])
            dq *= np.minimum(1.0, MAX_STEP / np.maximum(np.abs(dq).max(axis=1), 1e-300))[:, None]
            q = q + dq
            q[:, wrap] = lo[wrap] + np.mod(q[:, wrap] - lo[wrap], 2.0 * math.pi)
            q = np.clip(q, lo, hi)
        dp, w, pos = _errors(robot, q, tgt, position_only)
        rot = np.linalg.norm(w, axis=1)
        cost = pos + ROT_WEIGHT_M * rot
        better = cost < best_cost[todo]
        idx = todo[better]
        best_q[idx], best_cost[idx], best_pos[idx], best_rot[idx] = q[better], cost[better], pos[better], rot[better]
        todo = todo[~((best_pos[todo] <= pos_tol) & (best_rot[todo] <= rot_tol))]
        if not len(todo):
            break
    success = (best_pos <= pos_tol) & (best_rot <= rot_tol)
    if single:
        return IKResult(best_q[0], best_pos[0], best_rot[0], success[0], used[0])
    return IKResult(best_q, best_pos, best_rot, success, used)
