"""Where a dexterity map's cells are: a function of the robot, the voxel edge and the mapped frame alone.

:func:`dexterity_map <mjws.dexterity.sampling.dexterity_map>` lays its cells out with
:func:`map_layout`, and a map read from a file (:mod:`mjws.dexterity.mapfile`) is checked against
the same function of the robot it records: a crafted grid, voxel or axis cannot pass for the real one.

Three layouts: ``"rings"`` ((ρ, ζ) rings about joint 1's axis, where joint 1 turns fully),
``"sectors"`` (rings split into azimuth sectors, for a partial turn at least a sector wide; folded into
the voxels of the mounting-frame grid once sampled) and ``"voxels"`` (the plain grid: otherwise).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from mjws._types import ArrayF
from mjws.workspace.continuum import plan
from mjws.workspace.grid import GridGeometry, grid_geometry

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["SYMMETRY", "MapLayout", "map_layout"]

#: The map's ``symmetry`` of each layout.
SYMMETRY = {"rings": "revolution", "sectors": "sector", "voxels": "none"}


@dataclass(frozen=True, eq=False)
class MapLayout:
    """The cells of a map (see the module doc).

    Attributes:
        kind: ``"rings"``, ``"sectors"`` or ``"voxels"``.
        shape: The kernel's cells: ``(1, nρ, nζ)`` rings, ``(nsec, nρ, nζ)`` sectors or ``(nx, ny, nz)`` voxels.
        origin: The kernel's lattice origin [m] (for rings and sectors, ζ starts at ``-nρ·voxel``).
        geo: The mounting-frame voxel grid.
        axis: Joint 1's axis point, direction and normals (12 numbers).
    """

    kind: str
    shape: tuple[int, int, int]
    origin: ArrayF
    geo: GridGeometry
    axis: ArrayF

    @property
    def symmetry(self) -> str:
        """The map's ``symmetry``: ``"revolution"``, ``"sector"`` or ``"none"``."""
        return SYMMETRY[self.kind]

    @property
    def map_shape(self) -> tuple[int, int, int]:
        """The finished map's ``shape`` (sectors are folded into the voxels of ``geo``)."""
        return self.geo.shape if self.kind == "sectors" else self.shape

    @property
    def map_origin(self) -> ArrayF:
        """The finished map's ``grid_origin_m``."""
        return self.geo.origin if self.kind == "sectors" else self.origin

    @property
    def map_axis(self) -> tuple[float, ...]:
        """The finished map's ``axis`` (empty for plain voxels)."""
        return () if self.kind == "voxels" else tuple(float(v) for v in self.axis)


def map_layout(robot: Robot, voxel: float, frame: int | None) -> MapLayout:
    """The cells of ``robot``'s map of ``frame`` (None: the tool) at ``voxel`` [m].

    Raises:
        ArgumentError: The voxel does not fit the arm (:func:`~mjws.workspace.grid.grid_geometry`).
    """
    geo = grid_geometry(robot, voxel)
    sweep = plan(robot, frame, geo)
    kind = {"revolution": "rings", "sweep-revolute": "sectors"}.get(sweep.method, "voxels")
    if kind == "voxels":
        return MapLayout(kind, geo.shape, geo.origin, geo, sweep.axis)
    nrho = math.ceil((robot.reach_bound() + float(np.linalg.norm(robot.base[:3, 3] - sweep.axis[:3]))) / voxel) + 1
    nsec = max(8, math.ceil(math.pi * nrho)) if kind == "sectors" else 1  # arcs of ≤ 2 voxels at the rim
    if kind == "sectors" and sweep.span < 2.0 * math.pi / nsec:
        # A turn narrower than a sector: some voxels' windows would hold no sector centre and stay empty.
        return MapLayout("voxels", geo.shape, geo.origin, geo, sweep.axis)
    return MapLayout(kind, (nsec, nrho, 2 * nrho), np.array([0.0, 0.0, -nrho * voxel]), geo, sweep.axis)
