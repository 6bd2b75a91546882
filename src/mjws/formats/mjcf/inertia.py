"""Masses, centres of mass and inertias of the bodies: the spec's values, or estimated from the solids.

MuJoCo computes the solids' inertia (one throw-away model per body), so the estimate uses
exactly MuJoCo's formulas instead of a re-derivation.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np

from mjws._types import ArrayF
from mjws.formats.mjcf.geometry import Solid, base_solids, link_solids, shape

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["DEFAULT_DENSITY", "Inertial", "link_inertials", "solid_inertial"]

DEFAULT_DENSITY = 1000.0  # [kg/m^3] of the estimated link solids
#: ``(mass [kg], centre of mass [m] (3,), inertia about it [kg·m²] (3, 3))`` in a body's frame.
Inertial = tuple[float, ArrayF, ArrayF]


def solid_inertial(solids: list[Solid], mass: float | None) -> Inertial:
    """Mass [kg], centre of mass and 3×3 inertia about it of uniform-density primitives.

    MuJoCo computes it (one body holding ``solids``), scaled to ``mass`` when given.
    """
    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="b")
    for solid in solids:
        shape(body.add_geom(density=DEFAULT_DENSITY), *solid)
    body.add_joint(type=mujoco.mjtJoint.mjJNT_FREE)
    m = spec.compile()
    total = float(m.body_mass[1])
    flat = np.zeros(9)
    mujoco.mju_quat2Mat(flat, m.body_iquat[1])
    R = flat.reshape(3, 3)
    inertia = R @ np.diag(m.body_inertia[1]) @ R.T
    scale = 1.0 if mass is None else mass / total
    return total * scale, m.body_ipos[1].copy(), inertia * scale


def link_inertials(robot: Robot) -> tuple[Inertial, list[Inertial]]:
    """The base's and each joint row's body's mass [kg], centre of mass and inertia (3×3 about it), body frame.

    Given values (mass, com and inertia in DH frame i) are moved into the body frame
    through ``post_i``. Missing inertia is estimated from the solids about the given
    com (parallel axis); missing mass is shared out of ``robot.mass`` (base included)
    by volume, or taken at 1000 kg/m³.
    """
    rows = robot.joint_rows
    dynamics = [robot.dynamics[i] for i in rows]
    solids = [solid_inertial(link_solids(robot, i), None) for i in rows]
    base_m, base_c, base_I = solid_inertial(base_solids(robot), None)
    given = sum(d.mass for d in dynamics if d.mass is not None)
    free_volume = base_m + sum(s[0] for s, d in zip(solids, dynamics, strict=True) if d.mass is None)
    share = 1.0 if robot.mass is None else max(robot.mass - given, 0.0) / free_volume
    base = (base_m * share, base_c, base_I * share)
    out = []
    for i, dyn, (m_s, c_s, I_s) in zip(rows, dynamics, solids, strict=True):
        if dyn.mass is None:
            out.append((m_s * share, c_s, I_s * share))
            continue
        _, post = robot.pre_post(i)
        R = post[:3, :3]
        com = c_s if dyn.com is None else R @ np.asarray(dyn.com) + post[:3, 3]
        if dyn.inertia is not None:
            ixx, iyy, izz, ixy, ixz, iyz = dyn.inertia
            inertia = R @ np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]) @ R.T
        else:
            # The solids scaled to the given mass, taken about the given centre of mass.
            d = com - c_s
            inertia = I_s * (dyn.mass / m_s) + dyn.mass * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
        out.append((dyn.mass, com, inertia))
    return base, out
