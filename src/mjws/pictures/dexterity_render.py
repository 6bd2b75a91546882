"""A MuJoCo render of the arm at home inside its dexterity map: the cells as boxes coloured by index.

The reached cells on the mounting-frame voxel lattice (for a map of (ρ, ζ) rings, the ring through
each voxel's centre) are drawn as boxes of 0.6 voxel, coloured by reachability index with the
cross-sections' red-to-blue map, and cut away on the camera's side of the vertical plane through
joint 1's axis so that the arm and the inside of the map both show.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib
import mujoco
import numpy as np

from mjws.core.io import atomic_write_bytes
from mjws.pictures.render import MAX_POINTS, add_boxes, flags_off, png, renderer, scene_option

if TYPE_CHECKING:
    from mjws.dexterity.map import DexterityMap
    from mjws.kinematics.robot import Robot

__all__ = ["dexterity_cells", "render_dexterity"]


def dexterity_cells(m: DexterityMap) -> tuple[np.ndarray, np.ndarray]:
    """Centres ``(K, 3)`` [m, mounting frame] and reachability index ``(K,)`` of the reached voxels."""
    v = m.voxel_m
    if m.symmetry == "revolution":
        c = np.asarray(m.axis[:3])
        n = m.cell_shape[0]
        ticks = (np.arange(-n, n) + 0.5) * v
        grid = np.stack(np.meshgrid(ticks, ticks, ticks, indexing="ij"), axis=-1).reshape(-1, 3) + c
    else:
        ix = np.stack(np.meshgrid(*[np.arange(k) for k in m.shape], indexing="ij"), axis=-1).reshape(-1, 3)
        grid = np.asarray(m.grid_origin_m) + (ix + 0.5) * v
    T = np.tile(np.eye(4), (len(grid), 1, 1))
    T[:, :3, 3] = grid
    cell, _, _ = m._cells(T)
    hit = cell >= 0
    hit[hit] = m.hits.reshape(-1)[cell[hit]] > 0
    return grid[hit], m.index().reshape(-1)[cell[hit]]


def render_dexterity(robot: Robot, m: DexterityMap, out_path: str | Path, *, size: int = 800) -> Path:
    """Writes the ``iso`` view of the arm at home inside its reached cells coloured by index; returns the path.

    Raises:
        RenderError: No OpenGL context.
    """
    centres, index = dexterity_cells(m)
    with renderer(robot, size) as (r, model, data):
        cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, "iso")
        eye = model.cam_pos[cam]
        axis = np.asarray(m.axis[:6]) if m.axis else np.concatenate([robot.base[:3, 3], robot.base[:3, 2]])
        a = axis[3:6]
        towards = (eye - axis[:3]) - ((eye - axis[:3]) @ a) * a  # the camera's side, across the axis
        far = (centres - axis[:3]) @ towards <= 0.0
        pts, idx = centres[far], index[far]
        if len(pts) > MAX_POINTS:  # keep the most dexterous cells when the scene cannot hold all
            keep = np.argsort(-idx, kind="stable")[:MAX_POINTS]
            pts, idx = pts[keep], idx[keep]
        colours = matplotlib.colormaps["RdYlBu_r"](idx)
        colours[:, 3] = 0.9
        r.update_scene(data, camera="iso", scene_option=scene_option())
        flags_off(r.scene)
        add_boxes(r.scene, pts, colours, 0.3 * m.voxel_m)
        return atomic_write_bytes(Path(out_path), png(r.render()))
