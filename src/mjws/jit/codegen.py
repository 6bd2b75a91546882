"""Source generation for kernels specialised to one DH table.

The chain ``base · pre_1 · J(q_1) · post_1 ⋯ · tool`` is multiplied out symbolically:
each matrix entry is kept as a *linear form* over already-computed scalars
(``{name: coefficient} + constant``), so products with the constant matrices
(``pre``, ``post``, base, tool, locked joints) fold into coefficients, and zero and
±1 terms vanish. Only a joint's motion (``Rz(q)`` or ``Tz(q)``) multiplies two
non-constant terms, and only there is a new scalar emitted. The result is a block of
straight-line Python that numba compiles into a loop LLVM can vectorise.

The generated source contains only identifiers made here and ``repr()`` of finite
floats taken from a validated :class:`~mjws.kinematics.robot.Robot`: nothing of a spec's text.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = ["SINCOS_CONSTANTS", "ChainCode", "Lin", "chain_code", "points_code", "snap"]

_SNAP = 1e-15

# fdlibm's kernel coefficients (|r| <= pi/4) and its two-part pi/2 (pio2_1 has 33
# significant bits, so k * PIO2_1 is exact for the |k| < 2**20 seen here).
SINCOS_CONSTANTS = {
    "TWO_OVER_PI": 0.6366197723675814,
    "PIO2_1": 1.57079632673412561417e00,
    "PIO2_1T": 6.07710050650619224932e-11,
    "S1": -1.66666666666666324348e-01,
    "S2": 8.33333333332248946124e-03,
    "S3": -1.98412698298579493134e-04,
    "S4": 2.75573137070700676789e-06,
    "S5": -2.50507602534068634195e-08,
    "S6": 1.58969099521155010221e-10,
    "C1": 4.16666666666666019037e-02,
    "C2": -1.38888888888741095749e-03,
    "C3": 2.48015872894767294178e-05,
    "C4": -2.75573143513906633035e-07,
    "C5": 2.08757232129817482790e-09,
    "C6": -1.13596475577881948265e-11,
}


def snap(x: float) -> float:
    """``x``, or exactly 0 or ±1 where it is within 1e-15 of one (constants of the chain)."""
    for target in (0.0, 1.0, -1.0):
        if abs(x - target) < _SNAP:
            return target
    return float(x)


@dataclass
class Lin:
    """``sum(coef * name) + const``, the symbolic value of one matrix entry."""

    terms: dict[str, float] = field(default_factory=dict)
    const: float = 0.0

    @staticmethod
    def of(value: float) -> Lin:
        return Lin({}, snap(value))

    @property
    def is_const(self) -> bool:
        return not self.terms

    def scaled(self, k: float) -> Lin:
        k = snap(k)
        if k == 0.0:
            return Lin()
        return Lin({n: c * k for n, c in self.terms.items()}, self.const * k)

    def plus(self, other: Lin) -> Lin:
        terms = dict(self.terms)
        for n, c in other.terms.items():
            terms[n] = terms.get(n, 0.0) + c
        return Lin({n: snap(c) for n, c in terms.items() if snap(c) != 0.0}, snap(self.const + other.const))

    def expr(self) -> str:
        parts = []
        for n, c in self.terms.items():
            if c == 1.0:
                parts.append(n)
            elif c == -1.0:
                parts.append(f"-{n}")
            else:
                parts.append(f"{c!r} * {n}")
        if self.const != 0.0 or not parts:
            parts.append(repr(self.const))
        return " + ".join(parts).replace("+ -", "- ")


def _sincos_lines(x: str, s: str, c: str) -> list[str]:
    """Straight-line, branch-free sin/cos of ``x`` (selects only, so it vectorises)."""
    return [
        f"k_ = np.floor({x} * TWO_OVER_PI + 0.5)",
        f"r_ = ({x} - k_ * PIO2_1) - k_ * PIO2_1T",
        "z_ = r_ * r_",
        "sr_ = r_ + r_ * z_ * (S1 + z_ * (S2 + z_ * (S3 + z_ * (S4 + z_ * (S5 + z_ * S6)))))",
        "cr_ = 1.0 - 0.5 * z_ + z_ * z_ * (C1 + z_ * (C2 + z_ * (C3 + z_ * (C4 + z_ * (C5 + z_ * C6)))))",
        # The quadrant n = k mod 4 turns (sin r, cos r) by n·π/2: sin(nπ/2) = 1 − |n − 1| and
        # cos(nπ/2) = |n − 2| − 1 are exactly 0 or ±1, so the products below are exact.
        "n_ = k_ - 4.0 * np.floor(k_ * 0.25)",
        "sq_ = 1.0 - abs(n_ - 1.0)",
        "cq_ = abs(n_ - 2.0) - 1.0",
        f"{s} = sq_ * cr_ + cq_ * sr_",
        f"{c} = cq_ * cr_ - sq_ * sr_",
    ]


def _joint_trig(x: str, s: str, c: str, direction: int) -> list[str]:
    """sin and cos of a revolute joint's motion ``Rz(direction·x)`` (sin is odd, cos even)."""
    return _sincos_lines(x, s, c) + ([f"{s} = -{s}"] if direction < 0 else [])


