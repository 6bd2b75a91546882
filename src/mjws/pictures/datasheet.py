"""The data-sheet drawing of the work envelope: a side and a top view with dimensions in mm.

Drawn the way robot vendors draw them: the side view is the envelope's section by the vertical plane
through joint 1's axis and the arm at home (the mesh of :mod:`mjws.workspace.envelope` cut by that plane), the
top view the envelope's outline seen from above (the occupancy projected along the axis, contoured at
the mesh's level); the arm at home is drawn in both. Dimensions, each taken from the workspace's
metrics (:func:`dimensions`, compared with them in ``tests/test_datasheet.py``): the maximum reach from
the shoulder, the reach above and below the shoulder (the envelope's extremes along the axis), the
largest distance from joint 1's axis, the inner dead zone (the cylinder about joint 1's axis that no
sample entered) and joint 1's range sector. With the whole arm's swept volume (:mod:`mjws.workspace.arm`)
both views also outline the restricted space (dashed: the space the arm and tool can occupy, an outer
bound) with its largest distance from the shoulder and from joint 1's axis (:func:`arm_dimensions`). Each
view is written as PNG, SVG and PDF.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Arc, Circle

from mjws._types import ArrayF
from mjws.core.io import atomic_write_bytes
from mjws.kinematics.references import references
from mjws.pictures.plots import skeleton

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from mjws.kinematics.robot import Robot
    from mjws.workspace.envelope import Envelope
    from mjws.workspace.result import Workspace

__all__ = ["arm_dimensions", "dimensions", "draw_datasheet", "side_coordinates", "side_section", "top_outline"]

_INK, _FILL, _DIM, _ARM = "#1f2d3d", "#cfe0f3", "#b03a2e", "#6a3d9a"
_BOX = {"facecolor": "white", "edgecolor": "none", "pad": 1.0}  # a dimension's label, legible over the lines


def _up(robot: Robot) -> float:
    """-1 where joint 1's axis points down the mounting z, else +1: the drawings' height runs up."""
    return -1.0 if references(robot).axis_dir[2] < 0 else 1.0


def _plane(robot: Robot) -> tuple[ArrayF, ArrayF, ArrayF, ArrayF]:
    """Joint 1's axis point ``c`` and its direction ``a`` turned to point up the mounting z (the Gen3's axis
    points down: its drawings would hang upside down); ``e1``: the horizontal direction of the arm at home
    (mounting x when the tool is on the axis); ``e2 = a × e1``."""
    ref = references(robot)
    c, a = ref.axis_point, ref.axis_dir * _up(robot)
    d = robot.fk_reference(robot.home)[:3, 3] - c
    h = d - (d @ a) * a
    if np.linalg.norm(h) < 1e-6:
        h = np.array([1.0, 0.0, 0.0]) - a[0] * a
    e1 = h / np.linalg.norm(h)
    return c, a, e1, np.cross(a, e1)


def dimensions(robot: Robot, ws: Workspace) -> dict[str, float]:
    """The drawing's dimensions [mm], from the workspace's metrics and its reference points."""
    c, a, _, _ = _plane(robot)
    shoulder = references(robot).shoulder(robot, robot.home)[0]
    pts = ws.points
    radial = np.linalg.norm((pts - c) - np.outer((pts - c) @ a, a), axis=1)
    # The extremes along the axis: the kernel's bounding box where the axis is the mounting z, else the points'.
    if np.allclose(a, [0.0, 0.0, 1.0], atol=1e-12):
        top, bottom = ws.bbox_max_m[2], ws.bbox_min_m[2]
    else:  # pragma: no cover - every bundled arm turns joint 1 about z
        along = pts @ a
        top, bottom = float(along.max()), float(along.min())
    return {
        "shoulder_reach_mm": 1000.0 * (ws.shoulder_reach_m if ws.shoulder_reach_m is not None else ws.max_reach_m),
        "above_shoulder_mm": 1000.0 * (top - float(shoulder @ a)),
        "below_shoulder_mm": 1000.0 * (float(shoulder @ a) - bottom),
        "horizontal_reach_mm": 1000.0 * (ws.horizontal_reach_m if ws.horizontal_reach_m is not None else 0.0),
        "dead_zone_radius_mm": 1000.0 * float(radial.min()) if len(radial) else 0.0,
        "joint1_range_deg": math.degrees(_joint1_range(robot)),
    }


def arm_dimensions(robot: Robot, arm: Envelope) -> dict[str, float]:
    """The restricted space's largest distance [mm] of any point of the arm's swept volume from the shoulder
    and from joint 1's axis (the vertices of its outer-bound mesh)."""
    c, a, _, _ = _plane(robot)
    shoulder = references(robot).shoulder(robot, robot.home)[0]
    v = arm.vertices
    radial = np.linalg.norm((v - c) - np.outer((v - c) @ a, a), axis=1)
    return {
        "arm_reach_mm": 1000.0 * float(np.linalg.norm(v - shoulder, axis=1).max()),
        "arm_horizontal_reach_mm": 1000.0 * float(radial.max()),
    }


