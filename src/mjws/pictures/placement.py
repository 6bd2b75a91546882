"""Pictures of a base placement: the score map from above, renders of the arm in the cell, the tour video.

* ``placement_map.png`` — the map score over the mount's x, y (the best yaw at each point), the cell's
  geoms outlined from above, the tasks (green reached, red not, at the best base), the best base and its
  yaw marked;
* ``placement_render.png`` — MuJoCo offscreen renders of the cell with the arm at the best base, one panel
  per task shown (up to six, reached ones first), the arm in the verified configuration reaching it (that
  task in a large orange ball), every task's frame drawn (a ball green where reached, red where not, and
  its x, y, z axes in red, green, blue); the camera on the side the cell's geoms hide least;
* ``placement.mp4`` — the arm visiting every reached task in turn, holding each verified (contact-free)
  configuration: only configurations that were checked are shown, no interpolated motion.
"""

from __future__ import annotations

import io
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import imageio.v3 as iio
import matplotlib.patches as mpatches
import mujoco
import numpy as np
from matplotlib.figure import Figure

from mjws import _gl
from mjws._types import ArrayF
from mjws.core.io import atomic_write_bytes
from mjws.errors import RenderError
from mjws.pictures.render import flags_off, png

if TYPE_CHECKING:
    from mjws.placement.cell import CellModel
    from mjws.placement.result import Placement

__all__ = ["PICTURES", "animate_placement", "plot_placement", "render_placement", "write_placement_pictures"]

PICTURES = ("placement_map.png", "placement_render.png", "placement.mp4")  # what write_placement_pictures writes

_GREEN = np.array([0.15, 0.7, 0.25, 1.0], np.float32)
_RED = np.array([0.85, 0.15, 0.15, 1.0], np.float32)
_ORANGE = np.array([1.0, 0.55, 0.0, 0.6], np.float32)


def _footprint(model: mujoco.MjModel, data: mujoco.MjData, g: int) -> ArrayF | None:
    """The geom's outline seen from above, ``(K, 2)`` world x, y (None for planes)."""
    kind, size = int(model.geom_type[g]), model.geom_size[g]
    R, c = data.geom_xmat[g].reshape(3, 3), data.geom_xpos[g]
    if kind == mujoco.mjtGeom.mjGEOM_PLANE:
        return None
    if kind == mujoco.mjtGeom.mjGEOM_MESH:
        mid = int(model.geom_dataid[g])
        a, n = int(model.mesh_vertadr[mid]), int(model.mesh_vertnum[mid])
        pts = model.mesh_vert[a : a + n] @ R.T + c
    else:
        if kind == mujoco.mjtGeom.mjGEOM_BOX:
            half = size
        elif kind in (mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_CAPSULE):
            r, h = size[0], size[1] + (size[0] if kind == mujoco.mjtGeom.mjGEOM_CAPSULE else 0.0)
            half = np.array([r, r, h])
        else:  # sphere, ellipsoid: their bounding box
            half = np.array([size[0], size[0], size[0]]) if kind == mujoco.mjtGeom.mjGEOM_SPHERE else size
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
        pts = corners @ R.T + c
    from scipy.spatial import ConvexHull

    xy = pts[:, :2]
    try:
        hull = ConvexHull(xy)
    except Exception:  # a degenerate (flat, seen edge-on) geom: its extent as a segment
        return xy[[int(np.argmin(xy[:, 0])), int(np.argmax(xy[:, 0]))]]
    return xy[hull.vertices]


