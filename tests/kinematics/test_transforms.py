"""URDF roll-pitch-yaw, quaternions and rotation angles against MuJoCo's own helpers.

MuJoCo is the independent reference: ``mju_euler2Quat`` (composes half-angle
quaternions), ``mju_quat2Mat`` and ``mju_mat2Quat`` share no code with
``mjws.kinematics.transforms``. Its ``seq`` convention (checked below, not assumed): uppercase
letters are extrinsic rotations about the fixed axes, applied in the order written, so
``"XYZ"`` with ``(roll, pitch, yaw)`` is URDF's ``R = Rz(yaw)·Ry(pitch)·Rx(roll)``;
lowercase is intrinsic (``"xyz"`` gives ``Rx·Ry·Rz``).

Tolerance 1e-12 throughout, except where stated: both sides are closed forms in float64
on O(1) entries, so they differ by a few ulp (~1e-16) from different operation orders
and libm sin/cos; 1e-12 leaves ~1e4 ulp of margin yet is ~1e9 times below the error of
any wrong convention (a swapped order, a sign, a transposed matrix is off by O(0.1)).
"""

from __future__ import annotations

import itertools
import math

import mujoco
import numpy as np
import pytest

from mjws.kinematics.transforms import matrix_to_quat, rotation_angle_between, rpy_to_matrix, xyz_rpy_to_transform

TOL = 1e-12
URDF_SEQ = "XYZ"  # extrinsic x, then y, then z: MuJoCo's name for URDF roll-pitch-yaw

PI = math.pi
HALF_PI = math.pi / 2
EDGE_RPY = [
    (0.0, 0.0, 0.0),
    (PI, 0.0, 0.0),
    (0.0, PI, 0.0),
    (0.0, 0.0, PI),
    (-PI, -PI, -PI),
    (PI - 1e-9, 0.3, -(PI - 1e-9)),
    (-(PI - 1e-12), -0.4, PI - 1e-12),
    (0.3, HALF_PI, -0.2),  # gimbal lock: roll and yaw act about the same axis
    (0.3, -HALF_PI, -0.2),
    (-2.0, HALF_PI - 1e-9, 1.0),
    (1.0, -(HALF_PI - 1e-9), 2.9),
    (PI, HALF_PI, PI),
    (1e-13, -1e-13, 1e-13),
]


