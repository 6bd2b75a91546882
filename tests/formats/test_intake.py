"""URDF and MJCF files MuJoCo reads but a DH table must not take as they are, and valid ones it once refused.

Each bad file is one ``SpecError`` line naming the file and the joint (``mjws dh``: exit 2, one stderr line,
nothing on stdout, no ``MUJOCO_LOG.TXT``): ranges MuJoCo would silently drop (reversed, equal, NaN: the
joint became continuous), NaN or infinite origins, huge masses, couplings on the chain, a zero-length arm,
too many joints. Accepted: ``.URDF`` in capitals (meshes beside it), links without inertials (a placeholder
mass for MuJoCo's compile, with a warning, and no mass in the table), couplings and loops off the chain.
"""

from __future__ import annotations

import math
import struct
import warnings
from pathlib import Path

import numpy as np
import pytest

import mjws
from mjws.cli import main
from mjws.errors import MjwsWarning

_INERTIAL = (
    '<inertial><mass value="{m}"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
)


def urdf(n: int = 2, *, inertial: bool = True, origin: str = "0 0 0.1", mass: str = "1", limit: str = 'lower="-1" '
         'upper="1"', kind: str = "revolute", mimic: bool = False, link1: str = "") -> str:  # fmt: skip
    out = ['<?xml version="1.0"?>', '<robot name="arm">']
    for i in range(n + 1):
        out.append(f'<link name="l{i}">{link1 if i == 1 else ""}{_INERTIAL.format(m=mass) if inertial else ""}</link>')
    for i in range(n):
        o = origin if i == 0 else "0.3 0 0"
        mm = '<mimic joint="j0" multiplier="1"/>' if mimic and i == 1 else ""
        lim = (
            f"<limit {limit} effort='1' velocity='1'/>"
            if i == 0
            else '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
        )
        head = f'<joint name="j{i}" type="{kind if i == 0 else "revolute"}"><parent link="l{i}"/>'
        axis = f'<axis xyz="0 {i % 2} {1 - i % 2}"/>'
        out.append(f'{head}<child link="l{i + 1}"/><origin xyz="{o}"/>{axis}{lim}{mm}</joint>')
    return "\n".join([*out, "</robot>"])


def mjcf(range_attr: str) -> str:
    return (f'<mujoco><compiler angle="radian"/><worldbody><body name="b1"><joint name="shoulder" {range_attr}/><geom '
            'size="0.05" pos="0.3 0 0"/><body name="b2" pos="0.3 0 0"><joint name="elbow" axis="0 1 0" range="-1 1"/>'
            '<geom size="0.05"/></body></body></worldbody></mujoco>')  # fmt: skip


BAD = {
    "reversed.urdf": (
        urdf(limit='lower="1" upper="-1"'),
        r"joint 'j0': <limit lower=\"1\" upper=\"-1\"> is not a range",
    ),
    "equal.urdf": (urdf(limit='lower="0.5" upper="0.5"'), r"joint 'j0': <limit lower=\"0.5\" upper=\"0.5\"> is not"),
    "zero.urdf": (urdf(limit='lower="0" upper="0"'), r"joint 'j0': <limit lower=\"0\" upper=\"0\"> is not a range"),
    "nan.urdf": (urdf(limit='lower="nan" upper="1"'), r"joint 'j0': <limit lower=\"nan\" upper=\"1\">"),
    "upper_only.urdf": (urdf(limit='upper="-0.5"'), r"joint 'j0': <limit lower=\"0\" upper=\"-0.5\">"),
    "slide_reversed.urdf": (urdf(kind="prismatic", limit='lower="0.2" upper="0.1"'), r"joint 'j0': <limit lower"),
    "reversed.xml": (mjcf('range="1 -1"'), r"joint 'shoulder': range \[1, -1\] is not a range"),
    "nan.xml": (mjcf('range="nan 1"'), r"joint 'shoulder': range \[nan, 1\] is not a range"),
    "nan_origin.urdf": (urdf(origin="nan 0 0.1"), r"joint 'j0': <origin xyz=\"nan 0 0.1\"> is not finite"),
    "inf_origin.urdf": (urdf(origin="0 inf 0.1"), r"joint 'j0': <origin xyz=\"0 inf 0.1\"> is not finite"),
    "nan_pos.xml": (mjcf("").replace('pos="0.3 0 0">', 'pos="0.3 nan 0">'), r"body 'b2': pos is not finite"),
    "nan_mass.urdf": (urdf(mass="nan"), r"link 'l0': <mass value=\"nan\"> is not a mass"),
    "huge_mass.urdf": (urdf(mass="1e30"), r"joint 1: joint 'j0' moves 'l1': mass 1e\+30 kg is outside"),
    "mimic.urdf": (urdf(mimic=True), r"joint 'j1' is coupled to joint 'j0' \(a joint equality or URDF <mimic>"),
    "no_length.urdf": (urdf(origin="0 0 0").replace('xyz="0.3 0 0"', 'xyz="0 0 0"'), r"the arm has no length"),
    "rows200.urdf": (urdf(n=200), r"200 joints on the chain: more than the bound of 32 DH rows"),
}


