"""The outer and inner bounds of the tool point's workspace: containment of independent samples, the
margin's derivation, reachability of the inner mesh by IK, on closed forms and on every bundled arm."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mjws
from helpers import CASES, random_q
from mjws.workspace.bounds import INNER_REACH_VOXELS, missing_volume
from mjws.workspace.envelope import envelope_meshes


def _inside(env: mjws.Envelope, points: np.ndarray) -> np.ndarray:
    """trimesh's ray-parity containment (an independent test of the mesh, not of its field)."""
    return env.trimesh().contains(points)


def _independent_points(robot: mjws.Robot, n: int, seed: int) -> np.ndarray:
    """Tool positions by the plain-numpy reference chain at configurations of another generator."""
    return robot.fk_reference(random_q(robot, n, seed))[:, :3, 3]


def _reached_share(robot: mjws.Robot, env: mjws.Envelope, n: int, seed: int) -> float:
    """The share of points drawn uniformly inside ``env`` that position-only IK reaches within the inner
    bound's stated distance, half a voxel (most are reached exactly: IK's 1e-9 m)."""
    rng = np.random.default_rng(seed)
    lo, hi = env.vertices.min(axis=0), env.vertices.max(axis=0)
    cand = rng.uniform(lo, hi, (8 * n, 3))
    pts = cand[_inside(env, cand)][:n]
    assert len(pts) == n
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, 3] = pts
    res = mjws.solve_ik(robot, T, position_only=True, pos_tol=INNER_REACH_VOXELS * env.voxel_m, seed=seed)
    return float(np.mean(res.success))


def test_bounds_of_the_partial_shell() -> None:
    """Outer ⊇ every point of a second run (another seed) and of the reference FK; inner ⊆ the exact set,
    so its volume is below the exact one and the outer's above; the margin is ΔV / A as documented."""
    robot, exact, _ = CASES["partial shell"]
    ws = mjws.sample_workspace(robot, 2_000_000, voxel=0.04)
    outer, inner = ws.envelope("outer"), ws.envelope("inner")
    assert outer.watertight and inner.watertight and outer.shells == inner.shells == 1
    assert inner.volume_m3 < exact < outer.volume_m3
    best_area = float(ws.envelope("best", boundary_samples=0).trimesh().area)
    assert outer.margin_m == pytest.approx(missing_volume(ws) / best_area, rel=1e-9)
    second = mjws.sample_workspace(robot, 1_000_000, seed=7, voxel=0.04, points=50_000).points
    assert _inside(outer, second).all()
    assert _inside(outer, _independent_points(robot, 20_000, 11)).all()
    # The inner bound is at least one voxel deep inside the cover: the exact shell holds it (a point of the
    # inner mesh outside the exact set would be reached by nothing: checked by IK below).
    assert _reached_share(robot, inner, 1000, 5) >= 0.999


def test_inner_is_inside_the_exact_set() -> None:
    """The full shell's inner mesh lies between the exact radii 0.3 and 0.8 m (to the voxel), the outer
    mesh outside them."""
    robot, _, _ = CASES["full shell"]
    ws = mjws.sample_workspace(robot, 4_000_000, voxel=0.04)
    inner, outer = ws.envelope("inner"), ws.envelope("outer")
    r_in = np.linalg.norm(inner.vertices, axis=1)
    assert r_in.min() > 0.3 and r_in.max() < 0.8
    # The outer mesh: no vertex inside the exact shell's interior (0.3, 0.8) by more than rounding.
    r_out = np.linalg.norm(outer.vertices, axis=1)
    assert not ((r_out > 0.3 + 1e-9) & (r_out < 0.8 - 1e-9)).any()
    assert outer.margin_m >= 0.0 and math.isfinite(outer.margin_m)


