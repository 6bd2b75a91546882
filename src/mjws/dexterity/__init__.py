"""In which orientations the tool reaches each point, and how well: the dexterity map, IK, pose queries.

Uses the kinematics, the workspace's grid and continuum lattice, and the fused kernel it generates
(:mod:`~mjws.dexterity.kernel`). Which module for what:

* :mod:`~mjws.dexterity.sampling` — :func:`dexterity_map`: building a map, its stopping rule;
* :mod:`~mjws.dexterity.map` — :class:`DexterityMap`: the result, ``index_at``, ``reached``, save/load;
* :mod:`~mjws.dexterity.mapfile` — a map file read with every field checked; whether a map is of a given arm;
* :mod:`~mjws.dexterity.layout` — where a map's cells are, a function of the robot, voxel and frame;
* :mod:`~mjws.dexterity.bins` — orientation cells (approach direction × roll);
* :mod:`~mjws.dexterity.cells` — per-cell accumulators, a partial turn's sectors folded into voxels;
* :mod:`~mjws.dexterity.kernel` — the fused kernel's source;
* :mod:`~mjws.dexterity.ik` — :func:`solve_ik`, batched damped least squares with restarts;
* :mod:`~mjws.dexterity.inverse` — the map turned around: which base poses hold which task poses
  (:meth:`DexterityMap.inverse`, base placement's building block).
"""

from mjws.dexterity.ik import IKResult, solve_ik
from mjws.dexterity.map import DexterityMap
from mjws.dexterity.sampling import dexterity_map

__all__ = ["DexterityMap", "IKResult", "dexterity_map", "solve_ik"]
