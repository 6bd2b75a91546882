"""The cross-check passes for correct models and fails for corrupted ones."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

import mjws
from helpers import random_robot
from mjws.cli import main
from mjws.formats.crosscheck import TOL_POS_M, crosscheck
from mjws.formats.mjcf import build_mjcf


@pytest.mark.parametrize("name", mjws.list_robots())
def test_bundled_models_agree_with_fk(name: str) -> None:
    report = crosscheck(mjws.load_robot(name), samples=5000, stepped_targets=2, hold_s=0.5)
    assert report.passed, report.line()
    assert report.max_pos_err_m < 1e-12 and report.max_rot_err < 1e-12
    assert report.stepped is not None and report.stepped.steps > 500 and report.stepped.warnings == 0
    assert report.stepped.tracking_max_joint_err < 0.05  # servos settle on reachable, contact-free targets


@pytest.mark.parametrize("seed", range(6))
def test_spec_robots_with_prismatic_modified_locked_base_tool_agree(seed: int) -> None:
    robot = random_robot(300 + seed)
    report = crosscheck(robot, samples=3000, stepped_targets=1, hold_s=0.2)
    assert report.passed, report.line()


def test_corrupted_model_fails() -> None:
    robot = mjws.load_robot("wam7")
    root = ET.fromstring(build_mjcf(robot).split("-->", 1)[1])
    link3 = root.find(".//body[@name='link3']")
    assert link3 is not None
    link3.set("pos", "0 0 1e-6")  # a micrometre off
    model = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    report = crosscheck(robot, samples=1000, stepped_targets=0, model=model)
    assert not report.passed
    assert report.max_pos_err_m == pytest.approx(1e-6, rel=1e-3)
    assert report.max_pos_err_m > TOL_POS_M
    assert report.worst_site != "frame0"


@pytest.mark.parametrize("angle", [0.4, math.pi - 1e-7])
def test_a_turned_body_reports_the_angle_it_is_turned_by(angle: float) -> None:
    """link3 of the WAM turned about its own z by ``angle``: every site from frame3 on is off by exactly that
    rotation (``R_fkᵀ R_mj`` is conjugate to ``Rz(angle)``). Below π/2 the check's 2·asin(‖ΔR‖/√8); a hair short of
    π, where that form loses ~1e-9 rad (a mutation without the other form fails here), the atan2 form of
    :func:`~mjws.kinematics.transforms.rotation_angle_between`. 1e-12 rad: each is accurate to ~1e-15 where used."""
    robot = mjws.load_robot("wam7")
    root = ET.fromstring(build_mjcf(robot).split("-->", 1)[1])
    link3 = root.find(".//body[@name='link3']")
    assert link3 is not None
    q0 = np.array([float(v) for v in link3.get("quat", "1 0 0 0").split()])
    turned = np.empty(4)
    mujoco.mju_mulQuat(turned, q0, np.array([math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)]))
    link3.set("quat", " ".join(repr(float(v)) for v in turned))
    model = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    report = crosscheck(robot, samples=500, stepped_targets=0, model=model)
    assert not report.passed
    assert report.max_rot_err == pytest.approx(angle, abs=1e-12)
    assert report.max_pos_err_m > 1e-3 and report.worst_site not in ("frame0", "frame1", "frame2")


def test_wrong_model_is_refused() -> None:
    model = mujoco.MjModel.from_xml_string(build_mjcf(mjws.load_robot("ur5e")))
    with pytest.raises(mjws.CheckError, match="model has no site 'frame7'"):
        crosscheck(mjws.load_robot("wam7"), model=model)
    with pytest.raises(mjws.ArgumentError, match="samples must be a positive integer"):
        crosscheck(mjws.load_robot("wam7"), samples=0)


def test_check_cli_json_and_exit_codes(capsys, write_spec) -> None:
    assert main(["check", "wam6", "--samples", "500", "--targets", "1", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["passed"] is True and report["samples"] == 500 and report["max_pos_err_m"] < 1e-9
    assert {"max_rot_err", "worst_q", "worst_site", "stepped", "tol_pos_m"} <= set(report)
    assert main(["check", "wam6", "--samples", "300", "--targets", "0"]) == 0
    assert capsys.readouterr().out.startswith("PASS wam6: 300 configs x 9 sites")


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (["check", "missing.toml"], "missing.toml: no such file"),
        (["check", "wam7", "--samples", "-5"], "argument --samples: must be a positive integer"),
        (["check", "wam7", "--samples", "many"], "argument --samples: must be a positive integer"),
        (["check"], "the following arguments are required"),
    ],
)
def test_check_cli_bad_input(capsys, args, pattern) -> None:
    assert main(args) == 2
    err = capsys.readouterr().err
    assert pattern in err and err.count("\n") == 1 and "Traceback" not in err


def test_check_cli_bad_spec_names_the_field(capsys, write_spec) -> None:
    path = write_spec(
        'name = "x"\nconvention = "standard"\nlength_unit = "m"\nangle_unit = "rad"\n'
        '[[joint]]\ntype = "revolute"\na = 0.1\nd = 0\nalpha = 0\nlimits = [1, -1]\n'
    )
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}, joint 1, key 'limits': min must be below max" in err and err.count("\n") == 1
