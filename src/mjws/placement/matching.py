"""Is this map the arm's map? The same kinematics, the tool frame — not merely the same name."""

from __future__ import annotations

import tomllib

import numpy as np

from mjws.dexterity.map import DexterityMap
from mjws.errors import ArgumentError, SpecError
from mjws.jit.streams import random_configurations
from mjws.kinematics.robot import Robot
from mjws.spec.reader import parse_spec

__all__ = ["check_map", "same_kinematics"]

TOL_M = 1e-9  # kinematics agreement, as everywhere in mjws


def same_kinematics(a: Robot, b: Robot) -> bool:
    """Same joint count, limits and tool poses (to :data:`TOL_M`) at 64 configurations inside the limits."""
    if a.dof != b.dof or not np.allclose(a.limits, b.limits, rtol=0, atol=1e-12):
        return False
    q = random_configurations(a, 64, np.random.default_rng(0))
    return bool(np.abs(a.fk(q) - b.fk(q)).max() <= TOL_M)


def check_map(dmap: DexterityMap, robot: Robot, where: str = "the map") -> None:
    """Refuses a map of another arm, of another frame, or of the same name with other kinematics."""
    if dmap.frame is not None:
        raise ArgumentError(
            f"{where}: a map of DH frame {dmap.frame}, not of the tool (mjws dexterity without --frame)"
        )
    if dmap.robot != robot.name:
        raise ArgumentError(f"{where}: a map of {dmap.robot!r}, not of {robot.name!r}")
    if not dmap.spec:
        return
    try:
        mapped = parse_spec(tomllib.loads(dmap.spec), path=robot.path)
    except (tomllib.TOMLDecodeError, SpecError):
        return  # a spec that extends a file beside it: the name and the grid are all there is to compare
    if not same_kinematics(mapped, robot):
        raise ArgumentError(f"{where}: a map of {dmap.robot!r} with other kinematics than this {robot.name!r} "
                            "(a changed spec): build the map again (mjws dexterity -o)")  # fmt: skip
