"""Dexterity map: kernel throughput against a numpy baseline, build time, and accuracy against IK.

    .venv/bin/python benchmarks/dexterity.py [--throughput] [--avx2-code[=CPU]] [ROBOT ...]  (default: ur5e smokie wam7)
    .venv/bin/python benchmarks/dexterity.py --fold [ROBOT ...]  (default: panda iiwa14 wam7)

Baseline: the numpy DH chain of benchmarks/fk.py with the same orientation binning in numpy
(`OrientationBins.cells_of`) and `np.unique` over (voxel, cell), on 2e5 samples. Accuracy: RM4D's
protocol — 3000 poses uniform in the reach cylinder about joint 1's axis with uniform random
orientations; the truth is `solve_ik` success (1 mm / 1°). The poses are seed 1's (the query margin
was chosen on seed 0's). Build times at the default 5 cm and at 2 cm cells. ``--fold``: a partial turn's
sector fold (`sectors_to_voxels`) against the fold sector by sector that defines it, in `dexterity_map(robot, 4096)`
at the defaults (the fold's cost dominates so few samples), interleaved.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np
from common import best_of, machine, rerun_as_avx2_code, rerun_with_256_bit_vectors, table
from fk import numpy_chain

import mjws
from mjws.dexterity.bins import orientation_bins
from mjws.dexterity.sampling import dexterity_map
from mjws.jit.streams import random_configurations
from mjws.kinematics.transforms import quat_to_matrix


def numpy_map(robot: mjws.Robot, n: int) -> int:
    T = numpy_chain(robot, random_configurations(robot, n, np.random.default_rng(0)))
    cells = orientation_bins(200, 12).cells_of(T[:, :3, 2], T[:, :3, 0])
    vox = np.floor(T[:, :3, 3] / 0.05).astype(np.int64)
    return len(np.unique(np.column_stack([vox, cells]), axis=0))


def accuracy(
    robot: mjws.Robot, m: mjws.dexterity.map.DexterityMap, n: int = 3000, seed: int = 1
) -> tuple[float, float, float, float]:
    rng = np.random.default_rng(seed)
    centre = np.asarray(m.axis[:3]) if m.axis else robot.base[:3, 3]
    R = robot.reach_bound()
    rho, ph, z = R * np.sqrt(rng.random(n)), rng.uniform(-np.pi, np.pi, n), rng.uniform(-R, R, n)
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, 0, 3], T[:, 1, 3], T[:, 2, 3] = centre[0] + rho * np.cos(ph), centre[1] + rho * np.sin(ph), centre[2] + z
    T[:, :3, :3] = [quat_to_matrix(q / np.linalg.norm(q)) for q in rng.normal(size=(n, 4))]
    truth, pred = mjws.solve_ik(robot, T).success, m.reached(T)
    tp, fp = (pred & truth).sum(), (pred & ~truth).sum()
    return truth.mean(), (pred == truth).mean(), tp / max(truth.sum(), 1), fp / max((~truth).sum(), 1)


def kernel_rate(robot: mjws.Robot, n: int = 10_000_000) -> float:
    """The kernel's samples/s over the threads: the marginal rate between maps of n and 3n samples, so the
    work done once per map (allocation, the sector fold, the result) cancels."""
    t1 = best_of(lambda: dexterity_map(robot, n), 2)
    t3 = best_of(lambda: dexterity_map(robot, 3 * n), 2)
    return 2 * n / (t3 - t1)


def fold_times(names: list[str], rounds: int = 3) -> None:
    """Interleaved `dexterity_map(robot, 4096)` times with the cyclic-run fold and with the fold sector by sector."""
    from mjws.dexterity import cells

    runs = cells._windows
    print(f"# Sector fold, dexterity_map(robot, 4096) at the defaults, best of {rounds} interleaved; {machine()}\n")
    print("| robot | sector by sector (s) | cyclic runs (s) | × |")
    print("|---|---:|---:|---:|")
    for name in names:
        robot = mjws.load_robot(name)
        dexterity_map(robot, 4096)  # compile
        best = {"loop": float("inf"), "runs": float("inf")}
        try:
            for _ in range(rounds):
                for mode in best:
                    cells._windows = (lambda *a: None) if mode == "loop" else runs  # type: ignore[assignment]
                    best[mode] = min(best[mode], best_of(lambda r=robot: dexterity_map(r, 4096), 1))
        finally:
            cells._windows = runs
        print(f"| {name} | {best['loop']:.2f} | {best['runs']:.2f} | {best['loop'] / best['runs']:.1f} |", flush=True)


def main() -> None:
    if "--fold" in sys.argv:
        fold_times([a for a in sys.argv[1:] if not a.startswith("--")] or ["panda", "iiwa14", "wam7"])
        return
    rerun_as_avx2_code()
    names = [a for a in sys.argv[1:] if not a.startswith("--")] or ["ur5e", "smokie", "wam7"]
    ur5e, wam = mjws.load_robot("ur5e"), mjws.load_robot("wam7")
    dexterity_map(ur5e, 1000)
    dexterity_map(wam, 1000)
    rows = [
        ("numpy chain + binning + np.unique, 2e5", 2e5 / best_of(lambda: numpy_map(ur5e, 200_000), 1)),
        ("map kernel, ur5e (rings)", kernel_rate(ur5e)),
        ("map kernel, wam7 (sectors)", kernel_rate(wam)),
        ("dexterity_map(wam7, 2e7), end to end (with the sector fold)",
         2e7 / best_of(lambda: dexterity_map(wam, 20_000_000), 2)),
    ]  # fmt: skip
    print(f"# Dexterity map throughput; {machine()}; MJWS_VECTOR_BITS={os.environ.get('MJWS_VECTOR_BITS', 'unset')}\n")
    print(table(rows, "numpy chain + binning + np.unique, 2e5"))
    rerun_with_256_bit_vectors(__file__, ["--throughput"])
    if "--throughput" in sys.argv:
        return
    print("\n| robot | symmetry | samples 5 cm | build 5 cm (s) | samples 2 cm | build 2 cm (s) "
          "| reachable share | accuracy | TPR | FPR |")  # fmt: skip
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in names:
        robot = mjws.load_robot(name)
        t0 = time.perf_counter()
        m = dexterity_map(robot)
        built = time.perf_counter() - t0
        t0 = time.perf_counter()
        fine = dexterity_map(robot, voxel=0.02)
        built_fine = time.perf_counter() - t0
        share, acc, tpr, fpr = accuracy(robot, m)
        cells = f"{share:.3f} | {acc:.3f} | {tpr:.3f} | {fpr:.3f}"
        print(f"| {name} | {m.symmetry} | {m.samples:.3g} | {built:.1f} | {fine.samples:.3g}"
              f"{'' if fine.converged else ' (cap)'} | {built_fine:.1f} | {cells} |", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
