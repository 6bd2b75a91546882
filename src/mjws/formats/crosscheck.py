"""Proof that the generated MuJoCo model and the analytic kinematics agree.

* **static**: seeded configurations inside the limits are set as ``qpos`` of many
  simulations at once (:class:`mujoco.batch.Batch`, all threads), MuJoCo computes the
  kinematics, and every ``frame<k>`` site and ``attachment_site`` is compared, position
  and rotation, with :meth:`Robot.fk` for the same configuration.
* **stepped**: in the scene, with gravity and contacts, the position servos drive the
  arm through a sequence of sampled targets with ``mj_step``; at every step the site
  poses MuJoCo computed are compared with ``fk`` of the ``qpos`` they were computed
  from, and the tracking error against the targets is reported beside it.

Tolerances: 1e-9 m and 1e-9 rad. Both sides evaluate the same exact chain in float64
(the XML carries every kinematic number to the last bit), so the expected disagreement
is rounding, ~1e-15; 1e-9 flags any modelling error (a wrong offset or sign shows up
at the millimetre or degree level) while leaving six orders of magnitude for rounding.
"""

from __future__ import annotations

import copy
import dataclasses
import time
from dataclasses import dataclass, field
from typing import Any

import mujoco
import mujoco.batch
import numpy as np

from mjws._types import ArrayF
from mjws.core.limits import (
    MAX_CHECK_SAMPLES,
    MAX_TARGETS,
    MAX_THREADS,
    check_count,
    check_int,
    check_positive,
    check_seed,
)
from mjws.formats.load import as_robot
from mjws.formats.mjcf import compile_model
from mjws.formats.sites import CHUNK, compare_at_sites, compare_fk, qpos_index, site_frames
from mjws.jit.streams import random_configurations
from mjws.kinematics.robot import Robot

__all__ = ["TOL_POS_M", "TOL_ROT", "CrosscheckReport", "SteppedReport", "crosscheck"]

_MAX_SPEED = 1.0  # [rad/s or m/s] mean joint speed of the stepped check's moves
TOL_POS_M = 1e-9
TOL_ROT = 1e-9


@dataclass(frozen=True)
class SteppedReport:
    """The stepped (simulated) part of a cross-check.

    Attributes:
        steps: ``mj_step`` calls, each compared.
        targets: Joint-space targets driven through.
        max_pos_err_m: Largest site position disagreement with ``fk(qpos)`` [m].
        max_rot_err: Largest site rotation disagreement [rad].
        tracking_max_joint_err: Largest joint error at the end of each target's hold [rad or m].
        tracking_max_flange_err_m: Largest flange distance from ``fk(target)`` at the end of each hold [m].
        warnings: MuJoCo warnings raised while stepping (should be 0).
    """

    steps: int
    targets: int
    max_pos_err_m: float
    max_rot_err: float
    tracking_max_joint_err: float
    tracking_max_flange_err_m: float
    warnings: int


