"""The primitive solids each body is drawn and collided with: capsules between DH origins, joint housings.

The same solids give the estimated inertias (:mod:`mjws.formats.mjcf.inertia`), the contact
exclusions (:mod:`mjws.formats.mjcf.contacts`) and the geoms the writer adds.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from mjws._types import ArrayF
from mjws.formats.mjcf.layout import child_origin

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["LinkGeometry", "Solid", "base_radius", "base_solids", "link_geometry", "link_solids", "shape"]

#: ``(kind, size, where)``: a ``"capsule"`` (``where`` = fromto) or a z-aligned ``"cylinder"`` (``where`` = centre).
Solid = tuple[str, list[float], list[float]]


@dataclass(frozen=True)
class LinkGeometry:
    """Primitive solids of one body, in the body's frame [m].

    Attributes:
        segments: Capsules as ``(start, end)`` points between consecutive DH origins.
        radius: Capsule radius.
        housing: Radius and half-length of the joint-housing cylinder along local z.
    """

    segments: tuple[tuple[ArrayF, ArrayF], ...]
    radius: float
    housing: tuple[float, float]


def _radius(robot: Robot, i: int) -> float:
    """Link radius: 4.5 % of the reach bound at the base, tapering to 60 % of that at the tool."""
    base = min(0.08, max(0.015, 0.045 * robot.reach_bound()))
    return base * (1.0 - 0.4 * i / max(1, robot.n_joints))


def link_geometry(robot: Robot, i: int) -> LinkGeometry:
    """The solids of joint row ``i``'s body: a z-step along the joint axis, then the step to the next origin.

    A prismatic link also gets the rod it slides on: along its axis, back to the parent's joint at
    every extension in the limits (it protrudes behind the joint when retracted, like a boom).
    """
    r = _radius(robot, i)
    joint = robot.joints[i]
    knee = np.array([0.0, 0.0, joint.post_length])
    points = [np.zeros(3), knee, child_origin(robot, i)]
    segs = [(a, b) for a, b in itertools.pairwise(points) if float(np.linalg.norm(b - a)) > 1e-6]
    if joint.type == "prismatic":
        # The parent's joint point sits at z = -direction·q in this (moving) body.
        lo, hi = (robot.locked[i],) * 2 if i in robot.locked else joint.limits
        ends = (-joint.direction * lo, -joint.direction * hi)
        z0, z1 = min(*ends, 0.0), max(*ends, 0.0)
        if z1 - z0 > 1e-6:
            segs.insert(0, (np.array([0.0, 0.0, z0]), np.array([0.0, 0.0, z1])))
    return LinkGeometry(tuple(segs), r, (1.25 * r, 1.1 * r))


def link_solids(robot: Robot, i: int) -> list[Solid]:
    """Joint row ``i``'s body's housing cylinder and capsules."""
    g = link_geometry(robot, i)
    out: list[Solid] = [("cylinder", [g.housing[0], g.housing[1], 0.0], [0.0, 0.0, 0.0])]
    out += [("capsule", [g.radius, 0.0, 0.0], [*a, *b]) for a, b in g.segments]
    return out


def base_radius(robot: Robot) -> float:
    """Radius of the base column [m] (the mounting plate is 1.2 times wider)."""
    return 1.3 * _radius(robot, 0)


def base_solids(robot: Robot) -> list[Solid]:
    """The mounting plate, and a column (or a capsule) up to DH frame 0."""
    r = base_radius(robot)
    h = max(0.02, 0.25 * r)
    out: list[Solid] = [("cylinder", [1.2 * r, h / 2, 0.0], [0.0, 0.0, h / 2])]
    top = robot.base[:3, 3]
    if float(np.linalg.norm(top[:2])) < 1e-9 and top[2] > h:  # a column up to a raised DH frame 0
        out.append(("cylinder", [r, (top[2] - h) / 2, 0.0], [0.0, 0.0, (top[2] + h) / 2]))
    elif float(np.linalg.norm(top)) > 1e-6:
        out.append(("capsule", [r, 0.0, 0.0], [0.0, 0.0, 0.0, *top]))
    return out


def shape(g: mujoco.MjsGeom, kind: str, size: list[float], where: list[float]) -> mujoco.MjsGeom:
    """Makes ``g`` a capsule (``where`` = fromto) or a z-aligned cylinder (``where`` = centre)."""
    g.size = size
    if kind == "capsule":
        g.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        g.fromto = where
    else:
        g.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        g.pos = where
    return g
