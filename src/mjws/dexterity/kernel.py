"""The fused dexterity-map kernel: draw → chain → tool pose → (cell, direction, roll) bit.

The orientation cells are :mod:`mjws.dexterity.bins`'s, computed here in generated code; where
joint 1 turns about a fixed axis the pose is first turned back by its azimuth about that axis and the
cell is its (ρ, ζ) ring (``layout="rings"``, a full turn), or that ring's sector of the azimuth the point
has with joint 1 at zero (``"sectors"``, a partial turn).
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from mjws.jit import streams
from mjws.jit.codegen import ChainCode, chain_code
from mjws.jit.kernels import header, indent, jacobian_lines
from mjws.jit.vecmath import ATAN_CONSTANTS, EIG_RATIOS, atan2_lines

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["dexterity_source"]


# Canonical coordinates about joint 1's axis (point, direction a, normals e1, e2 in ``axis``): the cell
# (ρ, ζ) on the ``ny × nz`` lattice (ζ from ``origin[2]``), and the tool's z and x axes turned by -φ
# about a, written in (e1, e2, a) components.
_B = 512
_SCALAR = re.compile(r"\b(lo|span|origin|axis)\[(\d+)\]")

_CANONICAL = [
    "ex = dd_p0 - axis[0]",
    "ey = dd_p1 - axis[1]",
    "ez = dd_p2 - axis[2]",
    "zeta = ex * axis[3] + ey * axis[4] + ez * axis[5]",
    "u = ex * axis[6] + ey * axis[7] + ez * axis[8]",
    "w = ex * axis[9] + ey * axis[10] + ez * axis[11]",
    "rho = math.sqrt(u * u + w * w)",
    "cp = u / rho if rho > 1e-12 else 1.0",
    "sp = w / rho if rho > 1e-12 else 0.0",
    "ir = min(int(rho * inv_voxel), ny - 1)",
    "iz = min(max(int((zeta - origin[2]) * inv_voxel), 0), nz - 1)",
    "v = ir * nz + iz",
    "t0 = dd_z0 * axis[6] + dd_z1 * axis[7] + dd_z2 * axis[8]",
    "t1 = dd_z0 * axis[9] + dd_z1 * axis[10] + dd_z2 * axis[11]",
    "t2 = dd_z0 * axis[3] + dd_z1 * axis[4] + dd_z2 * axis[5]",
    "dd_z0 = cp * t0 + sp * t1",
    "dd_z1 = -sp * t0 + cp * t1",
    "dd_z2 = t2",
    "t0 = dd_x0 * axis[6] + dd_x1 * axis[7] + dd_x2 * axis[8]",
    "t1 = dd_x0 * axis[9] + dd_x1 * axis[10] + dd_x2 * axis[11]",
    "t2 = dd_x0 * axis[3] + dd_x1 * axis[4] + dd_x2 * axis[5]",
    "dd_x0 = cp * t0 + sp * t1",
    "dd_x1 = -sp * t0 + cp * t1",
    "dd_x2 = t2",
]


_VOXEL = [
    "ix = min(max(int((dd_p0 - origin[0]) * inv_voxel), 0), nx - 1)",
    "iy = min(max(int((dd_p1 - origin[1]) * inv_voxel), 0), ny - 1)",
    "iz = min(max(int((dd_p2 - origin[2]) * inv_voxel), 0), nz - 1)",
    "v = (ix * ny + iy) * nz + iz",
]

# The tool z axis's polar angle and azimuth, and the roll of its x axis about it (see
# :mod:`mjws.dexterity.bins`), with the vectorisable atan2: straight-line code for the first loop.
_ANGLES = [
    *atan2_lines("math.sqrt(max((1.0 - dd_z2) * (1.0 + dd_z2), 0.0))", "dd_z2", "th"),
    *atan2_lines("dd_z1", "dd_z0", "ph"),
    "ph -= TWO_PI * np.floor(ph / TWO_PI)",
    "rn = math.sqrt(dd_z0 * dd_z0 + dd_z1 * dd_z1)",
    "rx = -dd_z1 / rn if rn > 1e-9 else 1.0",
    "ry = dd_z0 / rn if rn > 1e-9 else 0.0",
    # roll = atan2((ref × x)·z, ref·x), ref = (rx, ry, 0)
    "cx = ry * dd_x2",
    "cy = -rx * dd_x2",
    "cz = rx * dd_x1 - ry * dd_x0",
    *atan2_lines("cx * dd_z0 + cy * dd_z1 + cz * dd_z2", "rx * dd_x0 + ry * dd_x1", "ro"),
    "ro -= TWO_PI * np.floor(ro / TWO_PI)",
]

# The (direction cell, roll bin) from those angles, and its bit: the band and roll bin in the first loop,
# the rest (a band's table entries, the scatter) in the second.
_BANDS = [
    "bf = float(min(int(th * (M / math.pi)), M - 1))",
    "rf = float(min(int(ro * R / TWO_PI), R - 1))",
]
_BINNING = [
    "n = counts[b]",
    "s = min(int(ph * n / TWO_PI), n - 1)",
    "c = (offsets[b] + s) * R + r",
    # the word and bit, for the third loop (in the slots of the band and roll bin, read above)
    "ps[j] = float(v * nw + (c >> 6))",
    f"ps[{2 * _B} + j] = float(c & 63)",
]
# The third loop: only the bits' scatter, the one access per sample to a map that outgrows the caches;
# alone in a short loop, many samples' misses are in flight at once.
_SCATTER = [f"bits[int(ps[j])] |= np.uint64(1) << np.uint64(int(ps[{2 * _B} + j]))"]


def _gram_size(code: ChainCode) -> int:
    """The Gram matrix's order: 6 from six joints moving the frame on, their number below."""
    return min(6, len(code.axes))


