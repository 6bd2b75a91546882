"""Monte Carlo workspace: samples → voxel occupancy → reach, volume, bounds, convergence.

The fused kernel (:func:`mjws.kernels.workspace_source`) draws each configuration from a
counter-based stream, computes the sampled frame's position and increments its voxel in
one pass: memory is the grid and the plotting subsample, whatever the sample count.
Per-thread grids are integer counts summed at the end, and every sample's joint values
depend only on (seed, sample index), so the same seed gives the same numbers at any
thread count.

Volume convergence: uniform joint-space sampling finds the thinly hit outer shell (the
arm nearly stretched) last, so the occupied-voxel volume grows with the sample count.
With ``samples=None`` the sample count doubles until the estimated remaining growth is
below ``tol``: from the last two doublings' growths ``Δ₁, Δ₂`` (ratio ``ρ = Δ₂/Δ₁``) the
remaining growth is the geometric tail ``Δ₂·ρ/(1-ρ)``. The Chao1 estimate of voxels not
yet seen (``f₁²/2f₂`` from the voxels hit once and twice) is reported beside it.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from mjws.kernels import (
    WS_STATS,
    kronecker_shifts,
    num_threads,
    robot_kernel,
    run_chunks,
    splitmix_key,
    workspace_source,
)
from mjws.robot import Robot

__all__ = ["MAX_GRID_VOXELS", "Workspace", "draw_configurations", "sample_workspace"]

ArrayF = npt.NDArray[np.float64]
MAX_GRID_VOXELS = 150_000_000  # per thread, uint32: 0.6 GB (refinement adds as much again for its marks)
_ROUND0 = 1 << 20
_CALL = 1 << 22  # samples per kernel call (progress granularity)
Method = Literal["uniform", "kronecker", "refine"]


@dataclass(frozen=True, eq=False)
class Workspace:
    """A sampled workspace. Positions and bounds in the mounting (base) frame [m].

    Attributes:
        robot: Robot name.
        frame: DH frame sampled (``None``: the tool/flange).
        samples: Configurations drawn (all of them count).
        seed: The seed.
        voxel_m: Voxel edge [m].
        max_reach_m: Largest distance of the sampled origin from DH frame 0's origin.
        max_reach_q: The configuration that reached it.
        volume_m3: Occupied-voxel volume.
        bbox_min_m, bbox_max_m: Bounds of the sampled positions.
        grid: ``(nx, ny, nz)`` hit counts.
        grid_origin_m: The corner of voxel ``(0, 0, 0)``.
        points: ``(M, 3)`` positions of the first ``M`` samples (a uniform random subsample).
        convergence: ``(samples, volume_m3)`` after each doubling.
        converged: Whether the stopping rule was met (always False for a fixed ``samples``).
        tol: The relative tolerance asked for.
        est_remaining_rel: Estimated remaining relative volume growth (geometric tail), or None.
        baseline_uniform_volume_m3: For a fixed budget with a non-uniform method: the volume that
            plain uniform sampling finds with the same number of samples (up to 1e8), for comparison.
        chao1_missing_m3: Chao1 estimate of the volume of voxels not yet hit.
        seconds: Wall time of the sampling.
        collisions: Collision-aware results (see :func:`sample_workspace`), or None.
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
    grid: npt.NDArray[np.uint32]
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
            "volume_m3": self.volume_m3,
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

    def save(self, path: str) -> None:
        """Writes grid, subsample and metrics to a ``.npz`` file, atomically."""
        import json

        from mjws.io import atomic_open

        with atomic_open(path, "wb") as fh:
            np.savez_compressed(
                fh,
                grid=self.grid,
                grid_origin_m=np.asarray(self.grid_origin_m),
                voxel_m=np.asarray(self.voxel_m),
                points=self.points,
                metrics=np.asarray(json.dumps(self.metrics())),
            )


def _grid_geometry(robot: Robot, voxel: float) -> tuple[ArrayF, tuple[int, int, int]]:
    """Grid corner and shape: a cube around DH frame 0 holding every reachable point, aligned to it."""
    center = robot.base[:3, 3]
    half = math.ceil(robot.reach_bound() / voxel) + 1
    n = 2 * half
    if n**3 > MAX_GRID_VOXELS:
        raise ValueError(
            f"voxel {voxel} m needs a {n}^3 grid for a {robot.reach_bound():.3f} m reach: "
            f"more than {MAX_GRID_VOXELS:.0e} voxels; "
            f"use a voxel >= {2.1 * robot.reach_bound() / MAX_GRID_VOXELS ** (1 / 3):.4f} m"
        )
    return center - half * voxel, (n, n, n)


