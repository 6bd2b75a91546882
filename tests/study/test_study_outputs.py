"""Issue 21, items 3 and 17: a study never deletes or overwrites what mjws did not write, checks every output
before any work, names the user's path when the disk is full, removes what a killed run left, and makes its
folders with the umask's permissions."""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

import pytest

from mjws.cli import main
from mjws.study import outputs
from mjws.study import runner as study

HEAD = 'convention = "standard"\nlength_unit = "m"\nangle_unit = "rad"\n'
ROW = '[[joint]]\ntype = "revolute"\na = 0.3\nd = 0.1\nalpha = 0.5\nlimits = [-2, 2]\n'
SMALL = {"samples": 20_000, "check_samples": 100, "render_size": 64, "animation": False, "dexterity": False}


@pytest.fixture
def spec(tmp_path) -> Path:
    path = tmp_path / "arm.toml"
    path.write_text('name = "arm"\n' + HEAD + ROW + ROW)
    return path


@pytest.fixture
def no_work(monkeypatch):
    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("work started before the outputs were checked")

    monkeypatch.setattr(study, "crosscheck", refuse)
    monkeypatch.setattr(study, "compile_model", refuse)


def test_a_folder_holding_the_users_files_is_refused_unless_forced(tmp_path, spec, monkeypatch, capsys) -> None:
    out = tmp_path / "out"
    study.run_study([spec], out_dir=out, **SMALL)
    folder = out / "arm"
    assert stat.S_IMODE(folder.stat().st_mode) == 0o777 & ~_umask()  # the umask's, not mkdtemp's 0700
    assert (folder / outputs.MANIFEST).is_file()
    mine = folder / "my_analysis.txt"
    mine.write_text("mine")
    edited = folder / "metrics.json"
    edited.write_text(edited.read_text() + " ")
    capsys.readouterr()
    with monkeypatch.context() as m:
        m.setattr(study, "crosscheck", _refuse)
        err = _refused(capsys, ["study", str(spec), "--out", str(out)])
    assert f"{folder}: holds files mjws did not write: my_analysis.txt; move them" in err  # metrics.json is ours
    assert "--force" in err and mine.read_text() == "mine"
    study.run_study([spec], out_dir=out, force=True, **SMALL)
    assert not mine.exists() and outputs.foreign_files(folder) == []
    seen = {}
    monkeypatch.setattr(study, "run_study", lambda *a, **k: seen.update(k) or (_ for _ in ()).throw(KeyboardInterrupt))
    assert main(["study", str(spec), "--out", str(out), "--force"]) == 130  # the CLI hands --force on
    assert seen["force"] is True


def test_a_report_mjws_did_not_write_is_refused(tmp_path, spec, no_work, capsys) -> None:
    out = tmp_path / "out"
    out.mkdir()
    report = out / "report.md"
    report.write_text("# my own notes\n")
    err = _refused(capsys, ["study", str(spec), "--out", str(out)])
    assert f"{report}: was not written by mjws study" in err and report.read_text() == "# my own notes\n"
    text = outputs.report_text("# mjws workspace study\n\nnumbers\n")
    report.write_text(text)
    outputs.check_out(out, ["arm"], [], force=False)  # mjws's own: fine
    report.write_text(text.replace("numbers", "my numbers"))  # edited since
    with pytest.raises(study.ArgumentError, match="or was edited since"):
        outputs.check_out(out, ["arm"], [], force=False)
    outputs.check_out(out, ["arm"], [], force=True)
    report.write_text("# mjws workspace study\n\nfrom before the closing line\n")
    outputs.check_out(out, ["arm"], [], force=False)


def test_a_folder_from_before_manifests_is_recognised(tmp_path) -> None:
    folder = tmp_path / "arm"
    folder.mkdir()
    for name in ("metrics.json", "crosscheck.json", "iso.png", "render_top.png", "envelope_side.svg"):
        (folder / name).write_text("x")
    assert outputs.foreign_files(folder) == []
    (folder / "notes.txt").write_text("mine")
    assert outputs.foreign_files(folder) == sorted(p.name for p in folder.iterdir())  # then nothing is trusted
    (folder / "notes.txt").unlink()
    (folder / "sub").mkdir()
    assert "sub" in outputs.foreign_files(folder)


def test_a_sealed_folder_lists_what_mjws_wrote(tmp_path) -> None:
    folder = tmp_path / "arm"
    folder.mkdir()
    (folder / "metrics.json").write_text("{}")
    (folder / "anything.png").write_text("x")  # whatever the study wrote this time
    outputs.seal(folder)
    assert outputs.foreign_files(folder) == []
    (folder / "metrics.json").write_text('{"a": 1}')  # mjws's output, written again by the next run
    assert outputs.foreign_files(folder) == []
    (folder / "link").symlink_to(folder / "metrics.json")
    (folder / "notes.txt").write_text("mine")
    assert outputs.foreign_files(folder) == ["link", "notes.txt"]
    (folder / outputs.MANIFEST).unlink()
    os.mkfifo(folder / outputs.MANIFEST)  # never opened: all is foreign, and nothing blocks
    assert outputs.foreign_files(folder) == ["anything.png", "link", "metrics.json", "notes.txt"]


def test_every_output_is_checked_before_any_work(tmp_path, spec, no_work, capsys) -> None:
    out = tmp_path / "out"
    out.mkdir()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (out / "arm").symlink_to(elsewhere)
    err = _refused(capsys, ["study", str(spec), "--out", str(out)])
    assert f"{out / 'arm'}: is a symbolic link" in err
    (out / "arm").unlink()
    (out / "arm").write_text("a file")
    assert "exists and is not a folder" in _refused(capsys, ["study", str(spec), "--out", str(out)])
    (out / "arm").unlink()
    (out / "report.md").mkdir()
    assert f"{out / 'report.md'}: is a folder" in _refused(capsys, ["study", str(spec), "--out", str(out)])
    assert sorted(p.name for p in out.iterdir()) == ["report.md"]


def test_a_full_disk_names_the_users_folder(tmp_path, spec, monkeypatch) -> None:
    out = tmp_path / "out"

    def full(fd: int) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OSError, match="No space left on device") as info:
        study.run_study([spec], out_dir=out, **SMALL)
    text = str(info.value)
    assert str(out / "arm") in text and ".arm.new-" not in text and info.value.errno == errno.ENOSPC
    assert sorted(p.name for p in out.iterdir()) == []  # no temporary folder left


def test_folders_left_by_a_killed_run_are_removed(tmp_path, spec) -> None:
    out = tmp_path / "out"
    out.mkdir()
    killed, fd = outputs.new_folder(out, "arm")
    (killed / "iso.png").write_text("half written")
    os.close(fd)  # the run died: its lock is free
    running, live = outputs.new_folder(out, "arm")  # a run still going on holds its lock
    old = out / ".arm.old-x"
    old.mkdir()  # left by a run killed between its two renames; removed once arm/ is back
    said: list[str] = []
    try:
        study.run_study([spec], out_dir=out, warn=said.append, **SMALL)
        assert not killed.exists() and running.exists() and old.exists()
        assert any("removed" in s and killed.name in s for s in said), said
        assert any(running.name in s and "still running" in s for s in said), said
        said.clear()
        outputs.clean_stale(out, ["arm"], said.append)  # arm/ is back now: the old copy goes
        assert not old.exists() and running.exists() and len(said) == 2, said
    finally:
        outputs.unlock(running, live)


def _refuse(*args: object, **kwargs: object) -> None:
    raise AssertionError("work started before the outputs were checked")


def _refused(capsys, argv: list[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("mjws: error: "), err
    return err


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask
