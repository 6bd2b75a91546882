"""The envelopes of one workspace: each bound made alone, against the three made together (the study's way).

    .venv/bin/python benchmarks/envelope.py [ROBOT ...]      (default: ur5e wam7; 2^18 samples, 2 cm voxels)

`Workspace.envelope(bound)` once per bound makes the best surface (smoothing, marching cubes, shells) for the best
and the outer bound each; `envelope_meshes(ws)` makes it once for both (the inner bound needs none). Both give the
same meshes (tests/workspace/test_bounds.py). Best of 2, interleaved, in one process; wall seconds.
"""

from __future__ import annotations

import contextlib
import sys

from common import best_of, machine

import mjws
from mjws.workspace.envelope import BOUNDS, envelope_meshes


def alone(ws: mjws.Workspace) -> None:
    for bound in BOUNDS:
        with contextlib.suppress(mjws.errors.ArgumentError):  # a bound it cannot have (inner, when thin)
            ws.envelope(bound)


def main() -> None:
    names = sys.argv[1:] or ["ur5e", "wam7"]
    print(f"# Envelopes, 2^18 samples at 2 cm; {machine()}\n")
    print("| robot | bounds | each alone (s) | together (s) | alone / together |\n|---|---|---:|---:|---:|")
    for name in names:
        ws = mjws.sample_workspace(mjws.load_robot(name), 1 << 18)
        made = ", ".join(envelope_meshes(ws))
        t_alone, t_together = best_of(lambda w=ws: alone(w), 2), best_of(lambda w=ws: envelope_meshes(w), 2)
        print(f"| {name} | {made} | {t_alone:.2f} | {t_together:.2f} | {t_alone / t_together:.2f} |")


if __name__ == "__main__":
    main()
