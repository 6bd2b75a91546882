"""Generated MJCF: conventions, golden files, physics, and precision."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

import mjws
from helpers import random_q, random_robot
from mjws.formats.crosscheck import crosscheck
from mjws.formats.mjcf import build_mjcf, build_scene, build_spec, compile_model
from mjws.spec.catalog import models_dir

BUNDLED = mjws.list_robots()


@pytest.mark.parametrize("name", BUNDLED)
def test_model_folder_has_its_files(name: str) -> None:
    folder = models_dir() / name
    for f in (f"{name}.toml", f"{name}.xml", f"{name}.urdf", "scene.xml", "README.md", "CHANGELOG.md"):
        assert (folder / f).is_file(), f"{folder / f} missing"


@pytest.mark.parametrize("name", BUNDLED)
def test_committed_xml_equals_generator(name: str) -> None:
    robot = mjws.load_robot(name)
    folder = models_dir() / name
    assert (folder / f"{name}.xml").read_text() == build_mjcf(robot), f"run: mjws build {name}"
    assert (folder / "scene.xml").read_text() == build_scene(robot), f"run: mjws build {name}"


@pytest.mark.parametrize("name", BUNDLED)
def test_committed_scene_compiles_and_steps_without_warnings(name: str) -> None:
    model = mujoco.MjModel.from_xml_path(str(models_dir() / name / "scene.xml"))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    for _ in range(round(1.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert [w.number for w in data.warning] == [0] * len(data.warning)
    assert np.all(np.isfinite(data.qpos))


@pytest.mark.parametrize("name", BUNDLED)
def test_conventions(name: str) -> None:
    robot = mjws.load_robot(name)
    text = (models_dir() / name / f"{name}.xml").read_text()
    root = ET.fromstring(text)
    compiler = root.find("compiler")
    assert compiler is not None and compiler.get("angle") == "radian" and compiler.get("autolimits") == "true"
    assert root.find(f"default/default[@class='{name}']") is not None
    assert root.find(f"default/default[@class='{name}']/default[@class='visual']") is not None
    assert root.find(f"default/default[@class='{name}']/default[@class='collision']") is not None
    model = mujoco.MjModel.from_xml_string(text)
    names = lambda kind, n: [mujoco.mj_id2name(model, kind, i) for i in range(n)]  # noqa: E731
    assert names(mujoco.mjtObj.mjOBJ_JOINT, model.njnt) == list(robot.joint_names)
    assert names(mujoco.mjtObj.mjOBJ_ACTUATOR, model.nu) == [j.replace("joint", "actuator") for j in robot.joint_names]
    # A body per joint row (fixed rows have none), a frame site per row.
    assert names(mujoco.mjtObj.mjOBJ_BODY, model.nbody)[2:] == [f"link{k + 1}" for k in range(len(robot.joint_rows))]
    assert names(mujoco.mjtObj.mjOBJ_SITE, model.nsite) == [f"frame{k}" for k in range(robot.n_joints + 1)] + [
        "attachment_site"
    ]
    # One position servo per moving joint, driving that joint, its control range the joint's limits.
    assert model.nu == robot.dof
    np.testing.assert_array_equal(model.actuator_trnid[:, 0], np.arange(robot.dof))
    assert np.all(model.actuator_biastype == mujoco.mjtBias.mjBIAS_AFFINE)
    np.testing.assert_array_equal(model.actuator_gainprm[:, 0], -model.actuator_biasprm[:, 1])
    # Ranges equal the limits exactly, in the text (not only after compiling); continuous joints have none.
    continuous = np.array([robot.joints[i].continuous for i in robot.free])
    for el, (lo, hi), cont in zip(root.iter("joint"), robot.limits, continuous, strict=True):
        assert el.get("range") is None if cont else [float(v) for v in el.get("range", "").split()] == [lo, hi]
    np.testing.assert_array_equal(model.jnt_limited, ~continuous)
    np.testing.assert_array_equal(model.actuator_ctrllimited, ~continuous)
    np.testing.assert_array_equal(model.jnt_range[~continuous], robot.limits[~continuous])
    np.testing.assert_array_equal(model.actuator_ctrlrange[~continuous], robot.limits[~continuous])
    key = model.key("home")
    np.testing.assert_array_equal(key.qpos, robot.home)
    np.testing.assert_array_equal(key.ctrl, robot.home)
    assert np.all((robot.home >= robot.limits[:, 0]) & (robot.home <= robot.limits[:, 1]))


@pytest.mark.parametrize("name", BUNDLED)
def test_home_is_held_under_gravity(name: str) -> None:
    model = mujoco.MjModel.from_xml_path(str(models_dir() / name / "scene.xml"))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    worst = 0.0
    for _ in range(round(2.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
        worst = max(worst, float(np.abs(data.qpos - model.key("home").qpos).max()))
    assert worst < 0.05, f"{name} drifts {worst:.3f} rad from home"
    assert np.linalg.norm(model.opt.gravity) == pytest.approx(9.81)
    assert sum(w.number for w in data.warning) == 0
    assert data.ncon == 0, "home is in contact"


def test_wam_moving_links_weigh_barretts_figure() -> None:
    model = compile_model(mjws.load_robot("wam7"), scene=False)
    moving = model.body_mass[model.body("link1").id :].sum()
    assert moving == pytest.approx(19.45876, abs=1e-9)  # Barrett: 19.46 kg
    assert compile_model(mjws.load_robot("wam6"), scene=False).body_mass[2:].sum() == pytest.approx(moving)


def test_smokie_estimate_spends_the_papers_total_mass() -> None:
    model = compile_model(mjws.load_robot("smokie"), scene=False)
    # 18.4 kg, base included; 1e-5: the base's inertial is written with 6 significant digits.
    assert model.body_mass.sum() == pytest.approx(18.4, abs=1e-5)
    assert np.all(model.body_mass[1:] > 0)


def gravity_torques(robot: mjws.Robot, q: np.ndarray, g: float = 9.81) -> np.ndarray:
    """Independent gravity torques from the DH chain and Barrett's table.

    τ_j = Σ_{i >= j} m_i g · (z_{j-1} × (c_i - o_{j-1})), c_i = Barrett's COM of link i taken in DH frame i.
    """
    tau = np.zeros(robot.dof)
    frames = [robot.fk_reference(q, frame=k) for k in range(robot.n_joints + 1)]
    for k, row in enumerate(robot.free):
        o, z = frames[row][:3, 3], frames[row][:3, 2]
        for i in range(row, robot.n_joints):
            dyn = robot.dynamics[i]
            c = frames[i + 1][:3, :3] @ np.asarray(dyn.com) + frames[i + 1][:3, 3]
            tau[k] += dyn.mass * np.array([0.0, 0.0, -g]) @ np.cross(z, c - o)
    return tau


@pytest.mark.parametrize("name", ["wam7", "wam6"])
def test_wam_gravity_torques_match_an_independent_computation(name: str) -> None:
    """Reads Barrett's COMs as given in DH frame i (the distal frame): MuJoCo's gravity torques agree."""
    robot = mjws.load_robot(name)
    model = compile_model(robot, scene=False)
    data = mujoco.MjData(model)
    for q in random_q(robot, 10, 5):
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(-data.qfrc_bias, gravity_torques(robot, q), rtol=1e-9, atol=1e-9)


def test_written_xml_keeps_full_precision() -> None:
    """An arbitrary twist and 5-digit lengths: the file agrees with fk to 1e-9 m; to_xml's 6 digits would not."""
    robot = random_robot(7, n=6, prismatic=True)
    assert crosscheck(robot, samples=2000, stepped_targets=0).max_pos_err_m < 1e-12
    rounded = mujoco.MjModel.from_xml_string(build_spec(robot).to_xml())
    report = crosscheck(robot, samples=2000, stepped_targets=0, model=rounded)
    assert report.max_pos_err_m > 1e-8 and not report.passed


def test_names_cannot_inject_xml() -> None:
    j = mjws.Joint("revolute", 0.1, 0.0, 0.0, 0.0, 0.0, (-1.0, 1.0), 0.0)
    for bad in ['x"/><include file="/etc/passwd', "a b", "<robot>", ""]:
        with pytest.raises(mjws.SpecError, match=r"name must match \[A-Za-z0-9_-\]\+"):
            mjws.Robot(name=bad, convention="standard", joints=(j,))


def test_scene_cameras_are_the_four_views() -> None:
    model = compile_model(mjws.load_robot("wam7"))
    assert [model.camera(i).name for i in range(model.ncam)] == ["iso", "top", "side_xz", "side_yz"]
    assert np.all(model.cam_projection == mujoco.mjtProjection.mjPROJ_ORTHOGRAPHIC)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    # Each camera looks along -z of its frame: top looks down, side_xz along +y, side_yz along -x.
    look = -data.cam_xmat.reshape(-1, 3, 3)[:, :, 2]
    np.testing.assert_allclose(look[1], [0, 0, -1], atol=1e-6)
    np.testing.assert_allclose(look[2], [0, 1, 0], atol=1e-6)
    np.testing.assert_allclose(look[3], [-1, 0, 0], atol=1e-6)


def test_header_says_generated() -> None:
    assert re.match(r"<!-- wam7: generated by mjws", build_mjcf(mjws.load_robot("wam7")))


def test_prismatic_link_has_the_rod_it_slides_on(write_spec) -> None:
    robot = mjws.load_robot(
        write_spec(
            'name = "slider"\nconvention = "standard"\nlength_unit = "m"\nangle_unit = "rad"\n'
            '[[joint]]\ntype = "revolute"\na = 0\nd = 0.3\nalpha = "pi/2"\nlimits = [-3, 3]\n'
            '[[joint]]\ntype = "prismatic"\na = 0\ntheta = 0\nalpha = 0\nlimits = [0.2, 0.6]\nhome = 0.4\n'
        )
    )
    from mjws.formats.mjcf import link_geometry

    (start, end), *_ = link_geometry(robot, 1).segments
    # In the sliding body the parent's joint is at z = -q: the rod spans z = -0.6 ... 0 for q in [0.2, 0.6].
    np.testing.assert_allclose([start[2], end[2]], [-0.6, 0.0])
    model = compile_model(robot)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    for _ in range(500):
        mujoco.mj_step(model, data)
    assert sum(w.number for w in data.warning) == 0 and abs(data.qpos[1] - 0.4) < 0.05
