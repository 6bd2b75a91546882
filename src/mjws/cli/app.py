"""The ``mjws`` command line: argument parsing and printing only; the work is the library's.

Exit status: 0 success, 1 a check failed, 2 bad input or usage, 3 an internal error (a bug
in mjws), 130 interrupted. Errors are one line on stderr (``mjws: error: ...``), never a
traceback; an internal error says that it is a bug, and ``--debug`` (or ``MJWS_DEBUG=1``)
prints its traceback as well.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import threading
import traceback
import warnings
from collections.abc import Sequence
from typing import Any

from mjws._version import __version__

# MuJoCo picks its GL backend at import time: mjws._gl (imported first by the package)
# defaults MUJOCO_GL to egl and disarms an unusable value; matplotlib gets Agg.
from mjws.cli import commands, compare, envelope, place, reach, view
from mjws.cli.arguments import Parser, UsageError, count, finite_float, frame, length, positive_float, seed
from mjws.core.limits import MAX_CHECK_SAMPLES, MAX_SAMPLES, MAX_TARGETS
from mjws.errors import MjwsError, MjwsWarning

__all__ = ["EXIT_BUG", "build_parser", "main"]

EXIT_BUG = 3
_positive_int = count(1, MAX_SAMPLES)


def build_parser() -> argparse.ArgumentParser:
    """The ``mjws`` argument parser."""
    parser = Parser(prog="mjws", description="DH tables to validated MuJoCo models and workspaces.")
    parser.add_argument("--version", action="version", version=f"mjws {__version__}")
    parser.add_argument("--debug", action="store_true", help="print the traceback of an internal error")
    common = Parser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)

    def add(name: str, help_text: str) -> argparse.ArgumentParser:
        return sub.add_parser(name, help=help_text, parents=[common])

    p = add("list", "list the bundled robots")
    p.set_defaults(func=commands.cmd_list)
    p = add("show", "print a robot's DH table, limits, units and source")
    p.add_argument("robot", metavar="ROBOT|SPEC")
    p.set_defaults(func=commands.cmd_show)
    p = add("build", "write the model folder (robot MJCF and URDF, scene, README)")
    p.add_argument("robot", metavar="ROBOT|SPEC")
    p.add_argument(
        "-o", "--output", metavar="DIR", help="folder (default: models/<name> for a bundled robot, ./<name>)"
    )
    p.set_defaults(func=commands.cmd_build)
    p = add("dh", "the exact DH table of a URDF or MJCF file's serial chain; -o writes it as a spec")
    p.add_argument("file", metavar="FILE", help=".urdf or MJCF .xml (or a spec or bundled name: its own model)")
    p.add_argument("--tip", metavar="NAME", help="body or site ending the chain (default: the single leaf)")
    p.add_argument("--convention", choices=("standard", "modified"), default="standard", help="DH convention")
    p.add_argument("-o", "--output", metavar="SPEC.toml", help="write the table as a spec file")
    p.set_defaults(func=commands.cmd_dh)
    p = add("check", "cross-check the MuJoCo model against the analytic FK (exit 1 on failure)")
    p.add_argument("robot", metavar="ROBOT|SPEC")
    p.add_argument(
        "--samples", type=count(1, MAX_CHECK_SAMPLES), default=10_000, help="static configurations (default 10000)"
    )
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--targets", type=count(0, MAX_TARGETS), default=8, help="targets of the stepped check (0: skip)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(func=commands.cmd_check)
    p = add("workspace", "sample the reachable workspace: reach, volume, bounds")
    p.add_argument("robot", metavar="ROBOT|SPEC")
    p.add_argument("--samples", type=_positive_int, default=None, help="draw exactly N (default: until converged)")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--voxel", type=positive_float, default=0.02, metavar="M", help="voxel edge in metres (0.02)")
    p.add_argument(
        "--frame", type=frame, default=None, metavar="K", help="DH frame K instead of the tool (5: the paper)"
    )
    p.add_argument("--tol", type=positive_float, default=0.01, help="relative convergence tolerance (0.01)")
    p.add_argument(
        "--method", choices=("refine", "uniform", "kronecker"), default="refine", help="sampling method (refine)"
    )
    p.add_argument("--collisions", action="store_true", help="also the collision-free volume (MuJoCo contacts)")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask cluster: a scheduler address or local:N")
    p.add_argument("-o", "--output", metavar="FILE.npz", help="save grid, subsample and metrics")
    p.set_defaults(func=commands.cmd_workspace)
    p = add("envelope", "the workspace's boundary as a closed mesh for CAD (.stl, .ply, .obj, .glb)")
    p.add_argument("robot", metavar="ROBOT|SPEC")
    p.add_argument("-o", "--output", required=True, metavar="FILE", help="mesh file: .stl, .ply, .obj or .glb")
    p.add_argument("--units", choices=("m", "mm"), default="m", help="units of the file's vertices (m)")
    p.add_argument("--samples", type=_positive_int, default=None, help="draw exactly N (default: until converged)")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--voxel", type=positive_float, default=0.02, metavar="M", help="voxel edge in metres (0.02)")
    p.add_argument("--bound", choices=("best", "outer", "inner"), default=None,
                   help="best estimate, outer bound (every sampled point and a margin) or inner bound "
                        "(default: best; outer for --of arm)")  # fmt: skip
    p.add_argument("--of", choices=("tool", "arm"), default="tool",
                   help="the tool point's workspace, or the whole arm's swept collision geoms (tool)")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print the mesh's metrics as JSON")
    p.set_defaults(func=envelope.cmd_envelope)
    p = add("study", "the whole study: models, cross-checks, workspaces, figures, report")
    p.add_argument("robots", nargs="*", metavar="ROBOT|SPEC", help="default: every bundled robot")
    p.add_argument("--samples", type=_positive_int, default=None, help="workspace samples (default: until converged)")
    p.add_argument("--dexterity-samples", type=_positive_int, default=None, metavar="N",
                   help="the dexterity maps' samples (default: until converged)")  # fmt: skip
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--out", default="renders", metavar="DIR", help="output folder (renders/)")
    p.add_argument("--tasks", metavar="TASKS", help="also place each arm for these task poses (as mjws place)")
    p.add_argument("--scene", metavar="CELL.xml", help="the tasks' cell (MJCF; default: the floor z = 0)")
    p.add_argument("--z", type=finite_float, default=0.0, metavar="Z", help="height of the mount in the cell [m] (0)")
    p.add_argument(
        "--force", action="store_true", help="replace robot folders and a report.md holding files mjws did not write"
    )
    p.set_defaults(func=commands.cmd_study)
    p = add("compare", "several arms side by side: the same numbers, one scale, the same tasks")
    p.add_argument("robots", nargs="+", metavar="ROBOT|SPEC", help="bundled names, spec, URDF or MJCF files")
    p.add_argument("--samples", type=_positive_int, default=None, help="samples per arm (default: until converged)")
    p.add_argument("--dexterity-samples", type=_positive_int, default=None, metavar="N", help="the maps' (--samples)")
    p.add_argument("--voxel", type=positive_float, default=0.02, metavar="M", help="workspace voxel edge [m] (0.02)")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--tasks", metavar="TASKS", help="also place each arm for these task poses (as mjws place)")
    p.add_argument("--scene", metavar="CELL.xml", help="the tasks' cell (MJCF; default: the floor z = 0)")
    p.add_argument("--z", type=finite_float, default=0.0, metavar="Z", help="height of the mount in the cell [m] (0)")
    p.add_argument("--align", choices=("mount", "shoulder"), default="mount", help="common origin of the pictures")
    p.add_argument("--out", default="renders/compare", metavar="DIR", help="output folder (renders/compare)")
    p.add_argument("--no-cache", action="store_true", help="compute every result again, store none")
    p.add_argument("--json", action="store_true", help="print compare.json's object")
    p.set_defaults(func=compare.cmd_compare)
    p = add("dexterity", "the reachability map: orientations reached per cell, dexterous volume")
    p.add_argument("robot", metavar="ROBOT|SPEC")
    p.add_argument("--voxel", type=positive_float, default=0.05, metavar="M", help="cell edge in metres (0.05)")
    p.add_argument("--directions", type=_positive_int, default=200, metavar="K", help="approach-direction cells (200)")
    p.add_argument("--rolls", type=_positive_int, default=12, metavar="R", help="roll bins (12)")
    p.add_argument("--frame", type=frame, default=None, metavar="K", help="map DH frame K instead of the tool")
    p.add_argument("--samples", type=_positive_int, default=None, help="draw exactly N (default: until converged)")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")
    p.add_argument("-o", "--output", metavar="MAP.npz", help="save the map")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask cluster: a scheduler address or local:N")
    p.add_argument("--plots", metavar="DIR", help="write the cross-sections and a MuJoCo render of the map")
    p.set_defaults(func=commands.cmd_dexterity)
    p = add("reach", "can the tool reach these poses? (inverse kinematics; exit 1 if some cannot)")
    p.add_argument("robot", metavar="ROBOT|SPEC")
    p.add_argument("poses", metavar="POSES", help=".csv (header x,y,z,qw,qx,qy,qz; m, mounting frame) or .npy (N, 7)")
    p.add_argument("--pos-tol", type=positive_float, default=1.0, metavar="MM", help="position tolerance (1 mm)")
    p.add_argument("--rot-tol", type=positive_float, default=1.0, metavar="DEG", help="rotation tolerance (1 deg)")
    p.add_argument(
        "--map", metavar="MAP.npz", help="a dexterity map of this robot (mjws dexterity -o): its index per pose"
    )
    p.add_argument("--scene", metavar="CELL.xml", help="check at --base in this MJCF cell (poses in its world frame)")
    p.add_argument("--base", type=finite_float, nargs=4, metavar=("X", "Y", "Z", "YAW"),
                   help="the mount's pose in the cell: metres, yaw in radians (default 0 0 0 0)")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(func=reach.cmd_reach)
    p = add("place", "where to mount the arm: base placement for task poses in a cell (exit 1 if some unreached)")
    p.add_argument("robot", metavar="ROBOT|SPEC")
    p.add_argument("tasks", metavar="TASKS", help=".csv (x,y,z,qw,qx,qy,qz[,name][,weight]; world frame) or .npy")
    p.add_argument("--scene", metavar="CELL.xml", help="MJCF of the cell's static geoms (default: the floor z = 0)")
    p.add_argument("--map", metavar="MAP.npz", help="this robot's dexterity map (default: built at its defaults)")
    p.add_argument("--region", type=finite_float, nargs=4, metavar=("XMIN", "XMAX", "YMIN", "YMAX"),
                   help="where the mount may go [m] (default: the tasks' box grown by the arm's reach)")  # fmt: skip
    p.add_argument("--z", type=finite_float, default=0.0, metavar="Z", help="height of the mounting frame [m] (0)")
    p.add_argument("--yaw-steps", type=count(1, 3600), default=72, metavar="N", help="yaws tried (72)")
    p.add_argument("--margin-m", type=length, default=0.0, metavar="M", help="placement error to tolerate [m] (0)")
    p.add_argument("--top", type=count(1, 1000), default=10, metavar="K", help="candidates verified by IK (10)")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("-o", "--output", metavar="RESULT.json", help="write the result as JSON")
    p.add_argument("--plots", metavar="DIR", help="placement_map.png, placement_render.png, placement.mp4")
    p.set_defaults(func=place.cmd_place)
    p = add("view", "the live 3-D viewer in the browser (viser): joints, envelope, map, cell, tasks, placement")
    p.add_argument("robot", metavar="ROBOT|SPEC|URDF|MJCF")
    p.add_argument("--map", metavar="MAP.npz", help="this robot's dexterity map (mjws dexterity -o)")
    p.add_argument("--envelope", action="store_true", help="sample the workspace and show its envelope")
    p.add_argument("--samples", type=_positive_int, default=None, help="for --envelope (default: until converged)")
    p.add_argument("--tasks", metavar="TASKS", help="task poses (.csv or .npy, world frame)")
    p.add_argument("--scene", metavar="CELL.xml", help="the cell's MJCF (static geoms)")
    p.add_argument("--placement", metavar="RESULT.json", help="a placement (mjws place -o): its base, IK per task")
    p.add_argument("--port", type=count(0, 65535), default=8080, help="port (8080; the next free one if taken)")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (127.0.0.1: this machine only)")
    p.set_defaults(func=view.cmd_view)
    return parser


def _one_line(text: str) -> str:
    """``text`` on one line: a newline (say, in a path) is shown as ``\\n``, not a cut."""
    return text.strip().replace("\r", "\\r").replace("\n", "\\n")


def _first_line(exc: BaseException) -> str:
    """The message of an error mjws raised on purpose, whole on one line; of any other, its first line."""
    text = str(exc).strip()
    if isinstance(exc, (MjwsError, OSError)):
        return _one_line(text) or type(exc).__name__
    return text.splitlines()[0] if text else type(exc).__name__


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the CLI; returns the exit status (0 ok, 1 check failed, 2 bad input, 3 a bug, 130 interrupted).

    Errors mjws raises on purpose (:class:`~mjws.errors.MjwsError`) and the file system's
    (:class:`OSError`: a missing folder, no permission, a full disk) are the input's or the
    machine's: one line, exit 2. Anything else is a bug in mjws: one line saying so, exit 3,
    and the traceback with ``--debug`` or ``MJWS_DEBUG=1``.
    """
    with warnings.catch_warnings():

        def show(message: Warning | str, category: type[Warning], *args: Any, **kwargs: Any) -> None:
            """Every warning on one line (numpy's too: its source line would be a second, for a user)."""
            kind = "" if issubclass(category, MjwsWarning) else f"{category.__name__}: "
            print(f"mjws: warning: {kind}{_one_line(str(message))}", file=sys.stderr)

        warnings.showwarning = show
        try:
            return _main(argv)
        finally:
            if argv is None:  # the program itself (console script, python -m mjws.cli), not a caller's test
                _exit_at_interrupt()


