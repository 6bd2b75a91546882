"""Task poses from files: ``.csv`` (header ``x,y,z,qw,qx,qy,qz``) or ``.npy`` ``(N, 7)``.

Positions in metres in the mounting frame, orientations as unit quaternions in MuJoCo's order
(w, x, y, z). A quaternion whose norm is off by more than 1e-6 is refused (not silently
normalised: a wrong column order usually shows up this way), as are non-finite values, a wrong
header or shape, complex or non-numeric values, an empty file and more than :data:`MAX_POSES` rows; the
message names the file, the row and the column. A ``.npy`` file's header is read first: its shape and
dtype are checked before any data is read (:func:`mjws.core.arrays.read_npy`).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np

from mjws._types import ArrayF
from mjws.core.arrays import read_npy, real_kind
from mjws.errors import ArgumentError

__all__ = [
    "COLUMNS",
    "MAX_POSES",
    "MAX_POSITION_M",
    "check_pose_rows",
    "csv_number",
    "load_poses",
    "poses_to_transforms",
]

COLUMNS = ("x", "y", "z", "qw", "qx", "qy", "qz")
MAX_POSES = 10_000_000  # rows of a pose file (0.56 GB as float64)
MAX_POSITION_M = 1e6  # |x|, |y|, |z| of a pose [m]: far beyond any arm mjws accepts, far inside float64
_NORM_TOL = 1e-6


def load_poses(path: str | Path) -> ArrayF:
    """``(N, 7)`` rows ``x, y, z, qw, qx, qy, qz`` from a ``.csv`` or ``.npy`` file, validated."""
    p = Path(path)
    if not p.is_file():
        raise ArgumentError(f"{p}: no such file")
    suffix = p.suffix.lower()
    if suffix == ".npy":
        rows = _read_npy(p)
    elif suffix == ".csv":
        rows = _read_csv(p)
    else:
        raise ArgumentError(f"{p}: poses must be a .csv (header x,y,z,qw,qx,qy,qz) or a .npy (N, 7) file")
    if not len(rows):
        raise ArgumentError(f"{p}: no poses")
    check_pose_rows(p, rows)
    return rows


def check_pose_rows(p: Path, rows: ArrayF) -> None:
    """Refuses a non-finite value or a quaternion whose norm is off by more than 1e-6, naming ``p``'s row."""
    bad = ~np.isfinite(rows)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise ArgumentError(f"{p}: row {r + 1}, column {COLUMNS[c]}: not a finite number")
    far = np.abs(rows[:, :3]) > MAX_POSITION_M
    if far.any():
        r, c = np.argwhere(far)[0]
        bound = f"beyond the {MAX_POSITION_M:g} m bound on positions"
        raise ArgumentError(f"{p}: row {r + 1}, column {COLUMNS[c]}: {bound}")
    with np.errstate(over="ignore"):  # a huge quaternion's norm is inf: refused below, without numpy's warning
        norms = np.linalg.norm(rows[:, 3:], axis=1)
    off = ~(np.abs(norms - 1.0) <= _NORM_TOL)
    if off.any():
        r = int(np.argmax(off))
        raise ArgumentError(
            f"{p}: row {r + 1}: quaternion (qw, qx, qy, qz) has norm {norms[r]:.6g}, not 1 (MuJoCo's order: w first)"
        )


def _read_npy(p: Path) -> ArrayF:
    def check(shape: tuple[int, ...], dtype: np.dtype[Any]) -> None:
        if len(shape) != 2 or shape[1] != 7 or not real_kind(dtype):
            kind = "complex" if dtype.kind == "c" else str(dtype)
            raise ArgumentError(
                f"{p}: must be a real-valued (N, 7) array of x, y, z, qw, qx, qy, qz; got {kind} {shape}"
            )
        if shape[0] > MAX_POSES:
            raise ArgumentError(f"{p}: {shape[0]} poses, more than the bound of {MAX_POSES}; split the file")

    rows = read_npy(lambda: p.open("rb"), str(p), max_bytes=MAX_POSES * 7 * 8, check=check)
    return np.asarray(rows, dtype=np.float64)


def csv_number(p: Path, n: int, col: str, text: str) -> float:
    """The finite number in row ``n``, column ``col`` of the CSV file ``p``; one line naming all three otherwise."""
    try:
        v = float(text)
    except ValueError:
        raise ArgumentError(f"{p}: row {n}, column {col}: not a number: {text.strip()!r}") from None
    if not math.isfinite(v):
        raise ArgumentError(f"{p}: row {n}, column {col}: not a finite number")
    return v


def _read_csv(p: Path) -> ArrayF:
    try:
        with p.open(newline="", encoding="utf-8") as fh:
            reader = csv.reader(fh)
            header = next(reader, None)
            if header is None or tuple(h.strip() for h in header) != COLUMNS:
                raise ArgumentError(f"{p}: the header must be {','.join(COLUMNS)}, got {','.join(header or [])!r}")
            out: list[list[float]] = []
            for n, row in enumerate(reader, start=1):
                if not row:
                    continue
                if len(out) >= MAX_POSES:
                    raise ArgumentError(f"{p}: more than the bound of {MAX_POSES} poses; split the file")
                if len(row) != 7:
                    raise ArgumentError(f"{p}: row {n}: needs 7 values, got {len(row)}")
                out.append([csv_number(p, n, col, text) for col, text in zip(COLUMNS, row, strict=True)])
    except UnicodeDecodeError:
        raise ArgumentError(f"{p}: not a UTF-8 text file") from None
    return np.array(out, dtype=np.float64).reshape(-1, 7)


def poses_to_transforms(rows: ArrayF) -> ArrayF:
    """``(N, 7)`` validated rows → ``(N, 4, 4)`` transforms (vectorised; the quaternions normalised first).

    The rotation is the unit quaternion's, entry by entry as MuJoCo's ``mju_quat2Mat`` writes it
    (``tests/formats/test_poses.py`` compares them).
    """
    q = rows[:, 3:] / np.linalg.norm(rows[:, 3:], axis=1, keepdims=True)
    w, x, y, z = q.T
    T = np.zeros((len(rows), 4, 4))
    T[:, :3, 3] = rows[:, :3]
    T[:, 3, 3] = 1.0
    T[:, 0, 0] = w * w + x * x - y * y - z * z
    T[:, 0, 1] = 2.0 * (x * y - w * z)
    T[:, 0, 2] = 2.0 * (x * z + w * y)
    T[:, 1, 0] = 2.0 * (x * y + w * z)
    T[:, 1, 1] = w * w - x * x + y * y - z * z
    T[:, 1, 2] = 2.0 * (y * z - w * x)
    T[:, 2, 0] = 2.0 * (x * z - w * y)
    T[:, 2, 1] = 2.0 * (y * z + w * x)
    T[:, 2, 2] = w * w - x * x - y * y + z * z
    return T
