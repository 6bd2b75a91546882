"""The threaded sampler: runs the fused kernels over sample ranges, accumulating counts, statistics, captures.

Each thread draws a contiguous part of the index range into its own grid (integer counts,
summed at the end); every sample's joint values depend only on (seed, index)
(:mod:`mjws.jit.streams`), so the same seed gives the same numbers at any thread count.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF, ArrayI, ArrayU32
from mjws.core.limits import check_memory, memory_budget
from mjws.jit import streams
from mjws.jit.runtime import num_threads, robot_kernel, run_chunks
from mjws.workspace.continuum import angle_of_pseudo, plan
from mjws.workspace.grid import grid_geometry
from mjws.workspace.kernel import METHODS, WS_STATS, kernel_methods, workspace_source

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["CALL", "Sampler", "merge_cells"]

CALL = 1 << 22  # samples per kernel call (progress granularity)
_ARRAYS = ("cells", "ext")  # the sweep cells, in the kernel's order


class Sampler:
    """Draws samples ``0, 1, 2, …`` of one seed's streams into a voxel grid, in order."""

    def __init__(
        self,
        robot: Robot,
        frame: int | None,
        seed: int,
        voxel: float,
        client: Any = None,
        *,
        capture: bool = True,
        threads: int | None = None,
    ) -> None:
        """Checks, before allocating anything, that every buffer fits the memory budget
        (:func:`mjws.core.limits.check_memory`); ``capture=False`` for a sampler that never captures; ``client``: a
        ``dask.distributed`` client on whose workers each draw runs as chunks (:mod:`mjws.jit.cluster`); ``threads``:
        kernel threads (default :func:`mjws.jit.runtime.num_threads`)."""
        self.robot = robot
        self.frame = frame
        self.seed = seed
        self.client = client  # a dask.distributed Client: each draw runs as chunks on its workers
        self.key = np.uint64(streams.splitmix_key(seed))
        self.key_perturb = np.uint64(streams.perturb_key(seed))
        self.shifts = np.array(streams.kronecker_shifts(seed, robot.dof), dtype=np.uint64)
        lo, hi = robot.limits.T
        self.lo = np.ascontiguousarray(lo)
        self.span = np.ascontiguousarray(hi - lo)
        self.geometry = grid_geometry(robot, voxel)
        self.voxel = voxel
        # Refinement steps: ~2.5 voxels at full reach (revolute, rad) or 2.5 voxels (prismatic, m).
        kinds = [robot.joints[i].type for i in robot.free]
        self.sig = np.array([2.5 * voxel / robot.reach_bound() if t == "revolute" else 2.5 * voxel for t in kinds])
        self.center = np.ascontiguousarray(robot.base[:3, 3])
        self.threads = threads or num_threads()
        self.sweep = plan(robot, frame, self.geometry)
        check_memory(*self.memory(capture), self._memory_hint(capture))
        self.grids = [np.zeros(self.geometry.size, dtype=np.uint32) for _ in range(self.threads)]
        self.cells = [self._cells() for _ in range(self.threads)]
        self.reach2 = np.full(4, -1.0)  # max squared distances: shoulder, axis 1, wrist centre, its axis 1
        self.no_bits = np.zeros(1, dtype=np.uint8)
        self.no_marks = np.zeros(1, dtype=np.uint32)
        self.best = (-1.0, -1)
        self.best_q = np.zeros(robot.dof)
        self.mn = np.full(3, np.inf)
        self.mx = np.full(3, -np.inf)
        self.drawn = 0
        # Captured (voxel, configuration) pairs, merged to the first per voxel when seeds are needed.
        self.captures: list[tuple[ArrayI, ArrayF]] = []
        self.marks: list[ArrayU32] = []
        self.call_id = 0

    def memory(self, capture: bool) -> tuple[int, str]:
        """Bytes held at once, and their breakdown: per thread a grid (and with ``capture`` its marks) and
        the sweep cells; the summed grid and two temporaries; one call's capture buffers."""
        sp, size, t = self.sweep, self.geometry.size, self.threads
        cells = (sp.cells if sp.mode == 1 else 0) + (sp.cells * sp.ncut * 8 if sp.mode >= 2 else 0)
        grid = 4 * size * (2 if capture else 1)
        caps = (CALL // 4 + t) * 8 * (1 + self.robot.dof) if capture else 0
        need = t * (grid + cells) + 3 * 4 * size + cells + caps
        what = (
            f"a {self.voxel:g} m grid ({t} threads × ({size:.3g} voxels × {grid // size} B"
            f" + {cells / 2**20:.0f} MiB of sweep cells))"
        )
        return need, what

    def _memory_hint(self, capture: bool) -> str:
        need, _ = self.memory(capture)
        budget, _ = memory_budget()
        fits = self.voxel * max(1.0, need / max(budget, 1)) ** (1 / 3) * 1.1
        return f"use a voxel >= {fits:.3g} m or fewer threads (MJWS_NUM_THREADS={self.threads} now)"

    def _cells(self) -> dict[str, npt.NDArray]:
        """One thread's sweep cells: only the kind the plan needs is full size."""
        sp = self.sweep
        n = sp.cells
        return {
            "cells": np.zeros(n if sp.mode == 1 else 1, dtype=np.uint8),
            "ext": np.tile(np.array([np.inf, -np.inf], dtype=np.float32), n * sp.ncut if sp.mode >= 2 else 1),
        }

    def _kernel(self, method: str = "uniform") -> Callable[..., None]:
        """The ``ws`` kernel that draws ``method`` (:func:`~mjws.workspace.kernel.kernel_methods`: the uniform and
        refinement draws share one compile)."""
        sp = self.sweep
        methods = kernel_methods(method)
        kind = "ws" if "uniform" in methods else "ws_" + "_".join(methods)
        source = lambda r, f: workspace_source(r, f, methods, sp.joint, sp.mode, sp.ncut)  # noqa: E731
        return robot_kernel(self.robot, kind, self.frame, source, attr="ws")

    def draw(
        self,
        n: int,
        method: str = "uniform",
        *,
        capture: bool = False,
        seeds: ArrayF | None = None,
        sparse: npt.NDArray[np.uint8] | None = None,
    ) -> None:
        """Draws the next ``n`` samples (indices ``drawn … drawn + n - 1``); ``sparse``: the bits of the voxels
        the capture rule takes samples of (:meth:`sparse_bits`; default: this sampler's own; a worker's chunk
        gets the client's)."""
        if self.client is not None:
            self._draw_on_cluster(n, method, capture, seeds)
            return
        kernel = self._kernel(method)
        mid = METHODS.index(method)
        start, stop = self.drawn, self.drawn + n
        per = -(-(stop - start) // self.threads)
        spans = [(start + t * per, min(stop, start + (t + 1) * per)) for t in range(self.threads)]
        dof = self.robot.dof
        stats = np.zeros((self.threads, WS_STATS + dof))
        seed_arr = np.ascontiguousarray(seeds.reshape(-1) if seeds is not None else np.zeros(dof))
        nseeds = max(1, len(seed_arr) // dof)
        size = self.geometry.size
        if not capture:
            sparse = self.no_bits
        elif sparse is None:
            sparse = self.sparse_bits()
        capmax = min(per, size) if capture else 0
        cap_v = np.zeros((self.threads, max(capmax, 1)), dtype=np.int64)
        cap_q = np.zeros((self.threads, max(capmax, 1) * dof))
        if capture and not self.marks:
            self.marks = [np.zeros(size, dtype=np.uint32) for _ in range(self.threads)]
        self.call_id += 1
        marks = self.marks or [self.no_marks] * self.threads
        key = self.key_perturb if method == "perturb" else self.key
        nx, ny, nz = self.geometry.shape
        origin, inv = self.geometry.origin, 1.0 / self.voxel
        sp = self.sweep

        def work(t: int) -> None:
            a, b = spans[t]
            if b > a:
                kernel(key, self.shifts, seed_arr, nseeds, self.sig, a, b, self.lo, self.span, origin, inv,
                       nx, ny, nz, self.grids[t], sparse, self.center, stats[t], cap_v[t], cap_q[t], capmax,
                       marks[t], np.uint32(self.call_id), sp.axis, sp.c2, sp.n1, sp.n2, sp.o1, sp.o2,
                       float(sp.direction), *(self.cells[t][k] for k in _ARRAYS), mid)  # fmt: skip

        def work_range(a: int, b: int) -> None:
            for t in range(a, b):
                work(t)

        run_chunks(work_range, self.threads, align=1, min_chunk=1)
        for t in range(self.threads):
            if spans[t][1] > spans[t][0]:
                self.merge_stats((float(stats[t, 0]), int(stats[t, 1])), stats[t, WS_STATS:], stats[t, 2:5],
                                 stats[t, 5:8], stats[t, 10:14])  # fmt: skip
        if capture:
            # Thread t's captures are in index order and its span precedes thread t+1's:
            # concatenated, they are in global index order whatever the thread count.
            counts = [int(stats[t, 8]) for t in range(self.threads)]
            new_v = np.concatenate([cap_v[t, : counts[t]] for t in range(self.threads)])
            new_q = np.concatenate([cap_q[t, : counts[t] * dof].reshape(-1, dof) for t in range(self.threads)])
            self.captures.append((new_v, new_q))
        self.drawn = stop

    def _draw_on_cluster(self, n: int, method: str, capture: bool, seeds: ArrayF | None) -> None:
        """:meth:`draw` as chunks on the Dask client's workers (:mod:`mjws.jit.cluster`), merged in counter order."""
        from mjws.jit.cluster import map_chunks

        start, stop = self.drawn, self.drawn + n
        sparse = self.sparse_bits() if capture else None
        # Capturing chunks stay at a kernel call's quarter: their capture buffers grow with the chunk.
        parts = map_chunks(self.client, _chunk, start, stop, self.robot, (self.frame, self.seed, self.voxel, method,
                           capture), seeds, sparse, size=CALL // 4 if capture else None)  # fmt: skip
        new_v, new_q = [], []
        for part in parts:
            self.grids[0] += part["grid"]
            self.merge_stats(part["best"], part["best_q"], part["mn"], part["mx"], part["reach2"])
            merge_cells(self.cells[0], part["cells"])
            if capture:
                new_v.append(part["captures"][0])
                new_q.append(part["captures"][1])
        if capture:
            self.captures.append((np.concatenate(new_v), np.concatenate(new_q)))
        self.drawn = stop

    def merge_stats(self, best: tuple[float, int], best_q: ArrayF, mn: ArrayF, mx: ArrayF, reach2: ArrayF) -> None:
        """Takes in another part's farthest sample, bounds and reaches (order-free: ties go to the lower index,
        so the winner does not depend on the split)."""
        if best[1] >= 0 and (best[0] > self.best[0] or (best[0] == self.best[0] and best[1] < self.best[1])):
            self.best = best
            self.best_q = np.asarray(best_q, dtype=np.float64).copy()
        self.mn = np.minimum(self.mn, mn)
        self.mx = np.maximum(self.mx, mx)
        self.reach2 = np.maximum(self.reach2, reach2)

    def run(
        self,
        n: int,
        method: str = "uniform",
        *,
        capture: bool = False,
        seeds: ArrayF | None = None,
        progress: Callable[[int], None] | None = None,
    ) -> None:
        """Draws ``n`` samples in kernel calls of at most :data:`CALL` (a quarter when capturing)."""
        step_max = CALL // 4 if capture else CALL
        if self.client is not None:  # a few chunks per worker in each call, so that all of them work
            from mjws.jit.cluster import call_size

            step_max = call_size(self.client, CALL // 4 if capture else None)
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

    def raw_cells(self) -> dict[str, npt.NDArray]:
        """The threads' sweep cells merged (or, min, max), in the kernel's layout."""
        out = {k: v.copy() for k, v in self.cells[0].items()}
        for other in self.cells[1:]:
            merge_cells(out, other)
        return out

    def sweep_cells(self) -> dict[str, npt.NDArray]:
        """The sweep cells of everything drawn so far, merged over the threads (or, min, max)."""
        out = self.raw_cells()
        n = self.sweep.cells
        if self.sweep.mode == 0:
            return {}
        if self.sweep.mode == 1:
            return {"cells": out["cells"]}
        ext = out["ext"].reshape(n, self.sweep.ncut, 2)
        if self.sweep.mode == 2:  # the kernel records diamond angles: the same extremes, cheaper
            return {"lo": angle_of_pseudo(ext[..., 0]), "hi": angle_of_pseudo(ext[..., 1])}
        return {"lo": ext[..., 0], "hi": ext[..., 1]}

    def sparse_bits(self) -> npt.NDArray[np.uint8]:
        """One bit per voxel (little-endian within each byte): hit at most 3 times so far, the voxels whose
        samples the capture rule takes. 1/32 of the counts' size, so the kernel's test stays in cache."""
        return np.packbits(self.counts() <= 3, bitorder="little")

    def counts(self) -> ArrayU32:
        """The summed hit count of each voxel (flat)."""
        total = self.grids[0].copy()
        for g in self.grids[1:]:
            total += g
        return total


def merge_cells(into: dict[str, npt.NDArray], other: dict[str, npt.NDArray]) -> None:
    """Merges ``other``'s raw sweep cells into ``into``: marks or, angle/extent minima and maxima."""
    into["cells"] |= other["cells"]
    mine, theirs = into["ext"].reshape(-1, 2), other["ext"].reshape(-1, 2)
    np.minimum(mine[..., 0], theirs[..., 0], out=mine[..., 0])
    np.maximum(mine[..., 1], theirs[..., 1], out=mine[..., 1])


def _chunk(
    a: int, b: int, robot: Robot, how: tuple[Any, ...], seeds: ArrayF | None, sparse: npt.NDArray[np.uint8] | None
) -> dict:
    """On a cluster worker: samples ``a … b − 1`` into a fresh sampler; its accumulators."""
    frame, seed, voxel, method, capture = how
    s = Sampler(robot, frame, seed, voxel, threads=1)  # Dask runs one task per worker thread
    s.drawn = a
    s.draw(b - a, method, capture=capture, seeds=seeds, sparse=sparse)
    return {"grid": s.counts(), "best": s.best, "best_q": s.best_q, "mn": s.mn, "mx": s.mx, "reach2": s.reach2,
            "cells": s.raw_cells(), "captures": s.captures[-1] if capture else None}  # fmt: skip
