"""Spec files: every error names file, joint and key; units convert exactly."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import mjws
from mjws import SpecError

HEADER = """
name = "arm"
convention = "standard"
length_unit = "m"
angle_unit = "rad"
"""

JOINT = """
[[joint]]
type = "revolute"
a = 0.1
d = 0.2
alpha = "pi/2"
limits = [-1.0, 1.0]
"""


def load_text(write_spec, text: str) -> mjws.Robot:
    return mjws.load_robot(write_spec(text))


def test_minimal_spec_loads(write_spec) -> None:
    robot = load_text(write_spec, HEADER + JOINT + JOINT)
    assert robot.dof == 2
    assert robot.joints[0].alpha == math.pi / 2
    np.testing.assert_array_equal(robot.limits, [[-1, 1], [-1, 1]])


@pytest.mark.parametrize(
    ("edit", "pattern"),
    [
        (lambda t: t.replace('alpha = "pi/2"', 'alpha = "pi/2"\ncolour = 1', 1), r"joint 1, key 'colour': unknown key"),
        (lambda t: t + "\nfoo = 1\n", r"key 'foo': unknown key"),
        (lambda t: t.replace("a = 0.1\n", "", 1), r"joint 1, key 'a': missing"),
        (lambda t: t.replace('type = "revolute"\n', "", 1), r"joint 1, key 'type': missing"),
        (
            lambda t: t.replace('type = "revolute"', 'type = "helical"', 1),
            r"joint 1, key 'type': must be 'revolute', 'prismatic' or 'fixed'",
        ),
        (lambda t: t.replace("a = 0.1", "a = nan", 1), r"joint 1, key 'a': must be finite"),
        (lambda t: t.replace("d = 0.2", "d = inf", 1), r"joint 1, key 'd': must be finite"),
        (lambda t: t.replace("a = 0.1", "a = [0.1]", 1), r"joint 1, key 'a': must be a number or an expression"),
        (lambda t: t.replace("a = 0.1", 'a = "0.1m"', 1), r"joint 1, key 'a': not an expression"),
        (lambda t: t.replace("a = 0.1", "a = true", 1), r"joint 1, key 'a': must be a number, got a boolean"),
        (lambda t: t.replace("[-1.0, 1.0]", "[1.0, -1.0]", 1), r"joint 1, key 'limits': min must be below max"),
        (lambda t: t.replace("[-1.0, 1.0]", "[1.0, 1.0]", 1), r"joint 1, key 'limits': min must be below max"),
        (lambda t: t.replace("[-1.0, 1.0]", "[-1.0]", 1), r"joint 1, key 'limits': must be a list \[min, max\]"),
        (lambda t: t.replace("[-1.0, 1.0]", '"wide"', 1), r"joint 1, key 'limits': must be a list"),
        (lambda t: t.replace('"pi/2"', '"pi/"', 1), r"joint 1, key 'alpha': not an expression"),
        (lambda t: t.replace('"pi/2"', "\"__import__('os')\"", 1), r"joint 1, key 'alpha': not an expression"),
        (
            lambda t: t.replace('length_unit = "m"', 'length_unit = "inch"'),
            r"key 'length_unit': must be one of m, cm, mm",
        ),
        (
            lambda t: t.replace('angle_unit = "rad"', 'angle_unit = "grad"'),
            r"key 'angle_unit': must be one of rad, deg",
        ),
        (lambda t: t.replace('convention = "standard"', 'convention = "craig"'), r"key 'convention': must be"),
        (lambda t: t.replace('name = "arm"', 'name = "a<b>"'), r"key 'name': name must match"),
        (lambda t: t.replace('name = "arm"\n', ""), r"key 'name': missing"),
        (lambda t: t + "\n[base]\nxyz = [0, 0]\n", r"key 'base.xyz': must be a list of three"),
        (lambda t: t + "\n[tool]\nscale = 1\n", r"key 'scale': unknown key in \[tool\]"),
        (
            lambda t: t + '\n[[joint]]\ntype = "prismatic"\na = 0\nalpha = 0\nd = 0.1\ntheta = 0\nlimits = [0, 1]\n',
            r"joint 3, key 'd': a prismatic joint has no 'd'",
        ),
        (lambda t: t.replace("d = 0.2", "d = 0.2\ntheta = 0.1", 1), r"joint 1, key 'theta': a revolute joint has no"),
        (
            lambda t: t.replace("[-1.0, 1.0]", "[-1.0, 1.0]\nhome = 2.0", 1),
            r"joint 1, key 'home': .* outside the limits",
        ),
        (lambda t: t.replace("a = 0.1", "a = 0.1 0.2", 1), r"not valid TOML"),
    ],
)
def test_spec_errors_name_file_joint_key(write_spec, edit, pattern: str) -> None:
    path = write_spec(edit(HEADER + JOINT + JOINT))
    with pytest.raises(SpecError, match=re.escape(str(path)) + ".*" + pattern):
        mjws.load_robot(path)


def test_no_joints(write_spec) -> None:
    with pytest.raises(SpecError, match=r"key 'joint': missing"):
        load_text(write_spec, HEADER)
    with pytest.raises(SpecError, match=r"key 'joint': needs at least one"):
        load_text(write_spec, HEADER + "joint = []\n")


def test_pi_in_degree_spec_is_refused(write_spec) -> None:
    text = (HEADER + JOINT).replace('angle_unit = "rad"', 'angle_unit = "deg"').replace("[-1.0, 1.0]", "[-90, 90]")
    with pytest.raises(SpecError, match=r"joint 1, key 'alpha': 'pi/2' uses pi but angle_unit is 'deg'"):
        load_text(write_spec, text)


def test_missing_file_and_unknown_name(tmp_path) -> None:
    with pytest.raises(SpecError, match=r"nope\.toml: no such file"):
        mjws.load_robot(tmp_path / "nope.toml")
    with pytest.raises(SpecError, match=r"no bundled robot 'nonesuch'; bundled: gen3, iiwa14, panda, smokie"):
        mjws.load_robot("nonesuch")


def test_spec_error_is_value_error_with_fields(write_spec) -> None:
    path = write_spec((HEADER + JOINT).replace("a = 0.1", "a = nan"))
    with pytest.raises(ValueError) as info:
        mjws.load_robot(path)
    err = info.value
    assert isinstance(err, SpecError)
    assert (err.path, err.joint, err.key) == (str(path), 1, "a")


def test_units_convert_exactly(write_spec) -> None:
    si = mjws.load_robot(
        write_spec(
            HEADER
            + """
