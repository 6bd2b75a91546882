"""The paper's four workspace views as matplotlib figures, and a density cross-section.

Views (:mod:`mjws.core.views`, as MATLAB's ``view`` in the paper): ``iso`` (MATLAB azimuth −37.5°,
elevation 30°), ``top`` (X-Y), ``side_xz`` (X-Z) and ``side_yz`` (Y-Z). Points are the workspace's
plotting subsample, rasterised, coloured by the local sample density (log10 of the hits
in their voxel: the thin outer shell is where uniform sampling is sparse); the arm at
``home`` is drawn as its DH skeleton. Axes in metres, in the mounting frame, equal aspect.

Figures are :class:`matplotlib.figure.Figure` objects drawn without pyplot, so no backend
is chosen or changed (a notebook keeps its own).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from mjws._types import ArrayF
from mjws.core.io import atomic_write_bytes
from mjws.core.views import VIEWS
from mjws.kinematics.robot import Robot
from mjws.workspace.result import Workspace

__all__ = ["figure_png", "plot_frame_comparison", "plot_section", "plot_views", "point_density", "skeleton"]

_LABEL = "xyz"


def skeleton(robot: Robot, q: ArrayF | None = None) -> ArrayF:
    """``(n + 3, 3)`` polyline: mount, DH frames 0…n and the tool, at ``q`` (default home)."""
    q = robot.home if q is None else q
    frames = [robot.fk_reference(q, frame=k)[:3, 3] for k in range(robot.n_joints + 1)]
    return np.array([np.zeros(3), *frames, robot.fk_reference(q)[:3, 3]])


def point_density(ws: Workspace) -> ArrayF:
    """log10 of the hit count of each subsample point's voxel."""
    if not len(ws.points):
        return np.zeros(0)
    idx = np.floor((ws.points - np.asarray(ws.grid_origin_m)) / ws.voxel_m).astype(np.int64)
    idx = np.clip(idx, 0, np.asarray(ws.grid.shape) - 1)  # as the kernel clamps
    return np.log10(np.maximum(ws.grid[idx[:, 0], idx[:, 1], idx[:, 2]], 1).astype(np.float64))


def _limits(robot: Robot, ws: Workspace) -> tuple[ArrayF, float]:
    lo, hi = np.asarray(ws.bbox_min_m), np.asarray(ws.bbox_max_m)
    lo, hi = np.minimum(lo, 0.0), np.maximum(hi, 0.0)  # keep the mount in view
    return (lo + hi) / 2, float((hi - lo).max()) / 2 * 1.08


def _square_axes(ax: Axes, i: int, j: int, centre: ArrayF, half: float) -> None:
    """Equal-aspect axes ``i`` (horizontal) and ``j`` (vertical) around ``centre``, in metres, gridded."""
    ax.set_xlim(centre[i] - half, centre[i] + half)
    ax.set_ylim(centre[j] - half, centre[j] + half)
    ax.set_aspect("equal")
    ax.set_xlabel(f"{_LABEL[i]} (m)")
    ax.set_ylabel(f"{_LABEL[j]} (m)")
    ax.grid(True, lw=0.3, alpha=0.5)


