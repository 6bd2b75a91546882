"""One DH row (:class:`Joint`) and the optional physical data of the link it moves (:class:`LinkDynamics`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from mjws.core.limits import (
    MAX_ANGLE_RAD,
    MAX_GAIN,
    MAX_INERTIA,
    MAX_LENGTH_M,
    MAX_MASS_KG,
    MAX_REVOLUTE_SPAN_RAD,
    MIN_INERTIA,
    MIN_MASS_KG,
)
from mjws.errors import SpecError

__all__ = ["LIMIT_ROUNDING_RAD", "Joint", "JointType", "LinkDynamics"]

#: Revolute limits and spans may pass the 4π bounds by this much [rad]: a file's ±2π written to five or
#: six significant digits (MuJoCo Menagerie's UR10e: ``range="-6.28319 6.28319"``, 7e-6 over each way).
LIMIT_ROUNDING_RAD = 1e-4

JointType = Literal["revolute", "prismatic", "fixed"]


@dataclass(frozen=True)
class Joint:
    """One DH row, in SI units.

    Attributes:
        type: ``"revolute"`` (θ = direction·q + offset), ``"prismatic"`` (d = direction·q + offset)
            or ``"fixed"`` (a constant row: θ = theta and d = d, no joint).
        a: Link length [m] (``a_i``; ``a_{i-1}`` in the modified convention).
        alpha: Link twist [rad] (``α_i``; ``α_{i-1}`` in the modified convention).
        d: Fixed link offset [m] of a revolute or fixed row (0 for a prismatic one).
        theta: Fixed joint angle [rad] of a prismatic or fixed row (0 for a revolute one).
        offset: Added to ``direction·q`` [rad or m] (0 for a fixed row).
        limits: ``(min, max)`` of ``q`` [rad or m], ``min < max`` (``(0, 0)`` for a fixed row;
            ``(-π, π)`` for a continuous joint).
        home: The joint's home value [rad or m], inside ``limits``.
        direction: ``+1``, or ``-1`` where the joint's positive sense is opposite to the DH z axis.
        continuous: A revolute joint without limits (sampled over ``limits`` = ``(-π, π)``).
    """

    type: JointType
    a: float
    alpha: float
    d: float
    theta: float
    offset: float
    limits: tuple[float, float]
    home: float
    direction: int = 1
    continuous: bool = False

    def __post_init__(self) -> None:
        if self.type not in ("revolute", "prismatic", "fixed"):
            raise SpecError(f"joint type must be 'revolute', 'prismatic' or 'fixed', got {self.type!r}")
        for name in ("a", "alpha", "d", "theta", "offset", "home"):
            if not math.isfinite(getattr(self, name)):
                raise SpecError(f"{name} must be finite, got {getattr(self, name)!r}")
        if isinstance(self.direction, bool) or self.direction not in (1, -1):
            raise SpecError(f"direction must be 1 or -1, got {self.direction!r}")
        if self.type == "fixed":
            if self.limits != (0.0, 0.0) or self.home != 0.0 or self.offset != 0.0 or self.direction != 1:
                raise SpecError("a fixed row has no limits, home, offset or direction")
            if self.continuous:
                raise SpecError("a fixed row cannot be continuous")
            self._check_bounds()
            return
        lo, hi = self.limits
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise SpecError(f"limits must be finite, got {self.limits!r}", key="limits")
        if not lo < hi:
            raise SpecError(f"limits must be [min, max] with min < max, got {self.limits!r}", key="limits")
        if not lo <= self.home <= hi:
            raise SpecError(f"home {self.home!r} is outside the limits {self.limits!r}", key="home")
        if self.type == "prismatic" and self.d != 0.0:
            raise SpecError("a prismatic joint has no fixed d (d = q + offset)")
        if self.type == "revolute" and self.theta != 0.0:
            raise SpecError("a revolute joint has no fixed theta (theta = q + offset)")
        if self.continuous and (self.type != "revolute" or self.limits != (-math.pi, math.pi)):
            raise SpecError("only a revolute joint can be continuous (sampled over [-pi, pi])")
        self._check_bounds()

    def _check_bounds(self) -> None:
        """Sane physical ranges (:mod:`mjws.core.limits`): what the kernels, the grid and MuJoCo can all take."""
        angles = ["alpha", "theta", *(["offset"] if self.type == "revolute" else [])]
        lengths = ["a", "d", *(["offset"] if self.type == "prismatic" else [])]
        for name in lengths:
            if abs(getattr(self, name)) > MAX_LENGTH_M:
                raise SpecError(
                    f"{getattr(self, name)!r} m is beyond the {MAX_LENGTH_M:g} m bound on lengths", key=name
                )
        for name in angles:
            if abs(getattr(self, name)) > MAX_ANGLE_RAD:
                raise SpecError(f"{getattr(self, name)!r} rad is beyond the 4*pi bound on angles", key=name)
        if self.type == "fixed":
            return
        lo, hi = self.limits
        if self.type == "revolute":
            if (
                not (math.isfinite(lo) and math.isfinite(hi))
                or max(abs(lo), abs(hi)) > MAX_ANGLE_RAD + LIMIT_ROUNDING_RAD
            ):
                raise SpecError(
                    f"{list(self.limits)} rad is beyond the 4*pi bound on revolute limits "
                    f"(to {LIMIT_ROUNDING_RAD:g} rad) "
                    '(an unlimited joint is limits = "continuous")',
                    key="limits",
                )
            if hi - lo > MAX_REVOLUTE_SPAN_RAD + LIMIT_ROUNDING_RAD:
                raise SpecError(
                    f"the range {hi - lo:.6g} rad is wider than two turns (4*pi, to {LIMIT_ROUNDING_RAD:g} rad); "
                    'an unlimited joint is limits = "continuous"',
                    key="limits",
                )
        elif not (math.isfinite(lo) and math.isfinite(hi)) or max(abs(lo), abs(hi)) > MAX_LENGTH_M:
            raise SpecError(
                f"{list(self.limits)} m is beyond the {MAX_LENGTH_M:g} m bound on prismatic limits", key="limits"
            )

    @property
    def is_joint(self) -> bool:
        """False for a fixed row."""
        return self.type != "fixed"

    @property
    def post_angle(self) -> float:
        """The fixed rotation about z [rad] after the joint motion."""
        return self.offset if self.type == "revolute" else self.theta

    @property
    def post_length(self) -> float:
        """The fixed translation along z [m] after the joint motion."""
        return self.offset if self.type == "prismatic" else self.d


@dataclass(frozen=True)
class LinkDynamics:
    """Optional physical data of link i (the body moved by joint i), all SI.

    Attributes:
        mass: [kg], or ``None`` to estimate it from the link's geometry.
        com: Centre of mass [m] in DH frame i (the frame at the distal end of link i,
            Spong's convention, as Barrett's and UR's tables give it).
        inertia: ``(Ixx, Iyy, Izz, Ixy, Ixz, Iyz)`` [kg·m²] about the centre of mass, in
            the axes of DH frame i; ``None`` to estimate it from the link's geometry.
        kp: Position-servo stiffness [N·m/rad or N/m]; ``None``: chosen by the generator.
        kd: Servo damping [N·m·s/rad or N·s/m]; ``None``: chosen by the generator.
        effort: Actuator force limit [N·m or N]; ``None``: unlimited.
        velocity: Joint speed limit [rad/s or m/s] (URDF's ``<limit velocity>``; no MuJoCo equivalent);
            ``None``: not stated.
    """

    mass: float | None = None
    com: tuple[float, float, float] | None = None
    inertia: tuple[float, float, float, float, float, float] | None = None
    kp: float | None = None
    kd: float | None = None
    effort: float | None = None
    velocity: float | None = None

    def __post_init__(self) -> None:
        for key in ("mass", "kp", "kd", "effort", "velocity"):
            v = getattr(self, key)
            if v is not None and not (math.isfinite(v) and v > 0):
                raise SpecError(f"{key} must be a positive finite number, got {v!r}", key=key)
            if v is not None and key != "mass" and v > MAX_GAIN:
                raise SpecError(f"{key} {v!r} is beyond the {MAX_GAIN:g} bound", key=key)
        if self.mass is not None and not MIN_MASS_KG <= self.mass <= MAX_MASS_KG:
            raise SpecError(
                f"mass {self.mass!r} kg is outside [{MIN_MASS_KG:g}, {MAX_MASS_KG:g}] kg (what MuJoCo can step)",
                key="mass",
            )
        if self.com is not None and (len(self.com) != 3 or not all(math.isfinite(c) for c in self.com)):
            raise SpecError(f"com must be three finite numbers, got {self.com!r}", key="com")
        if self.com is not None and max(abs(c) for c in self.com) > MAX_LENGTH_M:
            raise SpecError(f"com {list(self.com)} is beyond the {MAX_LENGTH_M:g} m bound on lengths", key="com")
        if self.inertia is not None:
            if self.mass is None or self.com is None:
                raise SpecError("inertia needs mass and com as well", key="inertia")
            if len(self.inertia) != 6 or not all(math.isfinite(c) for c in self.inertia):
                raise SpecError(f"inertia must be six finite numbers, got {self.inertia!r}", key="inertia")
            ixx, iyy, izz, ixy, ixz, iyz = self.inertia
            eig = np.linalg.eigvalsh(np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]))
            if eig[0] <= 0 or eig[0] + eig[1] < eig[2] * (1 - 1e-9):
                raise SpecError("inertia must be positive definite and satisfy the triangle inequality", key="inertia")
            if not (eig[0] >= MIN_INERTIA and eig[2] <= MAX_INERTIA):
                raise SpecError(
                    f"inertia's principal moments [{eig[0]:.3g}, {eig[2]:.3g}] are outside "
                    f"[{MIN_INERTIA:g}, {MAX_INERTIA:g}] kg m^2 (what MuJoCo can step)",
                    key="inertia",
                )
        if self.com is not None and self.mass is None:
            raise SpecError("com needs mass as well", key="com")
