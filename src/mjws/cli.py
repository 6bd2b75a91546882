"""The ``mjws`` command line.

Exit status: 0 success, 1 a check failed, 2 bad input or usage. Errors are one line
on stderr (``mjws: error: ...``), never a traceback.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

# MuJoCo picks its GL backend at import time: mjws._gl (imported first by the package)
# defaults MUJOCO_GL to egl and disarms an unusable value; matplotlib gets Agg.
from mjws.errors import MjwsError
from mjws.robot import Robot
from mjws.spec import from_si, list_robots, load_robot

__all__ = ["main"]


class UsageError(Exception):
    """Bad command-line usage (exit 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, no usage dump
        raise UsageError(f"{message} (see 'mjws {self.prog.split()[-1]} --help')" if " " in self.prog else message)


def _positive_int(text: str) -> int:
    try:
        value = int(float(text)) if "e" in text.lower() else int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return value


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


def _cmd_list(args: argparse.Namespace) -> int:
    for name in list_robots():
        robot = load_robot(name)
        locked = f", {len(robot.locked)} locked" if robot.locked else ""
        print(f"{name:14s} {robot.dof}-DOF {robot.convention} DH{locked}  {robot.source.split(';')[0][:70]}")
    return 0


def _fmt_angle(x: float, unit: str) -> str:
    """An angle in ``unit``; radians that are multiples of pi/12 are written as such."""
    if unit == "rad" and x != 0.0:
        k = x / math.pi * 12.0
        if abs(k - round(k)) < 1e-12:
            num, den = round(k), 12
            g = math.gcd(num, den)
            num, den = num // g, den // g
            head = {1: "", -1: "-"}.get(num, f"{num}*")
            return f"{head}pi" + (f"/{den}" if den != 1 else "")
    return f"{from_si(x, unit):.6g}"


def format_table(robot: Robot) -> str:
    """The DH table, limits, units and source of ``robot`` as plain text, in the spec's units."""
    lu, au = robot.length_unit, robot.angle_unit

    def length(x: float) -> str:
        return f"{from_si(x, lu):.6g}"

    def qval(x: float, jt: str) -> str:
        return _fmt_angle(x, au) if jt == "revolute" else length(x)

    lines = [
        f"{robot.name}: {robot.dof}-DOF, {robot.convention} DH"
        + (" (modified: row i holds a_(i-1), alpha_(i-1))" if robot.convention == "modified" else ""),
        f"source: {robot.source or '-'}",
        f"units: lengths {lu}, angles {au} (as written in the spec; SI inside)",
        "",
        f"{'i':>2} {'type':9} {'a':>9} {'alpha':>9} {'d':>9} {'theta':>9} {'offset':>9} {'limits':>22}  note",
    ]
    for i, j in enumerate(robot.joints):
        qu = au if j.type == "revolute" else lu
        d = length(j.d) if j.type == "revolute" else "q"
        th = "q" if j.type == "revolute" else _fmt_angle(j.theta, au)
        lim = f"[{qval(j.limits[0], j.type)}, {qval(j.limits[1], j.type)}] {qu}"
        note = f"locked at {qval(robot.locked[i], j.type)} {qu}" if i in robot.locked else ""
        lines.append(
            f"{i + 1:>2} {j.type:9} {length(j.a):>9} {_fmt_angle(j.alpha, au):>9} {d:>9} {th:>9} "
            f"{qval(j.offset, j.type):>9} {lim:>22}  {note}".rstrip()
        )
    for key in ("base", "tool"):
        T = getattr(robot, key)
        if not np.allclose(T, np.eye(4), atol=0.0, rtol=0.0):
            xyz = ", ".join(f"{v:.6g}" for v in T[:3, 3])
            rot = "identity" if np.allclose(T[:3, :3], np.eye(3), atol=1e-15) else str(T[:3, :3].round(6).tolist())
            lines.append(f"{key}: xyz = [{xyz}] m, rotation {rot}")
    lines.append(f"reach bound (sum of link lengths): {robot.reach_bound():.4f} m")
    return "\n".join(lines)


def _cmd_show(args: argparse.Namespace) -> int:
    print(format_table(load_robot(args.robot)))
    return 0


def _cmd_build(args: argparse.Namespace) -> int:
    from mjws.mjcf import write_model_folder
    from mjws.spec import models_dir

    robot = load_robot(args.robot)
    out = args.output or (models_dir() / robot.name if robot.path is None or _is_bundled(robot) else robot.name)
    for path in write_model_folder(robot, out):
        print(path)
    return 0


def _is_bundled(robot: Robot) -> bool:
    from mjws.spec import models_dir

    return robot.path is not None and Path(robot.path).resolve().parent.parent == models_dir().resolve()


def _cmd_check(args: argparse.Namespace) -> int:
    import json

    from mjws.crosscheck import crosscheck

    report = crosscheck(load_robot(args.robot), samples=args.samples, seed=args.seed, stepped_targets=args.targets)
    if args.json:
        print(json.dumps(report.to_dict(), indent=2))
    else:
        print(report.line())
    return 0 if report.passed else 1


def _progress_bar(desc: str) -> tuple[Any, Callable[[int, int | None], None]]:
    """A tqdm bar on stderr that appears only for runs longer than a second."""
    from tqdm import tqdm

    bar = tqdm(
        total=None,
        desc=desc,
        unit=" samples",
        unit_scale=True,
        delay=1.0,
        file=sys.stderr,
        leave=False,
        disable=not sys.stderr.isatty(),
    )

    def update(drawn: int, target: int | None) -> None:
        if target is not None and bar.total != target:
            bar.total = target
        bar.update(drawn - bar.n)

    return bar, update


def _cmd_workspace(args: argparse.Namespace) -> int:
    import json

    from mjws.workspace import sample_workspace

    robot = load_robot(args.robot)
    bar, update = _progress_bar(f"{robot.name} workspace")
    try:
        ws = sample_workspace(
            robot,
            args.samples,
            seed=args.seed,
            voxel=args.voxel,
            frame=args.frame,
            tol=args.tol,
            method=args.method,
            collisions=args.collisions,
            progress=update,
        )
    finally:
        bar.close()
    if args.output:
        ws.save(args.output)
    if args.json:
        print(json.dumps(ws.metrics(), indent=2))
    else:
        frame = "tool" if args.frame is None else f"DH frame {args.frame}"
        state = "converged" if ws.converged else ("fixed budget" if args.samples else "NOT converged")
        remaining = "" if ws.est_remaining_rel is None else f", est. remaining {100 * ws.est_remaining_rel:.2g} %"
        if ws.baseline_uniform_volume_m3 is not None:
            remaining += f"; uniform sampling finds {ws.baseline_uniform_volume_m3:.4f} m^3 with as many samples"
        print(
            f"{robot.name} ({frame}): {ws.samples:.3g} samples ({state}{remaining}) in {ws.seconds:.2f} s; "
            f"max reach {ws.max_reach_m:.4f} m from DH frame 0; "
            f"volume {ws.volume_m3:.4f} m^3 on a {ws.voxel_m:g} m grid"
        )
        if ws.collisions:
            c = ws.collisions
            print(
                f"  collision-aware ({c['samples']:.3g} samples): {100 * c['rejected_fraction']:.1f} % in contact; "
                f"free volume {c['free_volume_m3']:.4f} m^3 of {c['volume_m3']:.4f} m^3"
            )
    return 0


def _cmd_study(args: argparse.Namespace) -> int:
    from mjws.study import run_study

    t0 = time.perf_counter()
    result = run_study(args.robots or None, samples=args.samples, seed=args.seed, out_dir=args.out)
    for r in result.robots:
        w, c = r.workspace, r.check
        print(
            f"{r.robot.name}: reach {w.max_reach_m:.4f} m, volume {w.volume_m3:.3f} m^3 ({w.samples:.3g} samples); "
            f"cross-check {'PASS' if c.passed else 'FAIL'} ({c.max_pos_err_m:.1e} m)"
        )
    print(f"wrote {result.report} and {len(result.robots)} robot folders in {time.perf_counter() - t0:.1f} s")
    return 0 if result.passed else 1


def build_parser() -> argparse.ArgumentParser:
    """The ``mjws`` argument parser."""
    parser = _Parser(prog="mjws", description="DH tables to validated MuJoCo models and workspaces.")
    parser.add_argument("--version", action="version", version=f"mjws {__import__('mjws').__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    p = sub.add_parser("list", help="list the bundled robots")
    p.set_defaults(func=_cmd_list)
    p = sub.add_parser("show", help="print a robot's DH table, limits, units and source")
    p.add_argument("robot", metavar="ROBOT|SPEC")
    p.set_defaults(func=_cmd_show)
    p = sub.add_parser("build", help="write the MJCF model folder (robot XML, scene, README)")
    p.add_argument("robot", metavar="ROBOT|SPEC")
    p.add_argument(
        "-o", "--output", metavar="DIR", help="folder (default: models/<name> for a bundled robot, ./<name>)"
    )
    p.set_defaults(func=_cmd_build)
    p = sub.add_parser("check", help="cross-check the MuJoCo model against the analytic FK (exit 1 on failure)")
    p.add_argument("robot", metavar="ROBOT|SPEC")
    p.add_argument("--samples", type=_positive_int, default=10_000, help="static configurations (default 10000)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--targets", type=int, default=8, help="targets of the stepped check (0: skip)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(func=_cmd_check)
    p = sub.add_parser("workspace", help="sample the reachable workspace: reach, volume, bounds")
    p.add_argument("robot", metavar="ROBOT|SPEC")
    p.add_argument("--samples", type=_positive_int, default=None, help="draw exactly N (default: until converged)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--voxel", type=_positive_float, default=0.02, metavar="M", help="voxel edge in metres (0.02)")
    p.add_argument("--frame", type=int, default=None, metavar="K", help="DH frame K instead of the tool (5: the paper)")
    p.add_argument("--tol", type=_positive_float, default=0.01, help="relative convergence tolerance (0.01)")
    p.add_argument(
        "--method", choices=("refine", "uniform", "kronecker"), default="refine", help="sampling method (refine)"
    )
    p.add_argument("--collisions", action="store_true", help="also the collision-free volume (MuJoCo contacts)")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")
    p.add_argument("-o", "--output", metavar="FILE.npz", help="save grid, subsample and metrics")
    p.set_defaults(func=_cmd_workspace)
    p = sub.add_parser("study", help="the whole study: models, cross-checks, workspaces, figures, report")
    p.add_argument("robots", nargs="*", metavar="ROBOT|SPEC", help="default: every bundled robot")
    p.add_argument("--samples", type=_positive_int, default=None, help="workspace samples (default: until converged)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="renders", metavar="DIR", help="output folder (renders/)")
    p.set_defaults(func=_cmd_study)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the CLI; returns the exit status (0 ok, 1 check failed, 2 bad input)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help(sys.stderr)
            return 2
        return int(args.func(args))
    except BrokenPipeError:  # `mjws show wam7 | head`
        sys.stderr.close()
        return 0
    except UsageError as exc:
        print(f"mjws: error: {exc}", file=sys.stderr)
        return 2
    except (MjwsError, ValueError, OSError) as exc:
        print(f"mjws: error: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mjws: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
