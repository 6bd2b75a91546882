"""Differential IK on a generated model: drive the flange to points of the workspace.

Targets are flange positions of seeded random configurations (so they are reachable).
Each control step solves a damped least-squares step with MuJoCo's site Jacobian of
``attachment_site`` and sends the result to the position servos, in the scene, with
gravity and contacts on. Gravity compensation (MuJoCo's ``gravcomp``) stands in for the
one every real arm controller runs, so that the servos' force limits go to motion.

    python examples/reach_targets.py ur5e --targets 5
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np

import mjws
from mjws.spec.catalog import models_dir


def reach_targets(name: str, *, targets: int = 5, seed: int = 1, seconds: float = 3.0) -> list[float]:
    """Flange distance [m] from each target after ``seconds`` of control."""
    robot = mjws.load_robot(name)
    spec = mujoco.MjSpec.from_file(str(models_dir() / name / "scene.xml"))  # the committed model
    for body in spec.bodies:
        body.gravcomp = 1.0  # set before compiling: MuJoCo sizes its gravity-compensation pass then
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home"))
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "attachment_site")
    lo, hi = robot.limits.T
    rng = np.random.default_rng(seed)
    # Reachable targets: flange positions of configurations near home (inside the limits).
    goals = robot.fk(np.clip(robot.home + rng.normal(0.0, 0.5, (targets, robot.dof)), lo, hi))[:, :3, 3]
    errors = []
    for goal in goals:
        q_goal = solve_ik(model, site, goal, data.qpos.copy(), lo, hi)
        start = data.qpos.copy()
        steps = round(seconds / model.opt.timestep)
        for k in range(steps):
            s = min(1.0, 2.0 * (k + 1) / steps)  # move in the first half, settle in the second
            data.ctrl[:] = start + (q_goal - start) * (s * s * (3.0 - 2.0 * s))
            mujoco.mj_step(model, data)
        mujoco.mj_kinematics(model, data)
        errors.append(float(np.linalg.norm(goal - data.site_xpos[site])))
    return errors


def solve_ik(
    model: mujoco.MjModel, site: int, goal: np.ndarray, q: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> np.ndarray:
    """Damped least squares on the site Jacobian (kinematics only), clipped to the limits."""
    data = mujoco.MjData(model)
    jac = np.zeros((3, model.nv))
    for _ in range(200):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        err = goal - data.site_xpos[site]
        if np.linalg.norm(err) < 1e-6:
            break
        mujoco.mj_comPos(model, data)  # mj_jacSite needs the com-based frames
        mujoco.mj_jacSite(model, data, jac, None, site)
        dq = jac.T @ np.linalg.solve(jac @ jac.T + 1e-6 * np.eye(3), err)
        q = np.clip(q + dq, lo, hi)
    return q


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robot", nargs="?", default="ur5e")
    parser.add_argument("--targets", type=int, default=5)
    args = parser.parse_args()
    for k, e in enumerate(reach_targets(args.robot, targets=args.targets)):
        print(f"target {k}: flange {e * 1000:.2f} mm from the goal")


if __name__ == "__main__":
    main()
