"""Issue 24: processes sharing the kernel cache (two test workers, a child compiling ahead) never tear or
throw away each other's files, and a kernel compiled ahead in a child is loaded, not compiled again."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from mjws.jit import ahead, diskcache
from mjws.jit import runtime as jit

# A tiny kernel (compiles in well under a second), distinct per test so that no process has it loaded.
_SOURCE = textwrap.dedent("""\
    import numba
    TAG = {tag!r}
    @numba.njit(nogil=True, cache=True)
    def k(x, out, start, stop):
        for i in range(start, stop):
            out[i] = x[i] * 3.0 + 1.0
    """)


def _load_and_run(cache: Path, tag: str) -> subprocess.Popen[str]:
    code = textwrap.dedent(f"""\
        import warnings, numpy as np
        warnings.simplefilter("error")  # any cache warning (a file thrown away, a folder replaced) fails
        from mjws.jit import runtime
        fn = runtime.kernel_module({_SOURCE.format(tag=tag)!r}).k
        x = np.arange(5.0); out = np.zeros(5)
        fn(x, out, 0, 5)
        print(out.tolist())
        """)
    env = {**os.environ, "MJWS_CACHE_DIR": str(cache)}
    env.pop("NUMBA_CACHE_DIR", None)
    return subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)  # fmt: skip


def test_two_processes_on_an_empty_cache_share_it_cleanly(tmp_path) -> None:
    """Two processes start together on an empty cache folder and write the same kernel: neither warns
    (no file judged damaged or foreign, no folder replaced), both compute the closed form 3x + 1."""
    cache = tmp_path / "cache"
    for rnd in range(2):  # round 1: both compile and save; round 2: both load the saved entry
        procs = [_load_and_run(cache, "pair") for _ in range(2)]
        for p in procs:
            out, err = p.communicate(timeout=300)
            assert p.returncode == 0, err
            assert err == "", (rnd, err)
            assert out.strip() == str([3.0 * i + 1.0 for i in range(5)])
    assert [p.name for p in cache.iterdir() if p.name.endswith(".tmp")] == []  # no temporary file left


def test_subdir_made_by_another_process_meanwhile_is_accepted(tmp_path, monkeypatch) -> None:
    """The race of two workers creating ``__pycache__``: the second one's mkdir fails with FileExistsError;
    it checks the folder as it finds it instead of failing."""
    real_mkdir = os.mkdir

    def racing_mkdir(path, mode=0o777):
        real_mkdir(path, 0o700)  # the other process wins
        real_mkdir(path, mode)  # raises FileExistsError

    monkeypatch.setattr(diskcache.os, "mkdir", racing_mkdir)
    assert diskcache.private_subdir(tmp_path, "__pycache__") is None
    assert (tmp_path / "__pycache__").is_dir()


def test_entry_gone_since_listing_is_no_damage(tmp_path) -> None:
    """A file listed and then renamed away by its writer (numba's ``.tmp.`` files) is no reason to remove
    the module's cache entries."""
    assert diskcache._entry_problem(tmp_path / "m.k-3.py311.nbi") is None
    (tmp_path / "m.k-3.py311.nbi.tmp.abc").write_bytes(b"half written")  # not a pickle yet
    kept = tmp_path / "m.k-3.py311.1.nbc"
    kept.write_bytes(b"\x80\x04K\x01.")  # a well-formed pickle (the int 1)
    (tmp_path / "m.k-3.py311.nbi").write_bytes(b"\x80\x04K\x01.\x80\x04K\x01.")
    assert diskcache.check_numba_files(tmp_path, "m") is None
    assert kept.exists()


def test_kernel_compiled_ahead_is_loaded_not_compiled(tmp_path, monkeypatch) -> None:
    """``compile_ahead`` starts a child that compiles for the given argument types; the first call here
    then loads numba's entry (a cache hit, no compile) and computes the closed form."""
    monkeypatch.setenv("MJWS_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("MJWS_COMPILE_AHEAD", "1")  # whatever the load (by default only with a CPU to spare)
    source = _SOURCE.format(tag=f"ahead-{tmp_path.name}")
    x, out = np.arange(7.0), np.zeros(7)
    assert ahead.compile_ahead(source, "k", (x, out, 0, 7))
    assert not ahead.compile_ahead(source, "k", (x, out, 0, 7))  # one child per module
    fn = jit.kernel_module(source).k  # waits for the child
    fn(x, out, 0, 7)
    np.testing.assert_array_equal(out, 3.0 * x + 1.0)  # exact: one multiply and one add of small integers
    assert sum(fn.stats.cache_hits.values()) == 1
    assert sum(fn.stats.cache_misses.values()) == 0
    assert not ahead.compile_ahead(source, "k", (x, out, 0, 7))  # loaded: nothing to do


def test_kernel_compiled_in_a_thread_is_compiled_once(tmp_path, monkeypatch, capsys) -> None:
    """``compile_in_thread`` compiles in a thread of this process; the first call waits for it (the kernel's lock)
    and compiles nothing more (one overload, one cache miss), computing the closed form. Off with
    ``MJWS_COMPILE_AHEAD=0``; a compile that fails in the thread prints nothing, and the call compiles itself."""
    monkeypatch.setenv("MJWS_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("MJWS_COMPILE_AHEAD", raising=False)
    fn = jit.module_kernel(_SOURCE.format(tag=f"thread-{tmp_path.name}"), "k")
    x, out = np.arange(7.0), np.zeros(7)
    thread = ahead.compile_in_thread(fn, (x, out, 0, 7))
    assert thread is not None
    thread.join()
    assert fn.ready and len(fn.overloads) == 1 and sum(fn.stats.cache_misses.values()) == 1  # the thread compiled
    fn(x, out, 0, 7)  # runs the thread's code: no compile
    np.testing.assert_array_equal(out, 3.0 * x + 1.0)  # exact: one multiply and one add of small integers
    assert sum(fn.stats.cache_misses.values()) == 1 and len(fn.overloads) == 1
    second = jit.module_kernel(_SOURCE.format(tag=f"thread-race-{tmp_path.name}"), "k")
    racing = ahead.compile_in_thread(second, (x, out, 0, 7))
    assert racing is not None
    second(x, out, 0, 7)  # called while the thread may still compile: waits for it (the kernel's lock)
    racing.join()
    assert len(second.overloads) == 1 and sum(second.stats.cache_misses.values()) == 1
    assert ahead.compile_in_thread(fn, (x, out, 0, 7)) is None  # compiled: nothing to do
    other = jit.module_kernel(_SOURCE.format(tag=f"thread-fail-{tmp_path.name}"), "k")
    failed = ahead.compile_in_thread(other, ("not", "arrays", 0, 7))  # numba cannot type it
    assert failed is not None
    failed.join()
    assert not other.ready and capsys.readouterr().err == ""
    other(x, out, 0, 7)
    np.testing.assert_array_equal(out, 3.0 * x + 1.0)
    monkeypatch.setenv("MJWS_COMPILE_AHEAD", "0")
    assert ahead.compile_in_thread(jit.module_kernel(_SOURCE.format(tag="thread-off"), "k"), (x, out, 0, 7)) is None


@pytest.mark.parametrize(
    ("value", "text"),
    [(np.zeros(3, np.uint32), "uint32[::1]"), (np.uint64(5), "uint64"), (3, "int64"), (0.5, "float64"),
     (np.zeros((2, 2)), None), (np.zeros(4)[::2], None), (True, None), ("x", None)],
)  # fmt: skip
def test_type_text(value: object, text: str | None) -> None:
    """What a child can be told: 1-d C-contiguous arrays and plain numbers; anything else is compiled where
    it is called (``None``)."""
    assert ahead.type_text(value) == text


def test_compile_ahead_off_or_without_a_spare_cpu_starts_nothing(monkeypatch) -> None:
    """``MJWS_COMPILE_AHEAD=0``, or by default a machine whose load average leaves no CPU free: no child."""
    source = _SOURCE.format(tag="never-started")
    args = (np.zeros(1), np.zeros(1), 0, 1)
    monkeypatch.setenv("MJWS_COMPILE_AHEAD", "0")
    assert not ahead.compile_ahead(source, "k", args)
    monkeypatch.delenv("MJWS_COMPILE_AHEAD")
    monkeypatch.setattr(ahead.os, "getloadavg", lambda: (1e6, 1e6, 1e6))  # busier than any CPU count
    assert not ahead.spare_cpu()
    assert not ahead.compile_ahead(source, "k", args)
    assert jit._module_name(source) not in jit._ahead


def test_two_processes_needing_the_same_new_kernel_compile_it_once(tmp_path) -> None:
    """Started together on an empty cache, two processes need the same new ``fk`` kernel: the lock file makes
    one compile it (numba's cache miss) and the other wait and load it (a hit); both get the same poses."""
    code = (
        "import numpy as np, mjws\n"
        "from mjws.jit.runtime import robot_kernel\nfrom mjws.jit.kernels import fk_source\n"
        "r = mjws.load_robot('smokie'); T = r.fk(np.full(r.dof, 0.25))\n"
        "k = robot_kernel(r, 'fk', None, fk_source)\n"
        "print(sum(k.stats.cache_hits.values()), sum(k.stats.cache_misses.values()), repr(T[:3, 3].tolist()))\n"
    )
    env = {**os.environ, "MJWS_CACHE_DIR": str(tmp_path / "cache"), "MJWS_COMPILE_AHEAD": "0"}
    env.pop("NUMBA_CACHE_DIR", None)
    procs = [subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE, text=True) for _ in "ab"]
    outs = [p.communicate(timeout=300)[0].split(maxsplit=2) for p in procs]
    assert all(p.returncode == 0 for p in procs)
    assert sorted((int(h), int(m)) for h, m, _ in outs) == [(0, 1), (1, 0)]
    assert outs[0][2] == outs[1][2]


def test_the_dexterity_kernel_compiled_ahead_is_the_one_the_map_uses(tmp_path, monkeypatch) -> None:
    """``dexterity_ahead`` (a study calls it after the workspace) compiles, in a thread, the very kernel and
    signature that ``dexterity_map`` at the same settings then calls: the map compiles nothing more (one overload,
    one cache miss on an empty cache; an argument typed otherwise, tried, fails here), and it equals the map made
    again with ahead-compiling off."""
    from helpers import random_robot
    from mjws.dexterity import sampling

    monkeypatch.setenv("MJWS_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("MJWS_COMPILE_AHEAD", raising=False)
    robot = random_robot(31, prismatic=False)
    thread = sampling.dexterity_ahead(robot, voxel=0.1, directions=50, rolls=4)
    assert thread is not None
    thread.join()
    kernels = [k for key, k in jit._by_robot[robot].items() if key[0].startswith("dx")]
    assert len(kernels) == 1 and kernels[0].ready and sum(kernels[0].stats.cache_misses.values()) == 1
    m = sampling.dexterity_map(robot, 1 << 14, voxel=0.1, directions=50, rolls=4)
    assert len(kernels[0].overloads) == 1 and sum(kernels[0].stats.cache_misses.values()) == 1
    assert [k for key, k in jit._by_robot[robot].items() if key[0].startswith("dx")] == kernels
    assert sampling.dexterity_ahead(robot, voxel=0.1, directions=50, rolls=4) is None  # compiled: nothing to do
    monkeypatch.setenv("MJWS_COMPILE_AHEAD", "0")
    jit._by_robot.pop(robot)  # a fresh kernel object, compiled where needed (the disk cache: a hit)
    again = sampling.dexterity_map(robot, 1 << 14, voxel=0.1, directions=50, rolls=4)
    assert m.hits.sum() > 0 and np.array_equal(m.bits, again.bits) and np.array_equal(m.hits, again.hits)
