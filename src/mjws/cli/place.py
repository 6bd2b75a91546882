"""``mjws place`` and ``mjws reach --scene --base``: base placement and checking a chosen base in a cell."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

from mjws.cli import checks
from mjws.core.io import json_text
from mjws.dexterity.map import DexterityMap
from mjws.errors import ArgumentError
from mjws.formats.load import load_robot
from mjws.placement.cell import load_cell
from mjws.placement.matching import check_map
from mjws.placement.search import place_base
from mjws.placement.tasks import load_tasks
from mjws.placement.verify import verify_bases

__all__ = ["cmd_place", "reach_at_base"]


def cmd_place(args: argparse.Namespace) -> int:
    checks.check_place(args)  # before any work: inputs regular files, outputs no input, the right suffix
    robot = load_robot(args.robot)
    tasks = load_tasks(args.tasks)
    cell = load_cell(args.scene)
    dmap = DexterityMap.load(args.map) if args.map else None
    if dmap is not None:
        check_map(dmap, robot, args.map)
    p = place_base(robot, tasks, cell, dmap=dmap, region=args.region, z=args.z, yaw_steps=args.yaw_steps,
                   margin_m=args.margin_m, top=args.top, seed=args.seed)  # fmt: skip
    if args.output:
        Path(args.output).parent.mkdir(parents=True, exist_ok=True)  # the --plots folder, where -o goes into it
        p.save(args.output)
    if args.plots:
        from mjws.pictures.placement import write_placement_pictures
        from mjws.viewer.placement_page import write_placement_html

        pictures = write_placement_pictures(p, args.plots)
        for path in [*pictures, write_placement_html(p, args.plots, pictures)]:
            if not args.json:
                print(path)
    if args.json:
        print(json_text(p.to_json()))
    else:
        _print(p.to_json())
    return 0 if p.all_reached else 1


def _print(j: dict[str, Any]) -> None:
    b = j["best"]
    print(f"{j['robot']} in {j['scene']}: {j['candidates_scored']} candidate bases scored by the map, "
          f"{len(j['candidates'])} verified in {j['seconds']:.1f} s")  # fmt: skip
    print(f"best base: x {b['x']:.4f} m, y {b['y']:.4f} m, z {b['z']:.4f} m, yaw {math.degrees(b['yaw_rad']):.1f} deg")
    print(f"  verified coverage {100 * b['coverage']:.1f} % ({b['reached']} of {b['tasks']} tasks; IK, joint "
          f"limits, no contact); at ±{b['margin_m']:.3f} m: {100 * b['coverage_at_margin']:.1f} %")  # fmt: skip
    print(f"  ranked by {b['rank_by']}")
    print(f"{'#':>4} {'name':16} {'reached':8} {'pos err (mm)':>12} {'rot err (deg)':>13} {'manip.':>8}  contact")
    for t in j["per_task"]:
        contact = " – ".join(t["contact"]) if t["contact"] else ""
        print(f"{t['task']:>4} {t['name'][:16]:16} {'yes' if t['reached'] else 'NO':8} {1000 * t['pos_err_m']:>12.3f} "
              f"{math.degrees(t['rot_err_rad']):>13.3f} {t['manipulability']:>8.4f}  {contact}")  # fmt: skip


def reach_at_base(args: argparse.Namespace, robot: Any, T: np.ndarray) -> tuple[list[dict[str, Any]], np.ndarray]:
    """``mjws reach --scene --base``: each pose (world frame) solved at the given base and checked in the cell."""
    cell = load_cell(args.scene)
    base = np.asarray(args.base if args.base is not None else (0.0, 0.0, 0.0, 0.0), dtype=float)
    if not np.all(np.isfinite(base)):
        raise ArgumentError("--base must be four finite numbers: X Y Z [m] YAW [rad]")
    ver = verify_bases(robot, cell.model(robot), T, base[None], pos_tol=args.pos_tol / 1000.0,
                       rot_tol=math.radians(args.rot_tol))  # fmt: skip
    out = []
    for t in range(len(T)):
        rec = ver.record(0, t)
        out.append({"reachable": rec.pop("reached"), **rec})  # mjws reach's key, then the placement's
    return out, ver.reached[0]
