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

from mjws import (
    _compat,
    _gl,  # noqa: F401  (first: picks MuJoCo's GL backend before mujoco is imported)
)
from mjws._version import __version__
from mjws.comparison import Comparison, compare
from mjws.dexterity import DexterityMap, IKResult, dexterity_map, solve_ik
from mjws.errors import ArgumentError, ArgumentTypeError, CheckError, MjwsError, RenderError, SpecError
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
