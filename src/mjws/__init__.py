"""mjws: DH tables → validated MuJoCo models, Monte Carlo workspaces, dexterity maps and their pictures.

The packages, lowest first (each imports only from those before it):

* :mod:`mjws.core` — output files, bounds, units, views;
* :mod:`mjws.jit` — generated, compiled, cached kernels; threads and Dask;
* :mod:`mjws.kinematics` — :class:`Robot`, DH rows, transforms, reach references;
* :mod:`mjws.spec` — TOML spec files in and out, the bundled catalogue;
* :mod:`mjws.formats` — MJCF, URDF, any arm in (:func:`load_robot`), the cross-check, pose files;
* :mod:`mjws.workspace` — sampling, volume, reach, the envelope;
* :mod:`mjws.dexterity` — dexterity maps, IK, pose queries, the map's inverse;
* :mod:`mjws.placement` — where to mount the arm in a cell: :func:`place_base`;
* :mod:`mjws.pictures` — figures, renders, the data sheet;
* :mod:`mjws.viewer` — ``mjws view`` (the live 3-D viewer) and the self-contained ``report.html``;
* :mod:`mjws.study` — the one-command study and its report, the per-arm results cache;
* :mod:`mjws.comparison` — several arms side by side: :func:`compare`;
* :mod:`mjws.cli` — the ``mjws`` command.

Everything a user needs is handed out here; the old module paths of 0.1 still import (:mod:`mjws._compat`).
"""

from typing import TYPE_CHECKING, Any

from mjws import (
    _compat,
    _gl,  # noqa: F401  (first: picks MuJoCo's GL backend before mujoco is imported)
)
from mjws._version import __version__
from mjws.errors import ArgumentError, ArgumentTypeError, CheckError, MjwsError, RenderError, SpecError

if TYPE_CHECKING:
    from mjws.comparison import Comparison, compare
    from mjws.dexterity import DexterityMap, IKResult, dexterity_map, solve_ik
    from mjws.formats import (
        CrosscheckReport,
        build_mjcf,
        build_scene,
        build_urdf,
        compile_model,
        load_robot,
        mjcf,
        write_model_folder,
    )
    from mjws.formats.crosscheck import crosscheck
    from mjws.kinematics import Joint, LinkDynamics, Robot
    from mjws.placement import Cell, Placement, Tasks, load_cell, load_tasks, place_base
    from mjws.spec import list_robots, parse_spec, spec_toml
    from mjws.workspace import Envelope, Workspace, sample_workspace

# Where each name handed out here lives. They are imported on first use (PEP 562), so that ``import mjws`` (0.4 s,
# against 1.9 s when everything was imported here) and a command that needs little (``mjws workspace``: no
# matplotlib, trimesh or scikit-image) start fast; ``tests/test_api.py`` checks that each name resolves.
_HOME = {
    **dict.fromkeys(("Comparison", "compare"), "mjws.comparison"),
    **dict.fromkeys(("DexterityMap", "IKResult", "dexterity_map", "solve_ik"), "mjws.dexterity"),
    **dict.fromkeys(
        (
            "CrosscheckReport",
            "build_mjcf",
            "build_scene",
            "build_urdf",
            "compile_model",
            "load_robot",
            "mjcf",
            "write_model_folder",
        ),
        "mjws.formats",
    ),
    "crosscheck": "mjws.formats.crosscheck",
    **dict.fromkeys(("Joint", "LinkDynamics", "Robot"), "mjws.kinematics"),
    **dict.fromkeys(("Cell", "Placement", "Tasks", "load_cell", "load_tasks", "place_base"), "mjws.placement"),
    **dict.fromkeys(("list_robots", "parse_spec", "spec_toml"), "mjws.spec"),
    **dict.fromkeys(("Envelope", "Workspace", "sample_workspace"), "mjws.workspace"),
}


def __getattr__(name: str) -> Any:
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'mjws' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(home), name)
    globals()[name] = value  # once: later lookups find it here
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOME))


_compat.install()

__all__ = [
    "ArgumentError",
    "ArgumentTypeError",
    "Cell",
    "CheckError",
    "Comparison",
    "CrosscheckReport",
    "DexterityMap",
    "Envelope",
    "IKResult",
    "Joint",
    "LinkDynamics",
    "MjwsError",
    "Placement",
    "RenderError",
    "Robot",
    "SpecError",
    "Tasks",
    "Workspace",
    "__version__",
    "build_mjcf",
    "build_scene",
    "build_urdf",
    "compare",
    "compile_model",
    "crosscheck",
    "dexterity_map",
    "list_robots",
    "load_cell",
    "load_robot",
    "load_tasks",
    "mjcf",
    "parse_spec",
    "place_base",
    "sample_workspace",
    "solve_ik",
    "spec_toml",
    "write_model_folder",
]
