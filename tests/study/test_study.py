"""Figures, renders and the study: files, sizes, content, and the no-GL path."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import imageio.v3 as iio
import mujoco
import numpy as np
import pytest
import trimesh

import mjws
from mjws.core.views import view_frame
from mjws.formats.mjcf import compile_model
from mjws.pictures.render import animation_name
from mjws.study.runner import run_study

SPEC = """
name = "arm3"
convention = "standard"
length_unit = "cm"
angle_unit = "deg"
source = "test spec"
[base]
xyz = [0, 0, 20]
[[joint]]
type = "revolute"
a = 0
d = 0
alpha = 90
limits = [-170, 170]
[[joint]]
type = "revolute"
a = 40
d = 0
alpha = 0
limits = [-120, 120]
home = 30
[[joint]]
type = "revolute"
a = 30
d = 0
alpha = 0
limits = [-150, 150]
home = -60
"""

PLOTS = ["iso", "top", "side_xz", "side_yz"]


def assert_image(path, min_px: int = 400) -> np.ndarray:
    img = iio.imread(path)
    assert img.shape[0] >= min_px and img.shape[1] >= min_px, img.shape
    rgb = img[..., :3].reshape(-1, 3)
    assert rgb.std(axis=0).max() > 10, f"{path} looks blank"
    assert len(np.unique(rgb[:: max(1, len(rgb) // 50_000)], axis=0)) > 50, f"{path} has almost no colours"
    return img


# The study (two robots: renders, a GIF, plots, crosscheck) takes ~20 s even on a warm kernel
# cache; every test that uses it is marked slow, so `-m "not slow"` never builds it.
@pytest.fixture(scope="module")
def study(tmp_path_factory):
    spec = tmp_path_factory.mktemp("spec") / "arm3.toml"
    spec.write_text(SPEC)
    out = tmp_path_factory.mktemp("study")
    return run_study([spec, "wam6"], samples=50_000, out_dir=out, check_samples=2000, dexterity_samples=2_000_000)


@pytest.mark.slow
def test_study_writes_every_file(study) -> None:
    for name in ("arm3", "wam6"):
        folder = study.out_dir / name
        for v in PLOTS:
            assert_image(folder / f"{v}.png")
            assert_image(folder / f"render_{v}.png", 1200)
        assert_image(folder / "section_xz.png")
        for picture in ("dexterity_index", "dexterity_manipulability", "dexterity_condition"):
            assert_image(folder / f"{picture}.png")
        assert_image(folder / "render_dexterity.png", 1200)
        anim = iio.imread(folder / animation_name(), index=None)
        assert anim.ndim == 4 and anim.shape[0] > 10 and np.ptp(anim[0]) > 0 and np.any(anim[0] != anim[-5])
        for v in ("side", "top"):
            assert_image(folder / f"envelope_{v}.png")
            assert (folder / f"envelope_{v}.svg").is_file() and (folder / f"envelope_{v}.pdf").is_file()
        assert trimesh.load(folder / "envelope.stl", force="mesh").is_watertight
    assert study.report.is_file()
    assert_image(study.out_dir / "wam6" / "paper_frame.png")  # the paper's A1⋯A5 beside the flange
    assert not (study.out_dir / "arm3" / "paper_frame.png").exists()


@pytest.mark.slow
def test_metrics_and_crosscheck_json(study) -> None:
    for r in study.robots:
        m = json.loads((study.out_dir / r.robot.name / "metrics.json").read_text())
        keys = ("samples", "seed", "max_reach_m", "volume_m3", "voxel_m", "bbox_min_m", "bbox_max_m")
        keys += ("shoulder_reach_m", "horizontal_reach_m", "volume_continuum_m3", "volume_continuum_err_m3")
        for key in keys:
            assert key in m
        assert m["samples"] == 50_000 and m["seed"] == 0
        if r.robot.name == "wam6":
            assert m["paper_frame"]["frame"] == 5 and m["paper_frame"]["max_reach_m"] < m["max_reach_m"] - 0.05
        c = json.loads((study.out_dir / r.robot.name / "crosscheck.json").read_text())
        assert c["passed"] and c["max_pos_err_m"] < 1e-9 and c["max_rot_err"] < 1e-9 and c["samples"] == 2000


@pytest.mark.slow
def test_report_holds_the_metrics(study) -> None:
    text = study.report.read_text()
    for r in study.robots:
        m = json.loads((study.out_dir / r.robot.name / "metrics.json").read_text())
        assert f"flange from DH frame 0's origin {m['max_reach_m']:.4f} m" in text
        assert f"flange from the shoulder {m['shoulder_reach_m']:.4f} m" in text
        cont = f"{m['volume_continuum_m3']:.3f} ± {m['volume_continuum_err_m3']:.3f}"
        assert f"continuum volume **{cont} m³**" in text and f"occupied-voxel volume {m['volume_m3']:.3f} m³" in text
        assert f"![render iso]({r.robot.name}/render_iso.png)" in text
    assert "Barrett, WAM User's Manual FAQ" in text and "t1_min" in text
    # Barrett says where it measures from (the shoulders): the figure meets the same definition only.
    assert "**Measured the same way** (flange from the shoulder)" in text
    assert "| `arm3` | 3 |" in text


def test_arm_is_where_the_camera_should_see_it() -> None:
    """Segmentation render of the scene: pixels where the orthographic side camera projects a link
    show that link's geoms; a pixel beside the arm shows something else."""
    robot = mjws.load_robot("wam7")
    model = compile_model(robot)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    size = 400
    with mujoco.Renderer(model, size, size) as r:
        r.enable_segmentation_rendering()
        opt = mujoco.MjvOption()
        opt.geomgroup[:] = 0
        opt.geomgroup[0] = opt.geomgroup[2] = 1
        r.update_scene(data, camera="side_xz", scene_option=opt)
        seg = r.render()
    cam = model.camera("side_xz")
    x, y, _ = view_frame("side_xz")
    extent = model.cam_fovy[cam.id]

    def pixel(p: np.ndarray) -> tuple[int, int]:
        d = p - data.cam_xpos[cam.id]
        return int(size / 2 - (d @ y) / extent * size), int(size / 2 + (d @ x) / extent * size)

    geom_body = model.geom_bodyid
    for body in ("link3", "link5"):
        b = model.body(body).id
        mid = (data.xpos[b] + data.xpos[b + 1]) / 2  # halfway along the link, on its capsule's axis
        row, col = pixel(mid)
        gid = seg[row, col, 0]
        assert gid >= 0 and geom_body[gid] == b, (body, row, col, gid)
    row, col = pixel(np.array([0.6, 0.0, 0.2]))  # empty space in front of the arm
    assert seg[row, col, 0] < 0 or geom_body[seg[row, col, 0]] == 0


