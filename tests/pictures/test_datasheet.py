"""The data-sheet drawing: its dimensions are the workspace's metrics, and each is printed on the drawing."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mjws
from mjws.pictures.datasheet import _side, _top, arm_dimensions, dimensions, draw_datasheet
from mjws.workspace.arm import arm_envelope


@pytest.mark.parametrize("name", ["wam7", "ur5e"])
def test_dimensions_come_from_the_metrics_and_are_drawn(name: str, tmp_path) -> None:
    robot = mjws.load_robot(name)
    ws = mjws.sample_workspace(robot, 4_000_000)
    d = dimensions(robot, ws)
    shoulder = mjws.kinematics.references.references(robot).shoulder(robot, robot.home)[0]
    assert d["shoulder_reach_mm"] == pytest.approx(1000 * ws.shoulder_reach_m, abs=1e-9)
    assert d["horizontal_reach_mm"] == pytest.approx(1000 * ws.horizontal_reach_m, abs=1e-9)
    assert d["above_shoulder_mm"] == pytest.approx(1000 * (ws.bbox_max_m[2] - shoulder[2]), abs=1e-9)
    assert d["below_shoulder_mm"] == pytest.approx(1000 * (shoulder[2] - ws.bbox_min_m[2]), abs=1e-9)
    lo, hi = robot.joints[robot.joint_rows[0]].limits
    assert d["joint1_range_deg"] == pytest.approx(math.degrees(hi - lo))
    # The dead zone: no sampled point is closer to joint 1's axis (the axis is the mounting z here).
    assert np.hypot(ws.points[:, 0], ws.points[:, 1]).min() * 1000 == pytest.approx(d["dead_zone_radius_mm"])
    env = ws.envelope()
    texts = [t.get_text() for fig in (_side(robot, ws, env, d), _top(robot, ws, env, d)) for t in fig.axes[0].texts]
    for label in (f"R {d['shoulder_reach_mm']:.0f}", f"{d['above_shoulder_mm']:.0f}", f"{d['below_shoulder_mm']:.0f}",
                  f"R {d['horizontal_reach_mm']:.0f}"):  # fmt: skip
        assert label in texts, (label, texts)
    assert (f"joint 1: {d['joint1_range_deg']:.0f}°" in texts) == (name == "wam7")  # UR5e's joint 1 turns fully
    paths = draw_datasheet(robot, ws, tmp_path, env)
    assert sorted(p.name for p in paths) == sorted(
        f"envelope_{v}.{f}" for v in ("side", "top") for f in ("png", "svg", "pdf")
    )
    assert all(p.stat().st_size > 10_000 for p in paths)
    assert (tmp_path / "envelope_side.svg").read_text().startswith("<?xml")


def test_a_locked_joint_1_has_no_range_sector() -> None:
    """The paper's 6-DOF WAM holds joint 1 at 0: its top view has no sector, and says so."""
    robot = mjws.load_robot("wam6")
    ws = mjws.sample_workspace(robot, 1_000_000)
    d = dimensions(robot, ws)
    assert d["joint1_range_deg"] == 0.0
    texts = [t.get_text() for t in _top(robot, ws, ws.envelope(), d).axes[0].texts]
    assert "joint 1 locked" in texts and not any(t.startswith("joint 1: ") for t in texts)


def test_the_restricted_space_is_outlined_with_the_arms_reach(tmp_path) -> None:
    """With the whole arm's swept volume both views outline it, labelled with its largest distance from
    the shoulder and from joint 1's axis — the arm mesh's own vertices, and beyond the tool point's reach
    (the geoms have a radius)."""
    robot = mjws.load_robot("ur5e")
    ws = mjws.sample_workspace(robot, 2_000_000, voxel=0.05)
    arm = arm_envelope(robot, voxel=0.06, max_configs=1 << 12)
    d = dimensions(robot, ws) | arm_dimensions(robot, arm)
    shoulder = mjws.kinematics.references.references(robot).shoulder(robot, robot.home)[0]
    assert d["arm_reach_mm"] == pytest.approx(1000 * np.linalg.norm(arm.vertices - shoulder, axis=1).max())
    assert d["arm_reach_mm"] > d["shoulder_reach_mm"] and d["arm_horizontal_reach_mm"] > d["horizontal_reach_mm"]
    env = ws.envelope()
    legends = [
        t.get_text() for fig in (_side(robot, ws, env, d, arm), _top(robot, ws, env, d, arm))
        for t in fig.axes[0].get_legend().get_texts()
    ]  # fmt: skip
    assert f"restricted space (whole arm; R {d['arm_reach_mm']:.0f} from the shoulder)" in legends
    assert f"restricted space (whole arm; R {d['arm_horizontal_reach_mm']:.0f} from joint 1's axis)" in legends
    assert len(draw_datasheet(robot, ws, tmp_path, env, arm)) == 6


def test_a_downward_joint_1_axis_is_drawn_upright() -> None:
    """The Gen3's DH frame 0 is turned over (joint 1's axis points down the mounting z). The drawing's height
    still runs up: the arm pointing straight up puts the envelope's top one shoulder reach above the shoulder,
    so "above the shoulder" is the reach (it read the 'below' figure, 746 mm, before) and the shoulder is drawn
    285 mm up (the spec's 156.4 + 128.4 mm). 2 % covers the sampled extreme at 2^18 samples."""
    from mjws.pictures.datasheet import side_coordinates
    from mjws.workspace import sample_workspace

    robot = mjws.load_robot("gen3")
    d = dimensions(robot, sample_workspace(robot, samples=2**18, voxel=0.04, seed=0))
    assert d["above_shoulder_mm"] == pytest.approx(d["shoulder_reach_mm"], rel=0.02)
    assert d["below_shoulder_mm"] < 0.9 * d["above_shoulder_mm"]
    shoulder = mjws.kinematics.references.references(robot).shoulder(robot, robot.home)[0]
    assert side_coordinates(robot, shoulder[None])[0, 1] == pytest.approx(0.2848, abs=1e-12)
