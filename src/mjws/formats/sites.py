"""MuJoCo's site poses against the analytic chain: which sites stand for which DH frames, and the errors.

The generated model carries a site ``frame<k>`` at every DH frame ``k`` (``0 … n``) and ``attachment_site`` at the
tool; :func:`compare_fk` compares MuJoCo's poses of them with :meth:`~mjws.kinematics.robot.Robot.fk` of the same
configurations (the compiled chain: the tool's kernel and the one of every DH frame, those a study compiles anyway),
:func:`compare_at_sites` with the numpy reference chain, per site (to name the worst one).
"""

from __future__ import annotations

import mujoco
import numpy as np

from mjws._types import ArrayF
from mjws.errors import CheckError
from mjws.kinematics.robot import Robot
from mjws.kinematics.transforms import rotation_angle_between

__all__ = ["CHUNK", "compare_at_sites", "compare_fk", "qpos_index", "site_frames"]

#: Configurations compared at a time (MuJoCo's batch, the poses of one site): bounded memory.
CHUNK = 32768


def site_frames(robot: Robot, model: mujoco.MjModel) -> tuple[list[str], list[int], list[int | None]]:
    """The sites' names (``frame0 … frame<n>``, ``attachment_site``), their ids in ``model`` and their DH frames
    (``None``: the tool).

    Raises:
        CheckError: ``model`` lacks one of them (not a model of ``robot``).
    """
    names = [f"frame{k}" for k in range(robot.n_joints + 1)] + ["attachment_site"]
    ids = []
    for n in names:
        sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, n)
        if sid < 0:
            raise CheckError(f"model has no site {n!r}: not a model of {robot.name}")
        ids.append(sid)
    frames: list[int | None] = [*range(robot.n_joints + 1), None]
    return names, ids, frames


def qpos_index(robot: Robot, model: mujoco.MjModel) -> list[int]:
    """The ``qpos`` address of each of ``robot``'s moving joints in ``model``.

    Raises:
        CheckError: A joint is missing, or ``model`` has another ``nq``.
    """
    out = []
    for name in robot.joint_names:
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid < 0:
            raise CheckError(f"model has no joint {name!r}: not a model of {robot.name}")
        out.append(int(model.jnt_qposadr[jid]))
    if model.nq != robot.dof:
        raise CheckError(f"model has nq = {model.nq}, robot {robot.name} has {robot.dof} moving joints")
    return out


def compare_fk(
    robot: Robot, q: ArrayF, sids: list[int], frames: list[int | None], xpos: ArrayF, xmat: ArrayF
) -> tuple[ArrayF, ArrayF]:
    """Per configuration: the largest position [m] and rotation [rad] error over the sites ``sids`` (of DH frames
    ``frames``; rows of ``xpos`` ``(N', nsite, 3)`` and ``xmat`` ``(N', nsite, 9)``, ``N' >= N``) against
    :meth:`Robot.fk` of each site's frame: the compiled chain, the tool's kernel and the one of every DH frame
    (those a study compiles anyway, so the check compiles none of its own). ``CHUNK`` configurations at a time
    (bounded memory); a NaN counts as an infinite error."""
    n = len(q)
    perr, rerr = np.zeros(n), np.zeros(n)
    T = np.empty((min(n, CHUNK), 4, 4))
    for c0 in range(0, n, CHUNK):
        c1 = min(n, c0 + CHUNK)
        Tc = T[: c1 - c0]
        for s, frame in zip(sids, frames, strict=True):
            robot.fk(q[c0:c1], frame=frame, out=Tc)
            dp = Tc[:, :3, 3] - xpos[c0:c1, s]
            np.maximum(perr[c0:c1], np.sqrt(np.einsum("ij,ij->i", dp, dp)), out=perr[c0:c1])
            mat = xmat[c0:c1, s].reshape(-1, 3, 3)
            dR = Tc[:, :3, :3] - mat
            # 2·asin(‖ΔR‖_F / √8): full relative precision at the 1e-15 rad expected; past π/2, where its slope
            # grows without bound, rotation_angle_between's other form (a broken model only).
            rot = 2.0 * np.arcsin(np.minimum(np.sqrt(np.einsum("ijk,ijk->i", dR, dR) / 8.0), 1.0))
            if (far := rot >= np.pi / 2).any():
                rot[far] = rotation_angle_between(Tc[far, :3, :3], mat[far])
            np.maximum(rerr[c0:c1], rot, out=rerr[c0:c1])
    return np.nan_to_num(perr, nan=np.inf), np.nan_to_num(rerr, nan=np.inf)


def compare_at_sites(
    robot: Robot, q: ArrayF, frames: list[int | None], xpos: ArrayF, xmat: ArrayF
) -> tuple[ArrayF, ArrayF]:
    """Per (config, site): position error [m] and rotation error [rad], from the numpy reference chain
    (used for a handful of configurations: naming the worst site needs no compiled kernel per frame)."""
    pos = np.empty(xpos.shape[:2])
    rot = np.empty(xpos.shape[:2])
    for s, frame in enumerate(frames):
        T = robot.fk_reference(q, frame=frame).reshape(-1, 4, 4)
        pos[:, s] = np.linalg.norm(T[:, :3, 3] - xpos[:, s], axis=1)
        rot[:, s] = rotation_angle_between(T[:, :3, :3], xmat[:, s].reshape(-1, 3, 3))
    return pos, rot
