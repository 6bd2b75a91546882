"""``report.html`` of ``mjws place --plots DIR``: the placement's tables, its pictures and the arm in the cell in 3-D.

The page is :func:`~mjws.viewer.html.report_html` of a short Markdown text made from the placement's own
JSON (:meth:`~mjws.placement.result.Placement.to_json`: the best base, each task's result), with the
pictures :func:`~mjws.pictures.placement.write_placement_pictures` wrote into ``DIR`` and a 3-D view of
the arm on its best base in the cell, at the IK configuration of the first task reached, the tasks green
where reached and red where not.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from mjws.core.io import atomic_write_text
from mjws.viewer.figures import scene_figure
from mjws.viewer.geoms import cell_parts
from mjws.viewer.html import report_html
from mjws.viewer.live import base_pose

if TYPE_CHECKING:
    from mjws.placement.result import Placement

__all__ = ["HTML_NAME", "placement_markdown", "write_placement_html"]

HTML_NAME = "report.html"


def placement_markdown(p: Placement, pictures: list[str]) -> str:
    """The placement as Markdown: the best base, a table of the tasks, the ``pictures`` (names in its folder)."""
    j = p.to_json()
    b = j["best"]
    lines = [f"# mjws place: {j['robot']}", "", "## Best base", "",
             f"{j['robot']} in {j['scene']}: {j['candidates_scored']} candidate bases scored by the map, "
             f"{len(j['candidates'])} verified by IK in {j['seconds']:.1f} s; ranked by {b['rank_by']}.", "",
             "| x (m) | y (m) | z (m) | yaw (deg) | verified coverage | tasks reached |", "|---|---|---|---|---|---|",
             f"| {b['x']:.4f} | {b['y']:.4f} | {b['z']:.4f} | {math.degrees(b['yaw_rad']):.1f} | "
             f"{100 * b['coverage']:.1f} % | {b['reached']} of {b['tasks']} |", "",
             "## Tasks", "", "| # | name | reached | pos err (mm) | rot err (deg) | manipulability | contact |",
             "|---|---|---|---|---|---|---|"]  # fmt: skip
    for t in j["per_task"]:
        contact = " – ".join(t["contact"]) if t["contact"] else ""
        lines.append(f"| {t['task']} | {t['name']} | {'yes' if t['reached'] else '**no**'} | "
                     f"{1000 * t['pos_err_m']:.3f} | {math.degrees(t['rot_err_rad']):.3f} | "
                     f"{t['manipulability']:.4f} | {contact} |")  # fmt: skip
    lines += ["", "## Pictures", ""]
    for name in pictures:
        stem = Path(name).stem.replace("_", " ")
        lines.append(f"[{stem}]({name})" if name.endswith(".mp4") else f"![{stem}]({name})")
        lines.append("")
    lines += ["## The arm in the cell", ""]
    return "\n".join(lines) + "\n"


def write_placement_html(p: Placement, out_dir: str | Path, pictures: list[Path]) -> Path:
    """Writes ``out_dir/report.html`` (see the module doc), atomically; returns its path."""
    out = Path(out_dir)
    reached = np.flatnonzero(p.reached)
    q = p.q[int(reached[0])] if len(reached) else None
    title = f"{p.robot.name} on its best base" + (f", at task {int(reached[0]) + 1}" if len(reached) else "")
    fig = scene_figure(p.robot, q=q, cell=cell_parts(p.cell), tasks=p.tasks.poses, reached=p.reached,
                       base=base_pose(p.base), title=title)  # fmt: skip
    text = placement_markdown(p, [x.name for x in pictures])
    page = report_html(text, out, scenes={"The arm in the cell": fig}, title=f"mjws place: {p.robot.name}")
    return atomic_write_text(out / HTML_NAME, page)
