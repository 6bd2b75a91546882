"""A dexterity map read from a file, every field checked before use; whether a map is one of a given robot.

:meth:`DexterityMap.load <mjws.dexterity.map.DexterityMap.load>` reads the ``.npz`` with
:func:`read_map`: the metadata's types and ranges; the robot's kinematics the map records (its spec,
metres and radians, dynamics left out) as a valid spec; the cells (shape, origin, symmetry, axis,
reach bound) equal to what :func:`~mjws.dexterity.layout.map_layout` makes of that robot; the
orientation partition to what the asked count and rolls make; every array's dtype and shape to those,
and the whole to :data:`MAX_MAP_BYTES` — from the ``.npy`` headers, before any data
is read. :func:`check_map_robot` then compares the recorded robot with the one the map is used for by its
kinematics (the limits, and the mapped frame's pose at seeded configurations), not its name.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mjws.core.arrays import READ_ERRORS, read_npy
from mjws.core.limits import MAX_SAMPLES, MAX_SEED, MAX_SPEC_BYTES
from mjws.dexterity.bins import orientation_bins
from mjws.dexterity.layout import map_layout
from mjws.errors import ArgumentError, MjwsError
from mjws.kinematics.transforms import rotation_angle_between
from mjws.spec.catalog import NAME_RE
from mjws.spec.reader import parse_spec
from mjws.spec.writer import spec_toml

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["KINEMATICS_TOL", "MAX_DIRECTIONS", "MAX_MAP_BYTES", "MAX_ROLLS", "check_map_robot", "kinematics_text",
           "parse_kinematics", "read_map"]  # fmt: skip

MAX_MAP_BYTES = 2 << 30  # all threads' bitsets together, and a map file's arrays
MAX_DIRECTIONS, MAX_ROLLS = 100_000, 3600
KINEMATICS_TOL = 1e-9  # [m], [rad]: limits and poses of the same arm (a spec and its URDF differ by ~1e-15)
_META_BYTES = 16 * MAX_SPEC_BYTES  # the JSON metadata: two spec texts and a few numbers, as UTF-32
_OLD = "the map was written by an older mjws; make it again with mjws dexterity"
_OPTIONAL = ("manip_max", "manip_mean", "cond_max", "cond_mean")


def kinematics_text(robot: Robot) -> str:
    """The spec of ``robot``'s kinematics (rows, limits, locks as fixed rows, base, tool; no dynamics) a map records."""
    bare = dataclasses.replace(robot, dynamics=(), mass=None, source="the kinematics a dexterity map records")
    return spec_toml(bare)


def parse_kinematics(text: str, label: str = "<map>") -> Robot:
    """The robot of :func:`kinematics_text`'s text (data: parsed as TOML, nothing run)."""
    if len(text) > MAX_SPEC_BYTES:
        raise ArgumentError(f"{label}: the map's robot kinematics are longer than a spec may be")
    try:
        robot = parse_spec(tomllib.loads(text))
        robot.check_extent()
    except (tomllib.TOMLDecodeError, RecursionError, MjwsError) as exc:
        raise ArgumentError(f"{label}: the map's robot kinematics are not a valid spec ({exc})") from None
    return robot


def check_map_robot(kinematics: str, name: str, frame: int | None, robot: Robot, label: str) -> None:
    """Raises :class:`ArgumentError` unless the map's recorded robot moves ``frame`` like ``robot`` does.

    Same when the limits agree and the frame's poses agree at 64 seeded configurations inside them (and
    at the limits' midpoints), to :data:`KINEMATICS_TOL`: another convention of the same arm passes, another
    arm under the same name does not. The message names the first differing row and key where the two
    tables have the same rows.
    """
    mine = parse_kinematics(kinematics, label)
    other = f"a map of {name!r}, not of {robot.name!r}" if name != robot.name else f"a map of another {name!r}"
    problem = _difference(mine, robot, frame)
    if problem is not None:
        raise ArgumentError(f"{label}: {other} ({problem}; make the map of this robot with mjws dexterity)")


