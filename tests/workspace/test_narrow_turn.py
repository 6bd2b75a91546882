"""A narrow first joint (issue 21, item 7): the partial-turn sweep costs what a wide one does, and its volume holds.

Before, a turn of ``Δ`` took ``⌈2π/Δ⌉`` angle cuts, each a block of kernel source and two floats per cell:
126 at 0.05 rad (minutes of compiling, 6 GB), 62832 at 1e-4 (no run possible). Now at most
:data:`~mjws.workspace.continuum.MAX_CUTS`: the kernel and its cells are the same for every span below
2π/8. Checked against closed forms (a spherical shell swept over 0.05 and 1e-4 rad: its share of the
full shell, within 0.5 % as the other closed forms) and against one cut per ``Δ`` (the old rule, exact
for every gap) on two real arms with joint 1 over 0.3 rad.
"""

from __future__ import annotations

import dataclasses
import math

import pytest

import mjws
from helpers import SHELL, shell
from mjws.workspace import continuum
from mjws.workspace.continuum import MAX_CUTS, cell_bytes, plan
from mjws.workspace.grid import grid_geometry
from mjws.workspace.kernel import workspace_source


@pytest.mark.parametrize("span", [0.5, 0.05, 1e-4, 1e-9])
def test_the_kernel_and_its_cells_do_not_grow_as_the_turn_narrows(span: float) -> None:
    wide, narrow = shell((0.0, 2 * math.pi / MAX_CUTS)), shell((0.1, 0.1 + span))
    plans = [plan(r, None, grid_geometry(r, 0.02)) for r in (wide, narrow)]
    assert [p.ncut for p in plans] == [MAX_CUTS, MAX_CUTS]
    assert cell_bytes(plans[0]) == cell_bytes(plans[1])
    pairs = zip((wide, narrow), plans, strict=True)
    sources = [workspace_source(r, None, "uniform", p.joint, p.mode, p.ncut) for r, p in pairs]
    assert sources[0] == sources[1]  # the limits are arguments: one kernel for every narrow span


def test_wide_turns_keep_one_cut_per_span() -> None:
    """Spans from 2π/8 up: the old rule, unchanged (the WAM's joint 1: 2 cuts; 160°: 3)."""
    for lo, hi, cuts in ((-2.6, 2.6, 2), (math.radians(-100), math.radians(60), 3), (0.0, 2 * math.pi / 7.5, 8)):
        r = shell((lo, hi))
        assert plan(r, None, grid_geometry(r, 0.02)).ncut == cuts


@pytest.mark.slow
@pytest.mark.parametrize("span", [0.05, 1e-4])
def test_a_narrow_shell_has_its_share_of_the_volume(span: float) -> None:
    exact = SHELL * span / (2 * math.pi)
    ws = mjws.sample_workspace(shell((0.1, 0.1 + span)), seed=0, voxel=0.02)
    assert ws.continuum_method == "sweep-revolute"
    assert ws.volume_continuum_m3 == pytest.approx(exact, rel=5e-3)  # measured: -0.03 % and -0.16 %
    assert ws.volume_continuum_err_m3 is not None and ws.volume_continuum_err_m3 < 0.01 * exact


@pytest.mark.slow
@pytest.mark.parametrize("name", ["wam7", "smokie"])
def test_capped_cuts_agree_with_one_cut_per_span(name: str, monkeypatch) -> None:
    """Joint 1 over 0.3 rad: 8 cuts against the old rule's 21 (every gap longer than Δ holds one); the same
    samples, so only the cuts differ (measured: WAM -0.05 %, Smokie 3e-8)."""
    robot = mjws.load_robot(name)
    j = robot.joints[robot.free[0]]
    rows = tuple(dataclasses.replace(x, limits=(0.0, 0.3), home=0.0) if x is j else x for x in robot.joints)
    capped = mjws.sample_workspace(dataclasses.replace(robot, joints=rows), seed=0)
    monkeypatch.setattr(continuum, "MAX_CUTS", 64)
    exact_cuts = mjws.sample_workspace(dataclasses.replace(robot, joints=rows), seed=0)  # a new Robot: new kernel
    assert capped.samples == exact_cuts.samples
    assert capped.volume_continuum_m3 == pytest.approx(exact_cuts.volume_continuum_m3, rel=2e-3)


def test_a_dexterity_map_of_a_turn_narrower_than_a_sector_uses_plain_voxels() -> None:
    """The sector fold ORs into each voxel the sectors whose centre lies in its window of width Δ: a window
    narrower than a sector could hold none and leave a reachable voxel empty. Plain voxels there."""
    from mjws.dexterity.layout import map_layout

    assert map_layout(shell((0.0, 2.0)), 0.05, None).kind == "sectors"
    assert map_layout(shell((0.1, 0.15)), 0.05, None).kind == "voxels"
    assert map_layout(shell((0.1, 0.1 + 1e-4)), 0.05, None).kind == "voxels"
