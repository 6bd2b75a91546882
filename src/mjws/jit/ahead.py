"""Compiling ahead: kernels that a run needs later are compiled while this one works — in a thread of this process
(:func:`compile_in_thread`, the default for a workspace run's ``fk``) or in a child process (:func:`compile_ahead`,
``MJWS_COMPILE_AHEAD=1``).

numba compiles one function at a time in a process (a global lock), and a new arm's first workspace run
compiles two kernels one after another: the workspace sampler (every draw), then ``fk`` for the plotted points
(``benchmarks/compile.py`` times each).
:func:`compile_ahead` queues a later one for a child process (``python -c``, no ``multiprocessing``: the
caller's ``__main__`` is never imported again; the queue's children run one at a time, so with this process
two compiles run at once). The child compiles for the argument types given and numba writes its disk cache
entry (to a temporary name, then renamed: a reader sees no entry or the whole one).
:func:`mjws.jit.runtime.kernel_module` waits for that child before loading the module, so the first call
finds the entry and loads the machine code instead of compiling: the code a compile here would give (numba
keys the entry on the source, the argument types and the CPU), so the numbers do not change. When the child
fails, numba compiles here as before.

It only pays where a core is free: on a busy machine the two compiles share the cores, and the child's start
(importing numba) is extra work; measured on the shared 2-core machine at load average 2-4, a UR5e's first
run took 21 s with it and 17 s without. So :func:`compile_ahead` starts a child only when the load average leaves a
CPU free (:func:`spare_cpu`), or always with ``MJWS_COMPILE_AHEAD=1``; ``0``: neither a child nor a thread. Since
0.3.10 a workspace run compiles its ``fk`` in a thread by default: it overlaps the sampling (a running kernel holds
no lock) without a second numba to import.
"""

from __future__ import annotations

import atexit
import contextlib
import json
import os
import queue
import subprocess
import sys
import threading
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

from mjws.jit import compiling, runtime

__all__ = ["compile_ahead", "compile_in_thread", "setting", "spare_cpu", "type_text"]


def type_text(value: object) -> str | None:
    """numba's signature text for a kernel argument (``float64[::1]``, ``int64``, ``uint32`` …): a 1-d
    C-contiguous, aligned, writable array of a native number type, a Python ``int`` or ``float``, or a numpy
    number. ``None`` for anything else (the kernel is then compiled where it is called)."""
    if isinstance(value, np.ndarray):
        flags = value.flags
        if value.ndim != 1 or not (flags.c_contiguous and flags.writeable and flags.aligned):
            return None
        return f"{value.dtype.name}[::1]" if value.dtype.isnative and value.dtype.kind in "iuf" else None
    if isinstance(value, (bool, np.bool_)):
        return None
    if isinstance(value, int):
        return "int64" if -(1 << 63) <= value < 1 << 63 else None
    if isinstance(value, float):
        return "float64"
    if isinstance(value, np.generic) and value.dtype.kind in "iuf":
        return value.dtype.name
    return None


def setting() -> str:
    """``MJWS_COMPILE_AHEAD`` as given (stripped): ``"1"`` a child process, ``"0"`` nothing ahead, else the default."""
    return os.environ.get("MJWS_COMPILE_AHEAD", "").strip()


def spare_cpu() -> bool:
    """Whether a CPU is free for a child's compile besides this process: the one-minute load average is at
    most the CPUs this process may use minus 1.5 (``False`` where there is no load average)."""
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):
        return False
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return load <= cpus - 1.5


def compile_ahead(source: str, attr: str, args: tuple[object, ...]) -> bool:
    """Queues compiling function ``attr`` of the kernel module ``source`` for arguments typed like ``args``
    in a child process; the queue's children run one at a time, in order, so with the process itself two
    compiles run at once. Nothing is queued when the module is loaded here already, numba's index for it is
    in the disk cache, it is queued already, an argument's type has no :func:`type_text`, or no CPU is spare
    (see the module doc; ``MJWS_COMPILE_AHEAD``). Returns whether it was queued."""
    mode = setting()
    if mode == "0" or (mode != "1" and not spare_cpu()):
        return False
    types = [type_text(a) for a in args]
    name = runtime._module_name(source)
    runtime.configure_vectors()  # the width this process compiles with, in its environment for the child
    global _worker
    with runtime._lock:
        if name in runtime._loaded or name in runtime._ahead or None in types:
            return False
        folder = runtime._writable_cache()
        if any((folder / "__pycache__").glob(f"{name}.{attr}-*.nbi")):
            return False
        # Written here first: the child finds it whole and leaves it (numba's entry records its mtime).
        runtime._write_source(folder, folder / f"{name}.py", source)
        done = runtime._ahead[name] = threading.Event()
        _queue.put((folder, json.dumps({"source": source, "attr": attr, "types": types}).encode(), done))
        if _worker is None:
            _worker = threading.Thread(target=_work, name="mjws-compile-ahead", daemon=True)
            _worker.start()
        return True


