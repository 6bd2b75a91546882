"""The public API: every name in __all__ exists; a wheel carries the models."""

from __future__ import annotations

import subprocess
import sys
import zipfile

import pytest

import mjws


def test_all_names_resolve() -> None:
    for name in mjws.__all__:
        assert hasattr(mjws, name), name


def test_names_are_imported_on_first_use() -> None:
    """``import mjws`` leaves the heavy packages unimported (fresh process); each name handed out lazily is the very
    object of its home module, ``dir`` lists them, and a name mjws does not have is an AttributeError. A
    ``mjws workspace`` run imports no matplotlib, trimesh or scikit-image either."""
    import importlib

    code = (
        "import sys, mjws\nheavy = ('matplotlib', 'trimesh', 'skimage', 'mjws.comparison', 'mjws.study')\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in heavy or m in heavy))"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0 and run.stdout.strip() == "[]", run.stdout + run.stderr
    for name, home in mjws._HOME.items():
        assert name in mjws.__all__ and name in dir(mjws)
        assert getattr(mjws, name) is getattr(importlib.import_module(home), name), name
    with pytest.raises(AttributeError, match="no attribute 'sample_workspaces'"):
        _ = mjws.sample_workspaces  # type: ignore[attr-defined]
    code = (
        "import sys\nfrom mjws.cli.app import main\nassert main(['workspace', 'ur5e', '--samples', '1000', "
        "'--json']) == 0\nprint([m for m in ('matplotlib', 'trimesh', 'skimage') if m in sys.modules])"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0 and run.stdout.strip().endswith("[]"), run.stdout[-300:] + run.stderr


def test_contract_functions() -> None:
    assert {"smokie", "wam7", "wam6", "ur5e"} <= set(mjws.list_robots())
    robot = mjws.load_robot("wam7")
    assert (robot.name, robot.dof, robot.limits.shape, robot.base.shape, robot.tool.shape) == (
        "wam7",
        7,
        (7, 2),
        (4, 4),
        (4, 4),
    )
    assert mjws.build_mjcf(robot).startswith("<!-- wam7")
    assert issubclass(mjws.SpecError, ValueError)
    assert issubclass(mjws.ArgumentError, ValueError) and issubclass(mjws.ArgumentError, mjws.MjwsError)
    assert issubclass(mjws.CheckError, mjws.MjwsError)


def test_the_version_is_written_once() -> None:
    """pyproject.toml reads it from mjws/_version.py; the installed metadata and the CLI agree."""
    from importlib.metadata import version

    assert version("mjws") == mjws.__version__
    proc = subprocess.run([sys.executable, "-m", "mjws.cli", "--version"], capture_output=True, text=True, check=True)
    assert proc.stdout.strip() == f"mjws {mjws.__version__}"


@pytest.mark.slow
def test_wheel_contains_the_bundled_models(tmp_path) -> None:
    root = __import__("pathlib").Path(__file__).resolve().parents[1]
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path),
            str(root),
        ],
        capture_output=True,
        text=True,
    )
    if proc.returncode != 0:
        pytest.skip(f"cannot build a wheel here: {proc.stderr.strip()[-200:]}")
    (wheel,) = tmp_path.glob("mjws-*.whl")
    assert wheel.name.startswith(f"mjws-{mjws.__version__}-")
    names = zipfile.ZipFile(wheel).namelist()
    for robot in mjws.list_robots():
        assert f"mjws/models/{robot}/{robot}.toml" in names
        assert f"mjws/models/{robot}/{robot}.xml" in names


def test_the_old_module_paths_import_the_new_modules_with_a_warning() -> None:
    """Every 0.1 path in mjws._compat.MOVED imports (in a fresh interpreter) as the very module at its 0.2 path,
    with a DeprecationWarning naming the new path; a name that never existed is still an ImportError."""
    import subprocess
    import sys

    code = """
import importlib, warnings
import mjws
from mjws._compat import MOVED
for old, new in sorted(MOVED.items()):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mod = importlib.import_module("mjws." + old)
    assert mod is importlib.import_module("mjws." + new), old
    assert any(issubclass(w.category, DeprecationWarning) and "mjws." + new in str(w.message) for w in caught), old
from mjws.mjcf.scene import build_scene
import mjws.formats.mjcf.scene as s
assert build_scene is s.build_scene
try:
    import mjws.no_such_module
except ImportError:
    print("ok", len(MOVED))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.startswith("ok ") and int(out.split()[1]) >= 40
