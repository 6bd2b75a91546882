"""The one-command study: model, cross-check, workspace, figures, renders, report.

For each robot, ``DIR/<robot>/`` receives ``{iso,top,side_xz,side_yz}.png`` (matplotlib),
``section_xz.png``, ``render_{iso,top,side_xz,side_yz}.png`` (MuJoCo, offscreen; the arm inside the
translucent envelope), ``animation.mp4`` (or ``.gif`` without an MP4 encoder), ``envelope.stl`` (metres,
mounting frame; ``envelope_outer.stl``, ``envelope_inner.stl`` its bounds, ``envelope_arm.stl`` the whole arm's
swept volume), the data-sheet drawings ``envelope_{side,top}.{png,svg,pdf}``, the dexterity map's
``dexterity_{index,manipulability,condition}.png`` and ``render_dexterity.png``, ``metrics.json`` (with
the envelope, the drawing's dimensions and the map's metrics) and ``crosscheck.json``; ``DIR/report.md``
gathers it all with the DH tables, the vendors' claims beside the computed values and the paper's
errata, and ``DIR/report.html`` is the same report as one page that opens offline, each arm in 3-D
(:mod:`mjws.study.html`). With task poses (``tasks=``, ``mjws study --tasks``) each arm is also placed
for them in the cell
(``placement.json``, ``placement_map.png``, ``placement_render.png``, ``placement.mp4``; the report's
placement section). Every file is written atomically. Without OpenGL the renders are skipped with a
one-line reason and everything else is written. Every output is checked before any work, and a
folder or report that holds what mjws did not write is refused unless ``force``
(:mod:`mjws.study.outputs`: manifests, stale temporary folders, permissions).
"""

from __future__ import annotations

import errno
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tqdm import tqdm

from mjws.core.io import atomic_write_text, json_text, replace_dir
from mjws.core.limits import check_seed
from mjws.dexterity.map import DexterityMap
from mjws.dexterity.sampling import dexterity_ahead, dexterity_map
from mjws.errors import ArgumentError, RenderError
from mjws.formats.crosscheck import CrosscheckReport, crosscheck
from mjws.formats.inputs import robot_inputs
from mjws.formats.load import load_robot
from mjws.formats.mjcf import compile_model
from mjws.kinematics.robot import Robot
from mjws.pictures.datasheet import arm_dimensions, dimensions, draw_datasheet
from mjws.pictures.dexterity_plots import plot_dexterity
from mjws.pictures.dexterity_render import render_dexterity
from mjws.pictures.plots import plot_frame_comparison, plot_section, plot_views
from mjws.pictures.render import animation_name, render_animation, render_views
from mjws.placement.cell import Cell, load_cell
from mjws.placement.result import Placement
from mjws.placement.search import place_base
from mjws.placement.tasks import Tasks, as_tasks
from mjws.spec.catalog import list_robots
from mjws.study import cache as results
from mjws.study import outputs
from mjws.study.claims import CLAIMS, PAPER_FRAME
from mjws.study.html import check_html, write_study_html
from mjws.study.report import format_report
from mjws.workspace.arm import FIRST, arm_envelope
from mjws.workspace.envelope import Envelope, bound_volumes, envelope_meshes
from mjws.workspace.result import Workspace
from mjws.workspace.sampling import sample_workspace

__all__ = ["RobotResult", "StudyResult", "run_study"]


@dataclass
class RobotResult:
    robot: Robot
    workspace: Workspace
    check: CrosscheckReport
    paper_workspace: Workspace | None = None
    dexterity: DexterityMap | None = None
    envelope: Envelope | None = None
    files: list[Path] = field(default_factory=list)
    render_problem: str | None = None
    seconds: dict[str, float] = field(default_factory=dict)
    placement: Placement | None = None
    bounds: dict[str, Envelope] = field(default_factory=dict)  # "best", "outer", "inner", "arm"


