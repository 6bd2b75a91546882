"""The whole arm's swept volume: closed forms (a capsule swept by a revolute joint and by a slide), MuJoCo
(random configurations' geom surface points all inside), the same seed giving the same bits."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
import trimesh

import mjws
from helpers import random_q
from mjws.formats.mjcf.scene import compile_model
from mjws.workspace.arm import CAP_VOXELS, arm_envelope, collision_geoms, mark_geoms
from mjws.workspace.bounds import bound_surface

H = 0.02
R = 0.05
# The mesh lies outside the swept solid (outer by construction) and at most this far out: a voxel is
# marked when its centre is within √3h/2 of a geom, so the cover reaches √3h past the solid; the outer
# field's level is √3·(h/2) past the cover, and its surface crosses a half-voxel cube: 3·(√3h/2) + h/2
# (the geoms' own distance, where it is tighter than the cover's, only brings it closer). Measured: +68 %
# (revolute) and +83 % (slide) over the exact solid, against the SLACK-grown solid's +181 % and +235 %.
SLACK = 1.5 * math.sqrt(3.0) * H + H / 2


def _sweep(pos: np.ndarray, axis: np.ndarray, half: float) -> trimesh.Trimesh:
    """One capsule (radius R, half-length ``half``) at the poses ``pos``, ``axis`` ``(N, 3)``: the outer mesh."""
    n = 64
    origin = np.full(3, -n / 2 * H)
    counts = np.zeros((n, n, n), dtype=np.uint32)
    near = np.full((n, n, n), CAP_VOXELS * H, dtype=np.float32)
    kind, radius, hl = np.array([0]), np.array([R]), np.array([half])
    delta = math.sqrt(3) * H / 2
    p, a = pos[:, None, :].copy(), axis[:, None, :].copy()
    mark_geoms(counts, near, origin, H, p, a, kind, radius, hl, delta, CAP_VOXELS * H)
    mesh = bound_surface(counts, origin, H, "outer", near=near)
    assert mesh.is_watertight
    return mesh


def _revolved(r: float, r1: float, r2: float) -> float:
    """The solid a capsule of radius ``r`` along ``ρ ∈ [r1, r2]`` sweeps turning about the z axis (Pappus:
    the stadium's rectangle and two half discs, centroids ``(r1 + r2)/2`` and ``r2 + 4r/3π``, ``r1 − 4r/3π``)."""
    return 2 * math.pi * r * (r2**2 - r1**2) + math.pi**2 * r**2 * (r1 + r2)


def _slid(r: float, length: float, travel: float) -> float:
    """A capsule of radius ``r`` and length ``length`` slid across its axis by ``travel``: the rectangle
    grown by a ball (Steiner: area·2r + perimeter·πr²/2 + 4πr³/3)."""
    return length * travel * 2 * r + 2 * (length + travel) * math.pi * r**2 / 2 + 4 * math.pi * r**3 / 3


def test_capsule_on_a_revolute_joint() -> None:
    """A radial capsule turned through a full turn (2048 steps: the chords sag 2 µm) sweeps a torus-like
    solid: the mesh holds its exact volume and every point drawn in it, and is at most SLACK larger."""
    t = 2 * math.pi * np.arange(2048) / 2048
    r1, r2 = 0.2, 0.5
    u = np.stack([np.cos(t), np.sin(t), np.zeros_like(t)], axis=1)
    mesh = _sweep(u * (r1 + r2) / 2, u, (r2 - r1) / 2)
    assert _revolved(R, r1, r2) < mesh.volume < _revolved(R + SLACK, r1, r2)
    rng = np.random.default_rng(0)
    p = rng.uniform(-0.6, 0.6, (20_000, 3))
    rho = np.hypot(p[:, 0], p[:, 1])
    solid = np.hypot(np.clip(rho, r1, r2) - rho, p[:, 2]) <= R
    assert mesh.contains(p[solid]).all()


def test_capsule_on_a_slide() -> None:
    """A capsule along x slid along y by 0.4 m sweeps a stadium solid (rectangle ⊕ ball)."""
    length, travel = 0.3, 0.4
    y = np.linspace(-travel / 2, travel / 2, 512)
    pos = np.stack([np.zeros_like(y), y, np.zeros_like(y)], axis=1)
    axis = np.tile([1.0, 0.0, 0.0], (len(y), 1))
    mesh = _sweep(pos, axis, length / 2)
    assert _slid(R, length, travel) < mesh.volume < _slid(R + SLACK, length, travel)


def _surface_points(model: mujoco.MjModel, data: mujoco.MjData, n: int, rng: np.random.Generator) -> np.ndarray:
    """Points on every collision geom's surface (side and caps), in the world frame MuJoCo computed."""
    gids, radius, half, kind = collision_geoms(model)
    out = []
    for g, r, hl, k in zip(gids, radius, half, kind, strict=True):
        a = rng.uniform(0, 2 * math.pi, n)
        side = np.stack([r * np.cos(a), r * np.sin(a), rng.uniform(-hl, hl, n)], axis=1)
        cap = rng.normal(size=(n, 3))
        cap *= r / np.linalg.norm(cap, axis=1, keepdims=True)
        if k == 0:  # capsule: hemispheres at ±hl
            cap[:, 2] += np.sign(cap[:, 2]) * hl
        else:  # cylinder: flat discs at ±hl
            rr = r * np.sqrt(rng.uniform(0, 1, n))
            cap = np.stack([rr * np.cos(a), rr * np.sin(a), np.where(rng.random(n) < 0.5, -hl, hl)], axis=1)
        local = np.concatenate([side, cap])
        out.append(data.geom_xpos[g] + local @ data.geom_xmat[g].reshape(3, 3).T)
    return np.concatenate(out)


@pytest.mark.slow
def test_arm_contains_mujoco_geoms_and_is_reproducible(monkeypatch) -> None:
    """UR5e at 5 cm: every collision geom's surface points at 100 random configurations of another
    generator (MuJoCo's kinematics) lie inside; one and two threads give the same bits."""
    robot = mjws.load_robot("ur5e")
    monkeypatch.setenv("MJWS_NUM_THREADS", "1")
    env = arm_envelope(robot, voxel=0.05, max_configs=1 << 13)
    monkeypatch.setenv("MJWS_NUM_THREADS", "2")
    again = arm_envelope(robot, voxel=0.05, max_configs=1 << 13)
    assert np.array_equal(env.vertices, again.vertices) and np.array_equal(env.faces, again.faces)
    assert env.of == "arm" and env.bound == "outer" and env.watertight and env.margin_m > 0
    model = compile_model(robot, scene=False)
    data = mujoco.MjData(model)
    qadr = [int(model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n)]) for n in robot.joint_names]
    rng = np.random.default_rng(4)
    pts = []
    for q in random_q(robot, 100, 21):
        data.qpos[qadr] = q
        mujoco.mj_kinematics(model, data)
        pts.append(_surface_points(model, data, 20, rng))
    assert env.trimesh().contains(np.concatenate(pts)).all()
    # The arm's envelope holds the tool point's: its volume is larger than the tool workspace's best mesh.
    ws = mjws.sample_workspace(robot, 1 << 21, voxel=0.05)
    assert env.volume_m3 > ws.envelope().volume_m3


