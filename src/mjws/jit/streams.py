"""The sampling definition: which joint values sample ``i`` of seed ``s`` has.

Every workspace sample is a pure function of ``(seed, index)``, so any split of the index
range (threads today, workers later) draws the same configurations. The generator is
SplitMix64 used as a counter-based hash:

* the stream key of a seed is ``mix(seed·G + G)`` (``G`` the golden-ratio increment);
* joint ``k`` of sample ``i`` of the ``"uniform"`` stream is ``mix(key + (i·dof + k + 1)·G) >> 11``
  scaled by 2⁻⁵³ to ``[0, 1)``, then to the joint's limits by :func:`scale_to_limits`;
* the ``"kronecker"`` stream is ``frac(shift_k + i·alpha_k)`` in 64-bit fixed point (a
  randomised R_d low-discrepancy sequence);
* the ``"perturb"`` stream (refinement) takes two uniforms per joint from its own key.

This module holds the one definition of all of it: the constants, the numpy form
(:func:`draw_configurations`, the reference the compiled kernels are tested against) and the
source text the kernels are generated from (:func:`mix_source`, :data:`KERNEL_CONSTANTS`).
Configurations that need no counter stream (the cross-check's, the servo tuning's) come from
a :class:`numpy.random.Generator` through :func:`random_configurations`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF, ArrayU64

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = [
    "GOLDEN",
    "KERNEL_CONSTANTS",
    "UNIT_BITS_CONSTANTS",
    "UNIT_HI",
    "UNIT_LO",
    "UNIT_OFFSET",
    "Method",
    "configurations_at",
    "counter_source",
    "draw_configurations",
    "kernel_constants",
    "kronecker_alphas",
    "kronecker_shifts",
    "mix64",
    "mix_source",
    "mix_step_source",
    "perturb_key",
    "random_configurations",
    "scale_to_limits",
    "splitmix_key",
    "unit_source",
]

Method = Literal["uniform", "kronecker", "refine"]
MASK = (1 << 64) - 1
GOLDEN = 0x9E3779B97F4A7C15  # 2^64 / golden ratio, SplitMix64's increment
MIX1 = 0xBF58476D1CE4E5B9
MIX2 = 0x94D049BB133111EB
PERTURB_SALT = 0x5BD1E995
INV53 = 2.0**-53


def mix64(z: npt.ArrayLike) -> ArrayU64:
    """SplitMix64's output function on ``uint64`` values (wrapping arithmetic), elementwise."""
    x = np.asarray(z, dtype=np.uint64)
    with np.errstate(over="ignore"):
        x = (x ^ (x >> np.uint64(30))) * np.uint64(MIX1)
        x = (x ^ (x >> np.uint64(27))) * np.uint64(MIX2)
        return x ^ (x >> np.uint64(31))


def splitmix_key(seed: int) -> int:
    """The 64-bit stream key of a seed: SplitMix64's output from state ``seed·G`` (mod 2⁶⁴), i.e. output
    number ``seed + 1`` of the generator started at 0."""
    state = (int(seed) * GOLDEN + GOLDEN) & MASK
    return int(mix64(np.uint64(state)))


def perturb_key(seed: int) -> int:
    """The key of the refinement (``"perturb"``) stream of ``seed``."""
    return splitmix_key(splitmix_key(seed) ^ PERTURB_SALT)


def kronecker_alphas(dof: int) -> list[int]:
    """64-bit fixed-point steps of the R_d (generalised golden ratio) sequence in ``dof`` dimensions.

    ``phi`` is the positive root of ``x^(d+1) = x + 1``; step k is ``frac(phi^-(k+1))``.
    """
    phi = 2.0
    for _ in range(200):
        phi = (1.0 + phi) ** (1.0 / (dof + 1))
    return [int((phi ** -(k + 1)) % 1.0 * 2.0**64) & MASK for k in range(dof)]


