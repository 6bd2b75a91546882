"""``mjws reach``: inverse kinematics per pose of a file, in batches written as they are solved.

Memory is bounded by a batch of :data:`REACH_CHUNK` poses (the IK, the map queries and their output lines),
not by the file; a progress bar shows on a terminal, and the summary (or the JSON's ``seconds`` and
``poses_per_s``) gives the rate. The answers do not depend on the batches (:func:`mjws.solve_ik`'s
``index_offset``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any

from mjws.cli import checks
from mjws.cli.commands import progress_bar
from mjws.cli.place import reach_at_base
from mjws.dexterity.ik import IKResult, solve_ik
from mjws.errors import ArgumentError
from mjws.formats.load import load_robot
from mjws.formats.poses import load_poses, poses_to_transforms

__all__ = ["REACH_CHUNK", "cmd_reach"]

REACH_CHUNK = 65536  # poses per batch of `mjws reach`: IK, map queries and output lines, in bounded memory


def cmd_reach(args: argparse.Namespace) -> int:
    """IK per pose, in batches of :data:`REACH_CHUNK` written as they are solved (memory bounded by the batch,
    not the file), with a progress bar and the rate."""
    from mjws.dexterity.map import DexterityMap

    checks.check_reach(args)  # regular files only: a FIFO would block np.load or open() forever
    robot = load_robot(args.robot)
    rows = load_poses(args.poses)
    dmap = DexterityMap.load(args.map) if args.map else None
    if dmap is not None and dmap.frame is not None:
        raise ArgumentError(f"{args.map}: a map of DH frame {dmap.frame}, not of the tool (mjws dexterity --frame)")
    if dmap is not None:
        dmap.check_robot(robot, args.map)  # its kinematics, not its name
    at_base = args.scene is not None or args.base is not None
    if at_base and dmap is not None:
        raise ArgumentError("--map answers for the mount at the origin: not with --scene or --base")
    n, out, reached = len(rows), sys.stdout, 0
    if args.json:
        out.write(f'{{\n  "robot": {json.dumps(robot.name)},\n  "poses": [')
    else:
        extra = "  map index  in map" if dmap is not None else "  contact" if at_base else ""
        print(f"{'#':>4} {'x':>8} {'y':>8} {'z':>8}  {'reachable':9} {'pos err (mm)':>12} {'rot err (deg)':>13}{extra}")
    bar, update = progress_bar(f"{robot.name} reach", unit=" poses")
    t0 = time.perf_counter()
    try:
        for c0 in range(0, n, REACH_CHUNK):
            part = rows[c0 : c0 + REACH_CHUNK]
            T = poses_to_transforms(part)

            def done_so_far(done: int, _: int, c0: int = c0) -> None:
                update(c0 + done, n)

            if at_base:  # collision-free IK at the given base in the cell: poses in the cell's frame
                items, ok = reach_at_base(args, robot, T)
                reached += int(ok.sum())
                out.write(_base_lines(c0, part, items, args.json))
                update(c0 + len(part), n)
                continue
            res = solve_ik(robot, T, pos_tol=args.pos_tol / 1000.0, rot_tol=math.radians(args.rot_tol),
                           index_offset=c0, progress=done_so_far)  # fmt: skip
            maps = (dmap.index_at(T), dmap.reached(T)) if dmap is not None else None
            reached += int(res.success.sum())
            out.write(_reach_lines(c0, part, res, maps, args.json))
    finally:
        bar.close()
    seconds = time.perf_counter() - t0
    rate = n / seconds if seconds > 0 else math.inf
    if args.json:
        per_s = json.dumps(rate if math.isfinite(rate) else None)
        out.write(f'\n  ],\n  "seconds": {seconds!r},\n  "poses_per_s": {per_s}\n}}\n')
    else:
        how = " and contact-free in the cell" if at_base else ""
        print(f"{reached} of {n} poses reachable (IK within {args.pos_tol:g} mm / {args.rot_tol:g} deg{how}); "
              f"{seconds:.1f} s, {rate:.3g} poses/s")  # fmt: skip
    return 0 if reached == n else 1


def _reach_lines(c0: int, rows: Any, res: IKResult, maps: tuple[Any, Any] | None, as_json: bool) -> str:
    """The output of one batch of ``mjws reach``: JSON objects (comma-separated) or table rows."""
    lines = []
    for k in range(len(rows)):
        ok, pe, re = bool(res.success[k]), float(res.pos_err_m[k]), float(res.rot_err_rad[k])
        if as_json:
            item: dict[str, Any] = {"pose": [float(v) for v in rows[k]], "reachable": ok,
                                    "q": [float(v) for v in res.q[k]], "pos_err_m": pe, "rot_err_rad": re}  # fmt: skip
            if maps is not None:
                item["index"], item["in_map"] = float(maps[0][k]), bool(maps[1][k])
            lines.append(("" if c0 + k == 0 else ",") + "\n    " + json.dumps(item, allow_nan=False))
            continue
        x, y, z = (float(v) for v in rows[k][:3])
        tail = f"  {float(maps[0][k]):>9.3f}  {'yes' if maps[1][k] else 'no':>6}" if maps is not None else ""
        lines.append(f"{c0 + k + 1:>4} {x:>8.4f} {y:>8.4f} {z:>8.4f}  {'yes' if ok else 'NO':9} "
                     f"{1000 * pe:>12.3f} {math.degrees(re):>13.3f}{tail}\n")  # fmt: skip
    return "".join(lines)


def _base_lines(c0: int, rows: Any, items: list[dict[str, Any]], as_json: bool) -> str:
    """``mjws reach --scene --base``'s output of one batch: JSON objects or table rows naming the contact."""
    lines = []
    for k, item in enumerate(items):
        if as_json:
            item = {"pose": [float(v) for v in rows[k]], **item}
            lines.append(("" if c0 + k == 0 else ",") + "\n    " + json.dumps(item, allow_nan=False))
            continue
        x, y, z = (float(v) for v in rows[k][:3])
        tail = "  " + " – ".join(item["contact"]) if item["contact"] else ""
        ok, pe, re = item["reachable"], 1000 * item["pos_err_m"], math.degrees(item["rot_err_rad"])
        lines.append(f"{c0 + k + 1:>4} {x:>8.4f} {y:>8.4f} {z:>8.4f}  {'yes' if ok else 'NO':9} {pe:>12.3f} {re:>13.3f}"
                     f"{tail}\n")  # fmt: skip
    return "".join(lines)
