"""The envelope as rendered: a smoothed display copy cut at the floor, each camera framed on it."""

from __future__ import annotations

import itertools

import mujoco
import numpy as np

import mjws
from mjws.core.views import VIEW_NAMES
from mjws.pictures.render import _frame, _scene_model, display_parts


def test_display_copy_is_cut_at_the_floor_and_each_camera_frames_it() -> None:
    """The part above the floor and the part below (drawn apart) meet at z = 0; the Taubin-smoothed copy
    stays within half a voxel of the mesh it shows (display only: the files keep the exact mesh); every
    corner of the envelope's bounding box falls inside each orthographic camera's frame, and the frame
    is no more than 1.3 times the box (it was up to twice before)."""
    robot = mjws.load_robot("wam7")
    ws = mjws.sample_workspace(robot, 1_000_000, voxel=0.05)
    env = ws.envelope(boundary_samples=0)
    parts = display_parts(env)
    assert len(parts) == 2
    (above, _, rgba_above), (below, _, rgba_below) = parts
    assert above[:, 2].min() >= -1e-9 and below[:, 2].max() <= 1e-9 and rgba_above != rgba_below
    shown = np.concatenate([above, below])
    r = np.linalg.norm(shown - robot.base[:3, 3], axis=1)
    assert r.max() <= np.linalg.norm(env.vertices - robot.base[:3, 3], axis=1).max() + env.voxel_m / 2
    model = _scene_model(robot, env)
    _frame(model, robot, env)
    lo, hi = env.vertices.min(axis=0), env.vertices.max(axis=0)
    corners = np.array(list(itertools.product(*zip(lo, hi, strict=True))))
    for name in VIEW_NAMES:
        cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name)
        flat = np.zeros(9)
        mujoco.mju_quat2Mat(flat, model.cam_quat[cam])
        R = flat.reshape(3, 3)
        rel = (corners - model.cam_pos[cam]) @ R
        half = model.cam_fovy[cam] / 2  # orthographic: the frame's height [m]; the images are square
        assert model.cam_projection[cam] == mujoco.mjtProjection.mjPROJ_ORTHOGRAPHIC
        assert np.abs(rel[:, :2]).max() <= half and (rel[:, 2] < 0).all()  # in the frame, in front
        assert np.abs(rel[:, :2]).max() >= half / 1.3


def test_the_point_cloud_is_a_box_at_each_point_in_the_colour_of_its_height() -> None:
    """The animation's (and ``dots`` renders') points, made meshes of the model, one per height band: MuJoCo's
    world vertices of each band's mesh are the corners of a box of half-edge ``size`` at each of its points (1e-6 m:
    float32 vertices of values below 1 m), every point in exactly one band, of the heights of that band, drawn in
    viridis at the band's middle with the points' alpha. Control: the colours run from viridis' low end to its top."""
    import matplotlib

    from mjws.pictures.render import CLOUD_BANDS, POINT_ALPHA, cloud_bands

    robot = mjws.load_robot("ur5e")
    pts = np.random.default_rng(0).uniform(-0.6, 0.6, (150, 3))
    size = 0.004
    model = _scene_model(robot, None, pts, size)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    band, colours = cloud_bands(pts)
    z0, dz = pts[:, 2].min(), np.ptp(pts[:, 2]) / CLOUD_BANDS
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    seen = []
    for g in range(model.ngeom):
        mesh = int(model.geom_dataid[g])
        if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH or not model.mesh(mesh).name.startswith("mjws_points"):
            continue
        b = int(model.mesh(mesh).name.removeprefix("mjws_points"))
        adr, n = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
        world = data.geom_xpos[g] + model.mesh_vert[adr : adr + n] @ data.geom_xmat[g].reshape(3, 3).T
        mine = pts[band == b]
        corners = (mine[:, None, :] + size * signs[None]).reshape(-1, 3)
        gap = np.linalg.norm(world[:, None, :] - corners[None], axis=2)
        assert gap.min(axis=0).max() < 1e-6 and gap.min(axis=1).max() < 1e-6  # the same set of corners
        assert np.all(mine[:, 2] >= z0 + b * dz - 1e-12) and np.all(mine[:, 2] <= z0 + (b + 1) * dz + 1e-12)
        np.testing.assert_allclose(model.geom_rgba[g], colours[b], atol=1e-7)
        seen.append(b)
    assert sorted(seen) == sorted(set(band.tolist())) and sum(int((band == b).sum()) for b in seen) == len(pts)
    viridis = matplotlib.colormaps["viridis"]
    np.testing.assert_allclose(colours[[0, -1], :3], viridis([0.5 / CLOUD_BANDS, 1 - 0.5 / CLOUD_BANDS])[:, :3])
    assert np.all(colours[:, 3] == POINT_ALPHA) and band.min() == 0 and band.max() == CLOUD_BANDS - 1
