"""A volume of the workspace itself, not of its voxel cover, with its error.

The occupied-voxel volume counts every boundary voxel whole, so it shrinks with the voxel size
(a closed-form spherical shell reads +13 %, +6.5 %, +3.1 % at 4, 2, 1 cm). mjws estimates the
volume of the set itself by sweeping:

The first moving joint (the *sweep joint*; every row before it is fixed or locked, so its axis is
fixed in the mounting frame) moves everything after it rigidly. So the workspace ``W`` is the set
``C`` reached with that joint at 0, swept by its motion: ``W = ∪ₜ R(t)·C`` over its range. The
sampler records each sample in the sweep joint's axis coordinates with that joint's own motion
taken out, on a 2-D lattice of cells far finer than the voxels (the cells fill, the 3-D sub-voxels
would not):

* ``"revolution"`` — a revolute sweep joint that turns through a full circle: ``W`` is a solid of
  revolution; the cells are its (ρ, ζ) cross-section (distance from the axis, height along it) of
  ``voxel/8`` and each occupied cell counts as its ring, ``π(ρ₂² − ρ₁²)·c``;
* ``"sweep-revolute"`` — a partial turn of width ``Δ``: each (ρ, ζ) cell also keeps the extremes of
  its points' angles (the joint at 0) measured from each of ``n = ⌈2π/Δ⌉`` (at least 2) equally spaced
  cuts; 2π minus a cut's extent is, exactly, the circular gap that holds the cut, and every gap longer
  than ``Δ`` holds one. Swept, a set whose largest gap is ``G`` covers ``2π − max(0, G − Δ)`` of the ring;
  at most :data:`MAX_CUTS` cuts, so that a narrow turn costs what a wide one does (one cut per ``Δ`` would be
  126 at 0.05 rad, 62832 at 1e-4: megabytes of kernel source and a cell array beyond memory). Below
  ``2π/MAX_CUTS`` a gap longer than ``Δ`` but shorter than the cut spacing can hold no cut; it is then
  taken as covered — only in a ring the fixed-joint set almost fills already (its gap under 2π/8), by
  at most that gap less ``Δ``;
* ``"sweep-prismatic"`` — a slide of range ``Δ``: cells of ``voxel/16`` across the axis keep the
  extent ``[ζ₀, ζ₁]`` along it; swept, a cell's column is ``ζ₁ − ζ₀ + Δ`` long (a cell's points are
  taken to have no gap longer than ``Δ`` along the axis).

A cover on cells of ``c`` overcounts by ``c/2`` times a weighted boundary length to first order;
averaged over the ``k`` placements of the lattice of ``k·c`` the overcount is linear in the cell, so
``V ≈ 2·V(c) − V̄(2c)`` (Richardson), and ``|V − (2·V̄(2c) − V̄(4c))|`` estimates its error. Incomplete
sampling biases the estimate low like the voxel volume; its estimated remaining growth is added to
the error. Where the cells are far from filled (the cover at ``2c`` over 1.5 times the one at ``c``:
a few thousand samples), the cover at ``c`` is reported, with the distance to ``2c`` as its error.
Boundaries along the lattice axes are the worst case of any cover (up to one cell per edge), so the
lattices start half a cell off the axis point: limits at round lengths then fall mid-cell, where
the estimate has no bias. Measured on closed forms in ``tests/test_continuum.py``: a full and a
partial spherical shell, a solid torus, boxes from three slides — all within 0.05 % at 2 cm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.workspace.grid import GridGeometry

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["MAX_CUTS", "SweepPlan", "cell_bytes", "plan", "sweep_volume"]

#: The most angle cuts of a partial turn (one per ``Δ`` down to spans of 2π/MAX_CUTS; see the module doc).
MAX_CUTS = 8

Bools = npt.NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class SweepPlan:
    """The sweep cells the sampler marks (see the module doc).

    Attributes:
        method: ``"revolution"``, ``"sweep-revolute"``, ``"sweep-prismatic"`` or ``"none"`` (the
            sampled frame comes before the sweep joint: the workspace is a point).
        mode: 1, 2, 3 or 0, as the kernel knows them.
        joint: Index of the sweep joint among the moving joints (-1 for none).
        axis: ``(12,)`` axis point, axis direction and two unit normals ``e1``, ``e2`` (mounting frame).
        c2: Cell edge [m].
        n1, n2: Lattice shape; ``o1``, ``o2`` its origin (ρ from 0 for the revolute methods).
        span: The sweep joint's range width ``Δ`` [rad or m].
        direction: The sweep joint's direction (+1 or -1).
        ncut: Angle cuts of a partial turn (1 otherwise).
    """

    method: str
    mode: int
    joint: int
    axis: ArrayF
    c2: float
    n1: int
    n2: int
    o1: float
    o2: float
    span: float
    direction: int
    ncut: int = 1

    @property
    def cells(self) -> int:
        """The number of cells."""
        return self.n1 * self.n2 if self.mode else 0


def cell_bytes(sp: SweepPlan) -> int:
    """Bytes of one thread's sweep cells."""
    return sp.cells * {0: 0, 1: 1, 2: 8 * sp.ncut, 3: 8}[sp.mode]


