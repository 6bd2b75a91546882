"""The bounds' distance transform: mjws.workspace.edt against SciPy's ``distance_transform_edt``, same process.

    .venv/bin/python benchmarks/edt.py [ROBOT ...]

Default: ur5e and wam7. Per robot, the node grid of its outer bound at 2 cm (the workspace at the defaults, seed 0;
``mjws.workspace.bounds.cover_nodes``), best of three each, interleaved; the two results compared bit for bit.
"""

from __future__ import annotations

import sys

import numpy as np
from common import best_of, machine
from scipy import ndimage

import mjws
from mjws.workspace.bounds import cover_nodes, outer_pad
from mjws.workspace.edt import distance_transform
from mjws.workspace.sampling import sample_workspace


def main() -> None:
    print(f"# The bounds' distance transform; {machine()}\n")
    print("| robot | nodes | SciPy s | mjws s | × | equal |")
    print("|---|---:|---:|---:|---:|---|")
    for name in sys.argv[1:] or ["ur5e", "wam7"]:
        ws = sample_workspace(mjws.load_robot(name), seed=0)
        inside, _, _ = cover_nodes(ws.grid > 0, outer_pad(0.02, ws.voxel_m))
        a = ~inside
        distance_transform(a)  # compile or load
        same = np.array_equal(distance_transform(a), ndimage.distance_transform_edt(a))
        scipy_s = best_of(lambda a=a: ndimage.distance_transform_edt(a))
        mjws_s = best_of(lambda a=a: distance_transform(a))
        print(f"| {name} | {a.size:,} | {scipy_s:.3f} | {mjws_s:.3f} | {scipy_s / mjws_s:.2f} | {same} |")


if __name__ == "__main__":
    main()
