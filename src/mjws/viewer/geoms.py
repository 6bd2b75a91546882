"""MuJoCo geoms as triangle meshes: the arm's visual geoms per DH frame, and a cell's static geoms.

The arm is drawn from its generated model (:func:`~mjws.formats.mjcf.build_mjcf`): each visual geom
(group 2) rides on the DH frame whose site ``frame<k>`` sits on its body, at the fixed pose
``frame_k⁻¹ · geom`` that MuJoCo's own kinematics gives at ``home``. A viewer then places it at
``Robot.fk(q, frame=k) · local`` — the analytic chain, which ``mjws check`` proves equal to MuJoCo's.
A cell's geoms are static and placed where MuJoCo puts them in the world.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.formats.mjcf import compile_model

if TYPE_CHECKING:
    import trimesh

    from mjws.kinematics.robot import Robot
    from mjws.placement.cell import Cell

__all__ = ["VISUAL_GROUP", "Part", "arm_parts", "cell_parts", "frame_poses", "geom_mesh"]

VISUAL_GROUP = 2  # the generated model's visual geoms (Menagerie's convention; collision geoms are group 3)
_PLANE_HALF_M = 2.0  # the half-size drawn for an infinite plane (MuJoCo's size 0)


@dataclass(frozen=True, eq=False)
class Part:
    """One geom as a mesh.

    Attributes:
        name: The geom's name, or ``geom<id>``.
        vertices: ``(V, 3)`` in the geom's own frame [m].
        faces: ``(F, 3)`` vertex indices.
        rgba: ``(4,)`` colour in [0, 1].
        frame: The DH frame the geom rides on (``0..n_joints``), or None for the world (a cell's geoms).
        local: ``(4, 4)`` the geom's pose in that frame (in the world for ``frame=None``).
    """

    name: str
    vertices: ArrayF
    faces: npt.NDArray[np.int64]
    rgba: ArrayF
    frame: int | None
    local: ArrayF

    def trimesh(self) -> trimesh.Trimesh:
        """The mesh (geom frame) as a :class:`trimesh.Trimesh`."""
        import trimesh

        return trimesh.Trimesh(self.vertices, self.faces, process=False)


def geom_mesh(model: mujoco.MjModel, g: int) -> tuple[ArrayF, npt.NDArray[np.int64]]:
    """Vertices ``(V, 3)`` [m, geom frame] and faces of geom ``g`` of a compiled model (primitives tessellated)."""
    import trimesh.creation as tc

    kind, size = int(model.geom_type[g]), model.geom_size[g]
    G = mujoco.mjtGeom
    if kind == G.mjGEOM_MESH:
        m = int(model.geom_dataid[g])
        v0, nv = int(model.mesh_vertadr[m]), int(model.mesh_vertnum[m])
        f0, nf = int(model.mesh_faceadr[m]), int(model.mesh_facenum[m])
        return model.mesh_vert[v0 : v0 + nv].astype(np.float64), model.mesh_face[f0 : f0 + nf].astype(np.int64)
    if kind == G.mjGEOM_BOX:
        mesh = tc.box(extents=2.0 * size)
    elif kind == G.mjGEOM_SPHERE:
        mesh = tc.icosphere(subdivisions=2, radius=float(size[0]))
    elif kind == G.mjGEOM_ELLIPSOID:
        mesh = tc.icosphere(subdivisions=2, radius=1.0)
        mesh.vertices = mesh.vertices * size
    elif kind == G.mjGEOM_CAPSULE:
        mesh = tc.capsule(height=2.0 * float(size[1]), radius=float(size[0]), count=[16, 16])
    elif kind == G.mjGEOM_CYLINDER:
        mesh = tc.cylinder(radius=float(size[0]), height=2.0 * float(size[1]), sections=24)
    elif kind == G.mjGEOM_PLANE:
        hx, hy = (float(s) if s > 0 else _PLANE_HALF_M for s in size[:2])
        mesh = tc.box(extents=[2 * hx, 2 * hy, 1e-3])
        mesh.apply_translation([0.0, 0.0, -5e-4])  # the plane's surface at z = 0
    else:  # heightfields, SDFs, lines: not drawn
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    return np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)


def _pose(pos: ArrayF, mat: ArrayF) -> ArrayF:
    T = np.eye(4)
    T[:3, :3] = np.asarray(mat).reshape(3, 3)
    T[:3, 3] = pos
    return T


def _rgba(model: mujoco.MjModel, g: int) -> ArrayF:
    mat = int(model.geom_matid[g])
    return np.array(model.mat_rgba[mat] if mat >= 0 else model.geom_rgba[g], dtype=np.float64)


def _name(model: mujoco.MjModel, g: int) -> str:
    return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"


def arm_parts(robot: Robot) -> list[Part]:
    """The visual geoms of ``robot``'s generated model, each on its DH frame (see the module doc)."""
    model = compile_model(robot, scene=False)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)  # home
    mujoco.mj_kinematics(model, data)
    frame_of_body: dict[int, int] = {}
    for k in range(robot.n_joints + 1):
        s = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"frame{k}")
        frame_of_body.setdefault(int(model.site_bodyid[s]), k)
    parts = []
    for g in range(model.ngeom):
        if int(model.geom_group[g]) != VISUAL_GROUP:
            continue
        body = int(model.geom_bodyid[g])
        while body not in frame_of_body and body > 0:  # a body without a site is fixed to its parent
            body = int(model.body_parentid[body])
        if body not in frame_of_body:
            continue  # a geom of the world body: not part of the arm
        k = frame_of_body[body]
        s = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"frame{k}")
        site = _pose(data.site_xpos[s], data.site_xmat[s])
        local = np.linalg.inv(site) @ _pose(data.geom_xpos[g], data.geom_xmat[g])
        v, f = geom_mesh(model, g)
        if len(f):
            parts.append(Part(_name(model, g), v, f, _rgba(model, g), k, local))
    return parts


def cell_parts(cell: Cell) -> list[Part]:
    """The geoms of a cell (its MJCF alone, no arm) where MuJoCo puts them in the world, visible groups only."""
    model = cell.spec().compile()
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    parts = []
    for g in range(model.ngeom):
        if int(model.geom_group[g]) > VISUAL_GROUP or model.geom_rgba[g][3] == 0:
            continue  # MuJoCo's viewer hides groups 3-5 by default; rgba alpha 0 is invisible
        v, f = geom_mesh(model, g)
        if len(f):
            T = _pose(data.geom_xpos[g], data.geom_xmat[g])
            parts.append(Part(_name(model, g), v, f, _rgba(model, g), None, T))
    return parts


def frame_poses(robot: Robot, q: npt.ArrayLike) -> ArrayF:
    """``(n_joints + 1, 4, 4)``: :meth:`Robot.fk` of every DH frame ``0..n_joints`` at ``q`` ``(dof,)``."""
    return np.stack([robot.fk(q, frame=k) for k in range(robot.n_joints + 1)])
