"""``mjws envelope``: the workspace's (or the whole arm's) boundary as a closed mesh, with its bound."""

from __future__ import annotations

import argparse
from typing import Any

from mjws.cli import checks
from mjws.cli.commands import progress_bar
from mjws.core.io import json_text
from mjws.errors import ArgumentError
from mjws.formats.load import load_robot
from mjws.workspace.sampling import sample_workspace

__all__ = ["cmd_envelope"]


def _m(value: float | None) -> str:
    return "-" if value is None else f"{value:.4f}"


def cmd_envelope(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    bound = args.bound or ("outer" if args.of == "arm" else "best")
    if args.of == "arm" and bound != "outer":
        raise ArgumentError(f"--bound {bound}: the arm's swept volume (--of arm) is an outer bound only")
    out = checks.check_envelope(args)  # before the run
    extra: dict[str, Any] = {}
    if args.of == "arm":
        from mjws.workspace.arm import arm_envelope

        env = arm_envelope(robot, seed=args.seed, voxel=args.voxel)
    else:
        bar, update = progress_bar(f"{robot.name} workspace")
        try:
            ws = sample_workspace(robot, args.samples, seed=args.seed, voxel=args.voxel, progress=update)
        finally:
            bar.close()
        env = ws.envelope(bound)
        extra = {"volume_continuum_m3": ws.volume_continuum_m3, "volume_continuum_err_m3": ws.volume_continuum_err_m3}
    env.save(out, units=args.units)
    metrics = {**env.metrics(), "units": args.units, "file": str(out), **extra}
    if args.json:
        print(json_text(metrics))
    else:
        closed = "watertight" if env.watertight and env.winding_consistent else "NOT watertight"
        cont = (
            f" (continuum volume {_m(extra['volume_continuum_m3'])} ± {_m(extra['volume_continuum_err_m3'])} m^3)"
            if extra
            else ""
        )
        print(
            f"{out}: {args.of} envelope, {bound} bound ({env.guarantee}); {len(env.faces)} triangles, {env.shells} "
            f"shell(s), {closed}, Euler number {env.euler_number}; encloses {env.volume_m3:.4f} m^3{cont}; "
            f"vertices in {args.units}, mounting frame"
        )
    return 0
