"""Offscreen MuJoCo renders of the arm inside its workspace, and an animation.

``mujoco.Renderer`` renders the scene's four named cameras with the arm at ``home`` and the
workspace subsample (the animation's, or the renders' with ``dots``) as small boxes coloured by
height: meshes in the model, one per height band (a few dozen geoms instead of one per point).
Shadows and reflections are off and the boxes have 12 triangles each, which is
what keeps Mesa's software rasteriser (llvmpipe, no GPU) at a fraction of a second per
image. The floor is drawn translucent so that the part of the workspace below the mount
stays visible.

The envelope is shown as a display copy (the files keep the exact mesh): smoothed by Taubin's
λ|μ filter (trimesh; it shrinks a surface far less than plain Laplacian smoothing), which removes
the marching-cubes ripple rings, and cut at the floor — the part above drawn blue, the part below
the floor (space a floor-mounted arm cannot use) drawn orange and fainter. Each camera is framed on
the envelope's bounding box (with the mount), and the floor sized to it.

When no OpenGL context can be made, :class:`~mjws.errors.RenderError` says why in one line
and how to fix it; callers (the study) then write everything else.
"""

from __future__ import annotations

import io
import itertools
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import imageio.v3 as iio
import matplotlib
import mujoco
import numpy as np
import numpy.typing as npt

from mjws import _gl
from mjws._types import ArrayF
from mjws.core.io import atomic_write_bytes
from mjws.core.views import VIEW_NAMES
from mjws.errors import RenderError
from mjws.formats.mjcf import build_mjcf, compile_model
from mjws.formats.mjcf.scene import build_scene
from mjws.jit.streams import random_configurations
from mjws.kinematics.robot import Robot
from mjws.workspace.result import Workspace

if TYPE_CHECKING:
    from mjws.workspace.envelope import Envelope

__all__ = [
    "CLOUD_BANDS",
    "MAX_POINTS",
    "POINT_ALPHA",
    "add_boxes",
    "animation_name",
    "cloud_bands",
    "flags_off",
    "png",
    "render_animation",
    "render_views",
    "renderer",
    "scene_option",
]

MAX_POINTS = 20_000


ENVELOPE_RGBA = (0.25, 0.5, 0.85, 0.28)
BELOW_FLOOR_RGBA = (0.9, 0.5, 0.2, 0.16)  # the envelope's part below the floor
SIDE_ELEVATION_DEG = 12.0  # the side renders look down this much, so that the floor shows
TAUBIN = {"lamb": 0.5, "nu": 0.53, "iterations": 60}  # trimesh.smoothing.filter_taubin, display only
_MARGIN = 1.08  # the frame's room around the envelope's bounding box


def display_parts(envelope: Envelope, floor_z: float = 0.0) -> list[tuple[ArrayF, npt.NDArray[np.int64], tuple]]:
    """The envelope as displayed: Taubin-smoothed, cut at the floor; ``(vertices, faces, rgba)`` above, below."""
    import trimesh

    mesh = envelope.trimesh().copy()
    trimesh.smoothing.filter_taubin(mesh, **TAUBIN)
    out = []
    for sign, rgba in ((1.0, ENVELOPE_RGBA), (-1.0, BELOW_FLOOR_RGBA)):
        part = trimesh.intersections.slice_mesh_plane(mesh, [0.0, 0.0, sign], [0.0, 0.0, floor_z], cap=False)
        if part is not None and len(part.faces):
            out.append((np.asarray(part.vertices), np.asarray(part.faces, dtype=np.int64), rgba))
    return out


def _scene_model(robot: Robot, envelope: Envelope | None, cloud: ArrayF | None = None, size: float = 0.0
                 ) -> mujoco.MjModel:  # fmt: skip
    """The robot's scene, with the envelope as a translucent, collision-free mesh in the world if given, and the
    points ``cloud`` as boxes of half-edge ``size`` (:func:`_add_cloud`)."""
    if envelope is None and (cloud is None or not len(cloud)):
        return compile_model(robot)
    spec = mujoco.MjSpec.from_string(build_scene(robot), include={f"{robot.name}.xml": build_mjcf(robot).encode()})
    parts = display_parts(envelope) if envelope is not None else []
    for k, (verts, faces, rgba) in enumerate(parts):
        _add_mesh(spec, f"mjws_envelope{k}", verts, faces, rgba, smooth=True)
    if cloud is not None and len(cloud):
        _add_cloud(spec, cloud, size)
    return spec.compile()


