"""Compiling a kernel: at mjws's optimisation level, and once across processes.

* Level: kernels compile at LLVM ``-O2`` (:data:`KERNEL_OPT`), not numba's default ``-O3``: the same speed on the
  kernels benchmarked (``ws``, ``fk``, the dexterity map), the same bits (``tests/jit/test_compile_cost.py``
  compares), and a third less compile time (``benchmarks/compile.py``). Only mjws's compiles are affected
  (:func:`kernel_opt`); a ``NUMBA_OPT`` of the user's own is kept.
* Once: of several processes that need the same new kernel (test workers on an empty cache), one compiles, the
  others wait on its lock file and load the entry it wrote (:class:`OneCompile`).
"""

from __future__ import annotations

import contextlib
import os
import threading
from collections.abc import Callable, Iterator
from pathlib import Path

__all__ = ["KERNEL_OPT", "OneCompile", "kernel_opt"]

_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
#: LLVM's optimisation level of mjws's kernels (numba's default is 3): the same machine code speed on the kernels
#: benchmarked (ws, fk, the dexterity map), the same bits (compared), and a shorter compile.
KERNEL_OPT = 2


@contextlib.contextmanager
def kernel_opt() -> Iterator[None]:
    """Compiles inside run at :data:`KERNEL_OPT` unless ``NUMBA_OPT`` is set; other numba code keeps its level.

    numba reads its ``config.OPT`` when it builds a module's optimisation passes, so the level is swapped for the
    duration, under numba's own compiler lock (no other thread compiles meanwhile)."""
    if os.environ.get("NUMBA_OPT"):
        yield
        return
    from numba.core import config
    from numba.core.compiler_lock import global_compiler_lock

    level, old = getattr(config, "_OptLevel", None), getattr(config, "OPT", None)
    if level is None or not isinstance(old, int):  # another numba: its default
        yield
        return
    with global_compiler_lock:
        setattr(config, "OPT", level(KERNEL_OPT))  # noqa: B010 (numba's config attributes are set at its import)
        try:
            yield
        finally:
            setattr(config, "OPT", old)  # noqa: B010


class OneCompile:
    """A kernel whose first compile (or load from the disk cache) holds a lock file in the cache folder: of
    several processes that need the same new kernel at once (test workers on an empty cache), one compiles and
    the others wait, then load its entry instead of compiling it too. Other attributes are the kernel's."""

    def __init__(self, fn: Callable[..., None], lock: Path) -> None:
        self.fn, self.lock, self.ready, self.guard = fn, lock, False, threading.Lock()

    def __call__(self, *args: object) -> None:
        if not self.ready:
            self._first(args)
        self.fn(*args)

    def __getattr__(self, name: str) -> object:
        return getattr(self.fn, name)

    def _first(self, args: tuple[object, ...]) -> None:
        import numba

        types = tuple(numba.typeof(a) for a in args)  # what numba's call would compile for
        with self.guard:
            if self.ready:
                return
            try:
                import fcntl

                fd = os.open(self.lock, os.O_RDWR | os.O_CREAT | _NOFOLLOW, 0o600)
            except (ImportError, OSError):  # no locks here (Windows, a read-only cache): compiled unguarded
                fd = -1
            try:
                if fd >= 0:
                    fcntl.flock(fd, fcntl.LOCK_EX)
                with kernel_opt():
                    self.fn.compile(types)  # type: ignore[attr-defined]
            finally:
                if fd >= 0:
                    os.close(fd)  # releases the lock
            self.ready = True
