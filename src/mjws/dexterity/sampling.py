"""Building a dexterity map: the fused kernel over the uniform stream, threads, the stopping rule.

See :mod:`mjws.dexterity.map` for what the map holds.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from mjws.core.limits import MAX_SAMPLES, check_count, check_int, check_memory, check_positive, check_seed
from mjws.dexterity.bins import orientation_bins
from mjws.dexterity.cells import Cells as _Cells
from mjws.dexterity.cells import sectors_to_voxels
from mjws.dexterity.kernel import dexterity_source
from mjws.dexterity.layout import map_layout
from mjws.dexterity.map import MAX_MAP_BYTES, DexterityMap
from mjws.dexterity.mapfile import MAX_DIRECTIONS, MAX_ROLLS, kinematics_text, parse_kinematics
from mjws.errors import ArgumentError
from mjws.formats.load import as_robot
from mjws.jit import streams
from mjws.jit.runtime import num_threads, robot_kernel, run_chunks

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["COND_EVERY", "dexterity_ahead", "dexterity_map", "run_dexterity_kernel"]

_CALL = 1 << 22
#: The inverse condition number (an eigen-solve, ~20× a sample's other work) is taken from the samples
#: whose stream index is a multiple of this: deterministic, so the same at any thread split.
COND_EVERY = 256


def dexterity_map(
    robot: Robot,
    samples: int | None = None,
    *,
    voxel: float = 0.05,
    directions: int = 200,
    rolls: int = 12,
    seed: int = 0,
    frame: int | None = None,
    tol: float = 0.01,
    max_samples: int = 1 << 30,
    progress: Callable[[int, int | None], None] | None = None,
    client: Any = None,
) -> DexterityMap:
    """Samples ``robot``'s dexterity map (see :mod:`mjws.dexterity.map`).

    Args:
        robot: The robot.
        samples: Configurations to draw; ``None``: double from 2^22 until the reached cells grow by
            less than ``tol`` in a doubling (or ``max_samples``).
        voxel: Voxel edge [m] (default 0.05, Zacharias's).
        directions: Approach-direction cells asked for (default 200).
        rolls: Roll bins (default 12, 30°).
        seed: Seed of the uniform stream.
        frame: The DH frame whose pose is mapped (default: the tool).
        tol: Relative growth of the reached cells that ends the doubling.
        max_samples: Upper bound for ``samples=None``.
        progress: Called as ``progress(drawn, target)`` after each kernel call (``target`` None while
            the stopping rule decides).
        client: A ``dask.distributed`` client: the samples run as chunks on its workers
            (:mod:`mjws.jit.cluster`); the map is bit-identical to a local run.
    """
    robot = as_robot(robot)
    directions = check_int(directions, "directions", low=1, high=MAX_DIRECTIONS)
    rolls = check_int(rolls, "rolls", low=1, high=MAX_ROLLS)
    samples = None if samples is None else check_count(samples, "samples")
    seed = check_seed(seed)
    voxel = check_positive(voxel, "voxel", unit="length in metres")
    max_samples = check_int(max_samples, "max_samples", low=1, high=MAX_SAMPLES)
    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not (math.isfinite(tol) and 0 < tol < 1):
        raise ArgumentError(f"tol must be in (0, 1), got {tol!r}")
    robot.check_frame(frame)
    t0 = time.perf_counter()
    kinematics = kinematics_text(robot)
    # The cells from the robot as the map records it (its kinematics, read back), so that a map read
    # from a file is checked against exactly the same numbers (mjws.dexterity.mapfile).
    lay = map_layout(parse_kinematics(kinematics), voxel, frame)
    layout, shape, origin, geo = lay.kind, lay.shape, lay.origin, lay.geo
    size = shape[0] * shape[1] * shape[2]
    part = orientation_bins(int(directions), int(rolls))
    nw = _words(part)
    threads = num_threads()
    # A partial turn's fold (sectors_to_voxels) writes the voxel map and works in one copy of the sector cells.
    out_cells = geo.shape[0] * geo.shape[1] * geo.shape[2] if layout == "sectors" else 0
    copies = threads + (layout == "sectors")
    holders = f"{threads} threads" + (" + the fold's copy" if layout == "sectors" else "")
    need = (copies * size + out_cells) * (nw * 8 + 44)  # bits, and hits/manipulability/condition per cell
    check_memory(
        need,
        f"a {voxel:g} m map of {part.cells} orientation cells ({holders} × {size} cells × {nw * 8 + 44} B)",
        "use a larger voxel, fewer directions or rolls, or fewer threads (MJWS_NUM_THREADS)",
        cap=(MAX_MAP_BYTES, f"the {MAX_MAP_BYTES / 2**30:.0f} GiB bound of a dexterity map"),
    )
    kind = f"dx-{layout}"
    acc = [_Cells(size, nw) for _ in range(threads)]
    args = _kernel_args(robot, seed, voxel, lay, part)
    kernel = _kernel(robot, kind, frame, layout)
    drawn = 0
    target = samples

    def draw(n: int) -> None:
        nonlocal drawn
        while n > 0:
            step = min(n, _CALL)
            if client is not None:  # a few chunks per worker in each call
                from mjws.jit.cluster import call_size

                step = min(n, call_size(client))
            if client is not None:
                from mjws.jit.cluster import map_chunks

                for part in map_chunks(client, run_dexterity_kernel, drawn, drawn + step, robot,
                                       (kind, frame, layout, size, nw), args):  # fmt: skip
                    acc[0].merge(part)
            else:
                _threads(kernel, drawn, drawn + step, args, acc)
            drawn += step
            n -= step
            if progress is not None:
                progress(drawn, target)

    growth, converged = None, False
    if samples is not None:
        draw(int(samples))
    else:
        draw(1 << 22)
        before = _reached_bits(acc, shape[0] if layout == "sectors" else 1)
        while drawn < max_samples:
            draw(drawn)
            after = _reached_bits(acc, shape[0] if layout == "sectors" else 1)
            growth = (after - before) / max(after, 1)
            before = after
            if growth < tol:
                converged = True
                break
    total = acc[0]
    for c in acc[1:]:
        total.merge(c)
    if layout == "sectors":
        j1 = robot.joints[robot.free[0]]
        total = sectors_to_voxels(total, shape, voxel, geo, lay.axis, j1.limits, j1.direction)
        shape, origin = lay.map_shape, lay.map_origin
    return DexterityMap(
        robot=robot.name,
        voxel_m=float(voxel),
        grid_origin_m=(float(origin[0]), float(origin[1]), float(origin[2])),
        shape=shape,
        directions=part.directions,
        rolls=part.rolls,
        asked=int(directions),
        bits=total.bits.reshape(-1, nw),
        hits=total.hits.reshape(shape),
        samples=drawn,
        seed=seed,
        converged=converged,
        growth_rel=growth,
        seconds=time.perf_counter() - t0,
        spec=Path(robot.path).read_text(encoding="utf-8") if robot.path and Path(robot.path).suffix == ".toml" else "",
        symmetry=lay.symmetry,
        axis=lay.map_axis,
        manip_max=total.wmax.reshape(shape),
        manip_mean=_mean(total.wsum, total.hits).reshape(shape),
        length_m=robot.reach_bound(),
        cond_max=total.kmax.reshape(shape),
        cond_mean=_mean(total.ksum, total.kcnt).reshape(shape),
        frame=frame,
        kinematics=kinematics,
    )


def _kernel(robot: Robot, kind: str, frame: int | None, layout: str) -> Callable[..., None]:
    return robot_kernel(robot, kind, frame, partial(dexterity_source, layout=layout), attr="dx")


def _words(part: Any) -> int:
    """64-bit words of orientation bits per cell."""
    return (part.cells + 63) // 64


def _kernel_args(robot: Robot, seed: int, voxel: float, lay: Any, part: Any) -> tuple[Any, ...]:
    """The kernel's arguments but for the sample range and the accumulators (see :func:`_call`)."""
    lo, hi = robot.limits.T
    return (np.uint64(streams.splitmix_key(seed)), np.ascontiguousarray(lo), np.ascontiguousarray(hi - lo),
            lay.origin, 1.0 / voxel, *lay.shape, _words(part), part.bands, part.counts, part.offsets,
            part.rolls, lay.axis, 1.0 / robot.reach_bound())  # fmt: skip


def _call(args: tuple[Any, ...], s0: int, s1: int, c: _Cells) -> tuple[Any, ...]:
    """The kernel's whole argument list: samples ``s0 … s1 − 1`` of ``args`` (:func:`_kernel_args`) into ``c``."""
    key, rest, axis, inv_len = args[0], args[1:-2], args[-2], args[-1]
    return (key, s0, s1, *rest, c.bits, c.hits, axis, inv_len, c.wmax, c.wsum, COND_EVERY, c.kmax, c.ksum, c.kcnt)


def dexterity_ahead(
    robot: Robot, *, voxel: float = 0.05, directions: int = 200, rolls: int = 12, frame: int | None = None
) -> threading.Thread | None:
    """Starts compiling (or loading) the kernel :func:`dexterity_map` will use for these settings in a thread of
    this process (:func:`mjws.jit.ahead.compile_in_thread`), so that a study compiles it while it draws its plots and
    envelopes; the map itself waits for it, and is the same. Returns the thread, or ``None`` (compiled already, or
    ``MJWS_COMPILE_AHEAD=0``)."""
    from mjws.jit.ahead import compile_in_thread

    lay = map_layout(parse_kinematics(kinematics_text(robot)), voxel, frame)
    part = orientation_bins(int(directions), int(rolls))
    args = _kernel_args(robot, 0, voxel, lay, part)
    kernel = _kernel(robot, f"dx-{lay.kind}", frame, lay.kind)
    return compile_in_thread(kernel, _call(args, 0, 0, _Cells(1, _words(part))))


def _threads(kernel: Callable[..., None], start: int, stop: int, args: tuple[Any, ...], acc: list[_Cells]) -> None:
    """Samples ``start … stop − 1`` over the threads, thread t into ``acc[t]``."""
    threads = len(acc)
    per = -(-(stop - start) // threads)
    spans = [(start + t * per, min(stop, start + (t + 1) * per)) for t in range(threads)]

    def work(a: int, b: int) -> None:
        for t in range(a, b):
            s0, s1 = spans[t]
            if s1 > s0:
                kernel(*_call(args, s0, s1, acc[t]))

    run_chunks(work, threads, align=1, min_chunk=1)


def run_dexterity_kernel(start: int, stop: int, robot: Robot, how: tuple[Any, ...], args: tuple[Any, ...]) -> _Cells:
    """Samples ``start … stop − 1`` into fresh accumulators (a cluster worker's chunk), merged over threads;
    ``how`` = (kernel kind, frame, layout, cells, words per cell)."""
    kind, frame, layout, size, nw = how
    acc = [_Cells(size, nw)]  # one kernel thread: Dask runs one task per worker thread
    _threads(_kernel(robot, kind, frame, layout), start, stop, args, acc)
    for c in acc[1:]:
        acc[0].merge(c)
    return acc[0]


def _mean(fixed: npt.NDArray[np.int64], count: npt.NDArray[np.uint32]) -> npt.NDArray[np.float64]:
    """Per cell, the mean of values summed in 2^-32 fixed point (0 where nothing was counted)."""
    return np.where(count > 0, fixed * 2.0**-32 / np.maximum(count, 1), 0.0)


def _reached_bits(acc: list[_Cells], sectors: int) -> int:
    """Reached cells of the threads' bitsets together; for ``sectors > 1``, of their union over the
    sectors (each ring's orientations at any azimuth: what the folded map is made of, at a fraction of
    the folding's cost)."""
    total = acc[0].bits.copy()
    for c in acc[1:]:
        total |= c.bits
    if sectors > 1:
        total = np.bitwise_or.reduce(total.reshape(sectors, -1), axis=0)
    return int(np.bitwise_count(total).sum())
