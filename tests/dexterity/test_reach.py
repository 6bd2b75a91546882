"""Reach by its references: the shoulder, joint 1's axis, the wrist centre.

The reference points are checked against closed forms (where the axes of the WAM, UR5e, Panda,
iiwa 14 meet), the kernel's maxima against numpy over exactly the samples it drew, and the
largest reaches against the arms' geometry.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import mjws
from helpers import random_robot_with_extras
from mjws import Joint, Robot
from mjws.jit.streams import draw_configurations
from mjws.kinematics.references import references


@pytest.mark.parametrize(
    ("name", "shoulder", "wrist_frame"),
    [("wam7", (0, 0, 0.346), 4), ("wam6", (0, 0, 0.346), 4), ("ur5e", (0, 0, 0.1625), None),
     ("panda", (0, 0, 0.333), None), ("iiwa14", (0, 0, 0.36), 4), ("smokie", (0, 0, 0), None)],
)  # fmt: skip
def test_shoulder_and_wrist_of_bundled_arms(name: str, shoulder: tuple, wrist_frame: int | None) -> None:
    robot = mjws.load_robot(name)
    ref = references(robot)
    assert ref.shoulder_kind == "intersecting"
    q = np.random.default_rng(0).uniform(*robot.limits.T, (20, robot.dof))
    s = ref.shoulder(robot, q)
    # These shoulders sit on joint 1's (vertical) axis, so they do not move with joint 1.
    np.testing.assert_allclose(s, np.broadcast_to(shoulder, s.shape), rtol=0, atol=1e-12)
    assert ref.wrist_frame == wrist_frame


def test_wrist_centre_is_where_the_last_three_axes_meet() -> None:
    """WAM: joints 5–7 meet at DH frame 5's origin (the paper's plotted point)."""
    robot = mjws.load_robot("wam7")
    q = np.random.default_rng(1).uniform(*robot.limits.T, (50, robot.dof))
    np.testing.assert_allclose(references(robot).wrist(robot, q), robot.fk(q, frame=5)[:, :3, 3], atol=1e-12)
    assert references(mjws.load_robot("ur5e")).wrist(mjws.load_robot("ur5e"), q[:, :6]) is None  # offset wrist


def test_parallel_and_skew_first_axes() -> None:
    """SCARA-like (axes 1 and 2 vertical, 0.3 m apart): the foot of the perpendicular from joint 1's
    body origin (DH frame 0's origin, at z = 0) onto axis 2. Skew axes: the common normal's foot on axis 2."""
    rows = (
        Joint("revolute", a=0.3, alpha=0.0, d=0.2, theta=0.0, offset=0.0, limits=(-2.0, 2.0), home=0.0),
        Joint("revolute", a=0.25, alpha=0.0, d=0.0, theta=0.0, offset=0.0, limits=(-2.0, 2.0), home=0.0),
    )
    scara = Robot(name="scara", convention="standard", joints=rows)
    ref = references(scara)
    assert ref.shoulder_kind == "parallel"
    for q1 in (-1.0, 0.0, 0.7):
        expected = [0.3 * math.cos(q1), 0.3 * math.sin(q1), 0.0]
        np.testing.assert_allclose(ref.shoulder(scara, np.array([[q1, 0.0]]))[0], expected, atol=1e-12)
    skew_rows = (
        Joint("revolute", a=0.1, alpha=math.pi / 2, d=0.2, theta=0.0, offset=0.0, limits=(-2.0, 2.0), home=0.0),
        Joint("revolute", a=0.3, alpha=0.0, d=0.05, theta=0.0, offset=0.0, limits=(-2.0, 2.0), home=0.0),
    )
    skew = Robot(name="skew", convention="standard", joints=skew_rows)
    ref = references(skew)
    assert ref.shoulder_kind == "common normal"
    # Axis 1 is z0; axis 2 is z1 through o1 = (0.1, 0, 0.2) along -y at q1 = 0: the normal is x at z = 0.2.
    np.testing.assert_allclose(ref.shoulder(skew, np.zeros((1, 2)))[0], [0.1, 0.0, 0.2], atol=1e-12)


@pytest.mark.parametrize(
    ("name", "frame"), [("wam7", None), ("wam6", None), ("wam6", 5), ("ur5e", None), ("gen3", None), ("iiwa14", None)]
)
def test_kernel_reach_equals_numpy_over_the_same_samples(name: str, frame: int | None) -> None:
    """Over exactly the samples the kernel drew (wam6: a locked joint 1, and a truncated chain)."""
    robot = mjws.load_robot(name)
    n = 50_000
    ws = mjws.sample_workspace(robot, n, seed=4, method="uniform", frame=frame)
    q = draw_configurations(robot, 4, 0, n)
    ref = references(robot)
    p = robot.fk_reference(q, frame=frame)[:, :3, 3]
    s = ref.shoulder(robot, q)
    d = p - ref.axis_point

    def horizontal(d: np.ndarray) -> float:
        return float(np.sqrt((np.sum(d * d, axis=1) - (d @ ref.axis_dir) ** 2).max()))

    # 1e-12 m: the kernel's polynomial sin/cos and fused products against numpy's chain.
    assert ws.shoulder_reach_m == pytest.approx(float(np.linalg.norm(p - s, axis=1).max()), abs=1e-12)
    assert ws.horizontal_reach_m == pytest.approx(horizontal(d), abs=1e-12)
    w = ref.wrist(robot, q)
    if w is None:
        assert ws.wrist_centre_reach_m is None and ws.wrist_centre_horizontal_reach_m is None
    else:
        assert ws.wrist_centre_reach_m == pytest.approx(float(np.linalg.norm(w - s, axis=1).max()), abs=1e-12)
        assert ws.wrist_centre_horizontal_reach_m == pytest.approx(horizontal(w - ref.axis_point), abs=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_kernel_reach_on_random_tables_with_every_feature(seed: int) -> None:
    robot = random_robot_with_extras(seed)
    ws = mjws.sample_workspace(robot, 20_000, seed=seed, method="uniform")
    q = draw_configurations(robot, seed, 0, 20_000)
    ref = references(robot)
    p = robot.fk_reference(q)[:, :3, 3]
    assert ws.shoulder_reach_m == pytest.approx(
        float(np.linalg.norm(p - ref.shoulder(robot, q), axis=1).max()), abs=1e-12
    )


def test_wam_reaches_by_definition() -> None:
    """Closed forms: flange from the shoulder |upper arm| + |forearm| + d7; wrist centre without d7."""
    ws = mjws.sample_workspace(mjws.load_robot("wam7"), seed=0)
    upper, fore = math.hypot(0.55, 0.045), math.hypot(0.3, 0.045)
    assert upper + fore + 0.06 - 2e-3 < ws.shoulder_reach_m <= upper + fore + 0.06 + 1e-12
    assert ws.shoulder_reach_m == ws.max_reach_m  # the WAM's shoulder is DH frame 0's origin
    assert upper + fore - 2e-3 < ws.wrist_centre_reach_m <= upper + fore + 1e-12
    assert ws.horizontal_reach_m <= ws.shoulder_reach_m + 1e-12
    ur = mjws.sample_workspace(mjws.load_robot("ur5e"), seed=0)
    assert ur.max_reach_m > ur.shoulder_reach_m + 0.1  # UR's DH frame 0 is the floor, not the shoulder
