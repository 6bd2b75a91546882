"""Compiling ahead: a kernel that a run needs later is compiled in a child process while this one works.

numba compiles one function at a time in a process (a global lock), and a new arm's first workspace run
compiles three kernels one after another (the uniform and refinement samplers, then ``fk`` for the plotted
points: 8, 11 and 1.6 s on the project's 2-core machine). :func:`compile_ahead` hands a later one to a
child process (``python -c``, no ``multiprocessing``: the caller's ``__main__`` is never imported again),
which compiles it for the argument types given and lets numba write its disk cache entry (:mod:`numba`'s
files are written to a temporary name and renamed: a reader sees the old entry or the whole new one).
:func:`mjws.jit.runtime.kernel_module` waits for that child before loading the module, so the first call
finds the entry and loads the machine code instead of compiling: the same code a compile here would give
(numba keys the entry on the source, the argument types and the CPU), so the numbers do not change. When
the child fails, numba compiles here as before. ``MJWS_COMPILE_AHEAD=0`` turns it off.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np

from mjws.jit import runtime

__all__ = ["compile_ahead", "type_text"]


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


def compile_ahead(source: str, attr: str, args: tuple[object, ...]) -> bool:
    """Starts compiling function ``attr`` of the kernel module ``source`` for arguments typed like ``args``
    in a child process. Nothing is started when the module is loaded here already, numba's index for it is
    in the disk cache, a child compiles it already, an argument's type has no :func:`type_text`, or
    ``MJWS_COMPILE_AHEAD=0``. Returns whether a child was started."""
    if os.environ.get("MJWS_COMPILE_AHEAD", "1").strip() == "0":
        return False
    types = [type_text(a) for a in args]
    name = runtime._module_name(source)
    with runtime._lock:
        for done in [k for k, child in runtime._ahead.items() if child.poll() is not None]:
            del runtime._ahead[done]  # reaped: finished children no one waited for
        if name in runtime._loaded or name in runtime._ahead or None in types:
            return False
        folder = runtime._writable_cache()
        if any((folder / "__pycache__").glob(f"{name}.{attr}-*.nbi")):
            return False
        # Written here first: the child finds it whole and leaves it (numba's entry records its mtime).
        runtime._write_source(folder, folder / f"{name}.py", source)
        env = dict(os.environ, MJWS_CACHE_DIR=str(folder))  # the folder this process chose, fallback included
        root = str(Path(__file__).resolve().parents[2])  # the folder holding this mjws, whatever the child's path
        env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
        job = json.dumps({"source": source, "attr": attr, "types": types}).encode()
        code = "from mjws.jit.ahead import _compile_job; _compile_job()"
        try:
            child = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, env=env,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
            assert child.stdin is not None
            child.stdin.write(job)
            child.stdin.close()
        except OSError:  # no process to spare: compiled here when needed
            return False
        runtime._ahead[name] = child
        return True


def _compile_job() -> None:
    """In the child: reads the job (JSON) from stdin and compiles; numba saves the cache entry."""
    from numba.core import sigutils

    job = json.loads(sys.stdin.read())
    args, _ = sigutils.normalize_signature(f"void({', '.join(job['types'])})")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the parent reports cache problems itself
        # A tuple of types, as a call passes it: numba keys the cache entry on that very object.
        getattr(runtime.kernel_module(job["source"]), job["attr"]).compile(tuple(args))