def _add_mesh(spec: mujoco.MjSpec, name: str, verts: ArrayF, faces: npt.NDArray[np.int64], rgba: Sequence[float],
              smooth: bool) -> None:  # fmt: skip
    """A collision-free mesh geom in the world, in the visual geoms' group."""
    mesh = spec.add_mesh()
    mesh.name = name
    mesh.uservert = verts.astype(np.float32).ravel().tolist()
    mesh.userface = faces.astype(np.int32).ravel().tolist()
    mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
    # smooth: shade the envelope's marching-cubes facets as the smooth surface they approximate (a box's faces: flat)
    mesh.smoothnormal = smooth
    geom = spec.worldbody.add_geom()
    geom.type = mujoco.mjtGeom.mjGEOM_MESH
    geom.meshname = mesh.name
    geom.rgba = list(rgba)
    geom.contype = geom.conaffinity = 0
    geom.group = 2


#: Height bands of the point cloud's colours (:func:`_add_cloud`).
CLOUD_BANDS = 64
POINT_ALPHA = 0.85
# A box as 24 vertices (4 per face, so its faces shade flat) and 12 triangles, corners at ±1.
_CORNERS = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])
_QUADS = ((0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3))
_BOX_VERTS = np.array([_CORNERS[i] for quad in _QUADS for i in quad])
_BOX_FACES = np.array([(4 * f + a, 4 * f + b, 4 * f + c) for f in range(6) for a, b, c in ((0, 1, 2), (0, 2, 3))])


def cloud_bands(points: ArrayF) -> tuple[npt.NDArray[np.int64], ArrayF]:
    """Each point's height band (``0 … CLOUD_BANDS - 1``, the lowest to the highest point's height in equal steps)
    and each band's colour: viridis at the band's middle, alpha :data:`POINT_ALPHA`."""
    z = points[:, 2]
    t = (z - z.min()) / max(float(np.ptp(z)), 1e-9)
    band = np.minimum((t * CLOUD_BANDS).astype(np.int64), CLOUD_BANDS - 1)
    colours = matplotlib.colormaps["viridis"]((np.arange(CLOUD_BANDS) + 0.5) / CLOUD_BANDS)
    colours[:, 3] = POINT_ALPHA
    return band, colours


def _add_cloud(spec: mujoco.MjSpec, points: ArrayF, size: float) -> None:
    """The points as boxes of half-edge ``size``, coloured by height: one mesh per height band
    (:func:`cloud_bands`), so that the renderer draws a few dozen geoms, not one per point (3000 translucent geoms
    took ~4× a 400 px frame's time with llvmpipe; docs/performance.md)."""
    band, colours = cloud_bands(points)
    for b in np.unique(band):
        pts = points[band == b]
        verts = (pts[:, None, :] + size * _BOX_VERTS[None]).reshape(-1, 3)
        faces = (np.arange(len(pts))[:, None, None] * len(_BOX_VERTS) + _BOX_FACES[None]).reshape(-1, 3)
        _add_mesh(spec, f"mjws_points{b}", verts, faces, colours[b], smooth=False)


def _frame(model: mujoco.MjModel, robot: Robot, envelope: Envelope) -> None:
    """Each named camera moved (its direction kept) to frame the envelope's bounding box and the mount, and the
    floor sized to that box."""
    lo = np.minimum(envelope.vertices.min(axis=0), robot.base[:3, 3])
    hi = np.maximum(envelope.vertices.max(axis=0), robot.base[:3, 3])
    centre = (lo + hi) / 2
    corners = np.array(list(itertools.product(*zip(lo, hi, strict=True)))) - centre
    for name in VIEW_NAMES:
        cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name)
        flat = np.zeros(9)
        mujoco.mju_quat2Mat(flat, model.cam_quat[cam])
        R = flat.reshape(3, 3)  # columns: image x, image y, towards the camera
        half = _MARGIN * float(np.abs(corners @ R[:, :2]).max())
        depth = float(np.abs(corners @ R[:, 2]).max())
        if model.cam_projection[cam] == mujoco.mjtProjection.mjPROJ_ORTHOGRAPHIC:
            model.cam_fovy[cam] = 2.0 * half  # an orthographic camera's fovy is the frame's height [m]
            dist = depth + 2.0 * half
        else:
            dist = depth + half / np.tan(np.radians(model.cam_fovy[cam]) / 2.0)
        model.cam_pos[cam] = centre + dist * R[:, 2]
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    if floor >= 0:
        model.geom_pos[floor][:2] = centre[:2]
        model.geom_size[floor][:2] = _MARGIN * (hi[:2] - lo[:2]) / 2