@dataclass
class ChainCode:
    """Straight-line code computing one pose from the joint inputs ``x0 … x{dof-1}``.

    Attributes:
        lines: Statements, in order, using only ``math`` and the sincos constants.
        entries: 3×4 linear forms of the pose's top three rows, after ``lines`` ran.
        frames: The same for every DH frame ``0 … last`` passed on the way.
        axes: For each moving joint on the way, in order: its row and the linear forms of its
            axis (the body frame's z) and of a point on it (the body frame's origin), mounting frame.
    """

    lines: list[str]
    entries: list[list[Lin]]
    frames: list[list[list[Lin]]]
    axes: list[tuple[int, list[Lin], list[Lin]]] = field(default_factory=list)


def _const_matrix(M: list[list[Lin]], C: np.ndarray) -> list[list[Lin]]:
    out = []
    for r in range(3):
        row = []
        for col in range(4):
            acc = Lin()
            for k in range(3):
                acc = acc.plus(M[r][k].scaled(C[k, col]))
            if col == 3:
                acc = acc.plus(M[r][3])
            row.append(acc)
        out.append(row)
    return out


def chain_code(robot: Robot, frame: int | None, inputs: list[str]) -> ChainCode:
    """Symbolic chain for ``robot.fk(q, frame)``, the moving joints read from ``inputs``."""
    lines: list[str] = []
    M = [[Lin.of(robot.base[r, c]) for c in range(4)] for r in range(3)]
    last = robot.n_joints if frame is None else frame
    free_pos = {row: k for k, row in enumerate(robot.free)}
    counter = [0]
    frames = [M]
    axes: list[tuple[int, list[Lin], list[Lin]]] = []

    def new_var(expr: str) -> Lin:
        name = f"t{counter[0]}"
        counter[0] += 1
        lines.append(f"{name} = {expr}")
        return Lin({name: 1.0})

    for i in range(last):
        pre, post = robot.pre_post(i)
        joint = robot.joints[i]
        M = _const_matrix(M, pre)
        if i not in robot.locked and joint.is_joint:
            axes.append((i, [M[r][2] for r in range(3)], [M[r][3] for r in range(3)]))
        if i in robot.locked:
            M = _const_matrix(M, robot.motion(i, robot.locked[i]))
        elif joint.is_joint:
            x = inputs[free_pos[i]]
            if joint.type == "revolute":
                s, c = f"s{i}", f"c{i}"
                lines.extend(_joint_trig(x, s, c, joint.direction))
                newM = []
                for r in range(3):
                    m0, m1 = M[r][0], M[r][1]
                    col0 = _times(m0, c, new_var).plus(_times(m1, s, new_var))
                    col1 = _times(m1, c, new_var).plus(_times(m0, s, new_var).scaled(-1.0))
                    newM.append([_fold(col0, new_var), _fold(col1, new_var), M[r][2], M[r][3]])
                M = newM
            else:
                sign = float(joint.direction)
                M = [
                    [M[r][0], M[r][1], M[r][2], M[r][3].plus(_times(M[r][2], x, new_var).scaled(sign))]
                    for r in range(3)
                ]
        M = _const_matrix(M, post)
        frames.append(M)
    if frame is None:
        M = _const_matrix(M, robot.tool)
    return ChainCode(lines, M, frames, axes)


