"""Task poses from files: ``.csv`` (header ``x,y,z,qw,qx,qy,qz``) or ``.npy`` ``(N, 7)``.

Positions in metres in the mounting frame, orientations as unit quaternions in MuJoCo's order
(w, x, y, z). A quaternion whose norm is off by more than 1e-6 is refused (not silently
normalised: a wrong column order usually shows up this way), as are non-finite values, a wrong
header or shape, and an empty file; the message names the file, the row and the column.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from mjws._types import ArrayF
from mjws.errors import ArgumentError
from mjws.kinematics.transforms import quat_to_matrix

__all__ = ["COLUMNS", "check_pose_rows", "load_poses", "poses_to_transforms"]

COLUMNS = ("x", "y", "z", "qw", "qx", "qy", "qz")
_NORM_TOL = 1e-6


def load_poses(path: str | Path) -> ArrayF:
    """``(N, 7)`` rows ``x, y, z, qw, qx, qy, qz`` from a ``.csv`` or ``.npy`` file, validated."""
    p = Path(path)
    if not p.is_file():
        raise ArgumentError(f"{p}: no such file")
    if p.suffix == ".npy":
        try:
            rows = np.load(p, allow_pickle=False)
        except (ValueError, OSError) as exc:
            raise ArgumentError(f"{p}: not a numpy .npy array ({exc})") from None
        if rows.ndim != 2 or rows.shape[1] != 7 or not np.issubdtype(rows.dtype, np.number):
            raise ArgumentError(f"{p}: must be a numeric (N, 7) array of x, y, z, qw, qx, qy, qz; got {rows.shape}")
        rows = rows.astype(np.float64)
    elif p.suffix == ".csv":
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
    norms = np.linalg.norm(rows[:, 3:], axis=1)
    off = np.abs(norms - 1.0) > _NORM_TOL
    if off.any():
        r = int(np.argmax(off))
        raise ArgumentError(
            f"{p}: row {r + 1}: quaternion (qw, qx, qy, qz) has norm {norms[r]:.6g}, not 1 (MuJoCo's order: w first)"
        )


def _read_csv(p: Path) -> ArrayF:
    try:
        with p.open(newline="", encoding="utf-8") as fh:
            reader = csv.reader(fh)
            header = next(reader, None)
            if header is None or tuple(h.strip() for h in header) != COLUMNS:
                raise ArgumentError(f"{p}: the header must be {','.join(COLUMNS)}, got {','.join(header or [])!r}")
            out = []
            for n, row in enumerate(reader, start=1):
                if not row:
                    continue
                if len(row) != 7:
                    raise ArgumentError(f"{p}: row {n}: needs 7 values, got {len(row)}")
                values = []
                for col, text in zip(COLUMNS, row, strict=True):
                    try:
                        v = float(text)
                    except ValueError:
                        raise ArgumentError(f"{p}: row {n}, column {col}: not a number: {text.strip()!r}") from None
                    if not math.isfinite(v):
                        raise ArgumentError(f"{p}: row {n}, column {col}: not a finite number")
                    values.append(v)
                out.append(values)
    except UnicodeDecodeError:
        raise ArgumentError(f"{p}: not a UTF-8 text file") from None
    return np.array(out, dtype=np.float64).reshape(-1, 7)


def poses_to_transforms(rows: ArrayF) -> ArrayF:
    """``(N, 7)`` validated rows → ``(N, 4, 4)`` transforms."""
    T = np.tile(np.eye(4), (len(rows), 1, 1))
    T[:, :3, 3] = rows[:, :3]
    for n, q in enumerate(rows[:, 3:]):
        T[n, :3, :3] = quat_to_matrix(q / np.linalg.norm(q))
    return T