def rx(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def ry(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rz(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' formula with ``1 − cos = 2 sin²(θ/2)``, exact to an ulp even for tiny angles."""
    u = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    K = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + 2.0 * math.sin(angle / 2) ** 2 * (K @ K)


def mj_euler_quat(angles, seq: str = URDF_SEQ) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_euler2Quat(q, np.asarray(angles, dtype=np.float64), seq)
    return q


def mj_quat_mat(q: np.ndarray) -> np.ndarray:
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(q, dtype=np.float64))
    return m.reshape(3, 3)


def mj_mat_quat(R: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, dtype=np.float64).ravel())
    return q


def quat_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Largest component difference up to sign (q and −q are the same rotation)."""
    return float(min(np.abs(a - b).max(), np.abs(a + b).max()))


def random_rpy(rng: np.random.Generator, n: int) -> np.ndarray:
    """Roll and yaw in [−π, π], pitch in [−π/2, π/2] (URDF's ranges), then the edge cases."""
    body = rng.uniform([-PI, -HALF_PI, -PI], [PI, HALF_PI, PI], size=(n, 3))
    return np.vstack([body, np.array(EDGE_RPY)])


def random_rotations(rng: np.random.Generator, n: int) -> list[np.ndarray]:
    """Uniform random rotations (normalised Gaussian quaternions, turned into matrices by MuJoCo)."""
    out = []
    for q in rng.normal(size=(n, 4)):
        out.append(mj_quat_mat(q / np.linalg.norm(q)))
    return out


def proper_signed_permutations() -> list[np.ndarray]:
    """The 24 rotations of the cube: entries 0 and ±1, so products with them are exact."""
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            P = np.zeros((3, 3))
            P[range(3), perm] = signs
            if np.linalg.det(P) > 0:
                out.append(P)
    assert len(out) == 24
    return out


def test_mujoco_seq_convention_is_what_this_file_assumes() -> None:
    rng = np.random.default_rng(101)
    for roll, pitch, yaw in random_rpy(rng, 200):
        hand = rz(yaw) @ ry(pitch) @ rx(roll)  # URDF, by definition
        np.testing.assert_allclose(mj_quat_mat(mj_euler_quat([roll, pitch, yaw], "XYZ")), hand, rtol=0, atol=TOL)
        # The same rotation as intrinsic z-y'-x'' with the angles reversed.
        np.testing.assert_allclose(mj_quat_mat(mj_euler_quat([yaw, pitch, roll], "zyx")), hand, rtol=0, atol=TOL)
        # Lowercase xyz is intrinsic: Rx·Ry·Rz, the other order.
        np.testing.assert_allclose(
            mj_quat_mat(mj_euler_quat([roll, pitch, yaw], "xyz")), rx(roll) @ ry(pitch) @ rz(yaw), rtol=0, atol=TOL
        )


def generic_rpy(rng: np.random.Generator, n: int) -> np.ndarray:
    """Angles of magnitude in [0.3, 1.2] rad: far from 0, ±π/2 and ±π, where orders of rotation do not commute."""
    return rng.uniform(0.3, 1.2, size=(n, 3)) * rng.choice([-1.0, 1.0], size=(n, 3))


def test_wrong_rotation_order_does_not_match_mujoco() -> None:
    # Negative control: the comparisons below would catch an implementation in the wrong order.
    rng = np.random.default_rng(102)
    for roll, pitch, yaw in generic_rpy(rng, 200):
        ref = mj_euler_quat([roll, pitch, yaw])
        assert quat_distance(matrix_to_quat(rpy_to_matrix([roll, pitch, yaw])), ref) <= TOL
        for wrong in (
            rx(roll) @ ry(pitch) @ rz(yaw),  # intrinsic x-y-z read as URDF
            rz(roll) @ ry(pitch) @ rx(yaw),  # angles swapped
            (rz(yaw) @ ry(pitch) @ rx(roll)).T,  # the inverse
        ):
            assert quat_distance(mj_mat_quat(wrong), ref) > 1e-3
            assert np.abs(wrong - rpy_to_matrix([roll, pitch, yaw])).max() > 1e-3


def test_rpy_to_matrix_matches_mujoco_and_the_elementary_rotations() -> None:
    rng = np.random.default_rng(103)
    for rpy in random_rpy(rng, 2000):
        R = rpy_to_matrix(rpy)
        np.testing.assert_allclose(R, mj_quat_mat(mj_euler_quat(rpy)), rtol=0, atol=TOL)
        np.testing.assert_allclose(R, rz(rpy[2]) @ ry(rpy[1]) @ rx(rpy[0]), rtol=0, atol=TOL)
        np.testing.assert_allclose(R @ R.T, np.eye(3), rtol=0, atol=TOL)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=TOL)


def test_rpy_quaternion_matches_mju_euler2quat() -> None:
    rng = np.random.default_rng(104)
    for rpy in random_rpy(rng, 2000):
        q = matrix_to_quat(rpy_to_matrix(rpy))
        assert quat_distance(q, mj_euler_quat(rpy)) <= TOL, rpy
        assert q[0] >= 0.0
        assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-15)  # normalised as its last step


def test_xyz_rpy_to_transform_matches_mujoco() -> None:
    rng = np.random.default_rng(105)
    rpys = random_rpy(rng, 500)
    for rpy, xyz in zip(rpys, rng.uniform(-2.0, 2.0, size=(len(rpys), 3)), strict=True):
        T = xyz_rpy_to_transform(xyz, rpy)
        assert T.shape == (4, 4)
        np.testing.assert_allclose(T[:3, :3], mj_quat_mat(mj_euler_quat(rpy)), rtol=0, atol=TOL)
        np.testing.assert_array_equal(T[:3, 3], xyz)  # copied, not computed
        np.testing.assert_array_equal(T[3], [0.0, 0.0, 0.0, 1.0])


