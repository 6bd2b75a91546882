"""Issue 21, item 1: the kernel cache is kept like ``~/.ssh``. Code planted in it by another user never runs.

We run as root in CI, so "another user" is faked with ``os.chown`` to uid 12345: the checks compare owners,
which root cannot bypass. Each planted payload would create a marker folder if it ran (``os.mkdir`` in a
pickle's ``__reduce__``, or the code of a ``.pyc``); the marker must not appear.
"""

from __future__ import annotations

import os
import pickle
import py_compile
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

import mjws
from mjws.jit import diskcache
from mjws.jit import runtime as jit

OTHER = 12345  # a uid that is not ours
UID = os.getuid()


class _Boom:
    """Unpickling this creates ``marker`` (it must never happen)."""

    def __init__(self, marker: Path) -> None:
        self.marker = str(marker)

    def __reduce__(self) -> tuple[object, tuple[str]]:
        return (os.mkdir, (self.marker,))


def _run(cache: Path, tmp: Path) -> subprocess.CompletedProcess[str]:
    code = (
        "import warnings; warnings.formatwarning = lambda m, *a, **k: f'{m}\\n'\n"  # one line per warning
        "import numpy as np, mjws; print(repr(float(mjws.load_robot('smokie').fk(np.zeros(6))[0, 3])))"
    )
    env = {**os.environ, "MJWS_CACHE_DIR": str(cache), "MJWS_NUM_THREADS": "1", "TMPDIR": str(tmp)}
    env.pop("NUMBA_CACHE_DIR", None)
    return subprocess.run([sys.executable, "-W", "always::UserWarning", "-c", code], env=env,
                          capture_output=True, text=True, timeout=300)  # fmt: skip


def test_planted_cache_files_of_another_user_never_run(tmp_path) -> None:
    cache, tmp = tmp_path / "cache", tmp_path / "tmp"
    tmp.mkdir()
    first = _run(cache, tmp)
    assert first.returncode == 0, first.stderr
    reference = first.stdout
    assert stat.S_IMODE(cache.stat().st_mode) == 0o700  # created private
    pycache = cache / "__pycache__"
    index = sorted(pycache.glob("mjws_kernel_*.nbi"))[0]
    module = index.name.split(".")[0]
    pickled, compiled = tmp_path / "pickle-ran", tmp_path / "pyc-ran"
    index.write_bytes(pickle.dumps(_Boom(pickled)))  # numba's version stamp, the first pickle it loads
    source = tmp_path / "payload.py"
    source.write_text(f"import os\nos.mkdir({str(compiled)!r})\n")
    pyc = pycache / f"{module}.{sys.implementation.cache_tag}.pyc"
    py_compile.compile(str(source), cfile=str(pyc), invalidation_mode=py_compile.PycInvalidationMode.UNCHECKED_HASH)
    for planted in (index, pyc):
        os.chown(planted, OTHER, -1)
    second = _run(cache, tmp)
    assert not pickled.exists() and not compiled.exists(), "a planted payload ran"
    assert second.returncode == 0 and second.stdout == reference, second.stderr
    lines = second.stderr.strip().splitlines()
    assert lines and all("kernel cache" in ln and f"uid {OTHER}" in ln for ln in lines), second.stderr
    assert not index.exists() or index.stat().st_uid == UID  # removed (and rebuilt by us)
    assert not pyc.exists()
    third = _run(cache, tmp)  # repaired: silent, the same numbers
    assert third.returncode == 0 and third.stdout == reference and third.stderr == "", third.stderr


def test_the_damage_check_never_unpickles(tmp_path) -> None:
    """A structurally valid pickle of our own is checked by walking its opcodes, not by loading it; a damaged
    one (random bytes, truncated, empty) is found all the same."""
    pycache = tmp_path / "__pycache__"
    pycache.mkdir(mode=0o700)
    marker = tmp_path / "ran"
    name = "mjws_kernel_0123"
    good = pycache / f"{name}.f-1.py311.nbi"
    good.write_bytes(pickle.dumps(_Boom(marker), protocol=5) + pickle.dumps(({}, {}), protocol=5))
    assert diskcache.check_numba_files(pycache, name) is None
    assert not marker.exists() and good.exists()  # well formed and ours: kept, and not executed
    for damage in (b"", b"\x80\x05garbage" * 7, pickle.dumps(({}, {}), protocol=5)[:9], os.urandom(64)):
        entry = pycache / f"{name}.f-1.py311.1.nbc"
        entry.write_bytes(damage)
        why = diskcache.check_numba_files(pycache, name)
        assert why is not None and "damaged" in why, damage
        assert not entry.exists() and not good.exists()  # every entry of the module goes, so numba rebuilds
        good.write_bytes(pickle.dumps(1, protocol=5) + pickle.dumps(({}, {}), protocol=5))


