"""DH extraction from URDF and MJCF: round trips, MuJoCo as the oracle, degenerate axes, bad input.

Tolerance 1e-9 m / 1e-9 rad (the cross-check's): the common-normal construction is exact, so
what remains is rounding (~1e-15); a row perturbed by 1 µm inside the extraction is caught by
its own check (a negative control). ``fk_reference`` (plain numpy) is compared throughout, so that
no kernel is compiled per extracted table; ``Robot.fk`` agrees with it to 1e-12 (tests/test_fk.py).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

import mjws
from helpers import random_q, random_robot, random_robot_with_extras
from mjws.cli import main
from mjws.formats.extract import robot_from_file, robot_from_mjcf_text
from mjws.formats.mjcf import build_mjcf
from mjws.formats.urdf import build_urdf
from mjws.kinematics import dh_geometry
from mjws.kinematics.transforms import rotation_angle_between, xyz_rpy_to_transform
from mjws.spec.writer import spec_toml

BUNDLED = mjws.list_robots()
TOL = 1e-9
N = 10_000  # configurations: batched numpy fk, and one mj_kinematics call each (~0.1 s per 1e4)


@functools.cache
def _files(name: str, tmp: str) -> tuple[Path, Path]:
    robot = mjws.load_robot(name)
    xml, urdf = Path(tmp) / f"{name}.xml", Path(tmp) / f"{name}.urdf"
    xml.write_text(build_mjcf(robot))
    urdf.write_text(build_urdf(robot))
    return xml, urdf


def fk_error(a: mjws.Robot, b: mjws.Robot, q: np.ndarray) -> tuple[float, float]:
    Ta, Tb = a.fk_reference(q), b.fk_reference(q)
    return float(np.abs(Ta[:, :3, 3] - Tb[:, :3, 3]).max()), float(rotation_angle_between(Ta, Tb).max())


def mujoco_error(robot: mjws.Robot, path: Path, tip: str, q: np.ndarray) -> tuple[float, float]:
    """The extracted robot's tool against MuJoCo's own kinematics of the input file at the tip."""
    model = mujoco.MjModel.from_xml_path(str(path))  # both files compile as written (the URDF keeps its links)
    data = mujoco.MjData(model)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, tip)
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, tip)
    pos, rot = np.zeros((len(q), 3)), np.zeros((len(q), 9))
    for k in range(len(q)):
        data.qpos[:] = q[k]
        mujoco.mj_kinematics(model, data)
        if site >= 0:
            pos[k], rot[k] = data.site_xpos[site], data.site_xmat[site]
        else:
            pos[k], rot[k] = data.xpos[body], data.xmat[body]
    T = robot.fk_reference(q)
    return float(np.abs(pos - T[:, :3, 3]).max()), float(rotation_angle_between(rot.reshape(-1, 3, 3), T).max())


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("fmt", ["xml", "urdf"])
@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_round_trip(name: str, fmt: str, convention: str, tmp_path_factory) -> None:
    original = mjws.load_robot(name)
    xml, urdf = _files(name, str(tmp_path_factory.getbasetemp()))
    path, tip = (xml, "attachment_site") if fmt == "xml" else (urdf, "tool")
    robot = mjws.load_robot(path, tip=tip, convention=convention)  # type: ignore[arg-type]
    assert robot.convention == convention and robot.dof == original.dof
    assert all(j.direction == 1 for j in robot.joints)
    assert np.array_equal(robot.limits, original.limits)
    assert [robot.joints[i].continuous for i in robot.free] == [original.joints[i].continuous for i in original.free]
    q = random_q(original, N, 5)
    pos, rot = fk_error(robot, original, q)
    assert pos < TOL and rot < TOL, (pos, rot)
    pos, rot = mujoco_error(robot, path, tip, q)
    assert pos < TOL and rot < TOL, (pos, rot)


@pytest.mark.parametrize("name", ["wam7", "ur5e", "gen3"])
def test_masses_and_inertias_come_along(name: str, tmp_path_factory) -> None:
    """The extracted robot's own MJCF has the original's link masses, centres of mass and inertias."""
    original = mjws.load_robot(name)
    _, urdf = _files(name, str(tmp_path_factory.getbasetemp()))
    robot = mjws.load_robot(urdf, tip="tool", convention="modified")
    a, b = (mujoco.MjModel.from_xml_string(build_mjcf(r)) for r in (original, robot))
    da, db = mujoco.MjData(a), mujoco.MjData(b)
    mujoco.mj_kinematics(a, da)
    mujoco.mj_kinematics(b, db)
    for k in range(original.dof):
        ia, ib = a.body(f"link{k + 1}").id, b.body(f"link{k + 1}").id
        assert a.body_mass[ia] == pytest.approx(b.body_mass[ib], rel=1e-12)
        assert np.allclose(da.xipos[ia], db.xipos[ib], rtol=0, atol=1e-12)  # world, at q = 0
        Ia, Ib = (d.ximat[i].reshape(3, 3) @ np.diag(m.body_inertia[i]) @ d.ximat[i].reshape(3, 3).T
                  for m, d, i in ((a, da, ia), (b, db, ib)))  # fmt: skip
        assert np.allclose(Ia, Ib, rtol=1e-9, atol=1e-12)


def test_ur5e_table_is_recovered_as_ur_writes_it(tmp_path_factory) -> None:
    """A known answer: UR's standard table (parallel axes 2-4: d2 = d3 = 0, the offset in d4)."""
    original = mjws.load_robot("ur5e")
    _, urdf = _files("ur5e", str(tmp_path_factory.getbasetemp()))
    robot = mjws.load_robot(urdf, tip="tool")
    for a, b in zip(robot.joints, original.joints, strict=True):
        assert (a.a, a.alpha, a.d, a.offset) == pytest.approx((b.a, b.alpha, b.d, b.offset), abs=1e-14)
    assert np.allclose(robot.base, np.eye(4), atol=1e-15) and np.allclose(robot.tool, np.eye(4), atol=1e-15)


