"""The compiled exact distance transform (:mod:`mjws.workspace.edt`) against SciPy's, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from mjws.workspace.edt import distance_transform


@pytest.mark.parametrize(
    ("shape", "zeros"),
    [((7, 9, 11), 0.1), ((30, 1, 5), 0.02), ((1, 1, 40), 0.05), ((1, 40, 1), 0.05), ((23, 19, 2), 0.003),
     ((16, 17, 18), 0.5), ((5, 5, 5), 0.0), ((12, 12, 12), 1.0)],
)  # fmt: skip
def test_the_distances_are_scipys(shape: tuple[int, int, int], zeros: float) -> None:
    """Random grids (most lines without a zero along the first axis where zeros are rare: the pass that carries
    "none yet" on; one zero alone; no nonzero at all) and every thread count: equal to scipy's float64 distances."""
    a = np.random.default_rng(sum(shape)).random(shape) >= zeros
    if zeros == 0.0:
        a[2, 3, 1] = False  # one zero alone: distances to it, exact integers' roots
    want = ndimage.distance_transform_edt(a)
    assert np.array_equal(distance_transform(a), want)
    assert np.array_equal(distance_transform(a.astype(np.uint8)), want)  # any nonzero counts


def test_a_large_grid_on_any_thread_count_and_the_edges(monkeypatch) -> None:
    """A grid of 2 million nodes (several chunks per pass): the same at 1 and 3 threads; a grid with no zero (scipy's
    own answer) and one all zeros."""
    rng = np.random.default_rng(4)
    a = np.ones((131, 127, 125), dtype=bool)
    a[rng.integers(0, 131, 40), rng.integers(0, 127, 40), rng.integers(0, 125, 40)] = False
    a[:, :, :20] = rng.random((131, 127, 20)) > 0.4
    want = ndimage.distance_transform_edt(a)
    for threads in ("1", "3"):
        monkeypatch.setenv("MJWS_NUM_THREADS", threads)
        assert np.array_equal(distance_transform(a), want)
    assert want.max() > 30  # far from any zero somewhere: long envelopes
    full = np.ones((4, 5, 6), dtype=bool)
    assert np.array_equal(distance_transform(full), ndimage.distance_transform_edt(full))
    assert not distance_transform(~full).any()
