"""The CLI: output, exit codes, one-line errors."""

from __future__ import annotations

import subprocess
import sys

import mujoco
import pytest

import mjws
from mjws.cli import main


def test_list(capsys) -> None:
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for name in ("smokie", "wam7", "wam6", "ur5e", "wam7_barrett"):
        assert name in out
    assert "wam6           6-DOF standard DH, 1 locked" in out


def test_show_in_the_spec_units(capsys) -> None:
    assert main(["show", "smokie"]) == 0
    out = capsys.readouterr().out
    assert "units: lengths cm, angles deg" in out
    assert " 2 revolute         43         0         0" in out
    assert "[-180, 180] deg" in out
    assert main(["show", "wam6"]) == 0
    out = capsys.readouterr().out
    assert "locked at 0 rad" in out and "-pi/2" in out and "base: xyz = [0, 0, 0.346] m" in out


def test_build_writes_a_loadable_folder(tmp_path, capsys, write_spec) -> None:
    spec = write_spec(
        'name = "arm2"\nconvention = "modified"\nlength_unit = "mm"\nangle_unit = "deg"\n'
        '[[joint]]\ntype = "revolute"\na = 0\nd = 100\nalpha = 0\nlimits = [-90, 90]\n'
        '[[joint]]\ntype = "prismatic"\na = 50\ntheta = 0\nalpha = -90\nlimits = [0, 200]\n',
        "arm2.toml",
    )
    out = tmp_path / "out"
    assert main(["build", str(spec), "-o", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["CHANGELOG.md", "README.md", "arm2.toml", "arm2.urdf", "arm2.xml", "scene.xml"]
    model = mujoco.MjModel.from_xml_path(str(out / "scene.xml"))
    assert model.njnt == 2 and model.nu == 2 and model.ncam == 4
    assert (out / "arm2.xml").read_text() == mjws.formats.mjcf.build_mjcf(mjws.load_robot(spec))


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (["show", "nonesuch"], "no bundled robot 'nonesuch'"),
        (["frobnicate"], "invalid choice: 'frobnicate'"),
        (["build", "/nonexistent/x.toml"], "/nonexistent/x.toml: no such file"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, args, pattern) -> None:
    assert main(args) == 2
    err = capsys.readouterr().err
    assert pattern in err and err.count("\n") == 1


def test_console_script_has_no_traceback(tmp_path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("name = [")
    proc = subprocess.run([sys.executable, "-m", "mjws.cli", "show", str(bad)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.startswith(f"mjws: error: {bad}: not valid TOML") and "Traceback" not in proc.stderr


def test_an_internal_error_says_it_is_a_bug(monkeypatch, capsys) -> None:
    """A bug is not bad input: exit 3 and one line saying so (a ValueError used to read as exit 2)."""
    import mjws.cli.app
    import mjws.cli.commands

    def broken(name):
        raise ValueError("something inside went wrong")

    monkeypatch.setattr(mjws.cli.commands, "load_robot", broken)
    monkeypatch.delenv("MJWS_DEBUG", raising=False)
    assert main(["show", "wam7"]) == mjws.cli.app.EXIT_BUG == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "internal error, a bug in mjws (ValueError: something inside went wrong)" in err and "--debug" in err
    for argv, env in (
        (["--debug", "show", "wam7"], None),
        (["show", "wam7", "--debug"], None),
        (["show", "wam7"], "1"),
    ):
        if env:
            monkeypatch.setenv("MJWS_DEBUG", env)
        assert main(argv) == 3
        err = capsys.readouterr().err
        assert "Traceback (most recent call last)" in err and "something inside went wrong" in err


def test_mjws_errors_stay_one_line_exit_2(monkeypatch, capsys) -> None:
    import mjws.cli.commands

    def bad(name):
        raise mjws.ArgumentError("voxel must be a positive length in metres, got -1")

    monkeypatch.setattr(mjws.cli.commands, "load_robot", bad)
    assert main(["show", "wam7", "--debug"]) == 2
    assert capsys.readouterr().err == "mjws: error: voxel must be a positive length in metres, got -1\n"


def test_importing_mjws_leaves_the_matplotlib_backend_alone() -> None:
    """plots.py draws on Figure objects: a notebook user's backend is not switched at import."""
    code = (
        "import matplotlib; matplotlib.use('svg'); import mjws, mjws.pictures.plots, mjws.study.runner;"
        "import mjws.pictures.render;"
        "print(matplotlib.get_backend())"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert proc.stdout.strip() == "svg"


@pytest.mark.parametrize(("argv", "name"), [(["reach", "smokie", "--", "--"], "POSES"),
                                            (["place", "ur5e", "--", "--"], "TASKS")])  # fmt: skip
def test_a_repeated_double_dash_leaves_a_positional_missing_not_a_crash(capsys, argv, name) -> None:
    """Python 3.11's argparse hands a one-value positional ``[]`` after ``-- --`` (found by the argv fuzz test, where
    ``mjws reach smokie -- --`` was an internal error): refused as a missing argument, exit 2, one line."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.strip().splitlines() == [
        f"mjws: error: the following arguments are required: {name} (see 'mjws {argv[0]} --help')"
    ]