@pytest.mark.parametrize("seed", range(8))
def test_random_tables_round_trip(seed: int, tmp_path: Path) -> None:
    """Revolute and prismatic, locked, fixed, continuous and reversed joints, base and tool; both conventions in
    and out, through both formats."""
    make = random_robot if seed < 4 else random_robot_with_extras
    original = make(seed, convention=("standard", "modified")[seed % 2])
    q = random_q(original, N, seed)
    (tmp_path / "r.xml").write_text(build_mjcf(original))
    (tmp_path / "r.urdf").write_text(build_urdf(original))
    for path, tip in ((tmp_path / "r.xml", "attachment_site"), (tmp_path / "r.urdf", "tool")):
        for convention in ("standard", "modified"):
            robot = robot_from_file(path, tip=tip, convention=convention)  # type: ignore[arg-type]
            pos, rot = fk_error(robot, original, q)
            assert pos < TOL and rot < TOL, (path.name, convention, pos, rot)
    pos, rot = mujoco_error(robot, tmp_path / "r.urdf", "tool", q[:1000])
    assert pos < TOL and rot < TOL


def _arm(rows: list[tuple[str, float, float, float]], convention: str = "standard") -> mjws.Robot:
    """(type, a, alpha, d-or-theta) rows with nonzero offsets, a tilted base and a tool."""
    joints = []
    for k, (kind, a, alpha, x) in enumerate(rows):
        joints.append(
            mjws.Joint(
                type=kind,  # type: ignore[arg-type]
                a=a,
                alpha=alpha,
                d=x if kind == "revolute" else 0.0,
                theta=x if kind == "prismatic" else 0.0,
                offset=0.3 * (k + 1) if kind == "revolute" else 0.05,
                limits=(-2.5, 2.5) if kind == "revolute" else (-0.1, 0.3),
                home=0.0,
            )
        )
    base = xyz_rpy_to_transform([0.1, -0.2, 0.3], [0.2, -0.4, 0.7])
    tool = xyz_rpy_to_transform([0.01, 0.02, 0.1], [0.3, 0.2, 0.1])
    return mjws.Robot(name="arm", convention=convention, joints=tuple(joints), base=base, tool=tool)  # type: ignore[arg-type]


