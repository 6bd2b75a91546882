"""Issue 24, AVX2: the workspace kernel's code for CPUs without AVX-512 gives the numbers of its code for those with.

Without AVX-512DQ the kernel keeps its voxel and sweep-cell indices in floats (:func:`mjws.jit.vecmath.index_line`):
AVX2 has no vector conversion to 64-bit integers, nor their multiplies and extremes. On AMD's cores before Zen 4 it
also stores its lanes so that LLVM makes no masked stores (:func:`mjws.workspace.indices._lane_lines`), and there it
keeps integer indices (:func:`mjws.workspace.kernel.default_floats`: measured faster on a Zen 3). Every
variant is compiled here, whatever the CPU, and compared bit for bit with the integer, masked one on the grid, the
statistics, the captures and the sweep cells of every sweep kind.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import mjws
from helpers import FULL, PART, box, shell
from mjws.jit import runtime, vectors
from mjws.jit.vecmath import index_line as _index
from mjws.workspace import sampler as sampler_mod
from mjws.workspace.kernel import default_floats, kernel_methods, workspace_source

_ROBOTS = {
    "partial turn": lambda: shell(PART),  # mode 2: angle cuts
    "full turn": lambda: shell(FULL),  # mode 1: revolution cells
    "slide": lambda: box((0.0, 0.5), (0.1, 0.44), (-0.26, 0.2)),  # mode 3: a prismatic sweep joint
    "wam7": lambda: mjws.load_robot("wam7"),  # a 7-joint arm, two cuts
}


@pytest.mark.parametrize("name", list(_ROBOTS))
def test_float_indices_and_plain_stores_give_the_bits_of_integer_indices(name: str, monkeypatch) -> None:
    """A uniform pilot (capturing), then a refinement round from its sparse voxels, through the kernel of each
    variant: the same counts, farthest configuration, extremes, reaches, captures and sweep cells."""
    robot = _ROBOTS[name]()

    def run(floats: bool, plain: bool = False, bits: bool = False) -> list[np.ndarray]:
        s = sampler_mod.Sampler(robot, None, 11, 0.03)
        sp = s.sweep
        methods = kernel_methods("perturb")
        source = workspace_source(robot, None, methods, sp.joint, sp.mode, sp.ncut, floats=floats, plain=plain,
                                  bits=bits)  # fmt: skip
        assert ("np.floor(min(" in source) == floats
        assert (" * one" in source) == plain
        assert ("as_double(" in source) == bits
        kernel = runtime.kernel_module(source).ws
        monkeypatch.setattr(s, "_kernel", lambda *_: kernel)
        s.run(1 << 14, capture=True)
        s.run(1 << 14, "perturb", capture=True, seeds=s.sparse_seeds())
        assert sum(len(v) for v, _ in s.captures) > 0  # the refinement round captured
        caps = [x for c in s.captures for x in c]
        cells = [a for t in s.cells for a in t.values()]
        return [s.counts(), s.best_q, s.mn, s.mx, s.reach2, *caps, *cells]

    ints = run(False)
    # (integer indices with plain stores: AMD before Zen 4; the unit doubles made of their bits: no AVX-512DQ)
    for other in (run(True, bits=True), run(True, plain=True), run(False, plain=True, bits=True)):
        assert len(ints) == len(other) > 7
        assert all(a.dtype == b.dtype and np.array_equal(a, b) for a, b in zip(ints, other, strict=True))
    assert ints[0].sum() == 2 << 14  # every sample counted
    assert any(np.any(c != 0) if c.dtype == np.uint8 else np.isfinite(c).any() for c in ints[-2:])  # cells marked


def test_the_kronecker_kernel_on_either_path_gives_the_same_bits(monkeypatch) -> None:
    """The Kronecker sequence's own kernel (a partial turn, a DH frame on the way: the shoulder's frame)."""
    robot = mjws.load_robot("wam7")
    outs = []
    for floats, plain in ((False, False), (True, True)):
        s = sampler_mod.Sampler(robot, 4, 5, 0.03)
        sp = s.sweep
        source = workspace_source(robot, 4, kernel_methods("kronecker"), sp.joint, sp.mode, sp.ncut, floats=floats,
                                  plain=plain, bits=plain)  # fmt: skip
        kernel = runtime.kernel_module(source).ws
        monkeypatch.setattr(s, "_kernel", lambda *_, k=kernel: k)
        s.run(1 << 14, "kronecker")
        outs.append([s.counts(), s.best_q, s.mn, s.mx, s.reach2, *(a for t in s.cells for a in t.values())])
    assert all(np.array_equal(a, b) for a, b in zip(*outs, strict=True))
    assert outs[0][0].sum() == 1 << 14 and np.count_nonzero(outs[0][0]) > 50


def _clamp_kernel(floats: bool, clamp_low: bool = True):  # type: ignore[no-untyped-def]
    """The index line of one path, compiled: ``out[k] = index(x[k])`` for ``n`` cells."""
    source = "\n".join([
        "import numba", "import numpy as np", "",
        "@numba.njit(cache=True)",
        "def clamp(x, n, out):",
        "    n_top = float(n - 1)",
        "    for k in range(x.size):",
        f"        {_index('i', 'x[k]', 'n', floats, clamp_low)}",
        "        out[k] = int(i)",
    ])  # fmt: skip
    return runtime.kernel_module(source + "\n").clamp


def test_a_float_index_is_the_clamped_integer_of_every_finite_value() -> None:
    """Every edge of the clamp (below 0, -0.0, fractions, the last cell and past it, large values) and NaN give the
    same index on both paths: ``int`` truncates toward zero, then ``[0, n - 1]``; the float path floors the clamped
    value. (Only values beyond 2^63 differ, where the integer conversion overflows: a sample's offset in the grid is
    never one.)"""
    x = np.array([-1e18, -7.5, -1.0, -0.999, -0.0, 0.0, 1e-300, 0.5, 1.0, 3.999999999, 6.0, 6.5, 7.0, 7.25, 8.0, 1e18,
                  math.nan])  # fmt: skip
    x = np.concatenate([x, np.random.default_rng(3).uniform(-20.0, 30.0, 4000)])
    outs = []
    for floats in (False, True):
        out = np.empty(x.size, dtype=np.int64)
        _clamp_kernel(floats)(x, 8, out)
        outs.append(out)
    finite = np.isfinite(x)
    expect = np.clip(np.trunc(x[finite]), 0, 7).astype(np.int64)
    assert np.array_equal(outs[0][finite], expect)
    assert np.array_equal(outs[1][finite], outs[0][finite])
    assert outs[1][-4001] == 0  # NaN, on the float path (the integer conversion of a NaN is undefined in LLVM)
    assert set(outs[1].tolist()) == set(range(8))  # every cell, and nothing outside
    # Where the value is never negative the integer code has no lower clamp (a ring's ρ): the same there.
    nonneg = x[finite & (x >= 0.0)]
    lows = []
    for floats in (False, True):
        out = np.empty(nonneg.size, dtype=np.int64)
        _clamp_kernel(floats, clamp_low=False)(nonneg, 8, out)
        lows.append(out)
    assert np.array_equal(lows[0], lows[1]) and np.array_equal(lows[0], np.clip(np.trunc(nonneg), 0, 7))


@pytest.mark.parametrize(
    ("name", "features", "wide", "plain"),
    [("znver2", "+avx2,+fma,-avx512f,-avx512dq", False, True), ("znver3", "+avx2,+fma", False, True),
     ("haswell", "+avx2,+fma", False, False), ("znver4", "+avx2,+avx512f,+avx512dq", True, False),
     ("skylake-avx512", "+avx2,+avx512f,+avx512dq", True, False), ("generic", "", False, False)],
)  # fmt: skip
def test_the_paths_are_chosen_from_numbas_target(name, features, wide, plain, monkeypatch) -> None:
    """From numba's target CPU as the kernels compile (``NUMBA_CPU_NAME``/``NUMBA_CPU_FEATURES``; an empty feature
    string is no features, not the host's)."""
    from numba.core import config

    monkeypatch.setattr(config, "CPU_NAME", name)
    monkeypatch.setattr(config, "CPU_FEATURES", features)
    vectors.wide_integers.cache_clear()
    vectors.slow_masked_stores.cache_clear()
    try:
        assert (vectors.wide_integers(), vectors.slow_masked_stores()) == (wide, plain)
    finally:
        vectors.wide_integers.cache_clear()
        vectors.slow_masked_stores.cache_clear()


