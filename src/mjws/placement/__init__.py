"""Where to put the arm: base placement for task poses in the user's own cell, verified by collision-free IK.

Above :mod:`mjws.dexterity` (it turns the map around and uses its IK) and below the pictures. Which module
for what:

* :mod:`~mjws.placement.search` — :func:`place_base`: candidates, map scores, margin, verification, ranking;
* :mod:`~mjws.placement.tasks` — :class:`Tasks`: task pose files in the world frame, names, weights;
* :mod:`~mjws.placement.cell` — :class:`Cell`: the user's MJCF cell with the arm attached, its contacts;
* :mod:`~mjws.placement.verify` — a base checked task by task: IK, joint limits, contacts, manipulability;
* :mod:`~mjws.placement.matching` — a map checked to be this arm's (kinematics, not the name);
* :mod:`~mjws.placement.result` — :class:`Placement`, the answer and its JSON.

The map's inverse query itself is :meth:`mjws.DexterityMap.inverse` (:mod:`mjws.dexterity.inverse`).
"""

from mjws.placement.cell import Cell, load_cell
from mjws.placement.result import Placement
from mjws.placement.search import place_base
from mjws.placement.tasks import Tasks, load_tasks

__all__ = ["Cell", "Placement", "Tasks", "load_cell", "load_tasks", "place_base"]
