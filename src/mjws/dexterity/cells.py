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
    lo, hi = limits
    start = phi - max(direction * lo, direction * hi)  # ψ window [start, start + Δ]
    width = hi - lo
    two_pi = 2.0 * math.pi
    rb = raw.bits.reshape(-1, raw.nw)
    ob = out.bits.reshape(-1, raw.nw)
    for k in range(nsec):
        centre = (k + 0.5) * two_pi / nsec
        take = np.mod(centre - start, two_pi) <= width
        v, src = vox[take], k * nrho * nz + ring[take]
        ob[v] |= rb[src]
        out.hits[v] += raw.hits[src]
        out.wmax[v] = np.maximum(out.wmax[v], raw.wmax[src])
        out.wsum[v] += raw.wsum[src]
        out.kmax[v] = np.maximum(out.kmax[v], raw.kmax[src])
        out.ksum[v] += raw.ksum[src]
        out.kcnt[v] += raw.kcnt[src]
    return out