def _fresh_tmp(monkeypatch, tmp_path: Path) -> Path:
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    monkeypatch.setattr(jit, "_warned_fallback", False)
    monkeypatch.setattr(jit, "_chosen", {})
    return tmp


def _private(path: Path) -> bool:
    st = path.lstat()
    return stat.S_ISDIR(st.st_mode) and st.st_uid == UID and stat.S_IMODE(st.st_mode) == 0o700


def _other_users_symlink(cache: Path) -> None:
    real = cache.parent.parent / "real"
    real.mkdir()
    cache.symlink_to(real)
    os.chown(cache, OTHER, -1, follow_symlinks=False)


@pytest.mark.parametrize(
    "setup, why",
    [
        (lambda c: (c.mkdir(mode=0o777), os.chmod(c, 0o777), os.chown(c, OTHER, -1)), f"owned by uid {OTHER}"),
        (lambda c: (c.mkdir(), os.chmod(c, 0o770)), "writable by its group"),
        (lambda c: (c.mkdir(), os.chmod(c, 0o757)), "writable by others"),
        (lambda c: (c.parent.chmod(0o777), c.mkdir()), "writable by others without the sticky bit"),
        (lambda c: (os.chown(c.parent, OTHER, -1), c.mkdir()), f"owned by uid {OTHER}"),
        (_other_users_symlink, f"the symlink .* is owned by uid {OTHER}"),
    ],
    ids=["other-owner", "group-writable", "world-writable", "open-parent", "other-parent", "other-symlink"],
)
def test_a_cache_that_is_not_private_is_not_used(tmp_path, monkeypatch, setup, why: str) -> None:
    tmp = _fresh_tmp(monkeypatch, tmp_path)
    (tmp_path / "home").mkdir()
    cache = tmp_path / "home" / "cache"
    setup(cache)
    monkeypatch.setenv("MJWS_CACHE_DIR", str(cache))
    match = f"kernel cache {cache} is not private .*{why}.*caching kernels in"
    with pytest.warns(mjws.errors.MjwsWarning, match=match):
        got = jit._writable_cache()
    assert got == tmp / f"mjws-cache-{UID}" and _private(got)
    assert os.path.realpath(cache) not in {os.path.realpath(got), *map(os.path.realpath, got.parents)}


def test_a_sticky_open_parent_is_fine_and_a_new_cache_is_private(tmp_path, monkeypatch) -> None:
    _fresh_tmp(monkeypatch, tmp_path)
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o1777)  # like /tmp
    monkeypatch.setenv("MJWS_CACHE_DIR", str(shared / "a" / "cache"))
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = jit._writable_cache()
    assert got == shared / "a" / "cache" and _private(got)


def test_a_fallback_made_by_another_user_is_not_reused(tmp_path, monkeypatch) -> None:
    tmp = _fresh_tmp(monkeypatch, tmp_path)
    hijacked = tmp / f"mjws-cache-{UID}"
    hijacked.mkdir()
    hijacked.chmod(0o777)
    os.chown(hijacked, OTHER, -1)
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    monkeypatch.setenv("MJWS_CACHE_DIR", str(blocked / "cache"))
    with pytest.warns(mjws.errors.MjwsWarning, match="is not writable .* caching kernels in") as record:
        got = jit._writable_cache()
        assert jit._writable_cache() == got  # chosen once per process
    assert len(record) == 1
    assert got != hijacked and got.parent == tmp and got.name.startswith(f"mjws-cache-{UID}-") and _private(got)
    assert str(got) in str(record[0].message)


def test_the_write_probe_follows_no_symlink(tmp_path, monkeypatch) -> None:
    _fresh_tmp(monkeypatch, tmp_path)
    cache = tmp_path / "cache"
    cache.mkdir(mode=0o700)
    target = tmp_path / "victim"
    for name in (".writable", ".probe"):
        (cache / name).symlink_to(target)
    monkeypatch.setenv("MJWS_CACHE_DIR", str(cache))
    assert jit._writable_cache() == cache
    assert not target.exists()  # nothing was created through a planted link
    assert sorted(p.name for p in cache.iterdir()) == [".probe", ".writable"]  # and no probe file left


def test_a_module_file_of_another_user_is_rewritten_unread(tmp_path, monkeypatch) -> None:
    path = tmp_path / "mjws_kernel_x.py"
    path.write_text("x = 1\n")
    os.chown(path, OTHER, -1)
    with pytest.warns(mjws.errors.MjwsWarning, match=f"owned by uid {OTHER}"):
        jit._write_source(tmp_path, path, "x = 1\n")
    assert path.stat().st_uid == UID and path.read_text() == "x = 1\n"
