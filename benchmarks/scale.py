"""Scaling: samples/s in one process (1 and 2 threads) and on a Dask LocalCluster of 1 and 2 workers, and
the cost of one chunk (a task of a few samples), all in the same run.

    .venv/bin/python benchmarks/scale.py [ROBOT]      (default: wam7)

Needs `pip install mjws[dask]`. Run on a quiet machine: the workers are processes on the same cores.
"""

from __future__ import annotations

import os
import sys
import time

from common import best_of, machine, table

import mjws
from mjws.dexterity.sampling import dexterity_map
from mjws.jit import cluster


def main() -> None:
    name = sys.argv[1] if len(sys.argv) > 1 else "wam7"
    robot = mjws.load_robot(name)
    n = 1 << 27
    mjws.sample_workspace(robot, 1 << 20, method="uniform", points=0)
    rows = []
    for threads in (1, 2):
        os.environ["MJWS_NUM_THREADS"] = str(threads)
        rate = n / best_of(lambda: mjws.sample_workspace(robot, n, method="uniform", points=0), 2)
        rows.append((f"one process, {threads} thread(s)", rate))
    os.environ.pop("MJWS_NUM_THREADS", None)
    overhead = {}
    for workers in (1, 2):
        client = cluster.connect(f"local:{workers}")
        client.wait_for_workers(workers)
        mjws.sample_workspace(robot, 1 << 22, method="uniform", points=0, client=client)  # workers load kernels
        rate = n / best_of(lambda c=client: mjws.sample_workspace(robot, n, method="uniform", points=0, client=c), 2)
        rows.append((f"LocalCluster, {workers} worker(s) x 1 thread", rate))
        old = cluster.CHUNK
        cluster.CHUNK = 1 << 10
        t0 = time.perf_counter()
        mjws.sample_workspace(robot, 1 << 17, method="uniform", points=0, client=client)  # 128 tiny chunks
        overhead[workers] = (time.perf_counter() - t0) / 128
        cluster.CHUNK = old
        if workers == 2:
            t0 = time.perf_counter()
            m = dexterity_map(mjws.load_robot("ur5e"), client=client)
            rate = m.samples / (time.perf_counter() - t0)
            rows.append((f"dexterity map ur5e (converged, {m.samples:.3g} samples), 2 workers", rate))
        lc = client.cluster
        client.close()
        lc.close()
    print(f"# Scaling, {name}, uniform workspace sampling, {n:.3g} samples; {machine()}\n")
    print(table(rows, "one process, 1 thread(s)"))
    print()
    for w, s in overhead.items():
        print(f"- cost of one chunk ({1 << 10} samples) on {w} worker(s): {1000 * s:.2f} ms")


if __name__ == "__main__":
    main()