@dataclass(frozen=True)
class CrosscheckReport:
    """Outcome of :func:`crosscheck`; ``passed`` is within both tolerances, static and stepped."""

    robot: str
    samples: int
    seed: int
    sites: tuple[str, ...]
    max_pos_err_m: float
    max_rot_err: float
    worst_q: tuple[float, ...]
    worst_site: str
    tol_pos_m: float
    tol_rot: float
    seconds_static: float
    configs_per_s: float
    stepped: SteppedReport | None = None
    mujoco_version: str = field(default_factory=lambda: mujoco.__version__)

    @property
    def passed(self) -> bool:
        ok = self.max_pos_err_m <= self.tol_pos_m and self.max_rot_err <= self.tol_rot
        if self.stepped is not None:
            ok = ok and self.stepped.max_pos_err_m <= self.tol_pos_m and self.stepped.max_rot_err <= self.tol_rot
            ok = ok and self.stepped.warnings == 0
        return ok

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (the study's ``crosscheck.json``)."""
        out = dataclasses.asdict(self)
        out["passed"] = self.passed
        return out

    def line(self) -> str:
        """One readable line."""
        verdict = "PASS" if self.passed else "FAIL"
        text = (
            f"{verdict} {self.robot}: {self.samples} configs x {len(self.sites)} sites, "
            f"max error {self.max_pos_err_m:.2e} m / {self.max_rot_err:.2e} rad "
            f"(tolerance {self.tol_pos_m:g} m / {self.tol_rot:g} rad, worst {self.worst_site}), "
            f"{self.configs_per_s:.3g} configs/s"
        )
        if self.stepped is not None:
            s = self.stepped
            text += (
                f"; stepped {s.steps} steps: {s.max_pos_err_m:.2e} m / {s.max_rot_err:.2e} rad, "
                f"tracking <= {s.tracking_max_joint_err:.3g} joint, "
                f"{s.tracking_max_flange_err_m * 1000:.3g} mm flange, "
                f"{s.warnings} warnings"
            )
        return text


def crosscheck(
    robot: Robot,
    *,
    samples: int = 10_000,
    seed: int = 0,
    model: mujoco.MjModel | None = None,
    stepped_targets: int = 8,
    hold_s: float = 1.0,
    nthread: int = 0,
) -> CrosscheckReport:
    """Compares the MuJoCo model of ``robot`` with :meth:`Robot.fk`.

    Args:
        robot: The robot.
        samples: Static configurations, uniform in the limits (seeded).
        seed: Seed of the static and stepped configurations.
        model: The model to check (its scene); default: the generated files, compiled
            (the robot file alone for the static part, the scene for the stepped one).
        stepped_targets: Targets for the stepped check (0 skips it).
        hold_s: Time per target [s] in the stepped check.
        nthread: Threads for MuJoCo's batch (0: all CPUs).

    Returns:
        The report; ``report.passed`` says whether both parts are within tolerance.

    Raises:
        ArgumentError: A bad argument.
        CheckError: ``model`` is not a model of ``robot`` (a site or joint missing, another ``nq``).
    """
    robot = as_robot(robot)
    samples = check_count(samples, "samples", high=MAX_CHECK_SAMPLES)
    stepped_targets = check_count(stepped_targets, "stepped_targets", low=0, high=MAX_TARGETS)
    seed = check_seed(seed)
    hold_s = check_positive(hold_s, "hold_s", high=60.0, unit="number of seconds")
    check_int(nthread, "nthread", low=0, high=MAX_THREADS)
    scene = compile_model(robot) if model is None else model
    # The static part needs kinematics only: no contacts or constraints (twice as fast).
    kinematic = compile_model(robot, scene=False) if model is None else copy.copy(model)
    kinematic.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT | mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    names, sids, frames = site_frames(robot, kinematic)
    qadr = qpos_index(robot, kinematic)
    rng = np.random.default_rng(seed)
    q_all = random_configurations(robot, int(samples), rng)

    start = time.perf_counter()
    nsim = min(CHUNK, len(q_all))
    batch = mujoco.batch.Batch(kinematic, nsim=nsim, nthread=nthread)
    qpos = batch.bind("qpos")
    site_xpos = batch.bind("site_xpos")
    site_xmat = batch.bind("site_xmat")
    worst = (-1.0, 0, 0)
    max_rot = 0.0
    for c0 in range(0, len(q_all), nsim):
        q = q_all[c0 : c0 + nsim]
        n = len(q)
        qpos[:n, qadr] = q
        batch.forward(np.arange(n), stage=mujoco.mjtStage.mjSTAGE_POS)
        pos, rot = compare_fk(robot, q, sids, frames, site_xpos, site_xmat)
        k = int(np.argmax(pos))
        if pos[k] > worst[0]:
            worst = (float(pos[k]), c0 + k, 0)
        max_rot = max(max_rot, float(rot.max()))
    # Name the worst site of the worst configuration (a second, single-configuration look).
    qw = q_all[worst[1]][None]
    qpos[:1, qadr] = qw
    batch.forward(np.arange(1), stage=mujoco.mjtStage.mjSTAGE_POS)
    per_site, _ = compare_at_sites(robot, qw, frames, site_xpos[:1, sids], site_xmat[:1, sids])
    worst = (worst[0], worst[1], int(np.argmax(per_site[0])))
    elapsed = time.perf_counter() - start
    if stepped_targets:
        _, sids_s, _ = site_frames(robot, scene)
        stepped = _stepped(robot, scene, qpos_index(robot, scene), sids_s, frames, rng, stepped_targets, hold_s)
    else:
        stepped = None
    return CrosscheckReport(
        robot=robot.name,
        samples=int(samples),
        seed=seed,
        sites=tuple(names),
        max_pos_err_m=worst[0],
        max_rot_err=max_rot,
        worst_q=tuple(float(v) for v in q_all[worst[1]]),
        worst_site=names[worst[2]],
        tol_pos_m=TOL_POS_M,
        tol_rot=TOL_ROT,
        seconds_static=elapsed,
        configs_per_s=len(q_all) / elapsed,
        stepped=stepped,
    )


def _free_targets(
    robot: Robot, model: mujoco.MjModel, qadr: list[int], rng: np.random.Generator, n: int, start: ArrayF
) -> ArrayF:
    """``n`` targets the servos can reach one after the other from ``start``.

    Each is in the middle 80 % of every range, and the straight joint-space way to it is
    free of contacts (floor or self, checked at 16 points) and needs no more than 80 % of
    any actuator's force limit to hold against gravity. Where no such target turns up in
    200 tries, the last candidate is used anyway (the tracking error then shows it).
    """
    data = mujoco.MjData(model)
    limit = np.where(model.actuator_forcelimited > 0, model.actuator_forcerange[:, 1], np.inf)
    out = []
    prev = np.asarray(start, dtype=np.float64)

    def feasible(q: ArrayF) -> bool:
        data.qpos[qadr] = q
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        return data.ncon == 0 and bool(np.all(np.abs(data.qfrc_bias[qadr]) <= 0.8 * limit))

    for _ in range(n):
        q = prev
        for _try in range(200):
            q = random_configurations(robot, 1, rng, low=0.1, width=0.8)[0]
            if all(feasible(prev + (q - prev) * s) for s in np.linspace(0.0625, 1.0, 16)):
                break
        out.append(q)
        prev = q
    return np.array(out)


def _stepped(
    robot: Robot,
    model: mujoco.MjModel,
    qadr: list[int],
    sids: list[int],
    frames: list[int | None],
    rng: np.random.Generator,
    ntargets: int,
    hold_s: float,
) -> SteppedReport:
    """Drives the servos through ``ntargets`` sampled configurations.

    Each move is a smoothstep at no more than ``_MAX_SPEED`` (1 rad/s or 1 m/s peak joint
    speed is 1.5× that), followed by ``hold_s`` of holding; the tracking error is taken at
    the end of the hold.
    """
    data = mujoco.MjData(model)
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    if key >= 0:
        mujoco.mj_resetDataKeyframe(model, data, key)
    targets = _free_targets(robot, model, qadr, rng, ntargets, data.qpos[qadr].copy())
    hold = max(1, round(hold_s / model.opt.timestep))
    act_of = []
    for name in robot.joint_names:
        aid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name.replace("joint", "actuator"))
        act_of.append(aid)
    has_act = all(a >= 0 for a in act_of)
    qs, xpos, xmat = [], [], []
    joint_err = flange_err = 0.0
    flange_id = sids[-1]
    prev = data.qpos[qadr].copy()
    for target in targets:
        ramp = max(1, round(float(np.abs(target - prev).max()) / _MAX_SPEED / model.opt.timestep))
        for step in range(ramp + hold):
            s = min(1.0, (step + 1) / ramp)
            blend = prev + (target - prev) * (s * s * (3.0 - 2.0 * s))
            if has_act:
                data.ctrl[act_of] = blend
            qs.append(data.qpos[qadr].copy())  # mj_step computes kinematics from this qpos
            mujoco.mj_step(model, data)
            xpos.append(data.site_xpos[sids].copy())
            xmat.append(data.site_xmat[sids].copy())
        prev = target
        joint_err = max(joint_err, float(np.abs(data.qpos[qadr] - target).max()))
        mujoco.mj_kinematics(model, data)
        flange_err = max(flange_err, float(np.linalg.norm(data.site_xpos[flange_id] - robot.fk(target)[:3, 3])))
    pos, rot = compare_fk(robot, np.array(qs), list(range(len(sids))), frames, np.array(xpos), np.array(xmat))
    return SteppedReport(
        steps=len(qs),
        targets=ntargets,
        max_pos_err_m=float(pos.max()),
        max_rot_err=float(rot.max()),
        tracking_max_joint_err=joint_err,
        tracking_max_flange_err_m=flange_err,
        warnings=int(sum(w.number for w in data.warning)),
    )
