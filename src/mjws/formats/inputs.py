"""The files a robot argument reads, named before anything opens them.

:func:`robot_inputs` lists them: a spec and its ``extends`` chain, or a URDF or MJCF file and every file it
references that can be resolved (``<include>``, meshes, textures, height fields, skins: any attribute named
``file…``, found from the file's folder, the including file's folder and the ``<compiler>``'s ``meshdir``,
``texturedir`` and ``assetdir``; for URDF, as MuJoCo strips the path, the bare name too). The commands refuse
an output that is one of them (:func:`mjws.core.io.check_not_input`). :func:`check_model_files` refuses, in
one line, a model whose file or referenced file is a FIFO, a device or a folder, before MuJoCo opens it (it
would wait in ``open()`` forever); a referenced file that is absent is left for MuJoCo to report. The XML is
read as data by :mod:`xml.etree.ElementTree` (no external entities, no DTD fetched).
"""

from __future__ import annotations

import os
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

from mjws.core.io import input_problem
from mjws.errors import SpecError
from mjws.spec.catalog import NAME_RE, bundled_spec

__all__ = ["check_model_files", "model_references", "robot_inputs"]

_MAX_INCLUDES = 256  # files followed through <include> (MuJoCo itself refuses deeper nesting)
_MODEL_SUFFIXES = (".urdf", ".xml")


def _candidates(value: str, bases: list[Path], urdf: bool) -> list[Path]:
    for prefix in ("package://", "file://"):
        value = value.removeprefix(prefix)
    if not value:
        return []
    names = [value, os.path.basename(value)] if urdf else [value]
    out = []
    for name in names:
        p = Path(name)
        out += [p] if p.is_absolute() else [base / p for base in bases]
    return list(dict.fromkeys(out))


def model_references(path: str | Path) -> list[Path]:
    """The files a URDF or MJCF file references that exist (``path`` itself first), following includes."""
    top = Path(path)
    urdf = top.suffix.lower() == ".urdf"
    found: list[Path] = [top]
    queue = [top]
    seen = {os.path.realpath(top)}
    dirs: list[Path] = []
    while queue and len(seen) <= _MAX_INCLUDES:
        current = queue.pop(0)
        if input_problem(current) is not None:
            continue  # reported by the caller (or MuJoCo), never opened here
        try:
            root = ET.parse(current).getroot()
        except (ET.ParseError, OSError, ValueError, RecursionError):
            continue  # MuJoCo says what is wrong with it
        elements = list(root.iter())
        for el in elements:
            if el.tag == "compiler":
                dirs += [top.parent / el.attrib[k] for k in ("meshdir", "texturedir", "assetdir") if k in el.attrib]
        bases = list(dict.fromkeys([top.parent, current.parent, *dirs]))
        for el in elements:
            for key, value in el.attrib.items():
                if not key.startswith("file"):
                    continue
                for candidate in _candidates(value, bases, urdf):
                    if not os.path.lexists(candidate):
                        continue
                    real = os.path.realpath(candidate)
                    if real in seen:
                        continue
                    seen.add(real)
                    found.append(candidate)
                    if el.tag == "include" and input_problem(candidate) is None:
                        queue.append(candidate)
    return found


def check_model_files(path: str | Path) -> None:
    """Refuses a URDF or MJCF file, or a file it references, that is not a regular file (one line, naming
    both), before MuJoCo opens any of them.

    Raises:
        SpecError: Naming the model file and the referenced file.
    """
    top = Path(path)
    why = input_problem(top)
    if why is not None:
        raise SpecError(why, path=top)
    for ref in model_references(top)[1:]:
        why = input_problem(ref)
        if why is not None:
            raise SpecError(f"the file it references, {ref}, {why}", path=top)


def _spec_chain(path: Path) -> list[Path]:
    chain: list[Path] = []
    while path.is_file() and len(chain) < _MAX_INCLUDES and path not in chain:
        chain.append(path)
        try:
            ref = tomllib.loads(path.read_text(encoding="utf-8")).get("extends")
        except (OSError, ValueError):
            break
        if not isinstance(ref, str):
            break
        local = path.parent / ref
        path = local if local.suffix == ".toml" else (bundled_spec(ref) or local)
    return chain


def robot_inputs(arg: str | Path) -> list[Path]:
    """The files that loading ``arg`` reads (see the module doc): for a bundled name, its spec."""
    text = str(arg)
    if Path(text).suffix.lower() in _MODEL_SUFFIXES:
        return model_references(text)
    if isinstance(arg, str) and NAME_RE.fullmatch(text) and (bundled := bundled_spec(text)) is not None:
        return _spec_chain(bundled)
    return _spec_chain(Path(text))
