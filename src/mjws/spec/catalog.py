"""The bundled robots: where their spec files are, and their names.

Bundled robots live in ``models/<name>/<name>.toml`` beside their generated model files. In an
installed wheel they are package data (``mjws/models``); in a source checkout they are the
repository's top-level ``models/``.
"""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path

__all__ = ["NAME_RE", "bundled_spec", "list_robots", "models_dir"]

NAME_RE = re.compile(r"[A-Za-z0-9_-]+")


def models_dir() -> Path:
    """The folder holding the bundled ``<name>/<name>.toml`` specs.

    In an installed wheel they are package data (``mjws/models``); in a source
    checkout they are the repository's top-level ``models/``.
    """
    packaged = Path(str(resources.files("mjws"))) / "models"
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[3] / "models"  # src/mjws/spec/catalog.py -> the checkout


def list_robots() -> list[str]:
    """Names of the bundled robots, sorted."""
    root = models_dir()
    return sorted(p.name for p in root.iterdir() if (p / f"{p.name}.toml").is_file())


def bundled_spec(name: str) -> Path | None:
    """The spec file of the bundled robot ``name``, or ``None`` when there is none."""
    if not NAME_RE.fullmatch(name):
        return None
    path = models_dir() / name / f"{name}.toml"
    return path if path.is_file() else None