@pytest.mark.parametrize("name", ["partial turn", "full turn", "slide"])
def test_the_default_path_follows_the_cpu(name: str) -> None:
    """Floats only where the target has no AVX-512DQ (read from numba's features, as the kernels compile) and stores
    masked; plain stores only on AMD's cores before Zen 4, which have no AVX-512 (there: integers, plain)."""
    robot = _ROBOTS[name]()
    sp = sampler_mod.Sampler(robot, None, 0, 0.03).sweep
    source = workspace_source(robot, None, ("uniform",), sp.joint, sp.mode, sp.ncut)
    plain = vectors.slow_masked_stores()
    assert ("np.floor(min(" in source) == default_floats(plain)  # (the rule itself: the next test)
    assert (" * one" in source) == plain
    assert not (vectors.wide_integers() and plain)


@pytest.mark.parametrize(
    ("wide", "plain", "floats"), [(True, False, False), (False, False, True), (False, True, False)]
)
def test_integer_indices_where_the_stores_are_plain(wide: bool, plain: bool, floats: bool, monkeypatch) -> None:
    """The rule of :func:`mjws.workspace.kernel.default_floats` on each combination that occurs: AVX-512DQ, an AVX2 CPU
    with fast masked stores (Intel's), AMD before Zen 4 (measured on a Zen 3: integers with plain stores fastest)."""
    from mjws.workspace import kernel

    monkeypatch.setattr(kernel.vectors, "wide_integers", lambda: wide)
    assert default_floats(plain) is floats


