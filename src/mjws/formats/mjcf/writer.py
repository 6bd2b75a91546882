"""DH table → MuJoCo model (MJCF), built with :class:`mujoco.MjSpec`: the row loop.

Each body of :func:`mjws.formats.mjcf.layout.layout` is added with its joint, solids, inertial and
sites; then come the contact exclusions, the position servos (gains from
:mod:`mjws.formats.mjcf.servos`) and the ``home`` keyframe. :func:`build_mjcf` writes the XML and
rewrites its numbers at full precision (:mod:`mjws.formats.mjcf.precision`).

Conventions (Menagerie's): ``angle="radian"``, ``autolimits="true"``, a default class named
after the robot with ``visual`` (group 2, no contacts) and ``collision`` (group 3) classes.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import mujoco

from mjws._types import ArrayF
from mjws.formats.mjcf.contacts import excluded_pairs
from mjws.formats.mjcf.geometry import Solid, base_solids, link_solids, shape
from mjws.formats.mjcf.inertia import link_inertials
from mjws.formats.mjcf.layout import Layout, layout
from mjws.formats.mjcf.precision import rewrite_exact
from mjws.formats.mjcf.servos import TIMESTEP, servos
from mjws.kinematics.transforms import matrix_to_quat

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["GRAVITY", "build_mjcf", "build_spec", "generated_from"]

GRAVITY = 9.81  # [m/s^2]
_VISUAL_RGBA = [(0.85, 0.86, 0.88, 1.0), (0.22, 0.45, 0.75, 1.0)]
_HOUSING_RGBA = (0.15, 0.15, 0.17, 1.0)


def build_spec(robot: Robot, lay: Layout | None = None) -> mujoco.MjSpec:
    """The robot as an :class:`mujoco.MjSpec` (the values :func:`build_mjcf` writes)."""
    lay = layout(robot) if lay is None else lay
    spec = _spec_without_actuators(robot, lay)
    for b, servo in zip((b for b in lay.bodies if b.moving), servos(robot, spec), strict=True):
        spec.joint(b.joint).armature = servo.armature
        act = spec.add_actuator(default=spec.find_default(robot.name), name=b.actuator, target=b.joint)
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_position(kp=servo.kp, kv=servo.kd)
        if not b.continuous:  # a continuous joint's target is any angle
            act.ctrlrange = list(b.limits)
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        if servo.effort is not None:
            act.forcerange = [-servo.effort, servo.effort]
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    spec.add_key(name="home", qpos=robot.home, ctrl=robot.home)
    return spec


def _defaults(spec: mujoco.MjSpec, name: str) -> None:
    main = spec.add_default(name, spec.default)
    main.joint.axis = [0.0, 0.0, 1.0]
    main.site.size = [0.005, 0.005, 0.005]
    main.site.group = 5
    main.site.rgba = [1.0, 0.3, 0.1, 1.0]
    visual = spec.add_default("visual", main)
    visual.geom.contype = 0
    visual.geom.conaffinity = 0
    visual.geom.group = 2
    collision = spec.add_default("collision", main)
    collision.geom.group = 3


def _spec_without_actuators(robot: Robot, lay: Layout) -> mujoco.MjSpec:
    spec = mujoco.MjSpec()
    spec.modelname = robot.name
    spec.compiler.degree = False
    spec.compiler.autolimits = True
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    _defaults(spec, robot.name)

    base = spec.worldbody.add_body(name="base", childclass=robot.name)
    base_inertial, inertials = link_inertials(robot)
    _set_inertial(base, *base_inertial)
    _add_solids(spec, base, base_solids(robot), 0)
    for site in lay.base_sites:
        _add_site(base, site.name, site.pose)
    parent = base
    for k, b in enumerate(lay.bodies):
        body = parent.add_body(name=b.body, pos=b.pose[:3, 3], quat=matrix_to_quat(b.pose[:3, :3]))
        _set_inertial(body, *inertials[k])
        if b.moving:
            kind = mujoco.mjtJoint.mjJNT_HINGE if b.kind == "revolute" else mujoco.mjtJoint.mjJNT_SLIDE
            joint = body.add_joint(name=b.joint, type=kind)
            if not b.continuous:
                joint.range = list(b.limits)
            if b.direction < 0:
                joint.axis = [0.0, 0.0, -1.0]
        _add_solids(spec, body, link_solids(robot, b.row), b.number)
        for site in b.sites:
            _add_site(body, site.name, site.pose)
        parent = body
    for first, second in excluded_pairs(robot):
        spec.add_exclude(bodyname1=first, bodyname2=second)
    return spec


def _add_site(body: mujoco.MjsBody, name: str, T: ArrayF) -> None:
    body.add_site(name=name, pos=T[:3, 3], quat=matrix_to_quat(T[:3, :3]))


def _set_inertial(body: mujoco.MjsBody, mass: float, com: ArrayF, inertia: ArrayF) -> None:
    body.explicitinertial = True
    body.mass = mass
    body.ipos = com
    body.fullinertia = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]


def _add_solids(spec: mujoco.MjSpec, body: mujoco.MjsBody, solids: list[Solid], index: int) -> None:
    colour = _VISUAL_RGBA[index % 2]
    for kind, size, where in solids:
        for cls in ("visual", "collision"):
            g = shape(body.add_geom(default=spec.find_default(cls)), kind, size, where)
            if cls == "visual":
                g.rgba = _HOUSING_RGBA if kind == "cylinder" else colour


def generated_from(robot: Robot) -> str:
    """What the generated files' headers name as their source: the file the robot was read from (a spec, a
    URDF or an MJCF file), or that it was built in Python."""
    return Path(robot.path).name if robot.path else "a Robot built in Python"


def build_mjcf(robot: Robot) -> str:
    """The robot-only MJCF (``<name>.xml``): kinematic attributes exact to float64.

    Args:
        robot: Any valid robot.

    Returns:
        The XML text.
    """
    lay = layout(robot)
    header = f"<!-- {robot.name}: generated by mjws from {generated_from(robot)}; do not edit. -->\n"
    return header + rewrite_exact(build_spec(robot, lay).to_xml(), robot, lay)
