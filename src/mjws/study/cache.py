"""Per-arm results on disk: a workspace or a dexterity map computed once, reused by a later run.

``mjws compare`` (:mod:`mjws.comparison`) reads its arms' workspaces and maps through here, so comparing
arms again (other pictures, another ``--align``, other tasks) samples nothing twice. An entry is keyed by
the SHA-256 of the arm's canonical spec (:func:`~mjws.spec.writer.spec_toml`: the rows, limits, base, tool,
dynamics and name, whatever file format the arm came from), the settings (what is computed, samples, seed,
voxel, orientation bins, tolerance) and the mjws version: any change to one of them is another entry.

Where: ``<cache>/results/<key>/`` with ``<cache>`` the kernel cache's folder (``$MJWS_CACHE_DIR``, else
``$XDG_CACHE_HOME/mjws``, else ``~/.cache/mjws``; :func:`mjws.jit.runtime.cache_dir`), or a folder given as
``cache=``. Each entry holds ``result.npz`` (:meth:`~mjws.workspace.result.Workspace.save` or
:meth:`~mjws.dexterity.map.DexterityMap.save`) and ``entry.json`` (what the key was made of and the file's
SHA-256). The same rules as the kernel cache (:mod:`mjws.jit.diskcache`): the folders private (``0700``,
the user's), only regular files of the current user opened, no pickle anywhere (numpy arrays read with
their headers checked first, :func:`mjws.core.arrays.read_npy`; JSON). An entry whose file does not match
its recorded hash, or that does not read back, is recomputed and rewritten, never trusted; a cache folder
that is not private is not used (one warning; the results are computed). The :data:`MAX_ENTRIES` most
recently used entries are kept.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import secrets
import shutil
import stat
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, Literal

import numpy as np

from mjws._version import __version__
from mjws.core.arrays import READ_ERRORS, read_npy
from mjws.dexterity.map import DexterityMap
from mjws.dexterity.sampling import dexterity_map
from mjws.errors import MjwsError
from mjws.jit import diskcache
from mjws.jit.runtime import cache_dir
from mjws.kinematics.robot import Robot
from mjws.spec.writer import spec_toml
from mjws.workspace.result import Workspace
from mjws.workspace.sampling import sample_workspace

__all__ = [
    "MAX_ENTRIES",
    "Status",
    "cache_key",
    "cached_map",
    "cached_workspace",
    "load_workspace",
    "remember",
    "results_dir",
]

#: What a lookup found: ``"hit"`` (read from the cache), ``"miss"`` (computed, stored), ``"recomputed"`` (an
#: entry was there but damaged: computed again, stored over it), ``"off"`` (no cache: computed, not stored).
Status = Literal["hit", "miss", "recomputed", "off"]
CacheArg = bool | str | Path | None
_MAX_BYTES = 4 << 30  # a cached array's bound (the map's own bound is MAX_MAP_BYTES)
#: Entries kept: storing one more removes the least recently used beyond this (an entry is a few MB).
MAX_ENTRIES = 100
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)


def results_dir(cache: CacheArg = True) -> Path | None:
    """The folder of the entries: ``<kernel cache>/results`` for ``True``, the given folder, ``None`` for off."""
    if cache is None or cache is False:
        return None
    return cache_dir() / "results" if cache is True else Path(cache)


@functools.cache
def _code_digest() -> str:
    """SHA-256 of mjws's own source files: a changed checkout between two releases is another version too."""
    h = hashlib.sha256()
    root = Path(__file__).resolve().parents[1]
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def cache_key(robot: Robot, settings: dict[str, Any]) -> str:
    """The SHA-256 (hex) of the arm's canonical spec, the settings and the mjws version (and its source files)."""
    blob = json.dumps({"spec": spec_toml(robot), "settings": settings, "mjws": __version__, "code": _code_digest()},
                      sort_keys=True)  # fmt: skip
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


def _read_own(path: Path) -> bytes:
    """The bytes of ``path``, a regular file of the current user (no symlink followed), else OSError."""
    fd = os.open(path, os.O_RDONLY | _NOFOLLOW | getattr(os, "O_NONBLOCK", 0))
    with os.fdopen(fd, "rb") as fh:
        if why := diskcache.file_problem(os.fstat(fd)):
            raise OSError(f"{path} {why.removeprefix('it ')}")
        return fh.read()


