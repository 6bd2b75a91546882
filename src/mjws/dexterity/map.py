"""The dexterity map: which tool orientations each voxel is reached in (Zacharias's reachability index).

A fused compiled kernel draws configurations from the uniform stream (:mod:`mjws.jit.streams`),
computes the tool pose, and sets one bit per (voxel, direction cell, roll bin) reached
(:mod:`mjws.dexterity.bins`) — no pose is stored; memory is the bitset, whatever the sample
count, and the same seed gives the same map at any thread count. Per voxel, the **reachability
index** is the fraction of (direction, roll) cells reached, the **direction index** the fraction
of directions reached in any roll; the **dexterous volume** at a threshold is the volume of the
voxels whose index reaches it. With ``samples=None`` the sample count doubles until the reached
cells grew by less than ``tol`` in the last doubling.

Where joint 1 turns fully about its (fixed) axis, the map is a solid of revolution: the kernel
records each sample in the frame that turns with its azimuth about that axis (as RM4D does), so
cells are (ρ, ζ) rings and every sample of a ring fills the same cells — far fewer samples fill the
map. Elsewhere, the plain voxel map. Per cell the largest and mean Yoshikawa manipulability of its
samples are kept too (see :class:`DexterityMap`).
"""

from __future__ import annotations

import json
import math
import numbers
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws._version import __version__
from mjws.core.io import atomic_open
from mjws.dexterity.bins import OrientationBins, orientation_bins
from mjws.dexterity.mapfile import MAX_MAP_BYTES, check_map_robot, read_map
from mjws.errors import ArgumentError
from mjws.kinematics.transforms import check_poses

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["MAX_MAP_BYTES", "DexterityMap"]

_OPTIONAL = ("manip_max", "manip_mean", "cond_max", "cond_mean")  # per-cell arrays a map may hold


