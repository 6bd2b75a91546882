"""Compiling a kernel: at mjws's optimisation level, and once across processes.

* Level and typing: kernels compile at LLVM ``-O2`` (:data:`KERNEL_OPT`), not numba's default ``-O3``: the same
  speed on the kernels benchmarked (``ws``, ``fk``, the dexterity map), the same bits
  (``tests/jit/test_compile_cost.py`` compares), and a third less compile time (``benchmarks/compile.py``); a call's
  typing is memoised (:func:`kernel_opt`). Only mjws's compiles are affected; a ``NUMBA_OPT`` of the user's own is
  kept.
* Once: of several processes that need the same new kernel (test workers on an empty cache), one compiles, the
  others wait on its lock file and load the entry it wrote (:class:`OneCompile`).
"""

from __future__ import annotations

import contextlib
import os
import threading
from collections.abc import Callable, Iterator
from pathlib import Path

from mjws.jit import diskcache

__all__ = ["KERNEL_OPT", "OneCompile", "kernel_opt"]

#: LLVM's optimisation level of mjws's kernels (numba's default is 3): the same machine code speed on the kernels
#: benchmarked (ws, fk, the dexterity map), the same bits (compared), and a shorter compile.
KERNEL_OPT = 2


@contextlib.contextmanager
def kernel_opt() -> Iterator[None]:
    """Compiles inside run as mjws compiles its kernels; other numba code is left as it is.

    Under numba's own compiler lock (no other thread compiles meanwhile), for the duration:

    * the level is :data:`KERNEL_OPT` (numba reads ``config.OPT`` when it builds a module's passes), unless the
      user set ``NUMBA_OPT``;
    * the typing of a call (an operator or a function on given argument types) is looked up in a memo before
      numba tries its templates one by one — numba does that again at every call site and every round of type
      inference, which was 40 % of a ``ws`` kernel's compile. The key holds the function's type, the typing
      context, the argument types (literals included) and how many templates the function has (an overload
      registered later is seen); failures are not kept. The LLVM IR is the same with and without it
      (``tests/jit/test_compile_cost.py``);
    * numba's messages of failed template attempts are plain text, not coloured (their colouring cost a second
      per large kernel; they are dropped when another template matches).

    ``MJWS_TYPING_MEMO=0`` turns the memo off."""
    from numba.core import config
    from numba.core.compiler_lock import global_compiler_lock

    with global_compiler_lock, contextlib.ExitStack() as stack:
        level, old = getattr(config, "_OptLevel", None), getattr(config, "OPT", None)
        if level is not None and isinstance(old, int) and not os.environ.get("NUMBA_OPT"):
            setattr(config, "OPT", level(KERNEL_OPT))  # noqa: B010 (numba's config attributes are set at its import)
            stack.callback(setattr, config, "OPT", old)
        if os.environ.get("MJWS_TYPING_MEMO", "1") != "0":
            stack.enter_context(_typing_memo())
        stack.enter_context(_plain_messages())
        yield


_MEMO: dict[tuple[object, ...], object] = {}


@contextlib.contextmanager
def _typing_memo() -> Iterator[None]:
    try:
        from numba.core.types.functions import BaseFunction
    except ImportError:  # another numba: its own typing
        yield
        return
    real = BaseFunction.get_call_type

    def get_call_type(self, context, args, kws):
        try:
            key = (self, context, len(self.templates), tuple(args), tuple(sorted(kws.items())))
            sig = _MEMO.get(key)
        except TypeError:  # an unhashable argument type: numba's way
            return real(self, context, args, kws)
        if sig is None:
            sig = real(self, context, args, kws)  # raises when nothing matches: not kept
            if sig is not None:
                _MEMO[key] = sig
        return sig

    BaseFunction.get_call_type = get_call_type  # type: ignore[method-assign]
    try:
        yield
    finally:
        BaseFunction.get_call_type = real  # type: ignore[method-assign]


class _Plain:
    """numba's colour scheme interface, returning the text as it is."""

    def code(self, msg: str) -> str:
        return msg

    errmsg = filename = indicate = highlight = reset = code


@contextlib.contextmanager
def _plain_messages() -> Iterator[None]:
    """numba's colour scheme swapped for :class:`_Plain` where numba keeps it: the instance ``termcolor()`` returns,
    and the copies some of its modules took at import."""
    import importlib

    plain, undo = _Plain(), []
    for name, attr in (("numba.core.errors", "_termcolor_inst"), ("numba.core.typing.typeof", "_termcolor"),
                       ("numba.core.typeinfer", "_termcolor"), ("numba.core.ir", "_termcolor")):  # fmt: skip
        try:
            module = importlib.import_module(name)
        except ImportError:
            continue
        if hasattr(module, attr):
            undo.append((module, attr, getattr(module, attr)))
            setattr(module, attr, plain)
    try:
        yield
    finally:
        for module, attr, old in undo:
            setattr(module, attr, old)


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

                fd = os.open(self.lock, os.O_RDWR | os.O_CREAT | diskcache.NOFOLLOW, 0o600)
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
