"""The exact Euclidean distance transform of a 3-d grid, compiled, on the threads.

:func:`distance_transform` is ``scipy.ndimage.distance_transform_edt(a)`` (unit spacing, no feature indices) bit
for bit: each nonzero element's distance to the nearest zero one. The squared distances are integers, computed
exactly (Felzenszwalb and Huttenlocher's lower envelope of parabolas, one axis at a time: "Distance Transforms of
Sampled Functions", Theory of Computing 8, 2012), then their square roots in float64, which is what scipy's are
(its feature transform's integer offsets squared and summed in float64, exact below 2^53). Lines along an axis
are independent, so each pass is split over :func:`mjws.jit.runtime.run_chunks`' threads; the same numbers at any
thread count. ``tests/workspace/test_edt.py`` compares with scipy; ``benchmarks/edt.py`` times both.
"""

from __future__ import annotations

import numpy as np

from mjws.jit.runtime import run_chunks
from mjws.jit.vectors import numba

__all__ = ["distance_transform"]

_FAR = np.int64(1) << np.int64(62)  # "no zero element on the line yet": beyond any squared distance here


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _first_axis(a, d, n, start, stop):  # pragma: no cover
    """Squared distance along the last axis (lines of ``n`` contiguous elements ``start:stop``) to the nearest zero
    of ``a`` on the line (``_FAR`` where the line has none)."""
    for line in range(start, stop):
        base = line * n
        last = -1
        for i in range(n):
            if a[base + i] == 0:
                last = i
            d[base + i] = _FAR if last < 0 else i - last
        last = -1
        for i in range(n - 1, -1, -1):
            if a[base + i] == 0:
                last = i
            if last >= 0 and last - i < d[base + i]:
                d[base + i] = last - i
        for i in range(n):
            g = d[base + i]
            d[base + i] = _FAR if g == _FAR else g * g


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _envelope_axis(d, n, stride, inner, start, stop, f, v, z):  # pragma: no cover
    """One pass of the lower envelope along an axis of ``n`` elements ``stride`` apart, in place, for lines
    ``start:stop`` (line ``l`` starts at ``(l // inner) * n * stride + l % inner``); ``f``, ``v``, ``z``: scratch of
    ``n``, ``n`` and ``n + 1``."""
    for line in range(start, stop):
        base = (line // inner) * n * stride + line % inner
        k = -1
        for q in range(n):
            fq = d[base + q * stride]
            f[q] = fq
            if fq == _FAR:
                continue
            s = -np.inf
            while k >= 0:  # where the parabola at q crosses the last one kept; past it q's is lower
                p = v[k]
                s = ((fq + q * q) - (f[p] + p * p)) / (2.0 * (q - p))
                if s > z[k]:
                    break
                k -= 1  # the last one is lower nowhere: dropped
                s = -np.inf
            k += 1
            v[k] = q
            z[k] = s
            z[k + 1] = np.inf
        if k < 0:
            continue  # no zero on this line's plane yet: it stays far
        j = 0
        for q in range(n):
            while z[j + 1] < q:
                j += 1
            p = v[j]
            d[base + q * stride] = (q - p) * (q - p) + f[p]


def distance_transform(a: np.ndarray) -> np.ndarray:
    """``scipy.ndimage.distance_transform_edt(a)`` of a 3-d array (unit spacing), bit for bit: float64 distances
    of each nonzero element to the nearest zero one. A grid without a zero element gets scipy's answer too (its
    own call: an edge case the bounds never meet)."""
    a = np.asarray(a)
    if a.ndim != 3 or a.size == 0 or a.all():
        from scipy import ndimage

        return np.asarray(ndimage.distance_transform_edt(a), dtype=np.float64)
    n0, n1, n2 = a.shape
    flat = np.ascontiguousarray(a != 0).view(np.uint8).reshape(-1)
    d = np.empty(a.size, dtype=np.int64)
    run_chunks(lambda s, e: _first_axis(flat, d, n2, s, e), n0 * n1)
    for n, stride, inner in ((n1, n2, n2), (n0, n1 * n2, n1 * n2)):  # axis 1, then axis 0
        lines = a.size // n

        def chunk(s: int, e: int, n: int = n, stride: int = stride, inner: int = inner) -> None:
            _envelope_axis(d, n, stride, inner, s, e, np.empty(n, np.int64), np.empty(n, np.int64),
                           np.empty(n + 1))  # fmt: skip

        run_chunks(chunk, lines)
    out = d.astype(np.float64)
    return np.sqrt(out, out=out).reshape(a.shape)
