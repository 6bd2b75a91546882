"""Outer and inner bounds of a voxel cover, as closed meshes with a guarantee, and the outer margin.

Both are cut by marching cubes from an exact distance field on the lattice of half-voxel nodes (the voxel
corners, face and edge midpoints and centres; spacing ``s = h/2``). The cover is a union of closed voxel
boxes whose corners are nodes, so the nearest point of the cover (or of its complement) to a node is a
node too: the Euclidean distance transform of the nodes (:mod:`mjws.workspace.edt`, SciPy's bit for bit) *is*
the distance to the set there.

* **outer** — the field ``T − dist(·, cover)`` with ``T = m + √3·s``: a point ``p`` within ``m`` of the
  cover has every corner of its marching cube within ``m + √3·s`` of it (the distance is 1-Lipschitz, the
  cube's diagonal is ``√3·s``), so every corner is positive and marching cubes puts ``p`` inside. Every
  sample lies in an occupied voxel, so the mesh contains every sampled point grown by ``m``.
* **inner** — the field ``dist(·, complement) − T`` with ``T = h + √3·s``: a point inside the mesh has a
  positive corner within ``√3·s``, so it is at least one voxel deep inside the cover. The cover holds a
  sample in each of its voxels, so every point of the inner mesh is within ``√3·h`` of a reached point;
  measured, at least 99.9 % are reached within ``h/2`` (:data:`INNER_REACH_VOXELS`) by position-only IK, nearly
  all exactly (every bundled arm; ``tests/workspace/test_bounds.py``). What it cannot see is an unreachable
  slit thinner than a voxel inside the cover (the 6-DOF WAM has one near its plane of symmetry: 1 cm deep).

The outer **margin** ``m`` covers the boundary not yet sampled: the convergence estimate of the volume
still missing, ``ΔV = max(ρ·V, V_Chao1)`` (``ρ`` the geometric tail of the last doublings' growth, or the last
doubling's relative growth where the tail has no estimate; ``V_Chao1`` the unseen-voxel estimate of
:mod:`mjws.workspace.convergence`), spread over the best-estimate surface of area ``A``: ``m = ΔV / A``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

import numpy as np

from mjws._types import ArrayF
from mjws.core.limits import check_memory
from mjws.errors import ArgumentError
from mjws.workspace.edt import distance_transform

if TYPE_CHECKING:
    import trimesh

    from mjws.workspace.result import Workspace

__all__ = [
    "INNER_DEPTH_VOXELS",
    "INNER_REACH_VOXELS",
    "OuterDistances",
    "bound_surface",
    "cover_nodes",
    "missing_volume",
    "outer_margin",
    "outer_pad",
]

#: How deep inside the cover the inner mesh lies, at least [voxels].
INNER_DEPTH_VOXELS = 1.0
#: The inner bound's stated distance [voxels]: ≥ 99.9 % of the points inside it are reached this close (tested).
INNER_REACH_VOXELS = 0.5
_BYTES_PER_NODE = 40  # the masks, the squared distance (int64), the distance and the field (float64), with slack


def missing_volume(ws: Workspace) -> float:
    """The volume still unsampled by the convergence estimate, ``max(ρ·V, V_Chao1)`` [m³] (module doc)."""
    rho = ws.est_remaining_rel
    if rho is None:
        hist = ws.convergence
        rho = (hist[-1][1] - hist[-2][1]) / hist[-1][1] if len(hist) >= 2 and hist[-1][1] > 0 else 0.0
    return max(max(rho, 0.0) * ws.volume_m3, ws.chao1_missing_m3)


def outer_margin(ws: Workspace, area_m2: float) -> float:
    """The outer bound's margin ``m = ΔV / A`` [m]: the missing volume spread over the surface ``A`` [m²]."""
    return missing_volume(ws) / area_m2 if area_m2 > 0 else 0.0