def _times(lin: Lin, var: str, new_var: Callable[[str], Lin]) -> Lin:
    """``lin * var`` as a linear form: direct when ``lin`` is constant, else via a new scalar."""
    if lin.is_const:
        return Lin({var: lin.const}) if lin.const != 0.0 else Lin()
    if len(lin.terms) == 1 and lin.const == 0.0:
        ((name, coef),) = lin.terms.items()
        return new_var(f"{name} * {var}").scaled(coef)
    return new_var(f"({lin.expr()}) * {var}")


def _is_zero(lin: Lin) -> bool:
    """Whether ``lin`` is the constant 0 exactly (a coordinate that any product leaves 0)."""
    return lin.is_const and lin.const == 0.0


def _fold(lin: Lin, new_var: Callable[[str], Lin]) -> Lin:
    """Collapses a long linear form into one scalar, so later products stay short."""
    if len(lin.terms) <= 1:
        return lin
    return new_var(lin.expr())


def _apply_const(C: np.ndarray, v: list[Lin]) -> list[Lin]:
    """``C · (v, 1)`` for a constant 4×4 (or 3×4) transform ``C`` and a point of linear forms ``v``."""
    out = []
    for r in range(3):
        acc = Lin.of(C[r, 3])
        for c in range(3):
            acc = acc.plus(v[c].scaled(C[r, c]))
        out.append(acc)
    return out


def points_code(
    robot: Robot, targets: list[tuple[int | None, list[float]]], inputs: list[str], trig_rows: Collection[int] = ()
) -> tuple[list[str], list[list[Lin]]]:
    """Straight-line code for points alone, each carried from its own frame back to the mounting frame.

    ``targets``: ``(frame, local)`` pairs — the point ``local`` fixed in DH frame ``frame`` (``None``: in
    the tool frame). A point needs only its coordinates turned by each joint on the way (a rotation of two
    of them, four products) instead of the frame's whole rotation (twelve), which is all a position sampler
    needs. A point on a revolute joint's axis (both coordinates it turns exactly 0: a flange on the last joint's
    axis, as every bundled arm's) is not turned by it: no sin/cos of that joint unless another point needs them or
    its row is in ``trig_rows`` — so a joint that moves no point is absent from the lines. Returns the lines (each
    revolute joint's sin/cos emitted once, shared by the points) and each point's three linear forms (mounting
    frame), in ``targets``' order."""
    lines: list[str] = []
    free_pos = {row: k for k, row in enumerate(robot.free)}
    counter = [0]
    emitted: set[int] = set()

    def trig(row: int) -> None:
        """Row ``row``'s ``s{row}``, ``c{row}`` lines, once."""
        if row not in emitted:
            emitted.add(row)
            lines.extend(_joint_trig(inputs[free_pos[row]], f"s{row}", f"c{row}", robot.joints[row].direction))

    for row in trig_rows:
        if row in free_pos and row not in robot.locked and robot.joints[row].type == "revolute":
            trig(row)

    def new_var(expr: str) -> Lin:
        name = f"u{counter[0]}"
        counter[0] += 1
        lines.append(f"{name} = {expr}")
        return Lin({name: 1.0})

    out = []
    for frame, local in targets:
        last = robot.n_joints if frame is None else frame
        v = [Lin.of(x) for x in local]
        if frame is None:
            v = _apply_const(robot.tool, v)
        for i in reversed(range(last)):
            pre, post = robot.pre_post(i)
            joint = robot.joints[i]
            v = _apply_const(post, v)
            if i in robot.locked:
                v = _apply_const(robot.motion(i, robot.locked[i]), v)
            elif joint.is_joint:
                if joint.type == "revolute" and not (_is_zero(v[0]) and _is_zero(v[1])):
                    trig(i)
                    s, c = f"s{i}", f"c{i}"
                    vx, vy = v[0], v[1]
                    nx = _times(vx, c, new_var).plus(_times(vy, s, new_var).scaled(-1.0))
                    ny = _times(vx, s, new_var).plus(_times(vy, c, new_var))
                    v = [_fold(nx, new_var), _fold(ny, new_var), v[2]]
                elif joint.type != "revolute":
                    v = [v[0], v[1], v[2].plus(Lin({inputs[free_pos[i]]: float(joint.direction)}))]
            v = _apply_const(pre, v)
        out.append(_apply_const(robot.base, v))
    return lines, out