DEGENERATE = {
    # three parallel axes (planar), then a perpendicular one: d is not unique for rows 1-2
    "parallel": [("revolute", 0.4, 0.0, 0.1), ("revolute", 0.3, 0.0, 0.2), ("revolute", 0.2, math.pi / 2, 0.05),
                 ("revolute", 0.0, 0.0, 0.1)],
    # a spherical wrist: three axes through one point
    "intersecting": [("revolute", 0.3, math.pi / 2, 0.2), ("revolute", 0.0, -math.pi / 2, 0.0),
                     ("revolute", 0.0, math.pi / 2, 0.0), ("revolute", 0.0, 0.0, 0.1)],
    # a cylindrical pair (hinge then slide on the same line), and opposed coincident axes
    "coincident": [("revolute", 0.0, 0.0, 0.1), ("prismatic", 0.0, math.pi, 0.4), ("revolute", 0.2, 0.5, 0.0),
                   ("prismatic", 0.1, -math.pi / 2, -0.3)],
    "prismatic": [("prismatic", 0.1, math.pi / 2, 0.2), ("prismatic", 0.0, math.pi / 2, -0.7),
                  ("prismatic", 0.2, 0.0, 0.0), ("revolute", 0.0, 0.3, 0.1)],
}  # fmt: skip


@pytest.mark.parametrize("case", sorted(DEGENERATE))
@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_degenerate_axes(case: str, convention: str, tmp_path: Path) -> None:
    original = _arm(DEGENERATE[case], convention)
    (tmp_path / "arm.urdf").write_text(build_urdf(original))
    q = random_q(original, N, 7)
    for out in ("standard", "modified"):
        robot = robot_from_file(tmp_path / "arm.urdf", tip="tool", convention=out)  # type: ignore[arg-type]
        pos, rot = fk_error(robot, original, q)
        assert pos < TOL and rot < TOL, (out, pos, rot)
        j = robot.joints
        if case == "parallel":  # the normal through the previous foot: d = 0 where the axes are parallel
            # parallel pairs (k, k+1): axes 1-2-3 (a standard table), 1-2 and 3-4 (the rows read as modified);
            # d_k lies along axis k, between normals k-1 and k, in both conventions
            rows = (0, 1) if convention == "standard" else (0, 2)
            assert all(j[i].d == 0.0 for i in rows), [j[i].d for i in rows]
        if case == "intersecting":  # a = 0 between axes that meet
            rows = (1, 2) if out == "standard" else (2, 3)
            assert all(abs(j[i].a) < 1e-15 for i in rows), [j[i].a for i in rows]
        if case == "coincident":  # a = 0, alpha = pi between opposed coincident axes
            pair = 2 if convention == "standard" else 1  # the opposed pair: axes (pair, pair + 1)
            i = pair - 1 if out == "standard" else pair
            assert abs(j[i].a) < 1e-15 and abs(abs(j[i].alpha) - math.pi) < 1e-15, (j[i].a, j[i].alpha)


def test_the_extraction_checks_itself(monkeypatch, tmp_path: Path) -> None:
    """Negative control: a row moved by 1 µm inside the extraction is caught by its check against MuJoCo."""
    original = _arm(DEGENERATE["parallel"])
    (tmp_path / "arm.urdf").write_text(build_urdf(original))
    real = dh_geometry.rows_from_frames

    def wrong(frames, convention):
        rows = real(frames, convention)
        a, alpha, d, theta = rows[1]
        return [rows[0], (a + 1e-6, alpha, d, theta), *rows[2:]]

    monkeypatch.setattr("mjws.formats.extract.rows_from_frames", wrong)
    with pytest.raises(mjws.SpecError, match=r"arm.urdf: the extracted DH chain disagrees .* by 9\.\d+e-07 m"):
        robot_from_file(tmp_path / "arm.urdf", tip="tool")


