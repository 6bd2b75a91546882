"""The answer of a placement search: the best base, the verified candidates, each task there, as JSON."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.core.io import atomic_write_text, json_text

if TYPE_CHECKING:
    from mjws.dexterity.map import DexterityMap
    from mjws.kinematics.robot import Robot
    from mjws.placement.cell import Cell
    from mjws.placement.tasks import Tasks
    from mjws.placement.verify import Verified

__all__ = ["Placement"]


def _base(b: ArrayF) -> dict[str, float]:
    return {"x": float(b[0]), "y": float(b[1]), "z": float(b[2]), "yaw_rad": float(b[3])}


@dataclass(frozen=True, eq=False)
class Placement:
    """Where to mount the arm (:func:`mjws.place_base`).

    Attributes:
        robot: The arm.
        tasks: The task poses (world frame).
        cell: The cell.
        best: The best base: ``x``, ``y``, ``z`` [m], ``yaw_rad``, ``coverage`` (verified, weighted),
            ``coverage_at_margin`` (the worst over the ``±margin_m`` displacements), ``reached`` (tasks),
            ``tasks``, ``margin_m``, ``rank_by``.
        candidates: The verified candidates, best first: the base, ``map_score``, ``map_score_at_margin``,
            ``coverage``, ``reached``, ``worst_manipulability``.
        per_task: At the best base, per task: ``task`` (1-based), ``name``, ``reached``, ``q``, ``pos_err_m``,
            ``rot_err_rad``, ``collision_free`` (None where IK found no solution), ``contact`` (the pair, or
            None), ``manipulability``.
        map_metrics: The dexterity map's JSON summary.
        candidates_scored: Candidate bases scored by the map.
        seconds: Wall time of the search.
        base: ``(4,)`` the best base ``x, y, z, yaw``.
        q: ``(T, dof)`` the configurations at the best base.
        reached: ``(T,)`` reached at the best base.
        xs, ys: The grid of the mount's x and y [m].
        score_xy: ``(X, Y)`` the best map score over the yaws at each grid point.
    """

    robot: Robot
    tasks: Tasks
    cell: Cell
    best: dict[str, Any]
    candidates: list[dict[str, Any]]
    per_task: list[dict[str, Any]]
    map_metrics: dict[str, Any]
    candidates_scored: int
    seconds: float
    base: ArrayF = field(repr=False)
    q: ArrayF = field(repr=False)
    reached: npt.NDArray[np.bool_] = field(repr=False)
    xs: ArrayF = field(repr=False)
    ys: ArrayF = field(repr=False)
    score_xy: ArrayF = field(repr=False)

    @classmethod
    def build(cls, *, robot: Robot, tasks: Tasks, cell: Cell, dmap: DexterityMap, bases: ArrayF,
              picked: list[tuple[int, int, int]], S: ArrayF, Sm: ArrayF, ver: Verified, coverage: ArrayF,
              worst: ArrayF, rank: npt.NDArray[np.intp], coverage_at_margin: float, margin_m: float, xs: ArrayF,
              ys: ArrayF, yaws: ArrayF, candidates_scored: int, seconds: float, rank_by: str) -> Placement:  # fmt: skip
        """Assembles the result of :func:`~mjws.placement.search.place_base`."""
        b = int(rank[0])
        reached = ver.reached[b]
        candidates = [
            {**_base(bases[i]), "map_score": float(S[picked[i]]), "map_score_at_margin": float(Sm[picked[i]]),
             "coverage": float(coverage[i]), "reached": int(ver.reached[i].sum()),
             "worst_manipulability": float(worst[i])}
            for i in (int(r) for r in rank)
        ]  # fmt: skip
        per_task = [{"task": t + 1, "name": tasks.names[t], **ver.record(b, t)} for t in range(len(tasks))]
        best = {**_base(bases[b]), "coverage": float(coverage[b]), "coverage_at_margin": coverage_at_margin,
                "reached": int(reached.sum()), "tasks": len(tasks), "margin_m": margin_m,
                "rank_by": rank_by}  # fmt: skip
        return cls(robot, tasks, cell, best, candidates, per_task, dmap.metrics(), candidates_scored, seconds,
                   bases[b].copy(), ver.q[b].copy(), reached.copy(), xs, ys, S.max(axis=0))  # fmt: skip

    @property
    def all_reached(self) -> bool:
        """Every task reached at the best base."""
        return bool(np.all(self.reached))

    def to_json(self) -> dict[str, Any]:
        """The result as the JSON object ``mjws place --json`` prints (keys in the README)."""
        return {
            "robot": self.robot.name,
            "tasks": {"file": self.tasks.path, "count": len(self.tasks)},
            "scene": self.cell.label,
            "best": self.best,
            "candidates": self.candidates,
            "per_task": self.per_task,
            "map": self.map_metrics,
            "candidates_scored": self.candidates_scored,
            "seconds": self.seconds,
        }

    def save(self, path: str | Path) -> Path:
        """Writes :meth:`to_json` to ``path`` (``.json``), atomically."""
        return atomic_write_text(path, json_text(self.to_json()))
