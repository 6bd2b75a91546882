"""The dexterity maps side by side, and the tasks over each arm's base.

* ``compare_index.png`` — the reachability index along the horizontal line through each arm's shoulder
  (at home): the row of the map's cross-section through joint 1's axis
  (:func:`~mjws.pictures.dexterity_plots.section`) that holds the shoulder, against the horizontal distance
  from the common origin;
* ``compare_hist.png`` — how the reachable volume divides over the index: the volume of the reached cells
  (rings or voxels, :meth:`~mjws.dexterity.map.DexterityMap.cell_volumes`) per index bin, as a share of the
  arm's reachable volume (arms of different sizes on one axis);
* ``compare_tasks.png`` — with tasks, a panel per arm on one scale: the envelope's outline from above at the
  arm's best base (:mod:`mjws.placement`), the base and its yaw, the tasks (filled: reached, open: not).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from mjws._types import ArrayF
from mjws.comparison.styles import origin_label, shoulder_home, style
from mjws.pictures.datasheet import top_outline
from mjws.pictures.dexterity_plots import section

if TYPE_CHECKING:
    from mjws.comparison.arms import ArmResult
    from mjws.dexterity.map import DexterityMap

__all__ = ["index_profile", "plot_hist", "plot_index", "plot_tasks"]

_BINS = 20


def _map_coordinates(m: DexterityMap, p: ArrayF) -> tuple[float, float]:
    """A mounting-frame point's (horizontal, vertical) coordinates in :func:`section`'s image [m]."""
    if m.symmetry == "revolution":
        ax = np.asarray(m.axis)
        return float(p @ ax[6:9]), float(p @ ax[3:6])
    return float(p[0]), float(p[2])


def index_profile(m: DexterityMap, point: ArrayF) -> tuple[ArrayF, ArrayF]:
    """The reachability index along the horizontal row of the map's cross-section holding ``point`` (mounting
    frame [m]): ``(h, index)``, ``h`` the cell centres' horizontal coordinates [m] (NaN index: not reached)."""
    reached = m.hits.reshape(m.cell_shape) > 0
    image, (h0, h1, v0, _) = section(m, np.where(reached, m.index(), np.nan))
    _, v = _map_coordinates(m, point)
    row = int(np.clip(math.floor((v - v0) / m.voxel_m), 0, image.shape[0] - 1))
    h = h0 + (np.arange(image.shape[1]) + 0.5) * (h1 - h0) / image.shape[1]
    return h, image[row]


def plot_index(arms: list[ArmResult], align: str = "mount") -> Figure:
    """The index along the horizontal through each shoulder, one line per arm."""
    fig = Figure(figsize=(9.0, 5.0), layout="constrained")
    ax = fig.subplots()
    for i, arm in enumerate(arms):
        s, m = style(i), arm.dexterity
        sh = shoulder_home(arm.robot)
        h, idx = index_profile(m, sh)
        zero = _map_coordinates(m, sh if align == "shoulder" else np.zeros(3))[0]
        ax.plot(h - zero, idx, **s.line(), marker=s.marker, ms=3.5, markevery=3, label=arm.robot.name)
    ax.set_xlabel("horizontal distance along the section (m)")
    ax.set_ylabel("reachability index")
    ax.set_ylim(0.0, 1.02)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.axvline(0.0, color="grey", lw=0.5)
    ax.legend(fontsize=9, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=min(len(arms), 5), frameon=False)
    ax.set_title("Reachability index along the horizontal line through each shoulder (arm at home)\n"
                 f"section through joint 1's axis; {origin_label(align)}", fontsize=10)  # fmt: skip
    return fig


def plot_hist(arms: list[ArmResult]) -> Figure:
    """The reachable volume per index bin, one step line per arm."""
    fig = Figure(figsize=(9.0, 5.0), layout="constrained")
    ax = fig.subplots()
    edges = np.linspace(0.0, 1.0, _BINS + 1)
    for i, arm in enumerate(arms):
        m, s = arm.dexterity, style(i)
        reached = m.hits.reshape(m.cell_shape) > 0
        vol, _ = np.histogram(m.index()[reached], bins=edges, weights=m.cell_volumes()[reached])
        total = float(vol.sum())
        ax.stairs(vol / total if total > 0 else vol, edges, **s.line(), label=f"{arm.robot.name} ({total:.2f} m³)")
    ax.set_xlabel("reachability index (fraction of direction × roll cells reached)")
    ax.set_ylabel(f"share of the arm's reachable volume per {1 / _BINS:g} of index")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(fontsize=9, loc="upper left", title="arm (reachable volume)", title_fontsize=9)
    ax.set_title("How each arm's reachable volume divides over the reachability index (cells weighted by volume)",
                 fontsize=10)  # fmt: skip
    return fig


def plot_tasks(arms: list[ArmResult]) -> Figure:
    """A panel per arm: its envelope from above at its best base, the tasks; shared axes (one scale)."""
    n = len(arms)
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    fig = Figure(figsize=(4.2 * cols, 4.4 * rows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, sharex=True, sharey=True, squeeze=False)).ravel()
    for i, arm in enumerate(arms):
        ax, s, p = axes[i], style(i), arm.placement
        assert p is not None  # write_pictures draws this only for placed arms
        x, y, _, yaw = (float(v) for v in p.base)
        R = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
        for line in top_outline(arm.workspace, arm.envelope) if arm.envelope is not None else []:
            xy = line @ R.T + (x, y)
            ax.plot(xy[:, 0], xy[:, 1], **s.line())
        ax.plot([x], [y], marker=s.marker, color=s.color, ms=8, ls="none", label="base")
        ax.annotate("", xy=(x + 0.15 * math.cos(yaw), y + 0.15 * math.sin(yaw)), xytext=(x, y),
                    arrowprops={"arrowstyle": "->", "color": s.color, "lw": 1.5})  # fmt: skip
        t = p.tasks.poses[:, :3, 3]
        ax.plot(t[p.reached, 0], t[p.reached, 1], "o", color="black", ms=4, ls="none", label="task reached")
        ax.plot(t[~p.reached, 0], t[~p.reached, 1], "o", mfc="white", mec="black", ms=5, ls="none",
                label="task not reached")  # fmt: skip
        b = p.best
        ax.set_title(f"{arm.robot.name}: {b['reached']}/{b['tasks']} tasks ({100 * b['coverage']:.0f} %)", fontsize=10)
        ax.set_aspect("equal")
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.set_xlabel("world x (m)")
        ax.set_ylabel("world y (m)")
        ax.legend(fontsize=7, loc="best")
    for ax in axes[n:]:
        ax.set_visible(False)
    fig.suptitle("Tasks over each arm's best base (envelope from above at the base), one scale", fontsize=11)
    return fig
