"""Issue 12, outputs and state: bounded memory, output paths checked first, the kernel cache repaired,
one-line messages, strict JSON."""

from __future__ import annotations

import errno
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mjws
from mjws.cli import main
from mjws.core import io
from mjws.jit import runtime as jit


def _strict_json(text: str) -> object:
    def refuse(token: str) -> float:
        raise ValueError(f"not JSON: {token}")

    return json.loads(text, parse_constant=refuse)


# ---- memory: every buffer counted before any is allocated ---------------------------------------


def test_the_memory_check_counts_every_thread(monkeypatch, capsys) -> None:
    monkeypatch.setenv("MJWS_MAX_MEMORY", str(400 << 20))
    monkeypatch.setenv("MJWS_NUM_THREADS", "1")
    assert main(["workspace", "wam7", "--samples", "1000", "--voxel", "0.01"]) == 0  # control: one thread fits
    capsys.readouterr()
    monkeypatch.setenv("MJWS_NUM_THREADS", "8")
    assert main(["workspace", "wam7", "--samples", "1000", "--voxel", "0.01"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "8 threads" in err and "needs" in err and "MJWS_MAX_MEMORY" in err and "use a voxel >=" in err


def test_the_memory_check_knows_the_available_memory(monkeypatch) -> None:
    from mjws.core import limits

    monkeypatch.setattr(limits, "available_memory", lambda: 64 << 20)
    with pytest.raises(mjws.ArgumentError, match=r"needs \d+ MiB, more than 80 % of the 0\.1 GiB"):
        mjws.sample_workspace("wam7", 1000, voxel=0.01)
    with pytest.raises(mjws.ArgumentError, match=r"map .* needs"):
        mjws.dexterity_map(mjws.load_robot("wam7"), 1000, voxel=0.02)


# ---- output paths: checked before the run, never a device, named in every error -----------------


@pytest.mark.parametrize("target", ["/dev/null", "/dev/full"])
def test_a_device_is_never_replaced(tmp_path, capsys, target: str) -> None:
    if not Path(target).exists():
        pytest.skip(f"no {target}")
    assert main(["workspace", "smokie", "--samples", "1000", "--voxel", "0.1", "-o", target]) == 2
    assert "is not a regular file" in capsys.readouterr().err
    assert Path(target).is_char_device()
    with pytest.raises(mjws.ArgumentError, match="not a regular file"):
        io.atomic_write_text(target, "x")  # the library refuses too, not only the CLI


@pytest.mark.parametrize("command", ["workspace", "dexterity"])
def test_output_paths_are_checked_before_sampling(tmp_path, capsys, monkeypatch, command: str) -> None:
    def no_sampling(*args: object, **kwargs: object) -> None:
        raise AssertionError("sampled before checking the output path")

    monkeypatch.setattr("mjws.cli.commands.sample_workspace", no_sampling)
    monkeypatch.setattr("mjws.dexterity.sampling.dexterity_map", no_sampling)
    for target, why in ((tmp_path, "is a folder"), (tmp_path / "missing" / "x.npz", "does not exist")):
        assert main([command, "smokie", "--samples", "1000", "-o", str(target)]) == 2
        err = capsys.readouterr().err
        assert str(target) in err and why in err and ".tmp" not in err
    monkeypatch.setattr(os, "access", lambda *a, **k: False)  # a read-only folder (root ignores modes)
    assert main([command, "smokie", "--samples", "1000", "-o", str(tmp_path / "x.npz")]) == 2
    assert "is not writable" in capsys.readouterr().err


def test_study_out_is_checked_first(tmp_path, capsys) -> None:
    (tmp_path / "file").write_text("x")
    assert main(["study", "smokie", "--out", str(tmp_path / "file")]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err


def test_a_full_disk_names_the_path_and_leaves_nothing(tmp_path, monkeypatch) -> None:
    target = tmp_path / "metrics.json"
    target.write_text("old")

    def full(fd: int) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OSError, match=f"cannot write {target}: No space left on device") as info:
        io.atomic_write_text(target, "new")
    assert info.value.errno == errno.ENOSPC
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["metrics.json"]


# ---- the kernel cache: a damaged entry is repaired with one warning line ------------------------


def _run(cache: Path, *argv: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "MJWS_CACHE_DIR": str(cache), "MJWS_NUM_THREADS": "1"}
    return subprocess.run(
        [sys.executable, "-m", "mjws.cli", *argv], env=env, capture_output=True, text=True, timeout=300
    )


@pytest.mark.slow
def test_a_damaged_kernel_cache_is_repaired(tmp_path) -> None:
    cache = tmp_path / "cache"
    argv = ("workspace", "smokie", "--samples", "1000", "--voxel", "0.1", "--json")
    first = _run(cache, *argv)
    assert first.returncode == 0 and first.stderr == ""
    reference = json.loads(first.stdout)["max_reach_m"]
    rng = np.random.default_rng(0)
    damage = {
        "random index": lambda p: p.write_bytes(rng.bytes(100)),
        "truncated data": lambda p: p.write_bytes(p.read_bytes()[:50]),
        "emptied index": lambda p: p.write_bytes(b""),
        "random module": lambda p: p.write_bytes(rng.bytes(300)),
        "a folder for the module": lambda p: (p.unlink(), p.mkdir()),
    }
    for what, hurt in damage.items():
        pycache = cache / "__pycache__"
        # The smallest: the fk kernel's (a second or so to compile again, where the workspace kernel's takes ten);
        # the repair is the same for every kernel.
        if "module" in what:
            victim = min(cache.glob("mjws_kernel_*.py"), key=lambda p: p.stat().st_size)
        else:
            victim = min(pycache.glob("*.nbi" if "index" in what else "*.nbc"), key=lambda p: p.stat().st_size)
        hurt(victim)
        run = _run(cache, *argv)
        assert run.returncode == 0, (what, run.stderr)
        assert json.loads(run.stdout)["max_reach_m"] == reference
        lines = run.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("mjws: warning: kernel cache"), (what, run.stderr)
        again = _run(cache, *argv)  # repaired for good: the next run is silent
        assert again.returncode == 0 and again.stderr == "", (what, again.stderr)
    assert not [p for p in cache.rglob("*") if p.name.endswith(".tmp")]


def test_the_cache_fallback_says_where_once(tmp_path, monkeypatch) -> None:
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    monkeypatch.setenv("MJWS_CACHE_DIR", str(blocked / "cache"))
    monkeypatch.setattr(jit, "_warned_fallback", False)
    with pytest.warns(mjws.errors.MjwsWarning, match="is not writable .* caching kernels in") as record:
        jit._writable_cache()
        jit._writable_cache()
    assert len(record) == 1


def test_temp_files_are_removed_when_the_module_cannot_be_written(tmp_path, monkeypatch) -> None:
    def refuse(src: str, dst: str) -> None:
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(os, "replace", refuse)
    monkeypatch.setattr(os, "link", refuse)  # a new module is linked into place (first writer wins), else renamed
    with pytest.raises(PermissionError):
        jit._write_source(tmp_path, tmp_path / "mjws_kernel_x.py", "x = 1\n")
    assert list(tmp_path.iterdir()) == []


# ---- one line, whatever the message holds -------------------------------------------------------


def test_a_newline_in_a_path_stays_on_one_line(tmp_path, capsys) -> None:
    path = tmp_path / "new\nline.toml"
    assert main(["show", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "new\\nline.toml" in err and "no such file" in err


# ---- JSON: strict everywhere --------------------------------------------------------------------


def test_every_json_output_is_strict(tmp_path, capsys) -> None:
    runs = [
        ["workspace", "smokie", "--samples", "20000", "--voxel", "0.1", "--json"],
        ["dexterity", "smokie", "--samples", "20000", "--voxel", "0.2", "--json"],
        ["check", "smokie", "--samples", "100", "--targets", "0", "--json"],
    ]
    poses = tmp_path / "poses.csv"
    poses.write_text("x,y,z,qw,qx,qy,qz\n0.3,0.1,0.4,1,0,0,0\n5,5,5,1,0,0,0\n")
    runs.append(["reach", "smokie", str(poses), "--json"])
    for argv in runs:
        assert main(argv) in (0, 1)
        out = capsys.readouterr().out
        assert _strict_json(out)
    with pytest.raises(ValueError, match="not JSON: NaN"):  # control: the parser does refuse NaN
        _strict_json(json.dumps({"x": float("nan")}))


def test_json_text_never_writes_nan() -> None:
    text = io.json_text({"a": float("nan"), "b": [float("inf"), 1.5], "c": (-float("inf"),), "d": "NaN"})
    assert _strict_json(text) == {"a": None, "b": [None, 1.5], "c": [None], "d": "NaN"}
