"""Issue 24, AVX2: the draw's unit doubles made of their bits (mjws.jit.bits, mjws.jit.streams.unit_source) are the
converted ones, bit for bit, and the kernels use that form exactly where the conversion would go lane by lane."""

from __future__ import annotations

import numpy as np
import pytest

from mjws.jit import runtime, streams, vectors

_EDGES = [0, 1, 2**11 - 1, 2**11, 2**12, 2**43 - 1, 2**43, 2**43 + 2**11, 2**53, 2**63 - 1, 2**63, 2**64 - 2**11,
          2**64 - 1, 0x5555555555555555, 0xAAAAAAAAAAAAAAAA, 0xFFFFFFFF << 11, 0xFFFFF800]  # fmt: skip


def _units(bits: bool, offset: str = "") -> np.ndarray:
    """The compiled unit doubles of ``z`` (a vectorised loop, as in the kernels), in the form ``bits`` says;
    ``offset`` replaces the exponents' sum (a mutation, for the negative control)."""
    unit = streams.unit_source("z[j]", bits)
    consts = streams.kernel_constants(bits)
    if offset:
        consts = [ln if not ln.startswith("UNIT_OFFSET") else f"UNIT_OFFSET = {offset}" for ln in consts]
    source = "\n".join([
        f"# tests/jit/test_bits.py (bits={bits}, offset={offset or 'as defined'})",
        "import numba", "import numpy as np", *consts,
        "@numba.njit(nogil=True, cache=True, fastmath={'contract'}, boundscheck=False, error_model='numpy')",
        "def units(z, out):",
        "    for j in range(z.size):",
        f"        out[j] = {unit}",
    ]) + "\n"  # fmt: skip
    return runtime.kernel_module(source, rename=False).units


def _values() -> np.ndarray:
    rng = np.random.default_rng(24)
    return np.concatenate([np.array(_EDGES, dtype=np.uint64), rng.integers(0, 2**64, 10**6, dtype=np.uint64,
                                                                            endpoint=False)])  # fmt: skip


@pytest.mark.parametrize("bits", [False, True])
def test_both_forms_are_the_53_bit_unit_double(bits: bool) -> None:
    """Over edge cases (each part's lowest and highest bits, 2⁵³ boundaries, all ones) and 10⁶ random values: the
    bits of ``(z >> 11)·2⁻⁵³`` as Python's integers and floats give it (exact: a 53-bit integer times a power of
    two)."""
    z = _values()
    out = np.empty(z.size)
    _units(bits)(z, out)
    want = np.array([(int(v) >> 11) * 2.0**-53 for v in z[:2000]])
    np.testing.assert_array_equal(out[:2000].view(np.uint64), want.view(np.uint64))
    np.testing.assert_array_equal(out.view(np.uint64), ((z >> np.uint64(11)).astype(np.float64) * 2.0**-53).view(
        np.uint64))  # fmt: skip
    assert out.min() == 0.0 and out.max() == 1.0 - 2.0**-53 and ("as_double" in streams.unit_source("z", bits)) == bits


def test_a_wrong_exponent_sum_is_caught() -> None:
    """Negative control: the comparison above sees one ulp of the exponents' sum (2³¹ + 0.5 + 2⁻²¹)."""
    z = _values()[:4096]
    good, bad = np.empty(z.size), np.empty(z.size)
    _units(True)(z, good)
    _units(True, offset=repr(2.0**31 + 0.5 + 2.0**-21))(z, bad)
    assert np.count_nonzero(good != bad) > 4000


@pytest.mark.parametrize(
    ("features", "lanes"),
    [("+sse2,+avx,+avx2,+fma,-avx512f,-avx512dq", True), ("+sse2,+avx2,+avx512f,+avx512dq", False),
     ("+neon,+fp-armv8", False), ("", False)],
)  # fmt: skip
def test_the_bits_form_is_chosen_where_conversions_go_lane_by_lane(monkeypatch, features: str, lanes: bool) -> None:
    """x86 without AVX-512DQ (no vector ``vcvtuqq2pd``) takes the bits form; AVX-512DQ and ARM convert."""
    monkeypatch.setattr(vectors, "target", lambda: ("cpu", features))
    assert vectors.lane_conversions.__wrapped__() is lanes