@dataclass
class StudyResult:
    out_dir: Path
    robots: list[RobotResult]
    report: Path

    @property
    def passed(self) -> bool:
        return all(r.check.passed for r in self.robots)


def _stage_bar(total: int, desc: str) -> Any:
    return tqdm(total=total, desc=desc, file=sys.stderr, leave=False, disable=not sys.stderr.isatty())


def run_study(
    robots: Sequence[str | Path] | None = None,
    *,
    samples: int | None = None,
    seed: int = 0,
    out_dir: str | Path = "renders",
    check_samples: int = 10_000,
    render_size: int = 1200,
    animation: bool = True,
    dots: bool = False,
    dexterity: bool = True,
    dexterity_samples: int | None = None,
    tasks: Tasks | str | Path | None = None,
    scene: Cell | str | Path | None = None,
    z: float = 0.0,
    warn: Callable[[str], None] | None = None,
    force: bool = False,
    cache: results.CacheArg = True,
) -> StudyResult:
    """Runs the study for ``robots`` (default: every bundled robot) into ``out_dir``.

    Args:
        robots: Bundled names or spec paths.
        samples: Workspace samples per robot; ``None``: until converged.
        seed: Seed of the cross-check and the workspace.
        out_dir: Output folder (created).
        check_samples: Static cross-check configurations per robot.
        render_size: Edge of the MuJoCo renders [px].
        animation: Also write the animation (``animation.mp4`` with imageio-ffmpeg, else ``.gif``).
        dots: Renders with the workspace subsample as dots instead of the envelope surface.
        dexterity: Also build the dexterity map (default settings) and draw it.
        dexterity_samples: Its samples; ``None``: until converged.
        tasks: Task poses (world frame) to place each arm for (:func:`~mjws.placement.search.place_base`,
            with the study's dexterity map): ``placement.json`` and the placement pictures per robot.
        scene: The cell of the tasks (an MJCF file; default: the floor plane).
        z: Height of the mount in the cell [m].
        warn: Receives one-line warnings (default: print to stderr).
        force: Replace robot folders and a ``report.md`` that hold files mjws did not write (deleting them);
            without it they are refused before any work (:mod:`mjws.study.outputs`).
        cache: Where each arm's workspace and map are also stored for ``mjws compare`` to reuse
            (:mod:`mjws.study.cache`; the study itself always computes them): ``True`` the user's results
            cache, a folder, or ``False``.
    """
    warn = warn or (lambda msg: print(f"mjws: warning: {msg}", file=sys.stderr))
    seed = check_seed(seed)
    out = Path(out_dir)
    args = list(robots or list_robots())
    loaded = [load_robot(r) for r in args]
    placing = None if tasks is None else (as_tasks(tasks), scene if isinstance(scene, Cell) else load_cell(scene))
    names = [r.name for r in loaded]
    if len(set(names)) < len(names):
        raise ArgumentError(f"two robots named {sorted(n for n in names if names.count(n) > 1)[0]!r} in one study")
    inputs = [p for r in args for p in robot_inputs(r)]
    outputs.check_out(out, names, inputs, force=force)  # before any work
    check_html(out, inputs, force=force)
    for robot in loaded:  # every spec loaded, built and compiled before any work
        compile_model(robot)
    out.mkdir(parents=True, exist_ok=True)
    outputs.clean_stale(out, names, warn)
    results = []
    render_problem: str | None = None
    for robot in loaded:
        final = out / robot.name
        # Written into a temporary sibling, swapped in whole: a killed or concurrent run leaves the
        # old complete folder or the new one, never a mix.
        try:
            folder, lock = outputs.new_folder(out, robot.name)
        except OSError as exc:
            raise OSError(exc.errno, f"cannot write {final}: {exc.strerror}") from None
        try:
            result = _run_robot(robot, folder, samples, seed, check_samples, render_size, animation, dots,
                                dexterity or placing is not None, dexterity_samples, render_problem, warn,
                                cache)  # fmt: skip
            if placing is not None and result.dexterity is not None:
                result.placement = _place(robot, result, placing, z, seed, folder)
            outputs.seal(folder)
            outputs.unlock(folder, lock)
            lock = None
            replace_dir(folder, final)
        except OSError as exc:  # a full disk: name the user's folder, not the temporary one
            raise _named(exc, folder, final) from None
        finally:
            outputs.unlock(folder, lock)
            shutil.rmtree(folder, ignore_errors=True)
        render_problem = result.render_problem
        result.files = [final / p.name for p in result.files]
        results.append(result)
    report_text = format_report(results, samples=samples, seed=seed) + _others(out, names)
    report = atomic_write_text(out / "report.md", outputs.report_text(report_text))
    write_study_html(report, results)
    return StudyResult(out, results, report)


