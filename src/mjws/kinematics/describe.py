"""A robot's DH table as plain text, in the units its spec was written in (``mjws show``)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from mjws._types import ArrayF
from mjws.core.units import from_si
from mjws.kinematics.transforms import matrix_to_quat, matrix_to_rpy

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["describe"]


_NOISE = 1e-12  # [m], [rad]: below it a value is written 0 (an extracted table's rounding, 1e-17, not "6.9e-18")


def _fmt_angle(x: float, unit: str) -> str:
    """An angle in ``unit``; radians that are multiples of pi/12 are written as such (0 as 0, not ``0*pi``)."""
    if abs(x) < _NOISE:
        return "0"
    if unit == "rad":
        k = x / math.pi * 12.0
        if abs(k - round(k)) < 1e-12:
            num, den = round(k), 12
            g = math.gcd(num, den)
            num, den = num // g, den // g
            head = {1: "", -1: "-"}.get(num, f"{num}*")
            return f"{head}pi" + (f"/{den}" if den != 1 else "")
    return f"{from_si(x, unit) + 0.0:.6g}"  # + 0.0: no "-0"


def describe(robot: Robot) -> str:
    """The DH table, limits, units and source of ``robot`` as plain text, in the spec's units."""
    lu, au = robot.length_unit, robot.angle_unit

    def length(x: float) -> str:
        return f"{from_si(x if abs(x) >= _NOISE else 0.0, lu) + 0.0:.6g}"

    def qval(x: float, jt: str) -> str:
        return _fmt_angle(x, au) if jt == "revolute" else length(x)

    lines = [
        f"{robot.name}: {robot.dof}-DOF, {robot.convention} DH"
        + (" (modified: row i holds a_(i-1), alpha_(i-1))" if robot.convention == "modified" else ""),
        f"source: {robot.source or '-'}",
        f"units: lengths {lu}, angles {au} (as written in the spec; SI inside)",
        "",
        f"{'i':>2} {'type':9} {'a':>9} {'alpha':>9} {'d':>9} {'theta':>9} {'offset':>9} {'limits':>22}  note",
    ]
    lines += [_row(robot, i, length, qval) for i in range(robot.n_joints)]
    for key in ("base", "tool"):
        T = getattr(robot, key)
        if not np.allclose(T, np.eye(4), atol=0.0, rtol=0.0):
            lines.append(f"{key}: " + _pose_text(T, robot.pose_forms.get(key, "rpy"), lu, au))
    lines.append(f"reach bound (sum of link lengths): {robot.reach_bound():.4f} m")
    return "\n".join(lines)


def _row(robot: Robot, i: int, length: Callable[[float], str], qval: Callable[[float, str], str]) -> str:
    j, au, lu = robot.joints[i], robot.angle_unit, robot.length_unit
    q = "-q" if j.direction < 0 else "q"
    if j.type == "fixed":
        d, th, off, lim = length(j.d), _fmt_angle(j.theta, au), "-", "-"
    else:
        qu = au if j.type == "revolute" else lu
        d = length(j.d) if j.type == "revolute" else q
        th = q if j.type == "revolute" else _fmt_angle(j.theta, au)
        off = qval(j.offset, j.type)
        lim = "continuous" if j.continuous else f"[{qval(j.limits[0], j.type)}, {qval(j.limits[1], j.type)}] {qu}"
    notes = []
    if j.is_joint and robot.joint_number(i) != i + 1:  # after a fixed row, joints and rows are numbered apart
        notes.append(f"joint{robot.joint_number(i)}")
    if i in robot.locked:
        notes.append(f"locked at {qval(robot.locked[i], j.type)} {au if j.type == 'revolute' else lu}")
    if j.direction < 0:
        notes.append("direction -1")
    return (
        f"{i + 1:>2} {j.type:9} {length(j.a):>9} {_fmt_angle(j.alpha, au):>9} {d:>9} {th:>9} "
        f"{off:>9} {lim:>22}  {', '.join(notes)}".rstrip()
    )


def _pose_text(T: ArrayF, form: str, lu: str, au: str) -> str:
    """A base or tool transform in the spec's units and in the form the spec used."""

    def nums(v: ArrayF, unit: str) -> str:
        if unit in ("rad", "deg"):
            return ", ".join(_fmt_angle(float(x), unit) for x in v)
        return ", ".join(f"{from_si(float(x) if abs(x) >= _NOISE else 0.0, unit) + 0.0:.6g}" for x in v)

    if form == "matrix":
        rows = [[*T[r, :3].round(12), from_si(float(T[r, 3]), lu)] for r in range(3)] + [[0.0, 0.0, 0.0, 1.0]]
        return "matrix = [" + ", ".join("[" + ", ".join(f"{v:.6g}" for v in row) + "]" for row in rows) + f"] ({lu})"
    xyz = f"xyz = [{nums(T[:3, 3], lu)}] {lu}"
    if form == "quat":
        return f"{xyz}, quat = [{', '.join(f'{v:.6g}' for v in matrix_to_quat(T[:3, :3]))}] (w, x, y, z)"
    return f"{xyz}, rpy = [{nums(matrix_to_rpy(T[:3, :3]), au)}] {au}"
