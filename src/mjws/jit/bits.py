"""Reinterpreting a 64-bit integer's bits as a double, for the generated kernels (a numba intrinsic).

The draw turns a 64-bit hash ``z`` into the unit double ``(z >> 11)·2⁻⁵³`` (:func:`mjws.jit.streams.unit_source`).
Without AVX-512DQ an x86 CPU has no vector conversion from 64-bit integers, so LLVM converts each lane alone: an
extract, a scalar ``cvtsi2sd`` and an insert per lane, 12 of the draw loop's instructions per joint and 4 samples.
Written with the exponent trick instead, the same double comes out of integer and float instructions that all
vectorise: with ``v = z >> 11 = h·2³² + l`` (``h < 2²¹``, ``l < 2³²``), the doubles with the bits of ``h`` under the
exponent of 2³¹ and of ``l`` under that of 0.5 are ``2³¹ + h·2⁻²¹`` and ``0.5 + l·2⁻⁵³``; subtracting ``2³¹ + 0.5``
from the first is exact (an integer multiple of 2⁻²¹ below 1 in magnitude), and adding the second gives
``h·2⁻²¹ + l·2⁻⁵³ = v·2⁻⁵³``, exact as well (below 1, a multiple of 2⁻⁵³) — the bits of ``float(v) * 2⁻⁵³``, for
every ``z`` (``tests/jit/test_bits.py`` compares both forms compiled, over edge cases and 10⁶ random values). The
constants are :data:`mjws.jit.streams.UNIT_HI`, :data:`~mjws.jit.streams.UNIT_LO` and
:data:`~mjws.jit.streams.UNIT_OFFSET`. This module imports numba: only the generated kernels import it, after
:func:`mjws.jit.vectors.configure_vectors`.

A change to this module would change the kernels' machine code without changing their source: bump
:data:`mjws.jit.kernels.KERNEL_VERSION` with it (every source's header carries it, and the caches are keyed on the
source).
"""

from __future__ import annotations

from typing import Any

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

__all__ = ["as_double"]


@intrinsic
def as_double(typingctx: Any, x: Any) -> Any:  # pragma: no cover - compiled by numba, run in the kernels
    """The double whose IEEE 754 bits are the 64-bit integer ``x`` (an LLVM ``bitcast``: no instruction)."""
    if not isinstance(x, types.Integer) or getattr(x, "bitwidth", 0) != 64:
        return None

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(x), codegen