def _gram(robot: Robot, code: ChainCode, jac: list[str]) -> tuple[int, list[list[str]]]:
    """The Gram matrix of the scaled Jacobian (entries ``jac``, ``(6, dof)`` row-major) as expressions,
    over the columns of the joints that move the mapped frame (``m`` of them): ``J̃ J̃ᵀ`` (6 × 6) from six
    on, ``J̃ᵀ J̃`` (m × m) below, so it is never rank-deficient by shape."""
    dof = robot.dof
    col = {row: k for k, row in enumerate(robot.free)}
    cols = [col[row] for row, _, _ in code.axes]
    n = _gram_size(code)

    def entry(a: int, b: int) -> str:
        if len(cols) >= 6:
            return " + ".join(f"{jac[a * dof + k]} * {jac[b * dof + k]}" for k in cols)
        return " + ".join(f"{jac[r * dof + cols[a]]} * {jac[r * dof + cols[b]]}" for r in range(6))

    return n, [[entry(a, b) for b in range(a + 1)] for a in range(n)]


def _manipulability(robot: Robot, code: ChainCode) -> list[str]:
    """Straight-line source setting ``mw``, Yoshikawa's ``sqrt(det(J̃ J̃ᵀ))`` (``det(J̃ᵀ J̃)`` below 6 joints
    moving the frame)
    of the scaled Jacobian ``J̃ = [J_v / L; J_ω]``, ``L = inv_len⁻¹`` the characteristic length
    (dimensionless): an unrolled Cholesky factorisation, no branches and no arrays, so the block loop
    vectorises. A pivot below 1e-30 (the Gram matrix's entries are O(1)) counts as zero in the
    determinant and is floored in the factor, which keeps every later entry finite."""
    jac = [f"jj_{i}" for i in range(6 * robot.dof)]
    out = jacobian_lines(robot, code, [f"dd_p{r}" for r in range(3)], lambda i: jac[i], "inv_len")
    n, g = _gram(robot, code, jac)
    out.append("det = 1.0")
    for a in range(n):
        for b in range(a + 1):
            acc = g[a][b] + "".join(f" - ch_{a}_{k} * ch_{b}_{k}" for k in range(b))
            if a == b:
                out += [f"acc = {acc}", "det *= max(acc, 0.0)", f"ich_{a} = 1.0 / math.sqrt(max(acc, 1e-30))"]
            else:  # one division per pivot, not per entry
                out.append(f"ch_{a}_{b} = ({acc}) * ich_{b}")
    out.append("mw = math.sqrt(det)")
    return out


_KB = 64  # matrices per batch of the condition number's eigen-solve


