"""Is this map the arm's map? A map of the tool frame, of the same kinematics — not merely the same name.

The kinematics check itself is the map's (:meth:`~mjws.dexterity.map.DexterityMap.check_robot`: the rows,
base, tool and limits, compared at seeded configurations); placement adds that it must map the tool.
"""

from __future__ import annotations

from mjws.dexterity.map import DexterityMap
from mjws.errors import ArgumentError
from mjws.kinematics.robot import Robot

__all__ = ["check_map"]


def check_map(dmap: DexterityMap, robot: Robot, where: str = "the map") -> None:
    """Refuses a map of another frame than the tool, or of other kinematics than ``robot``'s."""
    if dmap.frame is not None:
        raise ArgumentError(f"{where}: a map of DH frame {dmap.frame}, not of the tool (mjws dexterity, no --frame)")
    dmap.check_robot(robot, where)
