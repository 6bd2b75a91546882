"""The workspace as a surface: a closed triangle mesh of its boundary, for CAD, renders and drawings.

The occupancy grid (voxels hit at least once) is padded, smoothed with a Gaussian of ``σ`` voxels
and cut by marching cubes (scikit-image, Lewiner's topology-consistent variant). The level is not
0.5: a boundary voxel is occupied whether the true boundary crosses it near its outer or its inner
face, so on average the boundary runs through the *middle* of the boundary voxels — half a voxel
inside the cover's faces, where a smoothed step of width ``σ`` reads ``Φ(0.5/σ)``. That level
removes the cover's overcount across an axis-aligned face. Across a face of normal ``n`` the cover
reaches ``(h/2)·(|n_x| + |n_y| + |n_z|)`` past the boundary, so each vertex is then moved inwards along
its normal by ``inset·h·(|n|₁ − 1)`` (``inset = 1/4``, calibrated on a spherical shell). Measured
(``tests/test_envelope.py``): a full and a partial spherical shell within 0.3 % of their exact volumes,
a hollow torus −1.4 %, every bundled arm within −0.2 … −0.7 % of its continuum volume (inside that
volume's own error). The worst case is a flat face lying *on* the lattice (a box with round limits):
the cover is exact there and the mesh loses half a voxel per face (−15 % on a 0.34 m box at 2 cm).
Components smaller than ``min_component`` of the whole (sampling noise: one-voxel islands and
pinholes) are dropped; inner voids larger than that are kept as inner shells, so the mesh bounds
the workspace as a solid with cavities. trimesh checks the result: watertight, consistently wound,
outward normals, its Euler number (2 per sphere-like shell, 0 per torus-like one).

Vertices are in the mounting frame, in metres (``units="mm"`` on writing scales them).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.core.io import atomic_write_bytes
from mjws.errors import ArgumentError

if TYPE_CHECKING:
    import trimesh

    from mjws.workspace.result import Workspace

__all__ = ["FORMATS", "Envelope", "check_mesh_path", "envelope_mesh", "smoothed_occupancy"]

FORMATS = (".stl", ".ply", ".obj", ".glb")
_PAD = 3


@dataclass(frozen=True, eq=False)
class Envelope:
    """A closed triangle mesh of the workspace's boundary (mounting frame, metres).

    Attributes:
        robot: Robot name.
        vertices: ``(V, 3)`` [m].
        faces: ``(F, 3)`` vertex indices, counter-clockwise seen from outside.
        volume_m3: The enclosed volume (inner voids subtracted).
        watertight, winding_consistent: trimesh's checks.
        euler_number: ``V − E + F`` over all shells.
        shells: Number of connected shells (outer surface and inner voids).
        voxel_m, sigma, level: The grid, the smoothing [voxels] and the iso level used.
    """

    robot: str
    vertices: ArrayF
    faces: npt.NDArray[np.int64]
    volume_m3: float
    watertight: bool
    winding_consistent: bool
    euler_number: int
    shells: int
    voxel_m: float
    sigma: float
    level: float

    def trimesh(self) -> trimesh.Trimesh:
        """The mesh as a :class:`trimesh.Trimesh`."""
        import trimesh

        return trimesh.Trimesh(self.vertices, self.faces, process=False)

    def metrics(self) -> dict[str, Any]:
        return {
            "robot": self.robot,
            "vertices": len(self.vertices),
            "faces": len(self.faces),
            "volume_m3": self.volume_m3,
            "watertight": self.watertight,
            "winding_consistent": self.winding_consistent,
            "euler_number": self.euler_number,
            "shells": self.shells,
            "voxel_m": self.voxel_m,
            "sigma_voxels": self.sigma,
            "level": self.level,
            "frame": "mounting",
        }

    def save(self, path: str | Path, *, units: str = "m") -> Path:
        """Writes the mesh as ``.stl``, ``.ply``, ``.obj`` or ``.glb`` (by suffix), atomically.

        ``units`` ``"m"`` or ``"mm"`` scales the vertices; the units and the frame are written into the
        file's header where the format has one (STL's 80 bytes, PLY and OBJ comments, glTF's extras).
        """
        p = check_mesh_path(path)
        suffix = p.suffix.lower()
        if units not in ("m", "mm"):
            raise ArgumentError(f"units must be 'm' or 'mm', got {units!r}")
        mesh = self.trimesh()
        if units == "mm":
            mesh.apply_scale(1000.0)
        note = f"mjws workspace envelope of {self.robot}; units {units}; mounting frame"
        mesh.metadata["units"] = units
        mesh.metadata["comment"] = note
        if suffix == ".stl":
            data = bytearray(_as_bytes(mesh.export(file_type="stl")))
            data[:80] = note.encode("ascii", "replace")[:80].ljust(80)
            out = bytes(data)
        elif suffix == ".ply":
            ply = _as_bytes(mesh.export(file_type="ply", encoding="binary"))
            out = ply.replace(b"\nelement vertex", f"\ncomment {note}\nelement vertex".encode(), 1)
        elif suffix == ".obj":
            out = f"# {note}\n".encode() + _as_bytes(mesh.export(file_type="obj", include_normals=False))
        else:
            import trimesh

            scene = trimesh.Scene(mesh, metadata={"extras": {"units": units, "frame": "mounting", "comment": note}})
            out = _as_bytes(scene.export(file_type="glb"))
        return atomic_write_bytes(p, out)


def _as_bytes(exported: object) -> bytes:
    """trimesh's ``export`` returns bytes or text by format."""
    if isinstance(exported, str):
        return exported.encode()
    if isinstance(exported, bytes):
        return exported
    raise TypeError(f"unexpected export type {type(exported).__name__}")  # pragma: no cover


