"""The fused workspace kernel: draw → chain → position → voxel, reach statistics and the sweep cells.

One pass per sample, no pose stored. Besides the voxel counts it keeps, per call, the largest
distance of the sampled point from DH frame 0, from the shoulder, from joint 1's axis and of the
wrist centre (:mod:`mjws.kinematics.references`), and marks the cells the continuum volume is estimated
from (:mod:`mjws.workspace.continuum`): the sampled point in coordinates of the sweep joint's axis, with
that joint's own motion taken out.

Layout (per block of :data:`_B` samples): a loop draws the joints; a second, which LLVM vectorises,
does everything else that is arithmetic — the points carried back joint by joint
(:func:`mjws.jit.codegen.points_code`), reaches, the voxel and sweep-cell indices, the angles — and keeps
its reductions (extremes, the farthest sample) per lane, so it has no loop-carried dependence; a
third, scalar loop only scatters into the grid and the sweep cells, so that many samples' cache
misses are in flight at once. A capture takes its joint values from the block's scratch; the farthest
sample's are drawn again after the last block, by the same draw code run for that one sample (so each
method's draw is in the kernel once: a smaller kernel, which compiles faster; the joints the position does
not depend on, and so are not drawn per sample, are drawn from the sample's index at the end).
"""

from __future__ import annotations

import math
import re
from collections.abc import Collection
from typing import TYPE_CHECKING

from mjws.jit import streams, vectors
from mjws.jit.codegen import points_code, snap
from mjws.jit.kernels import header, indent
from mjws.jit.vecmath import pseudo_angle_lines
from mjws.workspace.indices import (
    _B,
    _LANE_INIT,
    _LANES,
    _ang,
    _count,
    _hoists,
    _index,
    _lane_lines,
    _read,
    _row,
    _slot,
)
from mjws.workspace.reaches import _reach_lines, _reach_points

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["METHODS", "WS_STATS", "default_floats", "kernel_methods", "workspace_source"]

#: The draws a ``ws`` kernel can hold; its last argument ``mid`` picks one by its index here.
METHODS = ("uniform", "perturb", "kronecker")


def kernel_methods(method: str) -> tuple[str, ...]:
    """The draws of the ``ws`` kernel that serves ``method``: the uniform and refinement draws share one (a default
    run's pilot and refinement: one compile); the Kronecker sequence, asked for alone, has its own (so the common
    runs' kernel is smaller and compiles faster)."""
    return ("kronecker",) if method == "kronecker" else ("uniform", "perturb")


#: stats: [max r² from DH frame 0, its index, min xyz, max xyz, captures, overflow, max shoulder r²,
#: max horizontal ρ², max wrist-centre r² from the shoulder, max wrist-centre ρ²] (+ dof: the farthest q)
WS_STATS = 14

# The sweep joint's axis coordinates of the point (the parameters hoisted to ``ax0 … ax11``).
_SWEEP_COORDS = [
    "sw_x = rr_p0 - ax0",
    "sw_y = rr_p1 - ax1",
    "sw_z = rr_p2 - ax2",
    "sw_zeta = sw_x * ax3 + sw_y * ax4 + sw_z * ax5",
    "sw_u = sw_x * ax6 + sw_y * ax7 + sw_z * ax8",
    "sw_w = sw_x * ax9 + sw_y * ax10 + sw_z * ax11",
]


