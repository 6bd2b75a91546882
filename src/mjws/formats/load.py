"""Any arm in: a bundled name, a TOML spec, or the serial chain of a URDF or MJCF file → :class:`Robot`.

The one place that picks the reader by what it is given: a ``.urdf`` or ``.xml`` suffix (any case) goes to the
extraction (:mod:`mjws.formats.extract`), a bundled name to its spec in the catalogue, anything else to the
TOML reader (:mod:`mjws.spec.reader`).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Literal

from mjws.errors import ArgumentError, ArgumentTypeError, SpecError
from mjws.formats.extract import robot_from_file
from mjws.formats.inputs import check_model_files
from mjws.kinematics.robot import Robot
from mjws.spec.catalog import NAME_RE, bundled_spec, list_robots
from mjws.spec.reader import read_spec

__all__ = ["as_robot", "load_robot"]


def load_robot(
    name_or_path: str | Path,
    *,
    tip: str | None = None,
    convention: Literal["standard", "modified"] = "standard",
) -> Robot:
    """A bundled robot by name, a robot from a spec file, or the serial chain of a URDF or MJCF file.

    Args:
        name_or_path: A name from :func:`~mjws.spec.catalog.list_robots`, a path to a ``.toml`` spec, or a
            ``.urdf`` / MJCF ``.xml`` file, whose chain is extracted (:mod:`mjws.formats.extract`).
        tip: For a URDF or MJCF file: the body or site that ends the chain (default: the single leaf).
        convention: For a URDF or MJCF file: the DH convention of the extracted table.

    Raises:
        SpecError: No such robot or file, or the spec (or model file) is invalid.
        ArgumentError: ``tip`` or ``convention`` given for a spec.
        ArgumentTypeError: ``name_or_path`` neither a string nor a path (``load_robot(123)``).
    """
    if not isinstance(name_or_path, (str, os.PathLike)):
        raise ArgumentTypeError(
            f"name_or_path must be a bundled robot name or a file path, got {type(name_or_path).__name__}"
        )
    text = os.fspath(name_or_path)
    if not isinstance(text, str):
        raise ArgumentTypeError(f"name_or_path must be a text path, got {type(text).__name__}")
    if Path(text).suffix.lower() in (".urdf", ".xml"):
        check_model_files(text)  # no FIFO or device for MuJoCo to wait on: the file, its includes, meshes, textures
        return robot_from_file(text, tip=tip, convention=convention)
    if tip is not None or convention != "standard":
        raise ArgumentError("tip and convention apply to a .urdf or MJCF .xml file only; a spec states its own")
    if isinstance(name_or_path, str) and NAME_RE.fullmatch(text):
        candidate = bundled_spec(text)
        if candidate is not None:
            return read_spec(candidate)
        if not Path(text).exists():
            raise SpecError(f"no bundled robot {text!r}; bundled: {', '.join(list_robots())}; or give a spec file path")
    return read_spec(name_or_path)


def as_robot(robot: Robot | str | Path) -> Robot:
    """``robot`` itself, or :func:`load_robot` of a name or path; anything else is an :class:`ArgumentTypeError`."""
    if isinstance(robot, Robot):
        return robot
    if isinstance(robot, (str, Path)):
        return load_robot(robot)
    raise ArgumentTypeError(f"robot must be an mjws.Robot, a bundled name or a spec path, got {type(robot).__name__}")
