"""DH table → URDF (``<name>.urdf``), from the same per-body layout, inertials and solids as the MJCF.

Links and joints carry the MJCF's names: link ``base``, links ``link<j>`` joined by ``joint<j>``
(``revolute``, ``continuous`` or ``prismatic`` about local ±z; a locked joint is a ``fixed``
``joint<j>``), and the DH frames as massless fixed child links ``frame0…frame<n>`` (joints
``frame<i>_joint``) and ``tool`` (joint ``tool_joint``, the MJCF's ``attachment_site``), so that
tf can look them up. Each joint origin is :func:`mjws.formats.mjcf.layout.layout`'s body pose, written as
``xyz`` + ``rpy`` at full precision (``repr`` floats; :func:`mjws.kinematics.transforms.matrix_to_rpy` keeps
full precision at gimbal lock too).

Inertials are :func:`mjws.formats.mjcf.inertia.link_inertials`' values, in the link frame (``rpy = 0``),
written like the MJCF's. URDF has boxes, cylinders and spheres only: each MJCF capsule becomes a
cylinder of the same radius between its end points plus a sphere at each end (the same solid;
a tool that sums the pieces' inertia would count the overlaps twice, but the inertials are given).
Visual and collision geometry are the same primitives. URDF has no contact exclusions: a
simulator that collides neighbouring links must exclude them itself (MuJoCo does for parent and
child).

URDF requires ``effort`` and ``velocity`` on a joint limit: they are the spec's ``effort`` (force limit)
and ``velocity`` (speed limit) where it gives them, and 0 (unknown, the URDF exporters' convention)
where it does not. The file carries a ``<mujoco><compiler
fusestatic="false"/></mujoco>`` element (ignored by other URDF readers) so that MuJoCo keeps the
frame links as bodies.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import TYPE_CHECKING

import numpy as np

from mjws._types import ArrayF
from mjws.formats.mjcf.geometry import Solid, base_solids, link_solids
from mjws.formats.mjcf.inertia import Inertial, link_inertials
from mjws.formats.mjcf.layout import Site, layout
from mjws.formats.mjcf.precision import fmt, fmt_near, fmts
from mjws.formats.mjcf.writer import generated_from
from mjws.kinematics.transforms import matrix_to_rpy

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["TOOL_LINK", "build_urdf", "frame_link_name"]

TOOL_LINK = "tool"
_MATERIALS = {"link_grey": "0.85 0.86 0.88 1", "link_blue": "0.22 0.45 0.75 1", "housing": "0.15 0.15 0.17 1"}


def frame_link_name(site: str) -> str:
    """The URDF link of an MJCF site: ``frame<i>`` keeps its name, ``attachment_site`` is ``tool``."""
    return TOOL_LINK if site == "attachment_site" else site


def _origin(parent: ET.Element, T: ArrayF) -> None:
    attrs = {"xyz": fmts(T[:3, 3]), "rpy": fmts(matrix_to_rpy(T[:3, :3]))}
    ET.SubElement(parent, "origin", attrs)


def _inertial(link: ET.Element, inertial: Inertial) -> None:
    mass, com, inertia = inertial
    el = ET.SubElement(link, "inertial")
    ET.SubElement(el, "origin", {"xyz": fmt_near(com), "rpy": "0 0 0"})
    ET.SubElement(el, "mass", {"value": fmt_near([mass])})
    full = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
    ixx, iyy, izz, ixy, ixz, iyz = fmt_near(full).split()
    ET.SubElement(el, "inertia", dict(ixx=ixx, ixy=ixy, ixz=ixz, iyy=iyy, iyz=iyz, izz=izz))


def _primitives(solid: Solid) -> list[tuple[str, dict[str, str], ArrayF]]:
    """``(kind, attributes, pose in the link)`` of the URDF primitives that make one MJCF solid."""
    kind, size, where = solid
    if kind == "cylinder":
        T = np.eye(4)
        T[:3, 3] = where
        return [("cylinder", {"radius": fmt(size[0]), "length": fmt(2.0 * size[1])}, T)]
    a, b = np.asarray(where[:3], dtype=np.float64), np.asarray(where[3:], dtype=np.float64)
    axis = b - a
    length = float(np.linalg.norm(axis))
    # Rz(yaw)·Ry(pitch) takes z to the axis: no gimbal case, and the rpy is exact (roll = 0).
    pitch, yaw = math.atan2(math.hypot(axis[0], axis[1]), axis[2]), math.atan2(axis[1], axis[0])
    cp, sp, cy, sy = math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    T = np.eye(4)
    T[:3, :3] = [[cy * cp, -sy, cy * sp], [sy * cp, cy, sy * sp], [-sp, 0.0, cp]]
    T[:3, 3] = (a + b) / 2.0
    out = [("cylinder", {"radius": fmt(size[0]), "length": fmt(length)}, T)]
    for end in (a, b):
        S = np.eye(4)
        S[:3, 3] = end
        out.append(("sphere", {"radius": fmt(size[0])}, S))
    return out


def _geometry(link: ET.Element, solids: list[Solid], index: int) -> None:
    for solid in solids:
        for kind, attrs, T in _primitives(solid):
            for tag in ("visual", "collision"):
                el = ET.SubElement(link, tag)
                _origin(el, T)
                ET.SubElement(ET.SubElement(el, "geometry"), kind, attrs)
                if tag == "visual":
                    colour = "housing" if solid[0] == "cylinder" else ("link_grey", "link_blue")[index % 2]
                    ET.SubElement(el, "material", {"name": colour})


def _frame_links(root: ET.Element, parent: str, sites: tuple[Site, ...]) -> None:
    for site in sites:
        name = frame_link_name(site.name)
        ET.SubElement(root, "link", {"name": name})
        joint = ET.SubElement(root, "joint", {"name": f"{name}_joint", "type": "fixed"})
        ET.SubElement(joint, "parent", {"link": parent})
        ET.SubElement(joint, "child", {"link": name})
        _origin(joint, site.pose)


def build_urdf(robot: Robot) -> str:
    """The robot as URDF text (``<name>.urdf``): the MJCF's bodies, joints, inertials and solids.

    Args:
        robot: Any valid robot.

    Returns:
        The XML text; every pose and limit at full precision.
    """
    lay = layout(robot)
    base_inertial, inertials = link_inertials(robot)
    root = ET.Element("robot", {"name": robot.name})
    ET.SubElement(ET.SubElement(root, "mujoco"), "compiler", {"fusestatic": "false"})
    for name, rgba in _MATERIALS.items():
        ET.SubElement(ET.SubElement(root, "material", {"name": name}), "color", {"rgba": rgba})
    base = ET.SubElement(root, "link", {"name": "base"})
    _inertial(base, base_inertial)
    _geometry(base, base_solids(robot), 0)
    _frame_links(root, "base", lay.base_sites)
    parent = "base"
    for k, b in enumerate(lay.bodies):
        link = ET.SubElement(root, "link", {"name": b.body})
        _inertial(link, inertials[k])
        _geometry(link, link_solids(robot, b.row), b.number)
        kind = "fixed" if not b.moving else ("continuous" if b.continuous else b.kind)
        joint = ET.SubElement(root, "joint", {"name": b.joint, "type": kind})
        ET.SubElement(joint, "parent", {"link": parent})
        ET.SubElement(joint, "child", {"link": b.body})
        _origin(joint, b.pose)
        if b.moving:
            ET.SubElement(joint, "axis", {"xyz": f"0 0 {b.direction}"})
            dyn = robot.dynamics[b.row]
            limit = {"effort": fmt(dyn.effort or 0.0), "velocity": fmt(dyn.velocity or 0.0)}
            if not b.continuous:
                limit = {"lower": fmt(b.limits[0]), "upper": fmt(b.limits[1]), **limit}
            ET.SubElement(joint, "limit", limit)
        _frame_links(root, b.body, b.sites)
        parent = b.body
    ET.indent(root, space="  ")
    header = (
        f'<?xml version="1.0"?>\n<!-- {robot.name}: generated by mjws from {generated_from(robot)}; do not edit. -->\n'
    )
    return header + ET.tostring(root, encoding="unicode") + "\n"
