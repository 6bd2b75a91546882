"""The best-estimate surface of the workspace: the occupancy's smoothed iso-surface, moved onto the samples.

First the occupancy grid (voxels hit at least once) is padded, smoothed with a Gaussian of ``σ`` voxels
and cut by marching cubes (scikit-image, Lewiner's topology-consistent variant). The level is not 0.5:
a boundary voxel is occupied whether the true boundary crosses it near its outer or its inner face, so on
average the boundary runs through the *middle* of the boundary voxels — half a voxel inside the cover's
faces, where a smoothed step of width ``σ`` reads ``Φ(0.5/σ)``. Across a face of normal ``n`` the cover
reaches ``(h/2)·(|n_x| + |n_y| + |n_z|)`` past the boundary, so each vertex is then moved inwards along
its normal by ``inset·h·(|n|₁ − 1)`` (``inset = 1/4``, calibrated on a spherical shell). That surface is
right *on average* over a curved boundary, but not on a flat face lying on the lattice: there every
boundary voxel is full, and the surface sits half a voxel inside (−15 % on a 0.34 m box at 2 cm).

Then each vertex is moved onto what the samples say (:func:`project_on_samples`): the robot's own
samples that fall in the boundary voxels (the first ``boundary_samples`` of the workspace's uniform
stream) are searched along the vertex's normal ``n`` — in the cylinder of radius ``h/2`` about the normal
line, from the 24 samples nearest to ``v + (h/2)·n`` — and the vertex moves to the farthest of them along
``n``, the support of the sampled set in that direction, plus the unbiased correction of a uniform
sample's maximum, ``(max − min)/(k − 1)`` over the ``k`` samples found (at most ``0.75·h`` either way).
Where fewer than 8 samples are found the vertex stays. Three passes, each with the normals of the last,
sharpen a box's edges. The support is exact on flat faces at any offset from the lattice; on a concave
boundary of curvature ``κ`` it overshoots by at most ``(h/2)²·κ/2``. Measured (``tests/workspace/test_envelope.py``,
2 cm): boxes from three slides on the lattice and a half and a third of a voxel off it within 0.4 %,
spherical shells within 0.1 %, the hollow torus +0.4 %.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from mjws._types import ArrayF
from mjws.errors import ArgumentError

if TYPE_CHECKING:
    import trimesh

    from mjws.kinematics.robot import Robot
    from mjws.workspace.result import Workspace

__all__ = ["best_surface", "boundary_points", "clean_shells", "iso_level", "project_on_samples", "smoothed_occupancy"]

PAD = 3
#: Samples searched per vertex, the fewest that move it, and the passes (see the module doc).
NEIGHBOURS, MIN_FOUND, PASSES = 24, 8, 3
_CHUNK = 1 << 18


def smoothed_occupancy(ws: Workspace, sigma: float) -> tuple[ArrayF, ArrayF]:
    """The occupancy grid padded by a few voxels and Gaussian-smoothed (``σ`` voxels), and the position
    of its element ``(0, 0, 0)``'s centre [m]."""
    from scipy import ndimage

    occ = np.pad((ws.grid > 0).astype(np.float64), PAD)
    field = ndimage.gaussian_filter(occ, sigma, mode="constant")
    corner = np.asarray(ws.grid_origin_m) + (0.5 - PAD) * ws.voxel_m
    return field, corner


def iso_level(sigma: float) -> float:
    """The smoothed field's value at the centre of a boundary voxel of a flat face, half a voxel inside the
    cover (see the module doc): with the filter's own discrete kernel ``w``, ``Σ_{k≥0} w(k) = ½ + w(0)/2``."""
    from scipy import ndimage

    impulse = np.zeros(64)
    impulse[32] = 1.0
    return 0.5 + 0.5 * float(ndimage.gaussian_filter1d(impulse, sigma, mode="constant")[32])


def clean_shells(mesh: trimesh.Trimesh, min_component: float) -> tuple[trimesh.Trimesh, int]:
    """``mesh`` without the shells enclosing less than ``min_component`` of the total, and the shells kept.

    The shells are ``mesh.split``'s (trimesh's connected components of its face adjacency, in its order) and only
    the kept ones are made into meshes: an arm's swept volume holds thousands of voxel-sized bubbles (7411 in the
    Smokie's at 4 cm), and a mesh per shell took seconds. Each shell's volume is the divergence-theorem sum over its
    faces, ``|Σ v₀·(v₁ × v₂)| / 6`` about the mesh's box centre, as trimesh computes one shell's about its own (the
    same number for a closed shell, but for rounding: the kept shells are the same, checked on every bundled arm's
    envelopes against ``mesh.split``)."""
    import trimesh

    faces = np.asarray(mesh.faces)
    if not len(faces):
        raise ArgumentError("no closed shell left after dropping the small ones")  # pragma: no cover
    components = trimesh.graph.connected_components(mesh.face_adjacency, nodes=np.arange(len(faces)), min_len=1)
    label = np.empty(len(faces), dtype=np.int64)
    for c, members in enumerate(components):
        label[members] = c
    verts = np.asarray(mesh.vertices)
    tri = verts[faces] - (verts.min(axis=0) + verts.max(axis=0)) / 2.0
    six = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2]))
    vols = np.abs(np.bincount(label, weights=six, minlength=len(components))) / 6.0
    kept = [components[c] for c in np.flatnonzero(vols >= min_component * vols.sum())]
    if not kept:
        raise ArgumentError("no closed shell left after dropping the small ones")  # pragma: no cover
    parts = mesh.submesh(kept, only_watertight=False, repair=True)  # as mesh.split makes each shell
    if not isinstance(parts, list):  # pragma: no cover - submesh returns a list unless told to append
        parts = [parts]
    joined = trimesh.util.concatenate(parts) if len(parts) > 1 else parts[0]
    if not isinstance(joined, trimesh.Trimesh):  # pragma: no cover
        raise TypeError(f"unexpected mesh type {type(joined).__name__}")
    return joined, len(kept)


