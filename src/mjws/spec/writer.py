"""A :class:`~mjws.kinematics.robot.Robot` → spec TOML text that :func:`mjws.load_robot` reads back to the same
kinematics.

Metres and radians (``length_unit = "m"``, ``angle_unit = "rad"``, so nothing is converted on the way
back), every number as the shortest ``repr`` that round-trips the float64: the rows load back bit
for bit; base and tool as ``xyz`` + ``rpy`` (:func:`~mjws.kinematics.transforms.matrix_to_rpy`, full precision
at gimbal lock too), which load back to rounding (~1e-16). A locked joint is written as the fixed
row it is (its value folded into ``theta`` or ``d``), so the spec needs no ``extends``.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from mjws._version import __version__
from mjws.errors import SpecError
from mjws.kinematics.transforms import matrix_to_rpy
from mjws.spec.reader import parse_spec

if TYPE_CHECKING:
    from mjws._types import ArrayF
    from mjws.kinematics.joint import Joint, LinkDynamics
    from mjws.kinematics.robot import Robot

__all__ = ["checked_spec_toml", "spec_toml"]


def _num(x: float) -> str:
    return repr(float(x) + 0.0)  # repr round-trips; TOML reads "1e-05" and "-0.5" as floats; + 0.0: no "-0.0"


def _vec(values: ArrayF | tuple[float, ...] | list[float]) -> str:
    return "[" + ", ".join(_num(float(v)) for v in values) + "]"


def _pose(key: str, T: ArrayF) -> list[str]:
    return [f"[{key}]", f"xyz = {_vec(T[:3, 3])}", f"rpy = {_vec(matrix_to_rpy(T[:3, :3]))}", ""]


def _row(joint: Joint, locked: float | None, dyn: LinkDynamics) -> list[str]:
    if joint.type == "fixed" or locked is not None:
        q = 0.0 if locked is None else joint.direction * locked
        theta = joint.theta + (q + joint.offset if joint.type == "revolute" else 0.0)
        d = joint.d + (q + joint.offset if joint.type == "prismatic" else 0.0)
        out = ["[[joint]]", 'type = "fixed"', f"a = {_num(joint.a)}", f"d = {_num(d)}"]
        return [*out, f"alpha = {_num(joint.alpha)}", f"theta = {_num(theta)}", ""]
    out = ["[[joint]]", f'type = "{joint.type}"', f"a = {_num(joint.a)}"]
    out.append(f"d = {_num(joint.d)}" if joint.type == "revolute" else f"theta = {_num(joint.theta)}")
    out += [f"alpha = {_num(joint.alpha)}", f"offset = {_num(joint.offset)}"]
    if joint.direction < 0:
        out.append("direction = -1")
    out.append('limits = "continuous"' if joint.continuous else f"limits = {_vec(joint.limits)}")
    out.append(f"home = {_num(joint.home)}")
    for key in ("mass", "com", "inertia", "kp", "kd", "effort", "velocity"):
        value = getattr(dyn, key)
        if value is not None:
            out.append(f"{key} = {_vec(value) if isinstance(value, tuple) else _num(value)}")
    return [*out, ""]


def spec_toml(robot: Robot) -> str:
    """The robot as a spec file (TOML text; see the module doc).

    Args:
        robot: Any valid robot.

    Returns:
        The text; :func:`mjws.load_robot` of it gives the same rows and limits exactly, base and tool
        to ~1e-16.
    """
    lines = [
        f"# {robot.name}: written by mjws {__version__}; lengths in metres, angles in radians.",
        f"name = {json.dumps(robot.name, ensure_ascii=False)}",
        f'convention = "{robot.convention}"',
        'length_unit = "m"',
        'angle_unit = "rad"',
        f"source = {json.dumps(robot.source, ensure_ascii=False)}",  # a JSON string is a TOML basic string
    ]
    if robot.mass is not None:
        lines.append(f"mass = {_num(robot.mass)}")
    lines.append("")
    lines += _pose("base", robot.base) + _pose("tool", robot.tool)
    for i, (joint, dyn) in enumerate(zip(robot.joints, robot.dynamics, strict=True)):
        lines += _row(joint, robot.locked.get(i), dyn)
    return "\n".join(lines)


def checked_spec_toml(robot: Robot, label: str | Path | None = None) -> str:
    """:func:`spec_toml`, read back by the spec reader first: a spec that ``mjws show`` (or any reader of it)
    would refuse is refused here, where it is written (:class:`~mjws.errors.SpecError` naming ``label``).

    The read-back robot must have the same limits and the same tool poses at 16 seeded configurations
    (1e-12 m and rad: base and tool go through ``rpy``, exact to ~1e-16).
    """
    text = spec_toml(robot)
    back = parse_spec(tomllib.loads(text), path=label)
    lo, hi = robot.limits.T
    q = np.random.default_rng(0).uniform(lo, hi, (16, robot.dof))
    if not (np.array_equal(back.limits, robot.limits) and np.allclose(back.fk_reference(q), robot.fk_reference(q),
                                                                      rtol=0, atol=1e-12)):  # fmt: skip
        raise SpecError("the spec written for this robot does not read back to the same kinematics", path=label)
    return text
