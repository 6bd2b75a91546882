"""The bounds mjws accepts, stated once, and the argument checks every entry point shares.

A spec or a :class:`~mjws.kinematics.robot.Robot` outside these bounds is refused when it is made, so
that nothing downstream (the kernels, the voxel grid, MuJoCo) ever sees a number it cannot
handle; a library argument outside them raises :class:`~mjws.errors.ArgumentError` (a wrong
value) or :class:`~mjws.errors.ArgumentTypeError` (a wrong type), naming the argument. The
README's "Limits" lists the same numbers.
"""

from __future__ import annotations

import math
import numbers
import os
from typing import Any

from mjws.errors import ArgumentError, ArgumentTypeError

__all__ = [
    "MAX_ABS_Q",
    "MAX_ANGLE_RAD",
    "MAX_CHECK_SAMPLES",
    "MAX_EXPRESSION_DEPTH",
    "MAX_EXTENDS_DEPTH",
    "MAX_GAIN",
    "MAX_INERTIA",
    "MAX_LENGTH_M",
    "MAX_MASS_KG",
    "MAX_MEMORY_BYTES",
    "MAX_REVOLUTE_SPAN_RAD",
    "MAX_ROWS",
    "MAX_SAMPLES",
    "MAX_SEED",
    "MAX_SPEC_BYTES",
    "MAX_TARGETS",
    "MAX_THREADS",
    "MIN_INERTIA",
    "MIN_MASS_KG",
    "MIN_REACH_M",
    "available_memory",
    "check_count",
    "check_int",
    "check_length",
    "check_memory",
    "check_positive",
    "check_seed",
    "memory_budget",
]

MAX_LENGTH_M = 1000.0  # any link length, offset, slide travel, base or tool translation [m]
MIN_REACH_M = 1e-3  # the sum of the link lengths: a zero-length arm has no workspace
MAX_ANGLE_RAD = 4 * math.pi  # any fixed angle (alpha, theta, offset, rpy) and any revolute limit [rad]
MAX_REVOLUTE_SPAN_RAD = 4 * math.pi  # two turns; wider is "continuous"
MAX_ROWS = 32  # DH rows ([[joint]] tables, fixed ones included)
MIN_MASS_KG, MAX_MASS_KG = 1e-6, 1e6  # a link's or the robot's mass
MIN_INERTIA, MAX_INERTIA = 1e-12, 1e6  # eigenvalues of a link's inertia [kg m^2]
MAX_GAIN = 1e9  # kp, kd, effort
MAX_ABS_Q = 1000.0  # |q| given to fk / jacobian [rad or m]: the kernels' range reduction stays exact to 1e-13
MAX_EXPRESSION_DEPTH = 32  # nested parentheses in an expression string
MAX_EXTENDS_DEPTH = 16  # specs in an `extends` chain
MAX_SPEC_BYTES = 1 << 20  # a spec file
MAX_SEED = (1 << 64) - 1  # seeds are 64-bit: the streams' key is a function of seed mod 2^64
MAX_SAMPLES = 1 << 40  # ~1.1e12: about 3 h at 1e8 samples/s, far inside the counter range (2^64 / dof)
MAX_CHECK_SAMPLES = 10_000_000  # cross-check configurations (held in memory: 80 B per joint each)
MAX_TARGETS = 1000  # stepped cross-check targets (each is hold_s of simulated time)
MAX_THREADS = 256  # MJWS_NUM_THREADS / NUMBA_NUM_THREADS
MAX_MEMORY_BYTES = 16 << 30  # the most one sampling run allocates, whatever the machine (MJWS_MAX_MEMORY)


def _is_int(value: Any) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def check_int(value: Any, name: str, *, low: int = 0, high: int | None = None, phrase: str | None = None) -> int:
    """``value`` as an ``int`` in ``[low, high]``; bools, floats (even ``1.0``) and strings are refused.

    Raises:
        ArgumentTypeError: Not an integer.
        ArgumentError: Outside the range (the message names ``name`` and the range).
    """
    what = phrase or f"an integer >= {low}"
    if high is not None:
        what += f" and <= {high}"
    if not _is_int(value):
        raise ArgumentTypeError(f"{name} must be {what}, got {value!r}")
    v = int(value)
    if v < low or (high is not None and v > high):
        raise ArgumentError(f"{name} must be {what}, got {v!r}")
    return v


def check_count(value: Any, name: str = "samples", *, high: int = MAX_SAMPLES, low: int = 1) -> int:
    """A count (samples, targets): an integer in ``[low, high]``."""
    return check_int(value, name, low=low, high=high, phrase="a positive integer" if low == 1 else None)


def check_seed(value: Any, name: str = "seed") -> int:
    """A seed: an integer in ``[0, 2**64)``."""
    return check_int(value, name, low=0, high=MAX_SEED, phrase="an integer in [0, 2**64)")


def check_positive(value: Any, name: str, *, high: float | None = None, unit: str = "") -> float:
    """A finite number ``> 0`` (and ``<= high``); bools are refused."""
    what = f"a positive {unit or 'number'}" + ("" if high is None else f" <= {high:g}")
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ArgumentTypeError(f"{name} must be {what}, got {value!r}")
    v = float(value)
    if not (math.isfinite(v) and v > 0) or (high is not None and v > high):
        raise ArgumentError(f"{name} must be {what}, got {value!r}")
    return v


def check_length(value: float, name: str) -> None:
    """Raises :class:`ValueError` (the caller adds where) unless ``|value| <= MAX_LENGTH_M``."""
    if not abs(value) <= MAX_LENGTH_M:
        raise ValueError(f"{name} {value!r} m is beyond the {MAX_LENGTH_M:g} m bound on lengths")


def available_memory() -> int | None:
    """Bytes the system could give this process now (``MemAvailable``), or ``None`` where unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return None


def memory_budget() -> tuple[int, str]:
    """The bytes one run may allocate, and why: ``MJWS_MAX_MEMORY`` (default 16 GiB) or 80 % of what is free."""
    text = os.environ.get("MJWS_MAX_MEMORY", "")
    budget, why = MAX_MEMORY_BYTES, f"the {MAX_MEMORY_BYTES / 2**30:.0f} GiB bound (MJWS_MAX_MEMORY)"
    if text:
        try:
            budget = int(float(text))
        except ValueError:
            raise ArgumentError(f"MJWS_MAX_MEMORY must be a number of bytes, got {text!r}") from None
        why = f"MJWS_MAX_MEMORY={text}"
    free = available_memory()
    if free is not None and 0.8 * free < budget:
        budget, why = int(0.8 * free), f"80 % of the {free / 2**30:.1f} GiB of memory available"
    return budget, why


def check_memory(need: int, what: str, hint: str, cap: tuple[int, str] | None = None) -> None:
    """Raises :class:`ArgumentError` before any allocation when ``need`` bytes exceed the budget.

    Args:
        need: Every buffer the run will hold at once [bytes].
        what: What needs it, with its breakdown (``"8 threads × 1.2e8 voxels × 8 B"``).
        hint: What to change.
        cap: A tighter bound of the caller's own, and its name, where it is below the budget.
    """
    budget, why = memory_budget()
    if cap is not None and cap[0] < budget:
        budget, why = cap
    if need > budget:
        size = f"{need / 2**30:.1f} GiB" if need >= 2**30 else f"{need / 2**20:.0f} MiB"
        raise ArgumentError(f"{what} needs {size}, more than {why}: {hint}")