BAD = {
    "branched.xml": (
        '<mujoco><worldbody><body name="b0"><joint name="j0"/><geom size=".1"/>'
        '<body name="left" pos="0 0 1"><joint name="jl" axis="1 0 0"/><geom size=".1"/></body>'
        '<body name="right" pos="0 1 0"><joint name="jr" axis="1 0 0"/><geom size=".1"/></body></body></worldbody>'
        "</mujoco>",
        r"branched tree: joint 'jr' \(body 'right'\) is not on the chain to body 'left'; choose the chain with tip",
    ),
    "loop.xml": (
        '<mujoco><worldbody><body name="b0"><joint name="j0"/><geom size=".1"/><body name="b1" pos="0 0 1">'
        '<joint name="j1" axis="1 0 0"/><geom size=".1"/></body></body></worldbody>'
        '<equality><connect name="close" body1="b1" body2="world" anchor="0 0 1"/></equality></mujoco>',
        r"closed loop: connect constraint 'close' between 'b1' and 'world'",
    ),
    "loop.urdf": (
        '<robot name="r"><link name="a"/><link name="b"/><link name="c"/>'
        '<joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>'
        '<joint name="j2" type="continuous"><parent link="c"/><child link="b"/></joint></robot>',
        r"MuJoCo cannot read it: .*multiple parents",
    ),
    "ball.xml": (
        '<mujoco><worldbody><body name="b0"><joint name="j0"/><geom size=".1"/><body name="b1" pos="0 0 1">'
        '<joint name="wrist" type="ball"/><geom size=".1"/></body></body></worldbody></mujoco>',
        r"joint 'wrist' \(body 'b1'\) is a ball joint",
    ),
    "free.xml": (
        '<mujoco><worldbody><body name="b0"><freejoint name="float"/><geom size=".1"/><body name="b1" pos="0 0 1">'
        '<joint name="j1"/><geom size=".1"/></body></body></worldbody></mujoco>',
        r"joint 'float' \(body 'b0'\) is a free joint",
    ),
    "zero_axis.urdf": (
        '<robot name="r"><link name="a"/><link name="b"><inertial><mass value="1"/><inertia ixx="1" iyy="1" '
        'izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link><joint name="elbow" type="continuous">'
        '<parent link="a"/><child link="b"/><axis xyz="0 0 0"/></joint></robot>',
        r"axis too small in joint; Element name 'elbow'",
    ),
    "unreadable.xml": ("<mujoco><worldbody><body", r"MuJoCo cannot read it: XML parse error"),
    "unlimited_slide.xml": (
        '<mujoco><worldbody><body name="b0"><joint name="rail" type="slide"/><geom size=".1"/></body>'
        "</worldbody></mujoco>",
        r"joint 'rail': a slide joint without a range",
    ),
}


