"""Static cross-check throughput: 1e6 WAM configurations x 9 sites through mujoco.batch.

    .venv/bin/python benchmarks/crosscheck.py [--n 1000000]

Compares the whole cross-check (MuJoCo batched kinematics + the compiled comparison) with
MuJoCo's batched forward alone, in the same process. Compilation excluded (a warm-up run).
"""

from __future__ import annotations

import argparse
import time

import mujoco
import mujoco.batch
import numpy as np
from common import machine

import mjws


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=1_000_000)
    args = parser.parse_args()
    robot = mjws.load_robot("wam7")
    mjws.crosscheck(robot, samples=1000, stepped_targets=0)  # compile / load the kernels
    t0 = time.perf_counter()
    report = mjws.crosscheck(robot, samples=args.n, stepped_targets=0)
    total = time.perf_counter() - t0
    model = mjws.compile_model(robot, scene=False)
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT | mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    batch = mujoco.batch.Batch(model, nsim=32768, nthread=0)
    qpos = batch.bind("qpos")
    q = np.random.default_rng(0).random((args.n, 7))
    t0 = time.perf_counter()
    for c in range(0, args.n, 32768):
        m = min(32768, args.n - c)
        qpos[:m] = q[c : c + m]
        batch.forward(np.arange(m), stage=mujoco.mjtStage.mjSTAGE_POS)
    forward = time.perf_counter() - t0
    print(f"# Static cross-check, wam7, {args.n:.0e} configurations x {len(report.sites)} sites; {machine()}\n")
    print("| what | seconds | configs/s |")
    print("|---|---:|---:|")
    print(f"| MuJoCo batch forward alone | {forward:.2f} | {args.n / forward:.3g} |")
    print(f"| mjws.formats.crosscheck (forward + compiled comparison) | {total:.2f} | {args.n / total:.3g} |")
    print(f"\n{report.line()}")


if __name__ == "__main__":
    main()
