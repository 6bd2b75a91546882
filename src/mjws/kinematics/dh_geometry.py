"""Joint axes as lines → DH frames, by the common-normal construction; frames → DH rows.

The joints' axes at q = 0 are lines ``(point, unit axis)`` in the world. Between consecutive
axes i and i+1 the common normal ``N_i`` gives a direction ``x_i`` (perpendicular to both) and
its feet ``f_i⁻`` on axis i and ``f_i⁺`` on axis i+1. Both conventions are built from the same
normals:

* **standard** — frame 0 on axis 1; frame i (0 < i < n) at ``f_i⁺`` with ``z = `` axis i+1 and
  ``x = x_i``; frame n on axis n;
* **modified** — frame 0 on axis 1 (so ``a_0 = α_0 = 0``); frame i (0 < i < n) at ``f_i⁻`` with
  ``z = `` axis i and ``x = x_i``; frame n on axis n.

``z`` is always the joint's positive axis, so every extracted ``direction`` is +1. The choices
where the geometry leaves freedom, and the degenerate cases:

* **frame 0**: its origin is the foot of the perpendicular from the world origin onto axis 1,
  its x the world x axis made perpendicular to axis 1 (the world y axis where axis 1 is within
  30° of world x): a base of identity where axis 1 is the world z axis.
* **the sign of x_i**: the one within 90° of ``x_(i-1)``, so that offsets stay small and a link
  length may be negative, as vendors write it (UR's ``a2 = -0.425``); exactly at 90° the one
  that makes ``a_i ≥ 0`` (for intersecting axes: along ``z_i × z_(i+1)``, so ``α_i > 0``).
* **intersecting axes** (distance below 1e-12 m): ``x_i`` along their cross product, ``a_i = 0``.
* **parallel axes** (``|z_i × z_(i+1)| < 1e-12``): the common normal is any of a family, so
  ``d`` is not unique. mjws takes the normal through the foot of the previous normal on axis i
  (frame 0's origin for i = 1): ``d_i = 0`` (in both conventions ``d_i`` runs along axis i between
  the normals i-1 and i), the offset
  along the axes carried by the next row whose normal is unique — UR's ``d2 = d3 = 0``, ``d4``.
* **coincident axes** (parallel, within 1e-12 m): ``x_i = x_(i-1)``, ``a_i = 0`` (``α = π`` if
  opposed).
* **prismatic joints**: the line through MuJoCo's anchor along the slide (any parallel line
  would do; a slide has no position, only a direction).
* **frame n**: on axis n at the foot of the perpendicular from the tip's origin, x the tip's x
  made perpendicular to axis n (``x_(n-1)`` where that is within 30° of the axis): a tool that
  is often a pure translation, or the identity.

Every pair of lines has a common normal, so with free base and tool transforms every chain of
hinges and slides has a plain DH row per joint: no fixed rows are needed.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from mjws._types import ArrayF

__all__ = ["Line", "dh_frames", "rows_from_frames"]

PARALLEL = 1e-12  # |z_i × z_(i+1)| below this: parallel axes
RIGHT = 1e-9  # |x_i · x_(i-1)| below this: exactly 90° (the sign rule falls back to a >= 0)
MEET = 1e-12  # [m] distance below this: intersecting (or coincident) axes


@dataclass(frozen=True, eq=False)
class Line:
    """A joint axis at q = 0, in the world: ``point`` [m] (3,), unit ``axis`` (3,), joint kind and name."""

    point: ArrayF
    axis: ArrayF
    kind: str
    name: str


def _unit(v: ArrayF) -> ArrayF:
    return v / np.linalg.norm(v)


def _perp(v: ArrayF, z: ArrayF) -> ArrayF:
    """``v`` made perpendicular to the unit ``z`` and normalised (``v`` must not be near ``z``)."""
    return _unit(v - (v @ z) * z)


def _preferred_x(z: ArrayF, first: ArrayF, second: ArrayF) -> ArrayF:
    """``first`` made perpendicular to ``z``, or ``second`` where ``first`` is within 30° of ``z``."""
    return _perp(first if abs(first @ z) <= math.cos(math.radians(30)) else second, z)


def _frame(origin: ArrayF, x: ArrayF, z: ArrayF) -> ArrayF:
    z = _unit(z)
    x = _perp(x, z)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, origin
    return T


def _normal(p: ArrayF, u: ArrayF, q: ArrayF, v: ArrayF, start: ArrayF, x_prev: ArrayF) -> tuple[ArrayF, ArrayF, ArrayF]:
    """The common normal of line ``(p, u)`` and line ``(q, v)``: ``(x, foot on the first, foot on the second)``.

    ``start`` is the point on the first line that a parallel pair's normal passes through.
    """
    c = np.cross(u, v)
    sin = float(np.linalg.norm(c))
    if sin < PARALLEL:
        w = q - start
        w_perp = w - (w @ v) * v
        if float(np.linalg.norm(w_perp)) < MEET:  # coincident: any x perpendicular to the axis
            return _perp(x_prev, v), start, start
        x = _perp(w_perp, u)
        foot = start + w_perp
        return (-x if x @ x_prev < -RIGHT else x), start, foot
    x = c / sin
    b = float(u @ v)
    w = p - q
    s = (b * (v @ w) - (u @ w)) / (1.0 - b * b)
    t = ((v @ w) - b * (u @ w)) / (1.0 - b * b)
    f1, f2 = p + s * u, q + t * v
    gap = float(x @ (f2 - f1))
    if abs(x @ x_prev) > RIGHT:  # within 90° of the previous x
        x = x if x @ x_prev > 0 else -x
    elif gap < -MEET:  # exactly at 90°: a >= 0
        x = -x
    return x, f1, f2


def dh_frames(lines: list[Line], tip: ArrayF, convention: Literal["standard", "modified"]) -> list[ArrayF]:
    """World poses at q = 0 of DH frames 0…n for the joint ``lines`` and the ``tip`` pose (4×4).

    See the module doc for the construction and its choices.
    """
    n = len(lines)
    u1, p1 = lines[0].axis, lines[0].point
    o0 = p1 - (p1 @ u1) * u1  # foot of the perpendicular from the world origin
    x_prev = _preferred_x(u1, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    frames = [_frame(o0, x_prev, u1)]
    start = o0
    for i in range(n - 1):
        a, b = lines[i], lines[i + 1]
        x, f_minus, f_plus = _normal(a.point, a.axis, b.point, b.axis, start, x_prev)
        if convention == "standard":
            frames.append(_frame(f_plus, x, b.axis))
        else:
            frames.append(_frame(f_minus, x, a.axis))
        x_prev, start = x, f_plus
    last = lines[-1]
    origin = start + ((tip[:3, 3] - start) @ last.axis) * last.axis
    frames.append(_frame(origin, _preferred_x(last.axis, tip[:3, 0], x_prev), last.axis))
    return frames


def rows_from_frames(
    frames: list[ArrayF], convention: Literal["standard", "modified"]
) -> list[tuple[float, float, float, float]]:
    """``(a, alpha, d, theta)`` of each row: the DH decomposition of ``frames[i-1]⁻¹ · frames[i]``.

    Raises:
        RuntimeError: A relative pose is not of the convention's form (a bug in the frames).
    """
    out: list[tuple[float, float, float, float]] = []
    for F0, F1 in itertools.pairwise(frames):
        M = np.linalg.solve(F0, F1)
        R, p = M[:3, :3], M[:3, 3]
        if convention == "standard":  # Rz(θ)·Tz(d)·Tx(a)·Rx(α)
            theta = math.atan2(R[1, 0], R[0, 0])
            alpha = math.atan2(R[2, 1], R[2, 2])
            d = float(p[2])
            a = float(p[0] * math.cos(theta) + p[1] * math.sin(theta))
            check = _rz(theta) @ _tz(d) @ _tx(a) @ _rx(alpha)
        else:  # Rx(α)·Tx(a)·Rz(θ)·Tz(d)
            theta = math.atan2(-R[0, 1], R[0, 0])
            alpha = math.atan2(-R[1, 2], R[2, 2])
            a = float(p[0])
            d = float(-math.sin(alpha) * p[1] + math.cos(alpha) * p[2])
            check = _rx(alpha) @ _tx(a) @ _rz(theta) @ _tz(d)
        scale = 1.0 + float(np.abs(p).max())
        if float(np.abs(check - M).max()) > 1e-11 * scale:
            raise RuntimeError(f"DH frames {len(out)} → {len(out) + 1} are not a {convention} DH row: {M.tolist()}")
        out.append((_clean(a), _clean(alpha), _clean(d), _clean(theta)))
    return out


def _clean(v: float) -> float:
    """Float noise below 1e-15 (m or rad) snapped to 0, and no -0."""
    return 0.0 if abs(v) < 1e-15 else float(v)


def _rz(t: float) -> ArrayF:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _rx(t: float) -> ArrayF:
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _tz(d: float) -> ArrayF:
    T = np.eye(4)
    T[2, 3] = d
    return T


def _tx(a: float) -> ArrayF:
    T = np.eye(4)
    T[0, 3] = a
    return T