def _sweep_first(mode: int, ncut: int, trig: tuple[str, str] = ("", ""), floats: bool = False) -> list[str]:
    """First-loop lines: the sweep cell (:func:`_slot`) and the values its scatter takes (``sc`` rows from
    :func:`_ang`). Mode 1: full turn, the (ρ, ζ) cell; 2: partial turn, per cut k the angle ``φ − s·q``
    measured from ``2πk/ncut``, as a diamond angle in ``[0, 4)`` (strictly increasing with the angle in
    ``[0, 2π)``; :func:`mjws.workspace.continuum.angle_of_pseudo` turns the extremes back): the point turned back by the
    sweep joint (``trig``: the names of its sin and cos, ``s·q`` included) and by the cut; 3: slide, the
    extent ``ζ − s·q`` in the (u, w) cell."""
    if mode == 0:
        return []
    out = [*_SWEEP_COORDS, "q0 = sdir * qsw"]
    cell, ang, n2 = _slot("cell", floats), _ang(floats), _count("n2", floats)
    if mode == 3:
        return [
            *out,
            _index("i1", "(sw_u - o1) * inv_c2", "n1", floats),
            _index("i2", "(sw_w - o2) * inv_c2", "n2", floats),
            f"{cell} = 2 * (i1 * {n2} + i2)",
            f"{_row(ang)} = sw_zeta - q0",
        ]
    out += [
        "sw_rho = math.sqrt(sw_u * sw_u + sw_w * sw_w)",
        _index("i1", "sw_rho * inv_c2", "n1", floats, clamp_low=False),
        _index("i2", "(sw_zeta - o2) * inv_c2", "n2", floats),
    ]
    if mode == 1:
        return [*out, f"{cell} = i1 * {n2} + i2"]
    sq, cq = trig
    out += [f"{cell} = {2 * ncut} * (i1 * {n2} + i2)",
            f"pu = {cq} * sw_u + {sq} * sw_w", f"pw = {cq} * sw_w - {sq} * sw_u"]  # fmt: skip
    for k in range(ncut):
        c, s = snap(math.cos(2.0 * math.pi * k / ncut)), snap(math.sin(2.0 * math.pi * k / ncut))
        out += [f"ku = {c!r} * pu + {s!r} * pw", f"kw = {c!r} * pw - {s!r} * pu"]
        out += pseudo_angle_lines("ku", "kw", _row(ang + k))
    return out


def _sweep_scatter(mode: int, ncut: int, floats: bool = False) -> list[str]:
    """Scatter-loop lines for the sweep cells (``ext`` is ``float32``: the stored extreme is the rounded one)."""
    if mode == 0:
        return []
    if mode == 1:
        return [f"cells[{_read('cell', floats)}] = 1"]
    out = [f"e = {_read('cell', floats)}"]
    for k in range(ncut if mode == 2 else 1):
        out += [
            f"fa = np.float32({_row(_ang(floats) + k)})",
            f"ext[e + {2 * k}] = min(ext[e + {2 * k}], fa)",
            f"ext[e + {2 * k + 1}] = max(ext[e + {2 * k + 1}], fa)",
        ]
    return out


def _draw(robot: Robot, method: str, seed: str | None = None, joints: Collection[int] | None = None,
          bits: bool | None = None) -> list[str]:  # fmt: skip
    """Lines drawing ``x0 … x{dof-1}`` of sample ``i`` (the limits and steps hoisted to ``lo_k``, ``span_k``,
    ``sig_k``); only ``joints`` if given (each joint has its own counters, so the others do not change).
    ``seed``: for ``"perturb"`` in the first loop, the source of joint k of the sample's seed configuration
    (``{k}`` in it), read from the block's scratch; else it is read from ``seeds`` (an integer remainder per
    sample would keep the loop from vectorising). ``bits``: the unit doubles' form
    (:func:`mjws.jit.streams.unit_source`)."""
    dof = robot.dof
    unit = streams.unit_source("z", bits)
    if seed is None:
        seed = f"seeds[(i % nseeds) * {dof} + {{k}}]"
    draw = {"perturb": [streams.counter_source("i", 2 * dof)], "uniform": [streams.counter_source("i", dof)]}.get(
        method, []
    )
    for k in sorted(joints) if joints is not None else range(dof):
        if method == "kronecker":
            draw += [f"z = shifts[{k}] + np.uint64(i) * ALPHA{k}", f"x{k} = lo_{k} + span_{k} * {unit}"]
        elif method == "perturb":  # counters 2·(i·dof + k) + 1 and + 2
            draw += [*streams.mix_step_source(2 * k + 1), f"u1 = {unit}"]
            draw += [*streams.mix_step_source(2 * k + 2), f"u2 = {unit}"]
            draw += [
                f"x{k} = {seed.format(k=k)} + sig_{k} * SQRT6 * (u1 + u2 - 1.0)",
                f"x{k} = min(max(x{k}, lo_{k}), lo_{k} + span_{k})",
            ]
        else:
            draw += [*streams.mix_step_source(k + 1), f"x{k} = lo_{k} + span_{k} * {unit}"]
    return draw


def _switch(cases: list[tuple[int, list[str]]]) -> list[str]:
    """Lines running the lines of the case whose method id equals ``mid`` (the last case otherwise)."""
    heads = [f"{'if' if n == 0 else 'elif'} mid == {mid}:" for n, (mid, _) in enumerate(cases[:-1])] + ["else:"]
    pairs = zip(heads, (c for _, c in cases), strict=True)
    return cases[0][1] if len(cases) == 1 else [x for h, c in pairs for x in (h, *indent(c, 4))]