def _tilt_side_cameras(model: mujoco.MjModel, robot: Robot) -> None:
    """Turns the ``side_*`` cameras about their horizontal axis through the point of their optical axis
    nearest the mount, so that they look down by :data:`SIDE_ELEVATION_DEG` (the saved scene is unchanged)."""
    for name in VIEW_NAMES:
        if not name.startswith("side"):
            continue
        cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name)
        flat = np.zeros(9)
        mujoco.mju_quat2Mat(flat, model.cam_quat[cam])
        R = flat.reshape(3, 3)
        right, forward = R[:, 0], -R[:, 2]
        pos = model.cam_pos[cam].copy()
        dist = float((robot.base[:3, 3] - pos) @ forward)
        lookat = pos + dist * forward
        turn = np.zeros(4)
        mujoco.mju_axisAngle2Quat(turn, right, -np.radians(SIDE_ELEVATION_DEG))
        q = np.zeros(4)
        mujoco.mju_mulQuat(q, turn, model.cam_quat[cam])
        Rt = np.zeros(9)
        mujoco.mju_quat2Mat(Rt, turn)
        model.cam_quat[cam] = q
        model.cam_pos[cam] = lookat - dist * (Rt.reshape(3, 3) @ forward)


@contextmanager
def renderer(
    robot: Robot, size: int, envelope: Envelope | None = None, cloud: ArrayF | None = None, box: float = 0.0
) -> Iterator[tuple[mujoco.Renderer, mujoco.MjModel, mujoco.MjData]]:
    """Yields ``(mujoco.Renderer, MjModel, MjData)`` for the robot's scene (with the translucent envelope
    mesh if given, and the points ``cloud`` as boxes of half-edge ``box`` coloured by height; the side cameras
    looking slightly down); closes the GL context after.

    Raises:
        RenderError: No OpenGL context (the message names the cause and the fix).
    """
    if _gl.GL_PROBLEM is not None:
        raise RenderError(f"no offscreen rendering: {_gl.GL_PROBLEM}; {_gl.FIX}")
    model = _scene_model(robot, envelope, cloud, box)
    _tilt_side_cameras(model, robot)
    if envelope is not None:
        _frame(model, robot, envelope)  # after the tilt: the frame fits the tilted view
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, size)
    model.vis.global_.offheight = max(model.vis.global_.offheight, size)
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    if floor >= 0:
        model.geom_rgba[floor] = [0.55, 0.6, 0.65, 0.35]
        model.geom_matid[floor] = -1
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home"))
    mujoco.mj_forward(model, data)
    try:
        r = mujoco.Renderer(model, height=size, width=size, max_geom=MAX_POINTS + 2000)
    except Exception as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RenderError(f"no OpenGL context for offscreen rendering ({first}); {_gl.FIX}") from None
    try:
        yield r, model, data
    finally:
        r.close()


def scene_option() -> mujoco.MjvOption:
    opt = mujoco.MjvOption()
    opt.geomgroup[:] = 0
    opt.geomgroup[0] = opt.geomgroup[2] = 1  # the floor and the visual geoms, not the collision ones
    return opt


def flags_off(scene: mujoco.MjvScene) -> None:
    scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
    scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0


def add_boxes(scene: mujoco.MjvScene, points: ArrayF, colours: ArrayF, size: float) -> None:
    """Appends one box of half-edge ``size`` per point with its RGBA colour, as many as the scene holds."""
    half = np.array([size, size, size])
    eye = np.eye(3).ravel()
    n0 = scene.ngeom
    room = scene.maxgeom - n0
    for k, (p, c) in enumerate(zip(points[:room], colours[:room], strict=False)):
        mujoco.mjv_initGeom(scene.geoms[n0 + k], mujoco.mjtGeom.mjGEOM_BOX, half, p, eye, c.astype(np.float32))
    scene.ngeom = n0 + min(room, len(points))


