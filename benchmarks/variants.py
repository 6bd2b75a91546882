"""The workspace kernel's four code variants on this CPU: indices in floats or integers, lanes stored plainly or masked.

    .venv/bin/python benchmarks/variants.py [--avx2-code[=CPU]] [--rounds N] [ROBOT ...]

Every variant gives the same bits (``tests/workspace/test_float_indices.py``); which is fastest depends on the CPU
(``mjws.workspace.kernel.default_floats``, ``mjws.jit.vectors.slow_masked_stores`` choose). Each variant's kernel
is compiled from its generated source and run in turn on **one** sampler, so every variant writes the same arrays
(separate samplers, or separate processes, add their memory's luck to the noise), 2^24 samples per run; the order
of the variants is reversed every other round. Prints each variant's median rate on 2 threads and its ratio to
this CPU's default variant, for uniform sampling and refinement rounds. Default robots: wam7 (a partial turn),
smokie (a full turn).
"""

from __future__ import annotations

import statistics
import sys
import time

from common import machine, rerun_as_avx2_code

import mjws
from mjws.jit import runtime, vectors
from mjws.workspace.kernel import default_floats, kernel_methods, workspace_source
from mjws.workspace.sampler import Sampler

#: name: (floats, plain)
VARIANTS = {"floats, plain": (True, True), "floats, masked": (True, False),
            "integers, plain": (False, True), "integers, masked": (False, False)}  # fmt: skip


def rates(robot: mjws.Robot, method: str, rounds: int, n: int = 1 << 24) -> dict[str, float]:
    """Median samples/s of each variant on one sampler (refinement: around the pilot's sparse voxels, capturing)."""
    s = Sampler(robot, None, 0, 0.02)
    sp = s.sweep
    kernels = {}
    for name, (floats, plain) in VARIANTS.items():
        source = workspace_source(robot, None, kernel_methods(method), sp.joint, sp.mode, sp.ncut, floats, plain)
        kernels[name] = runtime.kernel_module(source).ws
    s.run(1 << 19)
    s.run(1 << 19, capture=True)
    capture = method == "perturb"
    seeds = s.sparse_seeds() if capture else None
    got: dict[str, list[float]] = {name: [] for name in VARIANTS}
    for r in range(rounds + 1):
        for name in list(VARIANTS)[:: 1 if r % 2 else -1]:
            s._kernel = lambda *_, k=kernels[name]: k  # type: ignore[method-assign]
            t0 = time.perf_counter()
            s.run(n if r else 1 << 16, method, capture=capture, seeds=seeds)  # round 0: compile or load
            if r:
                got[name].append(n / (time.perf_counter() - t0))
    return {name: statistics.median(v) for name, v in got.items()}


def main() -> None:
    rerun_as_avx2_code()
    args = sys.argv[1:]  # (without --avx2-code: rerun_as_avx2_code has run this again without it, or exited)
    rounds = 6
    if "--rounds" in args:
        i = args.index("--rounds")
        rounds = int(args[i + 1])
        del args[i : i + 2]
    names = args or ["wam7", "smokie"]
    print(f"# Workspace kernel variants, 2 cm voxels; {machine()}\n")
    print("| robot, draw | " + " | ".join(VARIANTS) + " |")
    print("|---|" + "---:|" * len(VARIANTS))
    plain = vectors.slow_masked_stores()
    default = next(k for k, v in VARIANTS.items() if v == (default_floats(plain), plain))
    for name in names:
        robot = mjws.load_robot(name)
        for method in ("uniform", "perturb"):
            r = rates(robot, method, rounds)
            cells = [f"{v:.3g}/s ({v / r[default]:.2f}×){' (default)' if k == default else ''}" for k, v in r.items()]
            print(f"| {name}, {'refinement' if method == 'perturb' else method} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
