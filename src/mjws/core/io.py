"""Writing files whole or not at all, and only where a file belongs.

Every file mjws writes goes through :func:`atomic_open`: a temporary sibling, renamed over the
target when complete. A target that exists and is not a regular file (a device such as
``/dev/null``, a folder, a pipe) is refused rather than replaced, and a failure (no permission,
a full disk) names the user's path, never the temporary file. :func:`check_output_file` and
:func:`check_output_dir` say the same before a long run starts, and refuse an output that is one of
the command's inputs (:func:`check_not_input`, by ``os.path.samefile``) or whose suffix is not that of
what is written. Every file mjws reads must be a regular file (:func:`input_problem`): a FIFO or a
device would block ``open()`` forever or never end.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import stat
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import IO, Any

from mjws.errors import ArgumentError

__all__ = [
    "atomic_open",
    "atomic_write_bytes",
    "atomic_write_text",
    "check_input_file",
    "check_not_input",
    "check_not_inside",
    "check_output_dir",
    "check_output_file",
    "input_problem",
    "json_text",
    "replace_dir",
]


def _not_regular(path: Path) -> str | None:
    """Why ``path`` cannot be replaced by a file (``None`` when it is absent or a regular file)."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return None
    except OSError as exc:
        return f"cannot be checked ({exc.strerror})"
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "is a folder, not a file"
    return "is not a regular file (a device, pipe or socket): mjws writes only regular files"


Inputs = Iterable[str | Path | None]


def input_problem(path: str | Path) -> str | None:
    """Why ``path`` cannot be read as an input file (``None`` when it is a regular file, or a link to one):
    absent, a folder, or a FIFO, device or socket, checked with ``os.stat`` before anything opens it."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return "no such file"
    except OSError as exc:
        return f"cannot be read ({exc.strerror})"
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "is a folder, not a file"
    kind = "a FIFO" if stat.S_ISFIFO(mode) else "a socket" if stat.S_ISSOCK(mode) else "a device"
    return f"is {kind}, not a regular file: mjws reads only regular files"


def check_input_file(path: str | Path) -> Path:
    """``path`` as a :class:`Path` if it is a regular file, else an :class:`ArgumentError` naming it."""
    why = input_problem(path)
    if why is not None:
        raise ArgumentError(f"{path}: {why}")
    return Path(path)


def check_not_input(path: str | Path, inputs: Inputs) -> None:
    """Refuses an output ``path`` that is the same file as one of ``inputs`` (``os.path.samefile``: through
    links, relative paths, other spellings); absent files are never the same."""
    for source in inputs:
        if source is None:
            continue
        try:
            same = os.path.samefile(path, source)
        except (OSError, ValueError):
            continue
        if same:
            raise ArgumentError(
                f"{path}: is the input {source}; mjws never writes over what it reads, choose another output path"
            )


def check_not_inside(folder: str | Path, inputs: Inputs) -> None:
    """Refuses an output ``folder`` that is replaced whole and holds one of ``inputs``."""
    root = os.path.realpath(folder)
    for source in inputs:
        if source is not None and os.path.realpath(source).startswith(root + os.sep):
            raise ArgumentError(
                f"{folder}: holds the input {source} and would be replaced; choose another output folder"
            )


def check_output_file(
    path: str | Path, *, inputs: Inputs = (), suffixes: tuple[str, ...] = (), what: str = "", parent_made: bool = False
) -> Path:
    """Refuses, before any work, an output path that could not be written: a non-regular target, a
    missing folder (unless ``parent_made``: the writer creates it), a folder without write permission,
    one of the ``inputs``, or a suffix (any case) not in ``suffixes`` (where given; ``what`` names what is
    written).

    Raises:
        ArgumentError: Naming ``path`` and what is wrong.
    """
    target = Path(path)
    why = _not_regular(target)
    if why is not None:
        raise ArgumentError(f"{path}: {why}")
    check_not_input(target, inputs)
    if suffixes and target.suffix.lower() not in suffixes:
        ends = " or ".join(suffixes)
        got = repr(target.suffix) if target.suffix else "no suffix"
        raise ArgumentError(f"{path}: {what or 'the output'} is written as {ends}; give a path ending in {ends}, "
                            f"not {got}")  # fmt: skip
    if parent_made:
        check_output_dir(target.parent)
        return target
    parent = target.parent
    if not parent.is_dir():
        raise ArgumentError(f"{path}: the folder {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ArgumentError(f"{path}: the folder {str(parent)!r} is not writable")
    return target


def check_output_dir(path: str | Path) -> Path:
    """Refuses an output folder that exists as something else, or whose nearest existing ancestor
    cannot be written (the folder itself is created by the writes)."""
    target = Path(path)
    if target.exists() and not target.is_dir():
        raise ArgumentError(f"{path}: exists and is not a folder")
    probe = target
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise ArgumentError(f"{path}: {str(probe)!r} is not a folder")
    if not os.access(probe if probe.exists() else Path("."), os.W_OK | os.X_OK):
        raise ArgumentError(f"{path}: the folder {str(probe)!r} is not writable")
    return target


@contextlib.contextmanager
def atomic_open(path: str | Path, mode: str = "wb") -> Iterator[IO[Any]]:
    """Opens a temporary file beside ``path``; renames it over ``path`` only if the block succeeds.

    A failure inside the block (or a crash) leaves an earlier ``path`` untouched. Text modes
    write UTF-8, whatever the locale.

    Raises:
        ArgumentError: ``path`` exists and is not a regular file.
        OSError: The file system refused (its message names ``path``).
    """
    target = Path(path)
    why = _not_regular(target)
    if why is not None:
        raise ArgumentError(f"{path}: {why}")
    tmp: str | None = None
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
        with os.fdopen(fd, mode, encoding=None if "b" in mode else "utf-8") as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
        tmp = None
    except OSError as exc:
        if exc.errno is None:
            raise
        raise OSError(exc.errno, f"cannot write {target}: {exc.strerror}") from None
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Writes ``text`` (UTF-8) to ``path`` atomically; returns the path."""
    with atomic_open(path, "w") as fh:
        fh.write(text)
    return Path(path)


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Writes ``data`` to ``path`` atomically; returns the path."""
    with atomic_open(path, "wb") as fh:
        fh.write(data)
    return Path(path)


def replace_dir(new: Path, target: Path) -> None:
    """Puts the complete folder ``new`` at ``target`` (a sibling), replacing an earlier ``target`` whole.

    The old folder is renamed aside first and removed after: a crash between the two renames leaves
    it complete under a ``.<name>.old-*`` name, never mixed with the new files.
    """
    old: Path | None = None
    if target.exists() or target.is_symlink():
        if not target.is_dir() or target.is_symlink():
            raise ArgumentError(f"{target}: exists and is not a folder")
        old = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}.old-"))
        os.replace(target, old)  # over the empty placeholder folder
    os.replace(new, target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def _finite(obj: Any) -> Any:
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def json_text(obj: Any) -> str:
    """Strict JSON (RFC 8259), indented: a non-finite float, which JSON cannot hold, is written ``null``."""
    return json.dumps(_finite(obj), indent=2, allow_nan=False)