def best_surface(ws: Workspace, sigma: float, min_component: float, inset: float) -> tuple[trimesh.Trimesh, int]:
    """The smoothed occupancy's iso-surface with the inset (the module doc's first step), and its shells."""
    import trimesh
    from skimage import measure

    field, corner = smoothed_occupancy(ws, sigma)
    level = iso_level(sigma)
    if field.max() <= level:
        raise ArgumentError(
            f"{ws.robot}: no voxel block of the workspace is solid enough for an envelope at {ws.voxel_m:g} m "
            f"(it is thinner than ~2 voxels, or {ws.samples:,} samples are too few): use more samples or a smaller "
            "voxel"
        )
    verts, faces, _, _ = measure.marching_cubes(
        field, level=level, spacing=(ws.voxel_m,) * 3, method="lewiner", allow_degenerate=False
    )
    # marching_cubes winds its faces towards the low values' side reversed: flip so normals point out.
    mesh, shells = clean_shells(trimesh.Trimesh(verts + corner, faces[:, ::-1], process=True), min_component)
    if inset:
        # The cover reaches (h/2)·(|n_x| + |n_y| + |n_z|) past a boundary of normal n and the level took
        # h/2 of it; the rest, (|n|₁ − 1)·h/2, is not all the mesh's (smoothing already rounds the
        # staircase), and ``inset`` = 1/4 (half of it) is what brings the closed-form shell to its exact
        # volume — calibrated there, then checked on the partial shell, the torus and every bundled arm.
        n = np.asarray(mesh.vertex_normals)
        mesh.vertices = mesh.vertices - n * (inset * ws.voxel_m * (np.abs(n).sum(axis=1) - 1.0))[:, None]
    return mesh, shells


def boundary_points(ws: Workspace, robot: Robot, samples: int) -> ArrayF:
    """``(M, 3)`` positions [m] of the first ``samples`` of the workspace's uniform stream that land in a
    boundary voxel (an occupied voxel with an empty one among its 26 neighbours), drawn in chunks."""
    from scipy import ndimage

    from mjws.jit.streams import draw_configurations

    occ = ws.grid > 0
    band = occ & ~ndimage.binary_erosion(occ, np.ones((3, 3, 3), dtype=bool), border_value=0)
    origin, top = np.asarray(ws.grid_origin_m), np.asarray(occ.shape) - 1
    out = []
    for start in range(0, samples, _CHUNK):
        q = draw_configurations(robot, ws.seed, start, min(samples, start + _CHUNK))
        p = robot.fk(q, frame=ws.frame)[:, :3, 3]
        idx = np.clip(np.floor((p - origin) / ws.voxel_m).astype(np.int64), 0, top)
        out.append(p[band[idx[:, 0], idx[:, 1], idx[:, 2]]])
    return np.concatenate(out) if out else np.zeros((0, 3))


def project_on_samples(mesh: trimesh.Trimesh, points: ArrayF, voxel: float) -> tuple[trimesh.Trimesh, float]:
    """Each vertex moved to the sampled set's support along its normal (see the module doc), and the share
    of vertices the samples moved in the last pass."""
    import trimesh
    from scipy.spatial import cKDTree

    from mjws.jit.runtime import num_threads

    if len(points) < NEIGHBOURS:
        return mesh, 0.0
    tree = cKDTree(points)
    h = voxel
    moved = 0.0
    for _ in range(PASSES):
        v = np.asarray(mesh.vertices)
        n = np.asarray(mesh.vertex_normals)
        # over mjws's threads (MJWS_NUM_THREADS): each vertex's query is its own, so the same at any count
        d, i = tree.query(v + 0.5 * h * n, k=NEIGHBOURS, distance_upper_bound=1.5 * h, workers=num_threads())
        found = np.isfinite(d)
        rel = points[np.where(found, i, 0)] - v[:, None, :]
        along = np.einsum("vkj,vj->vk", rel, n)
        lateral = np.linalg.norm(rel - along[..., None] * n[:, None, :], axis=2)
        good = found & (lateral <= 0.5 * h)
        k = good.sum(axis=1)
        hi = np.where(good, along, -np.inf).max(axis=1)
        lo = np.where(good, along, np.inf).min(axis=1)
        use = k >= MIN_FOUND
        # The maximum of k uniform draws falls short of the end by (max − min)/(k − 1) on average.
        step = np.where(use, hi + (hi - lo) / np.maximum(k - 1, 1), 0.0)
        step = np.clip(step, -0.75 * h, 0.75 * h)
        mesh = trimesh.Trimesh(v + step[:, None] * n, mesh.faces, process=False)
        moved = float(use.mean())
    return mesh, moved