def figure_png(fig: Figure) -> bytes:
    """The figure as PNG bytes (100 dpi)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    return buf.getvalue()


def plot_views(robot: Robot, ws: Workspace, out_dir: str | Path, *, size_px: int = 900) -> list[Path]:
    """Writes ``{iso,top,side_xz,side_yz}.png`` (``size_px`` square) into ``out_dir``; returns the paths."""
    out = Path(out_dir)
    pts = ws.points
    dens = point_density(ws)
    norm = Normalize(vmin=0.0, vmax=max(float(dens.max()) if len(dens) else 1.0, 1e-9))
    centre, half = _limits(robot, ws)
    arm = skeleton(robot)
    frame = "flange" if ws.frame is None else f"DH frame {ws.frame}"
    written = []
    for view in VIEWS.values():
        inches = size_px / 100
        fig = Figure(figsize=(inches, inches), layout="constrained")
        if view.axes is None:
            ax = fig.add_subplot(projection="3d")
            ax.view_init(elev=view.elevation_deg, azim=view.azimuth_deg)  # iso: MATLAB's view(3)
            sc = ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], c=dens, s=0.6, cmap="viridis", norm=norm, alpha=0.5,
                            linewidths=0, rasterized=True, depthshade=False)  # fmt: skip
            ax.plot(*arm.T, "-o", color="crimson", lw=3, ms=4, label="arm at home (DH skeleton)")
            for axis, (lo, hi) in zip("xyz", zip(centre - half, centre + half, strict=True), strict=True):
                getattr(ax, f"set_{axis}lim")(lo, hi)
                getattr(ax, f"set_{axis}label")(f"{axis} (m)")
            ax.set_box_aspect((1, 1, 1))
        else:
            i, j = view.axes
            ax = fig.add_subplot()
            order = np.argsort(pts[:, 3 - i - j]) if view.name == "top" else np.arange(len(pts))
            sc = ax.scatter(pts[order, i], pts[order, j], c=dens[order], s=0.6, cmap="viridis", norm=norm,
                            alpha=0.5, linewidths=0, rasterized=True)  # fmt: skip
            ax.plot(arm[:, i], arm[:, j], "-o", color="crimson", lw=3, ms=4, label="arm at home (DH skeleton)")
            _square_axes(ax, i, j, centre, half)
        ax.legend(loc="upper right", fontsize=9)
        fig.colorbar(sc, ax=ax, shrink=0.6, label="log10 samples in the point's voxel")
        ax.set_title(
            f"{robot.name} workspace of the {frame}, {view.title}\n"
            f"{ws.samples:.3g} samples ({ws.method}), volume {ws.volume_continuum_m3 or 0.0:.3f} m³ "
            f"({ws.volume_m3:.3f} in {ws.voxel_m * 100:g} cm voxels), "
            f"reach {ws.max_reach_m:.3f} m from DH frame 0",
            fontsize=10,
        )
        written.append(atomic_write_bytes(out / f"{view.name}.png", figure_png(fig)))
    return written


def plot_section(robot: Robot, ws: Workspace, out_dir: str | Path, *, size_px: int = 900) -> Path:
    """Writes ``section_xz.png``: the hit density in the voxel layer through DH frame 0's z axis (y = y0)."""
    y0 = robot.base[1, 3]
    iy = int(np.clip(np.floor((y0 - ws.grid_origin_m[1]) / ws.voxel_m), 0, ws.grid.shape[1] - 1))
    layer = ws.grid[:, iy, :].T.astype(np.float64)
    inches = size_px / 100
    fig = Figure(figsize=(inches, inches * 0.85), layout="constrained")
    ax = fig.subplots()
    x0, z0 = ws.grid_origin_m[0], ws.grid_origin_m[2]
    extent = (x0, x0 + layer.shape[1] * ws.voxel_m, z0, z0 + layer.shape[0] * ws.voxel_m)
    shown = np.ma.masked_equal(layer, 0)
    im = ax.imshow(np.ma.log10(shown), origin="lower", extent=extent, cmap="magma", interpolation="nearest")
    arm = skeleton(robot)
    ax.plot(arm[:, 0], arm[:, 2], "-o", color="deepskyblue", lw=2, ms=3, label="arm at home")
    ax.set_aspect("equal")
    centre, half = _limits(robot, ws)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[2] - half, centre[2] + half)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.legend(loc="upper right", fontsize=9)
    fig.colorbar(im, ax=ax, shrink=0.7, label="log10 samples per voxel")
    ax.set_title(
        f"{robot.name}: sample density in the voxel layer y = {y0:.3f} m (through the base axis)\n"
        f"white: never reached in {ws.samples:.3g} samples",
        fontsize=10,
    )
    return atomic_write_bytes(Path(out_dir) / "section_xz.png", figure_png(fig))


def plot_frame_comparison(
    robot: Robot, flange: Workspace, other: Workspace, out_path: str | Path, *, size_px: int = 1400
) -> Path:
    """Side by side, X-Z and X-Y: the flange workspace and that of another DH frame (the paper's ``A1⋯A5``)."""
    inches = size_px / 100
    fig = Figure(figsize=(inches, inches), layout="constrained")
    axes = fig.subplots(2, 2)
    centre, half = _limits(robot, flange)
    arm = skeleton(robot)
    for col, ws in enumerate((flange, other)):
        what = "flange (mjws default)" if ws.frame is None else f"DH frame {ws.frame} (the paper's plot)"
        for row, (i, j) in enumerate(((0, 2), (0, 1))):
            ax = axes[row, col]
            ax.scatter(ws.points[:, i], ws.points[:, j], s=0.4, c="tab:blue" if col == 0 else "tab:orange",
                       alpha=0.35, linewidths=0, rasterized=True)  # fmt: skip
            ax.plot(arm[:, i], arm[:, j], "-o", color="crimson", lw=2.5, ms=3)
            _square_axes(ax, i, j, centre, half)
            ax.set_title(
                f"{what}, {'X-Z' if row == 0 else 'X-Y'}\n"
                f"reach {ws.max_reach_m:.4f} m from DH frame 0, voxel volume {ws.volume_m3:.3f} m³",
                fontsize=10,
            )
    fig.suptitle(
        f"{robot.name}: the workspace the paper plotted against the flange's ({flange.samples:.3g} samples each)"
    )
    return atomic_write_bytes(out_path, figure_png(fig))