def plan(robot: Robot, frame: int | None, geometry: GridGeometry) -> SweepPlan:
    """The sweep plan for ``robot``'s ``frame`` on the voxel ``geometry``."""
    row = robot.free[0]
    j = robot.joints[row]
    T = robot.fk_reference(robot.home, frame=row) @ robot.pre_post(row)[0]  # constant: rows before are fixed
    a = T[:3, 2]
    e1 = T[:3, 0]
    e2 = np.cross(a, e1)
    axis = np.concatenate([T[:3, 3], a, e1, e2])
    span = j.limits[1] - j.limits[0]
    # Every reachable point lies within the reach bound of DH frame 0's origin: bound the lattice by it.
    reach = robot.reach_bound() + float(np.linalg.norm(robot.base[:3, 3] - T[:3, 3])) + geometry.voxel
    if frame is not None and frame <= row:
        return SweepPlan("none", 0, -1, axis, geometry.voxel, 1, 1, 0.0, 0.0, span, j.direction)
    # Lattices start half a cell off the axis point, so that faces at round lengths (a slide's limits,
    # a flat top) fall mid-cell, where a cover's Richardson estimate has no bias (on a cell boundary
    # it is one cell short).
    if j.type == "prismatic":
        c2 = geometry.voxel / 16.0
        n = 2 * (math.ceil(reach / c2) + 1)
        o = -(n // 2 + 0.5) * c2
        return SweepPlan("sweep-prismatic", 3, 0, axis, c2, n, n, o, o, span, j.direction)
    full = j.continuous or span >= 2.0 * math.pi * (1.0 - 1e-12)
    c2 = geometry.voxel / 8.0
    n1 = math.ceil(reach / c2) + 1
    method, mode = ("revolution", 1) if full else ("sweep-revolute", 2)
    ncut = 1 if full else min(max(2, math.ceil(2.0 * math.pi / span)), MAX_CUTS)
    return SweepPlan(method, mode, 0, axis, c2, n1, 2 * n1 + 1, 0.0, -(n1 + 0.5) * c2, span, j.direction, ncut)


def angle_of_pseudo(p: npt.NDArray) -> npt.NDArray[np.float64]:
    """The angle in ``[0, 2π]`` of diamond angles ``p`` in ``[0, 4]`` (:func:`mjws.jit.vecmath.pseudo_angle_lines`,
    the kernel's record of a partial turn's angles); ±inf (a cell never reached) stays as it is."""
    p = np.asarray(p, dtype=np.float64)
    finite = np.isfinite(p)
    q = np.floor(np.where(finite, p, 0.0))
    f = np.where(finite, p, 0.0) - q
    return np.where(finite, q * (math.pi / 2.0) + np.arctan2(f, 1.0 - f), p)


def _pool(a: npt.NDArray, k: int, offset: int, how: str) -> npt.NDArray:
    """Cells of ``k × k`` cells (lattice shifted by ``offset`` on both axes), reduced by ``how``
    (``any``, ``min``, ``max``; trailing axes are kept)."""
    fill: object = {"any": False, "min": np.inf, "max": -np.inf}[how]
    pads = [(offset, (-(n + offset)) % k) for n in a.shape[:2]] + [(0, 0)] * (a.ndim - 2)
    p = np.pad(a, pads, constant_values=fill)  # type: ignore[call-overload]
    r = p.reshape(p.shape[0] // k, k, p.shape[1] // k, k, *p.shape[2:])
    if how == "any":
        return r.any(axis=(1, 3))
    return r.min(axis=(1, 3)) if how == "min" else r.max(axis=(1, 3))


def _cover(sp: SweepPlan, data: dict[str, npt.NDArray], k: int, offset: int) -> float:
    """The swept volume [m³] of the cells of ``k·c2`` (lattice shifted by ``offset`` cells)."""
    c = k * sp.c2
    if sp.mode == 1:
        occ = _pool(data["cells"], k, offset, "any")
        frac = occ.astype(np.float64)
    else:
        lo = _pool(data["lo"], k, offset, "min").astype(np.float64)
        hi = _pool(data["hi"], k, offset, "max").astype(np.float64)
        occ = np.asarray((hi >= lo).any(axis=-1), dtype=bool)
        if sp.mode == 3:
            return float(((hi - lo)[occ][:, 0] + sp.span).sum()) * c * c
        # The largest gap holding a cut: every gap longer than the joint's range (or than the cut spacing,
        # for a narrow turn) holds one.
        gap = np.where(hi >= lo, 2.0 * math.pi - (hi - lo), 0.0).max(axis=-1)
        frac = np.where(occ, 1.0 - np.maximum(0.0, gap - sp.span) / (2.0 * math.pi), 0.0)
    rho_lo = np.maximum(0.0, (np.arange(occ.shape[0]) * k - offset) * sp.c2)
    rho_hi = (np.arange(occ.shape[0]) * k - offset + k) * sp.c2
    ring = math.pi * (rho_hi**2 - rho_lo**2) * c
    return float((frac.sum(axis=1) * ring).sum())


def sweep_volume(sp: SweepPlan, data: dict[str, npt.NDArray]) -> tuple[float, float]:
    """Continuum volume [m³] and its error estimate from the marked sweep cells."""
    if sp.mode == 0:
        return 0.0, 0.0
    shape = (sp.n1, sp.n2)
    arrays = {name: a.reshape(*shape, *a.shape[1:]) for name, a in data.items()}
    # Crop to the occupied cells with a margin of 4: the covers do not change.
    occ = np.asarray(arrays["cells"] != 0 if sp.mode == 1 else (arrays["hi"] >= arrays["lo"]).any(axis=-1), dtype=bool)
    if not occ.any():
        return 0.0, 0.0
    rows = np.nonzero(occ.any(axis=1))[0]
    cols = np.nonzero(occ.any(axis=0))[0]
    r0 = 0 if sp.mode != 3 else max(0, int(rows[0]) - 4)  # ρ keeps its origin on the axis
    r1, c0, c1 = int(rows[-1]) + 5, max(0, int(cols[0]) - 4), int(cols[-1]) + 5
    cropped = {name: a[r0:r1, c0:c1] for name, a in arrays.items()}
    v = [float(np.mean([_cover(sp, cropped, k, o) for o in range(k)])) for k in (1, 2, 4)]
    if v[1] > 1.5 * v[0]:
        # The cells are far from filled (few samples): extrapolation would go wild. Report the fine
        # cover, with the distance to the next coarser one as its error.
        return v[0], v[1] - v[0]
    fine = 2.0 * v[0] - v[1]
    return fine, abs(fine - (2.0 * v[1] - v[2]))