@pytest.mark.parametrize(("name", "frame"), [("wam7", None), ("ur5e", None), ("wam7", 6)])
def test_joints_drawn_after_the_blocks_give_the_bits_of_joints_drawn_in_the_loop(monkeypatch, name, frame) -> None:
    """A joint that moves no followed point (the last joint at the flange; at frame 6 of the WAM joints 5 and 6 too)
    is drawn only for the captures and the farthest sample, after the blocks. The kernel that draws every joint in its
    loop (every joint's sin/cos asked for, as before 0.3.10) gives the same counts, farthest configuration, reaches,
    captures (of the uniform pilot and of a refinement round: their last joints included) and sweep cells."""
    from mjws.workspace import kernel as kernel_mod

    robot = mjws.load_robot(name)
    real = kernel_mod.points_code

    def run(every: bool) -> list[np.ndarray]:
        if every:  # every revolute row's sin/cos: every joint "used", drawn in the loop
            rows = [i for i in robot.free if robot.joints[i].type == "revolute"]
            monkeypatch.setattr(kernel_mod, "points_code", lambda r, t, x, trig_rows=(): real(r, t, x, rows))
        s = sampler_mod.Sampler(robot, frame, 13, 0.03)
        sp = s.sweep
        source = workspace_source(robot, frame, kernel_methods("perturb"), sp.joint, sp.mode, sp.ncut)
        monkeypatch.setattr(kernel_mod, "points_code", real)
        assert ("cap_q[c *" in source) != every  # the after-the-blocks draw is there exactly without ``every``
        kernel = runtime.kernel_module(source).ws
        monkeypatch.setattr(s, "_kernel", lambda *_: kernel)
        s.run(1 << 13)
        s.run(1 << 13, capture=True)
        s.run(1 << 14, "perturb", capture=True, seeds=s.sparse_seeds())
        assert len(s.captures) == 2 and all(len(v) > 0 for v, _ in s.captures)
        return [s.counts(), s.best_q, s.mn, s.mx, s.reach2, *(x for c in s.captures for x in c),
                *(a for t in s.cells for a in t.values())]  # fmt: skip

    loop, after = run(True), run(False)
    assert len(loop) == len(after)
    assert all(a.dtype == b.dtype and np.array_equal(a, b) for a, b in zip(loop, after, strict=True))