def _difference(mine: Robot, robot: Robot, frame: int | None) -> str | None:
    if mine.dof != robot.dof:
        return f"{mine.dof} moving joints in the map's arm, {robot.dof} in this one"
    if frame is not None and frame > robot.n_joints:
        return f"the map is of DH frame {frame}; this arm has {robot.n_joints}"
    rows = _row_difference(mine, robot)
    lo, hi = mine.limits.T
    if np.abs(mine.limits - robot.limits).max() > KINEMATICS_TOL:
        k = int(np.argmax(np.abs(mine.limits - robot.limits).max(axis=1)))
        here = robot.limits[k].tolist()
        return rows or f"joint {k + 1}'s limits are {mine.limits[k].tolist()} in the map, {here} here"
    q = np.vstack([(lo + hi) / 2.0, np.random.default_rng(0).uniform(lo, hi, (64, mine.dof))])
    Ta, Tb = mine.fk_reference(q, frame=frame), robot.fk_reference(q, frame=frame)
    pos = float(np.abs(Ta[:, :3, 3] - Tb[:, :3, 3]).max())
    rot = float(rotation_angle_between(Ta, Tb).max())
    if pos > KINEMATICS_TOL or rot > KINEMATICS_TOL:
        what = "the tool" if frame is None else f"DH frame {frame}"
        return rows or f"{what} is up to {pos:.3g} m and {rot:.3g} rad elsewhere at the same joint values"
    return None


def _row_difference(mine: Robot, robot: Robot) -> str | None:
    """The first DH key that differs, where both tables have the same convention and rows (else None)."""
    if mine.convention != robot.convention or mine.n_joints != robot.n_joints:
        return None
    for k, (a, b) in enumerate(zip(mine.joints, robot.joints, strict=True)):
        for key in ("type", "a", "alpha", "d", "theta", "offset", "direction", "limits", "continuous"):
            va, vb = getattr(a, key), getattr(b, key)
            if isinstance(va, (str, bool)) or key == "direction":
                if va != vb:
                    return f"row {k + 1}'s {key} is {va!r} in the map, {vb!r} here"
            elif np.abs(np.subtract(va, vb)).max() > KINEMATICS_TOL:
                return f"row {k + 1}'s {key} is {_num(va)} in the map, {_num(vb)} here"
    for key in ("base", "tool"):
        if np.abs(getattr(mine, key) - getattr(robot, key)).max() > KINEMATICS_TOL:
            return f"the {key} transforms differ"
    return None


def _num(v: Any) -> str:
    return f"{v:.6g}" if isinstance(v, float) else "[" + ", ".join(f"{x:.6g}" for x in v) + "]"


# ---- reading a map file --------------------------------------------------------------------------------------


def read_map(path: str | Path) -> dict[str, Any]:
    """The checked fields of the map file ``path``: the keyword arguments of :class:`DexterityMap`."""
    p = Path(path)
    if not p.is_file():
        raise ArgumentError(f"{p}: no such file (or not a regular file)")
    try:
        with zipfile.ZipFile(p) as zf:
            return _read(zf, str(p))
    except ArgumentError:
        raise
    except READ_ERRORS as exc:
        raise ArgumentError(f"{p}: not a dexterity map written by mjws ({_short(exc)})") from None