def matrix_to_quat_cases(rng: np.random.Generator) -> list[np.ndarray]:
    cases = [np.eye(3), np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]), np.diag([-1.0, -1.0, 1.0])]
    cases += [rx(PI), ry(PI), rz(PI), rx(-PI), ry(-PI), rz(-PI)]  # sin(π) = 1.2e-16, not 0
    for axis in ([1, 1, 0], [1, 0, -1], [0, -1, 1], [1, 1, 1], [-1, 2, 3], *rng.normal(size=(20, 3))):
        for angle in (PI, PI - 1e-7, -(PI - 1e-12), HALF_PI, 1e-9, -1e-13):
            cases.append(axis_angle(np.asarray(axis, dtype=np.float64), angle))
    cases += proper_signed_permutations()
    cases += random_rotations(rng, 2000)
    cases += [rpy_to_matrix(rpy) for rpy in random_rpy(rng, 500)]
    return cases


def test_matrix_to_quat_matches_mju_mat2quat() -> None:
    rng = np.random.default_rng(106)
    for R in matrix_to_quat_cases(rng):
        q = matrix_to_quat(R)
        assert quat_distance(q, mj_mat_quat(R)) <= TOL, R
        assert q[0] >= 0.0
        assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-15)
        np.testing.assert_allclose(mj_quat_mat(q), R, rtol=0, atol=TOL)


@pytest.mark.parametrize("axis", range(3))
def test_half_turns_give_the_axis_quaternion(axis: int) -> None:
    R = -np.eye(3)
    R[axis, axis] = 1.0  # 180° about the axis, exactly
    expected = np.zeros(4)
    expected[1 + axis] = 1.0
    # Exact, not within a tolerance: the largest-diagonal branch takes sqrt(4) and divides by it.
    assert quat_distance(matrix_to_quat(R), expected) == 0.0
    assert quat_distance(mj_mat_quat(R), expected) == 0.0


def reference_angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    """Angle of ``Ra^T Rb`` from its MuJoCo quaternion: ``2·atan2(‖v‖, |w|)``, well conditioned at every angle."""
    q = mj_mat_quat(Ra.T @ Rb)
    return 2.0 * math.atan2(float(np.linalg.norm(q[1:])), abs(float(q[0])))


def test_rotation_angle_between_matches_the_quaternion_angle() -> None:
    rng = np.random.default_rng(107)
    rotations = random_rotations(rng, 400)
    angles = np.concatenate([rng.uniform(0.0, 3.0, 300), [0.0, 1e-12, 1e-9, 1e-6, 1e-3, 0.5, 1.0, 2.0, 3.0]])
    for Ra, angle in zip(itertools.cycle(rotations), angles, strict=False):
        Rb = Ra @ axis_angle(rng.normal(size=3), float(angle))
        got = float(rotation_angle_between(Ra, Rb))
        assert got == pytest.approx(reference_angle(Ra, Rb), rel=0, abs=TOL)
        assert got == pytest.approx(angle, rel=0, abs=TOL)
        # MuJoCo's quaternion difference as a third opinion: |subQuat(qb, qa)| is the angle of qa^-1 qb.
        v = np.zeros(3)
        mujoco.mju_subQuat(v, mj_mat_quat(Rb), mj_mat_quat(Ra))
        assert got == pytest.approx(float(np.linalg.norm(v)), rel=0, abs=TOL)
    # Symmetric, and batched over leading axes like the rest of the module.
    Ra, Rb = np.stack(rotations[:50]), np.stack(rotations[50:100])
    batch = rotation_angle_between(Ra, Rb)
    assert batch.shape == (50,)
    np.testing.assert_allclose(batch, rotation_angle_between(Rb, Ra), rtol=0, atol=TOL)
    np.testing.assert_allclose(batch, [reference_angle(a, b) for a, b in zip(Ra, Rb, strict=True)], rtol=0, atol=TOL)


@pytest.mark.parametrize("angle", [1e-12, 3e-11, 1e-9, 1e-6, 1e-4])
def test_rotation_angle_between_keeps_relative_precision_for_tiny_angles(angle: float) -> None:
    # Relative 1e-12 is only meaningful if the inputs carry the angle exactly: a cube rotation P
    # (entries 0, ±1) times a Rodrigues matrix is an exact product, and P − P·R is exact, so the
    # angle survives to ~1e-16 relative. (With a generic Ra, rounding Ra·R to float64 already
    # moves the angle by ~1e-16 rad, i.e. 1e-4 relative at 1e-12 rad.) acos of the trace would
    # give 0 here: 1 − θ²/2 rounds to 1 for θ < 1e-8.
    rng = np.random.default_rng(108)
    for P in proper_signed_permutations():
        R = axis_angle(rng.normal(size=3), angle)
        Rb = P @ R
        np.testing.assert_array_equal(P.T @ Rb, R)  # the product is exact, as claimed
        got = float(rotation_angle_between(P, Rb))
        assert got == pytest.approx(angle, rel=TOL, abs=0)
        assert got == pytest.approx(reference_angle(P, Rb), rel=TOL, abs=0)
        assert float(rotation_angle_between(Rb, P)) == pytest.approx(angle, rel=TOL, abs=0)
    assert float(rotation_angle_between(np.eye(3), np.eye(3))) == 0.0


