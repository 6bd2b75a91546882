"""The points and lines reach is measured from: joint 1's axis, the shoulder, the wrist centre.

Vendors and papers measure reach from different places (KUKA: "distance between axis 1 and
the intersection of axes 4 and 5"; Mecademic: "between the wrist centre and the axis of joint
1"); mjws names each reference and measures from all of them (:mod:`mjws.workspace.sampling`):

* **joint 1's axis**: the axis of the first revolute or prismatic row (fixed in the mounting
  frame: nothing moves before it). ``horizontal_reach_m`` is the largest distance from it.
* **the shoulder**: the foot, on joint 2's axis, of the common normal of joints 1 and 2 — the
  intersection where the axes intersect (the WAM's, the Smokie's), a defined point for every
  arm. Where the axes are parallel (or coincide) the common normal is not unique: the foot of
  the perpendicular from joint 1's body origin (DH frame 0 for standard DH) onto joint 2's
  axis is used. It is fixed in the body moved by joint 1, so it turns with joint 1.
  ``shoulder_reach_m`` is the largest distance from it.
* **the wrist centre**, where the last three joint axes meet in one point (a spherical wrist,
  checked at seeded configurations to 1e-9 m): ``wrist_centre_reach_m`` is its largest distance
  from the shoulder, ``wrist_centre_horizontal_reach_m`` from joint 1's axis.

Every point is returned in the coordinates of a DH frame it is fixed in, so the compiled
kernels evaluate it per sample from the chain they already compute.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from mjws._types import ArrayF
from mjws.jit.streams import random_configurations

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["References", "references"]

_PARALLEL = 1e-9  # |sin| of the angle between two axes below which they count as parallel
_MEET = 1e-9  # [m] how close three wrist axes must pass to one point


@dataclass(frozen=True, eq=False)
class References:
    """Where reach is measured from (see the module doc).

    Attributes:
        axis_point: ``(3,)`` a point of joint 1's axis, mounting frame [m].
        axis_dir: ``(3,)`` its unit direction.
        shoulder_frame: The DH frame the shoulder is fixed in (the one after joint 1's row).
        shoulder_local: ``(3,)`` the shoulder in that frame's coordinates [m].
        shoulder_kind: ``"intersecting"``, ``"common normal"``, ``"parallel"`` or ``"one joint"``.
        wrist_frame: The DH frame the wrist centre is fixed in (before the third-to-last joint), or None.
        wrist_local: ``(3,)`` the wrist centre in that frame's coordinates [m], or None.
    """

    axis_point: ArrayF
    axis_dir: ArrayF
    shoulder_frame: int
    shoulder_local: ArrayF
    shoulder_kind: str
    wrist_frame: int | None
    wrist_local: ArrayF | None

    def shoulder(self, robot: Robot, q: ArrayF) -> ArrayF:
        """``(N, 3)`` shoulder positions for configurations ``(N, dof)``, mounting frame [m]."""
        T = robot.fk_reference(np.atleast_2d(q), frame=self.shoulder_frame)
        return T[:, :3, :3] @ self.shoulder_local + T[:, :3, 3]

    def wrist(self, robot: Robot, q: ArrayF) -> ArrayF | None:
        """``(N, 3)`` wrist centres, or None without a spherical wrist."""
        if self.wrist_frame is None or self.wrist_local is None:
            return None
        T = robot.fk_reference(np.atleast_2d(q), frame=self.wrist_frame)
        return T[:, :3, :3] @ self.wrist_local + T[:, :3, 3]


def _axis_in_frame(robot: Robot, row: int) -> tuple[ArrayF, ArrayF]:
    """Joint row ``row``'s axis (point, direction) in DH frame ``row``'s coordinates (the frame before it)."""
    pre, _ = robot.pre_post(row)
    return pre[:3, 3].copy(), pre[:3, 2].copy()


def _common_normal_foot(p1: ArrayF, u1: ArrayF, p2: ArrayF, u2: ArrayF) -> tuple[ArrayF, str]:
    """The foot on line 2 of the common normal of lines ``p1 + t·u1`` and ``p2 + s·u2``."""
    n = np.cross(u1, u2)
    if float(np.linalg.norm(n)) < _PARALLEL:
        # Parallel or coincident: the perpendicular from p1 (joint 1's body origin) onto line 2.
        return p2 + u2 * float((p1 - p2) @ u2), "parallel"
    # Minimise |p1 + t u1 - p2 - s u2|: the 2x2 normal equations.
    w = p1 - p2
    a, b, c = float(u1 @ u1), float(u1 @ u2), float(u2 @ u2)
    d, e = float(u1 @ w), float(u2 @ w)
    s = (a * e - b * d) / (a * c - b * b)
    t = (b * e - c * d) / (a * c - b * b)
    foot = p2 + s * u2
    gap = float(np.linalg.norm(p1 + t * u1 - foot))
    return foot, "intersecting" if gap < _MEET else "common normal"


def references(robot: Robot) -> References:
    """The reach references of ``robot`` (see the module doc)."""
    rows = robot.joint_rows
    r1 = rows[0]
    T1 = robot.fk_reference(robot.home, frame=r1)  # constant: nothing moves before joint 1
    p_local, u_local = _axis_in_frame(robot, r1)
    axis_point = T1[:3, :3] @ p_local + T1[:3, 3]
    axis_dir = T1[:3, :3] @ u_local
    # Work in DH frame r1 + 1 (after joint 1's row): joint 1's axis there is post^-1 of the body's z axis.
    _, post1 = robot.pre_post(r1)
    inv_post = np.asarray(np.linalg.inv(post1), dtype=np.float64)
    p1, u1 = inv_post[:3, 3], inv_post[:3, 2]
    if len(rows) == 1:
        return References(axis_point, axis_dir, r1 + 1, p1.copy(), "one joint", None, None)
    r2 = rows[1]
    # Joint 2's axis in DH frame r2's coordinates, then carried back over the fixed rows between.
    p2, u2 = _axis_in_frame(robot, r2)
    between = np.eye(4)
    for i in range(r1 + 1, r2):
        pre, post = robot.pre_post(i)
        between = between @ pre @ post
    p2 = between[:3, :3] @ p2 + between[:3, 3]
    u2 = between[:3, :3] @ u2
    shoulder, kind = _common_normal_foot(p1, u1, p2, u2)
    wrist_frame, wrist_local = _wrist(robot)
    return References(axis_point, axis_dir, r1 + 1, shoulder, kind, wrist_frame, wrist_local)


def _wrist(robot: Robot) -> tuple[int | None, ArrayF | None]:
    """The spherical wrist's centre, fixed in DH frame (third-to-last joint row), or (None, None)."""
    rows = robot.joint_rows
    if len(rows) < 4:
        return None, None
    last3 = rows[-3:]
    q = np.vstack([robot.home, random_configurations(robot, 4, np.random.default_rng(0))])
    local = None
    for qi in q:
        points, dirs = [], []
        for r in last3:
            T = robot.fk_reference(qi, frame=r)
            p, u = _axis_in_frame(robot, r)
            points.append(T[:3, :3] @ p + T[:3, 3])
            dirs.append(T[:3, :3] @ u)
        # The point nearest to the three lines: sum of (I - u uᵀ)(x - p) = 0.
        A = sum(np.eye(3) - np.outer(u, u) for u in dirs)
        b = sum((np.eye(3) - np.outer(u, u)) @ p for p, u in zip(points, dirs, strict=True))
        if np.linalg.cond(A) > 1e9:  # two axes parallel: no single point
            return None, None
        x = np.linalg.solve(A, b)
        if (
            max(
                float(np.linalg.norm((np.eye(3) - np.outer(u, u)) @ (x - p))) for p, u in zip(points, dirs, strict=True)
            )
            > _MEET
        ):
            return None, None
        T = robot.fk_reference(qi, frame=last3[0])
        here = np.asarray(np.linalg.solve(T[:3, :3], x - T[:3, 3]), dtype=np.float64)
        if local is not None and float(np.linalg.norm(here - local)) > _MEET:
            return None, None
        local = here
    return last3[0], local
