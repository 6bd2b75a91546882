"""Past one machine: the samplers' draws as chunks on a Dask cluster (``pip install mjws[dask]``).

A draw of samples ``a … b − 1`` is split into chunks of the counter range; each chunk runs the same
compiled kernel on a worker (which compiles it or loads it from its own kernel cache) into fresh
accumulators, and the client merges them in chunk order: integer counts add, bits or, minima and
maxima take their extremes, the farthest sample goes to the lower index on a tie, captures are
concatenated in index order. Every sample depends only on (seed, index) (:mod:`mjws.streams`), so
the result is bit-identical to a single-process run whatever the number of workers or chunks; a
chunk lost with its worker is simply recomputed by Dask. The stopping rules run on the client.

``connect("local:N")`` starts a :class:`distributed.LocalCluster` of N single-threaded worker
processes; any other string is a scheduler address (``tcp://host:8786``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from mjws.errors import ArgumentError

if TYPE_CHECKING:
    from mjws._types import ArrayF
    from mjws.dexterity_cells import Cells
    from mjws.robot import Robot
    from mjws.sampler import Sampler

__all__ = ["CHUNK", "chunks", "connect", "dexterity_on_cluster", "draw_on_cluster"]

CHUNK = 1 << 22  # samples per task: ~0.1 s of a worker's kernel, large against Dask's ~1 ms per task


def connect(scheduler: str) -> Any:
    """A ``dask.distributed.Client`` for ``scheduler`` (``local:N`` or an address)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ArgumentError(
            "--scheduler needs dask.distributed: pip install 'mjws[dask]' (or pip install 'dask[distributed]')"
        ) from None
    if scheduler.startswith("local:"):
        text = scheduler.removeprefix("local:")
        if not text.isdigit() or not 1 <= int(text) <= 256:
            raise ArgumentError(f"--scheduler local:N needs a worker count N in 1…256, got {scheduler!r}")
        cluster = LocalCluster(n_workers=int(text), threads_per_worker=1, processes=True, dashboard_address=None)
        return Client(cluster)
    try:
        return Client(scheduler, timeout="10s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise ArgumentError(f"--scheduler {scheduler}: cannot connect ({str(exc).splitlines()[0]})") from None


def chunks(start: int, stop: int, size: int | None = None) -> list[tuple[int, int]]:
    """``[start, stop)`` cut into consecutive ranges of at most ``size`` (default :data:`CHUNK`) samples."""
    step = size or CHUNK
    return [(a, min(a + step, stop)) for a in range(start, stop, step)]


def _ws_chunk(robot: Robot, frame: int | None, seed: int, voxel: float, method: str, a: int, b: int,
              capture: bool, seeds: ArrayF | None, prev: Any) -> dict[str, Any]:  # fmt: skip
    """On a worker: samples ``a … b − 1`` into a fresh sampler; its accumulators."""
    from mjws.sampler import Sampler

    s = Sampler(robot, frame, seed, voxel)
    s.drawn = a
    s.draw(b - a, method, capture=capture, seeds=seeds, prev=prev)
    return {"grid": s.counts(), "best": s.best, "best_q": s.best_q, "mn": s.mn, "mx": s.mx, "reach2": s.reach2,
            "cells": s.raw_cells(), "captures": s.captures[-1] if capture else None}  # fmt: skip


def draw_on_cluster(
    sampler: Sampler, n: int, method: str, *, capture: bool = False, seeds: ArrayF | None = None
) -> None:
    """:meth:`Sampler.draw` on the sampler's Dask client: chunks on the workers, merged in order."""
    from mjws.sampler import merge_cells

    client = sampler.client
    start, stop = sampler.drawn, sampler.drawn + n
    prev = client.scatter(sampler.counts(), broadcast=True, hash=False) if capture else None
    robot = client.scatter(sampler.robot, broadcast=True, hash=False)
    seeds_f = client.scatter(seeds, broadcast=True, hash=False) if seeds is not None else None
    futures = [client.submit(_ws_chunk, robot, sampler.frame, sampler.seed, sampler.voxel, method, a, b, capture,
                             seeds_f, prev, pure=False) for a, b in chunks(start, stop)]  # fmt: skip
    new_v, new_q = [], []
    for part in client.gather(futures):  # in submission order: the counter order
        sampler.grids[0] += part["grid"]
        sampler.merge_stats(part["best"], part["best_q"], part["mn"], part["mx"], part["reach2"])
        merge_cells(sampler.cells[0], part["cells"])
        if capture:
            new_v.append(part["captures"][0])
            new_q.append(part["captures"][1])
    if capture:
        sampler.captures.append((np.concatenate(new_v), np.concatenate(new_q)))
    sampler.drawn = stop


def _dx_chunk(robot: Robot, kind: str, frame: int | None, layout: str, size: int, nw: int, a: int, b: int,
              args: tuple[Any, ...]) -> Cells:  # fmt: skip
    from mjws.dexterity_sampling import run_dexterity_kernel

    return run_dexterity_kernel(robot, kind, frame, layout, size, nw, a, b, args)


def dexterity_on_cluster(client: Any, robot: Robot, kind: str, frame: int | None, layout: str, size: int, nw: int,
                         start: int, stop: int, args: tuple[Any, ...], into: Cells) -> None:  # fmt: skip
    """Samples ``start … stop − 1`` of a dexterity map on the workers and merges them into ``into``."""
    robot_f = client.scatter(robot, broadcast=True, hash=False)
    futures = [client.submit(_dx_chunk, robot_f, kind, frame, layout, size, nw, a, b, args, pure=False)
               for a, b in chunks(start, stop)]  # fmt: skip
    for part in client.gather(futures):
        into.merge(part)