@pytest.mark.parametrize("gap", [1e-4, 1e-6, 0.0])
def test_rotation_angle_between_near_a_half_turn(gap: float) -> None:
    # 2·asin(‖Ra − Rb‖_F/√8) alone is ill conditioned at π (asin has an infinite slope at 1: a few
    # ulp in its argument became ~√ulp ≈ 1e-8 rad at π); above π/2 the atan2 form is used, so the
    # requested angle comes back to the rounding of the product Ra·R (~1e-15 rad). Bound: 1e-12 rad.
    rng = np.random.default_rng(109)
    for Ra in random_rotations(rng, 200):
        Rb = Ra @ axis_angle(rng.normal(size=3), PI - gap)
        got = float(rotation_angle_between(Ra, Rb))
        assert got == pytest.approx(PI - gap, rel=0, abs=TOL)
        assert got == pytest.approx(reference_angle(Ra, Rb), rel=0, abs=TOL)


def test_rotation_angle_between_is_accurate_to_1e12_near_a_half_turn() -> None:
    # Above π/2 the angle comes from atan2(sin θ, cos θ) of Ra^T Rb, full absolute precision up to π
    # (the asin form alone was 2.3e-9 rad off at π − 1e-6 and 7.9e-8 at π).
    rng = np.random.default_rng(110)
    for gap in (1e-4, 1e-6, 1e-9, 0.0):
        for Ra in random_rotations(rng, 200):
            Rb = Ra @ axis_angle(rng.normal(size=3), PI - gap)
            assert float(rotation_angle_between(Ra, Rb)) == pytest.approx(reference_angle(Ra, Rb), rel=0, abs=TOL)


def test_branch_free_atan2_matches_numpy() -> None:
    """The dexterity kernel's vectorisable atan2 (mjws.jit.vecmath) against numpy's, to 1e-15 rad (a few ulp
    of π), over random ratios of every scale and the axes; a bin edge moves by no more than that."""
    import math

    import numba

    from mjws.jit.vecmath import ATAN_CONSTANTS, atan2_lines

    body = "\n".join("        " + line for line in atan2_lines("yy", "xx", "r"))
    src = (
        "\n".join(f"{k} = {v!r}" for k, v in ATAN_CONSTANTS.items())
        + "\ndef f(y, x, o):\n    for i in range(len(y)):\n        yy = y[i]\n        xx = x[i]\n"
        + body
        + "\n        o[i] = r\n"
    )
    ns: dict = {"math": math}
    exec(compile(src, "<atan2>", "exec"), ns)
    f = numba.njit(ns["f"])
    rng = np.random.default_rng(0)
    y = np.concatenate([rng.normal(size=200_000) * 10.0 ** rng.uniform(-8, 8, 200_000), [0.0, 1.0, -1.0, 0.0, 1.0]])
    x = np.concatenate([rng.normal(size=200_000), [1.0, 0.0, 0.0, -1.0, 1.0]])
    out = np.empty_like(y)
    f(y, x, out)
    np.testing.assert_allclose(out, np.arctan2(y, x), rtol=0, atol=1e-15)
    # Control: the comparison sees the coefficients — one of them off by 1e-6 shows.
    ns2: dict = {"math": math}
    exec(compile(src, "<atan2>", "exec"), ns2)
    ns2["AT_P0"] = ATAN_CONSTANTS["AT_P0"] * (1 + 1e-6)  # numba reads globals when it compiles
    g = numba.njit(ns2["f"])
    g(y, x, out)
    assert np.abs(out - np.arctan2(y, x)).max() > 1e-12
