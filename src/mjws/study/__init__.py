"""The one-command study: every bundled (or given) arm modelled, checked, sampled, drawn and reported.

The top of the library: it calls every package below and writes ``DIR/<robot>/`` and ``DIR/report.md``.
Which module for what:

* :mod:`~mjws.study.runner` — :func:`run_study`, per robot and for the folder as a whole;
* :mod:`~mjws.study.report` — the Markdown report;
* :mod:`~mjws.study.html` — ``report.html``: the report as one self-contained page with each arm in 3-D;
* :mod:`~mjws.study.outputs` — what mjws wrote in the output folder (manifests), what it may replace, stale folders;
* :mod:`~mjws.study.claims` — published figures and the paper's errata, data only;
* :mod:`~mjws.study.cache` — per-arm results (workspaces, dexterity maps) on disk, keyed by spec, settings and
  version, for a later run (``mjws compare``) to reuse.
"""

from mjws.study.runner import RobotResult, StudyResult, run_study

__all__ = ["RobotResult", "StudyResult", "run_study"]
