"""Base placement: the map's inverse over a grid of upright base poses, the best few verified in the cell.

1. **Candidates**: a grid over the region (default: the tasks' bounding box grown by the arm's reach) at half
   the map's voxel in x and y, ``yaw_steps`` yaws, the mount at height ``z``.
2. **Map score** of every candidate: the weighted fraction of tasks the dexterity map holds from it
   (:meth:`~mjws.dexterity.map.DexterityMap.inverse`, no IK). For a map of revolution about a vertical joint 1
   through the mount (joint 1 turns fully), nothing depends on the yaw: yaw 0 stands for all. With
   ``margin_m`` the score of a candidate is its worst over the bases displaced by ``±margin`` in x, in y and
   in both (the mount will not be placed exactly); the margin is rounded up to a whole number of grid steps.
3. **Verification** of the best ``top`` candidates (in order of the margin score, then the score; at least two
   voxels apart in x, y or a quarter turn apart in yaw; the mount not overlapping the cell): every task solved
   by IK and checked contact-free in the cell (:mod:`mjws.placement.verify`).
4. **Refinement**: the grid neighbours of the best verified candidate (the eight in x, y at its yaw, the next
   yaw either way in place) are verified too, and
   again around a better one, up to :data:`REFINE_ROUNDS` times (the map ranks, IK decides).
5. **Ranking** of the verified candidates by verified coverage (weighted), then by the worst reached task's
   manipulability (``rank_by``). The best is verified again at its ``±margin`` displacements:
   ``coverage_at_margin`` is the worst of them.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.core.limits import check_int, check_memory, check_positive
from mjws.dexterity.inverse import held, orientation_rows, orientation_table, vertical_axis
from mjws.dexterity.map import DexterityMap
from mjws.errors import ArgumentError
from mjws.formats.load import as_robot
from mjws.kinematics.robot import Robot
from mjws.placement.cell import Cell, load_cell
from mjws.placement.matching import check_map
from mjws.placement.result import Placement
from mjws.placement.tasks import Tasks, as_tasks
from mjws.placement.verify import Verified, verify_bases

__all__ = ["MAP_MARGIN", "RANK_BY", "place_base"]

RANK_BY = "coverage, then worst task manipulability"
MAP_MARGIN = 0.75  # [voxels] DexterityMap.reached's default, checked against IK (README)
_CHUNK = 1 << 16  # candidates per kernel call (a (tasks × chunk) byte table)
_MAX_CANDIDATES = 1 << 26
REFINE_ROUNDS = 3  # hill-climbing steps around the best verified base


def _grid(lo: float, hi: float, step: float, pad: int) -> ArrayF:
    n = max(1, math.floor((hi - lo) / step + 1e-9) + 1)
    return np.asarray(lo + step * np.arange(-pad, n + pad), dtype=np.float64)


def _default_region(robot: Robot, tasks: Tasks) -> tuple[float, float, float, float]:
    reach = robot.reach_bound() + float(np.linalg.norm(robot.base[:2, 3]))
    p = tasks.poses[:, :3, 3]
    return (float(p[:, 0].min() - reach), float(p[:, 0].max() + reach),
            float(p[:, 1].min() - reach), float(p[:, 1].max() + reach))  # fmt: skip


def _check_region(region: Any) -> tuple[float, float, float, float]:
    try:
        x0, x1, y0, y1 = (float(v) for v in region)
    except (TypeError, ValueError):
        raise ArgumentError("region must be four numbers: XMIN XMAX YMIN YMAX [m]") from None
    if not all(math.isfinite(v) for v in (x0, x1, y0, y1)):
        raise ArgumentError("region must be finite")
    if not (x1 > x0 and y1 > y0):
        raise ArgumentError(f"region must have XMIN < XMAX and YMIN < YMAX (an area), got {x0:g} {x1:g} {y0:g} {y1:g}")
    return x0, x1, y0, y1


def _yaw_invariant(dmap: DexterityMap) -> bool:
    """A map of revolution about a vertical joint 1 through the mount: nothing depends on the yaw."""
    return dmap.symmetry == "revolution" and vertical_axis(dmap)


def _scores(dmap: DexterityMap, tasks: Tasks, xs: ArrayF, ys: ArrayF, z: float, yaws: ArrayF, margin: float) -> ArrayF:
    """``(Y, X, Y')`` map scores of the grid (yaw-major)."""
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    G = X.size
    B = np.column_stack([np.tile(X.ravel(), len(yaws)), np.tile(Y.ravel(), len(yaws)), np.full(G * len(yaws), z),
                         np.repeat(yaws, G)])  # fmt: skip
    orow = orientation_rows(dmap, B, (G, len(yaws)))
    cori = orientation_table(dmap, tasks.poses, B, orow)
    w = tasks.weights / tasks.weights.sum()
    out = np.empty(len(B))
    for c0 in range(0, len(B), _CHUNK):
        sl = slice(c0, c0 + _CHUNK)
        out[sl] = w @ held(dmap, tasks.poses, B[sl], orow[sl], cori, margin)
    return out.reshape(len(yaws), len(xs), len(ys))


def _worst_over_margin(S: ArrayF, k: int) -> ArrayF:
    """Per candidate of the inner grid, the worst score over its displacements by ``±k`` steps."""
    nx, ny = S.shape[1] - 2 * k, S.shape[2] - 2 * k
    out = S[:, k : k + nx, k : k + ny].copy()
    for dx in (-k, 0, k):
        for dy in (-k, 0, k):
            np.minimum(out, S[:, k + dx : k + dx + nx, k + dy : k + dy + ny], out=out)
    return out


def _worst(ver: Verified) -> ArrayF:
    """Per base, the manipulability of its worst reached task (0 where none is reached)."""
    return np.array([float(m[r].min()) if r.any() else 0.0 for m, r in zip(ver.manipulability, ver.reached,
                                                                            strict=True)])  # fmt: skip


def _rank(ver: Verified, w: ArrayF) -> npt.NDArray[np.intp]:
    """Bases best first: by verified coverage, then by the worst reached task's manipulability."""
    return np.lexsort((-_worst(ver), -(ver.reached.astype(float) @ w)))


def _pick(S: ArrayF, Sm: ArrayF, xs: ArrayF, ys: ArrayF, yaws: ArrayF, z: float, top: int, sep: float,
          free: Any) -> list[tuple[int, int, int]]:  # fmt: skip
    """The best ``top`` grid candidates (yaw, x, y indices) by margin score then score, spread out, mount free."""
    order = np.lexsort((-S.ravel(), -Sm.ravel()))
    picked: list[tuple[int, int, int]] = []
    tried = 0
    for flat in order:
        j, i, k = np.unravel_index(flat, S.shape)
        x, y, yaw = xs[i], ys[k], yaws[j]
        near = any(math.hypot(x - xs[pi], y - ys[pk]) < sep and abs(math.remainder(yaw - yaws[pj], 2 * math.pi))
                   < math.pi / 4 for pj, pi, pk in picked)  # fmt: skip
        if near:
            continue
        tried += 1
        if free(np.array([x, y, z, yaw])):
            picked.append((int(j), int(i), int(k)))
            if len(picked) == top:
                break
        if tried > 50 * top and not picked:
            break
    return picked


def place_base(
    robot: Robot | str | Path,
    tasks: Tasks | str | Path | npt.ArrayLike,
    scene: Cell | str | Path | None = None,
    *,
    dmap: DexterityMap | None = None,
    region: tuple[float, float, float, float] | None = None,
    z: float = 0.0,
    yaw_steps: int = 72,
    margin_m: float = 0.0,
    top: int = 10,
    pos_tol: float = 1e-3,
    rot_tol: float = math.radians(1.0),
    seed: int = 0,
) -> Placement:
    """Where to mount ``robot`` so that it reaches ``tasks`` in ``scene`` (see the module doc).

    Args:
        robot: The arm (a :class:`Robot`, a bundled name or a spec, URDF or MJCF path).
        tasks: Task poses in the world frame (:class:`Tasks`, a task file, ``(N, 4, 4)`` or ``(N, 7)``).
        scene: The cell (:class:`Cell` or an MJCF file); None: the floor plane at z = 0.
        dmap: The arm's dexterity map (tool frame); None: built at its defaults.
        region: ``(xmin, xmax, ymin, ymax)`` [m] of the mount's position; None: the tasks' bounding box
            grown by the arm's reach.
        z: Height of the mounting frame [m].
        yaw_steps: Yaws tried, evenly over a turn.
        margin_m: Placement error the result must tolerate [m] (rounded up to grid steps).
        top: Candidates verified by IK in the cell.
        pos_tol: IK position tolerance [m].
        rot_tol: IK rotation tolerance [rad].
        seed: Seed of the IK restarts (and of the map, when it is built here).
    """
    t0 = time.perf_counter()
    robot = as_robot(robot)
    tasks = as_tasks(tasks)
    cell = scene if isinstance(scene, Cell) else load_cell(scene)
    z = float(z)
    if not math.isfinite(z):
        raise ArgumentError(f"z must be a finite height in metres, got {z}")
    check_int(yaw_steps, "yaw_steps", low=1, high=3600)
    check_int(top, "top", low=1, high=1000)
    if not (math.isfinite(margin_m) and margin_m >= 0):
        raise ArgumentError(f"margin_m must be a finite length >= 0 [m], got {margin_m}")
    check_positive(pos_tol, "pos_tol")
    check_positive(rot_tol, "rot_tol")
    if dmap is None:
        from mjws.dexterity.sampling import dexterity_map

        dmap = dexterity_map(robot, seed=seed)
    check_map(dmap, robot)
    x0, x1, y0, y1 = _check_region(region) if region is not None else _default_region(robot, tasks)
    step = dmap.voxel_m / 2
    k = math.ceil(margin_m / step - 1e-9) if margin_m > 0 else 0
    xs, ys = _grid(x0, x1, step, k), _grid(y0, y1, step, k)
    # Joint 1 turning fully about a vertical axis through the mount: the yaw changes nothing; 0 stands for all.
    yaws = np.zeros(1) if _yaw_invariant(dmap) else -math.pi + 2 * math.pi * np.arange(yaw_steps) / yaw_steps
    n = len(xs) * len(ys) * yaw_steps
    if n > _MAX_CANDIDATES:
        raise ArgumentError(f"{n} candidate bases (grid {len(xs)} × {len(ys)} × {yaw_steps} yaws); at most "
                            f"{_MAX_CANDIDATES}: a smaller region or fewer yaws")  # fmt: skip
    check_memory(n * 8 * 3 + len(tasks) * _CHUNK, f"the scores of {n} candidates", "a smaller region or fewer yaws")
    S = _scores(dmap, tasks, xs, ys, z, yaws, MAP_MARGIN)
    Sm = _worst_over_margin(S, k)
    S, xs_in, ys_in = S[:, k : len(xs) - k, k : len(ys) - k], xs[k : len(xs) - k], ys[k : len(ys) - k]
    model = cell.model(robot)
    picked = _pick(S, Sm, xs_in, ys_in, yaws, z, top, 2 * dmap.voxel_m, lambda b: model.base_overlap(b) is None)
    if not picked:
        raise ArgumentError(f"{cell.label}: the cell's geoms overlap the arm's base at every candidate tried "
                            "(move the region or the mount height)")  # fmt: skip
    w = tasks.weights / tasks.weights.sum()

    def bases_of(cands: list[tuple[int, int, int]]) -> ArrayF:
        return np.array([[xs_in[i], ys_in[j2], z, yaws[j]] for j, i, j2 in cands])

    def verify(cands: list[tuple[int, int, int]]) -> Verified:
        b = bases_of(cands)
        return verify_bases(robot, model, tasks.poses, b, pos_tol=pos_tol, rot_tol=rot_tol, seed=seed,
                            length_m=dmap.length_m, prior=dmap.inverse(tasks.poses, b, MAP_MARGIN))  # fmt: skip

    parts = [verify(picked)]
    # Hill-climb on the verified coverage: the map's score ranks the candidates, but near the best one a
    # neighbour the map scored a little lower can reach more; its grid neighbours are verified too.
    seen = set(picked)
    for _ in range(REFINE_ROUNDS):
        ver = Verified.concat(parts)
        best = int(_rank(ver, w)[0])
        j, i, j2 = picked[best]
        near = [(j, ii, kk) for ii in (i - 1, i, i + 1) for kk in (j2 - 1, j2, j2 + 1)
                if 0 <= ii < len(xs_in) and 0 <= kk < len(ys_in)]  # fmt: skip
        near += [((j - 1) % len(yaws), i, j2), ((j + 1) % len(yaws), i, j2)]  # and the next yaws, in place
        near = [c for c in dict.fromkeys(near) if c not in seen]
        seen.update(near)
        near = [c for c, b in zip(near, bases_of(near), strict=True) if model.base_overlap(b) is None]
        if not near:
            break
        parts.append(verify(near))
        picked += near
        if int(_rank(Verified.concat(parts), w)[0]) < len(picked) - len(near):
            break  # no neighbour is better: the best is a local optimum of the verified coverage
    ver = Verified.concat(parts)
    bases = bases_of(picked)
    rank = _rank(ver, w)
    coverage = ver.reached.astype(float) @ w
    worst = _worst(ver)
    best = int(rank[0])
    at_margin = float(coverage[best])
    if k:
        M = k * step
        shifted = np.array([bases[best] + [dx, dy, 0, 0] for dx in (-M, 0, M) for dy in (-M, 0, M) if dx or dy])
        more = verify_bases(robot, model, tasks.poses, shifted, pos_tol=pos_tol, rot_tol=rot_tol, seed=seed,
                            length_m=dmap.length_m, prior=dmap.inverse(tasks.poses, shifted, MAP_MARGIN))  # fmt: skip
        at_margin = min(at_margin, float((more.reached.astype(float) @ w).min()))
    return Placement.build(
        robot=robot, tasks=tasks, cell=cell, dmap=dmap, bases=bases, picked=picked, S=S, Sm=Sm, ver=ver,
        coverage=coverage, worst=worst, rank=rank, coverage_at_margin=at_margin, margin_m=k * step, xs=xs_in,
        ys=ys_in, yaws=yaws, candidates_scored=n, seconds=time.perf_counter() - t0, rank_by=RANK_BY,
    )  # fmt: skip
