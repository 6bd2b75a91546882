"""Inverse kinematics: damped least squares on the analytic Jacobian, batched, with seeded restarts.

For each target pose ``T`` (mounting frame) the solver iterates ``Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e`` on
the compiled :meth:`Robot.jacobian`, ``e`` the position error and the rotation error (the rotation
vector of ``R_target · Rᵀ``, its rows weighted by :data:`ROT_WEIGHT_M` so that one radian counts as
that many metres), each step clipped to :data:`MAX_STEP` and the joints to their limits (continuous
joints wrap). Targets not solved from the first start (``q0``, default ``home``) are retried from
seeded random configurations inside the limits; the best attempt is kept. Targets are solved in
batches of :data:`CHUNK` (bounded memory, whatever their number): each iteration is one compiled
``fk`` and ``jacobian`` call over the batch (without per-call argument checks: the joints are kept inside
their limits), one compiled loop for the rotation errors (the numpy reference is :func:`_rotation_vector`)
and one batched 6×6 solve. The restarts of the targets still
unsolved run in rounds of 1, 2, 4, … attempts each, taken in order as if one by one.

Restart ``r`` of target ``i`` starts from sample ``i·restarts + r`` of a uniform stream of the seed
(:func:`mjws.jit.streams.configurations_at`), and each target's iterations use only its own rows: a
target's answer does not depend on the others in its batch, on the batch size, or on how a caller splits
the targets (``index_offset``: the index of ``T[0]`` in the whole).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.core.limits import MAX_SAMPLES, check_int, check_positive, check_seed
from mjws.errors import ArgumentError
from mjws.formats.load import as_robot
from mjws.jit.kernels import fk_compiled, jacobian_compiled
from mjws.jit.runtime import module_kernel
from mjws.jit.streams import configurations_at, splitmix_key
from mjws.kinematics.transforms import check_poses

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["CHUNK", "IKResult", "solve_ik"]

CHUNK = 4096  # targets per batch: ~2 MB of Jacobians and solves for 7 joints
_ROUND_ROWS = 1 << 16  # attempts solved together in a round of restarts (~22 MB for 7 joints)
_RESTART_SALT = 0x1D0F_5EED  # the restart stream's key is splitmix_key(seed ^ salt), apart from the samplers'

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


def _descend(robot: Robot, q: ArrayF, tgt: ArrayF, position_only: bool, max_iter: int, lo: ArrayF, hi: ArrayF,
             wrap: npt.NDArray[np.bool_], done: tuple[float, float]) -> tuple[ArrayF, ArrayF, ArrayF]:  # fmt: skip
    """Up to ``max_iter`` damped least-squares steps from ``q`` towards ``tgt``, row by row; a row stops once
    its errors are within ``done`` (position, rotation: a millionth of the tolerances). The final q,
    position and rotation errors."""
    weight = np.array([1.0, 1.0, 1.0, ROT_WEIGHT_M, ROT_WEIGHT_M, ROT_WEIGHT_M])
    q = q.copy()
    act = np.arange(len(q))  # the rows still moving
    for _ in range(max_iter):
        dp, w, pos = _errors(robot, q[act], tgt[act], position_only)
        moving = ~((pos <= done[0]) & (np.linalg.norm(w, axis=1) <= done[1]))
        act, dp, w = act[moving], dp[moving], w[moving]
        if not len(act):
            break
        qa = q[act]
        e = np.concatenate([dp, w * ROT_WEIGHT_M], axis=1)
        J = jacobian_compiled(robot, qa, None) * weight[None, :, None]
        if position_only:
            e, J = e[:, :3], J[:, :3]
        A = J @ np.swapaxes(J, 1, 2) + DAMPING**2 * np.eye(e.shape[1])
        dq = np.einsum("nij,ni->nj", J, np.linalg.solve(A, e[..., None])[..., 0])
        dq *= np.minimum(1.0, MAX_STEP / np.maximum(np.abs(dq).max(axis=1), 1e-300))[:, None]
        qa = qa + dq
        qa[:, wrap] = lo[wrap] + np.mod(qa[:, wrap] - lo[wrap], 2.0 * math.pi)
        q[act] = np.clip(qa, lo, hi)
    dp, w, pos = _errors(robot, q, tgt, position_only)
    return q, pos, np.linalg.norm(w, axis=1)


_ROTATION_SOURCE = """# generated by mjws.dexterity.ik (version 1); do not edit
import math
import numba
import numpy as np