class _Sampler:
    """Runs the fused kernels over sample ranges, accumulating counts, statistics and captures."""

    def __init__(self, robot: Robot, frame: int | None, seed: int, voxel: float, npts: int) -> None:
        self.robot = robot
        self.frame = frame
        self.key = np.uint64(splitmix_key(seed))
        self.key_perturb = np.uint64(splitmix_key(splitmix_key(seed) ^ 0x5BD1E995))
        self.shifts = np.array(kronecker_shifts(seed, robot.dof), dtype=np.uint64)
        lo, hi = robot.limits.T
        self.lo = np.ascontiguousarray(lo)
        self.span = np.ascontiguousarray(hi - lo)
        self.origin, self.shape = _grid_geometry(robot, voxel)
        self.voxel = voxel
        self.inv = 1.0 / voxel
        # Refinement steps: ~2.5 voxels at full reach (revolute, rad) or 2.5 voxels (prismatic, m).
        kinds = [robot.joints[i].type for i in robot.free]
        self.sig = np.array([2.5 * voxel / robot.reach_bound() if t == "revolute" else 2.5 * voxel for t in kinds])
        self.center = np.ascontiguousarray(robot.base[:3, 3])
        self.threads = num_threads()
        size = int(np.prod(self.shape))
        self.grids = [np.zeros(size, dtype=np.uint32) for _ in range(self.threads)]
        self.no_prev = np.zeros(1, dtype=np.uint32)
        self.npts = npts
        self.pts = np.zeros(3 * npts)
        self.best = (-1.0, -1)
        self.best_q = np.zeros(robot.dof)
        self.mn = np.full(3, np.inf)
        self.mx = np.full(3, -np.inf)
        self.drawn = 0
        # Captured (voxel, configuration) pairs, merged to the first per voxel when seeds are needed.
        self.captures: list[tuple[npt.NDArray[np.int64], ArrayF]] = []
        self.marks: list[npt.NDArray[np.uint32]] = []
        self.call_id = 0

    def _kernel(self, method: str) -> Callable[..., None]:
        return robot_kernel(self.robot, f"ws_{method}", self.frame, lambda r, f: workspace_source(r, f, method), "ws")

    def draw(self, n: int, method: str = "uniform", *, capture: bool = False, seeds: ArrayF | None = None) -> None:
        """Draws the next ``n`` samples (indices ``drawn … drawn + n - 1``)."""
        kernel = self._kernel(method)
        start, stop = self.drawn, self.drawn + n
        per = -(-(stop - start) // self.threads)
        spans = [(start + t * per, min(stop, start + (t + 1) * per)) for t in range(self.threads)]
        dof = self.robot.dof
        stats = np.zeros((self.threads, WS_STATS + dof))
        seed_arr = np.ascontiguousarray(seeds.reshape(-1) if seeds is not None else np.zeros(dof))
        nseeds = max(1, len(seed_arr) // dof)
        prev = self.counts() if capture else self.no_prev
        capmax = min(per, prev.size) if capture else 0
        cap_v = np.zeros((self.threads, max(capmax, 1)), dtype=np.int64)
        cap_q = np.zeros((self.threads, max(capmax, 1) * dof))
        if capture and not self.marks:
            self.marks = [np.zeros(prev.size, dtype=np.uint32) for _ in range(self.threads)]
        self.call_id += 1
        marks = self.marks or [self.no_prev] * self.threads
        key = self.key_perturb if method == "perturb" else self.key
        nx, ny, nz = self.shape

        def work(t: int) -> None:
            a, b = spans[t]
            if b > a:
                kernel(key, self.shifts, seed_arr, nseeds, self.sig, a, b, self.lo, self.span, self.origin,
                       self.inv, nx, ny, nz, self.grids[t], prev, self.pts, self.npts, self.center, stats[t],
                       cap_v[t], cap_q[t], capmax, marks[t], np.uint32(self.call_id))  # fmt: skip

        def work_range(a: int, b: int) -> None:
            for t in range(a, b):
                work(t)

        run_chunks(work_range, self.threads, align=1, min_chunk=1)
        for t in range(self.threads):
            if spans[t][1] <= spans[t][0]:
                continue
            r2, idx = float(stats[t, 0]), int(stats[t, 1])
            # Ties go to the lower index, so the winner does not depend on the split.
            if r2 > self.best[0] or (r2 == self.best[0] and idx < self.best[1]):
                self.best = (r2, idx)
                self.best_q = stats[t, WS_STATS:].copy()
            self.mn = np.minimum(self.mn, stats[t, 2:5])
            self.mx = np.maximum(self.mx, stats[t, 5:8])
        if capture:
            # Thread t's captures are in index order and its span precedes thread t+1's:
            # concatenated, they are in global index order whatever the thread count.
            counts = [int(stats[t, 8]) for t in range(self.threads)]
            new_v = np.concatenate([cap_v[t, : counts[t]] for t in range(self.threads)])
            new_q = np.concatenate([cap_q[t, : counts[t] * dof].reshape(-1, dof) for t in range(self.threads)])
            self.captures.append((new_v, new_q))
        self.drawn = stop

    def run(
        self,
        n: int,
        method: str = "uniform",
        *,
        capture: bool = False,
        seeds: ArrayF | None = None,
        progress: Callable[[int], None] | None = None,
    ) -> None:
        """Draws ``n`` samples in kernel calls of at most ``_CALL`` (a quarter when capturing)."""
        step_max = _CALL // 4 if capture else _CALL
        left = n
        while left > 0:
            step = min(step_max, left)
            self.draw(step, method, capture=capture, seeds=seeds)
            left -= step
            if progress is not None:
                progress(self.drawn)

    def volume(self) -> float:
        """Occupied-voxel volume [m³] of everything drawn so far."""
        return float(np.count_nonzero(self.counts())) * self.voxel**3

    def sparse_seeds(self) -> ArrayF:
        """Configurations that hit voxels still hit at most 3 times (the frontier of the sampled set).

        The first capture of each voxel (in sample-index order, so independent of the thread
        split), kept only while its voxel is still sparse.
        """
        if not self.captures:
            return np.zeros((0, self.robot.dof))
        all_v = np.concatenate([v for v, _ in self.captures])
        all_q = np.concatenate([q for _, q in self.captures])
        _, first = np.unique(all_v, return_index=True)
        seen_v, seen_q = all_v[first], all_q[first]
        keep = self.counts()[seen_v] <= 3
        self.captures = [(seen_v[keep], seen_q[keep])]
        return seen_q[keep]

    def counts(self) -> npt.NDArray[np.uint32]:
        total = self.grids[0].copy()
        for g in self.grids[1:]:
            total += g
        return total


def draw_configurations(robot: Robot, seed: int, start: int, stop: int, method: Method = "uniform") -> ArrayF:
    """The joint values of samples ``start:stop`` of the uniform or kronecker stream, exactly as the
    kernel draws them (pure Python: the definition the tests hold the kernel to). ``"refine"`` draws
    its pilot from the uniform stream; its later samples depend on the grid and are not regenerated."""
    from mjws.kernels import kronecker_alphas, uniforms_reference

    lo, hi = robot.limits.T
    if method == "kronecker":
        alphas, shifts = kronecker_alphas(robot.dof), kronecker_shifts(seed, robot.dof)
        mask = (1 << 64) - 1
        u = np.array(
            [
                [(((sh + i * a) & mask) >> 11) * 2.0**-53 for a, sh in zip(alphas, shifts, strict=True)]
                for i in range(start, stop)
            ]
        )
    else:
        u = np.array([uniforms_reference(seed, i, robot.dof) for i in range(start, stop)])
    return lo + (hi - lo) * u.reshape(-1, robot.dof)


def draw_configurations_fast(robot: Robot, seed: int, start: int, stop: int) -> ArrayF:
    """The kernel's iid configurations ``start:stop``, vectorised (numpy uint64, same bits)."""
    from mjws.kernels import GOLDEN

    with np.errstate(over="ignore"):
        key = np.uint64(splitmix_key(seed))
        idx = np.arange(start, stop, dtype=np.uint64)[:, None] * np.uint64(robot.dof)
        z = key + (idx + np.arange(1, robot.dof + 1, dtype=np.uint64)[None, :]) * np.uint64(GOLDEN)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        z = z ^ (z >> np.uint64(31))
    lo, hi = robot.limits.T
    return lo + (hi - lo) * ((z >> np.uint64(11)).astype(np.float64) * 2.0**-53)


def _chao1(counts: npt.NDArray[np.uint32], voxel: float) -> float:
    f1 = int(np.count_nonzero(counts == 1))
    f2 = int(np.count_nonzero(counts == 2))
    missing = f1 * f1 / (2.0 * f2) if f2 else f1 * (f1 - 1) / 2.0
    return missing * voxel**3


def sample_workspace(
    robot: Robot,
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
) -> Workspace:
    """Samples the reachable workspace of ``robot``'s tool (or DH ``frame``).

    Args:
        robot: The robot (locked joints stay locked).
        samples: Configurations to draw, exactly; ``None``: double from 2^20 until the
            estimated remaining volume growth is below ``tol`` (or ``max_samples``).
        seed: Seed of the counter-based stream.
        voxel: Voxel edge [m].
        frame: ``None`` for the tool, ``k`` for DH frame k (the paper plotted k = 5).
        tol: Relative tolerance of the convergence rule.
        max_samples: Upper bound for ``samples=None``.
        points: Size of the plotting subsample (the first ``points`` samples).
        method: ``"uniform"`` (iid, counter-based), ``"kronecker"`` (a randomised
            low-discrepancy R_d sequence) or ``"refine"``: a uniform pilot of 2^20 samples,
            then each doubling spends its samples on small random steps (about 2.5 voxels at
            full reach) around the configurations that hit sparsely hit voxels (at most 3
            hits), so the thin outer shell fills in. Every sample counts in ``samples``.
        collisions: Also compute the collision-free workspace with the MuJoCo scene
            (``collision_samples`` configurations, see :func:`mjws.collisions.collision_free`).
        collision_samples: Configurations checked for contacts when ``collisions``.
        progress: Called as ``progress(drawn, target)`` after each kernel call.

    Returns:
        The :class:`Workspace`.
    """
    _check_args(robot, samples, voxel, frame, tol, max_samples, points, method)
    t0 = time.perf_counter()
    target = samples
    npts = min(points, samples) if samples is not None else points
    sampler = _Sampler(robot, frame, seed, voxel, npts)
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
    record()
    while sampler.drawn < budget:
        round_(min(sampler.drawn, budget - sampler.drawn))
        record()
        if samples is None:
            est = _remaining(history)
            if est is not None and est < tol:
                converged = True
                break
    counts = sampler.counts()
    volume = history[-1][1]  # recorded after the last draw
    r2, _ = sampler.best
    best_q = sampler.best_q
    baseline = None
    if samples is not None and method != "uniform" and samples <= 100_000_000:
        plain = _Sampler(robot, frame, seed, voxel, 0)
        plain.run(samples)
        baseline = plain.volume()
    collision_info = None
    if collisions:
        from mjws.collisions import collision_free

        collision_info = collision_free(robot, seed=seed, voxel=voxel, frame=frame, samples=collision_samples)
    return Workspace(
        robot=robot.name,
        frame=frame,
        samples=sampler.drawn,
        seed=seed,
        voxel_m=voxel,
        max_reach_m=math.sqrt(max(r2, 0.0)),
        max_reach_q=tuple(float(v) for v in best_q),
        volume_m3=volume,
        bbox_min_m=tuple(float(v) for v in sampler.mn),  # type: ignore[arg-type]
        bbox_max_m=tuple(float(v) for v in sampler.mx),  # type: ignore[arg-type]
        grid=counts.reshape(sampler.shape),
        grid_origin_m=tuple(float(v) for v in sampler.origin),  # type: ignore[arg-type]
        points=sampler.pts.reshape(-1, 3)[: min(npts, sampler.drawn)].copy(),
        convergence=tuple(history),
        converged=converged,
        tol=tol,
        est_remaining_rel=est if est is not None else _remaining(history),
        chao1_missing_m3=_chao1(counts, voxel),
        seconds=time.perf_counter() - t0,
        method=method,
        baseline_uniform_volume_m3=baseline,
        collisions=collision_info,
    )


def _remaining(history: list[tuple[int, float]]) -> float | None:
    """Estimated remaining relative growth (geometric tail), or None before there is evidence.

    Needs four points (three doublings): the growth ratio ``ρ`` is the larger of the last two
    ratios, so a single lucky doubling does not end the run.
    """
    if len(history) < 4:
        return None
    v = [vol for _, vol in history[-4:]]
    d = [b - a for a, b in itertools.pairwise(v)]
    if v[-1] <= 0:
        return None
    if d[-1] <= 0:
        return 0.0
    ratios = [b / a if a > 0 else 1.0 for a, b in itertools.pairwise(d)]
    rho = max(ratios)
    if rho >= 0.95:  # growth not (yet) shrinking geometrically: no estimate
        return None
    return d[-1] * rho / (1.0 - rho) / v[-1]


def _check_args(
    robot: Robot,
    samples: int | None,
    voxel: float,
    frame: int | None,
    tol: float,
    max_samples: int,
    points: int,
    method: str,
) -> None:
    if method not in ("uniform", "kronecker", "refine"):
        raise ValueError(f"method must be 'uniform', 'kronecker' or 'refine', got {method!r}")
    if samples is not None and (isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1):
        raise ValueError(f"samples must be a positive integer or None (until converged), got {samples!r}")
    if not (isinstance(voxel, (int, float)) and math.isfinite(voxel) and voxel > 0):
        raise ValueError(f"voxel must be a positive length in metres, got {voxel!r}")
    robot.check_frame(frame)
    if not (math.isfinite(tol) and 0 < tol < 1):
        raise ValueError(f"tol must be in (0, 1), got {tol!r}")
    if max_samples < _ROUND0 * 4:
        raise ValueError(f"max_samples must be at least {_ROUND0 * 4}, got {max_samples}")
    if points < 0:
        raise ValueError(f"points must be >= 0, got {points}")
