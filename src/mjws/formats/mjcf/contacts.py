"""Which contacts the model excludes: structural ones between neighbouring links, and links on the floor."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from mjws.formats.mjcf.geometry import base_radius, link_geometry
from mjws.jit.streams import random_configurations

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["excluded_pairs", "floor_excluded"]


def excluded_pairs(robot: Robot) -> list[tuple[str, str]]:
    """Body pairs whose contacts are excluded.

    * Bodies joined rigidly or by one joint (neighbours, counting locked links as part of
      their parent). MuJoCo's own parent filter does not apply to a parent welded to the
      world (the base, locked leading links), so these are listed explicitly.
    * Bodies further apart whose solids always touch: the links between them are shorter
      than their housings are wide (a spherical wrist, coincident shoulder axes).
    """
    rows = robot.joint_rows
    names = ["base"] + [f"link{k + 1}" for k in range(len(rows))]
    radius = [1.2 * base_radius(robot)] + [link_geometry(robot, i).housing[0] for i in rows]
    # length[k]: the length of body k's solids (the base's is never summed: chains start after body a)
    length = [0.0] + [sum(float(np.linalg.norm(b - a)) for a, b in link_geometry(robot, i).segments) for i in rows]
    locked = [False] + [i in robot.locked for i in rows]
    pairs = []
    for a in range(len(names)):
        for b in range(a + 1, len(names)):
            rigid_between = all(locked[a + 1 : b])  # body b hangs on body a by joint b alone
            chain = sum(length[a + 1 : b])  # from the end of body a's solids to body b's origin
            if rigid_between or chain < 1.5 * (radius[a] + radius[b]):
                pairs.append((names[a], names[b]))
    return pairs


def floor_excluded(robot: Robot) -> list[str]:
    """Links that touch the floor (the mounting plane z = 0) in every configuration: their joint
    origin does not move and lies within their housing radius of the floor."""
    q = random_configurations(robot, 64, np.random.default_rng(0))
    out = []
    for i in robot.joint_rows:
        # World pose of row i's body origin: DH frame i (before row i), then pre_i (and a locked slide's offset).
        body = robot.fk_reference(q, frame=i) @ robot.pre_post(i)[0]
        if i in robot.locked and robot.joints[i].type == "prismatic":
            body = body @ robot.motion(i, robot.locked[i])
        origin = body[:, :3, 3]
        fixed = float(np.ptp(origin, axis=0).max()) < 1e-9
        if fixed and abs(float(origin[0, 2])) < link_geometry(robot, i).housing[0] + 1e-9:
            out.append(f"link{robot.joint_number(i)}")
    return out
