"""Orientation cells of a dexterity map: approach direction on the sphere × roll about it.

Directions (the tool's z axis) fall in ``K`` near-equal-area cells: ``M`` bands of equal polar
angle, band ``b`` split into ``n_b ∝`` its area sectors of equal azimuth (``K`` is the sum, within
a few of the number asked for). The roll is the angle of the tool's x axis about its z axis,
measured from a reference perpendicular to z (``ẑ × z`` normalised, or ``x̂`` at the poles), in
``R`` equal bins. The compiled kernel (:func:`mjws.dexterity.kernel.dexterity_source`) and
:meth:`OrientationBins.cells_of` (numpy: the tests and :meth:`DexterityMap.reached`) compute the same cells.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjws._types import ArrayF, ArrayI

__all__ = ["OrientationBins", "orientation_bins"]


@dataclass(frozen=True, eq=False)
class OrientationBins:
    """The partition (see the module doc).

    Attributes:
        bands: ``M``.
        counts: ``(M,)`` sectors per band.
        offsets: ``(M,)`` index of each band's first cell.
        rolls: ``R``.
    """

    bands: int
    counts: ArrayI
    offsets: ArrayI
    rolls: int

    @property
    def directions(self) -> int:
        """``K``, the number of direction cells."""
        return int(self.counts.sum())

    @property
    def cells(self) -> int:
        """``K·R``."""
        return self.directions * self.rolls

    def cells_of(self, z: ArrayF, x: ArrayF) -> ArrayI:
        """``(N,)`` cell indices (``direction·R + roll``) of tool axes ``z``, ``x`` ``(N, 3)`` (unit)."""
        theta = np.arccos(np.clip(z[:, 2], -1.0, 1.0))
        b = np.minimum((theta * (self.bands / math.pi)).astype(np.int64), self.bands - 1)
        phi = np.arctan2(z[:, 1], z[:, 0]) % (2 * math.pi)
        n = self.counts[b]
        s = np.minimum((phi * n / (2 * math.pi)).astype(np.int64), n - 1)
        ref = np.stack([-z[:, 1], z[:, 0], np.zeros(len(z))], axis=1)  # ẑ × z
        norm = np.linalg.norm(ref, axis=1)
        ref = np.where(norm[:, None] > 1e-9, ref / np.maximum(norm, 1e-300)[:, None], [1.0, 0.0, 0.0])
        roll = np.arctan2(np.sum(np.cross(ref, x) * z, axis=1), np.sum(ref * x, axis=1)) % (2 * math.pi)
        r = np.minimum((roll * self.rolls / (2 * math.pi)).astype(np.int64), self.rolls - 1)
        return (self.offsets[b] + s) * self.rolls + r


def orientation_bins(directions: int, rolls: int) -> OrientationBins:
    """The partition into about ``directions`` direction cells and ``rolls`` roll bins."""
    bands = max(1, round(math.sqrt(math.pi * directions) / 2.0))
    edges = np.cos(np.linspace(0.0, math.pi, bands + 1))
    area = (edges[:-1] - edges[1:]) / 2.0  # fraction of the sphere in each band
    counts = np.maximum(1, np.round(area * directions)).astype(np.int64)
    offsets = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
    return OrientationBins(bands, counts, offsets, rolls)
