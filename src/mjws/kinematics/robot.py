"""The :class:`Robot` value object and its reference (numpy) forward kinematics.

A robot is an ordered list of DH rows (:class:`Joint`) with an optional mounting
transform (``base``: mounting frame → DH frame 0) and tool transform (``tool``: last DH
frame → tool). Everything inside is SI: metres and radians.

Each row's transform is written ``A_i(q) = pre_i · J(q) · post_i`` where ``J`` is
``Rz(direction·q)`` (revolute), ``Tz(direction·q)`` (prismatic) or the identity (a fixed
row), so that the same decomposition serves the analytic chain, the compiled kernels and
the MJCF bodies:

============  =========================  =====================================
convention    pre_i                      post_i
============  =========================  =====================================
standard      I                          Rz(θ₀) · Tz(d₀) · Tx(a) · Rx(α)
modified      Rx(α) · Tx(a)              Rz(θ₀) · Tz(d₀)
============  =========================  =====================================

with ``θ₀ = offset, d₀ = d`` for a revolute joint, ``θ₀ = theta, d₀ = offset`` for a
prismatic one and ``θ₀ = theta, d₀ = d`` for a fixed row (``Rz`` and ``Tz`` commute, so the
joint motion can be put first).

Numbering: DH frames count every row, fixed ones included (frame k is after the k-th row,
``fk(q, frame=k)``); joints count only the revolute and prismatic rows (``joint1…``), so a
fixed first row (Kinova's) or last row (Franka's flange) does not shift the joint names.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.core.limits import MAX_ABS_Q, MAX_LENGTH_M, MAX_MASS_KG, MAX_ROWS, MIN_MASS_KG, MIN_REACH_M
from mjws.errors import ArgumentError, ArgumentTypeError, SpecError
from mjws.jit.kernels import fk_compiled, jacobian_compiled
from mjws.kinematics.describe import describe
from mjws.kinematics.joint import Joint, JointType, LinkDynamics
from mjws.kinematics.transforms import rot_x, rot_z, trans

__all__ = ["Convention", "Joint", "JointType", "LinkDynamics", "Robot"]

Convention = Literal["standard", "modified"]


@dataclass(frozen=True, eq=False)
class Robot:
    """A serial arm given by its DH table, validated once; SI units inside.

    Attributes:
        name: ``[A-Za-z0-9_-]+``.
        convention: ``"standard"`` or ``"modified"`` DH.
        joints: Every DH row, locked ones included.
        base: 4×4, mounting frame → DH frame 0.
        tool: 4×4, last DH frame → tool (flange).
        locked: ``{row index (0-based): value}`` of joints held fixed (not fixed rows).
        source: Where the numbers come from.
        length_unit: The unit the spec was written in (for display only).
        angle_unit: The unit the spec was written in (for display only).
        path: The spec file, if the robot came from one.
        dynamics: Per-row :class:`LinkDynamics` (empty ones where the spec gives none).
        mass: Total mass [kg] (base included) for links whose mass is estimated, or ``None``
            for a uniform density of 1000 kg/m³ over the link solids.
        pose_forms: How the spec wrote ``base`` and ``tool`` (``"rpy"``, ``"quat"`` or ``"matrix"``),
            for display only.
    """

    name: str
    convention: Convention
    joints: tuple[Joint, ...]
    base: ArrayF = field(default_factory=lambda: np.eye(4))
    tool: ArrayF = field(default_factory=lambda: np.eye(4))
    locked: Mapping[int, float] = field(default_factory=dict)
    source: str = ""
    length_unit: str = "m"
    angle_unit: str = "rad"
    path: str | None = None
    dynamics: tuple[LinkDynamics, ...] = ()
    mass: float | None = None
    pose_forms: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not re.fullmatch(r"[A-Za-z0-9_-]+", self.name):
            raise SpecError(f"name must match [A-Za-z0-9_-]+, got {self.name!r}", key="name")
        if self.convention not in ("standard", "modified"):
            raise SpecError(
                f"convention must be 'standard' or 'modified', got {self.convention!r}",
                key="convention",
            )
        if isinstance(self.joints, (str, bytes)) or not hasattr(self.joints, "__len__"):
            raise ArgumentTypeError(f"joints must be a sequence of mjws.Joint, got {type(self.joints).__name__}")
        for k, j in enumerate(self.joints):
            if not isinstance(j, Joint):
                raise ArgumentTypeError(f"joints[{k}] must be an mjws.Joint, got {type(j).__name__}")
        if not self.joints or not any(j.is_joint for j in self.joints):
            raise SpecError("a robot needs at least one revolute or prismatic joint", key="joint")
        if len(self.joints) > MAX_ROWS:
            raise SpecError(f"{len(self.joints)} DH rows: more than the bound of {MAX_ROWS}", key="joint")
        for key in ("base", "tool"):
            try:
                m = np.array(getattr(self, key), dtype=np.float64)
            except (TypeError, ValueError):
                raise SpecError("must be a 4x4 transform", key=key) from None
            _check_transform(m, key)
            m.setflags(write=False)
            object.__setattr__(self, key, m)
        locked = {}
        for i, v in dict(self.locked).items():
            if not (isinstance(i, int) and 0 <= i < len(self.joints)) or not self.joints[i].is_joint:
                raise SpecError(f"locked row index {i!r} is not a joint row", key="lock")
            lo, hi = self.joints[i].limits
            if not (math.isfinite(v) and lo <= v <= hi):
                raise SpecError(f"lock value {v!r} outside the limits [{lo}, {hi}]", joint=i + 1, key="lock")
            locked[i] = float(v)
        if len(locked) == sum(j.is_joint for j in self.joints):
            raise SpecError("every joint is locked: nothing moves", key="lock")
        object.__setattr__(self, "locked", dict(sorted(locked.items())))
        object.__setattr__(self, "joints", tuple(self.joints))
        dyn = tuple(self.dynamics) or (LinkDynamics(),) * len(self.joints)
        if len(dyn) != len(self.joints):
            raise SpecError(f"dynamics has {len(dyn)} entries for {len(self.joints)} joints", key="dynamics")
        object.__setattr__(self, "dynamics", dyn)
        if self.mass is not None and not (math.isfinite(self.mass) and self.mass > 0):
            raise SpecError(f"must be a positive finite number, got {self.mass!r}", key="mass")
        if self.mass is not None and not MIN_MASS_KG <= self.mass <= MAX_MASS_KG:
            raise SpecError(f"{self.mass!r} kg is outside [{MIN_MASS_KG:g}, {MAX_MASS_KG:g}] kg", key="mass")

    # ---- sizes and names -------------------------------------------------------

    @property
    def n_joints(self) -> int:
        """The number of DH rows, locked ones included."""
        return len(self.joints)

    @property
    def joint_rows(self) -> tuple[int, ...]:
        """0-based row indices of the revolute and prismatic rows (locked ones included), in order."""
        return tuple(i for i, j in enumerate(self.joints) if j.is_joint)

    def joint_number(self, row: int) -> int:
        """The 1-based joint number of row ``row`` (0-based), counting only joint rows."""
        return self.joint_rows.index(row) + 1

    @property
    def free(self) -> tuple[int, ...]:
        """0-based row indices of the joints that move, in order."""
        return tuple(i for i in self.joint_rows if i not in self.locked)

    @property
    def dof(self) -> int:
        """The number of joints that move."""
        return len(self.free)

    @property
    def limits(self) -> ArrayF:
        """``(dof, 2)`` joint limits [rad or m] of the moving joints."""
        return np.array([self.joints[i].limits for i in self.free], dtype=np.float64)

    @property
    def home(self) -> ArrayF:
        """``(dof,)`` home configuration of the moving joints."""
        return np.array([self.joints[i].home for i in self.free], dtype=np.float64)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """MJCF joint names of the moving joints: ``joint<k>``, ``k`` the joint number."""
        return tuple(f"joint{self.joint_number(i)}" for i in self.free)

    def describe(self) -> str:
        """The DH table, limits, units and source as plain text, in the spec's own units (``mjws show``)."""
        return describe(self)

    # ---- derived robots ------------------------------------------------------------

    def lock(self, values: Mapping[int, float], *, name: str | None = None) -> Robot:
        """A copy with more joints held fixed.

        Args:
            values: ``{joint number (1-based, fixed rows not counted): value [rad or m]}``.
            name: The new robot's name (default: unchanged).
        """
        locked = dict(self.locked)
        rows = self.joint_rows
        for k, v in values.items():
            if not (isinstance(k, (int, np.integer)) and 1 <= k <= len(rows)):
                raise ArgumentError(f"lock: joint number {k!r} is not in 1..{len(rows)}")
            locked[rows[int(k) - 1]] = float(v)
        return dataclasses.replace(self, locked=locked, name=name or self.name)

    # ---- kinematics ----------------------------------------------------------------

    def pre_post(self, i: int) -> tuple[ArrayF, ArrayF]:
        """The fixed transforms ``(pre_i, post_i)`` of row ``i`` (0-based); see the module doc."""
        j = self.joints[i]
        post = rot_z(j.post_angle) @ trans(z=j.post_length)
        if self.convention == "standard":
            return np.eye(4), post @ trans(x=j.a) @ rot_x(j.alpha)
        return rot_x(j.alpha) @ trans(x=j.a), post

    def motion(self, i: int, q: npt.ArrayLike) -> ArrayF:
        """``J(q)`` of row ``i`` (0-based) for joint values ``q`` ``(...)``: ``(..., 4, 4)``."""
        j = self.joints[i]
        qa = np.asarray(q, dtype=np.float64)
        if j.type == "revolute":
            return rot_z(j.direction * qa)
        if j.type == "prismatic":
            return trans(z=j.direction * qa)
        return np.broadcast_to(np.eye(4), (*qa.shape, 4, 4)).copy()

    def full_q(self, q: npt.ArrayLike) -> ArrayF:
        """``(..., dof)`` → ``(..., n_joints)``, the locked values filled in (0 for fixed rows)."""
        qa = self.check_q(q)
        out = np.zeros((*qa.shape[:-1], self.n_joints))
        out[..., list(self.free)] = qa
        for i, v in self.locked.items():
            out[..., i] = v
        return out

    def check_q(self, q: npt.ArrayLike) -> ArrayF:
        """``q`` as float64 of shape ``(dof,)`` or ``(N, dof)``; an :class:`ArgumentError` names the shape."""
        try:
            qa = np.asarray(q, dtype=np.float64)
        except (TypeError, ValueError):
            raise ArgumentTypeError(f"q for {self.name} must be an array of numbers, got {type(q).__name__}") from None
        if qa.ndim not in (1, 2) or qa.shape[-1] != self.dof:
            raise ArgumentError(f"q for {self.name} must have shape ({self.dof},) or (N, {self.dof}), got {qa.shape}")
        # One pass each, no temporary (min/max propagate NaN): checked once here, never in the kernels.
        if qa.size and not (qa.min() >= -MAX_ABS_Q and qa.max() <= MAX_ABS_Q):
            raise ArgumentError(
                f"q for {self.name} must be finite and within ±{MAX_ABS_Q:g} (rad or m), "
                f"got values in [{qa.min()!r}, {qa.max()!r}]"
            )
        return qa

    def check_frame(self, frame: int | None) -> None:
        """Raises :class:`ArgumentError` unless ``frame`` is ``None`` or a DH frame ``0..n_joints``."""
        if frame is None:
            return
        if isinstance(frame, bool) or not isinstance(frame, (int, np.integer)) or not 0 <= frame <= self.n_joints:
            raise ArgumentError(f"frame must be None (the tool) or an int in 0..{self.n_joints}, got {frame!r}")

    def fk_reference(self, q: npt.ArrayLike, frame: int | None = None) -> ArrayF:
        """Forward kinematics by plain numpy matrix products: the definition.

        Args:
            q: ``(dof,)`` or ``(N, dof)`` joint values [rad or m].
            frame: ``None`` for ``base · A1 ⋯ An · tool``; ``k`` for ``base · A1 ⋯ Ak``.

        Returns:
            ``(4, 4)`` or ``(N, 4, 4)`` poses in the mounting frame [m].
        """
        self.check_frame(frame)
        qf = self.full_q(q)
        single = qf.ndim == 1
        qf = np.atleast_2d(qf)
        last = self.n_joints if frame is None else int(frame)
        T = np.broadcast_to(self.base, (qf.shape[0], 4, 4)).copy()
        for i in range(last):
            pre, post = self.pre_post(i)
            T = T @ pre @ self.motion(i, qf[:, i]) @ post
        if frame is None:
            T = T @ self.tool
        return T[0] if single else T

    def fk(self, q: npt.ArrayLike, frame: int | None = None, *, out: ArrayF | None = None) -> ArrayF:
        """Forward kinematics, compiled (see :mod:`mjws.jit.kernels`); agrees with :meth:`fk_reference` to 1e-12.

        Args:
            q: ``(dof,)`` or ``(N, dof)`` joint values [rad or m].
            frame: ``None`` for ``base · A1 ⋯ An · tool``; ``k`` for ``base · A1 ⋯ Ak`` (no tool).
            out: Optional C-contiguous float64 array of the result's shape to write into
                (saves the allocation, which for 1e6 poses costs as much as computing them).

        Returns:
            ``(4, 4)`` or ``(N, 4, 4)`` poses in the mounting frame [m] (``out`` if given).
        """
        self.check_frame(frame)
        qa = self.check_q(q)
        single = qa.ndim == 1
        q2 = np.atleast_2d(qa)
        if out is not None:
            if not isinstance(out, np.ndarray):
                raise ArgumentTypeError(f"out must be a numpy array, got {type(out).__name__}")
            if not out.flags.writeable:
                raise ArgumentError("out must be a writeable array (this one is read-only)")
            if out.shape != (*qa.shape[:-1], 4, 4) or out.dtype != np.float64 or not out.flags.c_contiguous:
                raise ArgumentError(f"out must be a C-contiguous float64 array of shape {(*qa.shape[:-1], 4, 4)}")
            fk_compiled(self, q2, frame, out=out.reshape(-1, 4, 4))
            return out
        result = fk_compiled(self, q2, frame)
        return result[0] if single else result

    def jacobian(self, q: npt.ArrayLike, frame: int | None = None) -> ArrayF:
        """Geometric Jacobian of the tool (or DH ``frame``'s origin), compiled like :meth:`fk`.

        Args:
            q: ``(dof,)`` or ``(N, dof)`` joint values [rad or m].
            frame: ``None`` for the tool; ``k`` for DH frame k (joints after it have zero columns).

        Returns:
            ``(6, dof)`` or ``(N, 6, dof)``: rows 0–2 the linear velocity of the frame's origin [m/s],
            rows 3–5 its angular velocity [rad/s], both in the mounting frame, per unit joint velocity.
        """
        self.check_frame(frame)
        qa = self.check_q(q)
        J = jacobian_compiled(self, np.atleast_2d(qa), frame)
        return J[0] if qa.ndim == 1 else J

    def check_extent(self) -> None:
        """Raises :class:`SpecError` for an arm with no length (a point has no workspace and no MuJoCo model).

        Not part of construction, so that an identity table stays a valid :class:`Robot` for the kinematics;
        specs, the voxel grid and the MJCF writer call it.
        """
        if not self.reach_bound() >= MIN_REACH_M:
            raise SpecError(
                f"the arm has no length (links and tool add up to {self.reach_bound():.3g} m, under "
                f"{MIN_REACH_M * 1000:g} mm): give some joint an a or d, or the tool an offset",
                key="joint",
            )

    def reach_bound(self) -> float:
        """An upper bound [m] on the distance of any DH frame or the tool from DH frame 0."""
        total = float(np.linalg.norm(self.tool[:3, 3]))
        for i, j in enumerate(self.joints):
            if i in self.locked and j.type == "prismatic":
                ext = abs(j.direction * self.locked[i] + j.offset)
            elif j.type == "prismatic":
                ext = max(abs(j.direction * j.limits[0] + j.offset), abs(j.direction * j.limits[1] + j.offset))
            else:
                ext = abs(j.d)
            total += abs(j.a) + ext
        return total


def _check_transform(m: ArrayF, key: str) -> None:
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise SpecError(f"must be a finite 4x4 transform, got shape {m.shape}", key=key)
    if np.abs(m[:3, 3]).max() > MAX_LENGTH_M:
        raise SpecError(f"translation {m[:3, 3].tolist()} is beyond the {MAX_LENGTH_M:g} m bound on lengths", key=key)
    R = m[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0 or not np.allclose(m[3], [0, 0, 0, 1]):
        raise SpecError("is not a rigid transform (rotation part not orthonormal)", key=key)
