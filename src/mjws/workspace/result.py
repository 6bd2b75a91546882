"""The sampled workspace as a result: its numbers, its grid and subsample, and its files.

:func:`mjws.workspace.sampling.sample_workspace` makes it; :meth:`Workspace.metrics` is the JSON object
of ``metrics.json`` and ``mjws workspace --json``; :meth:`Workspace.save` writes a ``.npz``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mjws._types import ArrayF, ArrayU32
from mjws.core.io import atomic_open

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot
    from mjws.workspace.envelope import Envelope

__all__ = ["Workspace"]


@dataclass(frozen=True, eq=False)
class Workspace:
    """A sampled workspace. Positions and bounds in the mounting (base) frame [m].

    Attributes:
        robot: Robot name.
        frame: DH frame sampled (``None``: the tool/flange).
        samples: Configurations drawn (all of them count).
        seed: The seed.
        voxel_m: Voxel edge [m].
        max_reach_m: Largest distance of the sampled origin from DH frame 0's origin [m].
        max_reach_q: The configuration that reached it.
        volume_m3: Occupied-voxel volume [m³]: every voxel hit at least once counts whole (it
            depends on the voxel size; see ``volume_continuum_m3``).
        bbox_min_m, bbox_max_m: Bounds of the sampled positions.
        grid: ``(nx, ny, nz)`` hit counts.
        grid_origin_m: The corner of voxel ``(0, 0, 0)``.
        points: ``(M, 3)`` positions of the first ``M`` samples of the *uniform* stream, whatever
            the method: an iid sample, uniform in joint space (the plotting subsample; with
            ``"refine"`` most drawn samples are refinement steps, which would not be).
        convergence: ``(samples, volume_m3)`` after each doubling.
        converged: Whether the stopping rule was met (always False for a fixed ``samples``).
        tol: The relative tolerance asked for.
        est_remaining_rel: Estimated remaining relative volume growth (geometric tail), or None.
        baseline_uniform_volume_m3: For a fixed budget with a non-uniform method: the volume that
            plain uniform sampling finds with the same number of samples (up to 1e8), for comparison.
        chao1_missing_m3: Chao1 estimate of the volume of voxels not yet hit.
        seconds: Wall time of the sampling.
        collisions: Collision-aware results (see :func:`sample_workspace`), or None.
        volume_continuum_m3: Estimated volume of the workspace itself (:mod:`mjws.workspace.continuum`) [m³].
        volume_continuum_err_m3: Its estimated error [m³].
        continuum_method: ``"revolution"`` or ``"sub-voxel"``.
        shoulder_reach_m: Largest distance from the shoulder (:mod:`mjws.kinematics.references`) [m].
        horizontal_reach_m: Largest distance from joint 1's axis [m].
        wrist_centre_reach_m: Largest distance of the wrist centre from the shoulder, for a
            spherical wrist (else None) [m].
        wrist_centre_horizontal_reach_m: Largest distance of the wrist centre from joint 1's axis [m].
        shoulder: How the shoulder was found: ``"intersecting"``, ``"common normal"``, ``"parallel"``
            (joints 1 and 2) or ``"one joint"``.
        model: The robot sampled (the envelope draws more of its samples), or None.
    """

    robot: str
    frame: int | None
    samples: int
    seed: int
    voxel_m: float
    max_reach_m: float
    max_reach_q: tuple[float, ...]
    volume_m3: float
    bbox_min_m: tuple[float, float, float]
    bbox_max_m: tuple[float, float, float]
    grid: ArrayU32
    grid_origin_m: tuple[float, float, float]
    points: ArrayF
    convergence: tuple[tuple[int, float], ...]
    converged: bool
    tol: float
    est_remaining_rel: float | None
    chao1_missing_m3: float
    seconds: float
    method: str = "uniform"
    baseline_uniform_volume_m3: float | None = None
    collisions: dict[str, Any] | None = field(default=None)
    volume_continuum_m3: float | None = None
    volume_continuum_err_m3: float | None = None
    continuum_method: str | None = None
    shoulder_reach_m: float | None = None
    horizontal_reach_m: float | None = None
    wrist_centre_reach_m: float | None = None
    wrist_centre_horizontal_reach_m: float | None = None
    shoulder: str | None = None
    model: Robot | None = field(default=None, repr=False)

    @property
    def samples_per_s(self) -> float:
        return self.samples / self.seconds if self.seconds > 0 else math.inf

    def metrics(self) -> dict[str, Any]:
        """The JSON metrics object (``metrics.json``, ``mjws workspace --json``)."""
        out: dict[str, Any] = {
            "robot": self.robot,
            "frame": "tool" if self.frame is None else self.frame,
            "samples": self.samples,
            "seed": self.seed,
            "method": self.method,
            "max_reach_m": self.max_reach_m,
            "max_reach_q": list(self.max_reach_q),
            "shoulder_reach_m": self.shoulder_reach_m,
            "horizontal_reach_m": self.horizontal_reach_m,
            "wrist_centre_reach_m": self.wrist_centre_reach_m,
            "wrist_centre_horizontal_reach_m": self.wrist_centre_horizontal_reach_m,
            "shoulder": self.shoulder,
            "volume_m3": self.volume_m3,
            "volume_continuum_m3": self.volume_continuum_m3,
            "volume_continuum_err_m3": self.volume_continuum_err_m3,
            "continuum_method": self.continuum_method,
            "voxel_m": self.voxel_m,
            "bbox_min_m": list(self.bbox_min_m),
            "bbox_max_m": list(self.bbox_max_m),
            "occupied_voxels": int(np.count_nonzero(self.grid)),
            "converged": self.converged,
            "tol": self.tol,
            "est_remaining_rel": self.est_remaining_rel,
            "chao1_missing_m3": self.chao1_missing_m3,
            "baseline_uniform_volume_m3": self.baseline_uniform_volume_m3,
            "convergence": [{"samples": n, "volume_m3": v} for n, v in self.convergence],
            "seconds": self.seconds,
            "samples_per_s": self.samples_per_s,
        }
        if self.collisions is not None:
            out["collisions"] = self.collisions
        return out

    def envelope(self, bound: str = "best", **kwargs: Any) -> Envelope:
        """A closed triangle mesh of this workspace's boundary: ``bound`` ``"best"``, ``"outer"`` or ``"inner"``
        (:func:`mjws.workspace.envelope.envelope_mesh`)."""
        from mjws.workspace.envelope import envelope_mesh  # scikit-image and trimesh only when a mesh is asked for

        return envelope_mesh(self, bound=bound, **kwargs)  # type: ignore[arg-type]

    def save(self, path: str | Path) -> None:
        """Writes grid, subsample and metrics to a ``.npz`` file, atomically."""
        with atomic_open(path, "wb") as fh:
            np.savez_compressed(
                fh,
                grid=self.grid,
                grid_origin_m=np.asarray(self.grid_origin_m),
                voxel_m=np.asarray(self.voxel_m),
                points=self.points,
                metrics=np.asarray(json.dumps(self.metrics())),
            )