[base]
xyz = [0.1, 0.2, 0.3]
rpy = [0.0, "pi/2", 0.0]
[[joint]]
type = "revolute"
a = 0.43
d = 0.115
alpha = "pi/2"
offset = "-pi/4"
limits = ["-pi", "pi"]
[[joint]]
type = "prismatic"
a = 0.0
theta = "pi/2"
alpha = 0
offset = 0.05
limits = [0.0, 0.3]
""",
            "si.toml",
        ),
    )
    cmdeg = mjws.load_robot(
        write_spec(
            """
name = "arm"
convention = "standard"
length_unit = "cm"
angle_unit = "deg"
[base]
xyz = [10, 20, 30]
rpy = [0, 90, 0]
[[joint]]
type = "revolute"
a = 43
d = 11.5
alpha = 90
offset = -45
limits = [-180, 180]
[[joint]]
type = "prismatic"
a = 0
theta = 90
alpha = 0
offset = 5
limits = [0, 30]
""",
            "cmdeg.toml",
        ),
    )
    assert [j.a for j in cmdeg.joints] == [0.43, 0.0]  # 43 / 100 is exactly 0.43
    assert cmdeg.joints[0].alpha == math.pi / 2
    assert cmdeg.joints[1].limits == (0.0, 0.3)
    for a, b in zip(si.joints, cmdeg.joints, strict=True):
        for key in ("a", "alpha", "d", "theta", "offset"):
            assert getattr(a, key) == pytest.approx(getattr(b, key), rel=1e-15, abs=1e-16)
    q = np.array([[0.3, 0.1], [-1.0, 0.25]])
    np.testing.assert_allclose(si.fk_reference(q), cmdeg.fk_reference(q), rtol=0, atol=1e-15)


def test_extends_lock_and_override(write_spec, tmp_path) -> None:
    write_spec(HEADER + JOINT + JOINT, "parent.toml")
    child = mjws.load_robot(
        write_spec(
            'name = "child"\nextends = "parent.toml"\n[lock]\njoint1 = 0.5\n[override.joint2]\nlimits = [-0.5, 0.25]\n',
            "child.toml",
        )
    )
    assert child.name == "child" and child.dof == 1 and child.locked == {0: 0.5}
    np.testing.assert_array_equal(child.limits, [[-0.5, 0.25]])
    with pytest.raises(SpecError, match=r"key 'lock': 'joint3' is not a joint; use joint1..joint2"):
        mjws.load_robot(write_spec('name = "c"\nextends = "parent.toml"\n[lock]\njoint3 = 0\n', "c.toml"))
    with pytest.raises(SpecError, match=r"joint 1, key 'lock': lock value 2.0 outside the limits"):
        mjws.load_robot(write_spec('name = "c"\nextends = "parent.toml"\n[lock]\njoint1 = 2.0\n', "c.toml"))
    with pytest.raises(SpecError, match=r"key 'extends': 'nothere' is neither"):
        mjws.load_robot(write_spec('name = "c"\nextends = "nothere"\n', "c.toml"))
    with pytest.raises(SpecError, match=r"key 'joint': unknown key in top level of an extending spec"):
        mjws.load_robot(write_spec('name = "c"\nextends = "parent.toml"\n' + JOINT, "c.toml"))
    write_spec('name = "loop"\nextends = "loop.toml"\n', "loop.toml")
    with pytest.raises(SpecError, match=r"'extends' forms a cycle"):
        mjws.load_robot(tmp_path / "loop.toml")