def test_envelopes_made_together_are_those_made_alone(monkeypatch) -> None:
    """``envelope_meshes`` (the study's: the best surface made once for the best and outer bounds) gives each
    bound the very mesh ``envelope_mesh`` gives it alone, with the best surface's neighbour queries on one
    thread or two; a bound it cannot make is left out, where alone it is an error."""
    robot, _, _ = CASES["partial shell"]
    ws = mjws.sample_workspace(robot, 500_000, voxel=0.04)
    together = envelope_meshes(ws)
    assert list(together) == ["best", "outer", "inner"]
    for threads in ("1", "2"):
        monkeypatch.setenv("MJWS_NUM_THREADS", threads)
        for bound, env in together.items():
            alone = ws.envelope(bound)
            assert np.array_equal(alone.vertices, env.vertices) and np.array_equal(alone.faces, env.faces), bound
            assert (alone.volume_m3, alone.margin_m) == (env.volume_m3, env.margin_m)
    # The UR5e's cover of 2^15 samples at 4 cm is nowhere deep enough for an inner bound.
    thin = mjws.sample_workspace(mjws.load_robot("ur5e"), 1 << 15, voxel=0.04)
    made = envelope_meshes(thin)
    assert list(made) == ["best", "outer"]
    with pytest.raises(mjws.errors.ArgumentError, match="no inner bound"):
        envelope_meshes(thin, ("inner",), skip_failed=False)
    with pytest.raises(mjws.errors.ArgumentError, match="no inner bound"):
        thin.envelope("inner")
    assert np.array_equal(made["outer"].vertices, thin.envelope("outer").vertices)


@pytest.mark.slow
@pytest.mark.parametrize("name", mjws.list_robots())
def test_bounds_of_every_bundled_arm(name: str) -> None:
    """At cheap settings (5 cm, 2^21 samples): inner < best < outer; outer contains a second run's points
    and reference-FK points; points inside the inner mesh are reached by IK within half a voxel (≥ 99.9 %;
    the 6-DOF WAM's 4 cm inner mesh holds a 1 cm slit of unreachable points near its plane of symmetry)."""
    robot = mjws.load_robot(name)
    ws = mjws.sample_workspace(robot, 1 << 21, voxel=0.05)
    best, outer, inner = (ws.envelope(b) for b in ("best", "outer", "inner"))
    assert all(e.watertight and e.winding_consistent for e in (best, outer, inner))
    assert inner.volume_m3 < best.volume_m3 < outer.volume_m3
    second = mjws.sample_workspace(robot, 1 << 20, seed=3, voxel=0.05, points=30_000).points
    assert _inside(outer, second).all()
    assert _inside(outer, _independent_points(robot, 10_000, 13)).all()
    assert _reached_share(robot, inner, 1000, 2) >= 0.999


@pytest.mark.parametrize("near", [False, True])
def test_outer_bounds_cut_from_shared_distances_are_those_cut_alone(near: bool) -> None:
    """:class:`OuterDistances` made once in a wider box: the outer bound of a margin whose box fits in it (the same
    pad, a smaller one) and of one whose box does not (made alone then) equal, vertex for vertex, the bound made from
    its own distance transform; with the arm's centre distances too. (A slice one voxel off was caught.)"""
    from mjws.workspace.bounds import OuterDistances, bound_surface, outer_pad

    rng = np.random.default_rng(3)
    h = 0.05
    grid = np.zeros((14, 12, 10), dtype=np.uint32)
    grid[3:10, 2:9, 2:8] = rng.integers(0, 3, (7, 7, 6))  # a ragged blob with holes
    origin = np.array([-0.3, -0.2, 0.1])
    centres = rng.uniform(0.0, 1.5 * h, grid.shape).astype(np.float32) if near else None
    shared = OuterDistances(grid, outer_pad(0.0, h) + 2)
    margins = [0.0, 0.4 * h, 1.9 * h, 3.5 * h]  # the last: past the shared box
    assert [shared.at(outer_pad(m, h)) is None for m in margins] == [False, False, False, True]
    for m in margins:
        alone = bound_surface(grid, origin, h, "outer", m, near=centres)
        cut = bound_surface(grid, origin, h, "outer", m, near=centres, distances=shared)
        assert np.array_equal(alone.vertices, cut.vertices) and np.array_equal(alone.faces, cut.faces)
        assert len(alone.faces) > 100