def check_mesh_path(path: str | Path) -> Path:
    """``path`` as a :class:`Path` if its suffix names a mesh format mjws writes (:data:`FORMATS`), else one line."""
    p = Path(path)
    if p.suffix.lower() not in FORMATS:
        raise ArgumentError(f"{p}: mesh format must be one of {', '.join(FORMATS)}, got {p.suffix or 'none'!r}")
    return p


def smoothed_occupancy(ws: Workspace, sigma: float) -> tuple[ArrayF, ArrayF]:
    """The occupancy grid padded by a few voxels and Gaussian-smoothed (``σ`` voxels), and the position
    of its element ``(0, 0, 0)``'s centre [m]."""
    from scipy import ndimage

    occ = np.pad((ws.grid > 0).astype(np.float64), _PAD)
    field = ndimage.gaussian_filter(occ, sigma, mode="constant")
    corner = np.asarray(ws.grid_origin_m) + (0.5 - _PAD) * ws.voxel_m
    return field, corner


def iso_level(sigma: float) -> float:
    """The smoothed field's value at the centre of a boundary voxel of a flat face, half a voxel inside the
    cover (see the module doc): with the filter's own discrete kernel ``w``, ``Σ_{k≥0} w(k) = ½ + w(0)/2``."""
    from scipy import ndimage

    impulse = np.zeros(64)
    impulse[32] = 1.0
    return 0.5 + 0.5 * float(ndimage.gaussian_filter1d(impulse, sigma, mode="constant")[32])


def envelope_mesh(ws: Workspace, *, sigma: float = 0.7, min_component: float = 1e-3, inset: float = 0.25) -> Envelope:
    """The envelope of a sampled workspace (see the module doc).

    Args:
        ws: The workspace (its occupancy grid).
        sigma: Smoothing [voxels].
        min_component: Shells enclosing less than this share of the total volume are dropped.
    """
    import trimesh
    from skimage import measure

    if not (ws.grid > 0).any():
        raise ArgumentError(f"{ws.robot}: the workspace is empty (no voxel reached): no envelope")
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
    mesh = trimesh.Trimesh(verts + corner, faces[:, ::-1], process=True)
    parts = mesh.split(only_watertight=False)
    total = sum(abs(p.volume) for p in parts)
    keep = [p for p in parts if abs(p.volume) >= min_component * total]
    joined = trimesh.util.concatenate(keep) if len(keep) > 1 else keep[0]
    assert isinstance(joined, trimesh.Trimesh)
    mesh = joined
    if inset:
        # The cover reaches (h/2)·(|n_x| + |n_y| + |n_z|) past a boundary of normal n and the level took
        # h/2 of it; the rest, (|n|₁ − 1)·h/2, is not all the mesh's (smoothing already rounds the
        # staircase), and ``inset`` = 1/4 (half of it) is what brings the closed-form shell to its exact
        # volume — calibrated there, then checked on the partial shell, the torus and every bundled arm.
        n = np.asarray(mesh.vertex_normals)
        mesh.vertices = mesh.vertices - n * (inset * ws.voxel_m * (np.abs(n).sum(axis=1) - 1.0))[:, None]
    return Envelope(
        robot=ws.robot,
        vertices=np.asarray(mesh.vertices, dtype=np.float64),
        faces=np.asarray(mesh.faces, dtype=np.int64),
        volume_m3=float(mesh.volume),
        watertight=bool(mesh.is_watertight),
        winding_consistent=bool(mesh.is_winding_consistent),
        euler_number=int(mesh.euler_number),
        shells=len(keep),
        voxel_m=ws.voxel_m,
        sigma=sigma,
        level=level,
    )
