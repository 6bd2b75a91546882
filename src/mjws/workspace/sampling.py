"""Monte Carlo workspace sampling: samples → voxel occupancy → reach, volume, bounds, convergence.

The fused kernel (:func:`mjws.workspace.kernel.workspace_source`) draws each configuration from a
counter-based stream (:mod:`mjws.jit.streams`), computes the sampled frame's position and
increments its voxel in one pass (:class:`mjws.workspace.sampler.Sampler`): memory is the grid,
whatever the sample count. With ``samples=None`` the sample count doubles until the
stopping rule of :mod:`mjws.workspace.convergence` is met.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from mjws._types import ArrayF
from mjws.core.limits import MAX_SAMPLES, check_count, check_int, check_positive, check_seed
from mjws.errors import ArgumentError
from mjws.formats.load import as_robot
from mjws.jit.kernels import fk_ahead
from mjws.jit.streams import Method, draw_configurations
from mjws.kinematics.references import references
from mjws.kinematics.robot import Robot
from mjws.workspace.collisions import collision_free
from mjws.workspace.continuum import sweep_volume
from mjws.workspace.convergence import chao1_missing, remaining_growth
from mjws.workspace.result import Workspace
from mjws.workspace.sampler import Sampler

__all__ = ["sample_workspace"]

_ROUND0 = 1 << 20


def _xyz(v: ArrayF) -> tuple[float, float, float]:
    return float(v[0]), float(v[1]), float(v[2])


def _uniform_points(robot: Robot, seed: int, frame: int | None, n: int) -> ArrayF:
    """``(n, 3)`` positions of the uniform stream's first ``n`` samples (the plotting subsample)."""
    if n <= 0:
        return np.zeros((0, 3))
    return np.ascontiguousarray(robot.fk(draw_configurations(robot, seed, 0, n), frame=frame)[:, :3, 3])