def _read(zf: zipfile.ZipFile, label: str) -> dict[str, Any]:
    names = set(zf.namelist())
    for need in ("meta.npy", "bits.npy", "hits.npy"):
        if need not in names:
            raise ArgumentError(f"{label}: not a dexterity map written by mjws (no {need.removesuffix('.npy')!r})")

    def member(name: str) -> Any:
        return lambda: zf.open(name)

    def text(shape: tuple[int, ...], dtype: np.dtype[Any]) -> None:
        if shape != () or dtype.kind != "U":
            raise ArgumentError(f"{label}: 'meta' must be a text, got a {dtype} array of shape {shape}")

    raw = read_npy(member("meta.npy"), f"{label} (meta)", max_bytes=_META_BYTES, check=text)
    try:
        meta = json.loads(str(raw))
    except (ValueError, RecursionError):
        raise ArgumentError(f"{label}: 'meta' is not valid JSON") from None
    if not isinstance(meta, dict):
        raise ArgumentError(f"{label}: 'meta' must be a JSON object")
    f = _Fields(meta, label)
    out: dict[str, Any] = {
        "robot": f.text("robot", pattern=True),
        "voxel_m": f.real("voxel_m", positive=True),
        "grid_origin_m": f.reals("grid_origin_m", 3),
        "shape": f.ints("shape", 3, low=1),
        "rolls": f.integer("rolls", 1, MAX_ROLLS),
        "asked": f.integer("asked", 1, MAX_DIRECTIONS),
        "directions": f.integer("directions", 1, 4 * MAX_DIRECTIONS),
        "samples": f.integer("samples", 0, MAX_SAMPLES),
        "seed": f.integer("seed", 0, MAX_SEED),
        "converged": f.boolean("converged"),
        "growth_rel": f.real("est_remaining_rel", optional=True),
        "seconds": f.real("seconds"),
        "spec": f.text("spec", limit=MAX_SPEC_BYTES),
        "symmetry": f.choice("symmetry", ("revolution", "sector", "none")),
        "axis": f.reals("axis", None),
        "length_m": f.real("manipulability_length_m", positive=True),
        "frame": f.integer("frame", 0, 1 << 10, optional=True),
        "kinematics": f.text("kinematics", limit=MAX_SPEC_BYTES, missing=_OLD),
    }
    _check_layout(out, label)
    cells, nw = math.prod(out["shape"]), (out["directions"] * out["rolls"] + 63) // 64
    optional = [k for k in _OPTIONAL if f"{k}.npy" in names]
    total = cells * (nw * 8 + 4 + 8 * len(optional))
    if total > MAX_MAP_BYTES:
        raise ArgumentError(f"{label}: its {out['shape']} cells need {total / 2**30:.3g} GiB, more than the "
                            f"{MAX_MAP_BYTES / 2**30:.0f} GiB bound of a dexterity map")  # fmt: skip

    def array(name: str, kind: str, itemsize: int, shape: tuple[int, ...]) -> Any:
        def check(got: tuple[int, ...], dtype: np.dtype[Any]) -> None:
            if dtype.kind != kind or dtype.itemsize != itemsize or dtype.fields is not None or got != shape:
                raise ArgumentError(f"{label}: {name!r} must be a {np.dtype(f'{kind}{itemsize}')} array of shape "
                                    f"{shape} (the metadata's), got {dtype} {got}")  # fmt: skip

        a = read_npy(member(f"{name}.npy"), f"{label} ({name})", max_bytes=MAX_MAP_BYTES, check=check)
        return np.ascontiguousarray(a, dtype=np.dtype(f"{kind}{itemsize}").newbyteorder("="))

    out["bits"] = array("bits", "u", 8, (cells, nw))
    out["hits"] = array("hits", "u", 4, tuple(out["shape"]))
    for k in optional:
        out[k] = array(k, "f", 8, tuple(out["shape"]))
    _check_arrays(out, optional, label)
    for key in ("grid_origin_m", "shape", "axis"):
        out[key] = tuple(out[key])
    return out


def _check_layout(out: dict[str, Any], label: str) -> None:
    """The cells, the partition and the reach bound against what the recorded robot gives."""
    robot = parse_kinematics(out["kinematics"], label)
    if out["frame"] is not None and out["frame"] > robot.n_joints:
        raise ArgumentError(f"{label}: 'frame' {out['frame']} is not a DH frame of the map's arm (0..{robot.n_joints})")
    if orientation_bins(out["asked"], out["rolls"]).directions != out["directions"]:
        raise ArgumentError(f"{label}: 'directions' {out['directions']} is not the partition of {out['asked']} asked")
    if not math.isclose(out["length_m"], robot.reach_bound(), rel_tol=1e-12):
        raise ArgumentError(f"{label}: 'manipulability_length_m' is not the arm's reach bound")
    try:
        lay = map_layout(robot, out["voxel_m"], out["frame"])
    except ArgumentError as exc:
        raise ArgumentError(f"{label}: 'voxel_m' does not fit the map's arm ({exc})") from None
    if lay.symmetry != out["symmetry"]:
        raise ArgumentError(f"{label}: 'symmetry' {out['symmetry']!r}: the map's arm gives {lay.symmetry!r}")
    if list(lay.map_shape) != out["shape"]:
        raise ArgumentError(f"{label}: 'shape' {out['shape']}: the map's arm gives {list(lay.map_shape)}")
    for key, want in (("grid_origin_m", lay.map_origin), ("axis", lay.map_axis)):
        got = np.asarray(out[key], dtype=np.float64)
        if got.shape != np.shape(want) or (got.size and np.abs(got - want).max() > 1e-9):
            raise ArgumentError(f"{label}: {key!r} is not where the map's arm puts it")