def _crop(a: np.ndarray, first: tuple[int, int, int], node_shape: tuple[int, ...]) -> np.ndarray:
    """The voxels ``first …`` of ``a`` matching ``node_shape`` half-voxel nodes, 0 (no bound) outside ``a``."""
    n = [(k - 1) // 2 for k in node_shape]
    out = np.zeros(n, dtype=np.float32)
    src = tuple(slice(max(f, 0), min(f + k, m)) for f, k, m in zip(first, n, a.shape, strict=True))
    dst = tuple(slice(sl.start - f, sl.stop - f) for sl, f in zip(src, first, strict=True))
    out[dst] = a[src]
    return out


def cover_nodes(occ: np.ndarray, pad: int) -> tuple[np.ndarray, np.ndarray, tuple[int, int, int]]:
    """The half-voxel nodes of the cover's bounding box grown by ``pad`` voxels: which lie in the closed
    cover, which in the closed complement, and the first voxel of the box (per axis)."""
    from scipy import ndimage

    idx = np.nonzero(occ)
    lo = [int(a.min()) for a in idx]
    hi = [int(a.max()) + 1 for a in idx]
    nodes = [2 * (b - a + 2 * pad) + 1 for a, b in zip(lo, hi, strict=True)]
    check_memory(
        _BYTES_PER_NODE * math.prod(nodes),
        f"the bound's distance field ({' × '.join(map(str, nodes))} half-voxel nodes)",
        "use a larger voxel, or more samples (a large outer margin means the sampling is far from converged)",
    )
    crop = np.pad(occ[lo[0] : hi[0], lo[1] : hi[1], lo[2] : hi[2]], pad)
    centres = np.zeros([2 * n + 1 for n in crop.shape], dtype=bool)
    centres[1::2, 1::2, 1::2] = crop
    cube = np.ones((3, 3, 3), dtype=bool)
    inside = ndimage.binary_dilation(centres, cube)  # the 27 nodes of each occupied voxel's closed box
    centres[1::2, 1::2, 1::2] = ~crop
    outside = ndimage.binary_dilation(centres, cube)
    outside[[0, -1], :, :] = outside[:, [0, -1], :] = outside[:, :, [0, -1]] = True
    return inside, outside, (lo[0] - pad, lo[1] - pad, lo[2] - pad)


def _node_lower_bound(near: np.ndarray, voxel: float) -> np.ndarray:
    """A lower bound of the distance to a set at every half-voxel node, from lower bounds ``near`` of it at the
    voxel centres: the distance is 1-Lipschitz, so at a node it is at least the largest of its adjacent centres'
    values less their common distance to it (0, h/2, √2·h/2 or √3·h/2)."""
    out = near.astype(np.float32)
    evens = np.zeros([2 * n + 1 for n in near.shape], dtype=np.int8)
    for a in range(3):
        n = out.shape[a]
        shape = list(out.shape)
        shape[a] = 2 * n + 1
        up = np.empty(shape, dtype=np.float32)
        sl = [slice(None)] * 3
        sl[a] = slice(1, None, 2)
        up[tuple(sl)] = out
        lo = np.take(out, [0], axis=a)
        pair = np.maximum(
            np.concatenate([lo, out], axis=a), np.concatenate([out, np.take(out, [n - 1], axis=a)], axis=a)
        )
        sl[a] = slice(0, None, 2)
        up[tuple(sl)] = pair
        out = up
        along = [1, 1, 1]
        along[a] = 2 * n + 1
        evens += (np.arange(2 * n + 1) % 2 == 0).astype(np.int8).reshape(along)
    return out - (voxel / 2.0) * np.sqrt(evens.astype(np.float32))


def _outer_threshold(margin: float, voxel: float) -> float:
    """The outer field's threshold ``T = m + √3·s`` [m] (``s = h/2``, the node spacing; the module doc)."""
    return margin + math.sqrt(3.0) * (voxel / 2.0) * (1.0 + 1e-9)


def outer_pad(margin: float, voxel: float) -> int:
    """The voxels the outer bound's node box extends past the cover for ``margin`` [m]: the field's threshold
    ``T`` and two more."""
    return math.ceil(_outer_threshold(margin, voxel) / voxel) + 2


class OuterDistances:
    """The distance [half-voxel nodes] of each node of a cover's box grown by ``pad`` voxels to the closed cover,
    computed once (the Euclidean distance transform) for the outer bounds of several margins.

    :meth:`at` gives the box of a smaller pad as a slice of it: the cover's nodes are the same in both boxes (the
    larger one only adds nodes outside it), so each node's distance to the nearest of them is the same number, and
    the mesh cut from the slice is the one :func:`bound_surface` cuts alone (tested)."""

    def __init__(self, ws_grid: np.ndarray, pad: int) -> None:
        inside, _, self.first = cover_nodes(np.asarray(ws_grid) > 0, pad)
        self.pad, self.nodes = pad, distance_transform(~inside)

    def at(self, pad: int) -> tuple[np.ndarray, tuple[int, int, int]] | None:
        """The node distances and first voxel of the box grown by ``pad`` voxels; ``None`` past this one's pad."""
        if pad > self.pad:
            return None
        d, k = 2 * (self.pad - pad), self.pad - pad
        nodes = self.nodes[d : self.nodes.shape[0] - d, d : self.nodes.shape[1] - d, d : self.nodes.shape[2] - d]
        first = (self.first[0] + k, self.first[1] + k, self.first[2] + k)
        return nodes, first


def bound_surface(
    ws_grid: np.ndarray,
    origin: ArrayF,
    voxel: float,
    bound: Literal["outer", "inner"],
    margin: float = 0.0,
    *,
    near: np.ndarray | None = None,
    distances: OuterDistances | None = None,
) -> trimesh.Trimesh:
    """The outer (grown by ``margin`` [m]) or inner bound of the cover of ``ws_grid > 0`` (module doc).

    ``near``: for the outer bound, lower bounds [m] of the distance of each voxel centre to the set the cover
    covers (the arm's geoms, :mod:`mjws.workspace.arm`); the field then uses the larger of the two lower bounds.
    ``distances``: the outer bound's node distances of this cover, made once for several bounds
    (:class:`OuterDistances`); the same mesh as without."""
    import trimesh
    from skimage import measure

    occ = np.asarray(ws_grid) > 0
    if not occ.any():
        raise ArgumentError("the cover is empty: no bound")
    s = voxel / 2.0
    diag = math.sqrt(3.0) * s
    if bound == "outer":
        t = _outer_threshold(margin, voxel)
        pad = outer_pad(margin, voxel)
        cropped = distances.at(pad) if distances is not None else None
        if cropped is None:
            inside, _, first = cover_nodes(occ, pad)
            nodes = distance_transform(~inside)
        else:
            nodes, first = cropped
        dist = nodes * s
        if near is not None:
            dist = np.maximum(dist, _node_lower_bound(_crop(near, first, nodes.shape), voxel))
        field = t - dist
    else:
        t = INNER_DEPTH_VOXELS * voxel + diag * (1.0 + 1e-9)
        _, outside, first = cover_nodes(occ, 2)
        field = distance_transform(~outside) * s - t
        if field.max() <= 0.0:
            raise ArgumentError(
                f"no part of the workspace is more than {t:.3g} m deep inside its voxel cover: no inner bound at "
                f"{voxel:g} m (use a smaller voxel)"
            )
    verts, faces, _, _ = measure.marching_cubes(
        field, level=0.0, spacing=(s,) * 3, method="lewiner", allow_degenerate=False
    )
    corner = np.asarray(origin) + np.asarray(first) * voxel
    return trimesh.Trimesh(verts + corner, faces[:, ::-1], process=True)
