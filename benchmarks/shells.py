"""Dropping an envelope's small shells: ``clean_shells`` against the mesh-per-shell way it replaced (0.3.7).

    .venv/bin/python benchmarks/shells.py [ROBOT ...]      (default: every bundled arm)

Per robot, the meshes a small study makes (the tool point's best, outer and inner envelopes of 20 000 samples, the
whole arm's swept volume at twice that voxel from 20 000 configurations) and the envelopes of 2^18 samples: each mesh's
shells dropped both ways (one run each, wall seconds), the kept meshes compared vertex for vertex.
"""

from __future__ import annotations

import sys
import time

import numpy as np
import trimesh
from common import machine

import mjws
from mjws.workspace import arm, surface
from mjws.workspace.envelope import envelope_meshes

NEW = surface.clean_shells


def split_shells(mesh: trimesh.Trimesh, min_component: float) -> tuple[trimesh.Trimesh, int]:
    """0.3.7's way: a mesh per shell (``mesh.split``), trimesh's volume of each."""
    parts = mesh.split(only_watertight=False)
    with np.errstate(invalid="ignore", divide="ignore"):
        vols = [abs(float(p.volume)) for p in parts]
    keep = [p for p, v in zip(parts, vols, strict=True) if v >= min_component * sum(vols)]
    return (trimesh.util.concatenate(keep) if len(keep) > 1 else keep[0]), len(keep)


ROWS: list[tuple[int, int, float, float, bool]] = []


def both(mesh: trimesh.Trimesh, min_component: float) -> tuple[trimesh.Trimesh, int]:
    t0 = time.perf_counter()
    old = split_shells(mesh, min_component)
    t1 = time.perf_counter()
    new = NEW(mesh, min_component)
    t2 = time.perf_counter()
    same = old[1] == new[1] and np.array_equal(old[0].vertices, new[0].vertices)
    ROWS.append((len(mesh.faces), new[1], t1 - t0, t2 - t1, same and np.array_equal(old[0].faces, new[0].faces)))
    return new


def main() -> None:
    surface.clean_shells = arm.clean_shells = both  # type: ignore[assignment]
    print(f"# Small shells dropped, mesh per shell (0.3.7) against clean_shells; {machine()}\n")
    print("| robot | mesh faces | shells kept | mesh per shell (s) | clean_shells (s) | same mesh |")
    print("|---|---|---|---:|---:|---|")
    for name in sys.argv[1:] or mjws.list_robots():
        robot = mjws.load_robot(name)
        ws = mjws.sample_workspace(robot, 20_000)
        envelope_meshes(ws)
        arm.arm_envelope(robot, voxel=2 * ws.voxel_m, max_configs=20_000)
        envelope_meshes(mjws.sample_workspace(robot, 1 << 18))
        big = [r for r in ROWS if r[0] > 1000]
        faces = " / ".join(str(r[0]) for r in big)
        print(f"| {name} | {faces} | {' / '.join(str(r[1]) for r in big)} | {sum(r[2] for r in big):.2f} | "
              f"{sum(r[3] for r in big):.2f} | {all(r[4] for r in ROWS)} |")  # fmt: skip
        ROWS.clear()


if __name__ == "__main__":
    main()
