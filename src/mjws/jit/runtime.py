"""Compiling, caching and running the generated kernels: the disk cache, module loading, threads.

Each generated kernel is a Python module whose source :mod:`mjws.jit.kernels` writes for one DH
table. It is saved under the cache folder, named by the hash of its source, and compiled by
numba with ``cache=True``, so a later process loads the machine code instead of compiling
again. Kernels release the GIL; :func:`run_chunks` spreads one call over a thread pool.

Cache folder: ``$MJWS_CACHE_DIR``, else ``$XDG_CACHE_HOME/mjws``, else ``~/.cache/mjws``, created ``0700``; when
that is not private or not writable, a private per-user folder under the system's temporary folder (the rules,
and what is never opened, in :mod:`mjws.jit.diskcache`).
Threads: ``$MJWS_NUM_THREADS``, else ``$NUMBA_NUM_THREADS``, else the CPUs this process may use.
Compiling: once across processes, at LLVM ``-O2`` (:mod:`mjws.jit.compiling`).
Vector width: 512 bits on a CPU with AVX-512 unless ``MJWS_VECTOR_BITS=256`` (numba's own default prefers 256
bits there), applied before numba is first imported: :mod:`mjws.jit.vectors`.
Compiling ahead (:mod:`mjws.jit.ahead`): a child process compiles a kernel that the run needs later;
:func:`kernel_module` waits for it and loads what it wrote to the disk cache.
"""

from __future__ import annotations

import atexit
import contextlib
import hashlib
import importlib.util
import itertools
import os
import shutil
import sys
import tempfile
import threading
import warnings
import weakref
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING

from mjws.core.limits import MAX_THREADS
from mjws.errors import ArgumentError, MjwsWarning
from mjws.jit import diskcache
from mjws.jit.compiling import OneCompile
from mjws.jit.names import single_assignment
from mjws.jit.vectors import configure_vectors

if TYPE_CHECKING:
    from mjws.kinematics.robot import Robot

__all__ = [
    "BLOCK",
    "cache_dir",
    "configure_vectors",
    "kernel_module",
    "module_kernel",
    "num_threads",
    "robot_kernel",
    "run_chunks",
]

BLOCK = 256  # poses per block of the structure-of-arrays loops; chunk starts are multiples of it
_lock = threading.Lock()
_loaded: dict[str, ModuleType] = {}
_pool: ThreadPoolExecutor | None = None


def cache_dir() -> Path:
    """Where generated kernel modules and numba's cache files live (see the module doc)."""
    env = os.environ.get("MJWS_CACHE_DIR")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "mjws"


def num_threads() -> int:
    """Worker threads for compiled kernels: ``$MJWS_NUM_THREADS``, else ``$NUMBA_NUM_THREADS``, else the CPUs."""
    for var in ("MJWS_NUM_THREADS", "NUMBA_NUM_THREADS"):
        value = os.environ.get(var)
        if value:
            n = int(value) if value.strip().isdigit() else 0
            if not 1 <= n <= MAX_THREADS:
                raise ArgumentError(f"{var} must be an integer in 1..{MAX_THREADS}, got {value!r}")
            return n
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return min(max(1, cpus), MAX_THREADS)


