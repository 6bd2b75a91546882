"""The whole arm's swept volume: the marking kernel against the whole-box kernel it replaced, and arm_envelope.

    .venv/bin/python benchmarks/arm.py [ROBOT ...]      (default: ur5e panda wam7)

Per robot: 4096 configurations of its uniform stream (seed 0), its collision geoms placed by MuJoCo, 2 cm voxels.
``mark_geoms`` (mjws: each row's part near the geom's axis line, vectorised, plain stores) against the whole-box
kernel of 0.3.7 (defined here: every voxel of each geom's box, scalar), one thread, interleaved, best of 3; the
counts and nearest distances compared bit for bit. Then ``arm_envelope(robot)`` at 2 cm (its defaults otherwise)
on mjws's threads, wall seconds (one run).
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np
from common import machine

import mjws
from mjws.jit.vectors import numba
from mjws.workspace import arm

VOXEL = 0.02
CONFIGS = 1 << 12


@numba.njit(nogil=True, boundscheck=False)
def whole_box(counts, near, origin, h, pos, axis, kind, radius, half, delta, cap):  # pragma: no cover
    """0.3.7's kernel: every voxel of each geom's box, one at a time (the same distance, the same bits)."""
    nx, ny, nz = counts.shape
    dims = (nx, ny, nz)
    for n in range(pos.shape[0]):
        for g in range(pos.shape[1]):
            r, hl = radius[g], half[g]
            lo = np.empty(3, np.int64)
            hi = np.empty(3, np.int64)
            for a in range(3):
                ext = abs(axis[n, g, a]) * hl + r + cap
                lo[a] = max(math.floor((pos[n, g, a] - ext - origin[a]) / h), 0)
                hi[a] = min(math.floor((pos[n, g, a] + ext - origin[a]) / h), dims[a] - 1)
            for i in range(lo[0], hi[0] + 1):
                dx = origin[0] + (i + 0.5) * h - pos[n, g, 0]
                for j in range(lo[1], hi[1] + 1):
                    dy = origin[1] + (j + 0.5) * h - pos[n, g, 1]
                    for k in range(lo[2], hi[2] + 1):
                        dz = origin[2] + (k + 0.5) * h - pos[n, g, 2]
                        t = dx * axis[n, g, 0] + dy * axis[n, g, 1] + dz * axis[n, g, 2]
                        rho2 = max(dx * dx + dy * dy + dz * dz - t * t, 0.0)
                        if kind[g] == 0:
                            tc = min(max(t, -hl), hl)
                            dist = max(math.sqrt(rho2 + (t - tc) * (t - tc)) - r, 0.0)
                        else:
                            er = max(math.sqrt(rho2) - r, 0.0)
                            ea = max(abs(t) - hl, 0.0)
                            dist = math.sqrt(er * er + ea * ea)
                        near[i, j, k] = min(near[i, j, k], np.float32(dist))
                        counts[i, j, k] += np.uint32(dist <= delta)


def chunk(robot: mjws.Robot) -> tuple:
    """The kernel's arguments for CONFIGS configurations (as arm_envelope makes them), and the grid's edge."""
    import mujoco
    import mujoco.batch

    from mjws.formats.mjcf.scene import compile_model
    from mjws.jit.streams import draw_configurations

    model = compile_model(robot, scene=False)
    gids, radius, half, kind = arm.collision_geoms(model)
    qadr = [int(model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n)]) for n in robot.joint_names]
    extent = robot.reach_bound() + float(np.linalg.norm(robot.base[:3, 3])) + float(np.max(np.hypot(radius, half)))
    nvox = 2 * (math.ceil(extent / VOXEL) + 2)
    origin = robot.base[:3, 3] - (nvox // 2) * VOXEL
    batch = mujoco.batch.Batch(model, nsim=CONFIGS)
    qpos, xpos, xmat = batch.bind("qpos"), batch.bind("geom_xpos"), batch.bind("geom_xmat")
    qpos[:, qadr] = draw_configurations(robot, 0, 0, CONFIGS)
    batch.forward(np.arange(CONFIGS), stage=mujoco.mjtStage.mjSTAGE_POS)
    pos = np.ascontiguousarray(np.asarray(xpos).reshape(CONFIGS, -1, 3)[:, gids])
    axis = np.ascontiguousarray(np.asarray(xmat).reshape(CONFIGS, -1, 3, 3)[:, gids][..., 2])
    cap = arm.CAP_VOXELS * VOXEL
    return nvox, (origin, VOXEL, pos, axis, kind, radius, half, math.sqrt(3.0) * VOXEL / 2.0, cap)


def timed(fn, nvox: int, args: tuple) -> tuple[float, np.ndarray, np.ndarray]:
    counts = np.zeros((nvox,) * 3, np.uint32)
    near = np.full((nvox,) * 3, args[-1], np.float32)
    t0 = time.perf_counter()
    fn(counts, near, *args)
    return time.perf_counter() - t0, counts, near


def main() -> None:
    names = sys.argv[1:] or ["ur5e", "panda", "wam7"]
    print(f"# The arm's swept volume, {CONFIGS} configurations at {VOXEL * 100:g} cm; {machine()}\n")
    print("| robot | geoms | whole box (s) | mark_geoms (s) | speed-up | same bits | arm_envelope (s) |")
    print("|---|---:|---:|---:|---:|---|---:|")
    for name in names:
        robot = mjws.load_robot(name)
        nvox, args = chunk(robot)
        for fn in (whole_box, arm.mark_geoms):
            timed(fn, nvox, args)  # compiled (or loaded) first
        best = {whole_box: math.inf, arm.mark_geoms: math.inf}
        out = {}
        for _ in range(3):
            for fn in best:
                sec, counts, near = timed(fn, nvox, args)
                best[fn], out[fn] = min(best[fn], sec), (counts, near)
        (c0, n0), (c1, n1) = out[whole_box], out[arm.mark_geoms]
        same = np.array_equal(c0, c1) and np.array_equal(n0.view(np.uint32), n1.view(np.uint32))
        t0 = time.perf_counter()
        arm.arm_envelope(robot, voxel=VOXEL)
        whole = time.perf_counter() - t0
        old, new = best[whole_box], best[arm.mark_geoms]
        print(f"| {name} | {args[2].shape[1]} | {old:.3f} | {new:.3f} | {old / new:.2f}× | {same} | {whole:.1f} |")


if __name__ == "__main__":
    main()
