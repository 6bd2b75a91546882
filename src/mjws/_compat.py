"""The module paths of mjws 0.1 (one flat folder), kept importable for a release with a ``DeprecationWarning``.

0.2 put the modules into packages by concept (``mjws.envelope`` is now :mod:`mjws.workspace.envelope`, and so
on: :data:`MOVED`). ``import mjws.envelope`` and ``from mjws.mjcf import build_mjcf`` still work: a finder on
``sys.meta_path`` answers an old name with the module at its new path (the same module object, not a copy).
The old names that are packages now (``mjws.workspace``, ``mjws.dexterity``, ``mjws.spec``, ``mjws.study``,
``mjws.jit``, ``mjws.cli``) are the packages themselves, which hand out the old modules' main names.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from types import ModuleType

__all__ = ["MOVED", "install"]

MOVED = {
    "io": "core.io", "limits": "core.limits", "units": "core.units", "views": "core.views",
    "codegen": "jit.codegen", "kernels": "jit.kernels", "streams": "jit.streams", "vecmath": "jit.vecmath",
    "cluster": "jit.cluster",
    "transforms": "kinematics.transforms", "joint": "kinematics.joint", "robot": "kinematics.robot",
    "describe": "kinematics.describe", "dh_geometry": "kinematics.dh_geometry",
    "references": "kinematics.references",
    "fields": "spec.fields", "expressions": "spec.expressions", "angles": "spec.expressions",
    "spec_writer": "spec.writer",
    "catalog": "spec.catalog",
    "mjcf": "formats.mjcf", "urdf": "formats.urdf", "extract": "formats.extract",
    "crosscheck": "formats.crosscheck", "poses": "formats.poses",
    "sampler": "workspace.sampler", "sampling": "workspace.sampling", "sampling_kernel": "workspace.kernel",
    "grid": "workspace.grid", "continuum": "workspace.continuum", "convergence": "workspace.convergence",
    "collisions": "workspace.collisions", "envelope": "workspace.envelope",
    "dexterity_sampling": "dexterity.sampling", "dexterity_kernel": "dexterity.kernel",
    "dexterity_cells": "dexterity.cells", "orientation_bins": "dexterity.bins", "ik": "dexterity.ik",
    "plots": "pictures.plots", "render": "pictures.render", "datasheet": "pictures.datasheet",
    "dexterity_plots": "pictures.dexterity_plots", "dexterity_render": "pictures.dexterity_render",
    "report": "study.report", "claims": "study.claims", "commands": "cli.commands",
}  # fmt: skip


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds ``mjws.<old>`` (and ``mjws.mjcf.<sub>``) and loads it as the module at its new path."""

    def find_spec(
        self, fullname: str, path: object = None, target: object = None
    ) -> importlib.machinery.ModuleSpec | None:
        new = _new_name(fullname)
        if new is None:
            return None
        return importlib.machinery.ModuleSpec(fullname, self, is_package=False)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        new = _new_name(spec.name)
        assert new is not None
        warnings.warn(f"{spec.name} moved to {new} in mjws 0.2; the old path goes in 0.3", DeprecationWarning, 3)
        return importlib.import_module(new)

    def exec_module(self, module: ModuleType) -> None:
        """Nothing to run: the module at the new path is already imported."""


def _new_name(fullname: str) -> str | None:
    parts = fullname.split(".")
    if len(parts) < 2 or parts[0] != "mjws" or parts[1] not in MOVED:
        return None
    return ".".join(["mjws", MOVED[parts[1]], *parts[2:]])


def install() -> None:
    """Puts the finder first on ``sys.meta_path``, once.

    First, so that ``mjws.mjcf.scene`` is not found a second time, as a copy, under the aliased package's
    ``__path__``; it answers only the old names, none of which is a file any more.
    """
    if not any(isinstance(f, _Alias) for f in sys.meta_path):
        sys.meta_path.insert(0, _Alias())