@numba.njit(nogil=True, cache=True, boundscheck=False)
def rotation_error(target, T, out):
    # out[n] = the rotation vector of target[n]·T[n]ᵀ (3×3 parts): _quat_batch and _rotation_vector per row
    m = np.empty((3, 3))
    q = np.empty(4)
    for n in range(T.shape[0]):
        for i in range(3):
            for j in range(3):
                m[i, j] = target[n, i, 0] * T[n, j, 0] + target[n, i, 1] * T[n, j, 1] + target[n, i, 2] * T[n, j, 2]
        tr = m[0, 0] + m[1, 1] + m[2, 2]
        case = 0
        best = tr
        for k in range(3):
            if m[k, k] > best:
                best = m[k, k]
                case = k + 1
        if case == 0:
            s = 2.0 * math.sqrt(1.0 + tr)
            q[0] = 0.25 * s
            q[1] = (m[2, 1] - m[1, 2]) / s
            q[2] = (m[0, 2] - m[2, 0]) / s
            q[3] = (m[1, 0] - m[0, 1]) / s
        else:
            i = case - 1
            j = (i + 1) % 3
            k = (i + 2) % 3
            s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
            q[0] = (m[k, j] - m[j, k]) / s
            q[1 + i] = 0.25 * s
            q[1 + j] = (m[j, i] + m[i, j]) / s
            q[1 + k] = (m[k, i] + m[i, k]) / s
        norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
        sign = -1.0 if q[0] / norm < 0 else 1.0
        w = sign * q[0] / norm
        vx = sign * q[1] / norm
        vy = sign * q[2] / norm
        vz = sign * q[3] / norm
        nv = math.sqrt(vx * vx + vy * vy + vz * vz)
        scale = 2.0 * math.atan2(nv, w) / nv if nv > 1e-15 else 2.0
        out[n, 0] = vx * scale
        out[n, 1] = vy * scale
        out[n, 2] = vz * scale
"""


def _errors(robot: Robot, q: ArrayF, target: ArrayF, position_only: bool) -> tuple[ArrayF, ArrayF, ArrayF]:
    T = fk_compiled(robot, q, None)  # q is inside the limits already: no argument checks per iteration
    dp = target[:, :3, 3] - T[:, :3, 3]
    if position_only:
        return dp, np.zeros_like(dp), np.linalg.norm(dp, axis=1)
    w = np.empty_like(dp)
    module_kernel(_ROTATION_SOURCE, "rotation_error")(np.ascontiguousarray(target), T, w)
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
    index_offset: int = 0,
    progress: Callable[[int, int], None] | None = None,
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
        index_offset: The index of ``T[0]`` among all targets, where a caller solves them in parts
            (its restarts then are those of the whole; see the module doc).
        progress: Called as ``progress(done, total)`` after each batch of :data:`CHUNK` targets.

    Returns:
        :class:`IKResult` (batched arrays; for a single ``(4, 4)`` target, its arrays have no batch axis).
    """
    robot = as_robot(robot)
    target = _check(robot, T, pos_tol, rot_tol, restarts, max_iter)
    seed = check_seed(seed)
    index_offset = check_int(index_offset, "index_offset", low=0, high=MAX_SAMPLES)
    single = np.asarray(T).ndim == 2
    n = len(target)
    first = robot.home if q0 is None else robot.check_q(q0)
    if first.ndim == 2 and len(first) != n:
        shapes = f"({robot.dof},) or ({n}, {robot.dof})"
        raise ArgumentError(f"q0 must have shape {shapes} for {n} targets, got {first.shape}")
    start = np.broadcast_to(first, (n, robot.dof))
    out = IKResult(np.zeros((n, robot.dof)), np.zeros(n), np.zeros(n), np.zeros(n, dtype=bool),
                   np.zeros(n, dtype=np.int64))  # fmt: skip
    key = splitmix_key(seed ^ _RESTART_SALT)
    for c0 in range(0, n, CHUNK):
        part = _solve(robot, target[c0 : c0 + CHUNK], start[c0 : c0 + CHUNK], index_offset + c0, key,
                      position_only, pos_tol, rot_tol, restarts, max_iter)  # fmt: skip
        for name in ("q", "pos_err_m", "rot_err_rad", "success", "restarts"):
            getattr(out, name)[c0 : c0 + CHUNK] = getattr(part, name)
        if progress is not None:
            progress(min(n, c0 + CHUNK), n)
    if single:
        return IKResult(out.q[0], out.pos_err_m[0], out.rot_err_rad[0], out.success[0], out.restarts[0])
    return out