def side_section(robot: Robot, env: Envelope) -> list[ArrayF]:
    """The envelope's section by the vertical plane through joint 1's axis and the arm at home: closed
    polylines ``(K, 2)`` [m], horizontal along the arm's direction at home measured from joint 1's axis,
    vertical the height along the axis (mounting frame); the side view's outline."""
    c, _, _, e2 = _plane(robot)
    section = env.trimesh().section(plane_origin=c, plane_normal=e2)
    return [] if section is None else [side_coordinates(robot, line) for line in section.discrete]


def side_coordinates(robot: Robot, points: ArrayF) -> ArrayF:
    """``(K, 3)`` mounting-frame points [m] → ``(K, 2)`` the side view's coordinates [m]: along the arm's
    direction at home from joint 1's axis, and the height along the axis."""
    c, a, e1, _ = _plane(robot)
    p = np.atleast_2d(np.asarray(points, dtype=np.float64))
    return np.column_stack([(p - c) @ e1, p @ a])


def top_outline(ws: Workspace, env: Envelope) -> list[ArrayF]:
    """The envelope's outline seen from above: closed polylines ``(K, 2)`` of mounting-frame x, y [m] (the
    smoothed occupancy projected along the mounting z, contoured at the mesh's level); the top view's outline."""
    from skimage import measure

    from mjws.workspace.surface import smoothed_occupancy

    field, corner = smoothed_occupancy(ws, env.sigma)
    shadow = field.max(axis=2)  # the axis is the mounting z for the drawings (see dimensions)
    return [np.column_stack([corner[0] + line[:, 0] * ws.voxel_m, corner[1] + line[:, 1] * ws.voxel_m])
            for line in measure.find_contours(shadow, env.level)]  # fmt: skip


def _joint1_range(robot: Robot) -> float:
    """The width [rad] of joint 1's range (0 where it is locked, as in the paper's 6-DOF WAM)."""
    row = robot.joint_rows[0]
    if row not in robot.free:
        return 0.0
    lo, hi = robot.joints[row].limits
    return hi - lo


def _dim(ax: Axes, p0: ArrayF, p1: ArrayF, label: str) -> None:
    """A dimension line with arrows at both ends and its label at the middle."""
    ax.annotate("", xy=tuple(p1), xytext=tuple(p0), arrowprops={"arrowstyle": "<|-|>", "color": _DIM, "lw": 1.2})
    mid = (np.asarray(p0) + np.asarray(p1)) / 2
    ax.text(mid[0], mid[1], label, color=_DIM, fontsize=9, ha="center", va="center", bbox=_BOX)


