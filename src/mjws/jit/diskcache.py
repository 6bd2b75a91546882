"""The kernel cache on disk, kept like ``~/.ssh``: private folders, and only the current user's files opened.

A cache folder is used only when it is *private*: a folder owned by the current user that neither its group
nor others may write, below folders that each belong to the user or to root and that nobody else may write
(a sticky folder such as ``/tmp`` excepted), up to the first one the user owns; no symlink on the way may
belong to anyone else. A new folder is created ``0700``. Inside it mjws opens no file that is not a regular
file of the current user (numba's index and data, a kernel's source); anything else is removed, with one
warning, and rebuilt. Python's bytecode (``__pycache__/*.pyc``) is never read: :mod:`mjws.jit.runtime`
compiles each kernel from the source it generated, in memory. numba's files are checked for damage without
unpickling them: :mod:`pickletools` walks their opcodes (what numba would load is only ever a file we wrote).
A probe file that tests writing is created with ``O_EXCL | O_NOFOLLOW`` under a random name.
"""

from __future__ import annotations

import contextlib
import os
import pickletools
import secrets
import shutil
import stat
from pathlib import Path
from types import ModuleType

__all__ = [
    "NOFOLLOW",
    "NotPrivate",
    "check_numba_files",
    "file_problem",
    "guard_numba_caches",
    "make_private",
    "not_private",
    "private_subdir",
]

_UID: int | None = os.getuid() if hasattr(os, "getuid") else None  # None: no owners to compare (Windows)
#: ``os.O_NOFOLLOW`` where the platform has it (a symlink in a cache path is never followed), else 0.
NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_WRITABLE = stat.S_IWGRP | stat.S_IWOTH


class NotPrivate(Exception):
    """A cache folder that is not private (the message says why)."""


def _owner_problem(st: os.stat_result, what: str) -> str | None:
    if _UID is not None and st.st_uid != _UID and not (what != "it" and st.st_uid == 0):
        return f"{what} is owned by uid {st.st_uid}, not by you (uid {_UID})"
    return None


def _mode_problem(st: os.stat_result, what: str, *, sticky_ok: bool) -> str | None:
    if _UID is None or not st.st_mode & _WRITABLE or (sticky_ok and st.st_mode & stat.S_ISVTX):
        return None
    who = "its group" if st.st_mode & _WRITABLE == stat.S_IWGRP else "others"
    sticky = " without the sticky bit" if sticky_ok else ""
    return f"{what} is writable by {who}{sticky} (mode {stat.S_IMODE(st.st_mode):o})"


def file_problem(st: os.stat_result) -> str | None:
    """Why a cache file with this ``lstat`` must not be opened (not a regular file, another user's), or ``None``."""
    if not stat.S_ISREG(st.st_mode):
        return "is not a file"
    return _owner_problem(st, "it")


def not_private(folder: Path) -> str | None:
    """Why ``folder`` (which exists) is not private, or ``None`` when it is (see the module doc)."""
    probe = Path(os.path.abspath(folder))
    for link in (probe, *probe.parents):  # a symlink on the way that another user could turn elsewhere
        st = os.lstat(link)
        if stat.S_ISLNK(st.st_mode) and (why := _owner_problem(st, f"the symlink {link}")):
            return why
    real = Path(os.path.realpath(folder))
    st = os.stat(real)
    if not stat.S_ISDIR(st.st_mode):
        return "it is not a folder"
    if why := _owner_problem(st, "it") or _mode_problem(st, "it", sticky_ok=False):
        return why
    for parent in real.parents:
        st = os.stat(parent)
        what = f"the folder {parent} above it"
        if why := _owner_problem(st, what) or _mode_problem(st, what, sticky_ok=True):
            return why
        if _UID is None or st.st_uid == _UID:
            break
    return None


def make_private(folder: Path) -> Path:
    """``folder`` created ``0700`` if absent, checked private and writable; returns its real path.

    Raises:
        NotPrivate: It is not private.
        OSError: It cannot be created or written.
    """
    if not os.path.lexists(folder):
        folder.parent.mkdir(parents=True, exist_ok=True)
        with contextlib.suppress(FileExistsError):
            os.mkdir(folder, 0o700)
    why = not_private(folder)
    if why is not None:
        raise NotPrivate(why)
    real = Path(os.path.realpath(folder))
    probe = real / f".probe-{secrets.token_hex(8)}"
    fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL | NOFOLLOW, 0o600)
    os.close(fd)
    os.unlink(probe)
    return real