def kronecker_shifts(seed: int, dof: int) -> list[int]:
    """The seeded random shift (Cranley-Patterson rotation) of each dimension."""
    return [splitmix_key(splitmix_key(seed) ^ (k + 1)) for k in range(dof)]


def scale_to_limits(limits: npt.ArrayLike, u: npt.ArrayLike) -> ArrayF:
    """Unit values ``u`` ``(..., dof)`` in ``[0, 1)`` → joint values ``lo + (hi - lo)·u`` [rad or m].

    Args:
        limits: ``(dof, 2)`` joint limits.
        u: ``(..., dof)`` unit values.
    """
    lim = np.asarray(limits, dtype=np.float64)
    lo, hi = lim[:, 0], lim[:, 1]
    return lo + (hi - lo) * np.asarray(u, dtype=np.float64)


def random_configurations(
    robot: Robot, n: int, rng: np.random.Generator, *, low: float = 0.0, width: float = 1.0
) -> ArrayF:
    """``(n, dof)`` configurations, iid uniform in the part ``[low, low + width]`` of each joint's range.

    Args:
        robot: The robot (its moving joints' limits).
        n: How many.
        rng: The generator (consumes ``n·dof`` doubles).
        low: Start of the sub-range, as a fraction of each range.
        width: Width of the sub-range, as a fraction of each range.
    """
    return scale_to_limits(robot.limits, low + width * rng.random((n, robot.dof)))


def configurations_at(robot: Robot, key: int, index: npt.ArrayLike) -> ArrayF:
    """``(n, dof)`` joint values of the uniform stream ``key`` (a :func:`splitmix_key`) at sample indices
    ``index`` ``(n,)``, in any order: joint k of sample i is the output of counter ``i·dof + k + 1``."""
    dof = robot.dof
    idx = np.asarray(index, dtype=np.uint64).reshape(-1, 1)
    with np.errstate(over="ignore"):
        counters = idx * np.uint64(dof) + np.arange(1, dof + 1, dtype=np.uint64)[None, :]
        z = mix64(np.uint64(key) + counters * np.uint64(GOLDEN))
    return scale_to_limits(robot.limits, (z >> np.uint64(11)).astype(np.float64) * INV53)


def draw_configurations(robot: Robot, seed: int, start: int, stop: int, method: Method = "uniform") -> ArrayF:
    """The joint values ``(stop - start, dof)`` of samples ``start:stop``, exactly as the kernels draw them.

    ``"uniform"`` and ``"kronecker"`` are the streams above; ``"refine"`` draws its pilot from
    the uniform stream (its later samples depend on the grid and are not regenerated here).
    """
    dof = robot.dof
    idx = np.arange(start, stop, dtype=np.uint64)[:, None]
    with np.errstate(over="ignore"):
        if method == "kronecker":
            alphas = np.array(kronecker_alphas(dof), dtype=np.uint64)
            shifts = np.array(kronecker_shifts(seed, dof), dtype=np.uint64)
            z = shifts[None, :] + idx * alphas[None, :]
        else:
            counters = idx * np.uint64(dof) + np.arange(1, dof + 1, dtype=np.uint64)[None, :]
            z = mix64(np.uint64(splitmix_key(seed)) + counters * np.uint64(GOLDEN))
    return scale_to_limits(robot.limits, (z >> np.uint64(11)).astype(np.float64) * INV53)


#: Module-level constants of the generated kernels (Python source lines).
KERNEL_CONSTANTS = [
    f"GOLD = np.uint64({GOLDEN})",
    f"M1 = np.uint64({MIX1})",
    f"M2 = np.uint64({MIX2})",
    "S30 = np.uint64(30)",
    "S27 = np.uint64(27)",
    "S31 = np.uint64(31)",
    "S11 = np.uint64(11)",
    f"INV53 = {INV53!r}",
]