def run_chunks(fn: Callable[[int, int], object], n: int, *, align: int = BLOCK, min_chunk: int = 4096) -> list[object]:
    """Runs ``fn(start, stop)`` over ``0:n`` split into contiguous chunks, one per thread.

    ``fn`` must release the GIL (a ``nogil`` numba kernel). Chunk starts are
    multiples of ``align``. Returns the results in chunk order, so a reduction over
    them does not depend on the thread count when the chunks do not.
    """
    global _pool
    threads = num_threads()
    nchunk = max(1, min(threads, n // min_chunk))
    bounds = [min(n, (n * c // nchunk + align - 1) // align * align) for c in range(nchunk)] + [n]
    spans = [(a, b) for a, b in itertools.pairwise(bounds) if b > a]
    if len(spans) <= 1:
        return [fn(a, b) for a, b in spans]
    with _lock:
        if _pool is None or _pool._max_workers < threads:
            _pool = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="mjws")
        pool = _pool
    try:
        return list(pool.map(lambda ab: fn(*ab), spans))
    except RuntimeError as exc:
        if "thread" not in str(exc):
            raise
        raise ArgumentError(f"cannot start {threads} threads ({exc}): set MJWS_NUM_THREADS lower") from None


_warned_fallback = False
_chosen: dict[str, Path] = {}  # the fallback chosen for a cache folder, once per process
_cache_lock = threading.Lock()


def _warn(message: str) -> None:
    warnings.warn(message, MjwsWarning, stacklevel=3)


def _writable_cache() -> Path:
    """The cache folder to use (:func:`cache_dir` when it is private and writable, see
    :mod:`mjws.jit.diskcache`), else a private fallback: ``$TMPDIR/mjws-cache-<uid>`` when that is ours, else
    a fresh ``mkdtemp`` folder for this process. One warning per process says which and why."""
    global _warned_fallback
    folder = cache_dir()
    try:
        return diskcache.make_private(folder)
    except diskcache.NotPrivate as exc:
        why = f"is not private ({exc})"
    except OSError as exc:  # a read-only home, a file on the way
        why = f"is not writable ({exc.strerror or exc})"
    with _cache_lock:
        fallback = _chosen.get(str(folder))
        if fallback is None:
            uid = os.getuid() if hasattr(os, "getuid") else "user"
            shared = Path(tempfile.gettempdir()) / f"mjws-cache-{uid}"
            try:
                fallback = diskcache.make_private(shared)
            except (diskcache.NotPrivate, OSError):  # another user made it first: one of our own, for this run
                fallback = Path(tempfile.mkdtemp(prefix=f"mjws-cache-{uid}-"))
                atexit.register(shutil.rmtree, fallback, True)
            _chosen[str(folder)] = fallback
    if not _warned_fallback:
        _warned_fallback = True
        _warn(f"kernel cache {folder} {why}; caching kernels in {fallback}")
    return fallback


def _write_source(folder: Path, path: Path, source: str) -> None:
    """Writes the module whole (numba keys its cache on the file's content); repairs what is there. A file
    that is not a regular file of the current user is replaced unread."""
    data = source.encode()
    try:
        st: os.stat_result | None = os.lstat(path)
    except FileNotFoundError:
        st = None
    if st is not None:
        why = diskcache.file_problem(st)
        if why is None:
            with contextlib.suppress(OSError), open(os.open(path, os.O_RDONLY | diskcache.NOFOLLOW), "rb") as fh:
                if fh.read(len(data) + 1) == data:
                    return
            _warn(f"kernel cache file {path} did not hold its kernel; rewriting it")
        else:
            _warn(f"kernel cache path {path} {why}; replacing it")
            _remove(path)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.stem}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        if st is None:  # a new file: the first of several processes writing it wins, the file is never
            try:  # replaced under another's feet (numba's entry records the file's mtime)
                os.link(tmp, path)
                return
            except FileExistsError:
                return _write_source(folder, path, source)  # written meanwhile: checked like any other
            except OSError:  # no hard links here
                pass
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        with contextlib.suppress(FileNotFoundError):
            path.unlink()


def kernel_module(source: str, *, rename: bool = True) -> ModuleType:
    """Imports (writing it first if needed) the generated module with this exact source.

    Its temporaries are given single-assignment names first (:func:`mjws.jit.names.single_assignment`: the same
    code, a shorter compile); ``rename=False`` leaves them (for comparisons: the module is known by ``source``,
    so give such a source a comment of its own).

    The module is compiled from ``source`` itself, never from a ``.pyc``; numba's cache files are used
    only when they are the current user's and well formed (:mod:`mjws.jit.diskcache`). A damaged or foreign
    cache entry (the module file, numba's index or data) is removed and rebuilt, with one
    :class:`~mjws.errors.MjwsWarning`.
    """
    name = _module_name(source)
    _wait_ahead(name)  # a child compiling it ahead: its cache entry is what we load
    with _lock:
        mod = _loaded.get(name)
        if mod is not None:
            return mod
        folder = _writable_cache()
        path = folder / f"{name}.py"
        if rename:
            source = single_assignment(source)
        _write_source(folder, path, source)
        if why := diskcache.private_subdir(folder, "__pycache__"):  # before numba looks into it
            _warn(f"kernel cache folder {folder / '__pycache__'} {why.removeprefix('it ')}; replaced it")
        configure_vectors()
        spec = importlib.util.spec_from_file_location(name, path)
        if spec is None:  # pragma: no cover - importlib contract
            raise ImportError(f"cannot load generated kernel {path}")
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        exec(compile(source, str(path), "exec"), mod.__dict__)  # mjws's own source, from memory: no .pyc read
        for message in diskcache.guard_numba_caches(mod, name, folder / "__pycache__"):
            _warn(message)  # before numba's first call, which loads its index and data
        _loaded[name] = mod
        return mod


def _module_name(source: str) -> str:
    return f"mjws_kernel_{hashlib.sha256(source.encode()).hexdigest()[:20]}"


_ahead: dict[str, threading.Event] = {}  # module name → set when the child compiling it ahead ended (jit.ahead)


def _wait_ahead(name: str) -> None:
    with _lock:
        done = _ahead.pop(name, None)
    if done is not None:
        done.wait()


_by_robot: weakref.WeakKeyDictionary[Robot, dict[tuple[str, int | None], Callable[..., None]]] = (
    weakref.WeakKeyDictionary()
)


def robot_kernel(
    robot: Robot,
    kind: str,
    frame: int | None,
    make_source: Callable[[Robot, int | None], str],
    attr: str | None = None,
) -> Callable[..., None]:
    """The compiled function ``attr`` (default ``kind``) of ``make_source(robot, frame)``, memoised per robot."""
    with _lock:
        table = _by_robot.setdefault(robot, {})
        fn = table.get((kind, frame))
    if fn is None:
        source = make_source(robot, frame)
        lock = _writable_cache() / f"{_module_name(source)}.lock"
        fn = OneCompile(getattr(kernel_module(source), attr or kind), lock)
        with _lock:
            table[(kind, frame)] = fn
    return fn


def module_kernel(source: str, attr: str) -> Callable[..., None]:
    """The function ``attr`` of the module ``source`` (a fixed kernel of mjws's own), compiled once across processes
    and at :data:`mjws.jit.compiling.KERNEL_OPT`, as :func:`robot_kernel`'s are."""
    name = _module_name(source)
    with _lock:
        fn = _fixed.get((name, attr))
    if fn is None:
        fn = OneCompile(getattr(kernel_module(source), attr), _writable_cache() / f"{name}.lock")
        with _lock:
            fn = _fixed.setdefault((name, attr), fn)
    return fn


_fixed: dict[tuple[str, str], Callable[..., None]] = {}
