"""When the sampled volume has stopped growing: the stopping rule and the unseen-voxel estimate.

Uniform joint-space sampling finds the thinly hit outer shell (the arm nearly stretched)
last, so the occupied-voxel volume grows with the sample count. The sample count doubles
until the estimated remaining growth is below the tolerance: from the last doublings'
growths ``Δ`` (ratio ``ρ``) the remaining growth is the geometric tail ``Δ·ρ/(1-ρ)``. The
Chao1 estimate of voxels not yet seen (``f₁²/2f₂`` from the voxels hit once and twice) is
reported beside it.
"""

from __future__ import annotations

import itertools

import numpy as np

from mjws._types import ArrayU32

__all__ = ["chao1_missing", "remaining_growth"]


def remaining_growth(history: list[tuple[int, float]]) -> float | None:
    """Estimated remaining relative growth (geometric tail), or None before there is evidence.

    Args:
        history: ``(samples, volume)`` after each doubling.

    Needs four points (three doublings): the growth ratio ``ρ`` is the larger of the last two
    ratios, so a single lucky doubling does not end the run.
    """
    if len(history) < 4:
        return None
    v = [vol for _, vol in history[-4:]]
    d = [b - a for a, b in itertools.pairwise(v)]
    if v[-1] <= 0:
        return None
    if d[-1] <= 0:
        return 0.0
    ratios = [b / a if a > 0 else 1.0 for a, b in itertools.pairwise(d)]
    rho = max(ratios)
    if rho >= 0.95:  # growth not (yet) shrinking geometrically: no estimate
        return None
    return d[-1] * rho / (1.0 - rho) / v[-1]


def chao1_missing(counts: ArrayU32, voxel: float) -> float:
    """Chao1 estimate of the volume [m³] of voxels not yet hit, from the hit counts."""
    f1 = int(np.count_nonzero(counts == 1))
    f2 = int(np.count_nonzero(counts == 2))
    missing = f1 * f1 / (2.0 * f2) if f2 else f1 * (f1 - 1) / 2.0
    return missing * voxel**3