def test_broken_gl_says_so_in_one_line_and_writes_the_plots(tmp_path) -> None:
    out = tmp_path / "out"
    env = dict(os.environ, MUJOCO_GL="bogus")
    proc = subprocess.run(
        [sys.executable, "-m", "mjws.cli", "study", "wam6", "--samples", "5000", "--dexterity-samples", "200000",
         "--out", str(out)],
        capture_output=True, text=True, env=env,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    warnings = [ln for ln in proc.stderr.splitlines() if ln.startswith("mjws: warning:")]
    assert len(warnings) == 1 and "MUJOCO_GL='bogus' is not an OpenGL backend" in warnings[0]
    assert "libegl1" in warnings[0] and "Traceback" not in proc.stderr
    for v in PLOTS:
        assert (out / "wam6" / f"{v}.png").is_file()
        assert not (out / "wam6" / f"render_{v}.png").exists()
    metrics = json.loads((out / "wam6" / "metrics.json").read_text())
    assert metrics["samples"] == 5000 and metrics["dexterity"]["samples"] == 200_000  # the map's, as asked
    assert "MuJoCo renders skipped" in (out / "report.md").read_text()


def test_a_figure_without_a_definition_meets_every_candidate() -> None:
    """UR publishes no reference point for "reach 850 mm": the report shows every measured reach, no guess."""
    from mjws.study.report import _claim_lines

    ws = mjws.sample_workspace(mjws.load_robot("ur5e"), 20_000)
    text = "\n".join(_claim_lines(ws, "ur5e"))
    assert "no published definition of the reference point found" in text
    for what in ("flange from DH frame 0's origin", "flange from the shoulder", "flange from joint 1's axis"):
        assert what in text
    assert "Measured the same way" not in text and "base joint axis to the wrist" not in text


@pytest.mark.slow
def test_report_holds_the_dexterity_map(study) -> None:
    """The map's numbers in metrics.json are the map's own, and the report prints exactly them."""
    text = study.report.read_text()
    for r in study.robots:
        d = json.loads((study.out_dir / r.robot.name / "metrics.json").read_text())["dexterity"]
        assert d["samples"] == 2_000_000 and d["symmetry"] == r.dexterity.symmetry
        dex = r.dexterity.dexterous_volume_m3()
        assert d["dexterous_volume_m3"] == {"0.5": dex[0.5], "0.9": dex[0.9]}
        assert f"dexterous volume **{dex[0.5]:.3f} / {dex[0.9]:.3f} m³**" in text
        assert f"({r.robot.name}/render_dexterity.png)" in text
    assert {r.dexterity.symmetry for r in study.robots} == {"sector"}  # both turn joint 1 through less than 360°


@pytest.mark.slow
def test_report_holds_the_envelope(study) -> None:
    text = study.report.read_text()
    for r in study.robots:
        m = json.loads((study.out_dir / r.robot.name / "metrics.json").read_text())
        assert m["envelope"]["watertight"] and m["envelope"]["volume_m3"] == r.envelope.volume_m3
        assert f"encloses {m['envelope']['volume_m3']:.3f} m³" in text
        assert f"reach from the shoulder {m['datasheet_mm']['shoulder_reach_mm']:.0f} mm" in text
        # The three bounds and the whole arm's swept volume, side by side, in the metrics and the report.
        assert m["envelope_volume_best_m3"] == r.envelope.volume_m3
        assert m["envelope_volume_outer_m3"] > m["envelope_volume_best_m3"] and m["envelope_outer_margin_m"] >= 0
        assert m["arm_swept_volume_m3"] > m["envelope_volume_best_m3"] and m["datasheet_mm"]["arm_reach_mm"] > 0
        assert f"outer {m['envelope_volume_outer_m3']:.3f} m³" in text
        assert f"{m['arm_swept_volume_m3']:.3f} m³" in text
        for b in ("outer", "arm"):
            assert trimesh.load(study.out_dir / r.robot.name / f"envelope_{b}.stl", force="mesh").is_watertight


@pytest.mark.slow
def test_the_study_places_each_arm_for_its_tasks(tmp_path) -> None:
    """``run_study(tasks=, scene=)``: placement.json and its pictures per robot, the report's placement line with
    the same numbers."""
    import json

    from mjws.dexterity.inverse import base_transforms

    robot = mjws.load_robot("ur5e")
    T = base_transforms(np.array([[0.3, 0.1, 0.0, 0.0]]))[0] @ robot.fk(robot.home + np.linspace(-0.3, 0.3, 6)[:, None])
    out = tmp_path / "out"
    result = run_study(["ur5e"], samples=20_000, out_dir=out, check_samples=500, dexterity_samples=1 << 22,
                       animation=False, render_size=200, tasks=T)  # fmt: skip
    p = result.robots[0].placement
    assert p is not None
    saved = json.loads((out / "ur5e" / "placement.json").read_text())
    assert saved["best"] == p.best and saved["best"]["reached"] >= 1
    assert (out / "ur5e" / "placement_map.png").is_file() and (out / "ur5e" / "placement_render.png").is_file()
    report = (out / "report.md").read_text()
    assert f"verified {p.best['reached']} of {p.best['tasks']}" in report and "ur5e/placement_map.png" in report
