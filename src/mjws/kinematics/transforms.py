"""Homogeneous transforms: DH rows, URDF roll-pitch-yaw, quaternions.

All functions take and return float64 numpy arrays. Batched functions work on the
last axes (``(..., 4, 4)``) and broadcast over leading ones.
"""

from __future__ import annotations

import mujoco
import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.errors import ArgumentError, ArgumentTypeError

__all__ = [
    "check_poses",
    "matrix_to_quat",
    "matrix_to_rpy",
    "quat_to_matrix",
    "rot_x",
    "rot_z",
    "rotation_angle_between",
    "rpy_to_matrix",
    "trans",
    "xyz_rpy_to_transform",
]


def rot_z(theta: npt.ArrayLike) -> ArrayF:
    """Rotation about z by ``theta`` [rad], as ``(..., 4, 4)`` transforms."""
    t = np.asarray(theta, dtype=np.float64)
    out = np.zeros((*t.shape, 4, 4))
    c, s = np.cos(t), np.sin(t)
    out[..., 0, 0] = c
    out[..., 0, 1] = -s
    out[..., 1, 0] = s
    out[..., 1, 1] = c
    out[..., 2, 2] = 1.0
    out[..., 3, 3] = 1.0
    return out


def rot_x(alpha: npt.ArrayLike) -> ArrayF:
    """Rotation about x by ``alpha`` [rad], as ``(..., 4, 4)`` transforms."""
    t = np.asarray(alpha, dtype=np.float64)
    out = np.zeros((*t.shape, 4, 4))
    c, s = np.cos(t), np.sin(t)
    out[..., 0, 0] = 1.0
    out[..., 1, 1] = c
    out[..., 1, 2] = -s
    out[..., 2, 1] = s
    out[..., 2, 2] = c
    out[..., 3, 3] = 1.0
    return out


def trans(x: npt.ArrayLike = 0.0, y: npt.ArrayLike = 0.0, z: npt.ArrayLike = 0.0) -> ArrayF:
    """Pure translation [m], as ``(..., 4, 4)`` transforms (arguments broadcast)."""
    xb, yb, zb = np.broadcast_arrays(
        np.asarray(x, dtype=np.float64),
        np.asarray(y, dtype=np.float64),
        np.asarray(z, dtype=np.float64),
    )
    out = np.zeros((*xb.shape, 4, 4))
    out[..., 0, 0] = out[..., 1, 1] = out[..., 2, 2] = out[..., 3, 3] = 1.0
    out[..., 0, 3] = xb
    out[..., 1, 3] = yb
    out[..., 2, 3] = zb
    return out


def rpy_to_matrix(rpy: npt.ArrayLike) -> ArrayF:
    """URDF roll-pitch-yaw [rad] to a 3×3 rotation, ``R = Rz(yaw) · Ry(pitch) · Rx(roll)``."""
    roll, pitch, yaw = (float(v) for v in np.asarray(rpy, dtype=np.float64).reshape(3))
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def matrix_to_rpy(R: npt.ArrayLike) -> ArrayF:
    """A 3×3 rotation to URDF roll-pitch-yaw [rad] (the inverse of :func:`rpy_to_matrix`, pitch in [-π/2, π/2]).

    Full precision at and near gimbal lock (pitch = ±π/2): yaw is taken from the first column,
    then roll and pitch from ``Rz(-yaw)·R = Ry(pitch)·Rx(roll)``, whose entries are well
    conditioned there. (Roll from ``m[2, 1], m[2, 2]``, both of size cos(pitch), would lose
    relative precision 1e-16 / cos(pitch): 1e-8 rad at 1e-8 from gimbal lock.) At gimbal lock
    itself only roll − yaw is defined; yaw is 0 and roll carries it. ``rpy_to_matrix`` of the
    result equals ``R`` to rounding (~1e-16) everywhere.
    """
    m = np.asarray(R, dtype=np.float64)[:3, :3]
    yaw = float(np.arctan2(m[1, 0], m[0, 0]))  # atan2(0, 0) = 0 at gimbal lock
    cy, sy = np.cos(yaw), np.sin(yaw)
    r = np.array([[cy, sy, 0.0], [-sy, cy, 0.0], [0.0, 0.0, 1.0]]) @ m  # Ry(pitch)·Rx(roll)
    return np.array([np.arctan2(-r[1, 2], r[1, 1]), np.arctan2(-r[2, 0], r[0, 0]), yaw])


def xyz_rpy_to_transform(xyz: npt.ArrayLike, rpy: npt.ArrayLike) -> ArrayF:
    """A 4×4 transform from a translation [m] and URDF roll-pitch-yaw [rad]."""
    out = np.eye(4)
    out[:3, :3] = rpy_to_matrix(rpy)
    out[:3, 3] = np.asarray(xyz, dtype=np.float64).reshape(3)
    return out


def quat_to_matrix(quat: npt.ArrayLike) -> ArrayF:
    """A unit quaternion ``(w, x, y, z)`` (MuJoCo order) to a 3×3 rotation, by MuJoCo's ``mju_quat2Mat``."""
    flat = np.zeros(9)
    mujoco.mju_quat2Mat(flat, np.ascontiguousarray(quat, dtype=np.float64).reshape(4))
    return flat.reshape(3, 3)


def matrix_to_quat(R: npt.ArrayLike) -> ArrayF:
    """A 3×3 rotation to a unit quaternion ``(w, x, y, z)`` with ``w >= 0`` (MuJoCo order).

    Uses Shepperd's method: the largest of the four candidates is computed from
    the diagonal, which keeps full precision for every rotation.
    """
    m = np.asarray(R, dtype=np.float64)[:3, :3]
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    cands = (tr, m[0, 0], m[1, 1], m[2, 2])
    k = int(np.argmax(cands))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif k == 1:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif k == 2:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    quat = np.array(q)
    quat /= np.linalg.norm(quat)
    return -quat if quat[0] < 0 else quat


def rotation_angle_between(Ra: npt.ArrayLike, Rb: npt.ArrayLike) -> ArrayF:
    """Angle [rad] of ``Ra^T Rb`` for ``(..., 3, 3)`` rotations; accurate at every angle.

    Below π/2 it is ``2·asin(‖Ra − Rb‖_F / √8)``, which, unlike ``acos`` of the trace, keeps
    full relative precision for tiny angles (what a 1e-15 rad cross-check needs). Above, where
    that ``asin`` nears its infinite slope at π, it is ``atan2(sin θ, cos θ)`` from the skew part
    and the trace of ``Ra^T Rb``, which keeps full absolute precision up to π.
    """
    a = np.asarray(Ra, dtype=np.float64)[..., :3, :3]
    b = np.asarray(Rb, dtype=np.float64)[..., :3, :3]
    fro = np.sqrt(np.sum((a - b) ** 2, axis=(-2, -1)))
    small = 2.0 * np.arcsin(np.minimum(fro / np.sqrt(8.0), 1.0))
    R = np.swapaxes(a, -1, -2) @ b
    skew = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], axis=-1)
    large = np.arctan2(0.5 * np.linalg.norm(skew, axis=-1), 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0))
    return np.where(small < np.pi / 2, small, large)


def check_poses(T: npt.ArrayLike, name: str = "T") -> tuple[ArrayF, bool]:
    """``T`` as ``(N, 4, 4)`` float64 poses, and whether it was one ``(4, 4)`` pose (the caller then drops
    the batch axis of its answer: one pose in, one answer out, as :meth:`Robot.fk` does).

    Raises:
        ArgumentTypeError: Not an array of numbers (complex ones included).
        ArgumentError: Not ``(4, 4)`` or ``(N, 4, 4)``; not finite; a rotation part not orthonormal
            (within 1e-6) or a last row not ``[0, 0, 0, 1]``.
    """
    try:
        raw = np.asarray(T)
        if raw.dtype.kind == "c":
            raise TypeError
        a = raw.astype(np.float64)
    except (TypeError, ValueError):
        raise ArgumentTypeError(f"{name} must be an array of real numbers, got {type(T).__name__}") from None
    if a.ndim not in (2, 3) or a.shape[-2:] != (4, 4):
        raise ArgumentError(f"{name} must be a (4, 4) pose or (N, 4, 4) poses, got shape {a.shape}")
    single = a.ndim == 2
    a = a.reshape(-1, 4, 4)
    if a.size and not np.isfinite(a).all():
        n = int(np.argmax(~np.isfinite(a).all(axis=(1, 2))))
        raise ArgumentError(f"{name} must be finite; pose {n} is not" if not single else f"{name} must be finite")
    R = a[:, :3, :3]
    if a.size and (
        np.abs(R @ np.swapaxes(R, 1, 2) - np.eye(3)).max() > 1e-6
        or np.linalg.det(R).min() < 0
        or np.abs(a[:, 3] - [0.0, 0.0, 0.0, 1.0]).max() > 0
    ):
        raise ArgumentError(
            f"{name}'s rotation part must be a rotation (orthonormal within 1e-6, determinant +1) and its last "
            "row [0, 0, 0, 1]"
        )
    return a, single
