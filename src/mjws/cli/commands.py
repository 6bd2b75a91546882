"""What each ``mjws`` command does: load, call the library, print. (:mod:`mjws.cli.app` parses the arguments.)

Each ``cmd_<name>(args)`` takes the parsed ``argparse.Namespace`` and returns the exit status.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from tqdm import tqdm

from mjws.cli import checks
from mjws.core.io import atomic_write_text, check_output_dir, json_text
from mjws.errors import ArgumentError, RenderError
from mjws.formats.crosscheck import crosscheck
from mjws.formats.extract import robot_from_mjcf_text
from mjws.formats.load import load_robot
from mjws.formats.mjcf import build_mjcf, write_model_folder
from mjws.kinematics.robot import Robot
from mjws.placement.cell import load_cell
from mjws.placement.tasks import load_tasks
from mjws.spec.catalog import list_robots, models_dir
from mjws.spec.writer import checked_spec_toml
from mjws.workspace.sampling import sample_workspace

__all__ = [
    "cmd_build",
    "cmd_check",
    "cmd_dexterity",
    "cmd_dh",
    "cmd_list",
    "cmd_show",
    "cmd_study",
    "cmd_workspace",
]


def cmd_list(args: argparse.Namespace) -> int:
    for name in list_robots():
        robot = load_robot(name)
        locked = f", {len(robot.locked)} locked" if robot.locked else ""
        print(f"{name:14s} {robot.dof}-DOF {robot.convention} DH{locked}  {robot.source.split(';')[0][:70]}")
    return 0


def cmd_show(args: argparse.Namespace) -> int:
    print(load_robot(args.robot).describe())
    return 0


def cmd_build(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    out = args.output or (models_dir() / robot.name if robot.path is None or _is_bundled(robot) else robot.name)
    checks.check_build(args, robot, out)
    for path in write_model_folder(robot, out):
        print(path)
    return 0


def cmd_dh(args: argparse.Namespace) -> int:
    """The DH table of a URDF or MJCF file's chain (or a spec's, in the other convention), printed; ``-o``: a spec."""
    checks.check_dh(args)
    if Path(args.file).suffix.lower() in (".urdf", ".xml"):
        robot = load_robot(args.file, tip=args.tip, convention=args.convention)
    else:  # a spec or a bundled name: extracted again from its own MJCF (say, to change the convention)
        spec_robot = load_robot(args.file)
        robot = robot_from_mjcf_text(
            build_mjcf(spec_robot), tip=args.tip or "attachment_site", convention=args.convention, label=args.file
        )
    print(robot.describe())
    if args.output:
        print(atomic_write_text(args.output, checked_spec_toml(robot, args.output)), file=sys.stderr)
    return 0


def _is_bundled(robot: Robot) -> bool:
    return robot.path is not None and Path(robot.path).resolve().parent.parent == models_dir().resolve()


def cmd_check(args: argparse.Namespace) -> int:
    report = crosscheck(load_robot(args.robot), samples=args.samples, seed=args.seed, stepped_targets=args.targets)
    if args.json:
        print(json_text(report.to_dict()))
    else:
        print(report.line())
    return 0 if report.passed else 1


def progress_bar(desc: str, unit: str = " samples") -> tuple[Any, Callable[[int, int | None], None]]:
    """A tqdm bar on stderr that appears only for runs longer than a second."""
    bar = tqdm(
        total=None,
        desc=desc,
        unit=unit,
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


@contextmanager
def _client(scheduler: str | None) -> Iterator[Any]:
    """The Dask client of ``--scheduler`` (None without one), closed (with its local cluster) after."""
    if scheduler is None:
        yield None
        return
    from mjws.jit.cluster import connect, quiet_callbacks, shutdown

    with quiet_callbacks():
        client = connect(scheduler)
        try:
            yield client
        except BaseException:  # Ctrl-C or an error: closed without Dask's own tracebacks and log lines
            shutdown(client, quiet=True)
            raise
        shutdown(client)


def cmd_workspace(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    checks.check_workspace(args)  # before the run, not after it
    bar, update = progress_bar(f"{robot.name} workspace")
    with _client(args.scheduler) as client:
        return _workspace(args, robot, bar, update, client)


def _workspace(args: argparse.Namespace, robot: Robot, bar: Any, update: Any, client: Any) -> int:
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
            client=client,
        )
    finally:
        bar.close()
    if args.output:
        ws.save(args.output)
    if args.json:
        print(json_text(ws.metrics()))
    else:
        frame = "tool" if args.frame is None else f"DH frame {args.frame}"
        state = "converged" if ws.converged else ("fixed budget" if args.samples else "NOT converged")
        remaining = "" if ws.est_remaining_rel is None else f", est. remaining {100 * ws.est_remaining_rel:.2g} %"
        if ws.baseline_uniform_volume_m3 is not None:
            remaining += f"; uniform sampling finds {ws.baseline_uniform_volume_m3:.4f} m^3 with as many samples"
        print(
            f"{robot.name} ({frame}): {ws.samples:.3g} samples ({state}{remaining}) in {ws.seconds:.2f} s; "
            f"max reach {ws.max_reach_m:.4f} m from DH frame 0, {_m(ws.shoulder_reach_m)} m from the shoulder, "
            f"{_m(ws.horizontal_reach_m)} m from joint 1's axis"
            + (
                ""
                if ws.wrist_centre_reach_m is None
                else f", wrist centre {ws.wrist_centre_reach_m:.4f} m from the shoulder"
            )
            + f"; volume {_m(ws.volume_continuum_m3)} ± {_m(ws.volume_continuum_err_m3)} m^3 (continuum, "
            f"{ws.continuum_method}), {ws.volume_m3:.4f} m^3 in occupied {ws.voxel_m:g} m voxels"
        )
        if ws.collisions:
            c = ws.collisions
            print(
                f"  collision-aware ({c['samples']:.3g} samples): {100 * c['rejected_fraction']:.1f} % in contact; "
                f"free volume {c['free_volume_m3']:.4f} m^3 of {c['volume_m3']:.4f} m^3"
            )
    return 0


def cmd_dexterity(args: argparse.Namespace) -> int:
    from mjws.dexterity.sampling import dexterity_map

    robot = load_robot(args.robot)
    checks.check_dexterity(args)  # every output path before the run, the pictures' too
    bar, update = progress_bar(f"{robot.name} dexterity map")
    try:
        with _client(args.scheduler) as client:
            m = dexterity_map(robot, args.samples, voxel=args.voxel, directions=args.directions, rolls=args.rolls,
                              seed=args.seed, frame=args.frame, progress=update, client=client)  # fmt: skip
    finally:
        bar.close()
    if args.output:
        m.save(args.output)
    if args.plots:
        from mjws.pictures.dexterity_plots import plot_dexterity  # matplotlib only for the commands that draw
        from mjws.pictures.dexterity_render import render_dexterity

        for path in plot_dexterity(robot, m, args.plots):
            print(path, file=sys.stderr)
        try:
            print(render_dexterity(robot, m, Path(args.plots) / "render_dexterity.png"), file=sys.stderr)
        except RenderError as exc:
            print(f"mjws: warning: {exc} (the cross-sections are written)", file=sys.stderr)
    metrics = m.metrics()
    if args.json:
        print(json_text(metrics))
    else:
        dex = ", ".join(f"index >= {k}: {v:.3f} m^3" for k, v in metrics["dexterous_volume_m3"].items())
        state = "converged" if m.converged else ("fixed budget" if args.samples else "NOT converged")
        print(
            f"{robot.name}: {m.samples:.3g} samples ({state}) in {m.seconds:.1f} s, {m.directions} directions x "
            f"{m.rolls} rolls, {m.voxel_m:g} m cells ({m.symmetry} symmetry); reachable {m.reachable_volume_m3():.3f} "
            f"m^3; dexterous {dex}; mean index {metrics['index_mean']:.3f}; manipulability max "
            f"{metrics['manipulability_max']:.4g} (L = {m.length_m:.3f} m), inverse condition max "
            f"{metrics['inverse_condition_max']:.3f}"
        )
    return 0


def _m(value: float | None) -> str:
    return "-" if value is None else f"{value:.4f}"


def cmd_study(args: argparse.Namespace) -> int:
    from mjws.study.runner import run_study  # matplotlib is imported only by the commands that draw

    t0 = time.perf_counter()
    check_output_dir(args.out)
    if args.scene is not None and args.tasks is None:
        raise ArgumentError("--scene is the cell of --tasks: give the task poses too")
    tasks = load_tasks(args.tasks) if args.tasks is not None else None
    scene = load_cell(args.scene) if args.scene is not None else None  # both checked before any work
    result = run_study(args.robots or None, samples=args.samples, seed=args.seed, out_dir=args.out, tasks=tasks,
                       scene=scene, z=args.z, force=args.force, dexterity_samples=args.dexterity_samples)  # fmt: skip
    for r in result.robots:
        w, c = r.workspace, r.check
        print(
            f"{r.robot.name}: reach {_m(w.shoulder_reach_m)} m from the shoulder, volume {_m(w.volume_continuum_m3)} "
            f"m^3 (continuum; {w.volume_m3:.3f} in voxels) ({w.samples:.3g} samples); "
            f"cross-check {'PASS' if c.passed else 'FAIL'} ({c.max_pos_err_m:.1e} m)"
            + (f"; placed at ({r.placement.best['x']:.3f}, {r.placement.best['y']:.3f}) m reaching "
               f"{r.placement.best['reached']}/{r.placement.best['tasks']} tasks" if r.placement else "")
        )  # fmt: skip
    print(f"wrote {result.report} and {len(result.robots)} robot folders in {time.perf_counter() - t0:.1f} s")
    return 0 if result.passed else 1