def plot_placement(p: Placement, model: CellModel, out_path: str | Path) -> Path:
    """Writes ``placement_map.png`` (see the module doc); returns its path."""
    fig = Figure(figsize=(7.5, 6.2), dpi=130)
    ax = fig.add_subplot()
    dx = (p.xs[1] - p.xs[0]) if len(p.xs) > 1 else 0.05
    dy = (p.ys[1] - p.ys[0]) if len(p.ys) > 1 else 0.05
    extent = (p.xs[0] - dx / 2, p.xs[-1] + dx / 2, p.ys[0] - dy / 2, p.ys[-1] + dy / 2)
    im = ax.imshow(p.score_xy.T, origin="lower", extent=extent, cmap="viridis", vmin=0, vmax=1, aspect="equal")
    fig.colorbar(im, ax=ax, label="map score (weighted fraction of tasks, best yaw)", shrink=0.85)
    model.pose(p.base, p.q[0])
    for g in model.cell_geoms():
        outline = _footprint(model.model, model.data, g)
        if outline is None:
            continue
        ax.add_patch(mpatches.Polygon(outline, closed=True, fill=False, edgecolor="#333333", lw=1.1, zorder=2))
        name = model.model.geom(g).name
        if name:  # at the outline's top-left corner, where neighbouring outlines' names rarely meet
            ax.annotate(name, (outline[:, 0].min(), outline[:, 1].max()), fontsize=7, color="#222222", ha="left",
                        va="bottom", zorder=2, bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none",
                                                     "alpha": 0.75})  # fmt: skip
    pos = p.tasks.poses[:, :3, 3]
    ok = p.reached
    ax.scatter(pos[ok, 0], pos[ok, 1], s=18, c="#2bb34a", edgecolors="black", linewidths=0.4,
               label=f"task reached ({int(ok.sum())})", zorder=3)  # fmt: skip
    if (~ok).any():
        ax.scatter(pos[~ok, 0], pos[~ok, 1], s=26, c="#d62728", marker="X", edgecolors="black", linewidths=0.4,
                   label=f"task not reached ({int((~ok).sum())})", zorder=3)  # fmt: skip
    x, y, _, yaw = p.base
    L = 0.08 * max(extent[1] - extent[0], extent[3] - extent[2])
    ax.plot([x], [y], marker="*", ms=16, c="#ff7f0e", mec="black", label="best base", zorder=4, ls="none")
    ax.annotate("", xy=(x + L * np.cos(yaw), y + L * np.sin(yaw)), xytext=(x, y),
                arrowprops={"arrowstyle": "->", "color": "#ff7f0e", "lw": 2}, zorder=4)  # fmt: skip
    b = p.best
    ax.set_title(f"{p.robot.name}: base at ({x:.3f}, {y:.3f}, {b['z']:.3f}) m, yaw {np.degrees(yaw):.0f}°; "
                 f"verified {b['reached']}/{b['tasks']}", fontsize=10)  # fmt: skip
    ax.set_facecolor("#f2f2f2")
    ax.set_xlabel("mount x [m] (world)")
    ax.set_ylabel("mount y [m] (world)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3, fontsize=8, frameon=False)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", bbox_inches="tight")
    return atomic_write_bytes(Path(out_path), buf.getvalue())


