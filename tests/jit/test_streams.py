"""The sampling definition (mjws.jit.streams) against an independent pure-Python SplitMix64.

The reference below is written from Vigna's published algorithm with Python integers (masking
to 64 bits by hand), sharing nothing with the numpy implementation but the constants, and is
itself pinned to the published test vector of SplitMix64 seeded with 0.
"""

from __future__ import annotations

import numpy as np
import pytest

import mjws
from mjws.jit import streams

MASK = (1 << 64) - 1


def splitmix64_next(state: int) -> tuple[int, int]:
    """One step of SplitMix64: (new state, output)."""
    state = (state + 0x9E3779B97F4A7C15) & MASK
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return state, z ^ (z >> 31)


def reference_uniforms(seed: int, index: int, dof: int) -> list[float]:
    """Unit values of sample ``index``: the stream key is SplitMix64's output from state ``seed·G``
    (output number seed + 1 of the generator started at 0); joint k is its output from state
    ``key + (index·dof + k)·G``."""
    _, key = splitmix64_next((seed * 0x9E3779B97F4A7C15) & MASK)
    out = []
    for k in range(dof):
        _, z = splitmix64_next((key + (index * dof + k) * 0x9E3779B97F4A7C15) & MASK)
        out.append((z >> 11) * 2.0**-53)
    return out


def test_reference_matches_the_published_vector() -> None:
    state, outs = 0, []
    for _ in range(3):
        state, z = splitmix64_next(state)
        outs.append(z)
    assert outs == [0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4, 0x06C45D188009454F]


@pytest.mark.parametrize("seed", [0, 1, 7, 2**40 + 3, 2**64 - 1])
@pytest.mark.parametrize("name", ["wam7", "smokie", "ur5e"])
def test_uniform_stream_is_splitmix64(name: str, seed: int) -> None:
    robot = mjws.load_robot(name)
    lo, hi = robot.limits.T
    for start in (0, 12_345, 2**33):
        got = streams.draw_configurations(robot, seed, start, start + 20)
        u = np.array([reference_uniforms(seed, i, robot.dof) for i in range(start, start + 20)])
        # Bit-identical: the same integer arithmetic, then the same two float operations.
        np.testing.assert_array_equal(got, lo + (hi - lo) * u)


def test_kronecker_stream_is_the_shifted_rd_sequence() -> None:
    robot = mjws.load_robot("wam7")
    alphas = streams.kronecker_alphas(robot.dof)
    shifts = streams.kronecker_shifts(3, robot.dof)
    lo, hi = robot.limits.T
    got = streams.draw_configurations(robot, 3, 1000, 1010, "kronecker")
    u = np.array([[(((s + i * a) & MASK) >> 11) * 2.0**-53 for a, s in zip(alphas, shifts, strict=True)]
                  for i in range(1000, 1010)])  # fmt: skip
    np.testing.assert_array_equal(got, lo + (hi - lo) * u)
    # R_d: phi is the root of x^(d+1) = x + 1, the steps are frac(phi^-(k+1)) in 64-bit fixed point.
    phi = 2.0
    for _ in range(200):
        phi = (1.0 + phi) ** (1.0 / (robot.dof + 1))
    assert phi ** (robot.dof + 1) == pytest.approx(phi + 1.0, rel=1e-14)
    assert alphas[0] / 2.0**64 == pytest.approx(1.0 / phi, rel=1e-12)


def test_seeds_give_different_streams() -> None:
    """Negative control: the comparison above is not vacuous (another seed, another stream)."""
    robot = mjws.load_robot("wam7")
    a = streams.draw_configurations(robot, 0, 0, 100)
    b = streams.draw_configurations(robot, 1, 0, 100)
    assert not np.any(a == b)


def test_random_configurations_stay_in_the_requested_part_of_the_range() -> None:
    robot = mjws.load_robot("wam7")
    lo, hi = robot.limits.T
    q = streams.random_configurations(robot, 10_000, np.random.default_rng(4), low=0.1, width=0.8)
    frac = (q - lo) / (hi - lo)
    assert frac.min() >= 0.1 - 1e-12 and frac.max() <= 0.9 + 1e-12
    assert frac.min() < 0.11 and frac.max() > 0.89  # and fills it
    np.testing.assert_array_equal(
        streams.random_configurations(robot, 5, np.random.default_rng(4)),
        lo + (hi - lo) * np.random.default_rng(4).random((5, robot.dof)),
    )