def _farthest() -> list[str]:
    """Lines reducing the lanes to the farthest sample, ``best`` and ``best_i`` (ties to the lower index; both
    start at -1 before the first block)."""
    return [f"for j in range({_B}):", f"    b = {_row(0)}", "    if b > best or (b == best and 0 <= si[j] < best_i):",
            "        best = b", "        best_i = si[j]"]  # fmt: skip


def _extreme_lines(rows: list[tuple[str, int, str]], n: int) -> list[str]:
    """Lines setting each ``(target, start, op)``'s target to the minimum (``op`` ``"<"``) or maximum (``">"``) of
    ``sc[start:start + n]``, all in one loop: numpy's ``min`` and ``max`` as numba defines them (the first NaN, else
    the first of equal extremes), written out because numba compiles its own again in every new process (0.4 s)."""
    out = [f"e{r} = sc[{start}]" for r, (_, start, _) in enumerate(rows)]
    out.append(f"for j in range(1, {n}):")
    for r, (_, start, op) in enumerate(rows):
        out += [f"    v = sc[{start} + j]", f"    e{r} = v if (v != v or v {op} e{r}) and e{r} == e{r} else e{r}"]
    return out + [f"{target} = e{r}" for r, (target, _, _) in enumerate(rows)]


def _finish(dof: int, unused: list[int], draw: list[str]) -> list[str]:
    """Lines after the blocks: ``stats`` written, and the configurations of the captures and the farthest
    sample completed. Their joints that the arithmetic uses were kept when drawn (a capture's in ``cap_q``, the
    farthest's drawn again through the block's draw); ``draw`` draws the others from the sample's index (kept
    in the capture's first such slot, exact in a float below 2^53). So each method's draw is in the kernel once,
    a smaller kernel, which compiles faster."""
    names = dict(zip(_LANES, range(len(_LANES)), strict=True))
    out = ["stats[0] = best", "stats[1] = best_i", "stats[8] = ncap", "stats[9] = over"]
    extremes = ((2, "mnx", "<"), (3, "mny", "<"), (4, "mnz", "<"), (5, "mxx", ">"), (6, "mxy", ">"),
                (7, "mxz", ">"), (10, "rs2", ">"), (11, "rh2", ">"), (12, "rw2", ">"), (13, "rwh2", ">"))  # fmt: skip
    out += _extreme_lines([(f"stats[{slot}]", names[name] * _B, op) for slot, name, op in extremes], _B)
    if not unused:
        return out
    return [
        *out,
        "for c in range(ncap + 1):",
        f"    i = int(cap_q[c * {dof} + {unused[0]}]) if c < ncap else best_i",
        "    if i >= 0:",
        *indent(draw, 8),
        "        if c < ncap:",
        *[f"            cap_q[c * {dof} + {k}] = x{k}" for k in unused],
        "        else:",
        *[f"            stats[{WS_STATS + k}] = x{k}" for k in unused],
    ]


def default_floats(plain: bool) -> bool:
    """Whether the kernel keeps its indices in floats by default: where the CPU the kernels are
    compiled for has no AVX-512DQ (:func:`mjws.jit.vectors.wide_integers`) and its lanes are stored masked (``plain``
    false: not AMD before Zen 4). Measured on a Zen 3 (``benchmarks/variants.py``; docs/performance.md, On a real
    AVX2 CPU), one sampler, the variants interleaved: with plain stores the integer indices ran a partial turn's
    kernel 1.13–1.7× faster than float ones (WAM, Panda, iiwa 14; refinement rounds too), and a full turn's within
    the noise of them (UR5e, Smokie: 0.87–1.13× in five runs)."""
    return not vectors.wide_integers() and not plain


