"""Past one machine: the samplers' draws as chunks on a Dask cluster (``pip install mjws[dask]``).

A draw of samples ``a … b − 1`` is split into chunks of the counter range; each chunk runs the same
compiled kernel on a worker (which compiles it or loads it from its own kernel cache) into fresh
accumulators, and the client merges them in chunk order: integer counts add, bits or, minima and
maxima take their extremes, the farthest sample goes to the lower index on a tie, captures are
concatenated in index order. Every sample depends only on (seed, index) (:mod:`mjws.jit.streams`), so
the result is bit-identical to a single-process run whatever the number of workers or chunks; a
chunk lost with its worker is simply recomputed by Dask. The stopping rules run on the client.

``connect("local:N")`` starts a :class:`distributed.LocalCluster` of N single-threaded worker
processes; any other string is a scheduler address (``tcp://host:8786``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from mjws.errors import ArgumentError

__all__ = ["CHUNK", "call_size", "chunks", "connect", "map_chunks", "workers"]

T = TypeVar("T")

# Samples per task: ~0.45 s of a single-threaded worker's WAM kernel, against 35–50 ms of a task's own cost (fresh
# accumulators, and sending a grid of a few MB back to the client; benchmarks/scale.py).
CHUNK = 1 << 24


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


def workers(client: Any) -> int:
    """The number of workers the client's scheduler has now (at least 1)."""
    return max(1, len(client.scheduler_info().get("workers", {})))


def call_size(client: Any, chunk: int | None = None) -> int:
    """Samples per sampler call on a cluster: two chunks (default :data:`CHUNK`) per worker, so all work."""
    return (chunk or CHUNK) * 2 * workers(client)


def map_chunks(
    client: Any, fn: Callable[..., T], start: int, stop: int, *shared: Any, size: int | None = None
) -> list[T]:
    """``fn(a, b, *shared)`` for each chunk ``[a, b)`` of ``[start, stop)`` on the client's workers; the results
    in chunk order. ``shared`` enters the graph once, as the argument of a task that returns it (not scattered:
    scattered data dies with its worker and cannot be recomputed, and a broadcast to a dying worker can wait
    forever), so a lost worker's copy is simply recomputed from the graph."""
    futures = [client.submit(_same, x, pure=False) if x is not None else None for x in shared]
    tasks = [client.submit(fn, a, b, *futures, pure=False) for a, b in chunks(start, stop, size)]
    return list(client.gather(tasks))


def _same(x: T) -> T:
    return x