def _solve(
    robot: Robot,
    target: ArrayF,
    start: ArrayF,
    first_index: int,
    key: int,
    position_only: bool,
    pos_tol: float,
    rot_tol: float,
    restarts: int,
    max_iter: int,
) -> IKResult:
    """One batch of targets (see :func:`solve_ik`); ``first_index``: the global index of ``target[0]``."""
    n = len(target)
    lo, hi = robot.limits.T
    wrap = np.array([robot.joints[i].continuous for i in robot.free])
    best_q, best_cost = start.copy(), np.full(n, np.inf)
    best_pos, best_rot = np.full(n, np.inf), np.full(n, np.inf)
    used = np.zeros(n, dtype=np.int64)
    todo = np.arange(n)
    done = (1e-6 * pos_tol, 1e-6 * rot_tol)  # a row this close has nothing left to gain from iterating
    attempt, group = 0, 1
    while attempt <= restarts and len(todo):
        # Attempts attempt … attempt + group - 1 of every unsolved target at once (restarts double: few
        # rounds however many restarts), then taken in order as if one by one: each attempt depends only on
        # its target and number, so the answers are the sequential ones.
        group = max(1, min(group, _ROUND_ROWS // len(todo)))  # bounded work arrays (the answers do not change)
        ks = np.arange(attempt, min(attempt + group, restarts + 1))
        tk, kk = np.repeat(todo, len(ks)), np.tile(ks, len(todo))
        q0 = np.where((kk == 0)[:, None], np.clip(start[tk], lo, hi), 0.0)
        rs = kk > 0
        if rs.any():
            q0[rs] = configurations_at(robot, key, (first_index + tk[rs]) * restarts + (kk[rs] - 1))
        q, pos, rot = _descend(robot, q0, target[tk], position_only, max_iter, lo, hi, wrap, done)
        cost = pos + ROT_WEIGHT_M * rot
        for m in range(len(ks)):
            sel = np.arange(len(todo)) * len(ks) + m
            live = ~((best_pos[todo] <= pos_tol) & (best_rot[todo] <= rot_tol))  # not solved by an earlier one
            idx, sel = todo[live], sel[live]
            used[idx] += int(ks[m] > 0)
            better = cost[sel] < best_cost[idx]
            i, s = idx[better], sel[better]
            best_q[i], best_cost[i], best_pos[i], best_rot[i] = q[s], cost[s], pos[s], rot[s]
        todo = todo[~((best_pos[todo] <= pos_tol) & (best_rot[todo] <= rot_tol))]
        attempt, group = attempt + len(ks), 2 * group
    success = (best_pos <= pos_tol) & (best_rot <= rot_tol)
    return IKResult(best_q, best_pos, best_rot, success, used)
