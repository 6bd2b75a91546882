"""The fused workspace kernel: draw → chain → position → voxel, reach statistics and the sweep cells.

One pass per sample, no pose stored. Besides the voxel counts it keeps, per call, the largest
distance of the sampled point from DH frame 0, from the shoulder, from joint 1's axis and of the
wrist centre (:mod:`mjws.references`), and marks the cells the continuum volume is estimated
from (:mod:`mjws.continuum`): the sampled point in coordinates of the sweep joint's axis, with
that joint's own motion taken out.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mjws import streams
from mjws.codegen import Lin, chain_code
from mjws.kernels import header, indent
from mjws.references import references
from mjws.vecmath import ATAN_CONSTANTS, atan2_lines

if TYPE_CHECKING:
    from mjws.robot import Robot

__all__ = ["WS_STATS", "workspace_source"]

_B = 512
#: stats: [max r² from DH frame 0, its index, min xyz, max xyz, captures, overflow, max shoulder r²,
#: max horizontal ρ², max wrist-centre r² from the shoulder, max wrist-centre ρ²] (+ dof: the farthest q)
WS_STATS = 14


# The sweep cells (mode 1: full turn; 2: partial turn, angle bins; 3: slide, extent along the axis).
_SWEEP_COORDS = [  # first loop (vectorised): the point in the sweep joint's axis coordinates
    "sw_x = rr_p0 - axis[0]",
    "sw_y = rr_p1 - axis[1]",
    "sw_z = rr_p2 - axis[2]",
    "sw_zeta = sw_x * axis[3] + sw_y * axis[4] + sw_z * axis[5]",
    "sw_u = sw_x * axis[6] + sw_y * axis[7] + sw_z * axis[8]",
    "sw_w = sw_x * axis[9] + sw_y * axis[10] + sw_z * axis[11]",
    "sw_rho = math.sqrt(sw_u * sw_u + sw_w * sw_w)",
    *atan2_lines("sw_w", "sw_u", "sw_phi"),
]
_SW = ("sw_zeta", "sw_u", "sw_w", "sw_rho", "sw_phi")  # rows 5–9 of the per-sample scratch ``rs``

# The sweep cells (mode 1: full turn; 2: partial turn, angle bins; 3: slide, extent along the axis).
_SWEEP = [
    *[f"{name} = rs[{(5 + r) * _B} + j]" for r, name in enumerate(_SW)],
    f"q0 = sdir * rs[{4 * _B} + j]",
    "if mode == 3:",
    "    i1 = min(max(int((sw_u - o1) * inv_c2), 0), n1 - 1)",
    "    i2 = min(max(int((sw_w - o2) * inv_c2), 0), n2 - 1)",
    "    cell = i1 * n2 + i2",
    "    ext[2 * cell] = min(ext[2 * cell], sw_zeta - q0)",
    "    ext[2 * cell + 1] = max(ext[2 * cell + 1], sw_zeta - q0)",
    "else:",
    "    i1 = min(int(sw_rho * inv_c2), n1 - 1)",
    "    i2 = min(max(int((sw_zeta - o2) * inv_c2), 0), n2 - 1)",
    "    cell = i1 * n2 + i2",
    "    if mode == 1:",
    "        cells[cell] = 1",
    "    else:",
    "        phi = sw_phi - q0",
    "        e = 2 * ncut * cell",  # per cut k: min and max of the angle measured from 2πk/ncut (float32)
    "        for k in range(ncut):",
    "            a = phi - k * (TWO_PI / ncut)",
    "            a -= TWO_PI * math.floor(a / TWO_PI)",
    "            ext[e + 2 * k] = min(ext[e + 2 * k], a)",
    "            ext[e + 2 * k + 1] = max(ext[e + 2 * k + 1], a)",
]


def _point(M: list[list[Lin]], local: list[float]) -> list[str]:
    """Source of the three coordinates of ``M · local`` (``M`` a frame's 3×4 linear forms)."""
    out = []
    for r in range(3):
        acc = M[r][3]
        for c in range(3):
            acc = acc.plus(M[r][c].scaled(local[c]))
        out.append(acc.expr())
    return out


def _draw(robot: Robot, method: str) -> list[str]:
    dof = robot.dof
    unit = streams.unit_source("z")
    draw = ["sd = (i % nseeds) * " + str(dof)] if method == "perturb" else []
    for k in range(dof):
        if method == "kronecker":
            draw += [f"z = shifts[{k}] + np.uint64(i) * ALPHA{k}", f"x{k} = lo[{k}] + span[{k}] * {unit}"]
        elif method == "perturb":
            draw += [*streams.mix_source(f"2 * (i * {dof} + {k}) + 1"), f"u1 = {unit}"]
            draw += [*streams.mix_source(f"2 * (i * {dof} + {k}) + 2"), f"u2 = {unit}"]
            draw += [
                f"x{k} = seeds[sd + {k}] + sig[{k}] * SQRT6 * (u1 + u2 - 1.0)",
                f"x{k} = min(max(x{k}, lo[{k}]), lo[{k}] + span[{k}])",
            ]
        else:
            draw += [*streams.mix_source(f"i * {dof} + {k + 1}"), f"x{k} = lo[{k}] + span[{k}] * {unit}"]
    return draw


def _reach_lines(robot: Robot, frame: int | None, code_frames: list, px: list[str]) -> list[str]:
    """Per-sample squared distances ``rr_s2`` (shoulder), ``rr_h2`` (axis 1), ``rr_w2``, ``rr_wh2`` (wrist
    centre), and ``rr_z``, the height along axis 1. The ``rr_`` prefix keeps clear of the chain's names."""
    ref = references(robot)
    last = robot.n_joints if frame is None else frame
    c1, a1 = ref.axis_point, ref.axis_dir
    lines = [f"rr_p{r} = {px[r]}" for r in range(3)]

    def horizontal(p: str, out: str, along: str) -> list[str]:
        d = [f"({p}{r} - {c1[r]!r})" for r in range(3)]
        return [
            f"{along} = " + " + ".join(f"{d[r]} * {a1[r]!r}" for r in range(3)),
            f"{out} = " + " + ".join(f"{d[r]} * {d[r]}" for r in range(3)) + f" - {along} * {along}",
        ]

    lines += horizontal("rr_p", "rr_h2", "rr_z")
    if ref.shoulder_frame <= last:
        sx = _point(code_frames[ref.shoulder_frame], list(ref.shoulder_local))
        lines += [f"rr_sh{r} = {sx[r]}" for r in range(3)]
        lines.append("rr_s2 = " + " + ".join(f"(rr_p{r} - rr_sh{r}) * (rr_p{r} - rr_sh{r})" for r in range(3)))
    else:
        lines += ["rr_s2 = -1.0", "rr_sh0 = rr_sh1 = rr_sh2 = 0.0"]
    if ref.wrist_frame is not None and ref.wrist_local is not None and ref.wrist_frame <= last:
        wx = _point(code_frames[ref.wrist_frame], list(ref.wrist_local))
        lines += [f"rr_wc{r} = {wx[r]}" for r in range(3)]
        lines.append("rr_w2 = " + " + ".join(f"(rr_wc{r} - rr_sh{r}) * (rr_wc{r} - rr_sh{r})" for r in range(3)))
        lines += horizontal("rr_wc", "rr_wh2", "rr_wz")
    else:
        lines += ["rr_w2 = -1.0", "rr_wh2 = -1.0"]
    return lines


def workspace_source(robot: Robot, frame: int | None, method: str = "uniform", sweep: int = -1) -> str:
    """Source of the fused ``ws`` kernel for one table, frame and stream.

    ``ws(key, shifts, seeds, nseeds, sig, start, stop, lo, span, origin, inv_voxel, nx, ny, nz,
    grid, prev, center, stats, cap_v, cap_q, capmax, mark, call_id, mode, axis, c2, n1, n2, o1, o2,
    sdir, ncut, cells, ext)`` draws samples ``start:stop`` (the streams are defined in
    :mod:`mjws.streams`):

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
    of this call to land in each voxel with ``prev[v] <= 3`` (the sparsely hit ones, counted
    before this call) is captured, in index order, to ``cap_v`` (voxel) and ``cap_q`` (its
    configuration, ``(capmax·dof,)``); ``mark[v] == call_id`` records the voxels already captured in
    this call, so captures never outnumber voxels. Sweep cells (``mode`` 1–3, the sweep joint the
    free joint ``sweep``; ``axis`` = point, direction, two unit normals, 12 numbers; cells of
    ``c2`` on an ``n1 × n2`` lattice from ``(o1, o2)``; see :mod:`mjws.continuum`): 1 marks
    ``cells[(ρ, ζ)]``, 2 keeps the extremes of ``φ - sdir·q`` measured from each of ``ncut`` equally
    spaced cuts in ``ext[(ρ, ζ)]`` (``2·ncut`` ``float32``), 3 keeps the extremes of ``ζ - sdir·q`` in
    ``ext[(u, v)]``. ``stats`` receives
    :data:`WS_STATS` numbers followed by the configuration of the sample farthest from ``center``.
    """
    dof = robot.dof
    B = _B
    code = chain_code(robot, frame, [f"x{k}" for k in range(dof)])
    pos = [code.entries[r][3].expr() for r in range(3)]
    body = _draw(robot, method) + [f"qs[{k * B} + j] = x{k}" for k in range(dof)] + code.lines
    body += _reach_lines(robot, frame, code.frames, pos)
    body.append(f"qsw = x{sweep}" if sweep >= 0 else "qsw = 0.0")
    for r in range(3):
        body.append(f"ps[{r * B} + j] = rr_p{r}")
    for r, name in enumerate(("rr_s2", "rr_h2", "rr_w2", "rr_wh2", "qsw")):
        body.append(f"rs[{r * B} + j] = {name}")
    if sweep >= 0:
        body += _SWEEP_COORDS
        body += [f"rs[{(5 + r) * B} + j] = {name}" for r, name in enumerate(_SW)]
    lines = [
        *header(),
        *streams.KERNEL_CONSTANTS,
        *[f"{k} = {v!r}" for k, v in ATAN_CONSTANTS.items()],
        "SQRT6 = 6.0 ** 0.5",
        *[f"ALPHA{k} = np.uint64({a})" for k, a in enumerate(streams.kronecker_alphas(dof))],
        "",
        # error_model="numpy": no zero check per division (the branch-free atan2 divides), so the first loop
        # stays vectorised; every divisor is nonzero or guarded by a select.
        "@numba.njit(nogil=True, cache=True, fastmath={'contract'}, boundscheck=False, error_model='numpy')",
        "def ws(key, shifts, seeds, nseeds, sig, start, stop, lo, span, origin, inv_voxel, nx, ny, nz,",
        "       grid, prev, center, stats, cap_v, cap_q, capmax, mark, call_id, mode, axis, c2, n1, n2, o1, o2,",
        "       sdir, ncut, cells, ext):",
        f"    ps = np.empty({3 * B})",
        f"    rs = np.empty({10 * B})",
        f"    qs = np.empty({dof * B})",
        "    best = -1.0",
        "    best_i = -1",
        "    ncap = 0",
        "    over = 0",
        "    bs2 = bh2 = bw2 = bwh2 = -1.0",
        "    mnx = mny = mnz = np.inf",
        "    mxx = mxy = mxz = -np.inf",
        "    inv_c2 = 1.0 / c2",
        "    TWO_PI = 2.0 * math.pi",
        f"    for i0 in range(start, stop, {B}):",
        f"        m = min({B}, stop - i0)",
        "        for j in range(m):",
        "            i = i0 + j",
        *indent(body, 12),
        "        for j in range(m):",
        "            x = ps[j]",
        f"            y = ps[{B} + j]",
        f"            zz = ps[{2 * B} + j]",
        "            dx = x - center[0]",
        "            dy = y - center[1]",
        "            dz = zz - center[2]",
        "            r2 = dx * dx + dy * dy + dz * dz",
        "            if r2 > best:",
        "                best = r2",
        "                best_i = i0 + j",
        f"                for k in range({dof}):",
        f"                    stats[{WS_STATS} + k] = qs[k * {B} + j]",
        "            bs2 = max(bs2, rs[j])",
        f"            h2 = rs[{B} + j]",
        "            bh2 = max(bh2, h2)",
        f"            bw2 = max(bw2, rs[{2 * B} + j])",
        f"            bwh2 = max(bwh2, rs[{3 * B} + j])",
        "            mnx = min(mnx, x)",
        "            mny = min(mny, y)",
        "            mnz = min(mnz, zz)",
        "            mxx = max(mxx, x)",
        "            mxy = max(mxy, y)",
        "            mxz = max(mxz, zz)",
        "            ix = min(max(int((x - origin[0]) * inv_voxel), 0), nx - 1)",
        "            iy = min(max(int((y - origin[1]) * inv_voxel), 0), ny - 1)",
        "            iz = min(max(int((zz - origin[2]) * inv_voxel), 0), nz - 1)",
        "            v = (ix * ny + iy) * nz + iz",
        "            grid[v] += np.uint32(1)",
        "            if mode > 0:",
        *indent(_SWEEP, 16),
        "            if capmax > 0 and prev[v] <= 3 and mark[v] != call_id:",
        "                mark[v] = call_id",
        "                if ncap < capmax:",
        "                    cap_v[ncap] = v",
        f"                    for k in range({dof}):",
        f"                        cap_q[ncap * {dof} + k] = qs[k * {B} + j]",
        "                    ncap += 1",
        "                else:",
        "                    over = 1",
        "    stats[0] = best",
        "    stats[1] = best_i",
        "    stats[2] = mnx",
        "    stats[3] = mny",
        "    stats[4] = mnz",
        "    stats[5] = mxx",
        "    stats[6] = mxy",
        "    stats[7] = mxz",
        "    stats[8] = ncap",
        "    stats[9] = over",
        "    stats[10] = bs2",
        "    stats[11] = bh2",
        "    stats[12] = bw2",
        "    stats[13] = bwh2",
    ]
    return "\n".join(lines) + "\n"
