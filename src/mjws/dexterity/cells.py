"""Per-cell accumulators of a dexterity map, and the partial-turn map's sectors folded into voxels.

A partial turn of joint 1 (range ``[lo, hi]``, direction ``s``) about its fixed axis moves everything
after it rigidly, so a pose at azimuth ``φ`` is reached exactly when the arm reaches the same pose
turned back to azimuth ``ψ = φ − s·q₁`` with joint 1 at zero, for some ``q₁`` in the range. The kernel
records every sample that way: (ρ, ζ) ring, sector of ``ψ``, and orientation relative to the radial
direction (which the turn does not change). Here each voxel of the mounting-frame grid gathers, for its
centre's ring and azimuth, the sectors whose centre lies in the window ``ψ ∈ φ − s·[lo, hi]``: an OR of
bits, a sum of hits and fixed-point sums, a max of maxima. Only near the two ends of joint 1's range
(within half a sector, ≤ one voxel of arc at the rim) does the sector width decide. One sample fills a
whole window of azimuths, so the map fills about ``2π/Δ`` times the azimuth range faster than voxels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF

if TYPE_CHECKING:
    from mjws.workspace.grid import GridGeometry

__all__ = ["Cells", "sectors_to_voxels"]

_BLOCK = 1 << 21  # voxels × sectors decided at a time (16 MB of float64)


@dataclass
class Cells:
    """One thread's (or the merged) per-cell arrays: orientation bits (``nw`` words per cell), hits,
    manipulability max and 2^-32 fixed-point sum, inverse-condition max, sum and count."""

    size: int
    nw: int
    bits: npt.NDArray[np.uint64] = field(init=False)
    hits: npt.NDArray[np.uint32] = field(init=False)
    wmax: ArrayF = field(init=False)
    wsum: npt.NDArray[np.int64] = field(init=False)
    kmax: ArrayF = field(init=False)
    ksum: npt.NDArray[np.int64] = field(init=False)
    kcnt: npt.NDArray[np.uint32] = field(init=False)

    def __post_init__(self) -> None:
        self.bits = np.zeros(self.size * self.nw, dtype=np.uint64)
        self.hits = np.zeros(self.size, dtype=np.uint32)
        self.wmax = np.zeros(self.size)
        self.wsum = np.zeros(self.size, dtype=np.int64)
        self.kmax = np.zeros(self.size)
        self.ksum = np.zeros(self.size, dtype=np.int64)
        self.kcnt = np.zeros(self.size, dtype=np.uint32)

    def merge(self, other: Cells) -> None:
        """Adds ``other``'s cells into these (bits or, counts and sums add, maxima max): order-free."""
        self.bits |= other.bits
        self.hits += other.hits
        np.maximum(self.wmax, other.wmax, out=self.wmax)
        self.wsum += other.wsum
        np.maximum(self.kmax, other.kmax, out=self.kmax)
        self.ksum += other.ksum
        self.kcnt += other.kcnt


def _taken(
    vox_phi: ArrayF, limits: tuple[float, float], direction: int, nsec: int, sectors: ArrayF | np.float64
) -> npt.NDArray[np.bool_]:
    """Whether each of ``sectors`` (their indices; broadcast against ``vox_phi``) is folded into each voxel: its
    centre lies in the voxel's window ``ψ ∈ φ − s·[lo, hi]`` (``[start, start + Δ]`` round the circle). The one
    float expression of the fold, whichever way it is done."""
    lo, hi = limits
    start = vox_phi - max(direction * lo, direction * hi)
    centres = (sectors + 0.5) * (2.0 * math.pi) / nsec
    return np.mod(centres - start, 2.0 * math.pi) <= hi - lo


