"""Test configuration (headless rendering) and fixtures; shared helpers live in ``helpers.py``."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("MPLBACKEND", "Agg")

# Test workers (pytest-xdist: `make test` runs one per CPU) share the CPUs: each worker's kernels run on its
# share of them, not on all (four threads on two cores only slow both workers down), unless the caller set a
# thread count. Tests of the thread count set their own (monkeypatch), whatever this default.
if os.environ.get("PYTEST_XDIST_WORKER") and not (
    os.environ.get("MJWS_NUM_THREADS") or os.environ.get("NUMBA_NUM_THREADS")
):
    _cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    os.environ["MJWS_NUM_THREADS"] = str(max(1, _cpus // int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))))

from pathlib import Path

import pytest

_HEAVY = {
    line.strip()
    for line in (Path(__file__).parent / "heavy.txt").read_text().splitlines()
    if line.strip() and not line.startswith("#")
}


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Marks the tests named in ``heavy.txt`` ``heavy`` (``make test-fast`` leaves them out), and puts the tests
    that share a module- or session-scoped fixture of this suite (a comparison, a study, a cluster, a browser)
    in one ``xdist_group``: with ``--dist loadgroup`` (the Makefile) they run on one worker, which makes the
    fixture once, not once per worker."""
    for item in items:
        if item.nodeid.split("[")[0] in _HEAVY:
            item.add_marker(pytest.mark.heavy)
        info = getattr(item, "_fixtureinfo", None)
        shared = sorted(
            f"{defs[-1].baseid}::{name}"
            for name, defs in (info.name2fixturedefs.items() if info is not None else ())
            if defs and defs[-1].scope in ("module", "session") and defs[-1].baseid  # pytest's own have none
        )
        if shared:
            item.add_marker(pytest.mark.xdist_group(shared[0]))


@pytest.fixture
def write_spec(tmp_path: Path):
    """Writes TOML text to a file and returns its path."""

    def _write(text: str, name: str = "robot.toml") -> Path:
        path = tmp_path / name
        path.write_text(text)
        return path

    return _write
