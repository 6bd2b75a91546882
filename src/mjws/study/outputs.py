"""The study's output folder: what mjws wrote there, what it may replace, and the folders a killed run left.

mjws recognises its own outputs. Each robot folder it writes holds ``.mjws-manifest.json``, listing every
file in it (with its SHA-256, to check them by). A later study replaces the folder whole only when each
entry in it is a file listed there (or, for a folder written before manifests, when every file has a name
the study writes and ``metrics.json`` is among them): a listed figure or JSON file is mjws's output and is
written again, but a folder that holds anything else — a file of the user's, a sub-folder, a link — is
refused before any work, naming what it holds, unless ``force``. ``report.md`` ends with a line holding
the SHA-256 of the text above it: a report without it (other than one of mjws's from before that line,
which starts with its title), or edited since (a report is a document people annotate), is refused the
same way.

Each robot's results are written into a temporary sibling ``.<name>.new-*`` (its permissions from the
umask, not ``mkdtemp``'s ``0700``), locked with ``flock`` while the run lasts, and swapped in whole. A run
killed on the way leaves that folder; the next study removes the ones no live run holds (and the
``.<name>.old-*`` of a run killed between its two renames, once the robot's folder is back), and says so.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path

from mjws.core.io import atomic_write_text, check_not_inside, check_output_dir, check_output_file, json_text
from mjws.errors import ArgumentError

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: stale folders are only mentioned
    fcntl = None  # type: ignore[assignment]

__all__ = ["MANIFEST", "check_out", "clean_stale", "new_folder", "report_text", "seal", "unlock"]

MANIFEST = ".mjws-manifest.json"
LOCK = ".mjws-lock"
_TITLE = "# mjws workspace study\n"
_MARK = "<!-- written by mjws study; it replaces this file only while this sha256 matches the text above: "
_VIEWS = ("iso", "top", "side_xz", "side_yz")
STUDY_FILES = frozenset(
    [f"{v}.png" for v in _VIEWS] + [f"render_{v}.png" for v in _VIEWS]
    + [f"envelope_{v}.{x}" for v in ("side", "top") for x in ("png", "svg", "pdf")]
    + [f"dexterity_{k}.png" for k in ("index", "manipulability", "condition")]
    + ["envelope_outer.stl", "envelope_inner.stl", "envelope_arm.stl"]
    + ["section_xz.png", "paper_frame.png", "envelope.stl", "animation.mp4", "animation.gif", "render_dexterity.png",
       "metrics.json", "crosscheck.json", "placement.json", "placement_map.png", "placement_render.png",
       "placement.mp4"]
)  # fmt: skip


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def foreign_files(folder: Path) -> list[str]:
    """The entries of a robot folder that mjws did not write, sorted (see the module doc)."""
    entries = sorted(p.name for p in folder.iterdir() if p.name not in (MANIFEST, LOCK))
    manifest = folder / MANIFEST
    try:
        if manifest.is_symlink() or not manifest.is_file():  # never open a FIFO or follow a link
            raise ValueError("no manifest")
        listed = json.loads(manifest.read_text(encoding="utf-8"))["files"]
        if not isinstance(listed, dict):
            raise TypeError("no table of files")
    except (OSError, ValueError, KeyError, TypeError):  # no manifest: a folder from before them, or not ours
        legacy = "metrics.json" in entries and all(n in STUDY_FILES and _plain(folder / n) for n in entries)
        return [] if legacy else entries
    return [n for n in entries if not (_plain(folder / n) and n in listed)]


def _plain(path: Path) -> bool:
    return path.is_file() and not path.is_symlink()


def seal(folder: Path) -> None:
    """Writes the manifest of ``folder``: every regular file in it with its SHA-256."""
    files = {p.name: _sha256(p) for p in sorted(folder.iterdir()) if p.is_file() and p.name not in (MANIFEST, LOCK)}
    atomic_write_text(folder / MANIFEST, json_text({"written_by": "mjws study", "files": files}) + "\n")


def report_text(text: str) -> str:
    """The report with its closing line (what :func:`check_out` recognises)."""
    body = text if text.endswith("\n") else text + "\n"
    return f"{body}\n{_MARK}{hashlib.sha256(body.encode()).hexdigest()} -->\n"


def _report_is_ours(path: Path) -> bool:
    text = path.read_text(encoding="utf-8", errors="replace")
    head, sep, tail = text.rpartition("\n" + _MARK)
    if not sep:
        return text.startswith(_TITLE)  # a report from before the closing line
    return tail.strip() == hashlib.sha256(head.encode()).hexdigest() + " -->"


def _listing(names: list[str]) -> str:
    return ", ".join(names[:6]) + (f" and {len(names) - 6} more" if len(names) > 6 else "")


def check_out(out: Path, names: Iterable[str], inputs: list[Path], *, force: bool) -> None:
    """Every output of a study into ``out`` checked before any work (see the module doc).

    Raises:
        ArgumentError: A robot folder that is a link or a file, holds an input or files mjws did not write
            (without ``force``); a ``report.md`` that is not mjws's, a folder, a device or an input.
    """
    check_output_dir(out)
    for name in names:
        folder = out / name
        if folder.is_symlink():
            raise ArgumentError(f"{folder}: is a symbolic link; a study replaces its robot folders whole and follows "
                                "no link: remove it, or choose another --out")  # fmt: skip
        if folder.exists() and not folder.is_dir():
            raise ArgumentError(f"{folder}: exists and is not a folder")
        check_not_inside(folder, inputs)
        foreign = foreign_files(folder) if folder.is_dir() else []
        if foreign and not force:
            raise ArgumentError(f"{folder}: holds files mjws did not write: {_listing(foreign)}; move them, or "
                                "pass --force to replace the folder (deleting them)")  # fmt: skip
    report = check_output_file(out / "report.md", inputs=inputs, parent_made=True)
    if report.is_file() and not force and not _report_is_ours(report):
        raise ArgumentError(f"{report}: was not written by mjws study (or was edited since); move it, or pass "
                            "--force to replace it")  # fmt: skip


def _umask() -> int:
    with contextlib.suppress(OSError, ValueError), open("/proc/self/status", encoding="ascii") as fh:
        for line in fh:
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    mask = os.umask(0o022)  # no /proc: read it by setting it (and set it back at once)
    os.umask(mask)
    return mask


def new_folder(out: Path, name: str) -> tuple[Path, int | None]:
    """A fresh ``.<name>.new-*`` folder in ``out`` with the umask's permissions, and the descriptor of its
    lock (held until :func:`unlock`)."""
    folder = Path(tempfile.mkdtemp(dir=out, prefix=f".{name}.new-"))
    os.chmod(folder, 0o777 & ~_umask())
    if fcntl is None:
        return folder, None
    fd = os.open(folder / LOCK, os.O_RDWR | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0), 0o600)
    fcntl.flock(fd, fcntl.LOCK_EX)
    return folder, fd


def unlock(folder: Path, fd: int | None) -> None:
    """Removes the lock file of a finished folder and lets the lock go."""
    with contextlib.suppress(FileNotFoundError):
        os.unlink(folder / LOCK)
    if fd is not None:
        os.close(fd)


def _abandoned(folder: Path) -> bool:
    """Whether a ``.new-*`` folder's run is over: its lock file is there and no process holds it."""
    if fcntl is None:
        return False
    try:
        fd = os.open(folder / LOCK, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return False  # no lock file: a run from before locks, or one about to finish; left alone
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return False  # a live run holds it
    finally:
        os.close(fd)
    return True


def clean_stale(out: Path, names: Iterable[str], warn: Callable[[str], None]) -> None:
    """Removes what killed runs left for these robots in ``out`` (see the module doc); one line saying what,
    and one naming those left in place."""
    removed, kept = [], []
    for name in names:
        for p in sorted(out.glob(f".{name}.new-*")):
            if p.is_dir() and not p.is_symlink() and _abandoned(p):
                shutil.rmtree(p, ignore_errors=True)
                removed.append(p.name)
            else:
                kept.append(p.name)
        if (out / name).is_dir():
            for p in sorted(out.glob(f".{name}.old-*")):
                if p.is_dir() and not p.is_symlink():
                    shutil.rmtree(p, ignore_errors=True)
                    removed.append(p.name)
    if removed:
        warn(f"removed {_listing(removed)} in {out}, left by a study that was stopped")
    if kept:
        warn(f"{_listing(kept)} in {out}: from a study still running or from an older mjws; remove them by hand "
             "if no study is running")  # fmt: skip
