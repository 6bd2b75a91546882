"""mjws: DH tables → validated MuJoCo models and Monte Carlo workspaces."""

from mjws import (
    _gl,  # noqa: F401  (first: picks MuJoCo's GL backend before mujoco is imported)
    mjcf,
)
from mjws._version import __version__
from mjws.catalog import list_robots
from mjws.crosscheck import CrosscheckReport, crosscheck
from mjws.dexterity import DexterityMap
from mjws.dexterity_sampling import dexterity_map
from mjws.errors import ArgumentError, ArgumentTypeError, CheckError, MjwsError, RenderError, SpecError
from mjws.ik import IKResult, solve_ik
from mjws.mjcf import build_mjcf, build_scene, compile_model, write_model_folder
from mjws.robot import Joint, LinkDynamics, Robot
from mjws.sampling import sample_workspace
from mjws.spec import load_robot, parse_spec
from mjws.spec_writer import spec_toml
from mjws.urdf import build_urdf
from mjws.workspace import Workspace

__all__ = [
    "ArgumentError",
    "ArgumentTypeError",
    "CheckError",
    "CrosscheckReport",
    "DexterityMap",
    "IKResult",
    "Joint",
    "LinkDynamics",
    "MjwsError",
    "RenderError",
    "Robot",
    "SpecError",
    "Workspace",
    "__version__",
    "build_mjcf",
    "build_scene",
    "build_urdf",
    "compile_model",
    "crosscheck",
    "dexterity_map",
    "list_robots",
    "load_robot",
    "mjcf",
    "parse_spec",
    "sample_workspace",
    "solve_ik",
    "spec_toml",
    "write_model_folder",
]
