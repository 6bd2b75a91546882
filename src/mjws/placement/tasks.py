"""Task poses of a cell: where the tool must go, in the world frame, with names and weights.

The file format is ``mjws reach``'s (:mod:`mjws.formats.poses`): ``.csv`` with the columns
``x,y,z,qw,qx,qy,qz`` (metres, a unit quaternion in MuJoCo's order) or ``.npy`` ``(N, 7)`` — here in the
**world** frame of the cell, not the arm's mounting frame. A ``.csv`` may add a ``name`` column (a label
for the reports) and a ``weight`` column (a finite number ≥ 0, default 1: how much the task counts in a
placement's coverage), anywhere in the header. Every value is checked as ``mjws reach`` checks it; a
problem names the file, the row and the column.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.errors import ArgumentError
from mjws.formats.poses import COLUMNS, check_pose_rows, csv_number, load_poses, poses_to_transforms

__all__ = ["Tasks", "as_tasks", "load_tasks"]

_EXTRA = ("name", "weight")
MAX_TASKS = 100_000  # each is an IK problem at every verified base


@dataclass(frozen=True, eq=False)
class Tasks:
    """Task poses in the world frame.

    Attributes:
        poses: ``(N, 4, 4)`` tool poses [m].
        names: ``N`` labels (``"task 1"``… where the file names none).
        weights: ``(N,)`` weights ≥ 0 (1 where the file gives none), not all zero.
        path: The file they came from, if any.
    """

    poses: ArrayF
    names: tuple[str, ...]
    weights: ArrayF
    path: str | None = None

    def __len__(self) -> int:
        return len(self.poses)

    def rows(self) -> ArrayF:
        """``(N, 7)`` rows ``x, y, z, qw, qx, qy, qz`` (the file format)."""
        from mjws.kinematics.transforms import matrix_to_quat

        return np.array([[*T[:3, 3], *matrix_to_quat(T[:3, :3])] for T in self.poses])


def _default_names(n: int) -> tuple[str, ...]:
    return tuple(f"task {k + 1}" for k in range(n))


def _check_count(n: int, where: str) -> None:
    if n == 0:
        raise ArgumentError(f"{where}: no task poses")
    if n > MAX_TASKS:
        raise ArgumentError(f"{where}: {n} task poses; at most {MAX_TASKS}")


def load_tasks(path: str | Path) -> Tasks:
    """The tasks of a ``.csv`` (optional ``name`` and ``weight`` columns) or ``.npy`` ``(N, 7)`` file."""
    p = Path(path)
    if p.suffix.lower() != ".csv" or not p.is_file():
        rows = load_poses(p)  # .npy, or the one-line error for a missing file or another suffix
        _check_count(len(rows), str(p))
        return Tasks(poses_to_transforms(rows), _default_names(len(rows)), np.ones(len(rows)), str(p))
    try:
        with p.open(newline="", encoding="utf-8") as fh:
            table = [row for row in csv.reader(fh) if row]
    except UnicodeDecodeError:
        raise ArgumentError(f"{p}: not a UTF-8 text file") from None
    except OSError as exc:
        raise ArgumentError(f"{p}: cannot read: {exc.strerror or exc}") from None
    if not table:
        raise ArgumentError(f"{p}: no task poses (an empty file)")
    header = [h.strip() for h in table[0]]
    missing = [c for c in COLUMNS if c not in header]
    unknown = [h for h in header if h not in COLUMNS and h not in _EXTRA]
    if missing or unknown or len(set(header)) != len(header):
        raise ArgumentError(
            f"{p}: the header must hold {','.join(COLUMNS)} (and optionally name, weight), each once; got "
            f"{','.join(header)!r}"
        )
    body = table[1:]
    _check_count(len(body), str(p))
    col = {h: k for k, h in enumerate(header)}
    values = np.empty((len(body), 7))
    weights = np.ones(len(body))
    names = list(_default_names(len(body)))
    for n, row in enumerate(body, start=1):
        if len(row) != len(header):
            raise ArgumentError(f"{p}: row {n}: needs {len(header)} values, got {len(row)}")
        for k, c in enumerate(COLUMNS):
            values[n - 1, k] = csv_number(p, n, c, row[col[c]])
        if "weight" in col:
            w = csv_number(p, n, "weight", row[col["weight"]])
            if w < 0:
                raise ArgumentError(f"{p}: row {n}, column weight: must be >= 0, got {w:g}")
            weights[n - 1] = w
        if "name" in col and row[col["name"]].strip():
            names[n - 1] = row[col["name"]].strip()
    check_pose_rows(p, values)
    if not weights.sum() > 0:
        raise ArgumentError(f"{p}: column weight: every weight is 0")
    return Tasks(poses_to_transforms(values), tuple(names), weights, str(p))


def as_tasks(tasks: Tasks | str | Path | npt.ArrayLike) -> Tasks:
    """``tasks`` itself, a task file, or ``(N, 4, 4)`` poses / ``(N, 7)`` rows in the world frame."""
    if isinstance(tasks, Tasks):
        return tasks
    if isinstance(tasks, (str, Path)):
        return load_tasks(tasks)
    arr = np.asarray(tasks, dtype=np.float64)
    if arr.ndim == 2 and arr.shape == (4, 4):
        arr = arr[None]
    if arr.ndim == 2 and arr.shape[1] == 7:
        check_pose_rows(Path("tasks"), arr)
        arr = poses_to_transforms(arr)
    if arr.ndim != 3 or arr.shape[1:] != (4, 4):
        raise ArgumentError(f"tasks must be a task file, (N, 4, 4) poses or (N, 7) rows; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ArgumentError("tasks must be finite")
    R = arr[:, :3, :3]
    if np.abs(R @ np.swapaxes(R, 1, 2) - np.eye(3)).max() > 1e-6:
        raise ArgumentError("tasks' rotation parts must be orthonormal (within 1e-6)")
    _check_count(len(arr), "tasks")
    return Tasks(arr.copy(), _default_names(len(arr)), np.ones(len(arr)))