def load_workspace(path: str | Path) -> Workspace:
    """A :class:`~mjws.workspace.result.Workspace` from the ``.npz`` that
    :meth:`~mjws.workspace.result.Workspace.save` wrote (its grid, subsample and metrics), its arrays read with
    their headers checked and no pickle.

    Raises:
        MjwsError: An array refused (its shape, size or type) or of the wrong shape, naming the file; a file
            that is not a zip archive or lacks a member raises what :mod:`zipfile` raises
            (:data:`~mjws.core.arrays.READ_ERRORS`).
    """
    label = str(path)
    arrays: dict[str, Any] = {}
    with zipfile.ZipFile(path) as zf:
        for name in ("grid", "grid_origin_m", "voxel_m", "points", "metrics"):
            member = f"{name}.npy"
            arrays[name] = read_npy(functools.partial(zf.open, member), f"{label}:{name}", max_bytes=_MAX_BYTES)
    grid, origin, points = arrays["grid"], arrays["grid_origin_m"], arrays["points"]
    if grid.ndim != 3 or grid.dtype != np.uint32 or origin.shape != (3,) or points.ndim != 2 or points.shape[1] != 3:
        raise MjwsError(f"{label}: not a workspace file (grid, origin or points of the wrong shape)")
    m = json.loads(str(arrays["metrics"]))
    return Workspace(
        robot=m["robot"], frame=None if m["frame"] == "tool" else int(m["frame"]), samples=m["samples"],
        seed=m["seed"], voxel_m=m["voxel_m"], max_reach_m=m["max_reach_m"], max_reach_q=tuple(m["max_reach_q"]),
        volume_m3=m["volume_m3"], bbox_min_m=tuple(m["bbox_min_m"]), bbox_max_m=tuple(m["bbox_max_m"]),
        grid=grid, grid_origin_m=(float(origin[0]), float(origin[1]), float(origin[2])),
        points=points.astype(np.float64), convergence=tuple((c["samples"], c["volume_m3"]) for c in m["convergence"]),
        converged=m["converged"], tol=m["tol"], est_remaining_rel=m["est_remaining_rel"],
        chao1_missing_m3=m["chao1_missing_m3"], seconds=m["seconds"], method=m["method"],
        baseline_uniform_volume_m3=m["baseline_uniform_volume_m3"], collisions=m.get("collisions"),
        volume_continuum_m3=m["volume_continuum_m3"], volume_continuum_err_m3=m["volume_continuum_err_m3"],
        continuum_method=m["continuum_method"], shoulder_reach_m=m["shoulder_reach_m"],
        horizontal_reach_m=m["horizontal_reach_m"], wrist_centre_reach_m=m["wrist_centre_reach_m"],
        wrist_centre_horizontal_reach_m=m["wrist_centre_horizontal_reach_m"], shoulder=m["shoulder"],
    )  # fmt: skip


def _lookup(root: Path, key: str, settings: dict[str, Any], read: Callable[[Path], Any]) -> Any:
    """The entry's result, or None where there is none; raises (anything) where it is damaged."""
    folder = root / key
    try:
        st = os.lstat(folder)
    except FileNotFoundError:
        return None
    if not stat.S_ISDIR(st.st_mode) or (why := diskcache.not_private(folder)):
        raise OSError(f"{folder}: {why if stat.S_ISDIR(st.st_mode) else 'not a folder'}")
    entry = json.loads(_read_own(folder / "entry.json"))
    data = _read_own(folder / "result.npz")
    if entry.get("settings") != settings or entry.get("sha256") != hashlib.sha256(data).hexdigest():
        raise OSError(f"{folder}: its result does not match its entry")
    result = read(folder / "result.npz")  # the folder is private: nobody else could have swapped the file
    os.utime(folder)  # recently used: kept by _evict
    return result


def _store(root: Path, key: str, settings: dict[str, Any], robot: Robot, save: Callable[[Path], None]) -> None:
    """Writes the entry into a private temporary sibling, then renames it over ``root/key`` whole."""
    tmp = root / f".{key}.{secrets.token_hex(4)}.tmp"
    os.mkdir(tmp, 0o700)
    try:
        save(tmp / "result.npz")
        digest = hashlib.sha256((tmp / "result.npz").read_bytes()).hexdigest()
        entry = {"robot": robot.name, "settings": settings, "mjws": __version__, "sha256": digest}
        (tmp / "entry.json").write_text(json.dumps(entry, indent=2) + "\n", encoding="utf-8")
        old = root / key
        if os.path.lexists(old):
            aside = root / f".{key}.{secrets.token_hex(4)}.old"
            os.replace(old, aside)
            shutil.rmtree(aside, ignore_errors=True)
        os.replace(tmp, old)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    _evict(root)


def _evict(root: Path) -> None:
    """Removes the least recently used entries beyond :data:`MAX_ENTRIES` (a hit touches its entry)."""
    entries = []
    for e in os.scandir(root):
        if not e.name.startswith(".") and e.is_dir(follow_symlinks=False):
            entries.append((e.stat(follow_symlinks=False).st_mtime, e.name))
    for _, name in sorted(entries, reverse=True)[MAX_ENTRIES:]:
        aside = root / f".{name}.{secrets.token_hex(4)}.old"
        try:
            os.replace(root / name, aside)
        except OSError:
            continue  # another run removed or replaced it
        shutil.rmtree(aside, ignore_errors=True)


