"""A URDF or MJCF file read for the extraction: MuJoCo's parse, and what MuJoCo lets pass that a DH table must not.

MuJoCo reads both formats as data, but it quietly makes a joint unlimited when a URDF ``<limit>`` (or an
MJCF ``range``) is reversed, empty or NaN; mjws would then sample it over a full turn. So before the
chain is extracted, each stated range must be a range: only a joint with no range at all (or URDF's
``type="continuous"``, MJCF's ``limited="false"``) is unlimited; the rest is one
:class:`~mjws.errors.SpecError` naming the file and the joint. A URDF is also read by the standard
library's XML parser (expat: no external entities, entity expansion bounded) for the numbers MuJoCo
turns into warnings (NaN or infinite origins, axes and masses), each named by its joint or link.
MuJoCo's warnings while it parses are collected (``mjws._gl.mujoco_warnings``) and, where nothing
is refused, passed on naming the file. A joint coupling (URDF ``<mimic>``) on the chain, or a loop,
is refused by :func:`check_constraints` once the chain is known.

MuJoCo picks its reader by the file's lower-case suffix; a ``.URDF`` (as CAD exporters write it) is
parsed from its text, with relative mesh paths resolved beside the file. A model whose moving bodies
have no mass (a kinematics-only URDF: links without ``<inertial>``) fails MuJoCo's mass check: it is
compiled again with a placeholder of :data:`PLACEHOLDER_MASS` for those bodies, which the extraction
leaves out of the link masses, and a warning says so.
"""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from mjws._gl import mujoco_warnings
from mjws.core.limits import MAX_LENGTH_M
from mjws.errors import MjwsWarning, SpecError
from mjws.kinematics.joint import LIMIT_ROUNDING_RAD

__all__ = [
    "MAX_MODEL_BYTES",
    "PLACEHOLDER_MASS",
    "ModelFile",
    "check_constraints",
    "check_ranges",
    "check_urdf",
    "compile_model_file",
    "joint_range",
    "name_of",
    "pass_on",
    "read_model_file",
    "read_model_text",
]

MAX_MODEL_BYTES = 64 << 20  # a URDF or MJCF file read as text
PLACEHOLDER_MASS = 1e-9  # [kg] for massless moving bodies, only so that MuJoCo compiles the kinematics
_PLACEHOLDER_INERTIA = 1e-12  # [kg m^2]


def one_line(exc: BaseException | str) -> str:
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    return "; ".join(lines).removeprefix("Error: ")


@dataclass
class ModelFile:
    """A file read for the extraction.

    Attributes:
        spec: MuJoCo's spec of it (URDF ranges as the file states them).
        said: MuJoCo's warnings while parsing it (for :func:`pass_on` once nothing else is refused).
        limits: ``{joint name: {"effort": N·m or N, "velocity": rad/s or m/s}}`` of a URDF's ``<limit>``
            (positive values only: 0 is "unknown"); MuJoCo keeps neither.
    """

    spec: mujoco.MjSpec
    said: list[str]
    limits: dict[str, dict[str, float]] = field(default_factory=dict)


def read_model_file(path: Path) -> ModelFile:
    """A ``.urdf`` or ``.xml`` file (any case) read by MuJoCo, its ranges and URDF numbers checked."""
    if not path.is_file():
        raise SpecError("no such file (or not a regular file)", path=path)
    suffix = path.suffix.lower()
    try:
        if path.stat().st_size > MAX_MODEL_BYTES:
            raise SpecError(f"larger than {MAX_MODEL_BYTES >> 20} MiB: not a robot model mjws reads", path=path)
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"cannot read it: {one_line(exc)}", path=path) from None
    with mujoco_warnings() as said:
        try:
            if path.suffix == suffix:
                spec = mujoco.MjSpec.from_file(str(path))
            else:  # MuJoCo chooses its reader by the lower-case suffix: parse the text, meshes beside the file
                if suffix == ".xml" and "<include" in text:
                    raise SpecError(
                        f"MuJoCo resolves <include> only in a file named *.xml: rename it from {path.suffix}",
                        path=path,
                    )
                spec = mujoco.MjSpec.from_string(text)
                spec.modelfiledir = str(path.parent) + "/"
        except ValueError as exc:
            raise SpecError(f"MuJoCo cannot read it: {one_line(exc)}", path=path) from None
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:  # MuJoCo read it; for a URDF, the checks below need it too
        if suffix == ".urdf":
            raise SpecError(f"not well-formed XML: {one_line(exc)}", path=path) from None
        root = None
    limits: dict[str, dict[str, float]] = {}
    if root is not None and root.tag == "robot":
        stated, limits = check_urdf(root, path)
        for joint in spec.joints:  # as the URDF states them (MuJoCo drops a range it cannot take, or lower alone)
            if joint.name in stated:
                joint.range, joint.limited = stated[joint.name], mujoco.mjtLimited.mjLIMITED_TRUE
    check_ranges(spec, path)
    return ModelFile(spec, said, limits)


