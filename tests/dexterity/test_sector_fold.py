"""The partial-turn map's fold of azimuth sectors into voxels (:func:`mjws.dexterity.cells.sectors_to_voxels`): its
prefix sums and doubling table give, bit for bit, the fold done sector by sector (``_sectors_to_voxels_loop``, the
definition in the module doc), on sector cells whose values exercise every part: random bits, counts and fixed-point
sums large enough to wrap round their integer types, maxima, and windows from narrower than two sectors (a run of
one or two: the table's first levels) to the whole circle."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mjws
from mjws.dexterity import cells
from mjws.dexterity.layout import map_layout


def _random_cells(size: int, nw: int, rng: np.random.Generator) -> cells.Cells:
    raw = cells.Cells(size, nw)
    raw.bits[:] = rng.integers(0, 1 << 63, raw.bits.size, dtype=np.uint64) << np.uint64(1) | rng.integers(
        0, 2, raw.bits.size, dtype=np.uint64)  # fmt: skip
    empty = rng.random(size) < 0.3  # cells no sample reached
    raw.bits.reshape(size, nw)[empty] = 0
    raw.hits[:] = np.where(empty, 0, rng.integers(0, 1 << 32, size, dtype=np.uint32))  # sums wrap round 2^32
    raw.kcnt[:] = np.where(empty, 0, rng.integers(0, 1 << 32, size, dtype=np.uint32))
    raw.wsum[:] = np.where(empty, 0, rng.integers(-(1 << 62), 1 << 62, size, dtype=np.int64) * 2)  # and 2^64
    raw.ksum[:] = np.where(empty, 0, rng.integers(0, 1 << 40, size, dtype=np.int64))
    raw.wmax[:] = np.where(empty, 0.0, rng.random(size))
    raw.kmax[:] = np.where(empty, 0.0, rng.random(size) ** 3)
    return raw


def _fields(c: cells.Cells) -> list[np.ndarray]:
    return [c.bits, c.hits, c.wmax, c.wsum, c.kmax, c.ksum, c.kcnt]


@pytest.mark.parametrize(
    ("limits", "direction"),
    [((-2.9, 2.9), 1), ((-2.9, 2.9), -1), ((-0.3, 1.9), 1), ((0.5, 0.62), -1), ((-math.pi, math.pi * 0.999), 1),
     ((-math.pi, math.pi), -1), ((1.0, 1.0 + 2.5 * 2 * math.pi / 30), 1)],
)  # fmt: skip
def test_the_fold_equals_folding_sector_by_sector(limits: tuple[float, float], direction: int, monkeypatch) -> None:
    robot = mjws.load_robot("panda")
    lay = map_layout(robot, 0.12, None)
    assert lay.kind == "sectors"
    nsec, nrho, nz = lay.shape
    raw = _random_cells(nsec * nrho * nz, 3, np.random.default_rng([nsec, round(1000 * abs(limits[0])), direction + 1]))
    fast = cells.sectors_to_voxels(raw, lay.shape, 0.12, lay.geo, lay.axis, limits, direction)
    monkeypatch.setattr(cells, "_windows", lambda *_: None)  # the sector-by-sector fold
    slow = cells.sectors_to_voxels(raw, lay.shape, 0.12, lay.geo, lay.axis, limits, direction)
    for a, b in zip(_fields(fast), _fields(slow), strict=True):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    held = slow.hits > 0
    assert 0.05 < held.mean() < 0.95  # voxels inside the rings and outside them
    # What the windows held: from a sector or two (the narrow ranges) to every sector (the full turn).
    width = (limits[1] - limits[0]) / (2 * math.pi) * nsec
    some = slow.kcnt.astype(np.int64)[held]
    assert width < 3 or width > nsec - 1 or len(np.unique(some)) > 100


def test_the_windows_are_the_sectors_the_definition_takes() -> None:
    """Each voxel's run of sectors holds exactly the sectors the fold's expression (``_taken``, the one the loop
    folds by) takes, for voxels at random azimuths, the ends of the circle and a centre on a window's edge, and
    several ranges."""
    nsec = 37
    phi = np.random.default_rng(5).uniform(-math.pi, math.pi, 20000)
    phi[:4] = [-math.pi, math.pi, 0.0, 2 * math.pi / nsec]  # ends and a centre on the edge of a window
    for limits, direction in (((-2.9, 2.9), 1), ((0.1, 0.2), -1), ((-math.pi, math.pi), 1), ((-1.0, 2.0), -1)):
        k0, n = cells._windows(phi, limits, direction, nsec)
        take = np.stack([cells._taken(phi, limits, direction, nsec, np.float64(k)) for k in range(nsec)], axis=1)
        run = np.zeros_like(take)
        rows = np.repeat(np.arange(len(phi)), n)
        cols = (np.repeat(k0, n) + np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) % nsec
        run[rows, cols] = True
        assert np.array_equal(run, take)
        assert n.min() >= 0 and n.max() <= nsec


def test_a_real_partial_turn_map_is_unchanged(monkeypatch) -> None:
    """The WAM's map (joint 1 a partial turn: sectors) from the kernel's cells, folded either way: the same map."""
    from mjws.dexterity.sampling import dexterity_map

    robot = mjws.load_robot("wam7")
    fast = dexterity_map(robot, 1 << 17, seed=3, voxel=0.1)
    monkeypatch.setattr(cells, "_windows", lambda *_: None)
    slow = dexterity_map(robot, 1 << 17, seed=3, voxel=0.1)
    assert fast.symmetry == "sector"
    arrays = [(k, v) for k, v in sorted(vars(slow).items()) if isinstance(v, np.ndarray)]
    assert len(arrays) >= 5 and slow.hits.sum() > 0
    for k, v in arrays:
        assert np.array_equal(getattr(fast, k), v, equal_nan=v.dtype.kind == "f"), k