def _root(cache: CacheArg, warn: Callable[[str], None]) -> Path | None:
    where = results_dir(cache)
    if where is None:
        return None
    try:
        return diskcache.make_private(where)
    except (diskcache.NotPrivate, OSError) as exc:
        warn(f"results cache {where} is not usable ({exc}); computing without it")
        return None


def _remember(root: Path, robot: Robot, settings: dict[str, Any], result: Any, warn: Callable[[str], None]) -> None:
    key = cache_key(robot, settings)
    try:
        _store(root, key, settings, robot, result.save)
    except OSError as exc:
        warn(f"results cache: could not store {root / key} ({exc.strerror or exc}); the result is not cached")


def _cached(robot: Robot, settings: dict[str, Any], cache: CacheArg, compute: Callable[[], Any],
            read: Callable[[Path], Any], warn: Callable[[str], None] | None) -> tuple[Any, Status]:  # fmt: skip
    warn = warn or (lambda msg: None)
    root = _root(cache, warn)
    if root is None:
        return compute(), "off"
    key = cache_key(robot, settings)
    status: Status = "miss"
    try:
        found = _lookup(root, key, settings, read)
    except (MjwsError, OSError, *READ_ERRORS) as exc:
        warn(f"results cache entry {root / key} is damaged ({str(exc).splitlines()[0][:160]}); recomputing it")
        found, status = None, "recomputed"
    if found is not None:
        return found, "hit"
    result = compute()
    _remember(root, robot, settings, result, warn)
    return result, status


def _ws_settings(samples: int | None, seed: int, voxel: float, tol: float) -> dict[str, Any]:
    return {"kind": "workspace", "samples": samples, "seed": seed, "voxel": voxel, "tol": tol}


def _map_settings(samples: int | None, seed: int, voxel: float, directions: int, rolls: int,
                  tol: float) -> dict[str, Any]:  # fmt: skip
    return {"kind": "dexterity", "samples": samples, "seed": seed, "voxel": voxel, "directions": directions,
            "rolls": rolls, "tol": tol}  # fmt: skip


def remember(robot: Robot, result: Workspace | DexterityMap, samples: int | None, *, seed: int,
             cache: CacheArg = True, warn: Callable[[str], None] | None = None) -> None:  # fmt: skip
    """Stores a workspace or map that :func:`~mjws.workspace.sampling.sample_workspace` or
    :func:`~mjws.dexterity.sampling.dexterity_map` made of ``robot`` (the tool, method ``"refine"``, tolerance
    0.01) with ``samples`` and ``seed`` (as asked for: ``None`` for until converged), for a later lookup
    (the study stores each arm's this way)."""
    warn = warn or (lambda msg: None)
    root = _root(cache, warn)
    if root is None:
        return
    if isinstance(result, Workspace):
        settings = _ws_settings(samples, seed, result.voxel_m, 0.01)
    else:
        settings = _map_settings(samples, seed, result.voxel_m, result.asked, result.rolls, 0.01)
    _remember(root, robot, settings, result, warn)


def cached_workspace(robot: Robot, samples: int | None, *, seed: int = 0, voxel: float = 0.02, tol: float = 0.01,
                     cache: CacheArg = True,
                     warn: Callable[[str], None] | None = None) -> tuple[Workspace, Status]:  # fmt: skip
    """:func:`~mjws.workspace.sampling.sample_workspace` of the tool (method ``"refine"``), from the cache where
    it holds this arm at these settings, else computed and stored. Returns the workspace and the lookup's
    :data:`Status`."""
    settings = _ws_settings(samples, seed, voxel, tol)
    return _cached(robot, settings, cache, lambda: sample_workspace(robot, samples, seed=seed, voxel=voxel, tol=tol),
                   load_workspace, warn)  # fmt: skip


def cached_map(robot: Robot, samples: int | None, *, seed: int = 0, voxel: float = 0.05, directions: int = 200,
               rolls: int = 12, tol: float = 0.01, cache: CacheArg = True,
               warn: Callable[[str], None] | None = None) -> tuple[DexterityMap, Status]:  # fmt: skip
    """:func:`~mjws.dexterity.sampling.dexterity_map` of the tool, from the cache where it holds this arm at these
    settings (read back with every field checked against the arm,
    :meth:`~mjws.dexterity.map.DexterityMap.load`), else computed and stored. Returns the map and the lookup's
    :data:`Status`."""
    settings = _map_settings(samples, seed, voxel, directions, rolls, tol)

    def compute() -> DexterityMap:
        return dexterity_map(robot, samples, seed=seed, voxel=voxel, directions=directions, rolls=rolls, tol=tol)

    return _cached(robot, settings, cache, compute, lambda p: DexterityMap.load(p, robot), warn)
