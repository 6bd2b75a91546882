"""Base placement: the search end to end, the map's inverse query, and brute-force IK over the same grid.

    .venv/bin/python benchmarks/place.py [ROBOT ...]      (default: ur5e wam7)

The issue's case: 100 task poses (world frame, made from a known base and random contact-free
configurations, so a full-coverage base exists), a 2 × 2 m region, 72 yaws, the dexterity map built
beforehand (as ``--map`` loads it), 10 candidates verified in the floor cell. Reported in the same run:

* ``place_base`` end to end (scoring, picking, verification, ranking), best of 2;
* the inverse query alone (``DexterityMap.inverse`` over the whole grid, as the search runs it):
  candidate × task evaluations per second;
* the baseline, brute force: ``verify_bases`` (IK with contacts, no map) timed on 20 candidates of the grid,
  times the grid's candidate count — what the same search would cost without the map.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np
from common import machine

import mjws
from mjws.dexterity.inverse import base_transforms
from mjws.jit.streams import random_configurations
from mjws.placement.cell import load_cell
from mjws.placement.search import MAP_MARGIN, _scores, _yaw_invariant, place_base
from mjws.placement.tasks import as_tasks
from mjws.placement.verify import verify_bases


def tasks_from(robot: mjws.Robot, base: np.ndarray, n: int) -> np.ndarray:
    model = load_cell(None).model(robot)
    q = random_configurations(robot, 8 * n, np.random.default_rng(7))
    free = np.array([c is None for c in model.contacts(base, q)])
    T = base_transforms(base[None])[0] @ robot.fk(q[free])
    return T[T[:, 2, 3] > 0.1][:n]


def run(name: str) -> None:
    robot = mjws.load_robot(name)
    base = np.array([0.3, -0.2, 0.0, 0.6])
    T = tasks_from(robot, base, 100)
    t0 = time.perf_counter()
    dmap = mjws.dexterity_map(robot, seed=0)
    built = time.perf_counter() - t0
    region = (base[0] - 1.0, base[0] + 1.0, base[1] - 1.0, base[1] + 1.0)
    place_base(robot, T[:5], dmap=dmap, region=region, yaw_steps=4, top=1)  # compile and warm
    best, p = math.inf, None
    for _ in range(2):
        t0 = time.perf_counter()
        p = place_base(robot, T, dmap=dmap, region=region, yaw_steps=72, top=10)
        best = min(best, time.perf_counter() - t0)
    assert p is not None
    step = dmap.voxel_m / 2
    xs = region[0] + step * np.arange(math.floor((region[1] - region[0]) / step + 1e-9) + 1)
    ys = region[2] + step * np.arange(math.floor((region[3] - region[2]) / step + 1e-9) + 1)
    yaws = np.zeros(1) if _yaw_invariant(dmap) else -math.pi + 2 * math.pi * np.arange(72) / 72
    tasks = as_tasks(T)
    t0 = time.perf_counter()
    _scores(dmap, tasks, xs, ys, 0.0, yaws, MAP_MARGIN)
    query = time.perf_counter() - t0
    evaluated = len(xs) * len(ys) * len(yaws) * len(T)
    answered = len(xs) * len(ys) * 72 * len(T)
    sample = np.array([[x, y, 0.0, 0.0] for x, y in zip(np.linspace(*region[:2], 20), np.linspace(*region[2:], 20),
                                                          strict=True)])  # fmt: skip
    model = load_cell(None).model(robot)
    t0 = time.perf_counter()
    verify_bases(robot, model, T, sample)
    per_candidate = (time.perf_counter() - t0) / len(sample)
    grid = len(xs) * len(ys) * 72
    print(f"## {name} ({dmap.symmetry} map, {dmap.samples:.3g} samples, built in {built:.1f} s)\n")
    print(f"- tasks {len(T)}, grid {len(xs)} × {len(ys)} × 72 yaws = {grid} candidates, 10 verified")
    print(f"- place_base end to end: **{best:.2f} s** (best of 2); best base ({p.base[0]:.3f}, {p.base[1]:.3f}, "
          f"yaw {math.degrees(p.base[3]):.0f}°), verified {p.best['reached']}/{len(T)}")  # fmt: skip
    print(f"- inverse query: {query:.2f} s, {evaluated / query:.3g} candidate×task evaluations/s computed"
          + (f", {answered / query:.3g}/s answered (yaw-invariant map: one yaw stands for 72)"
             if evaluated != answered else ""))  # fmt: skip
    print(f"- brute force (IK with contacts at every candidate, no map): {per_candidate * 1000:.0f} ms per "
          f"candidate → {per_candidate * grid / 3600:.1f} h for the grid ({per_candidate * grid / best:.3g}× the "
          "search)\n")  # fmt: skip


def main() -> None:
    print(f"# Base placement — {machine()}\n")
    for name in sys.argv[1:] or ["ur5e", "wam7"]:
        run(name)


if __name__ == "__main__":
    main()
