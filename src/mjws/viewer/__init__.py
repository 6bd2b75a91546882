"""Looking around in 3-D: a live viewer in the browser (viser) and the self-contained HTML report.

Beside the pictures: it consumes results (:class:`~mjws.kinematics.Robot`, :class:`~mjws.workspace.Envelope`,
:class:`~mjws.dexterity.DexterityMap`, a cell, a placement) and computes no number of its own; the arm is
placed by :meth:`Robot.fk <mjws.kinematics.Robot.fk>`. Which module for what:

* :mod:`~mjws.viewer.geoms` — MuJoCo geoms as meshes: the arm's per DH frame, a cell's in the world;
* :mod:`~mjws.viewer.figures` — the static 3-D view (plotly) of an arm in its envelope and map;
* :mod:`~mjws.viewer.html` — a Markdown report as one HTML file that opens offline (:func:`write_report_html`);
* :mod:`~mjws.viewer.placement_page` — ``report.html`` of ``mjws place --plots``;
* :mod:`~mjws.viewer.live` — ``mjws view``: the viser server, its scene and its controls.
"""

from mjws.viewer.html import report_html, write_report_html

__all__ = ["report_html", "write_report_html"]