def workspace_source(robot: Robot, frame: int | None, method: str | tuple[str, ...] = METHODS, sweep: int = -1,
                     mode: int = 0, ncut: int = 1, floats: bool | None = None, plain: bool | None = None,
                     bits: bool | None = None) -> str:  # fmt: skip
    """Source of the fused ``ws`` kernel for one table, frame and sweep plan, holding the draws of ``method``
    (all of :data:`METHODS` by default; a run uses :func:`kernel_methods`' kernels: one, compiled once, serves
    the pilot and the refinement).

    ``ws(key, shifts, seeds, nseeds, sig, start, stop, lo, span, origin, inv_voxel, nx, ny, nz,
    grid, sparse, center, stats, cap_v, cap_q, capmax, mark, call_id, axis, c2, n1, n2, o1, o2,
    sdir, cells, ext, mid)`` draws samples ``start:stop`` of the stream ``METHODS[mid]`` (the streams are
    defined in :mod:`mjws.jit.streams`; a kernel of one method ignores ``mid``):

    * ``"uniform"``: joint k of sample i is ``lo_k + span_k·u``, ``u`` the SplitMix64 output of
      counter ``i·dof + k + 1`` in the stream ``key`` (iid);
    * ``"kronecker"``: ``u = frac(shifts_k + i·alpha_k)``, a randomised R_d low-discrepancy
      sequence, exact in 64-bit fixed point;
    * ``"perturb"``: seed configuration ``i mod nseeds`` of ``seeds`` (``(nseeds·dof,)``) plus a
      triangular step of standard deviation ``sig_k`` (two uniforms of the same counter stream),
      clipped to the limits.

    Any sample depends only on its index, so a split over threads changes nothing. Each
    position (relative to ``origin``, voxel edge ``1/inv_voxel``, clamped to the ``nx × ny × nz``
    grid) increments its voxel of ``grid`` (flat ``uint32``). With ``capmax > 0``, the first sample
    of this call to land in each voxel whose bit ``v`` of ``sparse`` is set (little-endian bytes: the
    voxels hit at most 3 times before this call) is captured, in index order, to ``cap_v`` (voxel) and ``cap_q`` (its
    configuration, ``(capmax·dof,)``); ``mark[v] == call_id`` records the voxels already captured in
    this call, so captures never outnumber voxels. Sweep cells (``mode`` 1–3 of the plan, built in;
    the sweep joint the free joint ``sweep``; ``axis`` = point, direction, two unit normals, 12 numbers;
    cells of ``c2`` on an ``n1 × n2`` lattice from ``(o1, o2)``; see :mod:`mjws.workspace.continuum`): 1 marks
    ``cells[(ρ, ζ)]``, 2 keeps the extremes of ``φ - sdir·q`` measured from each of ``ncut`` equally
    spaced cuts in ``ext[(ρ, ζ)]`` (``2·ncut`` ``float32``), 3 keeps the extremes of ``ζ - sdir·q`` in
    ``ext[(u, v)]``. ``stats`` receives
    :data:`WS_STATS` numbers followed by the configuration of the sample farthest from ``center``.

    ``floats``: whether the arithmetic loop keeps the voxel and cell indices in floats (:func:`_index`; the same
    integers); by default as :func:`default_floats` says. ``plain``: whether it stores its lanes so that LLVM makes
    no masked stores of them (:func:`_lane_lines`); by default where :func:`mjws.jit.vectors.slow_masked_stores`.
    ``bits``: whether the draw makes its unit doubles of their bits (:func:`mjws.jit.streams.unit_source`); by default
    where :func:`mjws.jit.vectors.lane_conversions`. Each way the same numbers. A joint that moves no point the
    kernel follows (the last of most arms) is drawn only for the captures and the farthest sample, after the blocks.
    """
    if sweep < 0:
        mode = 0
    if plain is None:
        plain = vectors.slow_masked_stores()
    if floats is None:
        floats = default_floats(plain)
    dof = robot.dof
    B = _B
    methods = (method,) if isinstance(method, str) else tuple(method)
    # Points only, each carried back joint by joint (no frame's rotation is ever formed); a joint that moves none
    # of them (most arms' last) has no sin/cos, and so is not drawn in the loop below (the sweep joint's are kept).
    row, inputs = (robot.free[sweep] if sweep >= 0 else -1), [f"x{k}" for k in range(dof)]
    chain, points = points_code(robot, _reach_points(robot, frame), inputs, trig_rows=(row,) if mode == 2 else ())
    nrows = _ang(floats) + (ncut if mode == 2 else 1)
    # "perturb": the block's seed configurations, gathered by a scalar loop into rows from ``nrows``.
    gather = [
        "sr = i0 % nseeds",
        "for j in range(m):",
        *[f"    sc[{(nrows + k) * B} + j] = seeds[sr * {dof} + {k}]" for k in range(dof)],
        "    sr = 0 if sr + 1 == nseeds else sr + 1",
    ]  # fmt: skip
    body = [*chain, *_reach_lines(robot, frame, points), f"qsw = x{sweep}" if sweep >= 0 else "qsw = 0.0"]
    body += _lane_lines(floats, plain) + _sweep_first(mode, ncut, (f"s{row}", f"c{row}"), floats)
    # The draw in a loop of its own (measured faster than fused: fewer live values), of the joints the
    # arithmetic uses (no flange position depends on the last joint).
    used = [k for k in range(dof) if re.search(rf"\bx{k}\b", "\n".join(body))]
    unused = [k for k in range(dof) if k not in used]
    xrow = nrows + dof

    def drawloop(how: str) -> list[str]:
        return [*(gather if how == "perturb" else []), "for j in range(m):", "    i = i0 + j",
                *indent(_draw(robot, how, f"sc[{nrows * B} + {{k}} * {B} + j]", used, bits), 4),
                *[f"    sc[{(xrow + k) * B} + j] = x{k}" for k in used]]  # fmt: skip

    body = [f"x{k} = sc[{(xrow + k) * B} + j]" for k in used] + body
    hoist = [f"{p}_{k} = {p}[{k}]" for p in ("lo", "span", "sig") for k in range(dof)]
    hoist += [f"ax{k} = axis[{k}]" for k in range(12)]
    hoist += ["cx, cy, cz = center[0], center[1], center[2]", "ox, oy, oz = origin[0], origin[1], origin[2]"]
    hoist += _hoists(floats, plain)
    lines = [
        *header(),
        *streams.kernel_constants(bits),
        "SQRT6 = 6.0 ** 0.5",
        *[f"ALPHA{k} = np.uint64({a})" for k, a in enumerate(streams.kronecker_alphas(dof))],
        "",
        # error_model="numpy": no zero check per division (the diamond angle divides), so the arithmetic loop
        # stays vectorised; every divisor is nonzero or guarded by a select.
        "@numba.njit(nogil=True, cache=True, fastmath={'contract'}, boundscheck=False, error_model='numpy')",
        "def ws(key, shifts, seeds, nseeds, sig, start, stop, lo, span, origin, inv_voxel, nx, ny, nz,",
        "       grid, sparse, center, stats, cap_v, cap_q, capmax, mark, call_id, axis, c2, n1, n2, o1, o2,",
        "       sdir, cells, ext, mid):",
        # One float and one integer scratch (a single base pointer each keeps the vectoriser's alias
        # checks to one range test): the lanes and angles; the lanes' farthest index, cell, voxel.
        f"    sc = np.empty({(nrows + 2 * dof) * B})",
        f"    si = np.full({B if floats else 3 * B}, -1, dtype=np.int64)",  # (floats: the farthest index only)
        *[f"    sc[{r * B}:{(r + 1) * B}] = {v}" for r, v in enumerate(_LANE_INIT)],
        *indent(hoist, 4),
        "    ncap = 0",
        "    over = 0",
        "    inv_c2 = 1.0 / c2",
        f"    nblk = (stop - start + {B - 1}) // {B}",
        "    best = -1.0",
        "    best_i = -1",
        "    for blk in range(nblk + 1):",
        "        if blk < nblk:",
        f"            i0 = start + blk * {B}",
        f"            m = min({B}, stop - i0)",
        "        else:",  # after the last block: the farthest sample drawn again, by the same draw
        *indent(_farthest(), 12),
        "            if best_i < 0:",
        "                break",
        "            i0 = best_i",
        "            m = 1",
        *indent(_switch([(METHODS.index(m), drawloop(m)) for m in methods]), 8),
        "        if blk == nblk:",
        *[f"            stats[{WS_STATS + k}] = sc[{(xrow + k) * B}]" for k in used],
        "            break",
        "        for j in range(m):",
        "            i = i0 + j",
        *indent(body, 12),
        "        for j in range(m):",
        f"            grid[{_read('voxel', floats)}] += np.uint32(1)",
        *indent(_sweep_scatter(mode, ncut, floats), 12),
        "        if capmax > 0:",
        "            for j in range(m):",
        f"                v = {_read('voxel', floats)}",
        "                if (sparse[v >> 3] >> (v & 7)) & 1 and mark[v] != call_id:",
        "                    mark[v] = call_id",
        "                    if ncap < capmax:",
        "                        cap_v[ncap] = v",
        *[f"                        cap_q[ncap * {dof} + {k}] = sc[{(xrow + k) * B} + j]" for k in used],
        *[f"                        cap_q[ncap * {dof} + {k}] = i0 + j" for k in unused[:1]],
        "                        ncap += 1",
        "                    else:",
        "                        over = 1",
        *indent(
            _finish(dof, unused, _switch([(METHODS.index(m), _draw(robot, m, None, unused, bits)) for m in methods])), 4
        ),
    ]
    return "\n".join(lines) + "\n"
