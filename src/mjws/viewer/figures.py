"""A static 3-D view for the HTML report: the arm at a configuration inside its envelope and its map (plotly).

The traces are the same objects the live viewer shows, built from results alone: the arm's visual geoms
placed by :meth:`Robot.fk` (:mod:`mjws.viewer.geoms`), the envelope mesh (decimated to
:data:`ENVELOPE_FACES` triangles by trimesh's quadric decimation, so that nine arms fit one file), the
dexterity map's reached cells coloured by reachability index (:func:`~mjws.pictures.dexterity_render.dexterity_cells`)
on the far side of a vertical plane through joint 1's axis, a cell's geoms and task poses. Each is a
legend entry: a click hides or shows it. The page embeds plotly.js itself (:mod:`mjws.viewer.html`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.pictures.dexterity_render import dexterity_cells
from mjws.viewer.geoms import Part, arm_parts, frame_poses

if TYPE_CHECKING:
    import plotly.graph_objects as go

    from mjws.dexterity.map import DexterityMap
    from mjws.kinematics.robot import Robot
    from mjws.workspace.envelope import Envelope

__all__ = ["ENVELOPE_FACES", "MAX_CELLS", "cut_side", "envelope_faces", "merged", "scene_figure"]

ENVELOPE_FACES = 5000  # triangles of the embedded envelope (the study's mesh has ~1e5: ~2 MB per arm as JSON)
MAX_CELLS = 8_000  # map cells drawn (the most dexterous kept; the MuJoCo render draws 20 000)
ENVELOPE_RGB = "rgb(64, 128, 217)"
_INDEX_SCALE = "RdYlBu_r"  # the map pictures' red-to-blue (0 blue, 1 red)


def merged(parts: Sequence[Part], poses: ArrayF | None) -> tuple[ArrayF, npt.NDArray[np.int64], ArrayF]:
    """World vertices ``(V, 3)``, faces ``(F, 3)`` and per-face ``(F, 4)`` RGBA of ``parts``, each placed at
    ``poses[part.frame] · part.local`` (``poses`` from :func:`~mjws.viewer.geoms.frame_poses`; None for world parts)."""
    vs, fs, cs, n = [], [], [], 0
    for p in parts:
        T = p.local if p.frame is None or poses is None else poses[p.frame] @ p.local
        vs.append(p.vertices @ T[:3, :3].T + T[:3, 3])
        fs.append(p.faces + n)
        cs.append(np.broadcast_to(p.rgba, (len(p.faces), 4)))
        n += len(p.vertices)
    if not vs:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), np.zeros((0, 4))
    return np.concatenate(vs), np.concatenate(fs), np.concatenate(cs)


def envelope_faces(envelope: Envelope, faces: int = ENVELOPE_FACES) -> tuple[ArrayF, npt.NDArray[np.int64]]:
    """The envelope's vertices and faces, decimated to about ``faces`` triangles when it has more."""
    mesh = envelope.trimesh()
    if len(mesh.faces) > faces:
        mesh = mesh.simplify_quadric_decimation(face_count=faces)
    return np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)


def cut_side(centres: ArrayF, axis: ArrayF, towards: ArrayF) -> npt.NDArray[np.bool_]:
    """Which ``centres`` lie on the far side of the plane through joint 1's axis (``axis``: point, direction)
    whose normal is ``towards`` made perpendicular to the axis: the half a viewer from ``towards`` sees inside."""
    a = axis[3:6] / np.linalg.norm(axis[3:6])
    n = towards - (towards @ a) * a
    return np.asarray((centres - axis[:3]) @ n <= 0.0)


def _mesh(go: Any, v: ArrayF, f: npt.NDArray[np.int64], name: str, **kw: Any) -> Any:
    return go.Mesh3d(x=v[:, 0].astype(np.float32), y=v[:, 1].astype(np.float32), z=v[:, 2].astype(np.float32),
                     i=f[:, 0].astype(np.int32), j=f[:, 1].astype(np.int32), k=f[:, 2].astype(np.int32), name=name,
                     showlegend=True, hoverinfo="name", flatshading=False, **kw)  # fmt: skip


def _rgb(c: ArrayF) -> list[str]:
    return [f"rgb({int(255 * r)},{int(255 * g)},{int(255 * b)})" for r, g, b in c[:, :3]]


