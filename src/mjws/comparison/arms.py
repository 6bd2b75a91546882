"""One arm's results in a comparison, and its record: the row of ``compare.md`` and ``compare.json``.

Every number of a record is read from the arm's :class:`~mjws.workspace.result.Workspace` and
:class:`~mjws.dexterity.map.DexterityMap` metrics (the objects ``mjws workspace --json`` and ``mjws dexterity
--json`` print, kept whole under ``workspace`` and ``dexterity``) and from its
:class:`~mjws.placement.result.Placement`; nothing is computed a second way. Two things are added: the mass
the spec gives, and which of the measured reaches a published figure matches.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from mjws.dexterity.map import DexterityMap
from mjws.kinematics.robot import Robot
from mjws.placement.result import Placement
from mjws.study.claims import CLAIMS, REACHES
from mjws.workspace.envelope import Envelope
from mjws.workspace.result import Workspace

__all__ = ["MATCH_TOL", "ArmResult", "claim_match", "spec_mass"]

#: A published reach "matches" a measured one within this relative difference. Data sheets round reach to 5 or
#: 10 mm (0.6–1.2 % of 0.85 m); 1 % separates KUKA's and Kinova's figures (0.0 % and +0.1 % off the wrist centre
#: and the shoulder) from UR's (+14 % and +5 % off the nearest).
MATCH_TOL = 0.01


@dataclass
class ArmResult:
    """One arm of a comparison.

    Attributes:
        source: What the arm was given as (a bundled name or a file path).
        robot: The arm.
        workspace: Its sampled workspace (tool).
        dexterity: Its dexterity map (tool).
        envelope: The workspace's envelope mesh, or None where it has no solid one.
        placement: Its best base for the tasks, or None without tasks.
        cache: How the workspace and the map were found (:data:`mjws.study.cache.Status` each).
    """

    source: str
    robot: Robot
    workspace: Workspace
    dexterity: DexterityMap
    envelope: Envelope | None = None
    placement: Placement | None = None
    cache: dict[str, str] | None = None

    def record(self) -> dict[str, Any]:
        """The arm's JSON record (the keys are listed in ``docs/compare.md``)."""
        w, d = self.workspace.metrics(), self.dexterity.metrics()
        mass, mass_from = spec_mass(self.robot)
        out: dict[str, Any] = {
            "robot": self.robot.name,
            "source": self.source,
            "dof": self.robot.dof,
            "shoulder_reach_m": w["shoulder_reach_m"],
            "horizontal_reach_m": w["horizontal_reach_m"],
            "wrist_centre_reach_m": w["wrist_centre_reach_m"],
            "max_reach_m": w["max_reach_m"],
            "volume_continuum_m3": w["volume_continuum_m3"],
            "volume_continuum_err_m3": w["volume_continuum_err_m3"],
            "dexterous_volume_m3": d["dexterous_volume_m3"],
            "index_mean": d["index_mean"],
            "manipulability_max": d["manipulability_max"],
            "manipulability_length_m": d["manipulability_length_m"],
            "mass_kg": mass,
            "mass_from": mass_from,
            "claim": claim_match(self.robot.name, w),
            "placement": None,
            "cache": self.cache,
            "workspace": w,
            "dexterity": d,
        }
        if self.placement is not None:
            p = self.placement
            best = p.candidates[0] if p.candidates else {}
            out["placement"] = {
                "x": p.best["x"], "y": p.best["y"], "z": p.best["z"], "yaw_rad": p.best["yaw_rad"],
                "coverage": p.best["coverage"], "reached": p.best["reached"], "tasks": p.best["tasks"],
                "worst_manipulability": best.get("worst_manipulability"),
            }  # fmt: skip
        return out


def spec_mass(robot: Robot) -> tuple[float | None, str | None]:
    """The arm's mass [kg] where its spec gives it: the spec's total ``mass``, else the sum of the moving links'
    masses when every one has a ``mass`` (the base and fixed rows left out); ``(None, None)`` otherwise (mjws's
    density estimate is not a published mass). Returns the mass and where it comes from."""
    if robot.mass is not None:
        return float(robot.mass), "the spec's total mass"
    masses = [d.mass for j, d in zip(robot.joints, robot.dynamics, strict=True) if j.type != "fixed"]
    if masses and all(m is not None for m in masses):
        return float(sum(m for m in masses if m is not None)), "the sum of the spec's moving-link masses"
    return None, None


def claim_match(name: str, metrics: dict[str, Any]) -> dict[str, Any] | None:
    """The published reach of a bundled arm (:data:`mjws.study.claims.CLAIMS`) and the measured reaches it
    matches within :data:`MATCH_TOL` (keys of :data:`mjws.study.claims.REACHES`, nearest first); None without one.

    ``nearest`` is the closest measured reach whether or not it matches, with its difference ``delta_m``.
    """
    claim = CLAIMS.get(name)
    if claim is None:
        return None
    measured = {k: metrics[k] for k in REACHES if metrics.get(k) is not None}
    keys = sorted(measured, key=lambda k: (abs(measured[k] - claim.value_m), list(REACHES).index(k)))
    matches = [k for k in keys if abs(measured[k] - claim.value_m) <= MATCH_TOL * claim.value_m]
    nearest = keys[0] if keys else None
    return {
        "value_m": claim.value_m,
        "source": claim.who,
        "text": claim.text,
        "definition": claim.definition,
        "measured_same_way": claim.compare,
        "matches": matches,
        "matches_what": [REACHES[k] for k in matches],
        "nearest": nearest,
        "nearest_m": None if nearest is None else measured[nearest],
        "delta_m": None if nearest is None else measured[nearest] - claim.value_m,
    }
