"""``mjws.compare``: several arms measured the same way, written side by side into one folder.

For each arm its workspace (:func:`~mjws.workspace.sampling.sample_workspace`) and dexterity map
(:func:`~mjws.dexterity.sampling.dexterity_map`) at the same settings — read from the per-arm results cache
where it holds them (:mod:`mjws.study.cache`) — and, with tasks, its best base
(:func:`~mjws.placement.search.place_base` with that map). ``DIR/compare.md`` and ``DIR/compare.json`` hold a
row (a record) per arm (:mod:`mjws.comparison.arms`, :mod:`mjws.comparison.table`); the pictures
(:mod:`mjws.comparison.drawings`, :mod:`mjws.comparison.profiles`) are drawn on one scale. Every input is
loaded and every output checked before any work; each file is written atomically.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from mjws._version import __version__
from mjws.comparison.arms import ArmResult
from mjws.core.io import atomic_write_text, check_output_dir, check_output_file, json_text
from mjws.core.limits import check_seed
from mjws.errors import ArgumentError, ArgumentTypeError, MjwsError
from mjws.formats.inputs import robot_inputs
from mjws.formats.load import as_robot
from mjws.kinematics.robot import Robot
from mjws.placement.cell import Cell, load_cell
from mjws.placement.search import place_base
from mjws.placement.tasks import Tasks, as_tasks
from mjws.study.cache import CacheArg, cached_map, cached_workspace

__all__ = ["FILES", "TASK_FILES", "Align", "Comparison", "compare"]

Align = Literal["mount", "shoulder"]
#: What :func:`compare` writes into its folder (``compare_side`` also as ``.svg``); with tasks also ``TASK_FILES``.
FILES = ("compare.md", "compare.html", "compare.json", "compare_side.png", "compare_side.svg", "compare_top.png",
         "compare_index.png", "compare_hist.png")  # fmt: skip
TASK_FILES = ("compare_tasks.png",)


@dataclass
class Comparison:
    """The arms compared, their settings and the files written.

    Attributes:
        arms: Per arm, in the order given.
        settings: Samples, seed, voxels, orientation bins, alignment, tasks.
        out_dir: The folder written, or None.
        files: The files written.
    """

    arms: list[ArmResult]
    settings: dict[str, Any]
    out_dir: Path | None = None
    files: list[Path] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        """The object of ``compare.json`` and ``mjws compare --json``: the settings and a record per arm."""
        return {"mjws": __version__, "settings": self.settings, "arms": [a.record() for a in self.arms]}


def _label(source: Robot | str | Path) -> str:
    return source.path or source.name if isinstance(source, Robot) else os.fspath(source)


def _load(robots: Sequence[Robot | str | Path]) -> list[tuple[str, Robot]]:
    """Every arm loaded (one line naming the one that fails), names distinct."""
    if isinstance(robots, (str, Path, Robot)):
        raise ArgumentTypeError(f"robots must be a list of arms, got one ({type(robots).__name__}); write [{robots!r}]")
    if not robots:
        raise ArgumentError("compare needs arms: give one or more bundled names, spec, URDF or MJCF files")
    loaded: list[tuple[str, Robot]] = []
    for source in robots:
        label = _label(source)
        try:
            robot = as_robot(source)
        except MjwsError as exc:
            text = str(exc)
            raise type(exc)(text if label in text else f"{label}: {text}") from None
        for other_label, other in loaded:
            if other.name == robot.name:
                same = os.path.realpath(other_label) == os.path.realpath(label)
                why = (
                    f"{label!r} is given twice"
                    if same
                    else f"two arms are named {robot.name!r}: {other_label} and {label}"
                )
                raise ArgumentError(f"{why}; each arm of a comparison needs its own name (the spec's name key)")
        loaded.append((label, robot))
    return loaded


def check_outputs(out_dir: str | Path, sources: Sequence[str], *, tasks: bool) -> Path:
    """Refuses, before any work, an output folder or file that could not be written or is an input."""
    out = check_output_dir(out_dir)
    inputs = [p for s in sources for p in robot_inputs(s)]
    for name in (*FILES, *(TASK_FILES if tasks else ())):
        check_output_file(out / name, inputs=inputs, parent_made=True)
    return out


def compare(
    robots: Sequence[Robot | str | Path],
    *,
    samples: int | None = None,
    dexterity_samples: int | None = None,
    seed: int = 0,
    voxel: float = 0.02,
    map_voxel: float = 0.05,
    directions: int = 200,
    rolls: int = 12,
    tasks: Tasks | str | Path | None = None,
    scene: Cell | str | Path | None = None,
    z: float = 0.0,
    out_dir: str | Path | None = None,
    align: Align = "mount",
    cache: CacheArg = True,
    warn: Callable[[str], None] | None = None,
) -> Comparison:
    """Measures ``robots`` the same way and sets them side by side.

    Args:
        robots: Arms: :class:`~mjws.kinematics.robot.Robot` objects, bundled names, spec, URDF or MJCF paths
            (:func:`~mjws.formats.load.load_robot`); their names must differ.
        samples: Workspace samples per arm (and map samples unless ``dexterity_samples``); ``None``: until
            converged.
        dexterity_samples: The dexterity map's samples; ``None``: ``samples``.
        seed: The seed of every stream.
        voxel: The workspace's voxel edge [m].
        map_voxel: The dexterity map's cell edge [m].
        directions: The map's approach-direction cells.
        rolls: The map's roll bins.
        tasks: Task poses (world frame): each arm placed for them (:func:`~mjws.placement.search.place_base`).
        scene: The tasks' cell (MJCF; default the floor plane).
        z: Height of the mount in the cell [m].
        out_dir: Where ``compare.md``, ``compare.json`` and the pictures go; ``None``: nothing written.
        align: Draw every arm with its mounting point (``"mount"``) or its shoulder (``"shoulder"``) at the origin.
        cache: The results cache (:mod:`mjws.study.cache`): ``True`` the user's, a folder, or ``False`` off.
        warn: Receives one-line warnings (default: print to stderr).

    Raises:
        ArgumentError: No arm, two arms of one name, an arm that fails to load, an output that cannot be written.
    """
    warn = warn or (lambda msg: print(f"mjws: warning: {msg}", file=sys.stderr))
    if align not in ("mount", "shoulder"):
        raise ArgumentError(f"align must be 'mount' or 'shoulder', got {align!r}")
    seed = check_seed(seed)
    loaded = _load(robots)
    placing = None if tasks is None else (as_tasks(tasks), scene if isinstance(scene, Cell) else load_cell(scene))
    out = None if out_dir is None else check_outputs(out_dir, [s for s, _ in loaded], tasks=placing is not None)
    map_samples = samples if dexterity_samples is None else dexterity_samples
    settings = {"samples": samples, "dexterity_samples": map_samples, "seed": seed, "voxel_m": voxel,
                "map_voxel_m": map_voxel, "directions": directions, "rolls": rolls, "align": align,
                "tasks": None if placing is None else {"file": placing[0].path, "count": len(placing[0]),
                                                       "scene": placing[1].label, "z": z}}  # fmt: skip
    arms = []
    for source, robot in loaded:
        ws, ws_status = cached_workspace(robot, samples, seed=seed, voxel=voxel, cache=cache, warn=warn)
        dmap, map_status = cached_map(robot, map_samples, seed=seed, voxel=map_voxel, directions=directions,
                                      rolls=rolls, cache=cache, warn=warn)  # fmt: skip
        arm = ArmResult(source, robot, ws, dmap, cache={"workspace": ws_status, "dexterity": map_status})
        if placing is not None:
            arm.placement = place_base(robot, placing[0], placing[1], dmap=dmap, z=z, seed=seed)
        arms.append(arm)
    result = Comparison(arms, settings)
    if out is not None:
        _write(result, out, warn)
    return result


def _write(result: Comparison, out: Path, warn: Callable[[str], None]) -> None:
    from mjws.comparison.drawings import write_pictures  # matplotlib only where pictures are drawn
    from mjws.comparison.table import format_table

    for arm in result.arms:
        try:
            arm.envelope = arm.workspace.envelope()
        except ArgumentError as exc:  # too thin (or too sparsely sampled) for a solid envelope
            warn(f"{arm.robot.name}: {exc} (left out of the envelope drawings)")
    out.mkdir(parents=True, exist_ok=True)
    result.out_dir = out
    result.files = write_pictures(result.arms, out, align=result.settings["align"])
    data = result.to_json()
    result.files.append(atomic_write_text(out / "compare.json", json_text(data) + "\n"))
    result.files.append(atomic_write_text(out / "compare.md", format_table(data, result.files)))
    result.files.append(_write_page(result))


def _write_page(result: Comparison) -> Path:
    """``compare.html``: ``compare.md`` as one self-contained page (:func:`mjws.viewer.html.write_report_html`:
    the pictures inlined) with each arm at home in 3-D inside its envelope and map."""
    from mjws.viewer.figures import scene_figure
    from mjws.viewer.html import write_report_html

    assert result.out_dir is not None
    scenes = {a.robot.name: scene_figure(a.robot, envelope=a.envelope, dmap=a.dexterity,
                                         title=f"{a.robot.name} at home: envelope and dexterity map")
              for a in result.arms}  # fmt: skip
    return write_report_html(result.out_dir / "compare.md", result.out_dir / "compare.html", scenes=scenes)
