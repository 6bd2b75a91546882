"""Vendor tables as written: direction, fixed rows, length expressions, continuous joints, quat/matrix
poses, keys that TOML moved into a table, and `mjws show` in the spec's own units and forms.

Each feature is checked against an independent statement of what it means (a hand rewrite of the
rows, a product of textbook matrices, MuJoCo's own model and rotation helpers), not against itself.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

import mjws
from helpers import random_q, random_robot_with_extras, textbook_standard
from mjws.cli import main

HEAD = 'name = "arm"\nconvention = "standard"\nlength_unit = "mm"\nangle_unit = "deg"\n'
TOL = 1e-12  # [m, rad]: both sides are the same float64 products up to rounding


def joint(**kw: object) -> str:
    body = "".join(f"{k} = {v!r}\n".replace("'", '"') for k, v in kw.items())
    return "\n[[joint]]\n" + body


def test_direction_minus_one_is_the_hand_rewrite(write_spec) -> None:
    """θ = -q + offset: the same arm as the row with q negated and its limits mirrored."""
    rows = joint(type="revolute", a=100, d=50, alpha=90, limits=[-90, 120], offset=10)
    rows += joint(type="prismatic", a=20, theta=30, alpha=-90, limits=[0, 200], offset=5)
    plain = mjws.load_robot(write_spec(HEAD + rows, "plain.toml"))
    flipped_rows = joint(type="revolute", a=100, d=50, alpha=90, limits=[-90, 120], offset=10, direction=-1)
    flipped_rows += joint(type="prismatic", a=20, theta=30, alpha=-90, limits=[0, 200], offset=5, direction=-1)
    flipped = mjws.load_robot(write_spec(HEAD + flipped_rows, "flipped.toml"))
    q = random_q(flipped, 500, 1)
    np.testing.assert_allclose(flipped.fk(q), plain.fk_reference(-q), rtol=0, atol=TOL)
    np.testing.assert_allclose(flipped.fk_reference(q), plain.fk_reference(-q), rtol=0, atol=TOL)
    assert not np.allclose(flipped.fk(q), plain.fk(q), atol=1e-3)  # control: the direction matters
    # MuJoCo: the joint axis is -z and the model agrees with fk.
    model = mjws.compile_model(flipped, scene=False)
    np.testing.assert_array_equal(model.jnt_axis, [[0, 0, -1], [0, 0, -1]])
    assert mjws.crosscheck(flipped, samples=2000, stepped_targets=2).passed


def test_fixed_rows_are_constant_textbook_matrices(write_spec) -> None:
    rows = joint(type="fixed", a=0, d=0, alpha=180)
    rows += joint(type="revolute", a=0, d="-(156.4+128.4)", alpha=90, limits="continuous")
    rows += joint(type="revolute", a=30, d=0, alpha=0, limits=[-100, 100], offset=180)
    rows += joint(type="fixed", a=0, d=107, alpha=0, theta=-45)
    robot = mjws.load_robot(write_spec(HEAD + rows))
    assert (robot.n_joints, robot.dof, robot.joint_names) == (4, 2, ("joint1", "joint2"))
    assert robot.joints[1].d == -0.2848  # "-(156.4+128.4)" mm, exactly the float literal
    for q in random_q(robot, 50, 2):
        expected = (
            textbook_standard(0, math.pi, 0, 0)
            @ textbook_standard(0, math.pi / 2, -0.2848, q[0])
            @ textbook_standard(0.03, 0, 0, q[1] + math.pi)
            @ textbook_standard(0, 0, 0.107, -math.pi / 4)
        )
        np.testing.assert_allclose(robot.fk(q), expected, rtol=0, atol=TOL)
        # Frames are numbered by rows, fixed ones included.
        np.testing.assert_allclose(robot.fk(q, frame=1), textbook_standard(0, math.pi, 0, 0), rtol=0, atol=TOL)
    model = mjws.compile_model(robot, scene=False)
    names = [model.body(b).name for b in range(model.nbody)]
    assert names == ["world", "base", "link1", "link2"]  # fixed rows have no body
    sites = {model.site(s).name for s in range(model.nsite)}
    assert sites == {"frame0", "frame1", "frame2", "frame3", "frame4", "attachment_site"}
    assert mjws.crosscheck(robot, samples=2000, stepped_targets=2).passed


def test_continuous_joints_are_unlimited_hinges_sampled_over_a_turn(write_spec) -> None:
    rows = joint(type="revolute", a=100, d=0, alpha=90, limits="continuous")
    rows += joint(type="revolute", a=100, d=0, alpha=0, limits=[-90, 90])
    robot = mjws.load_robot(write_spec(HEAD + rows))
    np.testing.assert_array_equal(robot.limits[0], [-math.pi, math.pi])
    model = mjws.compile_model(robot, scene=False)
    assert list(model.jnt_limited) == [0, 1]
    assert list(model.actuator_ctrllimited) == [0, 1]
    ws = mjws.sample_workspace(robot, 100_000, method="uniform")
    assert ws.bbox_min_m[0] < -0.19 and ws.bbox_max_m[0] > 0.19  # the whole turn is sampled


@pytest.mark.parametrize("seed", range(8))
def test_random_tables_with_every_feature_agree_with_mujoco(seed: int) -> None:
    robot = random_robot_with_extras(seed)
    report = mjws.crosscheck(robot, samples=2000, stepped_targets=0)
    assert report.passed, report.line()
    q = random_q(robot, 200, seed)
    np.testing.assert_allclose(robot.fk(q), robot.fk_reference(q), rtol=0, atol=TOL)


def test_base_as_quat_and_matrix_equals_rpy(write_spec) -> None:
    rows = joint(type="revolute", a=100, d=0, alpha=90, limits=[-90, 90])
    rpy = [10.0, -20.0, 30.0]
    quat = np.zeros(4)
    mujoco.mju_euler2Quat(quat, np.radians(rpy), "XYZ")  # MuJoCo's: extrinsic x, y, z = URDF rpy
    T_rpy = mjws.load_robot(write_spec(HEAD + f"[base]\nxyz = [1, 2, 3]\nrpy = {rpy}\n" + rows, "a.toml")).base
    scaled = (2.5 * quat).tolist()  # normalised on reading
    T_quat = mjws.load_robot(write_spec(HEAD + f"[base]\nxyz = [1, 2, 3]\nquat = {scaled}\n" + rows, "b.toml")).base
    np.testing.assert_allclose(T_quat, T_rpy, rtol=0, atol=TOL)
    M = T_rpy.copy()
    M[:3, 3] *= 1000.0  # matrix translation in length_unit (mm)
    text = "[" + ", ".join("[" + ", ".join(repr(float(v)) for v in row) + "]" for row in M) + "]"
    robot = mjws.load_robot(write_spec(HEAD + f"[base]\nmatrix = {text}\n" + rows, "c.toml"))
    np.testing.assert_allclose(robot.base, T_rpy, rtol=0, atol=TOL)
    assert robot.base[:3, 3].tolist() == pytest.approx([0.001, 0.002, 0.003], abs=1e-15)


@pytest.mark.parametrize(
    ("table", "pattern"),
    [
        ("[tool]\nquat = [0, 0, 0, 0]\n", r"key 'tool.quat': must be a non-zero quaternion"),
        ("[tool]\nquat = [1, 0, 0]\n", r"key 'tool.quat': must be a list of four numbers"),
        ("[tool]\nrpy = [0, 0, 0]\nquat = [1, 0, 0, 0]\n", r"key 'tool.quat': give rpy or quat, not both"),
        ("[tool]\nmatrix = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\nxyz = [0, 0, 1]\n",
         r"key 'tool.xyz': matrix holds the whole transform"),
        ("[tool]\nmatrix = [[1, 0, 0, 0], [0, 1.001, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n",
         r"key 'tool.matrix': rotation part is not a rotation"),
        ("[tool]\nmatrix = [[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n",
         r"key 'tool.matrix': rotation part is not a rotation .*det -1"),
        ("[tool]\nmatrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n", r"key 'tool.matrix': must be a 4x4"),
    ],
)  # fmt: skip
def test_bad_poses_name_the_key(write_spec, table: str, pattern: str) -> None:
    rows = joint(type="revolute", a=100, d=0, alpha=90, limits=[-90, 90])
    with pytest.raises(mjws.SpecError, match=pattern):
        mjws.load_robot(write_spec(HEAD + table + rows))


@pytest.mark.parametrize(
    ("rows", "pattern"),
    [
        (joint(type="fixed", a=0, d=0, alpha=0, limits=[0, 1]), r"joint 1, key 'limits': unknown key in a fixed"),
        (joint(type="fixed", a=0, alpha=0), r"joint 1, key 'd': missing"),
        (joint(type="revolute", a=0, d=0, alpha=0, limits=[-1, 1], direction=2), r"key 'direction': must be 1 or -1"),
        (joint(type="prismatic", a=0, theta=0, alpha=0, limits="continuous"), r"only a revolute joint can be"),
        (joint(type="revolute", a="1+", d=0, alpha=0, limits=[-1, 1]), r"joint 1, key 'a': not an expression"),
        (joint(type="fixed", a=0, d=0, alpha=0), r"at least one revolute or prismatic joint"),
    ],
)
def test_bad_vendor_rows_name_joint_and_key(write_spec, rows: str, pattern: str) -> None:
    with pytest.raises(mjws.SpecError, match=pattern):
        mjws.load_robot(write_spec(HEAD + rows))


def test_a_key_that_toml_moved_into_a_table_says_where_it_went(write_spec) -> None:
    text = 'convention = "standard"\nlength_unit = "m"\nangle_unit = "rad"\n[tool]\nxyz = [0, 0, 0.1]\nname = "arm"\n'
    text += joint(type="revolute", a=0.1, d=0, alpha=0, limits=[-1, 1])
    with pytest.raises(mjws.SpecError, match=r"key 'name': is inside \[tool\].*move it above the first table"):
        mjws.load_robot(write_spec(text))
    text = HEAD + joint(type="revolute", a=0.1, d=0, alpha=0, limits=[-1, 1]) + 'source = "datasheet"\n'
    with pytest.raises(mjws.SpecError, match=r"key 'source': is inside the last \[\[joint\]\] table \(joint 1\)"):
        mjws.load_robot(write_spec(text))


def test_show_prints_the_spec_units_and_forms(write_spec, capsys) -> None:
    text = HEAD + "[base]\nxyz = [0, 0, 346]\nquat = [0.7071067811865476, 0, 0, 0.7071067811865476]\n"
    text += "[tool]\nxyz = [0, 0, 100]\nrpy = [0, 90, 0]\n"
    text += joint(type="fixed", a=0, d=0, alpha=180)
    text += joint(type="revolute", a=0, d="-(156.4+128.4)", alpha=90, limits="continuous", direction=-1)
    assert main(["show", str(write_spec(text))]) == 0
    out = capsys.readouterr().out
    assert "base: xyz = [0, 0, 346] mm, quat = [0.707107, 0, 0, 0.707107] (w, x, y, z)" in out
    assert "tool: xyz = [0, 0, 100] mm, rpy = [0, 90, 0] deg" in out
    assert " 1 fixed             0       180         0         0         -" in out
    assert "-284.8" in out and "continuous" in out and "joint1, direction -1" in out


def test_extends_counts_joints_not_rows(write_spec) -> None:
    write_spec(
        HEAD
        + joint(type="fixed", a=0, d=100, alpha=0)
        + joint(type="revolute", a=100, d=0, alpha=0, limits=[-90, 90])
        + joint(type="revolute", a=100, d=0, alpha=0, limits=[-90, 90]),
        "parent.toml",
    )
    child = write_spec('name = "child"\nextends = "parent.toml"\n[lock]\njoint2 = 30\n', "child.toml")
    robot = mjws.load_robot(child)
    assert robot.locked == {2: pytest.approx(math.radians(30))} and robot.joint_names == ("joint1",)