@dataclass(frozen=True, eq=False)
class DexterityMap:
    """A sampled dexterity map (see the module doc). Positions in the mounting frame [m].

    Attributes:
        robot: Robot name.
        voxel_m: Voxel edge [m].
        grid_origin_m: Corner of voxel ``(0, 0, 0)``.
        shape: ``(nx, ny, nz)``.
        directions: Direction cells (the partition's actual count).
        rolls: Roll bins.
        asked: The number of direction cells asked for (the partition is a function of it).
        bits: ``(nx·ny·nz, nw)`` reached (direction, roll) cells, bit ``c`` of cell ``direction·rolls + roll``.
        hits: ``(nx, ny, nz)`` samples per voxel.
        samples: Configurations drawn.
        seed: The seed.
        converged: Whether the stopping rule was met.
        growth_rel: Relative growth of the reached cells in the last doubling (None for a fixed budget).
        seconds: Wall time.
        spec: The robot's spec text, or ``""`` for a robot built in memory.
        symmetry: ``"revolution"`` (joint 1 turns fully about a fixed axis: the cells are (ρ, ζ) rings
            of ``shape[1:]``, orientations relative to the azimuth), ``"sector"`` (a partial turn: voxels of
            ``shape`` folded from azimuth sectors, :mod:`mjws.dexterity.cells`; orientations relative to
            the azimuth) or ``"none"`` (voxels of ``shape``, orientations in the mounting frame).
        axis: For the symmetric maps: joint 1's axis point, direction and two normals (12 numbers).
        manip_max, manip_mean: Per cell, the largest and the mean Yoshikawa manipulability
            ``sqrt(det(J̃ J̃ᵀ))`` of the samples (``J̃ᵀ J̃`` below six joints) with ``J̃ = [J_v / L; J_ω]``:
            linear rows divided by the characteristic length ``L`` (``length_m``, the reach bound) so
            both halves are per radian and dimensionless.
        length_m: ``L`` [m].
        frame: The DH frame mapped (None: the tool).
        cond_max, cond_mean: Per cell, the largest and the mean inverse condition number ``σmin/σmax`` of
            ``J̃`` (1: isotropic, 0: singular), over the samples whose stream index is a multiple of
            :data:`mjws.dexterity.sampling.COND_EVERY` (an eigen-solve per sample would cost ~20× the rest).
        kinematics: The robot's kinematics as a spec (metres, radians; no dynamics), which
            :meth:`check_robot` compares with the robot the map is used for; ``""`` for a map made by hand.
    """

    robot: str
    voxel_m: float
    grid_origin_m: tuple[float, float, float]
    shape: tuple[int, int, int]
    directions: int
    rolls: int
    asked: int
    bits: npt.NDArray[np.uint64]
    hits: npt.NDArray[np.uint32]
    samples: int
    seed: int
    converged: bool
    growth_rel: float | None
    seconds: float
    spec: str = ""
    symmetry: str = "none"
    axis: tuple[float, ...] = ()
    manip_max: ArrayF | None = None
    manip_mean: ArrayF | None = None
    length_m: float = 1.0
    cond_max: ArrayF | None = None
    cond_mean: ArrayF | None = None
    frame: int | None = None
    kinematics: str = ""

    @property
    def partition(self) -> OrientationBins:
        """The orientation cells this map was built with."""
        return orientation_bins(self.asked, self.rolls)

    @property
    def cell_shape(self) -> tuple[int, ...]:
        """``(nx, ny, nz)`` voxels, or ``(nρ, nζ)`` rings for ``"revolution"``."""
        return self.shape[1:] if self.symmetry == "revolution" else self.shape

    def cell_volumes(self) -> ArrayF:
        """Volume [m³] of each cell (a voxel, or a ring ``π(ρ₂² − ρ₁²)·voxel``)."""
        if self.symmetry != "revolution":
            return np.full(self.cell_shape, self.voxel_m**3)
        i = np.arange(self.cell_shape[0])
        ring = math.pi * (2 * i + 1) * self.voxel_m**3
        return np.broadcast_to(ring[:, None], self.cell_shape).copy()

    def index(self) -> ArrayF:
        """Reachability index per cell (:attr:`cell_shape`): the fraction of (direction, roll) cells reached."""
        return (np.bitwise_count(self.bits).sum(axis=1) / (self.directions * self.rolls)).reshape(self.cell_shape)

    def direction_index(self) -> ArrayF:
        """``(nx, ny, nz)`` the fraction of direction cells reached in at least one roll."""
        out = np.zeros(len(self.bits))
        cells = self.directions * self.rolls
        for c0 in range(0, len(self.bits), 4096):
            chunk = self.bits[c0 : c0 + 4096]
            flags = np.unpackbits(chunk.view(np.uint8), axis=1, bitorder="little")[:, :cells].astype(bool)
            out[c0 : c0 + 4096] = flags.reshape(len(chunk), self.directions, self.rolls).any(axis=2).mean(axis=1)
        return out.reshape(self.cell_shape)

    def reachable_volume_m3(self) -> float:
        """Volume [m³] of the cells reached at all."""
        return float(self.cell_volumes()[self.hits.reshape(self.cell_shape) > 0].sum())

    def dexterous_volume_m3(self, thresholds: tuple[float, ...] = (0.5, 0.9)) -> dict[float, float]:
        """``{threshold: volume [m³] of the cells whose reachability index is at least it}``."""
        idx, vol = self.index(), self.cell_volumes()
        return {t: float(vol[idx >= t].sum()) for t in thresholds}

    def _cells(self, Ts: ArrayF) -> tuple[npt.NDArray[np.int64], ArrayF, ArrayF]:
        """Each pose's cell (-1 outside) and its tool z and x axes in the map's orientation frame (for the
        symmetric maps: turned back by the pose's azimuth about joint 1's axis, in its axis frame)."""
        p, z, x = Ts[:, :3, 3], Ts[:, :3, 2], Ts[:, :3, 0]
        origin = np.asarray(self.grid_origin_m)
        if self.symmetry in ("revolution", "sector"):
            ax = np.asarray(self.axis)
            c, a, e1, e2 = ax[:3], ax[3:6], ax[6:9], ax[9:12]
            d = p - c
            u, w = d @ e1, d @ e2
            rho = np.hypot(u, w)
            phi = np.arctan2(w, u)
            cp, sp = np.cos(phi), np.sin(phi)

            def turn(t: ArrayF) -> ArrayF:
                t0, t1, t2 = t @ e1, t @ e2, t @ a
                return np.stack([cp * t0 + sp * t1, -sp * t0 + cp * t1, t2], axis=1)

            z, x = turn(z), turn(x)
        if self.symmetry == "revolution":
            rel = np.stack([np.floor(rho / self.voxel_m), np.floor((d @ a - origin[2]) / self.voxel_m)], axis=1)
        else:
            rel = np.floor((p - origin) / self.voxel_m)
        shape = np.asarray(self.cell_shape)
        idx = rel.astype(np.int64)
        inside = np.all((idx >= 0) & (idx < shape), axis=1)
        flat = np.ravel_multi_index(tuple(np.clip(idx, 0, shape - 1).T), self.cell_shape)
        return np.where(inside, flat, -1), z, x

    def index_at(self, T: npt.ArrayLike) -> ArrayF:
        """The reachability index of the cell holding each pose ``T`` ``(N, 4, 4)`` (0 outside): ``(N,)``;
        for one ``(4, 4)`` pose, a 0-d array (a scalar, like :meth:`Robot.fk`'s one pose)."""
        Ts, single = check_poses(T)
        v, _, _ = self._cells(Ts)
        idx = self.index().reshape(-1)
        out = np.where(v >= 0, idx[np.maximum(v, 0)], 0.0)
        return out.reshape(()) if single else out

    def reached(self, T: npt.ArrayLike, margin: float = 0.75) -> npt.NDArray[np.bool_]:
        """Whether the map holds each pose's (cell, direction, roll): ``(N,)`` for ``(N, 4, 4)`` poses, 0-d for one.

        With ``margin`` > 0 (in voxels, default 0.75) a pose counts as reached only when the cells of the
        pose moved by ``margin`` voxels along ±x, ±y and ±z all hold its orientation too: a pose near the
        boundary of the reached set is not credited with its cell's best sample. Against IK on random
        poses (README) this halves the false positives for a small loss of true ones; ``margin=0`` asks
        the pose's own cell alone.
        """
        if isinstance(margin, bool) or not isinstance(margin, numbers.Real) or not 0 <= margin <= 100:
            raise ArgumentError(f"margin must be a number of voxels in [0, 100], got {margin!r}")
        Ts, single = check_poses(T)
        shifts = [np.zeros(3)]
        if margin > 0:
            shifts += list(np.vstack([np.eye(3), -np.eye(3)]) * (float(margin) * self.voxel_m))
        out = np.ones(len(Ts), dtype=bool)
        c = None
        for d in shifts:
            moved = Ts.copy()
            moved[:, :3, 3] += d
            v, z, x = self._cells(moved)
            if c is None:  # the orientation cell of the pose itself (its azimuth, for the symmetric maps)
                c = self.partition.cells_of(z, x)
            words = self.bits[np.maximum(v, 0), c >> 6]
            out &= (v >= 0) & (((words >> (c & 63).astype(np.uint64)) & np.uint64(1)) == 1)
        return out.reshape(()) if single else out

    def check_robot(self, robot: Robot, label: str = "the map") -> None:
        """Raises :class:`ArgumentError` unless this is a map of ``robot``'s kinematics (its rows, base, tool
        and limits; its name may differ): see :func:`mjws.dexterity.mapfile.check_map_robot`."""
        if not self.kinematics:
            raise ArgumentError(f"{label}: the map does not record its robot's kinematics; make it with mjws dexterity")
        check_map_robot(self.kinematics, self.robot, self.frame, robot, label)

    def metrics(self) -> dict[str, Any]:
        """The JSON summary."""
        dex = self.dexterous_volume_m3()
        idx = self.index()
        reached = idx[self.hits.reshape(self.cell_shape) > 0]
        return {
            "robot": self.robot,
            "samples": self.samples,
            "seed": self.seed,
            "voxel_m": self.voxel_m,
            "directions": self.directions,
            "rolls": self.rolls,
            "reachable_volume_m3": self.reachable_volume_m3(),
            "dexterous_volume_m3": {str(k): v for k, v in dex.items()},
            "index_mean": float(reached.mean()) if len(reached) else 0.0,
            "manipulability_max": float(self.manip_max.max()) if self.manip_max is not None else None,
            "manipulability_length_m": self.length_m,
            "inverse_condition_max": float(self.cond_max.max()) if self.cond_max is not None else None,
            "converged": self.converged,
            "est_remaining_rel": self.growth_rel,
            "symmetry": self.symmetry,
            "frame": self.frame,
            "seconds": self.seconds,
            "samples_per_s": self.samples / self.seconds if self.seconds > 0 else math.inf,
        }

    def save(self, path: str | Path) -> None:
        """Writes the map and its metadata (grid, bins, the spec and kinematics, the mjws version) to ``.npz``,
        atomically."""
        meta = {**self.metrics(), "grid_origin_m": list(self.grid_origin_m), "shape": list(self.shape),
                "asked": self.asked, "spec": self.spec, "mjws": __version__, "axis": list(self.axis),
                "kinematics": self.kinematics}  # fmt: skip
        with atomic_open(path, "wb") as fh:
            extra = {k: v for k in _OPTIONAL if (v := getattr(self, k)) is not None}
            np.savez_compressed(fh, bits=self.bits, hits=self.hits, meta=np.asarray(json.dumps(meta)), **extra)

    @classmethod
    def load(cls, path: str | Path, robot: Robot | None = None) -> DexterityMap:
        """A map written by :meth:`save`, every field checked first (:func:`mjws.dexterity.mapfile.read_map`);
        with ``robot``, also that it is a map of that robot's kinematics (:meth:`check_robot`).

        Raises:
            ArgumentError: Not such a map, any field out of place, or a map of another arm (one line, naming
                the file and the field).
        """
        m = cls(**read_map(path))
        if robot is not None:
            m.check_robot(robot, str(path))
        return m

    def inverse(self, tasks: npt.ArrayLike, bases: npt.ArrayLike, margin: float = 0.75) -> npt.NDArray[np.bool_]:
        """``(B, T)``: whether the map holds each world task pose from each upright base ``(x, y, z, yaw)``.

        Task ``t`` is held from base ``b`` when :meth:`reached` holds ``B⁻¹·T`` (same cells, same ``margin``);
        ``B`` is the mounting frame at ``(x, y, z)`` turned by ``yaw`` [rad] about the world's z axis. One
        compiled loop over candidates × tasks (:mod:`mjws.dexterity.inverse`); the building block of base
        placement (:func:`mjws.place_base`).

        Args:
            tasks: ``(T, 4, 4)`` (or one ``(4, 4)``) task poses in the world frame [m].
            bases: ``(B, 4)`` (or one ``(4,)``) base poses ``x, y, z`` [m], ``yaw`` [rad].
            margin: As in :meth:`reached` [voxels].
        """
        from mjws.dexterity.inverse import inverse

        return inverse(self, tasks, bases, margin)
