"""A base pose checked as the arm would be used there: each task solved by IK, the solution checked in the cell.

For each base and task, :func:`~mjws.dexterity.ik.solve_ik` solves ``B⁻¹·T`` (the task in the mounting frame);
the solution must be within the IK tolerances and the joint limits (the solver keeps it inside) and free of
contacts in the cell (:class:`~mjws.placement.cell.CellModel`: arm–cell and link–link, MuJoCo's collision
detection). Tasks beyond the arm's reach bound from the base are unreachable without IK; pairs the map does
not hold get fewer restarts. A solution in contact is not the end: the task is solved again from other random
starts, up to ``rounds`` times, and the first contact-free solution is kept. Every base of a batch is solved
in one batched IK call.

A task's **manipulability** is Yoshikawa's ``sqrt(det(J̃ J̃ᵀ))`` (``J̃ᵀ J̃`` below six joints) of the solution,
with ``J̃ = [J_v / L; J_ω]`` and ``L`` the arm's reach bound, the dexterity map's normalisation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from mjws._types import ArrayF
from mjws.dexterity.ik import solve_ik
from mjws.dexterity.inverse import base_relative
from mjws.jit.streams import random_configurations
from mjws.kinematics.robot import Robot
from mjws.placement.cell import CellModel

__all__ = ["RESTARTS", "RESTARTS_UNLIKELY", "Verified", "manipulability", "verify_bases"]

RESTARTS = 32  # IK restarts of a pair the map holds (solve_ik's default)
RESTARTS_UNLIKELY = 4  # ... and of one it does not


def manipulability(robot: Robot, q: ArrayF, length_m: float) -> ArrayF:
    """``(N,)`` Yoshikawa manipulability of configurations ``q`` ``(N, dof)``, linear rows divided by ``length_m``."""
    q = np.atleast_2d(q)
    if not len(q):
        return np.zeros(0)
    J = robot.jacobian(q).copy()
    J[:, :3] /= length_m
    G = J @ np.swapaxes(J, 1, 2) if robot.dof >= 6 else np.swapaxes(J, 1, 2) @ J
    return np.sqrt(np.maximum(np.linalg.det(G), 0.0))


@dataclass(frozen=True)
class Verified:
    """The tasks at a batch of bases (arrays ``(K, T, ...)``).

    Attributes:
        q: Joint values of the kept solution [rad or m].
        pos_err_m, rot_err_rad: Its errors.
        solved: Within the IK tolerances.
        collision_free: The kept solution has no contact in the cell.
        contact: The colliding pair of a solved task with no contact-free solution found, else None.
        manipulability: Of the kept solution (0 where unsolved).
    """

    q: ArrayF
    pos_err_m: ArrayF
    rot_err_rad: ArrayF
    solved: npt.NDArray[np.bool_]
    collision_free: npt.NDArray[np.bool_]
    contact: list[list[tuple[str, str] | None]]
    manipulability: ArrayF

    @property
    def reached(self) -> npt.NDArray[np.bool_]:
        """Solved and contact-free."""
        return self.solved & self.collision_free

    def record(self, b: int, t: int) -> dict[str, Any]:
        """Task ``t`` at base ``b`` as JSON: ``reached``, ``q``, ``pos_err_m``, ``rot_err_rad``, ``collision_free``
        (None where IK found no solution), ``contact`` (the pair, or None), ``manipulability``."""
        pair = self.contact[b][t]
        return {
            "reached": bool(self.reached[b, t]),
            "q": [float(v) for v in self.q[b, t]],
            "pos_err_m": float(self.pos_err_m[b, t]),
            "rot_err_rad": float(self.rot_err_rad[b, t]),
            "collision_free": bool(self.collision_free[b, t]) if self.solved[b, t] else None,
            "contact": None if pair is None else [pair[0], pair[1]],
            "manipulability": float(self.manipulability[b, t]),
        }

    @staticmethod
    def concat(parts: list[Verified]) -> Verified:
        """The bases of several batches as one."""

        def cat(f: str) -> npt.NDArray:
            return np.concatenate([getattr(v, f) for v in parts])

        contact = [c for v in parts for c in v.contact]
        return Verified(cat("q"), cat("pos_err_m"), cat("rot_err_rad"), cat("solved"), cat("collision_free"),
                        contact, cat("manipulability"))  # fmt: skip


def verify_bases(
    robot: Robot,
    cell: CellModel,
    tasks: ArrayF,
    bases: ArrayF,
    *,
    pos_tol: float = 1e-3,
    rot_tol: float = math.radians(1.0),
    rounds: int = 4,
    seed: int = 0,
    length_m: float | None = None,
    prior: npt.ArrayLike | None = None,
) -> Verified:
    """Every task (world ``(T, 4, 4)``) at every base (``(K, 4)`` ``x, y, z, yaw``), as the module doc says.

    ``prior`` ``(K, T)``: the pairs the dexterity map holds; the others get :data:`RESTARTS_UNLIKELY` IK
    restarts instead of :data:`RESTARTS` (the map misses a few reachable poses, so they are still tried).
    """
    K, T = len(bases), len(tasks)
    local = base_relative(bases, tasks)
    n = K * T
    q = np.tile(robot.home, (n, 1))
    home = robot.fk(robot.home)
    pe = np.linalg.norm(local[:, :3, 3] - home[:3, 3], axis=1)
    re = np.zeros(n)
    ok = np.zeros(n, dtype=bool)
    # Beyond the reach bound of DH frame 0 no configuration can do: no IK (a proof, not a guess).
    far = np.linalg.norm(local[:, :3, 3] - robot.base[:3, 3], axis=1) > robot.reach_bound() + pos_tol
    likely = np.ones(n, dtype=bool) if prior is None else np.asarray(prior, dtype=bool).reshape(n)
    for group, restarts in ((~far & likely, RESTARTS), (~far & ~likely, RESTARTS_UNLIKELY)):
        idx = np.flatnonzero(group)
        if len(idx):
            res = solve_ik(robot, local[idx], pos_tol=pos_tol, rot_tol=rot_tol, seed=seed, restarts=restarts)
            q[idx], pe[idx], re[idx], ok[idx] = res.q, res.pos_err_m, res.rot_err_rad, res.success
    base_of = np.repeat(np.arange(K), T)
    contact: list[tuple[str, str] | None] = [None] * (K * T)

    def check(idx: npt.NDArray[np.int64]) -> None:
        for b in np.unique(base_of[idx]):
            sel = idx[base_of[idx] == b]
            for i, pair in zip(sel, cell.contacts(bases[b], q[sel]), strict=True):
                contact[i] = pair

    check(np.flatnonzero(ok))
    rng = np.random.default_rng([seed, 1])
    for r in range(rounds):
        again = np.flatnonzero(ok & np.array([c is not None for c in contact]))
        if not len(again):
            break
        start = random_configurations(robot, len(again), rng)
        retry = solve_ik(robot, local[again], q0=start, pos_tol=pos_tol, rot_tol=rot_tol, seed=seed + r + 1)
        hit = retry.success
        old = [contact[i] for i in again[hit]]
        q_old = q[again[hit]].copy()
        q[again[hit]] = retry.q[hit]
        check(again[hit])
        for k, i in enumerate(again[hit]):  # keep a contact-free solution, else the first one found
            if contact[i] is not None:
                q[i], contact[i] = q_old[k], old[k]
            else:
                pe[i], re[i] = retry.pos_err_m[hit][k], retry.rot_err_rad[hit][k]
    free = np.array([c is None for c in contact]) & ok  # unsolved: not checked (False)
    L = robot.reach_bound() if length_m is None else length_m
    man = np.zeros(K * T)
    man[ok] = manipulability(robot, q[ok], L)
    return Verified(
        q.reshape(K, T, -1), pe.reshape(K, T), re.reshape(K, T), ok.reshape(K, T), free.reshape(K, T),
        [contact[b * T : (b + 1) * T] for b in range(K)], man.reshape(K, T),
    )  # fmt: skip