@pytest.mark.parametrize("fname", sorted(BAD))
def test_bad_files_name_the_file_and_joint_in_one_line(fname: str, tmp_path: Path, capsys, monkeypatch) -> None:
    text, pattern = BAD[fname]
    path = tmp_path / fname
    path.write_text(text)
    with pytest.raises(mjws.SpecError, match=pattern) as info:
        mjws.load_robot(path)
    assert (
        str(info.value).startswith(f"{path}") and "limits =" not in str(info.value) and "key '" not in str(info.value)
    )
    monkeypatch.chdir(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # no numpy warning on the way (NaN, inf)
        assert main(["dh", str(path)]) == 2
    out = capsys.readouterr()
    assert out.out == "" and out.err.startswith(f"mjws: error: {path}") and out.err.count("\n") == 1, out
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


@pytest.mark.parametrize(
    ("text", "limits", "continuous"),
    [
        (urdf(kind="continuous", limit='lower="-1" upper="1"'), (-math.pi, math.pi), True),  # URDF ignores them
        (urdf(limit=""), (-math.pi, math.pi), True),  # a <limit> without lower and upper: no range
        (urdf(limit='lower="-0.5"'), (-0.5, 0.0), False),  # URDF's default upper is 0
        (urdf(limit='lower="-2" upper="2.5"'), (-2.0, 2.5), False),
    ],
)
def test_ranges_that_are_ranges_or_absent(tmp_path: Path, text: str, limits: tuple, continuous: bool) -> None:
    path = tmp_path / "ok.urdf"
    path.write_text(text)
    j = mjws.load_robot(path).joints[0]
    assert j.limits == pytest.approx(limits, abs=0) and j.continuous is continuous


def test_mjcf_unlimited_joints_stay_unlimited(tmp_path: Path) -> None:
    for attr in ("", 'range="-1 1" limited="false"', 'range="0 0"'):
        path = tmp_path / "ok.xml"
        path.write_text(mjcf(attr))
        assert mjws.load_robot(path).joints[0].continuous, attr


def test_a_kinematics_only_urdf_gets_placeholder_masses_and_says_so(tmp_path: Path) -> None:
    """Links without inertials: MuJoCo refuses the compile; mjws compiles with a placeholder, warns, and the
    table carries no mass for them (a link with a real inertial keeps its mass)."""
    path = tmp_path / "kin.urdf"
    path.write_text(urdf(inertial=False))
    with pytest.warns(MjwsWarning, match=r"kin\.urdf: 'l1', 'l2' have no mass or inertia: .* placeholder"):
        robot = mjws.load_robot(path)
    assert all(d.mass is None for d in robot.dynamics)
    reference = tmp_path / "ref.urdf"
    reference.write_text(urdf())
    q = np.random.default_rng(0).uniform(-1, 1, (100, 2))
    np.testing.assert_allclose(robot.fk_reference(q), mjws.load_robot(reference).fk_reference(q), atol=1e-12)
    mixed = tmp_path / "mixed.urdf"
    mixed.write_text(urdf(inertial=False).replace('<link name="l2">', '<link name="l2">' + _INERTIAL.format(m=2)))
    with pytest.warns(MjwsWarning, match=r"'l1' has no mass"):
        masses = [d.mass for d in mjws.load_robot(mixed).dynamics]
    assert masses == [None, 2.0]


def test_upper_case_suffix_is_read_with_meshes_beside_it(tmp_path: Path) -> None:
    """CAD exporters write ``.URDF``: MuJoCo picks its reader by the lower-case suffix, mjws reads the text
    and resolves a relative mesh beside the file (not in the working folder)."""
    (tmp_path / "meshes").mkdir()
    tri = [((0, 0, 0), (1, 0, 0), (0, 1, 0)), ((0, 0, 0), (0, 1, 0), (0, 0, 1)), ((0, 0, 0), (0, 0, 1), (1, 0, 0)),
           ((1, 0, 0), (0, 1, 0), (0, 0, 1))]  # fmt: skip
    with (tmp_path / "meshes" / "t.stl").open("wb") as fh:
        fh.write(b"\0" * 80 + struct.pack("<I", len(tri)))
        for t in tri:
            fh.write(
                struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *(0.1 * x for x in v)) for v in t) + b"\0\0"
            )
    mesh = '<collision><geometry><mesh filename="meshes/t.stl"/></geometry></collision>'
    path = tmp_path / "ARM.URDF"
    path.write_text(urdf(link1=mesh))
    robot = mjws.load_robot(path)
    lower = tmp_path / "arm.urdf"
    lower.write_text(urdf(link1=mesh))
    q = np.random.default_rng(1).uniform(-1, 1, (50, 2))
    np.testing.assert_array_equal(robot.fk_reference(q), mjws.load_robot(lower).fk_reference(q))
    assert robot.dynamics[0].mass == mjws.load_robot(lower).dynamics[0].mass == 1.0


