"""Several arms side by side: the same numbers, the same scale, the same tasks (``mjws compare``).

Above the study (it reuses the study's results cache and published claims); nothing here computes a
number of its own. Which module for what:

* :mod:`~mjws.comparison.runner` — :func:`compare`: load the arms, their workspaces, maps and placements
  (through :mod:`mjws.study.cache`), and write ``compare.md``, ``compare.json`` and the pictures;
* :mod:`~mjws.comparison.arms` — one arm's results and its record (the row), the spec's mass, which reach a
  published figure matches;
* :mod:`~mjws.comparison.table` — the Markdown table;
* :mod:`~mjws.comparison.drawings` — the envelopes overlaid, side and top;
* :mod:`~mjws.comparison.profiles` — the reachability index along each shoulder's horizontal, its
  histogram, the tasks over each base;
* :mod:`~mjws.comparison.styles` — one colour, dash and marker per arm; the common origin.
"""

from mjws.comparison.arms import ArmResult
from mjws.comparison.runner import Comparison, compare

__all__ = ["ArmResult", "Comparison", "compare"]
