"""Where the kernels' time goes, and the roofline they are measured against (one thread, all in one run).

    .venv/bin/python benchmarks/profile.py [--avx2-code[=CPU]] [ROBOT ...]

Default robots: wam7 smokie; then the dexterity kernel.

Each kernel is compiled again from its generated source, whole and with parts cut out, uncached so that
its machine code can be read back (numba does not show the code of a cached function):

* per sample, one thread: the whole kernel; its arithmetic loop alone (the scatter loop cut); the same
  without the sweep cells (the continuum volume's lattice); the draw and sin/cos of every joint alone;
* the scatter loop's cost in place (the whole kernel minus its arithmetic loop): random read-modify-writes
  into the grid and the sweep cells, which outgrow the caches;
* the instruction mix of the main vector loop, per sample: multiplies and FMAs (ports 0 and 1),
  64-bit integer multiplies (three µops each on port 0), divisions and square roots, the rest;
* the machine's measured peak: independent FMAs per ns, which with two FMA ports per core gives the
  clock; the compute roofline is the main loop's µops — those of ports 0 and 1 (multiplies, FMAs) at two
  per cycle, or all vector µops at three (ports 0, 1, 5), whichever is slower — plus the scatter loop.

On an AVX-512 CPU the kernels use 512-bit vectors; run with ``MJWS_VECTOR_BITS=256`` to see 256-bit ones.
"""

from __future__ import annotations

import collections
import importlib.util
import os
import re
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from common import machine, rerun_as_avx2_code

import mjws
from mjws.jit import streams
from mjws.jit.codegen import SINCOS_CONSTANTS, _sincos_lines
from mjws.jit.runtime import configure_vectors
from mjws.workspace.kernel import workspace_source
from mjws.workspace.sampler import Sampler

_DIR = Path(tempfile.mkdtemp(prefix="mjws-profile-"))
_count = [0]