def _inverse_condition(robot: Robot, code: ChainCode) -> list[str]:
    """Source putting the Gram matrix of ``J̃`` into lane ``nkb`` of the batch ``kb`` (its cell into
    ``kv``), and solving the batch (:func:`_flush_lines`) when it is full."""
    jac = [f"jj_{i}" for i in range(6 * robot.dof)]
    out = jacobian_lines(robot, code, [f"dd_p{r}" for r in range(3)], lambda i: jac[i], "inv_len")
    n, g = _gram(robot, code, jac)
    for a in range(n):
        for b in range(a + 1):
            out.append(f"kb[{(a * n + b) * _KB} + nkb] = kb[{(b * n + a) * _KB} + nkb] = {g[a][b]}")
    out += ["kv[nkb] = v", "nkb += 1", f"if nkb == {_KB}:", *indent(_flush_lines(n), 4)]
    return out


def _flush_lines(n: int) -> list[str]:
    """The batch's inverse condition numbers (vectorised Jacobi, :data:`mjws.jit.vecmath.EIG_RATIOS`) added to
    their cells' maximum, fixed-point sum and count (order-free, so the batching changes nothing)."""
    return [
        f"_eig_ratios(kb, nkb, {n}, {_KB}, kr, kcs, kss, kts, klive)",
        "for kl in range(nkb):",
        "    kvl = kv[kl]",
        "    kmax[kvl] = max(kmax[kvl], kr[kl])",
        "    ksum[kvl] += np.int64(kr[kl] * 4294967296.0)",
        "    kcnt[kvl] += np.uint32(1)",
        "nkb = 0",
    ]


