"""``mjws view``: the arm, its envelope, its map, a cell, tasks and a placement, live in the browser (viser).

The scene tree (names a test or a script can look up in the page, ``window.__viserMutable.nodeRefFromName``):

* ``/arm`` — the mounting frame (at a placement's base in the world, else at the origin);
  ``/arm/frame<k>`` — DH frame ``k`` at :meth:`Robot.fk(q, frame=k) <mjws.kinematics.Robot.fk>`, carrying
  the visual geoms of its link (``/arm/frame<k>/geom<i>``, :func:`~mjws.viewer.geoms.arm_parts`);
  ``/arm/flange`` — the tool frame at ``Robot.fk(q)``;
* ``/arm/envelope`` — the work envelope (translucent); ``/arm/map`` — the dexterity map's reached cells
  coloured by reachability index, those below the threshold and beyond the cut plane through joint 1's
  axis left out;
* ``/cell/<geom>`` — the cell's geoms (world); ``/tasks/task<i>`` — task poses, green reached, red not.

The controls: a slider per joint within its limits (rad or m) and the home button; a toggle per layer;
the map's threshold and cut plane; with a placement, a dropdown that puts the arm in its IK configuration
for a task. Every number shown comes from mjws's results; the viewer computes none of its own.
"""

from __future__ import annotations

import json
import math
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.errors import ArgumentError
from mjws.kinematics.transforms import matrix_to_quat
from mjws.pictures.dexterity_render import dexterity_cells
from mjws.viewer.figures import cut_side, envelope_faces
from mjws.viewer.geoms import Part, arm_parts, cell_parts, frame_poses

if TYPE_CHECKING:
    import viser

    from mjws.dexterity.map import DexterityMap
    from mjws.kinematics.robot import Robot
    from mjws.placement.cell import Cell
    from mjws.workspace.envelope import Envelope

__all__ = ["PlacementView", "Viewer", "base_pose", "load_placement"]

REACHED_RGB = (30, 160, 60)
MISSED_RGB = (220, 40, 40)
UNKNOWN_RGB = (120, 120, 120)
ENVELOPE_RGB = (64, 128, 217)


@dataclass(frozen=True)
class PlacementView:
    """What the viewer shows of a placement (``mjws place -o RESULT.json``).

    Attributes:
        base: ``(4,)`` the best base ``x, y, z`` [m], ``yaw`` [rad].
        names: Per task, its name.
        reached: Per task, reached at the base.
        q: Per task, the IK configuration ``(dof,)`` [rad or m], or None where IK found none.
        tasks_file, scene_file: The task and cell files the result names (as written).
    """

    base: ArrayF
    names: tuple[str, ...]
    reached: tuple[bool, ...]
    q: tuple[ArrayF | None, ...] = field(repr=False)
    tasks_file: str | None = None
    scene_file: str | None = None


def load_placement(path: str | Path, robot: Robot) -> PlacementView:
    """The placement in ``path`` (``mjws place``'s JSON), checked against ``robot``.

    Raises:
        ArgumentError: Not such a file, a placement of another arm, or a configuration of the wrong size.
    """
    try:
        j = json.loads(Path(path).read_text(encoding="utf-8"))
        best, per_task = j["best"], j["per_task"]
        base = np.array([float(best[k]) for k in ("x", "y", "z", "yaw_rad")])
        qs = tuple(None if t.get("q") is None else np.asarray(t["q"], dtype=np.float64) for t in per_task)
        names = tuple(str(t.get("name", f"task {i + 1}")) for i, t in enumerate(per_task))
        reached = tuple(bool(t["reached"]) for t in per_task)
        robot_name = str(j["robot"])
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as exc:
        raise ArgumentError(f"{path}: not a placement written by mjws place -o ({type(exc).__name__}: {exc})") from None
    if robot_name != robot.name:
        raise ArgumentError(f"{path}: a placement of {robot_name!r}, not of {robot.name!r}")
    if not np.all(np.isfinite(base)) or any(q is not None and q.shape != (robot.dof,) for q in qs):
        raise ArgumentError(f"{path}: key 'best' or a task's 'q' is not {robot.dof} finite numbers")
    tasks = j.get("tasks", {}).get("file") if isinstance(j.get("tasks"), dict) else None
    scene = j.get("scene") if isinstance(j.get("scene"), str) and j["scene"].endswith(".xml") else None
    return PlacementView(base, names, reached, qs, tasks, scene)


def base_pose(base: npt.ArrayLike) -> ArrayF:
    """``(4, 4)`` the mounting frame in the world for ``base = (x, y, z, yaw)`` (the placement's mount)."""
    x, y, z, yaw = (float(v) for v in np.asarray(base, dtype=np.float64))
    T = np.eye(4)
    T[:3, :3] = [[math.cos(yaw), -math.sin(yaw), 0.0], [math.sin(yaw), math.cos(yaw), 0.0], [0.0, 0.0, 1.0]]
    T[:3, 3] = [x, y, z]
    return T


