"""The one-command study: model, cross-check, workspace, figures, renders, report.

For each robot, ``DIR/<robot>/`` receives ``{iso,top,side_xz,side_yz}.png`` (matplotlib),
``section_xz.png``, ``render_{iso,top,side_xz,side_yz}.png`` (MuJoCo, offscreen),
``animation.gif``, ``metrics.json`` and ``crosscheck.json``; ``DIR/report.md`` gathers it
all with the DH tables, the vendors' claims beside the computed values and the paper's
errata. Every file is written atomically. Without OpenGL the renders are skipped with a
one-line reason and everything else is written.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mjws.crosscheck import CrosscheckReport, crosscheck
from mjws.errors import RenderError
from mjws.io import atomic_write_text
from mjws.robot import Robot
from mjws.spec import list_robots, load_robot
from mjws.workspace import Workspace, sample_workspace

__all__ = ["CLAIMS", "StudyResult", "run_study"]


@dataclass(frozen=True)
class Claim:
    """A published figure to set beside the computed one."""

    who: str
    text: str
    value_m: float
    compare: str  # which computed number it is set against


_BARRETT = Claim(
    "Barrett, WAM User's Manual FAQ",
    "workspace “approx a sphere 1 meter in diameter centered between the WAM's shoulders” (radius 0.5 m)",
    0.5,
    "max_reach_m",
)
CLAIMS: dict[str, Claim] = {
    "smokie": Claim(
        "the paper, Section II.A", "“a reach of 85 cm” (the UR5 CB3 catalogue figure)", 0.85, "max_reach_m"
    ),
    "wam7": _BARRETT,
    "wam7_barrett": _BARRETT,
    "wam6": _BARRETT,
    "ur5e": Claim(
        "Universal Robots, UR5e data sheet",
        "“reach 850 mm” (UR measures it from the base joint axis to the wrist, not from DH frame 0)",
        0.85,
        "max_reach_m",
    ),
}

_WAM_ERRATA = [
    "The printed transform's third row `[0, −sin α, cos α, d]` is a reflection for α = ±π/2, not a rotation; "
    "the MATLAB `TransMat` (and mjws) use standard DH, `+sin α`.",
    "The MATLAB table is not Table 2: a3 = −0.045 and a4 = +0.045 (signs swapped), α1…α4 negated, d1 = 0.0345 "
    "instead of 0; its limits use t2 ±1.9 (Table 3: ±2.0) and t4 max 3.14 (Table 3: 3.1).",
    "`t1_min`/`t1_max` are used but never defined (the code sets `t1 = 0`): that is `wam6`, joint 1 locked.",
    "The plotted `T = A1⋯A5` is DH frame 5, the wrist centre, not the flange (0.06 m further out): "
    "`mjws workspace wam6 --frame 5` reproduces the paper's cloud; reach 0.8552 m instead of 0.9152 m.",
]
ERRATA: dict[str, tuple[str, list[str]]] = {
    "wam7": ("models/wam7/README.md", _WAM_ERRATA),
    "wam6": ("models/wam7/README.md", _WAM_ERRATA),
    "wam7_barrett": ("models/wam7/README.md", _WAM_ERRATA),
    "smokie": (
        "models/smokie/README.md",
        [
            "“A reach of 85 cm” is the UR5 (CB3) catalogue figure; the paper's own Table 1 reaches 0.9597 m.",
            "The printed transform's sign typo (third row) applies here too; mjws uses standard DH.",
        ],
    ),
}


#: Robots whose paper figure shows another DH frame than the flange: the MATLAB code plots A1⋯A5.
PAPER_FRAME = {"wam6": 5}


@dataclass
class RobotResult:
    robot: Robot
    workspace: Workspace
    check: CrosscheckReport
    paper_workspace: Workspace | None = None
    files: list[Path] = field(default_factory=list)
    render_problem: str | None = None
    seconds: dict[str, float] = field(default_factory=dict)


@dataclass
class StudyResult:
    out_dir: Path
    robots: list[RobotResult]
    report: Path

    @property
    def passed(self) -> bool:
        return all(r.check.passed for r in self.robots)


def _stage_bar(total: int, desc: str) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, file=sys.stderr, leave=False, disable=not sys.stderr.isatty())


def run_study(
    robots: Sequence[str | Path] | None = None,
    *,
    samples: int | None = None,
    seed: int = 0,
    out_dir: str | Path = "renders",
    check_samples: int = 10_000,
    render_size: int = 800,
    animation: bool = True,
    warn: Callable[[str], None] | None = None,
) -> StudyResult:
    """Runs the study for ``robots`` (default: every bundled robot) into ``out_dir``.

    Args:
        robots: Bundled names or spec paths.
        samples: Workspace samples per robot; ``None``: until converged.
        seed: Seed of the cross-check and the workspace.
        out_dir: Output folder (created).
        check_samples: Static cross-check configurations per robot.
        render_size: Edge of the MuJoCo renders [px].
        animation: Also write ``animation.gif``.
        warn: Receives one-line warnings (default: print to stderr).
    """
    from mjws.plots import plot_frame_comparison, plot_section, plot_views

    warn = warn or (lambda msg: print(f"mjws: warning: {msg}", file=sys.stderr))
    out = Path(out_dir)
    loaded = [load_robot(r) for r in (robots or list_robots())]  # every spec checked before any work
    results = []
    render_problem: str | None = None
    for robot in loaded:
        folder = out / robot.name
        folder.mkdir(parents=True, exist_ok=True)
        bar = _stage_bar(5, robot.name)
        times: dict[str, float] = {}
        t = time.perf_counter()
        check = crosscheck(robot, samples=check_samples, seed=seed, stepped_targets=4, hold_s=0.5)
        times["crosscheck"] = time.perf_counter() - t
        bar.update()
        t = time.perf_counter()
        ws = sample_workspace(robot, samples, seed=seed)
        times["workspace"] = time.perf_counter() - t
        bar.update()
        t = time.perf_counter()
        files = [*plot_views(robot, ws, folder), plot_section(robot, ws, folder)]
        paper_ws = None
        if robot.name in PAPER_FRAME:
            paper_ws = sample_workspace(robot, samples, seed=seed, frame=PAPER_FRAME[robot.name])
            files.append(plot_frame_comparison(robot, ws, paper_ws, folder / "paper_frame.png"))
        times["plots"] = time.perf_counter() - t
        bar.update()
        t = time.perf_counter()
        if render_problem is None:
            try:
                from mjws.render import render_animation, render_views

                files += render_views(robot, ws, folder, size=render_size)
                if animation:
                    files.append(render_animation(robot, ws, folder / "animation.gif", seed=seed))
            except RenderError as exc:
                render_problem = str(exc)
                warn(f"{render_problem} (plots, metrics and the report are still written)")
        times["renders"] = time.perf_counter() - t
        bar.update()
        metrics = {**ws.metrics(), **_claim_fields(robot, ws)}
        if paper_ws is not None:
            metrics["paper_frame"] = {
                k: paper_ws.metrics()[k] for k in ("frame", "samples", "max_reach_m", "volume_m3")
            }
        files.append(atomic_write_text(folder / "metrics.json", json.dumps(metrics, indent=2) + "\n"))
        files.append(atomic_write_text(folder / "crosscheck.json", json.dumps(check.to_dict(), indent=2) + "\n"))
        bar.update()
        bar.close()
        results.append(RobotResult(robot, ws, check, paper_ws, files, render_problem, times))
    report = atomic_write_text(out / "report.md", format_report(results, samples=samples, seed=seed))
    return StudyResult(out, results, report)


def _claim_fields(robot: Robot, ws: Workspace) -> dict[str, Any]:
    claim = CLAIMS.get(robot.name)
    if claim is None:
        return {}
    return {"claim": {"source": claim.who, "text": claim.text, "value_m": claim.value_m, "compare": claim.compare}}


def _table(rows: list[list[str]]) -> str:
    head, *body = rows
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in body]
    return "\n".join(lines)


def format_report(results: list[RobotResult], *, samples: int | None, seed: int) -> str:
    """The Markdown report of a study."""
    import mujoco

    from mjws.cli import format_table

    budget = "until converged (1 % tolerance)" if samples is None else f"{samples:,} per robot"
    parts = [
        "# mjws workspace study",
        "",
        f"Generated by mjws {__import__('mjws').__version__} with MuJoCo {mujoco.__version__}. "
        f"Workspace samples: {budget}; seed {seed}. Positions in metres in each robot's mounting frame; "
        "reach is measured from DH frame 0's origin (the WAM's shoulder). The study reproduces "
        "Yazdanpanah's *Direct Kinematics and Workspace Representation for Smokie Robot Manipulator & "
        "the Barrett WAM* (2017) and corrects it: see the errata below each robot.",
        "",
        "## Summary",
        "",
    ]
    rows = [
        [
            "robot",
            "DOF",
            "samples",
            "max reach (m)",
            "volume (m³)",
            "est. remaining",
            "cross-check max error",
            "published",
        ]
    ]
    for r in results:
        w, c = r.workspace, r.check
        claim = CLAIMS.get(r.robot.name)
        est = "n/a" if w.est_remaining_rel is None else f"{100 * w.est_remaining_rel:.2g} %"
        rows.append(
            [
                f"`{r.robot.name}`",
                str(r.robot.dof),
                f"{w.samples:.3g}",
                f"{w.max_reach_m:.4f}",
                f"{w.volume_m3:.3f}",
                est,
                f"{c.max_pos_err_m:.1e} m, {c.max_rot_err:.1e} rad ({'pass' if c.passed else 'FAIL'})",
                f"{claim.value_m:g} m ({claim.who})" if claim else "—",
            ]
        )
    parts += [_table(rows), ""]
    for r in results:
        parts += _robot_section(r, format_table(r.robot))
    return "\n".join(parts) + "\n"


def _robot_section(r: RobotResult, table: str) -> list[str]:
    w, c, name = r.workspace, r.check, r.robot.name
    claim = CLAIMS.get(name)
    out = [f"## {name}", "", "```", table, "```", ""]
    out += [
        f"**Workspace of the {'flange' if w.frame is None else f'DH frame {w.frame}'}** ({w.method} sampling, "
        f"{w.voxel_m * 100:g} cm voxels): max reach **{w.max_reach_m:.4f} m** from DH frame 0, volume "
        f"**{w.volume_m3:.3f} m³**, bounds x {w.bbox_min_m[0]:.3f}…{w.bbox_max_m[0]:.3f}, "
        f"y {w.bbox_min_m[1]:.3f}…{w.bbox_max_m[1]:.3f}, z {w.bbox_min_m[2]:.3f}…{w.bbox_max_m[2]:.3f} m; "
        f"{w.samples:,} samples in {w.seconds:.2f} s"
        + ("" if w.est_remaining_rel is None else f", estimated remaining growth {100 * w.est_remaining_rel:.2g} %")
        + f" (Chao1 estimate of unseen voxels: {w.chao1_missing_m3:.4f} m³).",
        "",
    ]
    if claim is not None:
        delta = w.max_reach_m - claim.value_m
        out += [
            f"**Published:** {claim.who}: {claim.text}. **Computed:** {w.max_reach_m:.4f} m "
            f"({delta:+.3f} m, {100 * delta / claim.value_m:+.0f} %).",
            "",
        ]
    if not w.converged and (w.est_remaining_rel is None or w.est_remaining_rel > w.tol):
        out += [
            f"*The volume has not converged with {w.samples:,} samples (it still grows with every doubling); "
            "run without `--samples` for a converged value.*",
            "",
        ]
    if r.paper_workspace is not None:
        p = r.paper_workspace
        out += [
            f"**The paper's plot, reproduced:** its MATLAB code plots `T = A1⋯A{p.frame}`, "
            f"DH frame {p.frame} (the wrist centre). Sampled the same way: reach {p.max_reach_m:.4f} m, "
            f"volume {p.volume_m3:.3f} m³ — against {w.max_reach_m:.4f} m and {w.volume_m3:.3f} m³ for the flange.",
            "",
            f"![the paper's frame against the flange]({name}/paper_frame.png)",
            "",
        ]
    conv = [["samples", "volume (m³)"]] + [[f"{n:,}", f"{v:.4f}"] for n, v in w.convergence]
    out += ["Volume against samples drawn:", "", _table(conv), ""]
    stepped = ""
    if c.stepped is not None:
        s = c.stepped
        stepped = (
            f" Stepped with gravity for {s.steps} steps through {s.targets} targets: {s.max_pos_err_m:.1e} m, "
            f"{s.max_rot_err:.1e} rad; servo tracking error at the end of each hold up to "
            f"{s.tracking_max_joint_err:.3g} (joint), {1000 * s.tracking_max_flange_err_m:.3g} mm (flange): "
            "the position servos' error under gravity, not a kinematic disagreement."
        )
    out += [
        f"**Cross-check** (MJCF against the analytic FK, {c.samples:,} configurations × {len(c.sites)} sites): "
        f"max {c.max_pos_err_m:.1e} m / {c.max_rot_err:.1e} rad, tolerance {c.tol_pos_m:g} m / {c.tol_rot:g} rad, "
        f"**{'pass' if c.passed else 'FAIL'}**.{stepped}",
        "",
    ]
    if name in ERRATA:
        where, items = ERRATA[name]
        out += [f"**The paper's errata** for this arm (each tested; details in `{where}`):", ""]
        out += [f"- {item}" for item in items] + [""]
    imgs = [f"![{v}]({name}/{v}.png)" for v in ("iso", "top", "side_xz", "side_yz")]
    out += [" ".join(imgs[:2]), "", " ".join(imgs[2:]), "", f"![cross-section]({name}/section_xz.png)", ""]
    if r.render_problem is None:
        renders = [f"![render {v}]({name}/render_{v}.png)" for v in ("iso", "top", "side_xz", "side_yz")]
        out += [" ".join(renders[:2]), "", " ".join(renders[2:]), "", f"![animation]({name}/animation.gif)", ""]
    else:
        out += [f"*MuJoCo renders skipped: {r.render_problem}*", ""]
    return out