def sample_workspace(
    robot: Robot | str | Path,
    samples: int | None = None,
    *,
    seed: int = 0,
    voxel: float = 0.02,
    frame: int | None = None,
    tol: float = 0.01,
    max_samples: int = 1 << 30,
    points: int = 100_000,
    method: Method = "refine",
    collisions: bool = False,
    collision_samples: int = 1_000_000,
    progress: Callable[[int, int | None], None] | None = None,
    client: Any = None,
) -> Workspace:
    """Samples the reachable workspace of ``robot``'s tool (or DH ``frame``).

    Args:
        robot: The robot (locked joints stay locked), or a bundled name or spec path for :func:`load_robot`.
        samples: Configurations to draw, exactly; ``None``: double from 2^20 until the
            estimated remaining volume growth is below ``tol`` (or ``max_samples``).
        seed: Seed of the counter-based stream.
        voxel: Voxel edge [m].
        frame: ``None`` for the tool, ``k`` for DH frame k (the paper plotted k = 5).
        tol: Relative tolerance of the convergence rule.
        max_samples: Upper bound for ``samples=None``.
        points: Size of the plotting subsample: the positions of the uniform stream's first
            ``points`` samples (at most ``samples``), whatever the method.
        method: ``"uniform"`` (iid, counter-based), ``"kronecker"`` (a randomised
            low-discrepancy R_d sequence) or ``"refine"``: a uniform pilot of 2^20 samples,
            then each doubling spends its samples on small random steps (about 2.5 voxels at
            full reach) around the configurations that hit sparsely hit voxels (at most 3
            hits), so the thin outer shell fills in. Every sample counts in ``samples``.
        collisions: Also compute the collision-free workspace with the MuJoCo scene
            (``collision_samples`` configurations, see :func:`mjws.workspace.collisions.collision_free`).
        collision_samples: Configurations checked for contacts when ``collisions``.
        progress: Called as ``progress(drawn, target)`` after each kernel call.
        client: A ``dask.distributed`` client: every draw runs as chunks on its workers
            (:mod:`mjws.jit.cluster`), the stopping rule here; bit-identical to a local run.

    Returns:
        The :class:`Workspace`.
    """
    robot = as_robot(robot)
    _check_args(robot, samples, seed, voxel, frame, tol, max_samples, points, method)
    samples, seed, voxel = None if samples is None else int(samples), int(seed), float(voxel)
    t0 = time.perf_counter()
    target = samples
    npts = min(points, samples) if samples is not None else points
    sampler = Sampler(robot, frame, seed, voxel, client)
    history: list[tuple[int, float]] = []
    converged = False
    est: float | None = None
    base = "uniform" if method == "refine" else method

    def report(drawn: int) -> None:
        if progress is not None:
            progress(drawn, target)

    def run(n: int, kind: str, *, capture: bool = False, seeds: ArrayF | None = None) -> None:
        sampler.run(n, kind, capture=capture, seeds=seeds, progress=report)

    def record() -> None:
        history.append((sampler.drawn, sampler.volume()))

    def round_(n: int) -> None:
        """One doubling: iid draws, or for "refine" steps around the sparsely hit voxels' samples."""
        if method != "refine":
            run(n, base)
            return
        seeds = sampler.sparse_seeds()
        if len(seeds):
            run(n, "perturb", capture=True, seeds=seeds)
        else:
            run(n, "uniform", capture=True)

    budget = samples if samples is not None else max_samples
    # The first round: 2^20 samples, or for a fixed budget with "refine" an eighth of it (a pilot).
    first = min(_ROUND0, budget) if method != "refine" or samples is None else min(_ROUND0, max(budget // 8, 1))
    if method == "refine":  # a uniform pilot, its second half capturing the sparse voxels' samples
        run(first - first // 2, "uniform")
        run(first // 2, "uniform", capture=True)
    else:
        run(first, base)
    if client is None and npts > 0:
        fk_ahead(robot, frame)  # the plotted points' fk: compiled in a thread while the later rounds run
    record()
    while sampler.drawn < budget:
        round_(min(sampler.drawn, budget - sampler.drawn))
        record()
        if samples is None:
            est = remaining_growth(history)
            if est is not None and est < tol:
                converged = True
                break
    counts = sampler.counts()
    volume = history[-1][1]  # recorded after the last draw
    r2, _ = sampler.best
    best_q = sampler.best_q
    baseline = None
    if samples is not None and method != "uniform" and samples <= 100_000_000:
        plain = Sampler(robot, frame, seed, voxel, client, capture=False)
        plain.run(samples)
        baseline = plain.volume()
    collision_info = None
    if collisions:
        collision_info = collision_free(robot, seed=seed, voxel=voxel, frame=frame, samples=collision_samples)
    continuum, continuum_err = _continuum(sampler)
    remaining = est if est is not None else remaining_growth(history)
    continuum_err += (remaining or 0.0) * continuum  # sampling not yet complete biases it low
    reach = np.sqrt(np.maximum(sampler.reach2, 0.0))
    wrist = sampler.reach2[2] >= 0.0
    return Workspace(
        robot=robot.name,
        frame=frame,
        samples=sampler.drawn,
        seed=seed,
        voxel_m=voxel,
        max_reach_m=math.sqrt(max(r2, 0.0)),
        max_reach_q=tuple(float(v) for v in best_q),
        volume_m3=volume,
        bbox_min_m=_xyz(sampler.mn),
        bbox_max_m=_xyz(sampler.mx),
        grid=counts.reshape(sampler.geometry.shape),
        grid_origin_m=_xyz(sampler.geometry.origin),
        points=_uniform_points(robot, seed, frame, min(npts, sampler.drawn)),
        convergence=tuple(history),
        converged=converged,
        tol=tol,
        est_remaining_rel=est if est is not None else remaining_growth(history),
        chao1_missing_m3=chao1_missing(counts, voxel),
        seconds=time.perf_counter() - t0,
        method=method,
        baseline_uniform_volume_m3=baseline,
        collisions=collision_info,
        volume_continuum_m3=continuum,
        volume_continuum_err_m3=continuum_err,
        continuum_method=sampler.sweep.method,
        shoulder_reach_m=float(reach[0]) if sampler.reach2[0] >= 0.0 else None,
        horizontal_reach_m=float(reach[1]),
        wrist_centre_reach_m=float(reach[2]) if wrist else None,
        wrist_centre_horizontal_reach_m=float(reach[3]) if wrist else None,
        shoulder=references(robot).shoulder_kind,
        model=robot,
    )


def _continuum(sampler: Sampler) -> tuple[float, float]:
    return sweep_volume(sampler.sweep, sampler.sweep_cells())


def _check_args(
    robot: Robot,
    samples: int | None,
    seed: int,
    voxel: float,
    frame: int | None,
    tol: float,
    max_samples: int,
    points: int,
    method: str,
) -> None:
    if method not in ("uniform", "kronecker", "refine"):
        raise ArgumentError(f"method must be 'uniform', 'kronecker' or 'refine', got {method!r}")
    if samples is not None:
        check_count(samples, "samples")
    check_seed(seed)
    check_positive(voxel, "voxel", unit="length in metres")
    robot.check_frame(frame)
    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not (math.isfinite(tol) and 0 < tol < 1):
        raise ArgumentError(f"tol must be in (0, 1), got {tol!r}")
    check_int(max_samples, "max_samples", low=_ROUND0 * 4, high=MAX_SAMPLES)
    check_int(points, "points", low=0, high=100_000_000)