def compile_source(source: str, name: str) -> Callable[..., object]:
    """The function ``name`` of ``source``, compiled without numba's cache (so its code can be inspected)."""
    _count[0] += 1
    path = _DIR / f"variant_{_count[0]}.py"
    path.write_text(source.replace("cache=True", "cache=False"))
    configure_vectors()
    spec = importlib.util.spec_from_file_location(path.stem, path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return getattr(mod, name)


def ns_per_sample(call: Callable[[int, int], object], n: int = 1 << 23, repeat: int = 3) -> float:
    call(0, 4096)  # compile
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        call(0, n)
        best = min(best, time.perf_counter() - t0)
    return best / n * 1e9


def cut_scatter(source: str) -> str:
    """The kernel without its scatter loop (the second ``for j`` of a block) and captures."""
    lines = source.splitlines()
    loops = [k for k, ln in enumerate(lines) if ln == "        for j in range(m):"]
    end = next(k for k, ln in enumerate(lines) if ln.startswith("        if capmax > 0:"))
    return "\n".join(lines[: loops[-1]] + lines[end:]) + "\n"


def ws_call(s: Sampler, kernel: Callable[..., object]) -> Callable[[int, int], object]:
    sp, dof = s.sweep, s.robot.dof
    nx, ny, nz = s.geometry.shape
    return lambda a, b: kernel(s.key, s.shifts, np.zeros(dof), 1, s.sig, a, b, s.lo, s.span, s.geometry.origin,
                               1 / s.voxel, nx, ny, nz, s.grids[0], s.no_bits, s.center, np.zeros(14 + dof),
                               np.zeros(1, np.int64), np.zeros(dof), 0, s.no_marks, np.uint32(1), sp.axis, sp.c2,
                               sp.n1, sp.n2, sp.o1, sp.o2, float(sp.direction), s.cells[0]["cells"],
                               s.cells[0]["ext"], 0)  # fmt: skip


def draw_sincos_source(robot: mjws.Robot, draw: bool = True, trig: bool = True) -> str:
    """A kernel that draws every joint of the uniform stream (or reads it from ``q``, 512 values in L1) and
    takes its sin and cos (or not), nothing else."""
    dof = robot.dof
    body = [streams.counter_source("i", dof)] if draw else []
    for k in range(dof):
        unit = streams.unit_source("z")
        body += (
            [*streams.mix_step_source(k + 1), f"x{k} = lo[{k}] + span[{k}] * {unit}"]
            if draw
            else [f"x{k} = q[j] + {k}.0"]
        )
        body += _sincos_lines(f"x{k}", f"s{k}", f"c{k}") if trig else [f"s{k} = x{k}", f"c{k} = 0.0"]
    body.append("out[j] = " + " + ".join(f"s{k} + c{k}" for k in range(dof)))
    consts = [f"{k} = {v!r}" for k, v in SINCOS_CONSTANTS.items()]
    return "\n".join([
        "import math", "import numba", "import numpy as np", *consts, *streams.kernel_constants(),
        "@numba.njit(nogil=True, fastmath={'contract'}, boundscheck=False, error_model='numpy')",
        "def f(key, lo, span, q, out, start, stop):",
        "    for i0 in range(start, stop, 512):",
        "        for j in range(min(512, stop - i0)):",
        "            i = i0 + j",
        *["            " + ln for ln in body],
    ]) + "\n"  # fmt: skip


def stream_rows(s: Sampler) -> list[tuple[str, float]]:
    """ns per sample of the draw and the sin/cos of every joint, together and each alone."""
    q, out = np.random.default_rng(0).uniform(-3.0, 3.0, 512), np.empty(512)
    rows = []
    for label, draw, trig in (("draw + sin/cos of every joint alone", True, True), ("draw alone", True, False),
                              ("sin/cos alone", False, True)):  # fmt: skip
        f = compile_source(draw_sincos_source(s.robot, draw, trig), "f")
        rows.append((label, ns_per_sample(lambda a, b, f=f: f(s.key, s.lo, s.span, q, out, a, b))))
    return rows


PEAK = """
import numba

@numba.njit(fastmath={'contract'})
def f(x, out, rep):
    for _ in range(rep):
        for j in range(x.size):
            a = x[j]
            b = a * 1.0001 + 0.3
            c = a * 0.9999 + 0.1
            d = a * 1.0002 + 0.2
            e = a * 0.9998 + 0.4
            for _k in range(8):
                b = b * 0.999 + 0.001
                c = c * 0.999 + 0.001
                d = d * 0.999 + 0.001
                e = e * 0.999 + 0.001
            out[j] = b + c + d + e
"""


def fma_peak() -> tuple[float, int]:
    """Independent double FMAs per ns on one core, and the vector lanes the loop used."""
    f = compile_source(PEAK, "f")
    x, out = np.random.default_rng(0).random(512), np.empty(512)
    f(x, out, 1)
    rep = 100_000
    t0 = time.perf_counter()
    f(x, out, rep)
    per_ns = 512 * rep * 36 / (time.perf_counter() - t0) / 1e9
    asm = f.inspect_asm(f.signatures[0])  # type: ignore[attr-defined]
    return per_ns, 8 if "zmm" in asm else 4


_KINDS = {
    "mul/fma": re.compile(r"^v(f(n)?m(add|sub)|mul)\d*[ps]d$"),
    "int mul (3 µops)": re.compile(r"^vpmullq$"),
    "32-bit int mul (AVX2: three per 64-bit product)": re.compile(r"^vpmuludq$"),
    "masked load/store (AVX2)": re.compile(r"^v(p)?maskmov"),
    "div/sqrt": re.compile(r"^v(div|sqrt)[ps]d$"),
    "convert/round": re.compile(r"^v(cvt|rndscale|round)"),
}


def instruction_mix(kernel: Callable[..., object], lanes: int) -> dict[str, float]:
    """Per sample, the vector loops' instructions by kind: the main loop (the block with the most FMAs) and
    the draw's loop (the most 64-bit multiplies: ``vpmullq`` with AVX-512, ``vpmuludq`` without)."""
    asm = kernel.inspect_asm(kernel.signatures[0])  # type: ignore[attr-defined]
    blocks = re.split(r"\n\.LBB\d+_\d+:", asm)
    main = max(blocks, key=lambda b: b.count("vfmadd"))
    draw = max(blocks, key=lambda b: b.count("vpmullq") + b.count("vpmuludq"))  # the draw's own loop
    block = main + ("\n" + draw if draw is not main else "")
    ops = [ln.split()[0] for ln in block.splitlines() if ln.strip() and not ln.strip().startswith((".", "#"))]
    mix: dict[str, float] = collections.Counter()
    for op in ops:
        kind = next((k for k, rx in _KINDS.items() if rx.match(op)), "other")
        mix[kind] += 1
    mix["stack spills/reloads"] = sum("rsp)" in ln and "mm" in ln for ln in block.splitlines())
    return {k: v / lanes for k, v in mix.items()} | {"all": len(ops) / lanes}


def dexterity_rows(robot: mjws.Robot) -> list[tuple[str, float]]:
    """ns per sample of the dexterity kernel (default map), loop by loop: the draw; the arithmetic (chain,
    pose, Jacobian, Gram matrix, Cholesky, cell and angles); the binning and cell statistics (hits,
    manipulability, and every 256th sample's condition number, solved in batches); the bits' scatter."""
    import mjws.dexterity.sampling as ds
    from mjws.dexterity.kernel import dexterity_source

    seen: dict[str, object] = {}
    run = ds._threads

    def spy(kernel, start, stop, args, acc):  # type: ignore[no-untyped-def]
        seen.update(args=args, acc=acc)
        return run(kernel, start, stop, args, acc)

    ds._threads = spy  # type: ignore[assignment]
    try:
        m = ds.dexterity_map(robot, 100_000)
    finally:
        ds._threads = run  # type: ignore[assignment]
    layout = {"revolution": "rings", "sector": "sectors"}.get(m.symmetry, "voxels")
    src = dexterity_source(robot, None, layout)
    lines = src.splitlines()
    loops = [k for k, ln in enumerate(lines) if ln == "        for j in range(m):"]
    tail = lines[next(k for k, ln in enumerate(lines) if ln == "    if nkb > 0:") :]
    args, c = seen["args"], seen["acc"][0]  # type: ignore[index]
    key, rest, axis, inv_len = args[0], args[1:-2], args[-2], args[-1]  # type: ignore[index]
    cond = next(k for k, ln in enumerate(lines) if ln.strip() == "if i0 + j == nk:")
    variants = {
        "draw loop": lines[: loops[1]],
        "+ arithmetic loop": lines[: loops[2]],
        "+ binning and cell statistics, without the condition number": lines[:cond] + lines[loops[3] :],
        "+ the condition number (every 256th sample)": lines[: loops[3]] + tail,
        "whole kernel (+ the bits' scatter)": lines,
    }
    rows = []
    for label, part in variants.items():
        f = compile_source("\n".join(part) + "\n", "dx")
        rows.append((label, ns_per_sample(lambda a, b, f=f: f(key, a, b, *rest, c.bits, c.hits, axis, inv_len, c.wmax,
                                                               c.wsum, ds.COND_EVERY, c.kmax, c.ksum, c.kcnt),
                                          n=1 << 22)))  # fmt: skip
    print(f"## dexterity map kernel, {robot.name} ({layout}, {c.bits.nbytes / 2**20:.1f} MB of bits per thread)\n")
    print("| loops, cumulative | ns per sample | samples/s, one thread |\n|---|---:|---:|")
    for label, ns in rows:
        print(f"| {label} | {ns:.1f} | {1e9 / ns:.3g} |")
    print()
    return rows


def main() -> None:
    rerun_as_avx2_code()
    names = [a for a in sys.argv[1:] if a != "--dexterity"] or ["wam7", "smokie"]
    peak, lanes = fma_peak()
    clock = peak / lanes / 2  # two FMA ports per core: GHz
    bits = os.environ.get("MJWS_VECTOR_BITS", "unset")
    print(f"# Kernel profile, one thread; {machine()}; MJWS_VECTOR_BITS={bits}\n")
    print(f"Measured FMA peak: {peak:.1f} double FMAs/ns ({lanes} lanes, two ports: {clock:.2f} GHz)\n")
    for name in names:
        robot = mjws.load_robot(name)
        s = Sampler(robot, None, 0, 0.02, threads=1)
        sp = s.sweep
        full_src = workspace_source(robot, None, "uniform", sp.joint, sp.mode, sp.ncut)
        bare_src = workspace_source(robot, None, "uniform", -1, 0, 1)
        full = compile_source(full_src, "ws")
        rows = [
            ("whole kernel", ns_per_sample(ws_call(s, full))),
            ("arithmetic loop alone (no scatter)",
             ns_per_sample(ws_call(s, compile_source(cut_scatter(full_src), "ws")))),
            ("whole, without the sweep cells", ns_per_sample(ws_call(s, compile_source(bare_src, "ws")))),
            ("arithmetic alone, without the sweep cells",
             ns_per_sample(ws_call(s, compile_source(cut_scatter(bare_src), "ws")))),
        ]  # fmt: skip
        rows += stream_rows(s)
        mix = instruction_mix(full, lanes)
        p01 = mix.get("mul/fma", 0) + 3 * mix.get("int mul (3 µops)", 0) + mix.get("convert/round", 0)
        p01 += mix.get("32-bit int mul (AVX2: three per 64-bit product)", 0)
        uops = mix["all"] + 2 * mix.get("int mul (3 µops)", 0)
        # ns per sample: port-0/1 µops at two per cycle, or all vector µops at three (ports 0, 1, 5)
        ideal = max(p01 / 2, uops / 3) / clock
        print(f"## {name} (sweep mode {sp.mode}, {sp.ncut} cuts)\n")
        print("| part | ns per sample | samples/s, one thread |\n|---|---:|---:|")
        for label, ns in rows:
            print(f"| {label} | {ns:.1f} | {1e9 / ns:.3g} |")
        print("\n| vector loops (draw, arithmetic), per sample | instructions |\n|---|---:|")
        for kind, count in sorted(mix.items(), key=lambda kv: -kv[1]):
            print(f"| {kind} | {count:.1f} |")
        floor = rows[0][1] - rows[1][1]  # the scatter loop, in place: whole kernel minus its arithmetic
        mb_grid = s.geometry.size * 4 / 2**20
        mb_cells = (s.cells[0]["ext"].nbytes + s.cells[0]["cells"].nbytes) / 2**20
        total = ideal + floor
        print(
            f"\nThe scatter loop (whole minus arithmetic): {floor:.1f} ns into a {mb_grid:.1f} MB grid and "
            f"{mb_cells:.1f} MB of sweep cells; the sweep cells in all: {rows[0][1] - rows[2][1]:.1f} ns."
        )
        print(
            f"\nCompute roofline: {p01:.0f} port-0/1 µops per sample at 2 per cycle = {p01 / 2 / clock:.1f} ns, "
            f"{uops:.0f} µops at 3 per cycle = {uops / 3 / clock:.1f} ns; the larger, plus the scatter loop: "
            f"{total:.1f} ns = {1e9 / total:.3g}/s per core, {2e9 / total:.3g}/s on two "
            f"(measured {rows[0][1]:.1f} ns: the kernel runs at {total / rows[0][1]:.0%} of it).\n"
        )


if __name__ == "__main__":
    main()
    for name in ("ur5e", "wam7"):
        dexterity_rows(mjws.load_robot(name))
