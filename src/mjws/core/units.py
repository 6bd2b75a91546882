"""Length and angle units of spec files, and their conversion to SI (metres, radians)."""

from __future__ import annotations

import math

__all__ = ["ANGLE_UNITS", "LENGTH_UNITS", "from_si", "to_si"]

# Units per SI unit. Conversion divides (``43 cm / 100`` is exactly ``0.43``) and uses
# math.radians for degrees, so that round values in a spec stay round in SI.
LENGTH_UNITS = {"m": 1.0, "cm": 100.0, "mm": 1000.0}
ANGLE_UNITS = {"rad": 1.0, "deg": 180.0 / math.pi}


def to_si(value: float, unit: str) -> float:
    """``value`` in ``unit`` (a key of LENGTH_UNITS or ANGLE_UNITS) in metres or radians."""
    if unit == "deg":
        return math.radians(value)
    return value / (LENGTH_UNITS.get(unit) or ANGLE_UNITS[unit])


def from_si(value: float, unit: str) -> float:
    """The inverse of :func:`to_si`."""
    if unit == "deg":
        return math.degrees(value)
    return value * (LENGTH_UNITS.get(unit) or ANGLE_UNITS[unit])