def _exit_at_interrupt() -> None:
    """From here on (Python shutting down: Dask, thread pools), Ctrl-C ends the process at once with exit 130 and
    one line, instead of ``Exception ignored ... KeyboardInterrupt`` and the status of the finished command."""

    def stop(signum: int, frame: object) -> None:
        with contextlib.suppress(Exception):
            sys.stdout.flush()
        with contextlib.suppress(Exception):
            print("mjws: interrupted", file=sys.stderr, flush=True)
        os._exit(130)

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, stop)


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    debug = os.environ.get("MJWS_DEBUG", "") not in ("", "0")
    try:
        args = parser.parse_args(argv)
        debug = debug or bool(getattr(args, "debug", False))
        if not getattr(args, "func", None):
            parser.print_help(sys.stderr)
            return 2
        return int(args.func(args))
    except BrokenPipeError:  # `mjws show wam7 | head`
        sys.stderr.close()
        return 0
    except UsageError as exc:
        print(f"mjws: error: {_one_line(str(exc))}", file=sys.stderr)
        return 2
    except (MjwsError, OSError) as exc:
        print(f"mjws: error: {_first_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mjws: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        if debug:
            traceback.print_exc(file=sys.stderr)
        hint = "" if debug else "; run with --debug (or MJWS_DEBUG=1) for the traceback"
        print(
            f"mjws: error: internal error, a bug in mjws ({type(exc).__name__}: {_first_line(exc)}){hint}",
            file=sys.stderr,
        )
        return EXIT_BUG


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