def scene_figure(
    robot: Robot,
    *,
    q: npt.ArrayLike | None = None,
    envelope: Envelope | None = None,
    dmap: DexterityMap | None = None,
    cell: Sequence[Part] = (),
    tasks: ArrayF | None = None,
    reached: npt.NDArray[np.bool_] | None = None,
    base: ArrayF | None = None,
    title: str = "",
) -> go.Figure:
    """The arm at ``q`` (default: home) with what is given, as a plotly figure (world = mounting frame, metres).

    Args:
        robot: The arm.
        q: ``(dof,)`` its configuration [rad or m].
        envelope: Its work envelope, drawn translucent.
        dmap: Its dexterity map: the reached cells coloured by index, the near half cut away.
        cell: A cell's geoms (:func:`~mjws.viewer.geoms.cell_parts`).
        tasks: ``(T, 4, 4)`` task poses (world), drawn green where ``reached``, red elsewhere.
        reached: ``(T,)`` which tasks are reached.
        base: ``(4, 4)`` the mounting frame in the world (a placement's base); default identity.
        title: The figure's title.
    """
    import plotly.graph_objects as go

    W = np.eye(4) if base is None else np.asarray(base, dtype=np.float64)
    qq = robot.home if q is None else np.asarray(q, dtype=np.float64)
    poses = W @ frame_poses(robot, qq)
    traces = []
    v, f, c = merged(arm_parts(robot), poses)
    traces.append(_mesh(go, v, f, robot.name, facecolor=_rgb(c), lighting={"ambient": 0.6, "diffuse": 0.6}))
    if envelope is not None:
        ev, ef = envelope_faces(envelope)
        ev = ev @ W[:3, :3].T + W[:3, 3]
        traces.append(_mesh(go, ev, ef, "envelope", color=ENVELOPE_RGB, opacity=0.22))
    if dmap is not None:
        centres, index = dexterity_cells(dmap)
        axis = np.asarray(dmap.axis[:6]) if dmap.axis else np.concatenate([robot.base[:3, 3], robot.base[:3, 2]])
        keep = cut_side(centres, axis, np.array([1.0, -1.0, 0.6]))  # plotly's default eye is (1.25, 1.25, 1.25)
        centres, index = centres[keep], index[keep]
        if len(centres) > MAX_CELLS:
            pick = np.argsort(-index, kind="stable")[:MAX_CELLS]
            centres, index = centres[pick], index[pick]
        centres = centres @ W[:3, :3].T + W[:3, 3]
        traces.append(go.Scatter3d(
            x=centres[:, 0].astype(np.float32), y=centres[:, 1].astype(np.float32), z=centres[:, 2].astype(np.float32),
            mode="markers", name="dexterity map", hoverinfo="name",
            marker={"size": 2.5, "color": index.astype(np.float32), "colorscale": _INDEX_SCALE, "cmin": 0.0,
                    "cmax": 1.0, "colorbar": {"title": {"text": "index"}, "len": 0.6}},
        ))  # fmt: skip
    if len(cell):
        cv, cf, cc = merged(cell, None)
        traces.append(_mesh(go, cv, cf, "cell", facecolor=_rgb(cc), opacity=0.85))
    if tasks is not None and len(tasks):
        ok = np.ones(len(tasks), dtype=bool) if reached is None else np.asarray(reached, dtype=bool)
        p = np.asarray(tasks)[:, :3, 3]
        colour = np.where(ok, "rgb(30,160,60)", "rgb(220,40,40)")
        traces.append(go.Scatter3d(x=p[:, 0], y=p[:, 1], z=p[:, 2], mode="markers", name="tasks",
                                   marker={"size": 4, "color": colour}))  # fmt: skip
    fig = go.Figure(traces)
    fig.update_layout(
        title={"text": title} if title else None, height=640, margin={"l": 0, "r": 0, "t": 40 if title else 0, "b": 0},
        scene={"aspectmode": "data", "xaxis_title": "x (m)", "yaxis_title": "y (m)", "zaxis_title": "z (m)"},
        legend={"x": 0.01, "y": 0.99}, paper_bgcolor="white",
    )  # fmt: skip
    return fig