def _named(exc: OSError, folder: Path, final: Path) -> OSError:
    """``exc`` with the temporary folder's name in its message replaced by the robot folder's."""
    text = str(exc.strerror if exc.strerror else exc).replace(str(folder), str(final))
    if exc.filename is not None and str(folder) in str(exc.filename):
        text = f"{str(exc.filename).replace(str(folder), str(final))}: {text}"
    return OSError(exc.errno or errno.EIO, text)


def _others(out: Path, names: list[str]) -> str:
    """A line naming the robot folders beside this report that an earlier run left (not in this report)."""
    others = sorted(
        p.name for p in out.iterdir() if p.is_dir() and (p / "metrics.json").is_file() and p.name not in names
    )
    if not others:
        return ""
    return f"\nAlso in this folder, from earlier runs and not part of this report: {', '.join(others)}.\n"


#: The whole arm's swept volume is marked on voxels this many times the workspace's (it is an outer bound
#: either way; the geoms' marking costs the voxels in their boxes, per configuration).
ARM_VOXEL_FACTOR = 2.0
ARM_CONFIGS = 1 << 17  # the most configurations the arm's swept volume draws


def _arm(robot: Robot, ws: Workspace, seed: int, samples: int | None) -> Envelope:
    """The whole arm's swept volume (its configurations: the study's ``samples`` where given, 4096 to 2^17)."""
    configs = ARM_CONFIGS if samples is None else min(ARM_CONFIGS, max(FIRST, samples))
    return arm_envelope(robot, seed=seed, voxel=ARM_VOXEL_FACTOR * ws.voxel_m, max_configs=configs)