def _side(robot: Robot, ws: Workspace, env: Envelope, dims: dict[str, float], arm: Envelope | None = None) -> Figure:
    c, a, e1, _ = _plane(robot)
    fig = Figure(figsize=(8.5, 8.0), layout="constrained")
    ax = fig.subplots()
    for line in side_section(robot, env):
        h, v = line[:, 0] * 1000, line[:, 1] * 1000
        ax.fill(h, v, color=_FILL, alpha=0.6, lw=0)
        ax.plot(h, v, color=_INK, lw=1.3)
    if arm is not None:
        label = f"restricted space (whole arm; R {dims['arm_reach_mm']:.0f} from the shoulder)"
        for k, line in enumerate(side_section(robot, arm)):
            ax.plot(line[:, 0] * 1000, line[:, 1] * 1000, "--", color=_ARM, lw=1.1, label=label if k == 0 else None)
    bones = skeleton(robot)
    ax.plot((bones - c) @ e1 * 1000, bones @ a * 1000, "-o", color="black", lw=2.5, ms=3.5, label="arm at home")
    s = references(robot).shoulder(robot, robot.home)[0]
    sh, sv = float((s - c) @ e1) * 1000, float(s @ a) * 1000
    ax.plot([sh], [sv], "s", color=_DIM, ms=6, label="shoulder")
    r = dims["shoulder_reach_mm"]
    ax.add_patch(Circle((sh, sv), r, fill=False, ls="--", lw=0.8, color=_DIM))
    ang = math.radians(35.0)
    _dim(ax, np.array([sh, sv]), np.array([sh + r * math.cos(ang), sv + r * math.sin(ang)]), f"R {r:.0f}")
    right = sh + r * 1.08
    for key, sign in (("above_shoulder_mm", 1.0), ("below_shoulder_mm", -1.0)):
        _dim(ax, np.array([right, sv]), np.array([right, sv + sign * dims[key]]), f"{dims[key]:.0f}")
    ax.axhline(sv, color=_DIM, lw=0.6, ls=":")
    ax.axvline(0.0, color=_INK, lw=0.6, ls="-.")
    _finish(ax, "distance from joint 1's axis, in the plane of the arm at home (mm)", "height (mm, mounting frame)",
            f"{robot.name}: work envelope, side view (section through joint 1's axis)")  # fmt: skip
    return fig


def _finish(ax: Axes, xlabel: str, ylabel: str, title: str) -> None:
    """The frame both views share: equal scale, labels, title, legend, a light grid."""
    ax.set_aspect("equal")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=11)
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(True, lw=0.3, alpha=0.5)


def _arm_outline(ax: Axes, arm: Envelope, reach_mm: float) -> None:
    """The restricted space seen from above: the arm mesh's vertices rasterised at half its voxel (the vertices
    of its marching-cubes surface lie under half a voxel apart), gaps closed, holes filled, contoured."""
    from scipy import ndimage
    from skimage import measure

    h = arm.voxel_m / 2
    xy = arm.vertices[:, :2]
    lo = xy.min(axis=0) - 2 * h
    idx = np.floor((xy - lo) / h).astype(np.int64)
    img = np.zeros(tuple(idx.max(axis=0) + 3), dtype=bool)
    img[idx[:, 0], idx[:, 1]] = True
    img = ndimage.binary_fill_holes(ndimage.binary_closing(img, iterations=2))
    label = f"restricted space (whole arm; R {reach_mm:.0f} from joint 1's axis)"
    for k, line in enumerate(measure.find_contours(img.astype(float), 0.5)):
        x, y = (lo[0] + (line[:, 0] + 0.5) * h) * 1000, (lo[1] + (line[:, 1] + 0.5) * h) * 1000
        ax.plot(x, y, "--", color=_ARM, lw=1.1, label=label if k == 0 else None)