def read_model_text(xml: str, label: str) -> ModelFile:
    """:func:`read_model_file` for MJCF text (``label`` names it in errors)."""
    with mujoco_warnings() as said:
        try:
            spec = mujoco.MjSpec.from_string(xml)
        except ValueError as exc:
            raise SpecError(f"MuJoCo cannot read it: {one_line(exc)}", path=label) from None
    check_ranges(spec, label)
    return ModelFile(spec, said)


def pass_on(said: list[str], where: str | Path) -> None:
    """MuJoCo's warnings about the file, each a :class:`MjwsWarning` naming it."""
    for text in said:
        warnings.warn(f"{where}: MuJoCo: {text}", MjwsWarning, stacklevel=4)


def check_urdf(root: ET.Element, path: Path) -> tuple[dict[str, tuple[float, float]], dict[str, dict[str, float]]]:
    """A URDF's joints: stated limits are ranges, origins and axes finite; links' masses finite.

    Returns:
        ``{joint name: (lower, upper)}`` of the revolute and prismatic joints that state a range (URDF's
        defaults: 0 for the one not given), and their ``<limit>`` efforts and velocities (see :class:`ModelFile`).
    """
    stated: dict[str, tuple[float, float]] = {}
    rates: dict[str, dict[str, float]] = {}
    for joint in root.findall("joint"):
        where = f"joint {joint.get('name', '?')!r}"
        for tag, attrs in (("origin", ("xyz", "rpy")), ("axis", ("xyz",))):
            el = joint.find(tag)
            for attr in attrs if el is not None else ():
                text = el.get(attr, "")  # type: ignore[union-attr]
                values = _numbers(text)
                if values is not None and not all(math.isfinite(v) for v in values):
                    raise SpecError(f'{where}: <{tag} {attr}="{text}"> is not finite', path=path)
        limit = joint.find("limit")
        if joint.get("type") not in ("revolute", "prismatic", "continuous") or limit is None:
            continue
        for key in ("effort", "velocity"):
            value = _number(limit.get(key, "0"))
            if value is not None and math.isfinite(value) and value > 0:
                rates.setdefault(joint.get("name", ""), {})[key] = value
        if joint.get("type") == "continuous":
            continue
        lower, upper = limit.get("lower"), limit.get("upper")
        if lower is None and upper is None:
            continue  # no range stated: unlimited (and URDF's continuous joint ignores any)
        lo, hi = _number(lower or "0"), _number(upper or "0")
        if not (lo is not None and hi is not None and math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise SpecError(
                f'{where}: <limit lower="{lower or 0}" upper="{upper or 0}"> is not a range (finite, lower < '
                'upper); a joint without limits is type="continuous"',
                path=path,
            )
        stated[joint.get("name", "")] = (lo, hi)
    for link in root.findall("link"):
        mass = link.find("inertial/mass")
        text = mass.get("value", "0") if mass is not None else "0"
        value = _number(text)
        if value is not None and not (math.isfinite(value) and value >= 0):
            raise SpecError(f'link {link.get("name", "?")!r}: <mass value="{text}"> is not a mass', path=path)
    return stated, rates


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None  # MuJoCo's own parser reports what is not a number


def _numbers(text: str) -> list[float] | None:
    values = [_number(t) for t in text.split()]
    return None if any(v is None for v in values) else values  # type: ignore[return-value]


def check_ranges(spec: mujoco.MjSpec, where: str | Path) -> None:
    """An MJCF hinge or slide whose stated range MuJoCo would drop (reversed, empty, NaN) is an error."""
    for joint in spec.joints:
        if joint.type not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
            continue
        lo, hi = (float(v) for v in joint.range)
        stated = not (lo == 0.0 and hi == 0.0)  # MuJoCo's own reading: range="0 0" is no range
        if joint.limited != mujoco.mjtLimited.mjLIMITED_FALSE and stated and not lo < hi:
            name = joint.name or "(unnamed)"
            raise SpecError(
                f"joint {name!r}: range [{lo:g}, {hi:g}] is not a range (finite, min < max); "
                'a joint without limits has no range (or limited="false")',
                path=where,
            )


def check_constraints(model: mujoco.MjModel, joints: list[int], where: str | Path) -> None:
    """Equality constraints that tie the chain's joints: a connect or weld that closes a loop through one of
    them (URDF cannot even state a loop: MuJoCo refuses it when reading), a joint coupling (URDF ``<mimic>``)
    of one of them. Constraints among bodies and joints off the chain (a gripper's linkage) do not matter."""
    obj = mujoco.mjtObj
    on_chain = set(joints)
    for e in range(model.neq):
        kind = mujoco.mjtEq(int(model.eq_type[e]))
        label = name_of(model, obj.mjOBJ_EQUALITY, e, "equality")
        ids = [int(model.eq_obj1id[e]), int(model.eq_obj2id[e])]
        if kind == mujoco.mjtEq.mjEQ_JOINT:
            names = [name_of(model, obj.mjOBJ_JOINT, i, "joint") if i >= 0 else "nothing" for i in ids]
            if on_chain & set(ids):
                raise SpecError(
                    f"joint {names[0]!r} is coupled to joint {names[1]!r} (a joint equality or URDF <mimic>, "
                    f"{label!r}): a DH chain has independent joints only; remove the coupling, or end the "
                    "chain before it (--tip)",
                    path=where,
                )
            continue
        objtype = mujoco.mjtObj(int(model.eq_objtype[e]))
        if kind in (mujoco.mjtEq.mjEQ_CONNECT, mujoco.mjtEq.mjEQ_WELD) and objtype in (obj.mjOBJ_BODY, obj.mjOBJ_SITE):
            bodies = [int(model.site_bodyid[i]) if objtype == obj.mjOBJ_SITE else max(i, 0) for i in ids]
            if not on_chain & _joints_between(model, *bodies):
                continue  # a loop among bodies the chain's joints do not move relative to each other
        ends = [mujoco.mj_id2name(model, objtype, i) or "world" for i in ids]
        raise SpecError(
            f"closed loop: {kind.name.removeprefix('mjEQ_').lower()} constraint {label!r} between "
            f"{ends[0]!r} and {ends[1]!r}; mjws reads serial chains only",
            path=where,
        )


def _joints_between(model: mujoco.MjModel, a: int, b: int) -> set[int]:
    """The joints on the tree path between bodies ``a`` and ``b`` (up to their common ancestor)."""

    def up(x: int) -> list[int]:
        out = [x]
        while x != 0:
            x = int(model.body_parentid[x])
            out.append(x)
        return out

    pa, pb = up(a), up(b)
    common = next(x for x in pa if x in set(pb))
    path = pa[: pa.index(common)] + pb[: pb.index(common)]
    return {j for x in path for j in range(model.body_jntadr[x], model.body_jntadr[x] + model.body_jntnum[x])}


def joint_range(model: mujoco.MjModel, j: int, name: str, kind: str, where: str | Path) -> tuple[float, float]:
    """Compiled joint ``j``'s range (``kind`` ``"revolute"`` or ``"prismatic"``): an unlimited hinge turns over
    [-π, π]; revolute bounds within 4π plus :data:`~mjws.kinematics.joint.LIMIT_ROUNDING_RAD`."""
    if not model.jnt_limited[j]:
        if kind == "prismatic":
            raise SpecError(f"joint {name!r}: a slide joint without a range; give it one", path=where)
        return -math.pi, math.pi
    lo, hi = (float(v) for v in model.jnt_range[j])
    bound = (4 * math.pi, "4*pi rad") if kind == "revolute" else (MAX_LENGTH_M, f"{MAX_LENGTH_M:g} m")
    slack = LIMIT_ROUNDING_RAD if kind == "revolute" else 0.0
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise SpecError(f"joint {name!r}: range [{lo}, {hi}] is not a range (finite, min < max)", path=where)
    if max(abs(lo), abs(hi)) > bound[0] + slack or hi - lo > bound[0] + slack:
        unlimited = "; a joint that turns without limits has none (URDF continuous, MJCF no range)"
        raise SpecError(
            f"joint {name!r}: range [{lo:.6g}, {hi:.6g}] is beyond the {bound[1]} bound"
            + (f" (two turns, to {slack:g} rad of rounding){unlimited}" if slack else ""),
            path=where,
        )
    return lo, hi


def name_of(model: mujoco.MjModel, obj: mujoco.mjtObj, i: int, kind: str) -> str:
    """The name of object ``i``, or ``"<kind> #i"`` for an unnamed one."""
    return mujoco.mj_id2name(model, obj, i) or f"{kind} #{i}"


def compile_model_file(spec: mujoco.MjSpec, where: str | Path) -> tuple[mujoco.MjModel, frozenset[int]]:
    """The compiled model, and the bodies that carry :data:`PLACEHOLDER_MASS` (see the module doc).

    Mesh files MuJoCo cannot open (a ROS ``package://`` path) are dropped with their geoms and the file
    compiled again: kinematics and explicit inertials do not need them.
    """
    spec.compiler.fusestatic = False  # URDF's default fuses fixed links, which may be the tip
    first: ValueError | None = None
    last: ValueError | None = None
    for attempt in ("as written", "without meshes", "with placeholder masses"):
        if attempt == "without meshes":
            if not spec.meshes:
                continue
            for g in list(spec.geoms):
                if g.type == mujoco.mjtGeom.mjGEOM_MESH:
                    spec.delete(g)
            for m in list(spec.meshes):
                spec.delete(m)
        if attempt == "with placeholder masses":
            if last is None or "mass and inertia of moving bodies" not in str(last):
                break
            spec.compiler.boundmass, spec.compiler.boundinertia = PLACEHOLDER_MASS, _PLACEHOLDER_INERTIA
        try:
            with mujoco_warnings():
                model = spec.compile()
        except ValueError as exc:
            first, last = first or exc, exc
            continue
        held = frozenset(int(b) for b in np.flatnonzero(model.body_mass <= PLACEHOLDER_MASS * (1 + 1e-12)) if b > 0)
        placeholders = held if attempt == "with placeholder masses" else frozenset()
        _check_finite(model, where)
        return model, placeholders
    raise SpecError(f"MuJoCo cannot compile it: {one_line(first or '')}", path=where) from None


def _check_finite(model: mujoco.MjModel, where: str | Path) -> None:
    """Every pose, axis, mass and inertia MuJoCo compiled is finite (an MJCF NaN passes MuJoCo with a warning)."""
    obj = mujoco.mjtObj
    for kind, what, arrays in (
        ("body", obj.mjOBJ_BODY, ("body_pos", "body_quat", "body_ipos", "body_iquat", "body_mass", "body_inertia")),
        ("joint", obj.mjOBJ_JOINT, ("jnt_pos", "jnt_axis")),
        ("site", obj.mjOBJ_SITE, ("site_pos", "site_quat")),
    ):
        for name in arrays:
            a = np.asarray(getattr(model, name))
            if not a.size:
                continue
            a = a.reshape(a.shape[0], -1)
            bad = ~np.isfinite(a).all(axis=1)
            if bad.any():
                i = int(np.argmax(bad))
                label = mujoco.mj_id2name(model, what, i) or f"#{i}"
                raise SpecError(
                    f"{kind} {label!r}: {name.split('_', 1)[1]} is not finite ({a[i].tolist()})", path=where
                )
