"""Robot spec files (TOML) → :class:`~mjws.kinematics.robot.Robot`.

The format is described in the README ("Spec files"). A spec is data: it is parsed
with :mod:`tomllib`, angle strings such as ``"-pi/2"`` by :mod:`mjws.spec.expressions`, and
nothing in it is ever executed. Every problem raises :class:`~mjws.errors.SpecError`
naming the file, the joint and the key.

Two extensions beyond the plain DH table (both optional):

* ``extends = "wam7"`` (a bundled name, or a path relative to the file) starts from
  another spec; ``[lock]`` (``joint1 = 0.0``) holds joints fixed and
  ``[override.jointK]`` (``limits``, ``home``) changes a joint's range.
* per-joint ``home``: the configuration written to the MJCF ``home`` keyframe.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path
from typing import Any

from mjws.core.io import input_problem
from mjws.core.limits import MAX_EXTENDS_DEPTH, MAX_SPEC_BYTES
from mjws.core.units import to_si
from mjws.errors import SpecError
from mjws.kinematics.robot import Joint, LinkDynamics, Robot
from mjws.spec.catalog import bundled_spec
from mjws.spec.fields import check_keys, joint_number, limits, number, pose, string, units

__all__ = ["parse_spec", "read_spec"]

_TOP_KEYS = {"name", "convention", "length_unit", "angle_unit", "source", "base", "tool", "joint", "mass"}
_REQUIRED = ("name", "convention", "length_unit", "angle_unit", "joint")
_EXTEND_KEYS = {"name", "extends", "source", "length_unit", "angle_unit", "lock", "override"}
_JOINT_KEYS = {"type", "a", "d", "alpha", "theta", "offset", "limits", "home", "direction"}
_FIXED_KEYS = {"type", "a", "d", "alpha", "theta"}
_DYNAMICS_KEYS = {"mass", "com", "inertia", "kp", "kd", "effort", "velocity"}
_OVERRIDE_KEYS = {"limits", "home"}


def read_spec(path: str | Path) -> Robot:
    """The robot of a TOML spec file (following its ``extends`` chain).

    Raises:
        SpecError: No such file, or the spec is invalid (naming the file, the joint and the key).
    """
    return _load_file(Path(path), ())


def _load_file(path: Path, chain: tuple[Path, ...]) -> Robot:
    why = input_problem(path)  # a FIFO or a device would block open() or never end
    if why is not None:
        raise SpecError(why, path=path)
    resolved = path.resolve()
    if resolved in chain:
        raise SpecError("'extends' forms a cycle", path=path, key="extends")
    if len(chain) >= MAX_EXTENDS_DEPTH:
        raise SpecError(f"an 'extends' chain longer than {MAX_EXTENDS_DEPTH} specs", path=path, key="extends")
    try:
        if path.stat().st_size > MAX_SPEC_BYTES:
            raise SpecError(f"larger than {MAX_SPEC_BYTES >> 20} MiB: not a spec", path=path)
        with path.open("rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"not valid TOML: {_one_line(str(exc))}", path=path) from None
    except RecursionError:  # tomllib recurses per nested array or inline table
        raise SpecError("not valid TOML: arrays or tables nested too deeply", path=path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"cannot read: {exc}", path=path) from None
    return parse_spec(data, path=path, _chain=(*chain, resolved))


def _one_line(text: str) -> str:
    return " ".join(text.split())


def parse_spec(data: dict[str, Any], *, path: str | Path | None = None, _chain: tuple[Path, ...] = ()) -> Robot:
    """Builds a Robot from an already-parsed spec mapping (the TOML document).

    Args:
        data: The document, as :func:`tomllib.load` returns it.
        path: The file it came from, for error messages.

    Raises:
        SpecError: Anything wrong, with file, joint and key named.
    """
    if "extends" in data:
        return _parse_extending(data, path, _chain)
    _check_misplaced(data, path)
    check_keys(data, _TOP_KEYS, path=path, where="top level")
    for key in _REQUIRED:
        if key not in data:
            raise SpecError("missing (required)", path=path, key=key)
    name = string(data, "name", path)
    convention = string(data, "convention", path)
    if convention not in ("standard", "modified"):
        raise SpecError(f"must be 'standard' or 'modified', got {convention!r}", path=path, key="convention")
    lu, au = units(data, path, {"length_unit": "m", "angle_unit": "rad"})
    joints_raw = data["joint"]
    if not isinstance(joints_raw, list) or not joints_raw:
        raise SpecError("needs at least one [[joint]] table", path=path, key="joint")
    joints = tuple(_parse_joint(j, k + 1, lu, au, path) for k, j in enumerate(joints_raw))
    dynamics = tuple(_parse_dynamics(j, k + 1, lu, path) for k, j in enumerate(joints_raw))
    mass = number(data["mass"], path, None, "mass", angle=False) if "mass" in data else None
    base, base_form = pose(data, "base", lu, au, path)
    tool, tool_form = pose(data, "tool", lu, au, path)
    source = string(data, "source", path) if "source" in data else ""
    try:
        robot = Robot(
            name=name,
            convention=convention,  # type: ignore[arg-type]
            joints=joints,
            base=base,
            tool=tool,
            source=source,
            length_unit=lu,
            angle_unit=au,
            path=None if path is None else str(path),
            dynamics=dynamics,
            mass=mass,
            pose_forms={"base": base_form, "tool": tool_form},
        )
        robot.check_extent()
    except SpecError as exc:
        raise SpecError(exc.reason, path=path, joint=exc.joint, key=exc.key) from None
    return robot


def _check_misplaced(data: dict[str, Any], path: str | Path | None) -> None:
    """A top-level key written after a ``[table]`` header lands in that table (TOML's rule): say so."""
    tables: list[tuple[str, Any]] = [(f"[{k}]", data[k]) for k in ("base", "tool") if isinstance(data.get(k), dict)]
    joints = data.get("joint")
    if isinstance(joints, list) and joints and isinstance(joints[-1], dict):
        tables.append((f"the last [[joint]] table (joint {len(joints)})", joints[-1]))
    for key in (*_REQUIRED[:-1], "source", "mass"):
        if key in data or key in _JOINT_KEYS | _DYNAMICS_KEYS:
            continue
        for where, table in tables:
            if key in table:
                raise SpecError(
                    f"is inside {where}: TOML puts every key written after a [table] header into that table; "
                    "move it above the first table",
                    path=path,
                    key=key,
                )


def _parse_dynamics(raw: dict[str, Any], k: int, lu: str, path: str | Path | None) -> LinkDynamics:
    """The optional physical keys of a [[joint]] table (mass kg, com in length_unit, inertia kg·m²)."""
    values: dict[str, Any] = {}
    for key in ("mass", "kp", "kd", "effort", "velocity"):
        if key in raw:
            values[key] = number(raw[key], path, k, key, angle=False)
    for key, n in (("com", 3), ("inertia", 6)):
        if key in raw:
            vec = raw[key]
            if not isinstance(vec, list) or len(vec) != n:
                raise SpecError(f"must be a list of {n} numbers", path=path, joint=k, key=key)
            nums = [number(v, path, k, key, angle=False) for v in vec]
            values[key] = tuple(to_si(v, lu) for v in nums) if key == "com" else tuple(nums)
    try:
        return LinkDynamics(**values)
    except SpecError as exc:
        raise SpecError(exc.reason, path=path, joint=k, key=exc.key) from None


def _parse_extending(data: dict[str, Any], path: str | Path | None, chain: tuple[Path, ...]) -> Robot:
    check_keys(data, _EXTEND_KEYS, path=path, where="top level of an extending spec")
    parent_ref = string(data, "extends", path)
    local = None if path is None else Path(path).parent / parent_ref
    bundled = bundled_spec(parent_ref)
    if local is not None and local.suffix == ".toml":
        parent = _load_file(local, chain)
    elif bundled is not None:
        parent = _load_file(bundled, chain)
    else:
        raise SpecError(f"{parent_ref!r} is neither a bundled robot nor a .toml file", path=path, key="extends")
    lu, au = units(data, path, {"length_unit": parent.length_unit, "angle_unit": parent.angle_unit})
    unit_of = {"revolute": au, "prismatic": lu}
    joints = list(parent.joints)
    rows = parent.joint_rows  # jointK names the K-th revolute or prismatic row
    overrides = data.get("override", {})
    if not isinstance(overrides, dict):
        raise SpecError("must be a table of [override.jointK] tables", path=path, key="override")
    for jkey, table in overrides.items():
        k = joint_number(jkey, len(rows), path, "override")
        if not isinstance(table, dict):
            raise SpecError("must be a table", path=path, joint=k, key=f"override.{jkey}")
        check_keys(table, _OVERRIDE_KEYS, path=path, joint=k, where=f"override.{jkey}")
        j = joints[rows[k - 1]]
        unit = unit_of[j.type]
        changes: dict[str, Any] = {}
        if "limits" in table:
            lim = limits(table["limits"], unit, au, path, k, angle=j.type == "revolute")
            changes["limits"] = (-math.pi, math.pi) if lim is None else lim
            changes["continuous"] = lim is None
        if "home" in table:
            changes["home"] = to_si(number(table["home"], path, k, "home", angle=j.type == "revolute", au=au), unit)
        elif "limits" in table:
            lo, hi = changes["limits"]
            changes["home"] = min(max(j.home, lo), hi)
        try:
            joints[rows[k - 1]] = dataclasses.replace(j, **changes)
        except SpecError as exc:
            raise SpecError(exc.reason, path=path, joint=k, key=exc.key or "limits") from None
    locks_raw = data.get("lock", {})
    if not isinstance(locks_raw, dict):
        raise SpecError("must be a table like {joint1 = 0.0}", path=path, key="lock")
    locked = dict(parent.locked)
    for jkey, value in locks_raw.items():
        k = joint_number(jkey, len(rows), path, "lock")
        j = joints[rows[k - 1]]
        locked[rows[k - 1]] = to_si(number(value, path, k, "lock", angle=j.type == "revolute", au=au), unit_of[j.type])
    name = string(data, "name", path) if "name" in data else parent.name
    source = string(data, "source", path) if "source" in data else parent.source
    try:
        robot = dataclasses.replace(
            parent,
            name=name,
            joints=tuple(joints),
            locked=locked,
            source=source,
            path=None if path is None else str(path),
        )
        robot.check_extent()
        return robot
    except SpecError as exc:
        raise SpecError(exc.reason, path=path, joint=exc.joint, key=exc.key) from None


def _parse_joint(raw: Any, k: int, lu: str, au: str, path: str | Path | None) -> Joint:
    if not isinstance(raw, dict):
        raise SpecError("must be a [[joint]] table", path=path, joint=k)
    if "type" not in raw:
        raise SpecError("missing (required): 'revolute', 'prismatic' or 'fixed'", path=path, joint=k, key="type")
    jtype = raw["type"]
    if jtype not in ("revolute", "prismatic", "fixed"):
        raise SpecError(f"must be 'revolute', 'prismatic' or 'fixed', got {jtype!r}", path=path, joint=k, key="type")
    if jtype == "fixed":
        check_keys(raw, _FIXED_KEYS, path=path, joint=k, where="a fixed [[joint]] row")
        for key in ("a", "alpha", "d"):
            if key not in raw:
                raise SpecError("missing (required)", path=path, joint=k, key=key)
        return _fixed_row(raw, k, lu, au, path)
    check_keys(raw, _JOINT_KEYS | _DYNAMICS_KEYS, path=path, joint=k, where="[[joint]]")
    if jtype == "prismatic" and "d" in raw:
        raise SpecError("a prismatic joint has no 'd' (d = q + offset); give 'theta'", path=path, joint=k, key="d")
    if jtype == "revolute" and "theta" in raw:
        raise SpecError(
            "a revolute joint has no 'theta' (theta = q + offset); give 'd'", path=path, joint=k, key="theta"
        )
    fixed = "d" if jtype == "revolute" else "theta"
    for key in ("a", "alpha", fixed, "limits"):
        if key not in raw:
            raise SpecError("missing (required)", path=path, joint=k, key=key)
    is_angle = jtype == "revolute"
    qu = au if is_angle else lu
    a = to_si(number(raw["a"], path, k, "a", angle=False), lu)
    alpha = to_si(number(raw["alpha"], path, k, "alpha", angle=True, au=au), au)
    d = to_si(number(raw["d"], path, k, "d", angle=False), lu) if jtype == "revolute" else 0.0
    theta = to_si(number(raw["theta"], path, k, "theta", angle=True, au=au), au) if jtype == "prismatic" else 0.0
    offset = to_si(number(raw["offset"], path, k, "offset", angle=is_angle, au=au), qu) if "offset" in raw else 0.0
    direction = raw.get("direction", 1)
    if isinstance(direction, bool) or direction not in (1, -1):
        raise SpecError(
            f"must be 1 or -1 (-1: the joint turns or slides against the DH z axis), got {direction!r}",
            path=path,
            joint=k,
            key="direction",
        )
    lim = limits(raw["limits"], qu, au, path, k, angle=is_angle)
    continuous = lim is None
    lo, hi = (-math.pi, math.pi) if lim is None else lim
    if "home" in raw:
        home = to_si(number(raw["home"], path, k, "home", angle=is_angle, au=au), qu)
        if not lo <= home <= hi:
            raise SpecError(f"{raw['home']} is outside the limits {raw['limits']}", path=path, joint=k, key="home")
    else:
        home = min(max(0.0, lo), hi)
    try:
        return Joint(
            type=jtype,
            a=a,
            alpha=alpha,
            d=d,
            theta=theta,
            offset=offset,
            limits=(lo, hi),
            home=home,
            direction=int(direction),
            continuous=continuous,
        )
    except SpecError as exc:
        raise SpecError(exc.reason, path=path, joint=k, key=exc.key) from None


def _fixed_row(raw: dict[str, Any], k: int, lu: str, au: str, path: str | Path | None) -> Joint:
    try:
        return Joint(
            type="fixed",
            a=to_si(number(raw["a"], path, k, "a", angle=False), lu),
            alpha=to_si(number(raw["alpha"], path, k, "alpha", angle=True, au=au), au),
            d=to_si(number(raw["d"], path, k, "d", angle=False), lu),
            theta=to_si(number(raw["theta"], path, k, "theta", angle=True, au=au), au) if "theta" in raw else 0.0,
            offset=0.0,
            limits=(0.0, 0.0),
            home=0.0,
        )
    except SpecError as exc:
        raise SpecError(exc.reason, path=path, joint=k, key=exc.key) from None
