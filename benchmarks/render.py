"""The animation's point cloud: scene geoms per point (0.3.8) against meshes of the model per height band (0.3.9).

    .venv/bin/python benchmarks/render.py [ROBOT ...]

Default robot: ur5e. Per robot, one process, interleaved, best of three: the ``iso`` camera at 400 px (the
animation's size) with 3000 workspace points, ms per frame, each way; the mean difference of the two images per
channel (of 255); then ``render_animation`` end to end (48 frames, the encoder included).
Both ways draw the same boxes (half-edge 0.8 × the animation's), the 0.3.8 way in the continuous viridis colour of
each point's height, the 0.3.9 way in its band's.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import matplotlib
import numpy as np
from common import best_of, machine

import mjws
from mjws.pictures import render
from mjws.workspace.sampling import sample_workspace


def frames_ms(robot: mjws.Robot, cloud: np.ndarray, box: float, meshes: bool, n: int = 16) -> tuple[float, np.ndarray]:
    """ms per frame of the ``iso`` camera at 400 px, and the last image."""
    with render.renderer(robot, 400, None, cloud if meshes else None, box) as (r, _model, data):
        opt = render.scene_option()
        z = cloud[:, 2]
        colours = matplotlib.colormaps["viridis"]((z - z.min()) / max(float(np.ptp(z)), 1e-9))
        colours[:, 3] = render.POINT_ALPHA
        images: list[np.ndarray] = []

        def frames() -> None:
            for _ in range(n):
                r.update_scene(data, camera="iso", scene_option=opt)
                render.flags_off(r.scene)
                if not meshes:  # 0.3.8: one scene geom per point
                    render.add_boxes(r.scene, cloud, colours, box)
                images[:] = [r.render().copy()]

        seconds = best_of(frames)
    return seconds / n * 1000, images[0]


def main() -> None:
    print(f"# The animation's point cloud; {machine()}\n")
    print("| robot | scene geoms, ms/frame | meshes, ms/frame | × | mean image difference | animation s |")
    print("|---|---:|---:|---:|---:|---:|")
    for name in sys.argv[1:] or ["ur5e"]:
        robot = mjws.load_robot(name)
        ws = sample_workspace(robot, 200_000, seed=0)
        cloud = ws.points[:3000]
        box = 0.8 * max(0.002, 0.0025 * robot.reach_bound())
        geoms, a = frames_ms(robot, cloud, box, meshes=False)
        meshes, b = frames_ms(robot, cloud, box, meshes=True)
        diff = float(np.abs(a[..., :3].astype(int) - b[..., :3].astype(int)).mean())
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            render.render_animation(robot, ws, Path(tmp) / render.animation_name())
            anim = time.perf_counter() - t0
        print(f"| {name} | {geoms:.1f} | {meshes:.1f} | {geoms / meshes:.2f} | {diff:.3f} | {anim:.2f} |")


if __name__ == "__main__":
    main()
