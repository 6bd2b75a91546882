"""``mjws reach`` on many poses (issue 21, item 10): IK in bounded batches whose answers do not depend on the
batching, progress reported, the rate printed.

Bit-for-bit equality is the check throughout: a target's restarts come from its own stream and its
iterations touch only its own rows, so splitting the targets (the CLI's batches, ``solve_ik``'s own, the
rounds of restarts) cannot change a single bit.
"""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest

import mjws
from helpers import random_q
from mjws.cli import main, reach
from mjws.dexterity import ik
from mjws.formats.poses import poses_to_transforms


@pytest.fixture(scope="module")
def targets() -> np.ndarray:
    """40 UR5e targets: reachable ones and, every fifth, one 3 m away (all 32 restarts run)."""
    robot = mjws.load_robot("ur5e")
    T = robot.fk(random_q(robot, 40, 8))
    T[::5, 0, 3] += 3.0
    return T


def _same(a: mjws.IKResult, b: mjws.IKResult) -> None:
    for name in ("q", "pos_err_m", "rot_err_rad", "success", "restarts"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_answers_do_not_depend_on_the_batches(targets: np.ndarray, monkeypatch) -> None:
    robot = mjws.load_robot("ur5e")
    whole = mjws.solve_ik(robot, targets)
    assert not whole.success[::5].any() and np.all(whole.restarts[::5] == 32) and whole.success.sum() >= 30
    parts = [mjws.solve_ik(robot, targets[a:b], index_offset=a) for a, b in ((0, 13), (13, 14), (14, 40))]
    _same(whole, mjws.IKResult(*(np.concatenate([getattr(p, k) for p in parts]) for k in
                                 ("q", "pos_err_m", "rot_err_rad", "success", "restarts"))))  # fmt: skip
    monkeypatch.setattr(ik, "CHUNK", 7)  # solve_ik's own batches
    _same(whole, mjws.solve_ik(robot, targets))
    monkeypatch.setattr(ik, "_ROUND_ROWS", 1)  # restarts one at a time, as a plain loop would
    _same(whole, mjws.solve_ik(robot, targets))
    single = mjws.solve_ik(robot, targets[3], index_offset=3)
    assert np.array_equal(single.q, whole.q[3]) and single.success == whole.success[3]


def test_progress_is_reported_per_batch(targets: np.ndarray, monkeypatch) -> None:
    monkeypatch.setattr(ik, "CHUNK", 16)
    seen: list[tuple[int, int]] = []
    mjws.solve_ik(mjws.load_robot("ur5e"), targets, progress=lambda done, total: seen.append((done, total)))
    assert seen == [(16, 40), (32, 40), (40, 40)]


def test_the_command_in_batches_gives_the_same_answers_and_its_rate(targets, tmp_path, capsys, monkeypatch) -> None:
    rows = np.hstack([targets[:, :3, 3], np.array([_quat(t) for t in targets])])
    path = tmp_path / "poses.npy"
    np.save(path, rows)
    assert main(["reach", "ur5e", str(path), "--json"]) == 1  # some are out of reach
    whole = json.loads(capsys.readouterr().out)
    monkeypatch.setattr(reach, "REACH_CHUNK", 6)
    assert main(["reach", "ur5e", str(path), "--json"]) == 1
    batched = json.loads(capsys.readouterr().out)
    assert batched["poses"] == whole["poses"] and len(whole["poses"]) == 40
    assert batched["poses_per_s"] > 0 and batched["seconds"] > 0
    assert main(["reach", "ur5e", str(path)]) == 1
    text = capsys.readouterr().out.splitlines()
    assert len(text) == 42 and text[-1].startswith(f"{sum(p['reachable'] for p in whole['poses'])} of 40 poses")
    assert text[-1].endswith("poses/s") and text[1].split()[0] == "1"


def _quat(T: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(T[:3, :3]).reshape(9))
    return q


def test_poses_to_transforms_is_mujocos_rotation() -> None:
    """The vectorised quaternion-to-matrix against MuJoCo's ``mju_quat2Mat``, row by row (1e-15: rounding)."""
    rng = np.random.default_rng(0)
    q = rng.normal(size=(500, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    T = poses_to_transforms(np.hstack([rng.normal(size=(500, 3)), q]))
    for k in range(500):
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, q[k])
        np.testing.assert_allclose(T[k, :3, :3], R.reshape(3, 3), rtol=0, atol=1e-15)
    assert np.array_equal(T[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (500, 1)))