def compile_in_thread(kernel: Callable[..., None], args: tuple[object, ...]) -> threading.Thread | None:
    """Starts ``kernel``'s first compile (or load from the disk cache) for arguments typed like ``args`` in a thread
    of this process, unless ``MJWS_COMPILE_AHEAD=0`` or it is compiled already (or not a
    :class:`~mjws.jit.compiling.OneCompile`). A call meanwhile waits for it (the kernel's own lock), then runs the
    code it compiled; when it failed, that call compiles and reports. Returns the thread, or ``None``.

    This is how a workspace run compiles its plotted points' ``fk`` while its later rounds sample: numba compiles
    one function at a time in a process, but a running kernel holds no lock (``nogil``), and LLVM's passes run
    without the GIL. On the Zen 5 of 0.3.10 a new arm's first ``mjws workspace`` took 3.1–3.3 s against 3.3–3.6 s
    compiling after the sampling, and 3.9–4.0 s with the child process of :func:`compile_ahead`, which pays for
    importing numba again (docs/performance.md, The first run)."""
    if not isinstance(kernel, compiling.OneCompile) or kernel.ready:
        return None
    if setting() == "0":
        return None
    one = kernel

    def first() -> None:
        with contextlib.suppress(Exception):  # the caller's own call compiles again and says why
            one._first(args)

    # Not a daemon: a process ending meanwhile waits for the compile (well under a second) rather than stopping
    # LLVM halfway while the interpreter shuts down.
    thread = threading.Thread(target=first, name="mjws-compile-thread", daemon=False)
    thread.start()
    return thread


_queue: queue.SimpleQueue[tuple[Path, bytes, threading.Event]] = queue.SimpleQueue()
_worker: threading.Thread | None = None
_child: list[subprocess.Popen[bytes]] = []  # the one running now
_TIMEOUT = 900.0  # seconds a child may take (a large kernel on a busy machine takes a minute)


def _work() -> None:
    """The queue's thread: one child per job, one after another; each job's event is set when its child ends
    (whether it compiled or failed: the caller then loads, or compiles itself)."""
    root = str(Path(__file__).resolve().parents[2])  # the folder holding this mjws, whatever the child's path
    code = "from mjws.jit.ahead import _compile_job; _compile_job()"
    while True:
        folder, job, done = _queue.get()
        try:
            env = dict(os.environ, MJWS_CACHE_DIR=str(folder))  # the folder this process chose (or its fallback)
            env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
            if not env.get("NUMBA_CPU_FEATURES"):  # this process compiles with numba's default width: so does the child
                env["MJWS_VECTOR_BITS"] = "256"
            child = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, env=env,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
            _child[:] = [child]
            try:
                child.communicate(job, timeout=_TIMEOUT)
            except subprocess.TimeoutExpired:  # stuck: given up, compiled where it is needed
                child.kill()
                child.wait()
        except OSError:  # no process to spare: compiled where it is needed
            pass
        finally:
            _child.clear()
            done.set()


@atexit.register
def _stop() -> None:
    """A child still compiling when this process ends is stopped (numba writes its files atomically)."""
    for child in list(_child):
        with contextlib.suppress(OSError):
            child.kill()


def _compile_job() -> None:
    """In the child: reads the job (JSON) from stdin and compiles; numba saves the cache entry."""
    from numba.core import sigutils

    job = json.loads(sys.stdin.read())
    args, _ = sigutils.normalize_signature(f"void({', '.join(job['types'])})")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the parent reports cache problems itself
        # A tuple of types, as a call passes it: numba keys the cache entry on that very object.
        with compiling.kernel_opt():
            getattr(runtime.kernel_module(job["source"]), job["attr"]).compile(tuple(args))
