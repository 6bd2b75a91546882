"""Issue 12, studies and model folders: every spec checked first, folders replaced whole, self-contained specs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import mjws
from mjws.cli import main
from mjws.study import runner as study

HEAD = 'convention = "standard"\nlength_unit = "m"\nangle_unit = "rad"\n'
ROW = '[[joint]]\ntype = "revolute"\na = 0.3\nd = 0.1\nalpha = 0.5\nlimits = [-2, 2]\n'
SMALL = {"samples": 20_000, "check_samples": 100, "render_size": 64, "animation": False, "dexterity": False}


def _strict(path: Path) -> object:
    def refuse(token: str) -> float:
        raise ValueError(token)

    return json.loads(path.read_text(), parse_constant=refuse)


def test_a_bad_second_spec_stops_the_study_before_any_work(tmp_path, write_spec) -> None:
    bad = write_spec('name = "bad"\n' + HEAD + ROW.replace("[-2, 2]", "[2, -2]"), "bad.toml")
    out = tmp_path / "out"
    with pytest.raises(mjws.SpecError, match=r"bad\.toml, joint 1, key 'limits'"):
        study.run_study(["smokie", bad], out_dir=out, **SMALL)
    assert not out.exists()


def test_a_spec_mujoco_refuses_stops_the_study_before_any_work(tmp_path, write_spec, monkeypatch) -> None:
    other = write_spec('name = "other"\n' + HEAD + ROW, "other.toml")
    real = study.compile_model

    def refuse_other(robot: mjws.Robot, **kw: object) -> object:
        if robot.name == "other":
            raise mjws.SpecError("MuJoCo cannot compile other's model (test)", path=robot.path)
        return real(robot, **kw)

    monkeypatch.setattr(study, "compile_model", refuse_other)
    out = tmp_path / "out"
    with pytest.raises(mjws.SpecError, match="MuJoCo cannot compile other's model"):
        study.run_study(["smokie", other], out_dir=out, **SMALL)
    assert not out.exists()


def test_a_robot_folder_is_replaced_whole(tmp_path, write_spec, monkeypatch) -> None:
    spec = write_spec('name = "arm"\n' + HEAD + ROW + ROW, "arm.toml")
    out = tmp_path / "out"
    first = study.run_study([spec], out_dir=out, **SMALL)
    folder = out / "arm"
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    assert "metrics.json" in before and _strict(folder / "metrics.json") and _strict(folder / "crosscheck.json")
    assert all(p.parent == folder and p.is_file() for p in first.robots[0].files)

    def killed(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt  # a run stopped after its first figures

    monkeypatch.setattr(study, "plot_section", killed)
    with pytest.raises(KeyboardInterrupt):
        study.run_study([spec], out_dir=out, **{**SMALL, "seed": 7})
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before  # the old result, whole
    assert sorted(p.name for p in out.iterdir()) == ["arm", "report.html", "report.md"]  # no temporary folder left


def test_the_report_says_which_folders_it_does_not_cover(tmp_path, write_spec) -> None:
    one = write_spec('name = "one"\n' + HEAD + ROW, "one.toml")
    two = write_spec('name = "two"\n' + HEAD + ROW + ROW, "two.toml")
    out = tmp_path / "out"
    study.run_study([one], out_dir=out, **SMALL)
    study.run_study([two], out_dir=out, **SMALL)
    report = (out / "report.md").read_text()
    assert "from earlier runs and not part of this report: one." in report


def test_build_writes_a_self_contained_spec(tmp_path, capsys) -> None:
    (tmp_path / "specs" / "base").mkdir(parents=True)
    (tmp_path / "specs" / "base" / "base.toml").write_text('name = "base"\n' + HEAD + ROW + ROW + ROW)
    (tmp_path / "specs" / "mid.toml").write_text(
        'name = "mid"\nextends = "base/base.toml"  # relative\n[override.joint2]\nlimits = [-1, 1]\n'
    )
    (tmp_path / "specs" / "top.toml").write_text("name = \"top\"\nextends = 'mid.toml'\n[lock]\njoint1 = 0.5\n")
    out = tmp_path / "model"
    assert main(["build", str(tmp_path / "specs" / "top.toml"), "-o", str(out)]) == 0
    capsys.readouterr()
    moved = tmp_path / "elsewhere"
    out.rename(moved)  # the folder alone, away from the specs it came from
    copy = mjws.load_robot(moved / "top.toml")
    original = mjws.load_robot(tmp_path / "specs" / "top.toml")
    assert mjws.build_mjcf(copy) == mjws.build_mjcf(original)
    assert copy.locked == original.locked and copy.limits.tolist() == original.limits.tolist()
    assert sorted(p.name for p in moved.glob("*.toml")) == ["top.parent.parent.toml", "top.parent.toml", "top.toml"]
