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