def mix_source(counter: str, out: str = "z") -> list[str]:
    """Kernel source lines setting ``out`` to ``mix64(key + counter·G)`` (``key`` a ``uint64`` in scope)."""
    return [f"{out} = key + np.uint64({counter}) * GOLD", *_mix_lines(out)]


def _mix_lines(out: str) -> list[str]:
    """SplitMix64's output function applied to ``out`` in place (kernel source)."""
    return [
        f"{out} = ({out} ^ ({out} >> S30)) * M1",
        f"{out} = ({out} ^ ({out} >> S27)) * M2",
        f"{out} = {out} ^ ({out} >> S31)",
    ]


def counter_source(index: str, stride: int, out: str = "zb") -> str:
    """Kernel source setting ``out`` to ``key + index·stride·G`` (mod 2⁶⁴): the common part of the counters
    ``index·stride + step`` of one sample, so that :func:`mix_step_source` adds only a constant per joint."""
    return f"{out} = key + np.uint64({index}) * np.uint64({(stride * GOLDEN) & MASK})"


def mix_step_source(step: int, base: str = "zb", out: str = "z") -> list[str]:
    """Kernel source lines setting ``out`` to ``mix64(key + (index·stride + step)·G)``, ``base`` from
    :func:`counter_source` (the same value as :func:`mix_source` of that counter: wrapping arithmetic)."""
    return [f"{out} = {base} + np.uint64({(step * GOLDEN) & MASK})", *_mix_lines(out)]


#: The bits of 2³¹, whose unit in the last place is 2⁻²¹: ``(z >> 43) | UNIT_HI`` is the double 2³¹ + (z >> 43)·2⁻²¹.
UNIT_HI = 0x41E0000000000000
#: The bits of 0.5, whose unit in the last place is 2⁻⁵³: ``((z >> 11) & 0xFFFFFFFF) | UNIT_LO`` is 0.5 + l·2⁻⁵³.
UNIT_LO = 0x3FE0000000000000
#: What the two exponents add: 2³¹ + 0.5.
UNIT_OFFSET = 2.0**31 + 0.5

#: The lines :func:`unit_source`'s exponent form needs besides :data:`KERNEL_CONSTANTS` (:mod:`mjws.jit.bits`).
UNIT_BITS_CONSTANTS = [
    "from mjws.jit.bits import as_double",
    "S43 = np.uint64(43)",
    "LO32 = np.uint64(0xFFFFFFFF)",
    f"UNIT_HI = np.uint64({UNIT_HI:#x})",
    f"UNIT_LO = np.uint64({UNIT_LO:#x})",
    f"UNIT_OFFSET = {UNIT_OFFSET!r}",
]


def kernel_constants(bits: bool | None = None) -> list[str]:
    """The module-level lines a kernel drawing from the streams needs: :data:`KERNEL_CONSTANTS`, and with ``bits``
    (default: :func:`mjws.jit.vectors.lane_conversions`) those of :func:`unit_source`'s exponent form."""
    return KERNEL_CONSTANTS + (UNIT_BITS_CONSTANTS if _bits(bits) else [])


def unit_source(z: str = "z", bits: bool | None = None) -> str:
    """Kernel source of the ``[0, 1)`` double ``(z >> 11)·2⁻⁵³`` from the 64-bit value ``z``: converted, or with
    ``bits`` (default: :func:`mjws.jit.vectors.lane_conversions`, where the conversion goes lane by lane) made of
    its bits under two exponents, the same double (:mod:`mjws.jit.bits`; needs :func:`kernel_constants`' lines)."""
    if _bits(bits):
        return f"(as_double(({z} >> S43) | UNIT_HI) - UNIT_OFFSET + as_double((({z} >> S11) & LO32) | UNIT_LO))"
    return f"(float({z} >> S11) * INV53)"


def _bits(bits: bool | None) -> bool:
    if bits is None:
        from mjws.jit.vectors import lane_conversions

        return lane_conversions()
    return bits
