"""The workspace as a surface: closed triangle meshes of its boundary, for CAD, renders, drawings and guarding.

Three bounds of one sampled workspace (``bound=``), all in the mounting frame, in metres:

* ``"best"`` — the best estimate of the boundary (:mod:`mjws.workspace.surface`: the smoothed occupancy's
  iso-surface, each vertex then moved onto the support of the samples along its normal); within 1 % of the
  exact volume on closed forms (boxes on and off the lattice, shells, a torus);
* ``"outer"`` — contains every sampled point grown by a margin that covers the boundary not yet sampled
  (:mod:`mjws.workspace.bounds`; the margin is in the file header and the metrics): for guarding;
* ``"inner"`` — every point inside is at least a voxel deep in the voxel cover, so within ``√3·h`` of a reached
  point (and, measured, reached by IK): for laying out a cell.

The whole arm's swept volume (:mod:`mjws.workspace.arm`) is an ``"outer"`` envelope ``of="arm"``.
Shells smaller than ``min_component`` of the whole (sampling noise: one-voxel islands and pinholes) are
dropped; inner voids larger than that are kept as inner shells. trimesh checks the result: watertight,
consistently wound, outward normals, its Euler number (2 per sphere-like shell, 0 per torus-like one).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.core.io import atomic_write_bytes
from mjws.errors import ArgumentError
from mjws.workspace.surface import iso_level, smoothed_occupancy  # noqa: F401  (their home until now: kept importable)

if TYPE_CHECKING:
    import trimesh

    from mjws.workspace.result import Workspace

__all__ = [
    "BOUNDS",
    "FORMATS",
    "Bound",
    "Envelope",
    "bound_volumes",
    "check_mesh_path",
    "envelope_mesh",
    "envelope_meshes",
    "mesh_envelope",
]

FORMATS = (".stl", ".ply", ".obj", ".glb")
Bound = Literal["best", "outer", "inner"]
#: The bounds an envelope can be (see the module doc).
BOUNDS: tuple[Bound, ...] = ("best", "outer", "inner")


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
        voxel_m, sigma, level: The grid, the smoothing [voxels] and the iso level used (``best``).
        bound: ``"best"``, ``"outer"`` or ``"inner"`` (see the module doc).
        margin_m: The outer bound's margin beyond the sampled points [m] (0 for the others).
        of: ``"tool"`` (the tool point's workspace) or ``"arm"`` (the swept volume of the arm's geoms).
        guarantee: What the bound promises, in words (also in the metrics).
        moved_share: The share of the best surface's vertices the samples moved (0 without samples).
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
    bound: str = "best"
    margin_m: float = 0.0
    of: str = "tool"
    guarantee: str = ""
    moved_share: float = 0.0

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
            "bound": self.bound,
            "margin_m": self.margin_m,
            "of": self.of,
            "guarantee": self.guarantee,
            "moved_share": self.moved_share,
            "frame": "mounting",
        }

    def note(self, units: str) -> str:
        """The header line of the files: what, which bound, the margin, the units, the frame."""
        margin = self.margin_m * (1000.0 if units == "mm" else 1.0)
        return (
            f"mjws {self.of} envelope, {self.bound} bound, margin {margin:.4g} {units}; units {units}; "
            f"mounting frame; {self.robot}"
        )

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
        note = self.note(units)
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

            extras = {"units": units, "frame": "mounting", "bound": self.bound, "margin_m": self.margin_m,
                      "of": self.of, "comment": note}  # fmt: skip
            scene = trimesh.Scene(mesh, metadata={"extras": extras})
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


def mesh_envelope(
    robot: str, mesh: trimesh.Trimesh, shells: int, voxel: float, *, sigma: float = 0.0, level: float = 0.0, **kw: Any
) -> Envelope:
    """An :class:`Envelope` of a trimesh mesh, with trimesh's checks (``kw``: the bound's fields)."""
    return Envelope(
        robot=robot,
        vertices=np.asarray(mesh.vertices, dtype=np.float64),
        faces=np.asarray(mesh.faces, dtype=np.int64),
        volume_m3=float(mesh.volume),
        watertight=bool(mesh.is_watertight),
        winding_consistent=bool(mesh.is_winding_consistent),
        euler_number=int(mesh.euler_number),
        shells=shells,
        voxel_m=voxel,
        sigma=sigma,
        level=level,
        **kw,
    )


def envelope_mesh(
    ws: Workspace,
    *,
    bound: Bound = "best",
    sigma: float = 0.7,
    min_component: float = 1e-3,
    inset: float = 0.25,
    boundary_samples: int = 1 << 21,
) -> Envelope:
    """The envelope of a sampled workspace (see the module doc).

    Args:
        ws: The workspace (its occupancy grid; the robot it was sampled from, for the best surface's samples).
        bound: ``"best"``, ``"outer"`` or ``"inner"``.
        sigma: Smoothing [voxels] of the best surface.
        min_component: Shells enclosing less than this share of the total volume are dropped.
        inset: The best surface's first inset (:mod:`mjws.workspace.surface`).
        boundary_samples: Samples of the workspace's uniform stream the best surface is moved onto
            (0: none; also when the workspace does not carry its robot).
    """
    return envelope_meshes(ws, (bound,), sigma=sigma, min_component=min_component, inset=inset,
                           boundary_samples=boundary_samples, skip_failed=False)[bound]  # fmt: skip


def envelope_meshes(
    ws: Workspace,
    bounds: Sequence[Bound] = BOUNDS,
    *,
    sigma: float = 0.7,
    min_component: float = 1e-3,
    inset: float = 0.25,
    boundary_samples: int = 1 << 21,
    skip_failed: bool = True,
) -> dict[str, Envelope]:
    """Several envelopes of one workspace (:func:`envelope_mesh`, the same arguments), each the mesh that
    :func:`envelope_mesh` gives, made in one go: the best surface, which the best bound is and whose area
    sizes the outer bound's margin, is made once for them (the inner bound needs none).

    ``skip_failed``: a bound other than the best that cannot be made (:class:`~mjws.errors.ArgumentError`:
    no part of the workspace a voxel deep for the inner one, a margin too large to hold for the outer one)
    is left out of the result; without it, or for the best one, the error is raised."""
    from mjws.workspace import bounds as bounding
    from mjws.workspace import surface

    for bound in bounds:
        if bound not in BOUNDS:
            raise ArgumentError(f"bound must be one of {', '.join(BOUNDS)}, got {bound!r}")
    if not (ws.grid > 0).any():
        raise ArgumentError(f"{ws.robot}: the workspace is empty (no voxel reached): no envelope")
    h = ws.voxel_m
    best: tuple[trimesh.Trimesh, int] | None = None
    if "best" in bounds or "outer" in bounds:
        best = surface.best_surface(ws, sigma, min_component, inset)
    out: dict[str, Envelope] = {}
    for bound in bounds:
        if bound == "best":  # its error is always raised: no bound is made without the best surface
            assert best is not None
            mesh, shells = best
            moved = 0.0
            if boundary_samples > 0 and ws.model is not None:
                points = surface.boundary_points(ws, ws.model, boundary_samples)
                mesh, moved = surface.project_on_samples(mesh, points, ws.voxel_m)
            out[bound] = mesh_envelope(ws.robot, mesh, shells, h, sigma=sigma, level=surface.iso_level(sigma),
                                       bound="best", moved_share=moved,
                                       guarantee="best estimate of the boundary (no bound)")  # fmt: skip
            continue
        try:
            if bound == "outer":  # the margin spreads the missing volume over the best surface (not moved: its area)
                assert best is not None
                margin = bounding.outer_margin(ws, float(best[0].area))
                mesh = bounding.bound_surface(ws.grid, np.asarray(ws.grid_origin_m), h, "outer", margin)
                what = f"contains every sampled point grown by {margin:.4g} m (the unsampled boundary's estimate)"
            else:
                margin = 0.0
                mesh = bounding.bound_surface(ws.grid, np.asarray(ws.grid_origin_m), h, "inner")
                what = (f"at least {bounding.INNER_DEPTH_VOXELS:g} voxel deep in the voxel cover: every point within "
                        f"{math.sqrt(3.0) * h:.4g} m of a sampled point, 99.9 % reached within "
                        f"{bounding.INNER_REACH_VOXELS * h:.4g} m (measured)")  # fmt: skip
            mesh, shells = surface.clean_shells(mesh, min_component)
        except ArgumentError:
            if not skip_failed:
                raise
            continue
        out[bound] = mesh_envelope(ws.robot, mesh, shells, h, bound=bound, margin_m=margin, guarantee=what)
    return out


def bound_volumes(
    best: Envelope, outer: Envelope | None, inner: Envelope | None, arm: Envelope | None
) -> dict[str, Any]:
    """The volumes of one run's bounds side by side (``metrics.json``'s keys): best, outer (and its margin),
    inner, and the whole arm's swept volume (None for a bound not made)."""
    return {
        "envelope_volume_best_m3": best.volume_m3,
        "envelope_volume_outer_m3": outer.volume_m3 if outer is not None else None,
        "envelope_volume_inner_m3": inner.volume_m3 if inner is not None else None,
        "envelope_outer_margin_m": outer.margin_m if outer is not None else None,
        "arm_swept_volume_m3": arm.volume_m3 if arm is not None else None,
        "arm_outer_margin_m": arm.margin_m if arm is not None else None,
        "arm_voxel_m": arm.voxel_m if arm is not None else None,
    }
