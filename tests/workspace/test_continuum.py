"""The continuum volume against exact volumes of closed-form workspaces, and across methods.

Closed forms (2 cm voxels, the default convergence rule): a spherical shell (yaw, pitch, a slide
from 0.3 to 0.8 m: 4/3·π·(0.8³ − 0.3³)), the same shell over a 160° yaw range (its share), a solid
torus tube (2π²·R·(r₂² − r₁²)), and boxes from three slides (the product of the ranges), one with
faces on round numbers, one without. Goal: within 0.5 %; the occupied-voxel volume beside it is
6–17 % high.
"""

from __future__ import annotations

import dataclasses
import math

import pytest

import mjws
from helpers import CASES, FULL, SHELL, shell


@pytest.mark.slow
@pytest.mark.parametrize("case", list(CASES))
def test_continuum_volume_of_closed_forms(case: str) -> None:
    robot, exact, method = CASES[case]
    ws = mjws.sample_workspace(robot, seed=0, voxel=0.02)
    assert ws.continuum_method == method
    assert ws.volume_continuum_m3 == pytest.approx(exact, rel=5e-3)
    assert ws.volume_continuum_err_m3 is not None and ws.volume_continuum_err_m3 < 0.01 * exact
    assert abs(ws.volume_continuum_m3 - exact) <= ws.volume_continuum_err_m3 + 1e-3 * exact
    # The voxel cover's volume is a different quantity (and the reason for this one).
    assert ws.volume_m3 >= exact


@pytest.mark.slow
def test_continuum_volume_does_not_depend_on_the_voxel() -> None:
    """The shell at 4, 2 and 1 cm: the voxel volume moves by ~10 %, the continuum volume within 0.5 %."""
    robot = shell(FULL)
    results = {v: mjws.sample_workspace(robot, seed=1, voxel=v) for v in (0.04, 0.02, 0.01)}
    voxel = [r.volume_m3 / SHELL - 1 for r in results.values()]
    assert voxel[0] > voxel[1] > voxel[2] > 0.02 and voxel[0] > 0.1
    for r in results.values():
        assert r.volume_continuum_m3 == pytest.approx(SHELL, rel=5e-3)


@pytest.mark.slow
def test_a_partial_turn_of_almost_a_full_circle_matches_the_revolution() -> None:
    """Two code paths on a real arm: the Smokie's joint 1 at ±180° (a solid of revolution) and at
    ±179.9999° (swept with angle bins and extremes) must give the same volume within their errors."""
    smokie = mjws.load_robot("smokie")
    j = smokie.joints[0]
    almost = dataclasses.replace(
        smokie, joints=(dataclasses.replace(j, limits=(-3.14159, 3.14159)), *smokie.joints[1:])
    )
    full = mjws.sample_workspace(smokie, seed=2)
    part = mjws.sample_workspace(almost, seed=2)
    assert (full.continuum_method, part.continuum_method) == ("revolution", "sweep-revolute")
    tol = full.volume_continuum_err_m3 + part.volume_continuum_err_m3
    assert abs(full.volume_continuum_m3 - part.volume_continuum_m3) <= tol
    assert full.volume_continuum_m3 < full.volume_m3  # the cover counts boundary voxels whole


def test_a_frame_before_the_sweep_joint_has_no_volume() -> None:
    ws = mjws.sample_workspace(mjws.load_robot("wam7"), 10_000, frame=0)
    assert (ws.continuum_method, ws.volume_continuum_m3) == ("none", 0.0)


def test_diamond_angles_order_like_angles_and_turn_back_exactly() -> None:
    """A partial turn's angles are recorded as diamond angles (mjws.jit.vecmath.pseudo_angle_lines, one division
    instead of atan2): strictly increasing with the angle in [0, 2π) over 2e5 random directions, the axes and
    the diagonals, so a cell's extremes are the angles' extremes; turned back (continuum.angle_of_pseudo)
    within 1e-14 rad (a few ulp of 2π) of numpy's arctan2; never-reached cells (±inf) stay ±inf."""
    import numpy as np

    from mjws.jit.vecmath import pseudo_angle_lines
    from mjws.workspace.continuum import angle_of_pseudo

    body = "\n".join("    " + ln for ln in pseudo_angle_lines("x", "y", "p"))
    ns: dict = {}
    exec(f"def diamond(x, y):\n{body}\n    return p\n", ns)
    rng = np.random.default_rng(0)
    t = np.concatenate([rng.uniform(-4.0, 4.0, 200_000), np.arange(8) * math.pi / 4])
    r = rng.uniform(1e-3, 2.0, t.size)
    x, y = r * np.cos(t), r * np.sin(t)
    x[-8:] = [1.0, 1.0, 0.0, -1.0, -1.0, -1.0, 0.0, 1.0]  # the axes and diagonals exactly
    y[-8:] = [0.0, 1.0, 1.0, 1.0, 0.0, -1.0, -1.0, -1.0]
    p = np.array([ns["diamond"](float(a), float(b)) for a, b in zip(x, y, strict=True)])
    angle = np.arctan2(y, x) % (2 * math.pi)
    order = np.argsort(angle, kind="stable")
    assert np.all(np.diff(p[order]) >= 0.0) and np.all((p >= 0.0) & (p < 4.0))
    assert np.all(np.diff(p[order])[np.diff(angle[order]) > 1e-12] > 0.0)  # strictly, where the angles differ
    np.testing.assert_allclose(angle_of_pseudo(p), angle, rtol=0, atol=1e-14)
    assert list(angle_of_pseudo(np.array([np.inf, -np.inf]))) == [np.inf, -np.inf]
