"""MuJoCo Menagerie's serial arms (kinematics-only excerpts in ``menagerie/``, see its README) through the extraction.

Three independent checks per arm: the DH lengths against sums of the file's body offsets worked out by hand
(below, exact decimals: tolerance 1e-12 m, rounding only); the extracted chain against MuJoCo's own kinematics
of the file at 500 seeded configurations (the oracle; 1e-9 m / rad, the extraction's tolerance); and
``mjws dh -o`` then ``mjws show`` of the written spec. The UR10e's ``range="-6.28319 6.28319"`` (±2π
rounded, 1.4e-5 rad wider than 4π) is accepted as written; the joint limits come out as the file states them.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

import mjws
from helpers import random_q
from mjws.cli import main
from mjws.jit.streams import draw_configurations
from mjws.kinematics.transforms import rotation_angle_between

HERE = Path(__file__).parent / "menagerie"

# |a| and |d| of each row [m], from the Menagerie files' body positions (the sums written out).
ARMS = {
    "ur10e": ("attachment_site", [0, 0.613, 0.571, 0, 0, 0], [0.181, 0, 0, 0.176 - 0.137 + 0.135, 0.12, 0.11655]),
    "ur5e": (None, [0, 0.425, 0.392, 0, 0, 0], [0.163, 0, 0, 0.138 - 0.131 + 0.127, 0.1, 0]),
    "panda": ("hand", [0, 0, 0.0825, 0.0825, 0, 0.088, 0], [0.333, 0, 0.316, 0, 0.384, 0, 0.107]),
    "iiwa14": ("attachment_site", [0] * 7, [0.1575 + 0.2025, 0, 0.2045 + 0.2155, 0, 0.1845 + 0.2155, 0, 0.081 + 0.045]),
    "gen3": ("pinch_site", [0] * 7, [0.15643 + 0.12838, 0.005375 + 0.006375, 2 * 0.21038, 2 * 0.006375,
                                     0.20843 + 0.10593, 2 * 0.00017505, 0.10593 + 0.061525]),
    "xarm7": ("link_tcp", [0, 0, 0.0525, 0.0775, 0, 0.076, 0], [0.12 + 0.267, 0, 0.293, 0, 0.3425, 0, 0.097 + 0.172]),
}  # fmt: skip
LIMITS = {  # the file's ranges, as written
    "ur10e": [(-6.28319, 6.28319)] * 2 + [(-3.1415, 3.1415)] + [(-6.28319, 6.28319)] * 3,
    "xarm7": [(-6.28319, 6.28319), (-2.059, 2.0944), (-6.28319, 6.28319), (-0.19198, 3.927), (-6.28319, 6.28319),
              (-1.69297, 3.14159), (-6.28319, 6.28319)],
}  # fmt: skip


def _extract(name: str) -> mjws.Robot:
    tip, _, _ = ARMS[name]
    return mjws.load_robot(HERE / f"{name}.xml", tip=tip)


def _mujoco_poses(path: Path, tip: str | None, robot: mjws.Robot, q: np.ndarray) -> np.ndarray:
    """The tip's poses by MuJoCo's own kinematics of the file (joints by name, the others at 0)."""
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    chain = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(model.njnt)][: robot.dof]
    adr = [model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in chain]
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, tip) if tip else -1
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, tip) if tip else model.nbody - 1
    out = np.tile(np.eye(4), (len(q), 1, 1))
    for k in range(len(q)):
        data.qpos[:] = 0.0
        data.qpos[adr] = q[k]
        mujoco.mj_kinematics(model, data)
        pos, mat = (data.site_xpos[site], data.site_xmat[site]) if site >= 0 else (data.xpos[body], data.xmat[body])
        out[k, :3, 3], out[k, :3, :3] = pos, mat.reshape(3, 3)
    return out


@pytest.mark.parametrize("name", sorted(ARMS))
def test_menagerie_arms_extract_to_their_dh_tables(name: str) -> None:
    tip, a, d = ARMS[name]
    robot = _extract(name)
    assert robot.dof == len(a) and robot.name == name
    np.testing.assert_allclose([abs(j.a) for j in robot.joints], a, rtol=0, atol=1e-12)
    np.testing.assert_allclose([abs(j.d) for j in robot.joints], d, rtol=0, atol=1e-12)
    if name in LIMITS:
        np.testing.assert_array_equal(robot.limits, LIMITS[name])
    q = random_q(robot, 500, 3)
    T, M = robot.fk_reference(q), _mujoco_poses(HERE / f"{name}.xml", tip, robot, q)
    assert np.abs(T[:, :3, 3] - M[:, :3, 3]).max() < 1e-9
    assert rotation_angle_between(T, M).max() < 1e-9


@pytest.mark.parametrize("name", sorted(ARMS))
def test_menagerie_arms_through_dh_and_show(name: str, tmp_path: Path, capsys) -> None:
    tip, _, _ = ARMS[name]
    spec = tmp_path / f"{name}.toml"
    assert main(["dh", str(HERE / f"{name}.xml"), *(["--tip", tip] if tip else []), "-o", str(spec)]) == 0
    out = capsys.readouterr()
    assert "0*pi" not in out.out and "e-1" not in out.out.split("reach bound")[0]  # no rounding noise printed
    assert main(["show", str(spec)]) == 0
    capsys.readouterr()
    back = mjws.load_robot(spec)
    q = random_q(back, 200, 4)
    np.testing.assert_allclose(back.fk_reference(q), _extract(name).fk_reference(q), rtol=0, atol=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(ARMS))
def test_menagerie_arms_short_workspace(name: str) -> None:
    """A short workspace (one compile per arm: ~45 s each on 2 cores, hence slow): the kernel's reach over
    exactly the samples it drew equals numpy's over the same configurations (1e-12 m)."""
    robot = _extract(name)
    n = 20_000
    ws = mjws.sample_workspace(robot, n, seed=4, method="uniform")
    p = robot.fk_reference(draw_configurations(robot, 4, 0, n))[:, :3, 3]
    assert ws.max_reach_m == pytest.approx(float(np.linalg.norm(p - robot.base[:3, 3], axis=1).max()), abs=1e-12)
    assert ws.volume_m3 > 0 and ws.max_reach_m <= robot.reach_bound()


def test_ranges_past_the_rounding_tolerance_name_the_file_and_joint(tmp_path: Path, capsys) -> None:
    """±6.3 rad is 0.03 rad over two turns each way, not rounding: one line naming the file and the joint, in
    the file's own terms (no TOML key suggested to an XML user)."""
    path = tmp_path / "ur10e_wide.xml"
    path.write_text((HERE / "ur10e.xml").read_text().replace('range="-6.28319 6.28319"', 'range="-6.3 6.3"'))
    with pytest.raises(mjws.SpecError, match=r"ur10e_wide\.xml: joint 'shoulder_pan_joint': range \[-6\.3, 6\.3\]"):
        mjws.load_robot(path)
    assert main(["dh", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err and "limits =" not in err and "continuous" in err, err