def _camera(p: Placement, model: CellModel) -> mujoco.MjvCamera:
    """A free camera on the task area and the arm, from the side the cell's geoms hide least.

    Rays from the base, the tasks' centre and a few tasks towards each candidate camera position are cast
    against the cell's geoms (``mj_ray``); the view with the fewest blocked rays wins.
    """
    pos = p.tasks.poses[:, :3, 3]
    pts = np.vstack([pos, p.base[None, :3], p.base[None, :3] + [0, 0, 0.5]])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    cam = mujoco.MjvCamera()
    cam.lookat[:] = (lo + hi) / 2
    cam.distance = 1.6 * float(np.linalg.norm(hi - lo)) + 0.8
    probes = np.vstack([p.base[None, :3] + [0, 0, 0.2], pos.mean(axis=0, keepdims=True), pos[:: max(1, len(pos) // 8)]])
    model.pose(p.base, p.q[0])
    mujoco.mj_forward(model.model, model.data)
    arm = np.flatnonzero(model.arm_geom)
    group = np.ones(6, np.uint8)
    best, best_blocked = (135.0, -28.0), None
    geomid = np.zeros(1, np.int32)
    for elevation in (-28.0, -50.0):
        for azimuth in (135.0, 45.0, 225.0, 315.0, 90.0, 180.0, 270.0, 0.0):
            a, e = np.radians(azimuth), np.radians(elevation)
            eye = cam.lookat + cam.distance * -np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
            blocked = 0
            for q in probes:
                v = eye - q
                d = float(np.linalg.norm(v))
                hit = mujoco.mj_ray(model.model, model.data, q, v / d, group, 1, -1, geomid)
                blocked += int(0 <= hit < d and int(geomid[0]) not in arm)
            if best_blocked is None or blocked < best_blocked:
                best, best_blocked = (azimuth, elevation), blocked
    cam.azimuth, cam.elevation = best
    return cam


def _task_markers(scene: mujoco.MjvScene, p: Placement, size: float, current: int) -> None:
    if scene.ngeom < scene.maxgeom:  # the task this panel's configuration reaches: a large orange ball
        mujoco.mjv_initGeom(scene.geoms[scene.ngeom], mujoco.mjtGeom.mjGEOM_SPHERE, np.array([2.2 * size, 0, 0]),
                            p.tasks.poses[current][:3, 3], np.eye(3).ravel(), _ORANGE)  # fmt: skip
        scene.ngeom += 1
    for T, ok in zip(p.tasks.poses, p.reached, strict=True):
        if scene.ngeom + 4 > scene.maxgeom:
            return
        mujoco.mjv_initGeom(scene.geoms[scene.ngeom], mujoco.mjtGeom.mjGEOM_SPHERE, np.array([size, 0, 0]),
                            T[:3, 3], np.eye(3).ravel(), _GREEN if ok else _RED)  # fmt: skip
        scene.ngeom += 1
        for k in range(3):
            colour = np.zeros(4, np.float32)
            colour[k], colour[3] = 0.9, 1.0
            g = scene.geoms[scene.ngeom]
            mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.eye(3).ravel(), colour)
            mujoco.mjv_connector(
                g, mujoco.mjtGeom.mjGEOM_CAPSULE, size * 0.25, T[:3, 3], T[:3, 3] + 4 * size * T[:3, k]
            )
            scene.ngeom += 1


def _frames(p: Placement, model: CellModel, order: list[int], size: int) -> list[np.ndarray]:
    if _gl.GL_PROBLEM is not None:
        raise RenderError(f"no offscreen rendering: {_gl.GL_PROBLEM}; {_gl.FIX}")
    try:
        r = mujoco.Renderer(model.model, height=size, width=size, max_geom=4000 + 4 * len(p.tasks))
    except Exception as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RenderError(f"no OpenGL context for offscreen rendering ({first}); {_gl.FIX}") from None
    opt = mujoco.MjvOption()
    opt.geomgroup[:] = 1
    opt.geomgroup[3] = 0  # the arm's collision geoms stay hidden; its visual ones and the cell show
    cam = _camera(p, model)
    marker = 0.015 * max(1.0, cam.distance / 3)
    out = []
    try:
        for t in order:
            model.pose(p.base, p.q[t])
            r.update_scene(model.data, camera=cam, scene_option=opt)
            flags_off(r.scene)
            _task_markers(r.scene, p, marker, t)
            out.append(r.render().copy())
    finally:
        r.close()
    return out


def render_placement(p: Placement, model: CellModel, out_path: str | Path, *, size: int = 480) -> Path:
    """Writes ``placement_render.png``: up to six panels of the arm reaching a task (reached ones first)."""
    order = [int(t) for t in np.argsort(~p.reached, kind="stable")[:6]]
    frames = _frames(p, model, order, size)
    cols = min(3, len(frames))
    rows = -(-len(frames) // cols)
    sheet = np.full((rows * size, cols * size, 3), 255, np.uint8)
    for k, f in enumerate(frames):
        sheet[(k // cols) * size : (k // cols + 1) * size, (k % cols) * size : (k % cols + 1) * size] = f
    return atomic_write_bytes(Path(out_path), png(sheet))


def animate_placement(p: Placement, model: CellModel, out_path: str | Path, *, size: int = 400, hold: int = 6) -> Path:
    """Writes ``placement.mp4``: the arm at each reached task's verified configuration in turn."""
    order = [int(t) for t in np.flatnonzero(p.reached)] or [0]
    frames = [f for f in _frames(p, model, order, size) for _ in range(hold)]
    with tempfile.TemporaryDirectory() as tmp:  # the encoder wants a file name ending .mp4
        iio.imwrite(Path(tmp) / "a.mp4", np.stack(frames), plugin="FFMPEG", fps=12, macro_block_size=8)
        return atomic_write_bytes(Path(out_path), (Path(tmp) / "a.mp4").read_bytes())


def write_placement_pictures(p: Placement, out_dir: str | Path) -> list[Path]:
    """The three pictures in ``out_dir`` (the video only where an MP4 encoder is installed)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    model = p.cell.model(p.robot)
    written = [
        plot_placement(p, model, out / PICTURES[0]),
        render_placement(p, model, out / PICTURES[1]),
    ]
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return written
    written.append(animate_placement(p, model, out / PICTURES[2]))
    return written
