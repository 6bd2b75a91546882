"""The voxel grid: a cube around DH frame 0 that holds every reachable point, and voxel indexing."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from mjws._types import ArrayF, ArrayI
from mjws.errors import ArgumentError

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["MAX_GRID_VOXELS", "GridGeometry", "grid_geometry"]

MAX_GRID_VOXELS = 150_000_000  # per thread, uint32: 0.6 GB (refinement adds as much again for its marks)


@dataclass(frozen=True, eq=False)
class GridGeometry:
    """Where the voxels are.

    Attributes:
        origin: ``(3,)`` corner of voxel ``(0, 0, 0)`` in the mounting frame [m].
        shape: ``(nx, ny, nz)``.
        voxel: Voxel edge [m].
    """

    origin: ArrayF
    shape: tuple[int, int, int]
    voxel: float

    @property
    def size(self) -> int:
        """The number of voxels."""
        return self.shape[0] * self.shape[1] * self.shape[2]

    def index(self, points: ArrayF) -> ArrayI:
        """``(N, 3)`` integer voxel indices of ``(N, 3)`` positions [m], clamped to the grid as the kernel does."""
        idx = np.floor((np.asarray(points) - self.origin) / self.voxel).astype(np.int64)
        return np.clip(idx, 0, np.asarray(self.shape) - 1)


def grid_geometry(robot: Robot, voxel: float) -> GridGeometry:
    """The grid of edge ``voxel`` [m]: a cube centred on DH frame 0, aligned to it, holding the reach bound.

    Raises:
        ArgumentError: The grid would have more than :data:`MAX_GRID_VOXELS` voxels (the message
            says which voxel size would fit).
    """
    robot.check_extent()
    center = robot.base[:3, 3]
    reach = robot.reach_bound()
    if isinstance(voxel, bool) or not (math.isfinite(voxel) and voxel > 0):
        raise ArgumentError(f"voxel must be a positive length in metres, got {voxel!r}")
    if voxel > reach:
        raise ArgumentError(
            f"voxel {voxel:g} m is larger than the arm's reach bound ({reach:.4g} m): one voxel would hold the "
            f"whole workspace; use a voxel <= {reach:.3g} m (e.g. {reach / 25:.2g} m)"
        )
    ratio = reach / voxel  # inf for a subnormal voxel: compared as a float before any integer is made
    half = math.ceil(ratio) + 1 if ratio <= 1e6 else 0
    n = 2 * half
    if not ratio <= 1e6 or n**3 > MAX_GRID_VOXELS:
        raise ArgumentError(
            f"voxel {voxel:g} m needs a {f'{n}^3' if n else 'larger'} grid for a {reach:.3f} m reach: "
            f"more than {MAX_GRID_VOXELS:.0e} voxels; "
            f"use a voxel >= {2.1 * reach / MAX_GRID_VOXELS ** (1 / 3):.4f} m"
        )
    return GridGeometry(center - half * voxel, (n, n, n), float(voxel))