@pytest.mark.parametrize("bad", [{"voxel": -1.0}, {"max_configs": 10}])
def test_arm_rejects_bad_arguments(bad: dict) -> None:
    with pytest.raises(mjws.ArgumentError):
        arm_envelope(mjws.load_robot("ur5e"), **bad)


def test_the_kernel_keeps_the_nearest_distance_and_counts_of_a_conditional_store() -> None:
    """``mark_geoms`` (branch-free: ``near = min(near, f32(dist))``, ``counts += dist <= δ``) against the definition
    in numpy: each voxel centre's exact distance to each geom of random poses, stored where it is below the float32
    ``near`` (converted then), counted where within δ, over every voxel (the kernel visits only each row's part near
    the geom's axis line). Capsules and cylinders, axes along a grid axis, a hair off the rows' axis (the rows'
    quadratic all but flat), across the rows and tilted, geoms partly outside the grid; the same bits."""
    rng = np.random.default_rng(5)
    n, h = 24, 0.02
    origin = np.full(3, -n / 2 * h)
    kind, radius, hl = np.array([0, 1, 0, 1]), np.array([0.03, 0.04, 0.02, 0.05]), np.array([0.06, 0.03, 0.0, 0.08])
    pos = rng.uniform(-0.26, 0.26, (12, 4, 3))
    axis = rng.normal(size=(12, 4, 3))
    axis[0] = [0.0, 0.0, 1.0]  # along the rows
    axis[1] = [1.0, 0.0, 0.0]
    axis[2] = [1e-9, -2e-9, 1.0]  # a hair off the rows
    axis[3] = [3e-5, 1e-5, -1.0]
    axis[4] = [0.6, 0.8, 0.0]  # across the rows
    axis /= np.linalg.norm(axis, axis=2, keepdims=True)
    delta, cap = math.sqrt(3) * h / 2, CAP_VOXELS * h
    counts = np.zeros((n, n, n), dtype=np.uint32)
    near = np.full((n, n, n), cap, dtype=np.float32)
    mark_geoms(counts, near, origin, h, pos, axis, kind, radius, hl, delta, cap)
    centres = origin + (np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), axis=-1) + 0.5) * h
    want_counts = np.zeros_like(counts)
    want_near = np.full_like(near, cap)
    for c in range(pos.shape[0]):
        for g in range(4):
            dx, dy, dz = (centres[..., a] - pos[c, g, a] for a in range(3))  # the kernel's order of operations
            t = dx * axis[c, g, 0] + dy * axis[c, g, 1] + dz * axis[c, g, 2]
            rho2 = np.maximum(dx * dx + dy * dy + dz * dz - t * t, 0.0)
            if kind[g] == 0:
                tc = np.clip(t, -hl[g], hl[g])
                dist = np.maximum(np.sqrt(rho2 + (t - tc) ** 2) - radius[g], 0.0)
            else:
                er, ea = np.maximum(np.sqrt(rho2) - radius[g], 0.0), np.maximum(np.abs(t) - hl[g], 0.0)
                dist = np.sqrt(er * er + ea * ea)
            lower = dist < want_near  # float64 against the float32 values, as the old store compared
            want_near[lower] = dist[lower]
            want_counts += dist <= delta
    assert np.array_equal(counts, want_counts) and counts.sum() > 1000
    assert np.array_equal(near.view(np.uint32), want_near.view(np.uint32)) and np.count_nonzero(near < cap) > 1000
