"""The vector width of mjws's kernels, applied before numba is first imported; numba, imported through here.

numba reads the CPU features it compiles for once, when it is imported, and on a CPU with AVX-512 LLVM's own
tuning prefers 256-bit vectors there. mjws's workspace and dexterity kernels were faster with 512-bit vectors
on both AVX-512 CPUs measured when they were quiet (an Intel server CPU and an AMD EPYC Zen 4: the WAM's
workspace kernel 1.33–1.39× on two threads, the Zen 4's WAM map 1.6×; under heavy contention the Zen 4's map was
about a quarter slower instead: docs/performance.md, Vector width), and the numbers do not change (the same
operations in more lanes; ``tests/workspace/test_workspace.py`` compares the bits). So, from 0.3.3,
``MJWS_VECTOR_BITS``:

* unset (the default): 512-bit vectors where the CPU has AVX-512, numba's default elsewhere — unless numba was
  imported before mjws first needed it (by the user's own code): then numba's default, silently;
* ``256``: numba's default (on AVX-512 CPUs, 256-bit vectors);
* ``512``: 512-bit vectors; a warning where the CPU has no AVX-512 or numba was imported first;
* anything else: refused (:class:`~mjws.errors.ArgumentError`).

The setting is ``NUMBA_CPU_FEATURES``: the host's features with LLVM's ``prefer-256-bit`` tuning turned off (the
switch numba's own tests use), set in this process's environment, so the child processes mjws starts compile
for the same CPU (the disk cache's entries are keyed on it). It is process-wide: the user's own numba code in
the same process compiles with it too. A ``NUMBA_CPU_FEATURES`` of the user's own is left as it is.

Every module of mjws that imports numba when it is itself imported does so as ``from mjws.jit.vectors import
numba`` (the others import numba inside functions that run after a kernel has loaded, or in a child given the
parent's width), so the width is applied whichever of mjws's modules is imported first (before 0.3.3, importing
the arm's swept volume, and through it the study, ``compare`` and ``place``, imported numba first, and
``MJWS_VECTOR_BITS=512`` had no effect there).
"""

from __future__ import annotations

import contextlib
import functools
import os
import sys
import warnings

from mjws.errors import ArgumentError, MjwsWarning

__all__ = [
    "configure_vectors",
    "lane_conversions",
    "numba",
    "slow_masked_stores",
    "target",
    "vector_bits",
    "wide_integers",
]

_done = False


def vector_bits() -> str:
    """``MJWS_VECTOR_BITS`` checked: ``""`` (unset: the widest), ``"256"`` or ``"512"``."""
    value = os.environ.get("MJWS_VECTOR_BITS", "").strip()
    if value not in ("", "256", "512"):
        raise ArgumentError(f"MJWS_VECTOR_BITS must be 256 or 512, got {value!r}")
    return value


def configure_vectors() -> None:
    """Applies ``MJWS_VECTOR_BITS`` (see the module doc) once per process, before numba is first imported."""
    global _done
    if _done:
        return
    value = vector_bits()
    _done = True
    if value == "256" or os.environ.get("NUMBA_CPU_FEATURES"):
        return
    if "numba" in sys.modules:
        problem = "numba was imported before mjws compiled its first kernel"
    else:
        import llvmlite.binding as llvm

        features = llvm.get_host_cpu_features()
        if not features.get("avx512f", False):
            problem = "this CPU has no AVX-512"
        else:
            os.environ["NUMBA_CPU_FEATURES"] = features.flatten() + ",-prefer-256-bit"
            return
    if value == "512":  # asked for, and not had: said (left unset, numba's default is no news)
        warnings.warn(f"MJWS_VECTOR_BITS=512 has no effect: {problem}", MjwsWarning, stacklevel=2)


with contextlib.suppress(ArgumentError):  # a bad value is refused where the first kernel loads, in its command
    configure_vectors()
import numba  # noqa: E402 (after the width is applied: numba reads the CPU features at its import)


def target() -> tuple[str, str]:
    """The CPU the kernels are compiled for, as numba has it: LLVM's CPU name and feature string
    (``NUMBA_CPU_NAME`` and ``NUMBA_CPU_FEATURES``, as :func:`configure_vectors` left them, else the host's; an empty
    feature string is no features, not the host's)."""
    import llvmlite.binding as llvm
    from numba.core import config

    features = getattr(config, "CPU_FEATURES", None)
    if features is None:
        features = llvm.get_host_cpu_features().flatten()
    return getattr(config, "CPU_NAME", None) or llvm.get_host_cpu_name(), features


@functools.cache
def wide_integers() -> bool:
    """Whether the CPU the kernels are compiled for converts doubles to 64-bit integers, and multiplies and compares
    those, in vectors (AVX-512DQ's ``vcvttpd2qq``, ``vpmullq``, ``vpminsq``): without, LLVM converts each lane alone,
    so the workspace kernel keeps its indices in floats there, except where its stores are plain (AMD before Zen 4:
    :func:`mjws.workspace.kernel.default_floats`, measured).
    Read from numba's :func:`target`."""
    return "+avx512dq" in target()[1].split(",")


# AMD's cores before Zen 4 run AVX's masked stores (vmaskmovpd, vpmaskmovq) as microcode: 42 µops at one per 12
# cycles on Zen 2 and Zen 3 (uops.info); Intel's run them in 3 µops, and AVX-512 masks stores natively.
_SLOW_MASKED_STORE_CPUS = ("znver1", "znver2", "znver3", "bdver", "btver")


@functools.cache
def slow_masked_stores() -> bool:
    """Whether the CPU the kernels are compiled for is one whose AVX masked stores are slow (AMD before Zen 4, no
    AVX-512): the workspace kernel then stores its lanes so that LLVM makes none
    (:func:`mjws.workspace.kernel.workspace_source`). From numba's :func:`target` CPU name. Both are read once per
    process (numba reads its target once too)."""
    return not wide_integers() and target()[0].startswith(_SLOW_MASKED_STORE_CPUS)


@functools.cache
def lane_conversions() -> bool:
    """Whether the CPU the kernels are compiled for is an x86 one without AVX-512DQ, which converts 64-bit integers
    to doubles one lane at a time: the draws then build their unit doubles from the bits instead
    (:func:`mjws.jit.streams.unit_source`, :mod:`mjws.jit.bits`; the same doubles). ARM's NEON converts them in
    vectors."""
    features = target()[1].split(",")
    return "+sse2" in features and "+avx512dq" not in features