def _quarantine(path: Path) -> None:
    """Removes ``path`` (a file, link or folder) from a folder of ours: renamed aside first, which needs
    only our folder's permission, then deleted as far as we may."""
    aside = path.with_name(f".{path.name}.bad-{secrets.token_hex(4)}")
    os.rename(path, aside)
    if stat.S_ISDIR(os.lstat(aside).st_mode):
        shutil.rmtree(aside, ignore_errors=True)
    else:
        with contextlib.suppress(OSError):
            os.unlink(aside)


def private_subdir(folder: Path, name: str) -> str | None:
    """Makes ``folder/name`` a private folder of ours (created ``0700``; anything else there is removed first).
    Returns what was wrong with the old one, or ``None``."""
    path = folder / name
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        try:
            os.mkdir(path, 0o700)
            return None
        except FileExistsError:  # another process (a second test worker) made it meanwhile: checked as theirs
            st = os.lstat(path)
    why: str | None = "was not a folder"
    if stat.S_ISDIR(st.st_mode) and not stat.S_ISLNK(st.st_mode):
        why = _owner_problem(st, "it") or _mode_problem(st, "it", sticky_ok=False)
        if why is None:
            return None
    _quarantine(path)
    os.mkdir(path, 0o700)
    return why


class _Null:
    def write(self, text: str) -> int:
        return len(text)


def _well_formed(fh: object, count: int) -> None:
    """``count`` pickles in a row, each starting with a protocol mark, whose opcodes and stack are consistent.
    :func:`pickletools.dis` reads them as data: nothing is imported or called."""
    for _ in range(count):
        ops = pickletools.genops(fh)  # type: ignore[arg-type]
        first = next(ops, None)
        if first is None or first[0].name != "PROTO":
            raise ValueError("not a pickle")
        fh.seek(first[2])  # type: ignore[attr-defined]
        pickletools.dis(fh, out=_Null())  # type: ignore[arg-type]


def _entry_problem(path: Path) -> str | None:
    """Why numba must not load ``path`` (another user's file, not a file, damaged), or ``None``."""
    try:
        fd = os.open(path, os.O_RDONLY | NOFOLLOW | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:  # gone since the folder was listed (another process's temporary file renamed)
        return None
    except OSError as exc:
        return f"cannot be opened ({exc.strerror})"
    with os.fdopen(fd, "rb") as fh:
        if why := file_problem(os.fstat(fd)):
            return why
        if path.suffix in (".nbi", ".nbc"):
            try:
                _well_formed(fh, 2 if path.suffix == ".nbi" else 1)
            except Exception as exc:  # any damage at all: the entry is rebuilt, never trusted
                return f"was damaged ({type(exc).__name__})"
    return None


def check_numba_files(folder: Path, name: str) -> str | None:
    """Checks the files of module ``name`` in the cache folder ``folder`` (numba's ``.nbi``/``.nbc``, any
    bytecode); if one is another user's, not a regular file or damaged, removes them all (numba rebuilds).
    Returns the one-line reason, or ``None`` when all is well."""
    try:
        entries = sorted(e.name for e in os.scandir(folder) if e.name.startswith(f"{name}."))
    except FileNotFoundError:
        return None
    for entry in entries:
        if ".tmp." in entry:  # numba's file being written by another process (renamed into place when whole)
            continue
        why = _entry_problem(folder / entry)
        if why is not None:
            for other in entries:
                with contextlib.suppress(FileNotFoundError):
                    _quarantine(folder / other)
            return f"kernel cache entry {folder / entry} {why.removeprefix('it ')}; removed it, recompiling"
    return None


def guard_numba_caches(mod: ModuleType, name: str, checked: Path) -> list[str]:
    """For each numba function of module ``name``, the folder numba will load it from (its ``__pycache__``,
    or ``$NUMBA_CACHE_DIR``): a folder other than ``checked`` (already made private) that is not private gets
    the function's disk cache turned off; then the files there are checked. Returns the warnings."""
    warnings: list[str] = []
    verdicts: dict[Path, str | None] = {}
    for obj in list(vars(mod).values()):
        folder = getattr(getattr(obj, "_cache", None), "_cache_path", None)
        if not isinstance(folder, str) or getattr(getattr(obj, "py_func", None), "__module__", None) != name:
            continue
        where = Path(folder)
        if where not in verdicts:
            try:
                why = None if where == checked else not_private(where)
            except OSError as exc:
                why = f"cannot be checked ({exc.strerror})"
            if why is not None:
                warnings.append(f"kernel cache folder {where} is not private ({why}); compiling without it")
            elif damage := check_numba_files(where, name):
                warnings.append(damage)
            verdicts[where] = why
        if verdicts[where] is not None:
            from numba.core.caching import NullCache

            obj._cache = NullCache()
    return warnings