def _top(robot: Robot, ws: Workspace, env: Envelope, dims: dict[str, float], arm: Envelope | None = None) -> Figure:
    c, _, e1, _ = _plane(robot)
    fig = Figure(figsize=(8.5, 8.0), layout="constrained")
    ax = fig.subplots()
    for line in top_outline(ws, env):
        x, y = line[:, 0] * 1000, line[:, 1] * 1000
        ax.fill(x, y, color=_FILL, alpha=0.6, lw=0)
        ax.plot(x, y, color=_INK, lw=1.3)
    if arm is not None:
        _arm_outline(ax, arm, dims["arm_horizontal_reach_mm"])
    bones = skeleton(robot)
    ax.plot(bones[:, 0] * 1000, bones[:, 1] * 1000, "-o", color="black", lw=2.5, ms=3.5, label="arm at home")
    cx, cy = c[0] * 1000, c[1] * 1000
    rh, rd = dims["horizontal_reach_mm"], dims["dead_zone_radius_mm"]
    ax.add_patch(Circle((cx, cy), rh, fill=False, ls="--", lw=0.8, color=_DIM))
    _dim(ax, np.array([cx, cy]), np.array([cx + rh * math.cos(-0.6), cy + rh * math.sin(-0.6)]), f"R {rh:.0f}")
    if rd > 1000.0 * ws.voxel_m:  # a dead zone below one voxel is sampling noise, not a dead zone
        ax.add_patch(Circle((cx, cy), rd, fill=False, lw=1.0, color=_DIM))
        ax.text(cx, cy - rd - 0.04 * rh, f"dead zone R {rd:.0f}", color=_DIM, fontsize=9, ha="center", va="top")
    else:
        ax.text(cx, cy - 0.08 * rh, "no dead zone about joint 1's axis", color=_DIM, fontsize=8, ha="center")
    # Joint 1's range: the azimuths of the arm at home turned to each limit.
    home_az = math.atan2(float(e1[1]), float(e1[0]))
    row = robot.joint_rows[0]
    width = dims["joint1_range_deg"]
    if width == 0.0:
        ax.plot([cx, cx + 1.1 * rh * math.cos(home_az)], [cy, cy + 1.1 * rh * math.sin(home_az)], color=_DIM, lw=1.0)
        ax.text(cx, cy + 1.05 * rh, "joint 1 locked", color=_DIM, fontsize=9, ha="center")
    elif width < 359.999:
        j1 = robot.joints[row]
        q0 = robot.home[robot.free.index(row)]
        # seen from above, a joint about an axis pointing down turns the other way
        ends = [home_az + _up(robot) * j1.direction * (lim - q0) for lim in j1.limits]
        for az in ends:
            ax.plot([cx, cx + 1.1 * rh * math.cos(az)], [cy, cy + 1.1 * rh * math.sin(az)], color=_DIM, lw=1.0)
        start, stop = sorted(math.degrees(e) for e in ends)
        ax.add_patch(Arc((cx, cy), 0.6 * rh, 0.6 * rh, theta1=start, theta2=stop, color=_DIM, lw=1.2))
        mid = math.radians((start + stop) / 2)
        label = f"joint 1: {width:.0f}°"
        x, y = cx + 0.45 * rh * math.cos(mid + 0.5), cy + 0.45 * rh * math.sin(mid + 0.5)
        ax.text(x, y, label, color=_DIM, fontsize=9, ha="center", va="center", bbox=_BOX)
    else:
        ax.text(cx, cy + 1.05 * rh, "joint 1: full turn", color=_DIM, fontsize=9, ha="center")
    _finish(ax, "x (mm, mounting frame)", "y (mm)", f"{robot.name}: work envelope, top view")
    return fig


def draw_datasheet(
    robot: Robot, ws: Workspace, out_dir: str | Path, env: Envelope | None = None, arm: Envelope | None = None
) -> list[Path]:
    """Writes ``envelope_side`` and ``envelope_top`` as ``.png``, ``.svg`` and ``.pdf`` into ``out_dir`` (with the
    restricted space of the whole arm's swept volume ``arm`` outlined, if given)."""
    import io

    env = env if env is not None else ws.envelope()
    dims = dimensions(robot, ws) | (arm_dimensions(robot, arm) if arm is not None else {})
    written = []
    views = (("envelope_side", _side(robot, ws, env, dims, arm)), ("envelope_top", _top(robot, ws, env, dims, arm)))
    for name, fig in views:
        for fmt in ("png", "svg", "pdf"):
            buf = io.BytesIO()
            fig.savefig(buf, format=fmt, dpi=150)
            written.append(atomic_write_bytes(Path(out_dir) / f"{name}.{fmt}", buf.getvalue()))
    return written