def _windows(
    vox_phi: ArrayF, limits: tuple[float, float], direction: int, nsec: int
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]] | None:
    """Each voxel's sectors (:func:`_taken`) as a cyclic run ``k0, k0 + 1, …, k0 + n - 1`` (mod ``nsec``), decided
    in blocks of voxels (``nsec`` numbers each). ``None`` where some voxel's sectors are not one run (never seen; the
    caller then folds sector by sector)."""
    sectors = np.arange(nsec, dtype=np.float64)[None, :]
    k0 = np.zeros(len(vox_phi), dtype=np.int64)
    n = np.zeros(len(vox_phi), dtype=np.int64)
    block = max(1, _BLOCK // nsec)
    for b in range(0, len(vox_phi), block):
        take = _taken(vox_phi[b : b + block, None], limits, direction, nsec, sectors)
        count = take.sum(axis=1, dtype=np.int64)
        # A run starts where a sector is taken and the one before it is not (all taken: the run starts at 0).
        first = take & ~np.roll(take, 1, axis=1)
        if np.any(first.sum(axis=1) > (count < nsec)):  # two runs or more
            return None
        k0[b : b + block] = np.where(count < nsec, np.argmax(first, axis=1), 0)
        n[b : b + block] = count
    return k0, n


def _sectors_to_voxels_loop(
    raw: Cells,
    out: Cells,
    nsec: int,
    vox: npt.NDArray[np.int64],
    ring: npt.NDArray[np.int64],
    phi: ArrayF,
    limits: tuple[float, float],
    direction: int,
) -> None:
    """The fold sector by sector (the definition; the tests compare :func:`sectors_to_voxels` with it)."""
    nring = raw.size // nsec
    rb = raw.bits.reshape(-1, raw.nw)
    ob = out.bits.reshape(-1, raw.nw)
    for k in range(nsec):
        take = _taken(phi, limits, direction, nsec, np.float64(k))
        v, src = vox[take], k * nring + ring[take]
        ob[v] |= rb[src]
        out.hits[v] += raw.hits[src]
        out.wmax[v] = np.maximum(out.wmax[v], raw.wmax[src])
        out.wsum[v] += raw.wsum[src]
        out.kmax[v] = np.maximum(out.kmax[v], raw.kmax[src])
        out.ksum[v] += raw.ksum[src]
        out.kcnt[v] += raw.kcnt[src]


def _window_sums(a: npt.NDArray[np.generic], nsec: int, ring: npt.NDArray[np.int64], k0: npt.NDArray[np.int64],
                 n: npt.NDArray[np.int64], wide: type) -> npt.NDArray[np.generic]:  # fmt: skip
    """Each voxel's sum of ``a`` (``nsec × rings``) over its run of sectors, from cyclic prefix sums in the integer type
    ``wide``: exact modulo ``2^64``, so cast to ``a``'s type it is the sum added one sector at a time (which wraps the
    same way)."""
    table: npt.NDArray[np.generic] = a.reshape(nsec, -1).astype(wide)
    prefix: npt.NDArray[np.generic] = np.zeros((2 * nsec + 1, table.shape[1]), dtype=wide)
    np.cumsum(np.concatenate([table, table]), axis=0, out=prefix[1:])
    return (prefix[k0 + n, ring] - prefix[k0, ring]).astype(a.dtype)


def _double(t: npt.NDArray[np.generic], step: int, op: np.ufunc) -> None:
    """``t[k] = op(t[k], t[(k + step) % nsec])`` for every sector ``k`` at once, in place: row by row upward (row
    ``k + step`` is still the old one when row ``k`` reads it), the rows that wrap round reading a copy of the first."""
    nsec = t.shape[0]
    first = t[:step].copy()
    for k in range(nsec):
        op(t[k], t[k + step] if k + step < nsec else first[k + step - nsec], out=t[k])


def sectors_to_voxels(
    raw: Cells,
    shape: tuple[int, int, int],
    voxel: float,
    geo: GridGeometry,
    axis: ArrayF,
    limits: tuple[float, float],
    direction: int,
) -> Cells:
    """The voxel map of ``geo`` from the ``(nsec, nρ, nζ)`` sector cells ``raw`` (see the module doc).

    ``axis``: joint 1's axis point, direction and normals (12 numbers); ``limits`` and ``direction``:
    joint 1's range and sign; the rings' ζ lattice starts at ``-nρ·voxel``.

    Each voxel takes a cyclic run of sectors (:func:`_windows`), so the fold needs no pass per sector: the sums come
    from cyclic prefix sums, the bits' OR and the maxima from a doubling table (the run of ``n`` sectors is the union
    of the two runs of ``2^j ≤ n`` at its ends, each one entry of the table's level ``j``). The same numbers, bit for
    bit, as folding sector by sector (compared in the tests); ``dexterity_map`` of the Panda at 4096 samples took 0.36 s
    instead of 2.69 s on a 2-core AMD EPYC Zen 3 (``benchmarks/dexterity.py --fold``).
    """
    nsec, nrho, nz = shape
    nx, ny, nzz = geo.shape
    out = Cells(nx * ny * nzz, raw.nw)
    c, a, e1, e2 = axis[:3], axis[3:6], axis[6:9], axis[9:12]
    ix, iy, iz = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nzz), indexing="ij")
    p = geo.origin + (np.stack([ix, iy, iz], axis=-1).reshape(-1, 3) + 0.5) * voxel
    d = p - c
    u, w, zeta = d @ e1, d @ e2, d @ a
    ir = np.floor(np.hypot(u, w) / voxel).astype(np.int64)
    jz = np.floor((zeta + nrho * voxel) / voxel).astype(np.int64)
    inside = (ir < nrho) & (jz >= 0) & (jz < nz)
    vox = np.flatnonzero(inside)
    ring = ir[vox] * nz + jz[vox]
    phi = np.arctan2(w[vox], u[vox])
    runs = _windows(phi, limits, direction, nsec)
    if runs is None:
        _sectors_to_voxels_loop(raw, out, nsec, vox, ring, phi, limits, direction)
        return out
    k0, n = runs
    some = n > 0
    vox, ring, k0, n = vox[some], ring[some], k0[some], n[some]
    nring = nrho * nz
    out.hits[vox] = _window_sums(raw.hits, nsec, ring, k0, n, np.uint64)
    out.kcnt[vox] = _window_sums(raw.kcnt, nsec, ring, k0, n, np.uint64)
    out.wsum[vox] = _window_sums(raw.wsum, nsec, ring, k0, n, np.int64)
    out.ksum[vox] = _window_sums(raw.ksum, nsec, ring, k0, n, np.int64)
    # The doubling table, one level at a time, in one working copy: level j holds, for each sector k, the OR (the
    # maximum) over the 2^j sectors from k on; the voxels whose run has 2^j <= n < 2^(j+1) read two entries of it.
    level = np.floor(np.log2(np.maximum(n, 1))).astype(np.int64)
    bits, wmax, kmax = (raw.bits.reshape(nsec, nring, raw.nw).copy(), raw.wmax.reshape(nsec, nring).copy(),
                        raw.kmax.reshape(nsec, nring).copy())  # fmt: skip
    ob = out.bits.reshape(-1, raw.nw)
    for j in range(int(level.max()) + 1):
        if j:
            for t, op in ((bits, np.bitwise_or), (wmax, np.maximum), (kmax, np.maximum)):
                _double(t, 1 << (j - 1), op)
        at = np.flatnonzero(level == j)
        if not len(at):
            continue
        v, r, a0 = vox[at], ring[at], k0[at]
        a1 = (a0 + n[at] - (1 << j)) % nsec
        ob[v] = bits[a0, r] | bits[a1, r]
        out.wmax[v] = np.maximum(0.0, np.maximum(wmax[a0, r], wmax[a1, r]))
        out.kmax[v] = np.maximum(0.0, np.maximum(kmax[a0, r], kmax[a1, r]))
    return out