def png(pixels: npt.NDArray[np.uint8]) -> bytes:
    buf = io.BytesIO()
    iio.imwrite(buf, pixels, extension=".png")
    return buf.getvalue()


def render_views(
    robot: Robot,
    ws: Workspace,
    out_dir: str | Path,
    *,
    size: int = 1200,
    envelope: Envelope | None = None,
    dots: bool | None = None,
) -> list[Path]:
    """Writes ``render_{iso,top,side_xz,side_yz}.png``: the arm at home inside the translucent ``envelope``
    mesh, or inside the workspace subsample as dots (``dots``; default: dots only without an envelope).

    Raises:
        RenderError: No OpenGL context.
    """
    dots = envelope is None if dots is None else dots
    pts = ws.points[:MAX_POINTS] if dots else ws.points[:0]
    box = max(0.002, 0.0025 * robot.reach_bound())
    written = []
    with renderer(robot, size, envelope, pts, box) as (r, _model, data):
        opt = scene_option()
        for view in VIEW_NAMES:
            r.update_scene(data, camera=view, scene_option=opt)
            flags_off(r.scene)
            written.append(atomic_write_bytes(Path(out_dir) / f"render_{view}.png", png(r.render())))
    return written


def render_animation(
    robot: Robot, ws: Workspace, out_path: str | Path, *, size: int = 400, frames: int = 48, seed: int = 0
) -> Path:
    """An animation (MP4 or GIF, by ``out_path``'s suffix) of the arm moving through sampled configurations,
    the tool's trail drawn.

    The arm moves along smooth joint-space paths between seeded configurations inside the
    limits (kinematics only), seen from the ``iso`` camera over the workspace cloud.
    """
    rng = np.random.default_rng(seed)
    keys = np.vstack([robot.home, random_configurations(robot, 3, rng, low=0.15, width=0.7), robot.home])
    t = np.linspace(0.0, len(keys) - 1, frames)
    k = np.minimum(t.astype(int), len(keys) - 2)
    s = t - k
    s = s * s * (3 - 2 * s)
    path = keys[k] + (keys[k + 1] - keys[k]) * s[:, None]
    trail = robot.fk(path)[:, :3, 3]
    cloud = ws.points[:3000]
    box = max(0.002, 0.0025 * robot.reach_bound())
    images = []
    with renderer(robot, size, None, cloud, box * 0.8) as (r, model, data):
        opt = scene_option()
        qadr = [int(model.jnt_qposadr[model.joint(name).id]) for name in robot.joint_names]
        for f, q in enumerate(path):
            data.qpos[qadr] = q
            mujoco.mj_kinematics(model, data)
            r.update_scene(data, camera="iso", scene_option=opt)
            flags_off(r.scene)
            scene = r.scene
            for a, b in itertools.pairwise(trail[: f + 1]):
                if scene.ngeom >= scene.maxgeom:
                    break
                g = scene.geoms[scene.ngeom]
                mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.eye(3).ravel(),
                                    np.array([0.9, 0.1, 0.2, 1.0], np.float32))  # fmt: skip
                mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.006, a, b)
                scene.ngeom += 1
            images.append(r.render().copy())
    out = Path(out_path)
    if out.suffix.lower() == ".mp4":
        with tempfile.TemporaryDirectory() as tmp:  # the encoder wants a file name ending .mp4
            iio.imwrite(Path(tmp) / "a.mp4", np.stack(images), plugin="FFMPEG", fps=20, macro_block_size=8)
            return atomic_write_bytes(out, (Path(tmp) / "a.mp4").read_bytes())
    buf = io.BytesIO()
    iio.imwrite(buf, np.stack(images), extension=".gif", duration=50, loop=0)
    return atomic_write_bytes(out, buf.getvalue())


def animation_name() -> str:
    """``animation.mp4`` where an MP4 encoder is installed (``pip install mjws[video]``), else ``animation.gif``."""
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return "animation.gif"
    return "animation.mp4"