def _wxyz_pos(T: ArrayF) -> tuple[ArrayF, ArrayF]:
    """viser's ``wxyz`` and ``position`` of a pose (float64: they travel as such into the page)."""
    return np.asarray(matrix_to_quat(T[:3, :3]), dtype=np.float64), np.array(T[:3, 3], dtype=np.float64)


def _rgb(rgba: ArrayF) -> tuple[int, int, int]:
    r, g, b = (round(255 * float(c)) for c in rgba[:3])
    return (r, g, b)


class Viewer:
    """The scene and controls of ``mjws view`` on a running :class:`viser.ViserServer` (see the module doc).

    Args:
        server: The server.
        robot: The arm.
        envelope: Its envelope.
        dmap: Its dexterity map.
        cell: The cell (its geoms are drawn in the world).
        tasks: ``(T, 4, 4)`` task poses (world) and ``reached`` ``(T,)`` (None: not known).
        placement: A placement: the arm's base, and per task the IK configuration (a dropdown).
    """

    def __init__(self, server: viser.ViserServer, robot: Robot, *, envelope: Envelope | None = None,
                 dmap: DexterityMap | None = None, cell: Cell | None = None, tasks: ArrayF | None = None,
                 reached: Sequence[bool] | None = None, placement: PlacementView | None = None) -> None:  # fmt: skip
        self.server, self.robot, self.dmap, self.placement = server, robot, dmap, placement
        self._lock = threading.RLock()  # viser runs each callback in a thread of its own
        self.q = robot.home.copy()
        self._shown: dict[str, bool] = {}
        scene, gui = server.scene, server.gui
        W = base_pose(placement.base) if placement is not None else np.eye(4)
        wxyz, pos = _wxyz_pos(W)
        scene.add_frame("/arm", show_axes=False, wxyz=wxyz, position=pos)
        self.frames = [scene.add_frame(f"/arm/frame{k}", show_axes=False) for k in range(robot.n_joints + 1)]
        for i, p in enumerate(arm_parts(robot)):
            self._mesh(f"/arm/frame{p.frame}/geom{i}", p)
        reach = robot.reach_bound()
        self.flange = scene.add_frame("/arm/flange", axes_length=0.08 * reach, axes_radius=0.004 * reach)
        self.layers: dict[str, Any] = {}
        if envelope is not None:
            v, f = envelope_faces(envelope)
            self.layers["envelope"] = scene.add_mesh_simple("/arm/envelope", v.astype(np.float32), f.astype(np.uint32),
                                                            color=ENVELOPE_RGB, opacity=0.25, side="double",
                                                            cast_shadow=False, receive_shadow=False)  # fmt: skip
        if cell is not None:
            handles = [self._mesh(f"/cell/{p.name}", p) for p in cell_parts(cell)]
            self.layers["cell"] = handles
        if tasks is not None and len(tasks):
            self._tasks(np.asarray(tasks), reached, 0.05 * reach)
        with gui.add_folder("Joints"):
            self.sliders = []
            for j, (name, (lo, hi)) in enumerate(zip(robot.joint_names, robot.limits, strict=True)):
                unit = "m" if robot.joints[robot.free[j]].type == "prismatic" else "rad"
                s = gui.add_slider(f"{name} ({unit})", min=float(lo), max=float(hi), step=(hi - lo) / 1000.0,
                                   initial_value=float(self.q[j]))  # fmt: skip
                s.on_update(self._joint_callback(j, s))
                self.sliders.append(s)
            gui.add_button("Home").on_click(lambda _e: self.set_q(robot.home, sliders=True))
        if dmap is not None:
            self._map_layer(dmap)
        with gui.add_folder("Show"):
            for name in self.layers:
                box = gui.add_checkbox(name, initial_value=True)
                box.on_update(self._layer_callback(name, box))
        if dmap is not None:
            self._map_controls(gui)
        if placement is not None:
            options = ["home", *(f"{i + 1}: {n}{'' if r else ' (not reached)'}" for i, (n, r) in
                                 enumerate(zip(placement.names, placement.reached, strict=True)))]  # fmt: skip
            self.task_menu = gui.add_dropdown("arm at task", options=options, initial_value="home")
            self.task_menu.on_update(lambda _e: self.at_task(options.index(self.task_menu.value) - 1))
        top = W[:3, 3] + W[:3, :3] @ (robot.base[:3, 3] + [0.0, 0.0, 0.3 * reach])
        server.initial_camera.look_at = tuple(top)
        # from the side the map's cut faces (kept: the cells beyond the plane, seen from here)
        server.initial_camera.position = tuple(top + W[:3, :3] @ np.array([1.1, 1.1, 0.8]) * reach)
        self.set_q(self.q)

    def _joint_callback(self, j: int, slider: Any) -> Any:
        return lambda _event: self.set_joint(j, slider.value)

    def _layer_callback(self, name: str, box: Any) -> Any:
        return lambda _event: self.show(name, box.value)

    def _mesh(self, name: str, p: Part) -> Any:
        wxyz, pos = _wxyz_pos(p.local)
        opacity = float(p.rgba[3]) if p.rgba[3] < 1 else None
        v, f = p.vertices.astype(np.float32), p.faces.astype(np.uint32)
        scene = self.server.scene
        return scene.add_mesh_simple(name, v, f, color=_rgb(p.rgba), opacity=opacity, wxyz=wxyz, position=pos)

    def _tasks(self, tasks: ArrayF, reached: Sequence[bool] | None, size: float) -> None:
        handles = []
        for i, T in enumerate(tasks):
            colour = UNKNOWN_RGB if reached is None else (REACHED_RGB if reached[i] else MISSED_RGB)
            wxyz, pos = _wxyz_pos(T)
            handles.append(self.server.scene.add_frame(f"/tasks/task{i + 1}", axes_length=size, axes_radius=0.06 * size,
                                                       origin_radius=0.15 * size, origin_color=colour, wxyz=wxyz,
                                                       position=pos))  # fmt: skip
        self.layers["tasks"] = handles

    def _map_layer(self, dmap: DexterityMap) -> None:
        import matplotlib

        centres, index = dexterity_cells(dmap)
        self._cells, self._index = centres.astype(np.float64), index
        self._colours = (matplotlib.colormaps["RdYlBu_r"](index)[:, :3] * 255).astype(np.uint8)
        self._axis = np.asarray(dmap.axis[:6]) if dmap.axis else np.r_[self.robot.base[:3, 3], self.robot.base[:3, 2]]
        self.layers["dexterity map"] = self.server.scene.add_point_cloud(
            "/arm/map", self._cells.astype(np.float32), self._colours, point_size=0.6 * dmap.voxel_m,
            point_shape="square", precision="float32")  # fmt: skip

    def _map_controls(self, gui: Any) -> None:
        with gui.add_folder("Dexterity map"):
            self.threshold = gui.add_slider("index at least", min=0.0, max=1.0, step=0.01, initial_value=0.0)
            self.cut = gui.add_checkbox("cut through joint 1's axis", initial_value=True)
            self.cut_deg = gui.add_slider("cut azimuth (deg)", min=-180.0, max=180.0, step=1.0, initial_value=-45.0)
        for h in (self.threshold, self.cut, self.cut_deg):
            h.on_update(lambda _e: self._update_map())
        self._update_map()

    def map_selection(self) -> npt.NDArray[np.bool_]:
        """Which of the map's reached cells are drawn: index at least the threshold, on the kept side of the cut."""
        keep = self._index >= float(self.threshold.value)
        if self.cut.value:
            a = self._axis[3:6] / np.linalg.norm(self._axis[3:6])
            e1 = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
            e1 /= np.linalg.norm(e1)
            phi = math.radians(float(self.cut_deg.value))
            keep &= cut_side(self._cells, self._axis, math.cos(phi) * e1 + math.sin(phi) * np.cross(a, e1))
        return keep

    def _update_map(self) -> None:
        keep = self.map_selection()
        h = self.layers["dexterity map"]
        pts = self._cells[keep] if keep.any() else self._cells[:1]  # viser needs a point: one, hidden below
        with self.server.atomic():
            h.points, h.colors = pts.astype(np.float32), (self._colours[keep] if keep.any() else self._colours[:1])
            h.visible = bool(keep.any()) and self._shown.get("dexterity map", True)

    def show(self, layer: str, visible: bool) -> None:
        """Shows or hides a layer (``envelope``, ``dexterity map``, ``cell``, ``tasks``)."""
        self._shown[layer] = bool(visible)
        handles = self.layers[layer]
        for h in handles if isinstance(handles, list) else [handles]:
            h.visible = bool(visible)
        if layer == "dexterity map" and visible:
            self._update_map()

    def set_joint(self, j: int, value: float) -> None:
        """Moves joint ``j`` (0-based, of the moving joints) to ``value`` [rad or m]."""
        with self._lock:
            q = self.q.copy()
            q[j] = value
            self.set_q(q)

    def set_q(self, q: npt.ArrayLike, *, sliders: bool = False) -> None:
        """Puts the arm at ``q`` ``(dof,)`` (the frames at :meth:`Robot.fk`); with ``sliders``, moves them too."""
        qa = self.robot.check_q(np.asarray(q, dtype=np.float64))
        with self._lock:
            self.q = qa.copy()
            F = frame_poses(self.robot, qa)
            with self.server.atomic():
                for handle, T in zip(self.frames, F, strict=True):
                    handle.wxyz, handle.position = _wxyz_pos(T)
                self.flange.wxyz, self.flange.position = _wxyz_pos(self.robot.fk(qa))
        if sliders:
            for s, v in zip(self.sliders, qa, strict=True):
                if s.value != float(v):
                    s.value = float(v)  # type: ignore[misc]  # (settable in viser); its callback finds the arm there

    def at_task(self, t: int) -> None:
        """Puts the arm in the placement's IK configuration of task ``t`` (0-based; -1: home)."""
        assert self.placement is not None
        q = self.robot.home if t < 0 else self.placement.q[t]
        if q is not None:
            self.set_q(q, sliders=True)
