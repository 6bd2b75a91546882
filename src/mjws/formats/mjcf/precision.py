"""Writing the model's numbers at full precision.

``MjSpec.to_xml()`` writes 6 significant digits, which moves a body by up to ~1e-7 m for an
arbitrary twist. After writing, every kinematic attribute (body and site ``pos``/``quat``,
joint ``range``, actuator ``ctrlrange``, keyframe values; all from :func:`mjws.formats.mjcf.layout.layout`)
is rewritten with the shortest repr that round-trips the float64 exactly, so the file agrees
with :meth:`Robot.fk` to rounding. Inertials (base and links) are rewritten with the shortest
decimal within 1e-15 of each vector's magnitude, which drops float noise such as
``-0.000659999999999993`` (a com of -0.00066 turned by a rotation whose entries carry 6e-17).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.formats.mjcf.inertia import Inertial, link_inertials
from mjws.formats.mjcf.layout import Layout
from mjws.kinematics.transforms import matrix_to_quat

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["fmt", "fmt_near", "fmts", "rewrite_exact"]


def fmt(x: float) -> str:
    """Shortest string that round-trips ``x`` (float64 noise below 1e-15 snapped to 0)."""
    x = 0.0 if abs(x) < 1e-15 else float(x)
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


def fmts(v: npt.ArrayLike) -> str:
    """:func:`fmt` of each value, space-separated."""
    return " ".join(fmt(float(x)) for x in np.asarray(v, dtype=np.float64).ravel())


def fmt_near(values: npt.ArrayLike) -> str:
    """Each value as the shortest decimal within 1e-15 × the largest magnitude of ``values``."""
    v = np.asarray(values, dtype=np.float64).ravel()
    tol = 1e-15 * float(np.abs(v).max(initial=0.0))
    out = []
    for x in v:
        for digits in range(1, 18):
            text = f"{x:.{digits}g}"
            if abs(float(text) - x) <= tol:
                break
        out.append(fmt(float(text)))
    return " ".join(out)


def pose_attrs(T: ArrayF) -> dict[str, str | None]:
    """``pos``/``quat`` attributes of a 4×4 pose at full precision (None: leave out, the default)."""
    q = matrix_to_quat(T[:3, :3])
    pos = T[:3, 3]
    return {
        "pos": None if np.all(np.abs(pos) < 1e-15) else fmts(pos),
        "quat": None if abs(q[0] - 1.0) < 1e-16 and np.all(np.abs(q[1:]) < 1e-16) else fmts(q),
    }


def _exact_values(robot: Robot, lay: Layout) -> dict[tuple[str, str], dict[str, str | None]]:
    """Full-precision attributes keyed by (tag, name)."""
    vals: dict[tuple[str, str], dict[str, str | None]] = {("site", s.name): pose_attrs(s.pose) for s in lay.sites}
    for b in lay.bodies:
        vals[("body", b.body)] = pose_attrs(b.pose)
        if b.moving:
            vals[("joint", b.joint)] = {"range": None if b.continuous else fmts(b.limits)}
            vals[("general", b.actuator)] = {"ctrlrange": None if b.continuous else fmts(b.limits)}
    vals[("key", "home")] = {"qpos": fmts(robot.home), "ctrl": fmts(robot.home)}
    return vals


def _rewrite_inertials(root: ET.Element, robot: Robot) -> None:
    """Writes the base's and every link's inertial as pos + mass + fullinertia, without float noise."""
    base, links = link_inertials(robot)
    values: dict[str, Inertial] = {"base": base}
    values.update(zip((f"link{k + 1}" for k in range(len(links))), links, strict=True))
    for body in root.iter("body"):
        name = body.get("name", "")
        inertial = body.find("inertial")
        if name not in values or inertial is None:
            continue
        mass, com, inertia = values[name]
        inertial.attrib.clear()
        full = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
        inertial.set("pos", fmt_near(com))
        inertial.set("mass", fmt_near([mass]))
        inertial.set("fullinertia", fmt_near(full))


def rewrite_exact(xml: str, robot: Robot, lay: Layout) -> str:
    """``xml`` (from ``MjSpec.to_xml``) with every kinematic and inertial number at full precision."""
    root = ET.fromstring(xml)
    _rewrite_inertials(root, robot)
    compiler = root.find("compiler")
    if compiler is not None:  # to_xml leaves out defaults; Menagerie states both
        compiler.set("angle", "radian")
        compiler.set("autolimits", "true")
    vals = _exact_values(robot, lay)
    seen = set()
    for el in root.iter():
        key = (el.tag, el.get("name", ""))
        if key in vals:
            seen.add(key)
            for attr, value in vals[key].items():
                if value is None:
                    el.attrib.pop(attr, None)
                else:
                    el.set(attr, value)
    missing = set(vals) - seen
    if missing:  # a programming error in this module, not a user error
        raise RuntimeError(f"MJCF writer lost elements: {sorted(missing)}")
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"
