"""What every comparison picture shares: one colour, line style and marker per arm, and the common origin.

The colours are Okabe and Ito's colour-blind-safe set, ordered so that neighbours differ in lightness; each
arm also has its own dash pattern and marker, so the pictures read in grey print too. Every arm is drawn
with its mounting point at the origin (``align="mount"``), or its shoulder at home (``"shoulder"``).
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mjws._types import ArrayF
from mjws.core.io import atomic_write_bytes
from mjws.kinematics.references import references

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from mjws.kinematics.robot import Robot

__all__ = ["Style", "origin_label", "save", "shoulder_home", "style"]

_COLOURS = ("#0072B2", "#E69F00", "#000000", "#CC79A7", "#009E73", "#D55E00", "#56B4E9", "#999999")
_DASHES: tuple[Any, ...] = ("-", (0, (6, 2)), (0, (1, 1.5)), (0, (6, 2, 1, 2)), (0, (3, 1, 1, 1, 1, 1)),
                            (0, (10, 3)), (0, (2, 3)), (0, (8, 2, 2, 2, 2, 2)))  # fmt: skip
_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")


@dataclass(frozen=True)
class Style:
    """One arm's look: ``color``, ``linestyle`` (a matplotlib dash spec) and ``marker``."""

    color: str
    linestyle: Any
    marker: str

    def line(self) -> dict[str, Any]:
        """Keyword arguments of ``Axes.plot`` for this arm's lines."""
        return {"color": self.color, "linestyle": self.linestyle, "lw": 1.8}


def style(i: int) -> Style:
    """The look of the ``i``-th arm (cycling after eight)."""
    return Style(_COLOURS[i % len(_COLOURS)], _DASHES[i % len(_DASHES)], _MARKERS[i % len(_MARKERS)])


def shoulder_home(robot: Robot) -> ArrayF:
    """``(3,)`` the shoulder (:mod:`mjws.kinematics.references`) with the arm at home, mounting frame [m]."""
    return np.asarray(references(robot).shoulder(robot, robot.home)[0], dtype=np.float64)


def origin_label(align: str) -> str:
    """What sits at the origin of the pictures, in words."""
    return "each arm's mounting point at (0, 0)" if align == "mount" else "each arm's shoulder (at home) at (0, 0)"


def save(fig: Figure, path: Path, formats: tuple[str, ...] = ("png",)) -> list[Path]:
    """Writes ``fig`` as ``path`` with each suffix of ``formats``, atomically; returns the paths."""
    out = []
    for fmt in formats:
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, dpi=150)
        out.append(atomic_write_bytes(path.with_suffix(f".{fmt}"), buf.getvalue()))
    return out
