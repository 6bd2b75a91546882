"""What each command checks before any work: its output paths, and the input files it will read.

An output is refused, in one line, when it is one of the command's inputs (the spec, the URDF or MJCF file
and the files it references, a pose file, a map: :func:`mjws.core.io.check_not_input`), when its suffix is
not that of what is written (``.npz``, ``.toml``, a mesh format), or when it could not be written (a
folder or device in its place, no such folder, no permission). Input files must be regular files.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from mjws.core.io import check_input_file, check_output_dir, check_output_file
from mjws.formats.inputs import robot_inputs
from mjws.formats.mjcf.folder import model_folder_files
from mjws.kinematics.robot import Robot

__all__ = ["check_build", "check_dexterity", "check_dh", "check_envelope", "check_reach", "check_workspace"]

NPZ = (".npz",)


def check_dh(args: argparse.Namespace) -> None:
    if args.output:
        check_output_file(args.output, inputs=robot_inputs(args.file), suffixes=(".toml",), what="a spec")


def check_workspace(args: argparse.Namespace) -> None:
    if args.output:
        what = "the workspace (grid, subsample, metrics)"
        check_output_file(args.output, inputs=robot_inputs(args.robot), suffixes=NPZ, what=what)


def check_envelope(args: argparse.Namespace) -> Path:
    from mjws.workspace.envelope import check_mesh_path

    return check_output_file(check_mesh_path(args.output), inputs=robot_inputs(args.robot))


def check_dexterity(args: argparse.Namespace) -> None:
    inputs = robot_inputs(args.robot)
    if args.output:
        check_output_file(args.output, inputs=inputs, suffixes=NPZ, what="the dexterity map")
    if args.plots:
        from mjws.pictures.dexterity_plots import FILES

        check_output_dir(args.plots)
        for name in (*FILES, "render_dexterity.png"):
            check_output_file(Path(args.plots) / name, inputs=inputs, parent_made=True)


def check_reach(args: argparse.Namespace) -> None:
    check_input_file(args.poses)
    for path in (args.map, args.scene):
        if path:
            check_input_file(path)


def check_place(args: argparse.Namespace) -> None:
    """``mjws place``: the task, cell and map files regular; ``-o`` a ``.json`` that is no input; the pictures'
    names free (``-o`` may go into the ``--plots`` folder, which the run creates)."""
    for path in (args.tasks, args.map, args.scene):
        if path:
            check_input_file(path)
    inputs = [*robot_inputs(args.robot), args.tasks, args.map, args.scene]
    plots = Path(args.plots) if args.plots else None
    if plots is not None:
        from mjws.pictures.placement import PICTURES

        check_output_dir(plots)
        for name in (*PICTURES, "report.html"):
            check_output_file(plots / name, inputs=inputs, parent_made=True)
    if args.output:
        into_plots = plots is not None and Path(args.output).parent.resolve() == plots.resolve()
        check_output_file(args.output, inputs=inputs, suffixes=(".json",), what="the placement result",
                          parent_made=into_plots)  # fmt: skip


def check_build(args: argparse.Namespace, robot: Robot, out: str | Path) -> None:
    check_output_dir(out)
    inputs = robot_inputs(args.robot)
    for path in model_folder_files(robot, out):
        check_output_file(path, inputs=inputs, parent_made=True)
