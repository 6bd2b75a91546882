"""The envelopes overlaid: side sections (``compare_side.png`` and ``.svg``) and top outlines (``compare_top.png``).

The outlines are the data sheet's (:func:`~mjws.pictures.datasheet.side_section`,
:func:`~mjws.pictures.datasheet.top_outline`: the envelope mesh of :mod:`mjws.workspace.envelope` cut by the
vertical plane through joint 1's axis and the arm at home, and its shadow from above), shifted so that every
arm's mounting point (or shoulder) sits at the origin, all on one scale in millimetres. :func:`write_pictures`
writes these and the dexterity pictures of :mod:`mjws.comparison.profiles`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from mjws.comparison.profiles import plot_hist, plot_index, plot_tasks
from mjws.comparison.styles import origin_label, save, shoulder_home, style
from mjws.pictures.datasheet import side_coordinates, side_section, top_outline

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from mjws.comparison.arms import ArmResult

__all__ = ["plot_side", "plot_top", "write_pictures"]


def _finish(ax: Axes, fig: Figure, xlabel: str, ylabel: str, title: str, arms: int) -> None:
    ax.set_aspect("equal")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=min(arms, 3), fontsize=9, frameon=False)


def plot_side(arms: list[ArmResult], align: str = "mount") -> Figure:
    """The envelopes' side sections overlaid, [mm]; each arm's shoulder marked (its mount, aligned by shoulder)."""
    fig = Figure(figsize=(9.0, 8.5), layout="constrained")
    ax = fig.subplots()
    for i, arm in enumerate(arms):
        s, robot = style(i), arm.robot
        mount, shoulder = side_coordinates(robot, np.vstack([np.zeros(3), shoulder_home(robot)]))
        zero, other, what = (mount, shoulder, "shoulder") if align == "mount" else (shoulder, mount, "mount")
        lines = side_section(robot, arm.envelope) if arm.envelope is not None else []
        for line in lines:
            hv = (line - zero) * 1000
            ax.plot(hv[:, 0], hv[:, 1], **s.line())
        ax.plot(*((other - zero) * 1000), marker=s.marker, color=s.color, ms=7, ls="none")
        ax.plot([], [], **s.line(), marker=s.marker, ms=7,
                label=f"{robot.name} (marker: its {what})" if lines else f"{robot.name} (no envelope)")  # fmt: skip
    ax.plot([0], [0], "+", color="black", ms=14, mew=1.5)
    ax.axhline(0.0, color="grey", lw=0.5)
    ax.axvline(0.0, color="grey", lw=0.5)
    _finish(ax, fig, "horizontal, in the plane through joint 1's axis and the arm at home (mm)",
            "height (mm, up the mounting frame's z)",
            f"Work envelopes, side sections through joint 1's axis, one scale\n{origin_label(align)} (+)",
            len(arms))  # fmt: skip
    return fig


def plot_top(arms: list[ArmResult], align: str = "mount") -> Figure:
    """The envelopes' outlines from above overlaid, [mm] in each arm's mounting frame."""
    fig = Figure(figsize=(9.0, 8.5), layout="constrained")
    ax = fig.subplots()
    for i, arm in enumerate(arms):
        s, robot = style(i), arm.robot
        zero = np.zeros(2) if align == "mount" else shoulder_home(robot)[:2]
        lines = top_outline(arm.workspace, arm.envelope) if arm.envelope is not None else []
        for k, line in enumerate(lines):
            xy = (line - zero) * 1000
            ax.plot(xy[:, 0], xy[:, 1], **s.line(), label=robot.name if k == 0 else None)
        if not lines:
            ax.plot([], [], **s.line(), label=f"{robot.name} (no envelope)")
    ax.plot([0], [0], "+", color="black", ms=14, mew=1.5)
    _finish(ax, fig, "x (mm, each arm's mounting frame)", "y (mm)",
            f"Work envelopes from above, one scale\n{origin_label(align)} (+)", len(arms))  # fmt: skip
    return fig


def write_pictures(arms: list[ArmResult], out_dir: str | Path, *, align: str = "mount") -> list[Path]:
    """Writes ``compare_side.png`` and ``.svg``, ``compare_top.png``, ``compare_index.png``, ``compare_hist.png``
    and, where the arms were placed for tasks, ``compare_tasks.png`` into ``out_dir``; returns the paths."""
    out = Path(out_dir)
    files = save(plot_side(arms, align), out / "compare_side.png", ("png", "svg"))
    files += save(plot_top(arms, align), out / "compare_top.png")
    files += save(plot_index(arms, align), out / "compare_index.png")
    files += save(plot_hist(arms), out / "compare_hist.png")
    if all(a.placement is not None for a in arms):
        files += save(plot_tasks(arms), out / "compare_tasks.png")
    return files