def _check_arrays(out: dict[str, Any], optional: list[str], label: str) -> None:
    """Bits only in cells with samples, none past the last orientation cell; finite, sane per-cell values."""
    bits, hits = out["bits"], out["hits"].reshape(-1)
    spare = (-(out["directions"] * out["rolls"])) % 64
    if spare and np.any(bits[:, -1] >> np.uint64(64 - spare)):
        raise ArgumentError(f"{label}: 'bits' has bits set past the last orientation cell")
    if any(np.any(bits[c : c + 65536][hits[c : c + 65536] == 0]) for c in range(0, len(bits), 65536)):
        raise ArgumentError(f"{label}: 'bits' marks orientations in cells with no samples ('hits' 0)")
    for k in optional:
        a = out[k]
        top = 1.0 + 1e-9 if k.startswith("cond") else math.inf
        if not (np.all(np.isfinite(a)) and a.min(initial=0.0) >= 0.0 and a.max(initial=0.0) <= top):
            raise ArgumentError(f"{label}: {k!r} must hold finite values in [0, {top:g}]")


class _Fields:
    """Typed reads of the metadata, each error naming the file and the key."""

    def __init__(self, meta: dict[str, Any], label: str) -> None:
        self.meta, self.label = meta, label

    def _get(self, key: str, optional: bool = False, missing: str | None = None) -> Any:
        if key not in self.meta and not optional:
            raise ArgumentError(f"{self.label}: 'meta' has no {key!r}" + (f" ({missing})" if missing else ""))
        return self.meta.get(key)

    def _bad(self, key: str, what: str, value: Any) -> ArgumentError:
        return ArgumentError(f"{self.label}: {key!r} must be {what}, got {_short(repr(value))}")

    def integer(self, key: str, low: int, high: int, optional: bool = False) -> Any:
        v = self._get(key, optional)
        if v is None and optional:
            return None
        if isinstance(v, bool) or not isinstance(v, int) or not low <= v <= high:
            raise self._bad(key, f"an integer in {low}..{high}", v)
        return v

    def ints(self, key: str, n: int, low: int) -> list[int]:
        v = self._get(key)
        if not isinstance(v, list) or len(v) != n or any(isinstance(x, bool) or not isinstance(x, int) for x in v):
            raise self._bad(key, f"a list of {n} integers", v)
        if min(v) < low or math.prod(v) > MAX_MAP_BYTES:
            raise self._bad(key, f"{n} integers >= {low} of a bounded product", v)
        return v

    def real(self, key: str, positive: bool = False, optional: bool = False) -> Any:
        v = self._get(key, optional)
        if v is None and optional:
            return None
        if not _finite(v) or v < 0 or (positive and v == 0):
            raise self._bad(key, "a positive finite number" if positive else "a finite number >= 0", v)
        return float(v)

    def reals(self, key: str, n: int | None) -> list[float]:
        v = self._get(key)
        ok = isinstance(v, list) and (n is None or len(v) == n) and len(v) <= 12
        if not ok or not all(_finite(x) for x in v):
            raise self._bad(key, f"a list of {n or 'up to 12'} finite numbers", v)
        return [float(x) for x in v]

    def boolean(self, key: str) -> bool:
        v = self._get(key)
        if not isinstance(v, bool):
            raise self._bad(key, "true or false", v)
        return v

    def text(self, key: str, pattern: bool = False, limit: int = 256, missing: str | None = None) -> str:
        v = self._get(key, missing=missing)
        if not isinstance(v, str) or len(v) > limit or (pattern and not NAME_RE.fullmatch(v)):
            raise self._bad(key, "a robot name" if pattern else f"a text of at most {limit} characters", v)
        return v

    def choice(self, key: str, options: tuple[str, ...]) -> str:
        v = self._get(key)
        if v not in options:
            raise self._bad(key, "one of " + ", ".join(map(repr, options)), v)
        return str(v)


def _finite(x: Any) -> bool:
    """A finite JSON number (not a bool; an integer too large for a float is not finite)."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return False
    try:
        return math.isfinite(x)
    except OverflowError:
        return False


def _short(text: object) -> str:
    s = " ".join(str(text).split())
    return s[:120] + " …" if len(s) > 120 else s