@pytest.mark.parametrize("fname", sorted(BAD))
def test_bad_files_one_line_exit_2(fname: str, tmp_path: Path, capsys) -> None:
    text, pattern = BAD[fname]
    path = tmp_path / fname
    path.write_text(text)
    with pytest.raises(mjws.SpecError, match=pattern):
        mjws.load_robot(path)
    assert main(["dh", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"mjws: error: {path}: ") and err.count("\n") == 1 and "Traceback" not in err


def test_tip_selects_a_branch_and_bad_tips_are_named(tmp_path: Path) -> None:
    path = tmp_path / "branched.xml"
    path.write_text(BAD["branched.xml"][0])
    assert mjws.load_robot(path, tip="right").dof == 2
    with pytest.raises(mjws.SpecError, match=r"key 'tip': no body or site named 'hand'; bodies: b0, left, right"):
        mjws.load_robot(path, tip="hand")
    with pytest.raises(mjws.ArgumentError, match=r"tip and convention apply to a \.urdf or MJCF \.xml file only"):
        mjws.load_robot("wam7", tip="hand")
    assert main(["dh", "/nonexistent/arm.urdf"]) == 2


def test_default_tip_is_the_leaf_or_the_last_link(tmp_path_factory) -> None:
    """An mjws MJCF's leaf is link<n>; its URDF's last link carries two frame links, so it is link<n> too."""
    xml, urdf = _files("wam7", str(tmp_path_factory.getbasetemp()))
    for path in (xml, urdf):
        robot = mjws.load_robot(path)
        assert "chain to 'link7'" in robot.source


def test_dh_command_writes_a_spec_that_loads_back(tmp_path_factory, capsys) -> None:
    _, urdf = _files("gen3", str(tmp_path_factory.getbasetemp()))
    out = Path(tmp_path_factory.getbasetemp()) / "gen3_dh.toml"
    assert main(["dh", str(urdf), "--tip", "tool", "--convention", "modified", "-o", str(out)]) == 0
    extracted = mjws.load_robot(urdf, tip="tool", convention="modified")
    assert capsys.readouterr().out == extracted.describe() + "\n"
    back = mjws.load_robot(out)
    assert back.joints == extracted.joints and back.dynamics == extracted.dynamics  # rows bit for bit
    q = random_q(back, N, 9)
    pos, rot = fk_error(back, mjws.load_robot("gen3"), q)
    assert pos < TOL and rot < TOL
    assert main(["dh", "wam7", "--convention", "modified"]) == 0  # a spec: re-extracted from its own MJCF
    assert "wam7: 7-DOF, modified DH" in capsys.readouterr().out


@pytest.mark.parametrize("seed", range(4))
def test_spec_writer_round_trip(seed: int, tmp_path: Path) -> None:
    """Fixed rows, locked joints (written as fixed rows), continuous and reversed joints, dynamics."""
    original = random_robot_with_extras(seed)
    path = tmp_path / "r.toml"
    path.write_text(spec_toml(original))
    back = mjws.load_robot(path)
    q = random_q(original, 1000, seed)
    pos, rot = fk_error(back, original, q)
    assert pos < 1e-14 and rot < 1e-14
    plain = [j for i, j in enumerate(original.joints) if j.is_joint and i not in original.locked]
    assert [j for j in back.joints if j.is_joint] == plain


@pytest.mark.slow
def test_features_work_on_an_extracted_robot(tmp_path_factory) -> None:
    """The workspace and the dexterity map of an extracted robot equal the original's (same seed)."""
    from mjws.dexterity.sampling import dexterity_map

    original = mjws.load_robot("ur5e")
    _, urdf = _files("ur5e", str(tmp_path_factory.getbasetemp()))
    robot = dataclasses.replace(mjws.load_robot(urdf, tip="tool", convention="modified"), name="ur5e")
    assert np.abs(robot.fk(random_q(robot, 1000, 3)) - original.fk(random_q(robot, 1000, 3))).max() < TOL
    a, b = (mjws.sample_workspace(r, 1 << 18, seed=1, method="uniform") for r in (original, robot))
    assert a.volume_m3 == b.volume_m3 and np.allclose(a.bbox_min_m, b.bbox_min_m, atol=1e-9)
    assert a.horizontal_reach_m == pytest.approx(b.horizontal_reach_m, abs=1e-9)
    ma, mb = (dexterity_map(r, 1 << 16, seed=1) for r in (original, robot))
    assert ma.reachable_volume_m3() == pytest.approx(mb.reachable_volume_m3(), rel=0.02)


def test_missing_meshes_are_dropped(tmp_path: Path) -> None:
    """A ROS URDF names meshes by package:// paths: the chain and the explicit inertials are read without them."""
    original = _arm(DEGENERATE["intersecting"])
    text = build_urdf(original).replace('<sphere radius="', '<mesh filename="package://arm/x.stl" r="', 1)
    (tmp_path / "arm.urdf").write_text(text)
    robot = robot_from_file(tmp_path / "arm.urdf", tip="tool")
    pos, rot = fk_error(robot, original, random_q(original, 1000, 1))
    assert pos < TOL and rot < TOL
    assert robot.dynamics[0].mass == pytest.approx(
        mujoco.MjModel.from_xml_string(build_mjcf(original)).body("link1").mass[0]
    )


def test_mjcf_text_extraction_names_its_label() -> None:
    with pytest.raises(mjws.SpecError, match=r"^mine: MuJoCo cannot read it"):
        robot_from_mjcf_text("<mujoco><worldbody>", label="mine")
