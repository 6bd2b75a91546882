"""The paper's errata, shown by computation (see models/wam7/README.md and models/smokie/README.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mjws
from helpers import random_q, textbook_standard
from mjws.jit.streams import random_configurations
from mjws.kinematics.robot import Joint, Robot


def paper_printed_A(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """The A matrix as printed in the paper (Section IV.B), row 3 = [0, -sin(alpha), cos(alpha), d]."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, -sa, ca, d], [0, 0, 0, 1]])


def paper_matlab_TransMat(a: float, b: float, c: float, d: float) -> np.ndarray:
    """The MATLAB function of Section VI.D, transcribed: (a, alpha, d, theta) = (a, b, c, d)."""
    return np.array(
        [
            [math.cos(d), -math.sin(d) * math.cos(b), math.sin(d) * math.sin(b), a * math.cos(d)],
            [math.sin(d), math.cos(d) * math.cos(b), -math.cos(d) * math.sin(b), a * math.sin(d)],
            [0, math.sin(b), math.cos(b), c],
            [0, 0, 0, 1],
        ]
    )


@pytest.mark.parametrize("alpha", [math.pi / 2, -math.pi / 2, 0.3, 1.0])
def test_printed_matrix_is_not_a_rotation(alpha: float) -> None:
    A = paper_printed_A(0.1, alpha, 0.2, 0.7)
    R = A[:3, :3]
    if abs(math.sin(2 * alpha)) > 1e-12:
        # Columns 2 and 3 are not orthogonal: their dot product is -2 sin(alpha) cos(alpha).
        assert R[:, 1] @ R[:, 2] == pytest.approx(-math.sin(2 * alpha))
    else:
        # For the twists of both arms (±pi/2) the columns stay orthonormal but the matrix is a reflection.
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
        assert np.linalg.det(R) == pytest.approx(-1.0)


def test_matlab_transmat_is_standard_dh_and_mjws() -> None:
    rng = np.random.default_rng(0)
    for k in range(50):
        a, alpha, d, theta = rng.uniform(-2, 2, 4)
        M = paper_matlab_TransMat(a, alpha, d, theta)
        np.testing.assert_allclose(M, textbook_standard(a, alpha, d, theta), atol=1e-15)
        assert np.linalg.det(M[:3, :3]) == pytest.approx(1.0)
        if k < 10:  # mjws on the first ten rows: each row is a kernel of its own to compile (~1 s each)
            robot = Robot(name="row", convention="standard", joints=(Joint("revolute", a, alpha, d, 0, 0, (-3, 3), 0),))
            np.testing.assert_allclose(robot.fk(np.array([theta])), M, atol=1e-14)


# The MATLAB listing of Section VI.A and VI.B, transcribed.
MATLAB_A = [0, 0, -0.045, 0.045, 0, 0, 0]
MATLAB_ALPHA = [math.pi / 2, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, math.pi / 2, 0]
MATLAB_D = [0.0345, 0, 0.55, 0, 0.30, 0, 0.060]
MATLAB_LIMITS = {2: (-1.9, 1.9), 3: (-2.8, 2.8), 4: (-0.9, 3.14), 5: (-4.8, 1.3), 6: (-1.6, 1.6), 7: (-2.2, 2.2)}


def test_matlab_wam_parameters_disagree_with_table_2_exactly_where_documented() -> None:
    wam = mjws.load_robot("wam7")
    diffs = set()
    for i, j in enumerate(wam.joints, start=1):
        for key, matlab in (("a", MATLAB_A), ("alpha", MATLAB_ALPHA), ("d", MATLAB_D)):
            if getattr(j, key) != matlab[i - 1]:
                diffs.add(f"{key}{i}")
        if i in MATLAB_LIMITS and MATLAB_LIMITS[i] != j.limits:
            diffs.add(f"limits{i}")
    assert diffs == {"a3", "a4", "alpha1", "alpha2", "alpha3", "alpha4", "d1", "limits2", "limits4"}


def test_matlab_table_is_a_different_arm() -> None:
    """The MATLAB table is not a re-parametrisation of Table 2: the shoulder-to-flange distances differ."""
    wam = mjws.load_robot("wam7")
    joints = tuple(
        Joint("revolute", a, al, d, 0, 0, j.limits, j.home)
        for a, al, d, j in zip(MATLAB_A, MATLAB_ALPHA, MATLAB_D, wam.joints, strict=True)
    )
    matlab = Robot(name="matlab", convention="standard", joints=joints)
    q = random_q(wam, 1000, 1)
    r_paper = np.linalg.norm(wam.fk(q)[:, :3, 3] - wam.fk(q, frame=0)[:, :3, 3], axis=1)
    r_matlab = np.linalg.norm(matlab.fk(q)[:, :3, 3], axis=1)
    assert np.max(np.abs(r_paper - r_matlab)) > 0.01


def test_paper_plotted_the_wrist_centre_not_the_flange() -> None:
    """T = A1⋯A5 is the wrist centre: it does not move with q5, q6, q7, and the flange is d7 = 0.06 m beyond it."""
    wam = mjws.load_robot("wam7")
    q = random_q(wam, 2000, 2)
    wrist = wam.fk(q, frame=5)[:, :3, 3]
    q2 = q.copy()
    q2[:, 4:] = random_q(wam, 2000, 3)[:, 4:]
    np.testing.assert_allclose(wam.fk(q2, frame=5)[:, :3, 3], wrist, atol=1e-15)
    flange = wam.fk(q)
    np.testing.assert_allclose(flange[:, :3, 3], wrist + 0.06 * flange[:, :3, 2], atol=1e-15)


def max_reach_from_frame0(robot: mjws.Robot, frame: int | None = None) -> float:
    """Largest distance of ``frame``'s origin from DH frame 0: sampling, then a shrinking random local search."""
    rng = np.random.default_rng(0)
    lo, hi = robot.limits.T
    q = random_configurations(robot, 100_000, rng)
    origin = robot.fk(q[0], frame=0)[:3, 3]

    def reach(qs: np.ndarray) -> np.ndarray:
        return np.linalg.norm(robot.fk(qs, frame=frame)[:, :3, 3] - origin, axis=1)

    best = q[np.argsort(reach(q))[-16:]]
    step = 0.2
    for _ in range(150):
        cand = np.clip(best[:, None, :] + step * rng.standard_normal((16, 32, robot.dof)), lo, hi)
        pool = np.vstack([best, cand.reshape(-1, robot.dof)])
        r = reach(pool)
        best = pool[np.argsort(r)[-16:]]
        step *= 0.95
    return float(r.max())


def test_wam_reach_is_the_closed_form() -> None:
    # Shoulder-elbow and elbow-wrist segments aligned, then d7 along the same line.
    expected = math.hypot(0.55, 0.045) + math.hypot(0.3, 0.045) + 0.06  # 0.915194 m
    assert max_reach_from_frame0(mjws.load_robot("wam7")) == pytest.approx(expected, abs=1e-6)
    assert max_reach_from_frame0(mjws.load_robot("wam7"), frame=5) == pytest.approx(expected - 0.06, abs=1e-6)


def test_smokie_reach_is_not_85_cm() -> None:
    reach = max_reach_from_frame0(mjws.load_robot("smokie"))
    assert reach == pytest.approx(0.95965, abs=2e-5)
    assert reach - 0.85 > 0.1
