"""The typed values of a spec file: numbers and expressions, limits, units, keys, base and tool poses.

Every problem raises :class:`~mjws.errors.SpecError` naming the file, the joint (the 1-based
``[[joint]]`` table) and the key, and what would have been accepted. Strings are parsed by the
grammar of :mod:`mjws.spec.expressions`, never evaluated.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from mjws._types import ArrayF
from mjws.core.units import ANGLE_UNITS, LENGTH_UNITS, to_si
from mjws.errors import SpecError
from mjws.kinematics.transforms import quat_to_matrix, xyz_rpy_to_transform
from mjws.spec.expressions import parse_expression

__all__ = ["check_keys", "joint_number", "limits", "number", "pose", "string", "units"]

PathLike = str | Path | None
_JOINT_KEY_RE = re.compile(r"joint([1-9][0-9]*)")
_POSE_KEYS = {"xyz", "rpy", "quat", "matrix"}


def check_keys(
    table: dict[str, Any], allowed: set[str], *, path: PathLike, where: str, joint: int | None = None
) -> None:
    """Raises for the first key of ``table`` not in ``allowed`` (the message lists the allowed ones)."""
    for key in table:
        if key not in allowed:
            raise SpecError(
                f"unknown key in {where}; allowed: {', '.join(sorted(allowed))}", path=path, joint=joint, key=key
            )


def string(data: dict[str, Any], key: str, path: PathLike) -> str:
    """``data[key]`` as a string."""
    value = data[key]
    if not isinstance(value, str):
        raise SpecError(f"must be a string, got {type(value).__name__}", path=path, key=key)
    return value


def units(data: dict[str, Any], path: PathLike, defaults: dict[str, str]) -> tuple[str, str]:
    """``(length_unit, angle_unit)`` of the document (``defaults`` where absent)."""
    out = []
    for key, table in (("length_unit", LENGTH_UNITS), ("angle_unit", ANGLE_UNITS)):
        value = string(data, key, path) if key in data else defaults[key]
        if value not in table:
            raise SpecError(f"must be one of {', '.join(table)}, got {value!r}", path=path, key=key)
        out.append(value)
    return out[0], out[1]


def joint_number(jkey: str, n: int, path: PathLike, key: str) -> int:
    """The ``K`` of a ``jointK`` key, checked to be a joint number ``1..n``."""
    m = _JOINT_KEY_RE.fullmatch(jkey)
    if m is None or not 1 <= int(m.group(1)) <= n:
        raise SpecError(f"{jkey!r} is not a joint; use joint1..joint{n}", path=path, key=key)
    return int(m.group(1))


def number(value: Any, path: PathLike, joint: int | None, key: str, *, angle: bool, au: str = "rad") -> float:
    """A finite number, or an expression string such as ``"-pi/2"`` or ``"-(156.4+128.4)"``."""
    if isinstance(value, bool):
        raise SpecError("must be a number, got a boolean", path=path, joint=joint, key=key)
    example = '1.57, "pi/2", "-3*pi/4"' if angle else '0.5, "-(156.4+128.4)"'
    if isinstance(value, (int, float)):
        if isinstance(value, int) and abs(value) > 10**20:  # 401 digits would not even print in one line
            raise SpecError(
                f"an integer of {len(str(abs(value)))} digits is beyond every bound; write a float",
                path=path,
                joint=joint,
                key=key,
            )
        x = float(value)
    elif isinstance(value, str):
        if angle and "pi" in value and au == "deg":
            raise SpecError(
                f"{value!r} uses pi but angle_unit is 'deg'; write degrees or set angle_unit = 'rad'",
                path=path,
                joint=joint,
                key=key,
            )
        try:
            x = parse_expression(value)
        except ValueError as exc:
            raise SpecError(f"not an expression ({exc}); e.g. {example}", path=path, joint=joint, key=key) from None
    else:
        raise SpecError(
            f"must be a number or an expression string, got {type(value).__name__}", path=path, joint=joint, key=key
        )
    if not math.isfinite(x):
        raise SpecError(f"must be finite, got {x!r}", path=path, joint=joint, key=key)
    return x


def limits(
    value: Any, unit: str, au: str, path: PathLike, joint: int, *, angle: bool = True
) -> tuple[float, float] | None:
    """``[min, max]`` in SI; ``None`` for ``"continuous"`` (revolute joints only)."""
    if value == "continuous":
        if not angle:
            raise SpecError("only a revolute joint can be continuous", path=path, joint=joint, key="limits")
        return None
    if not isinstance(value, list) or len(value) != 2:
        raise SpecError(
            'must be a list [min, max] of two numbers (or "continuous" for a revolute joint)',
            path=path,
            joint=joint,
            key="limits",
        )
    lo, hi = (to_si(number(v, path, joint, "limits", angle=angle, au=au), unit) for v in value)
    if not lo < hi:
        raise SpecError(f"min must be below max, got [{value[0]}, {value[1]}]", path=path, joint=joint, key="limits")
    return lo, hi


_WORDS = {3: "three", 4: "four"}


def _vector(table: dict[str, Any], sub: str, n: int, key: str, path: PathLike, *, angle: bool, au: str) -> list[float]:
    raw = table[sub]
    if not isinstance(raw, list) or len(raw) != n:
        raise SpecError(f"must be a list of {_WORDS[n]} numbers", path=path, key=f"{key}.{sub}")
    return [number(v, path, None, f"{key}.{sub}", angle=angle, au=au) for v in raw]


def pose(data: dict[str, Any], key: str, lu: str, au: str, path: PathLike) -> tuple[ArrayF, str]:
    """The 4×4 transform of ``[base]`` or ``[tool]`` and the form it was written in.

    Forms: ``xyz`` (length_unit) with ``rpy`` (angle_unit, URDF: ``R = Rz(yaw) Ry(pitch) Rx(roll)``)
    or ``quat`` (``w, x, y, z``, MuJoCo's order, normalised); or ``matrix`` alone (4×4, its
    translation in length_unit, a rigid transform within 1e-9, made exactly orthonormal).
    """
    if key not in data:
        return np.eye(4), "rpy"
    table = data[key]
    if not isinstance(table, dict):
        raise SpecError("must be a table with xyz and rpy, quat or matrix", path=path, key=key)
    check_keys(table, _POSE_KEYS, path=path, where=f"[{key}]")
    if "matrix" in table:
        if len(table) > 1:
            other = sorted(set(table) - {"matrix"})[0]
            raise SpecError("matrix holds the whole transform: give it alone", path=path, key=f"{key}.{other}")
        return _matrix(table["matrix"], key, lu, path), "matrix"
    if "rpy" in table and "quat" in table:
        raise SpecError("give rpy or quat, not both", path=path, key=f"{key}.quat")
    xyz = _vector(table, "xyz", 3, key, path, angle=False, au=au) if "xyz" in table else [0.0, 0.0, 0.0]
    xyz = [to_si(v, lu) for v in xyz]
    if "quat" in table:
        q = np.array(_vector(table, "quat", 4, key, path, angle=False, au=au))
        norm = float(np.linalg.norm(q))
        if not (math.isfinite(norm) and norm > 1e-12):
            raise SpecError(
                f"must be a non-zero quaternion (w, x, y, z), got {q.tolist()}", path=path, key=f"{key}.quat"
            )
        out = np.eye(4)
        out[:3, :3] = quat_to_matrix(q / norm)
        out[:3, 3] = xyz
        return out, "quat"
    rpy = _vector(table, "rpy", 3, key, path, angle=True, au=au) if "rpy" in table else [0.0, 0.0, 0.0]
    return xyz_rpy_to_transform(xyz, [to_si(v, au) for v in rpy]), "rpy"


def _matrix(raw: Any, key: str, lu: str, path: PathLike) -> ArrayF:
    where = f"{key}.matrix"
    if not isinstance(raw, list) or len(raw) != 4 or not all(isinstance(r, list) and len(r) == 4 for r in raw):
        raise SpecError("must be a 4x4 list of lists (rows)", path=path, key=where)
    m = np.array([[number(v, path, None, where, angle=False) for v in row] for row in raw])
    R = m[:3, :3]
    if not np.allclose(m[3], [0.0, 0.0, 0.0, 1.0], rtol=0.0, atol=1e-9):
        raise SpecError(f"last row must be [0, 0, 0, 1], got {m[3].tolist()}", path=path, key=where)
    err = float(np.abs(R.T @ R - np.eye(3)).max())
    if err > 1e-9 or np.linalg.det(R) < 0:
        raise SpecError(
            f"rotation part is not a rotation (|RᵀR − I| = {err:.2g}, det {np.linalg.det(R):.6g}; "
            "needs orthonormal within 1e-9 and det +1)",
            path=path,
            key=where,
        )
    u, _, vt = np.linalg.svd(R)
    out = np.eye(4)
    out[:3, :3] = u @ vt  # the nearest rotation: within 1e-9 of what was written, exactly orthonormal
    out[:3, 3] = [to_si(v, lu) for v in m[:3, 3]]
    return out