def _run_robot(
    robot: Robot,
    folder: Path,
    samples: int | None,
    seed: int,
    check_samples: int,
    render_size: int,
    animation: bool,
    dots: bool,
    dexterity: bool,
    dexterity_samples: int | None,
    render_problem: str | None,
    warn: Callable[[str], None],
    cache: results.CacheArg = True,
) -> RobotResult:
    """One robot's stages, every file into ``folder``."""
    bar = _stage_bar(6, robot.name)
    times: dict[str, float] = {}
    t = time.perf_counter()
    check = crosscheck(robot, samples=check_samples, seed=seed, stepped_targets=4, hold_s=0.5)
    times["crosscheck"] = time.perf_counter() - t
    bar.update()
    t = time.perf_counter()
    ws = sample_workspace(robot, samples, seed=seed)
    times["workspace"] = time.perf_counter() - t
    results.remember(robot, ws, samples, seed=seed, cache=cache, warn=warn)  # for mjws compare
    if dexterity:  # the map's kernel compiles in a thread while the plots and envelopes are made
        dexterity_ahead(robot)
    bar.update()
    t = time.perf_counter()
    files = [*plot_views(robot, ws, folder), plot_section(robot, ws, folder)]
    paper_ws = None
    if robot.name in PAPER_FRAME:
        paper_ws = sample_workspace(robot, samples, seed=seed, frame=PAPER_FRAME[robot.name])
        files.append(plot_frame_comparison(robot, ws, paper_ws, folder / "paper_frame.png"))
    env: Envelope | None = None
    bounds: dict[str, Envelope] = {}
    try:
        # The best, outer and inner envelopes (the best surface made once) and the arm's. A bound that cannot be
        # made is left out (None in the metrics, "none" in the report): inner where the workspace is nowhere a
        # voxel deep, outer where a run far from converged estimates a margin too large to hold in memory.
        bounds = envelope_meshes(ws)
        env = bounds["best"]
    except ArgumentError as exc:  # a workspace too thin (or too sparsely sampled) to have a solid envelope
        warn(f"{exc} (no envelope.stl or data sheet; the renders show the sampled points)")
    if env is not None:
        bounds["arm"] = _arm(robot, ws, seed, samples)
        files += [e.save(folder / f"envelope{'' if b == 'best' else '_' + b}.stl") for b, e in bounds.items()]
        files += draw_datasheet(robot, ws, folder, env, bounds["arm"])
    times["plots"] = time.perf_counter() - t
    bar.update()
    t = time.perf_counter()
    if render_problem is None:
        try:
            files += render_views(robot, ws, folder, size=render_size, envelope=None if dots else env)
            if animation:
                files.append(render_animation(robot, ws, folder / animation_name(), seed=seed))
        except RenderError as exc:
            render_problem = str(exc)
            warn(f"{render_problem} (plots, metrics and the report are still written)")
    times["renders"] = time.perf_counter() - t
    bar.update()
    t = time.perf_counter()
    dmap = None
    if dexterity:
        dmap = dexterity_map(robot, dexterity_samples, seed=seed)
        results.remember(robot, dmap, dexterity_samples, seed=seed, cache=cache, warn=warn)
        files += plot_dexterity(robot, dmap, folder)
        if render_problem is None:
            files.append(render_dexterity(robot, dmap, folder / "render_dexterity.png", size=render_size))
    times["dexterity"] = time.perf_counter() - t
    bar.update()
    metrics = {**ws.metrics(), **_claim_fields(robot, ws)}
    if env is not None:
        metrics["envelope"] = env.metrics()
        metrics.update(bound_volumes(env, bounds.get("outer"), bounds.get("inner"), bounds["arm"]))
        metrics["datasheet_mm"] = dimensions(robot, ws) | arm_dimensions(robot, bounds["arm"])
    if dmap is not None:
        metrics["dexterity"] = dmap.metrics()
    if paper_ws is not None:
        metrics["paper_frame"] = {
            k: paper_ws.metrics()[k]
            for k in ("frame", "samples", "max_reach_m", "shoulder_reach_m", "volume_m3", "volume_continuum_m3")
        }
    files.append(atomic_write_text(folder / "metrics.json", json_text(metrics) + "\n"))
    files.append(atomic_write_text(folder / "crosscheck.json", json_text(check.to_dict()) + "\n"))
    bar.update()
    bar.close()
    return RobotResult(robot, ws, check, paper_ws, dmap, env, files, render_problem, times, bounds=bounds)


def _place(robot: Robot, r: RobotResult, placing: tuple[Tasks, Cell], z: float, seed: int, folder: Path) -> Placement:
    """The arm's best base for the study's tasks, with the study's map: ``placement.json`` and its pictures."""
    assert r.dexterity is not None
    p = place_base(robot, placing[0], placing[1], dmap=r.dexterity, z=z, seed=seed)
    r.files.append(p.save(folder / "placement.json"))
    if r.render_problem is None:
        from mjws.pictures.placement import write_placement_pictures

        r.files += write_placement_pictures(p, folder)
    else:
        from mjws.pictures.placement import plot_placement

        r.files.append(plot_placement(p, p.cell.model(robot), folder / "placement_map.png"))
    return p


def _claim_fields(robot: Robot, ws: Workspace) -> dict[str, Any]:
    claim = CLAIMS.get(robot.name)
    if claim is None:
        return {}
    return {
        "claim": {
            "source": claim.who,
            "text": claim.text,
            "value_m": claim.value_m,
            "compare": claim.compare,
            "definition": claim.definition,
        }
    }
