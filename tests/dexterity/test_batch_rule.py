"""One pose (or configuration) in, one answer out: every batched function drops the batch axis for a single
input and keeps it (even of length 1 or 0) for a batch; bad poses and arguments are clear errors."""

from __future__ import annotations

import numpy as np
import pytest

import mjws
from mjws.dexterity.sampling import dexterity_map


@pytest.fixture(scope="module")
def ur5e() -> mjws.Robot:
    return mjws.load_robot("ur5e")


@pytest.fixture(scope="module")
def ur5e_map(ur5e: mjws.Robot) -> mjws.DexterityMap:
    return dexterity_map(ur5e, 20_000, seed=3)


def _q(robot: mjws.Robot, n: int | None) -> np.ndarray:
    q = np.random.default_rng(0).uniform(*robot.limits.T, (n or 1, robot.dof))
    return q[0] if n is None else q


@pytest.mark.parametrize("n", [None, 1, 3])
def test_fk_and_fk_reference(ur5e: mjws.Robot, n: int | None) -> None:
    q = _q(ur5e, n)
    lead = () if n is None else (n,)
    assert ur5e.fk(q).shape == (*lead, 4, 4) and ur5e.fk_reference(q).shape == (*lead, 4, 4)
    assert ur5e.fk(q, frame=2).shape == (*lead, 4, 4)


@pytest.mark.parametrize("n", [None, 1, 3])
def test_jacobian(ur5e: mjws.Robot, n: int | None) -> None:
    assert ur5e.jacobian(_q(ur5e, n)).shape == (*(() if n is None else (n,)), 6, ur5e.dof)


@pytest.mark.parametrize("n", [None, 1, 3, 0])
def test_solve_ik(ur5e: mjws.Robot, n: int | None) -> None:
    T = ur5e.fk(_q(ur5e, n)) if n != 0 else np.zeros((0, 4, 4))
    res = mjws.solve_ik(ur5e, T, restarts=1, max_iter=20)
    lead = () if n is None else (n,)
    assert res.q.shape == (*lead, ur5e.dof)
    for a in (res.pos_err_m, res.rot_err_rad, res.success, res.restarts):
        assert np.shape(a) == lead
    if n is None:
        float(res.pos_err_m), bool(res.success)  # scalars


@pytest.mark.parametrize("n", [None, 1, 3, 0])
def test_index_at_and_reached(ur5e: mjws.Robot, ur5e_map: mjws.DexterityMap, n: int | None) -> None:
    T = ur5e.fk(_q(ur5e, n)) if n != 0 else np.zeros((0, 4, 4))
    lead = () if n is None else (n,)
    idx, held = ur5e_map.index_at(T), ur5e_map.reached(T)
    assert idx.shape == lead and held.shape == lead and held.dtype == bool
    if n is None:
        assert float(idx) == ur5e_map.index_at(T[None])[0] and bool(held) == ur5e_map.reached(T[None])[0]


def test_bad_poses_are_argument_errors(ur5e: mjws.Robot, ur5e_map: mjws.DexterityMap) -> None:
    T = ur5e.fk(ur5e.home)
    nan = T.copy()
    nan[0, 3] = np.nan
    for f in (ur5e_map.index_at, ur5e_map.reached, lambda t: mjws.solve_ik(ur5e, t)):
        with pytest.raises(mjws.ArgumentError, match="T must be finite"):
            f(nan)
        with pytest.raises(
            mjws.ArgumentError, match=r"T must be a \(4, 4\) pose or \(N, 4, 4\) poses, got shape \(8, 2\)"
        ):
            f(np.ones((8, 2)))
        with pytest.raises(mjws.ArgumentError, match="rotation part must be a rotation"):
            f(np.diag([1.0, 1.0, -1.0, 1.0]))  # a reflection
        with pytest.raises(mjws.ArgumentTypeError, match="array of real numbers"):
            f(T.astype(complex))
    with pytest.raises(mjws.ArgumentError, match=r"margin must be a number of voxels in \[0, 100\], got -1"):
        ur5e_map.reached(T, margin=-1)
    with pytest.raises(mjws.ArgumentError, match="margin must be"):
        ur5e_map.reached(T, margin=float("nan"))
    with pytest.raises(mjws.ArgumentError, match=r"q0 must have shape \(6,\) or \(2, 6\) for 2 targets"):
        mjws.solve_ik(ur5e, np.stack([T, T]), q0=np.zeros((3, 6)))


@pytest.mark.parametrize("value", [123, 1.5, None, b"ur5e", ["ur5e"]])
def test_load_robot_of_a_non_path_is_an_argument_type_error(value: object) -> None:
    with pytest.raises(mjws.ArgumentTypeError, match="must be a bundled robot name or a file path"):
        mjws.load_robot(value)  # type: ignore[arg-type]
