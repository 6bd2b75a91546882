"""``DIR/report.html``: the study's report as one self-contained page, each arm in 3-D at home.

The page is :func:`mjws.viewer.html.write_report_html` of ``report.md`` with, under each robot's section,
its 3-D view (:func:`mjws.viewer.figures.scene_figure`: the arm at home inside its envelope and its
dexterity map). Like ``report.md`` it is replaced only while it is mjws's own and unedited.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from mjws.core.io import check_output_file
from mjws.errors import ArgumentError
from mjws.viewer.figures import scene_figure
from mjws.viewer.html import html_is_ours, write_report_html

if TYPE_CHECKING:
    from mjws.study.runner import RobotResult

__all__ = ["HTML_NAME", "check_html", "write_study_html"]

HTML_NAME = "report.html"


def check_html(out: Path, inputs: list[Path], *, force: bool) -> None:
    """Refuses, before any work, a ``report.html`` in ``out`` that mjws did not write (or that was edited)."""
    page = check_output_file(out / HTML_NAME, inputs=inputs, parent_made=True)
    if page.is_file() and not force and not html_is_ours(page):
        raise ArgumentError(f"{page}: was not written by mjws (or was edited since); move it, or pass --force "
                            "to replace it")  # fmt: skip


def write_study_html(report_md: Path, results: Sequence[RobotResult]) -> Path:
    """Writes ``report.html`` beside ``report_md``: the report, and each arm at home in its envelope and map."""
    scenes = {
        r.robot.name: scene_figure(r.robot, envelope=r.envelope, dmap=r.dexterity,
                                   title=f"{r.robot.name} at home: envelope and dexterity map (click the legend)")
        for r in results
    }  # fmt: skip
    return write_report_html(report_md, report_md.parent / HTML_NAME, scenes=scenes)