def dexterity_source(robot: Robot, frame: int | None, layout: str = "voxels") -> str:
    """Source of ``dx(key, start, stop, lo, span, origin, inv_voxel, nx, ny, nz, nw, M, counts, offsets,
    R, bits, hits, axis, inv_len, wmax, wsum, kevery, kmax, ksum, kcnt)``: samples ``start:stop`` of the
    uniform stream, each setting the bit of its (cell, direction cell, roll bin) in ``bits`` (``nw``
    ``uint64`` words per cell), counting it in ``hits`` and keeping its manipulability's maximum (``wmax``)
    and fixed-point sum (``wsum``); every sample whose index is a multiple of ``kevery`` also adds its
    inverse condition number to ``kmax``, ``ksum`` (fixed point) and ``kcnt``.

    Four loops per block of ``_B`` samples, as in the workspace kernel: the draw; the arithmetic (chain,
    pose, Jacobian, Gram matrix, unrolled Cholesky, cell, angles, band and roll bin), straight-line code over
    structure-of-arrays scratch that LLVM vectorises; the binning and the cell statistics, one sample at a
    time, gathering every ``kevery``-th sample's Gram matrix into a batch whose condition numbers are solved
    together (:data:`mjws.jit.vecmath.EIG_RATIOS`, also after the last block); and the bits' scatter alone."""
    dof = robot.dof
    B = _B
    code = chain_code(robot, frame, [f"x{k}" for k in range(dof)])
    e = code.entries
    pose = [e[r][3].expr() for r in range(3)] + [e[r][2].expr() for r in range(3)] + [e[r][0].expr() for r in range(3)]
    unit = streams.unit_source("z")
    # The draw runs in a loop of its own (measured faster than fused with the chain: fewer live values),
    # writing the joint values the first loop reads back.
    drawn = [streams.counter_source("i", dof)]
    for k in range(dof):
        drawn += [*streams.mix_step_source(k + 1), f"x{k} = lo[{k}] + span[{k}] * {unit}"]
        drawn.append(f"qs[{(5 + k) * B} + j] = x{k}")
    first = [f"x{k} = qs[{(5 + k) * B} + j]" for k in range(dof)]
    first += code.lines
    first += [f"dd_p{r} = {pose[r]}" for r in range(3)]
    first += [f"dd_z{r} = {pose[3 + r]}" for r in range(3)]
    first += [f"dd_x{r} = {pose[6 + r]}" for r in range(3)]
    first += _manipulability(robot, code)
    # ``layout`` "rings" (joint 1 turns fully): the cell (ρ, ζ), the orientation turned back by the
    # azimuth; "sectors" (a partial turn): also the bin of the azimuth the point has with joint 1 at 0,
    # ψ = φ − s·q₁, of ``nx`` bins round the circle. Chosen here, not by a branch in the loop, so each
    # variant's first loop is straight-line.
    if layout == "voxels":
        first += _VOXEL
    else:
        first += _CANONICAL
    if layout == "sectors":
        s1 = float(robot.joints[robot.free[0]].direction)
        first += [
            *atan2_lines("w", "u", "az"),
            f"az -= {s1!r} * x0",
            "az -= TWO_PI * np.floor(az / TWO_PI)",
            "v += min(int(az * (nx / TWO_PI)), nx - 1) * (ny * nz)",
        ]
    first += [
        *_ANGLES,
        *_BANDS,
        "vs[j] = v",
        "ps[j] = bf",
        f"ps[{B} + j] = ph",
        f"ps[{2 * B} + j] = rf",
        f"ps[{3 * B} + j] = mw",
    ]
    second = [
        "v = vs[j]",
        "b = int(ps[j])",
        f"ph = ps[{B} + j]",
        f"r = int(ps[{2 * B} + j])",
        f"mw = ps[{3 * B} + j]",
        *_BINNING,
        "hits[v] += np.uint32(1)",
        "wmax[v] = max(wmax[v], mw)",
        "wsum[v] += np.int64(mw * 4294967296.0)",  # fixed point (2^-32): integer sums do not depend on the split
        "if i0 + j == nk:",  # every kevery-th index (one remainder per block, not per sample)
        "    nk += kevery",
        *indent([f"x{k} = qs[{(5 + k) * B} + j]" for k in range(dof)], 4),
        *indent(code.lines, 4),
        *indent([f"dd_p{r} = {pose[r]}" for r in range(3)], 4),
        *indent(_inverse_condition(robot, code), 4),
    ]
    # The first loop writes one scratch array and reads only scalars (the arrays' entries loaded once,
    # below), so LLVM needs no alias checks to vectorise it; ``v`` rides in it as a float (exact).
    first = [_SCALAR.sub(r"\1_\2", line) for line in first]
    first = [line.replace("qs[", "ps[") for line in first]
    drawn = [_SCALAR.sub(r"\1_\2", line).replace("qs[", "ps[") for line in drawn]
    first = [line.replace("vs[j] = v", f"ps[{4 * B} + j] = v") for line in first]
    second = [line.replace("v = vs[j]", f"v = int(ps[{4 * B} + j])").replace("qs[", "ps[") for line in second]
    preload = [f"{name}_{i} = {name}[{i}]" for name, count in (("lo", dof), ("span", dof), ("origin", 3), ("axis", 12))
               for i in range(count)]  # fmt: skip
    lines = [
        *header(),
        *streams.kernel_constants(),
        *[f"{k} = {v!r}" for k, v in ATAN_CONSTANTS.items()],
        "TWO_PI = 2.0 * math.pi",
        EIG_RATIOS,
        # error_model="numpy": a float division is not checked for zero (a branch per division that would
        # keep the first loop scalar); every divisor here is nonzero by construction or guarded by a select.
        "@numba.njit(nogil=True, cache=True, fastmath={'contract'}, boundscheck=False, error_model='numpy')",
        "def dx(key, start, stop, lo, span, origin, inv_voxel, nx, ny, nz, nw, M, counts, offsets, R, bits, hits,",
        "       axis, inv_len, wmax, wsum, kevery, kmax, ksum, kcnt):",
        f"    ps = np.empty({(5 + dof) * B})",
        *indent(preload, 4),
        f"    kb = np.empty({36 * _KB})",
        f"    kv = np.empty({_KB}, dtype=np.int64)",
        *[f"    {name} = np.empty({_KB})" for name in ("kr", "kcs", "kss", "kts", "klive")],
        "    nkb = 0",
        f"    for i0 in range(start, stop, {B}):",
        f"        m = min({B}, stop - i0)",
        "        nk = i0 + (-i0) % kevery",
        "        for j in range(m):",
        "            i = i0 + j",
        *indent(drawn, 12),
        "        for j in range(m):",
        *indent(first, 12),
        "        for j in range(m):",
        *indent(second, 12),
        "        for j in range(m):",
        *indent(_SCATTER, 12),
        "    if nkb > 0:",
        *indent(_flush_lines(_gram_size(code)), 8),
    ]
    return "\n".join(lines) + "\n"