def test_couplings_and_loops_off_the_chain_are_fine(tmp_path: Path) -> None:
    """A mimic on a joint past the tip, Menagerie's Panda fingers (joint equality) and xArm gripper (connect
    loops): the chain's joints are independent, so the table is extracted; on the chain it is refused."""
    path = tmp_path / "mimic.urdf"
    path.write_text(urdf(n=3, mimic=True).replace('<mimic joint="j0"', '<mimic joint="j2"'))
    with pytest.raises(mjws.SpecError, match="joint 'j1' is coupled to joint 'j2'"):
        mjws.load_robot(path)
    assert mjws.load_robot(path, tip="l1").dof == 1
    here = Path(__file__).parent / "menagerie"
    assert mjws.load_robot(here / "panda.xml", tip="hand").dof == 7
    assert mjws.load_robot(here / "xarm7.xml", tip="link_tcp").dof == 7
    loop = (here / "xarm7.xml").read_text().replace('body1="right_finger" body2="right_inner_knuckle"',
                                                     'body1="right_finger" body2="link3"')  # fmt: skip
    (tmp_path / "loop.xml").write_text(loop)
    with pytest.raises(mjws.SpecError, match="closed loop: connect constraint 'equality #0' between 'right_finger'"):
        mjws.load_robot(tmp_path / "loop.xml", tip="link_tcp")


def test_mujoco_warnings_go_to_one_line_and_no_log_file(tmp_path: Path, monkeypatch, capsys) -> None:
    """MuJoCo's own warnings (here: a NaN colour, which the table does not use): not on stdout (it would
    corrupt --json), not in a MUJOCO_LOG.TXT in the working folder (nor through a symlink planted there),
    but one ``mjws: warning:`` line naming the file."""
    monkeypatch.chdir(tmp_path)
    target = tmp_path / "elsewhere.txt"
    (tmp_path / "MUJOCO_LOG.TXT").symlink_to(target)
    path = tmp_path / "warn.xml"
    path.write_text(mjcf("").replace('<geom size="0.05"/>', '<geom size="0.05" rgba="nan 1 1 1"/>'))
    assert main(["dh", str(path)]) == 0
    out = capsys.readouterr()
    assert "WARNING" not in out.out and "NaN" not in out.out and not target.exists()
    (line,) = [x for x in out.err.splitlines() if "NaN" in x]
    assert line == f"mjws: warning: {path}: MuJoCo: XML contains a 'NaN'. Please check it carefully."
