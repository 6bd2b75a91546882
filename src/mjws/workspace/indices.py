"""The fused workspace kernel's scratch layout (:mod:`mjws.workspace.kernel`): its block, its per-lane reductions and
their lines, and how it indexes a sample's voxel and sweep cell and where its arithmetic loop leaves them for the
scatter loop.

Two paths, the same integers: where the CPU the kernels compile for has AVX-512DQ
(:func:`mjws.jit.vectors.wide_integers`), and on AMD's cores before Zen 4, whose lanes are stored plainly
(:func:`mjws.workspace.kernel.default_floats`), 64-bit integers, converted, multiplied and clamped in vectors, in
rows 2 (voxel) and 1 (cell) of the kernel's integer scratch ``si``; elsewhere (Intel's AVX2; also ARM, unmeasured
there) floats, in the two rows of its float scratch ``sc`` after the lanes, the angles after them. AVX2 has no
vector conversion to 64-bit integers, nor their multiplies and extremes: LLVM converted each lane alone, 20 scalar
conversions with their shuffles and three emulated multiplies per 4 samples of the WAM, a sixth of its main loop's
instructions (729 → 606, stack spills 151 → 127; docs/performance.md, Code for CPUs without AVX-512). With AVX-512DQ
the integer code stays: its source is the one of 0.3.4, and its speed was not worse; on a Zen 3 the integer code
with plain stores was faster than the float code (docs/performance.md, On a real AVX2 CPU).
"""

from __future__ import annotations

from mjws.jit.vecmath import index_line as _index

__all__: list[str] = []

_B = 512  # samples per block
# Per-lane reductions of the arithmetic loop (the first rows of the float scratch ``sc``), in this order:
_LANES = ("best", "rs2", "rh2", "rw2", "rwh2", "mnx", "mny", "mnz", "mxx", "mxy", "mxz")
_LANE_INIT = (-1.0, -1.0, -1.0, -1.0, -1.0, "np.inf", "np.inf", "np.inf", "-np.inf", "-np.inf", "-np.inf")
_NLANES = len(_LANES)


# A sample's voxel and sweep cell (their flat indices) from the arithmetic loop to the scatter loop: rows 2 and 1
# of the integer scratch ``si``, or, where the kernel keeps its indices in floats (:func:`_index`), the two rows
# of ``sc`` after the lanes, and the angles after them (:func:`mjws.jit.vecmath.index_line`).
def _ang(floats: bool) -> int:
    """The first row of ``sc`` holding the angles the scatter loop reads."""
    return _NLANES + (2 if floats else 0)


def _slot(what: str, floats: bool) -> str:
    """Where the arithmetic loop leaves the sample's ``"voxel"`` or ``"cell"`` index."""
    if floats:
        return f"sc[{(_NLANES + (what == 'cell')) * _B} + j]"
    return f"si[{(2 if what == 'voxel' else 1) * _B} + j]"


def _read(what: str, floats: bool) -> str:
    """The scatter loop's read of the sample's ``"voxel"`` or ``"cell"`` index."""
    return f"int({_slot(what, floats)})" if floats else _slot(what, floats)


def _count(n: str, floats: bool) -> str:
    """The name of lattice size ``n`` as a flat index's multiplier: its float copy on the float path."""
    return f"{n}_f" if floats else n


def _hoists(floats: bool, plain: bool) -> list[str]:
    """Kernel lines before the blocks defining the names this module's lines use: each size's last index
    (``nx_top`` …, :func:`mjws.jit.vecmath.index_line`) and the multipliers (:func:`_count`) on the float path; with
    ``plain``, ``one`` and ``zero`` (see :func:`_lane_lines`)."""
    out = []
    if floats:
        out += [f"{n}_top = float({n} - 1)" for n in ("nx", "ny", "nz", "n1", "n2")]
        out += [f"{_count(n, True)} = float({n})" for n in ("ny", "nz", "n2")]
    if plain:
        out += ["one = abs(sdir)", "zero = int(one) - 1"]  # 1.0 and 0 that LLVM cannot see
    return out


def _row(r: int) -> str:
    return f"sc[{r * _B} + j]"


def _lane_lines(floats: bool = False, plain: bool = False) -> list[str]:
    """First-loop lines keeping the reductions per lane: no dependence between samples, so it vectorises; and the
    voxel's flat index (:func:`_slot`, :func:`_index`).

    A lane is stored back where it was read, ``a[j] = max(a[j], v)``: LLVM's x86 back end turns such a store of a
    select of its own load into a masked store (only where the value changed). With AVX-512 that is one cheap
    instruction; with AVX2 it is ``vmaskmovpd``, which AMD's Zen 2 and Zen 3 run as 42 µops at one per 12 cycles
    (uops.info): the WAM's main loop had 12 of them per 4 samples, 504 µops against some 600 for the rest. So with
    ``plain`` (:func:`mjws.jit.vectors.slow_masked_stores`) the stored value is the select times ``one``, and the
    index's plus ``zero``: 1.0 and 0, but read at run time (from the sweep joint's direction, ±1), so LLVM cannot
    drop them: plain stores, the same bits (x·1.0 is x, -0.0 and all); measured on a Zen 3, a loop of such stores
    took 0.12 ns per element against 0.50 masked. Not elsewhere: a masked store is cheap there (Intel: 3 µops), and
    on a Zen 4 running AVX2 code the multiplies cost up to 15 % of the WAM's rate."""
    row = {name: _row(r) for r, name in enumerate(_LANES)}
    keep, keep_i = (" * one", " + zero") if plain else ("", "")

    def wrap(x: str, tail: str) -> str:
        return f"({x}){tail}" if tail else x

    best = row["best"]
    out = [
        "dx = rr_p0 - cx",
        "dy = rr_p1 - cy",
        "dz = rr_p2 - cz",
        "r2 = dx * dx + dy * dy + dz * dz",
        f"better = r2 > {best}",  # strict: a lane keeps its first (lowest) index of a tie
        # (``max`` is that select: r2 if r2 > best else best; a ternary left two masked stores, one per branch)
        f"{best} = {wrap(f'max({best}, r2)', keep) if keep else f'r2 if better else {best}'}",
        f"si[j] = {wrap('i if better else si[j]', keep_i)}",
    ]
    for name, value in (("rs2", "rr_s2"), ("rh2", "rr_h2"), ("rw2", "rr_w2"), ("rwh2", "rr_wh2")):
        out.append(f"{row[name]} = {wrap(f'max({row[name]}, {value})', keep)}")
    for r, axis in enumerate("xyz"):
        for op, name in (("min", "mn" + axis), ("max", "mx" + axis)):
            out.append(f"{row[name]} = {wrap(f'{op}({row[name]}, rr_p{r})', keep)}")
    out += [
        _index("ix", "(rr_p0 - ox) * inv_voxel", "nx", floats),
        _index("iy", "(rr_p1 - oy) * inv_voxel", "ny", floats),
        _index("iz", "(rr_p2 - oz) * inv_voxel", "nz", floats),
        f"{_slot('voxel', floats)} = (ix * {_count('ny', floats)} + iy) * {_count('nz', floats)} + iz",
    ]
    return out
