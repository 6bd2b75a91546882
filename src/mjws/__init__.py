"""mjws: DH tables → validated MuJoCo models and Monte Carlo workspaces."""

from mjws.errors import CheckError, MjwsError, RenderError, SpecError
from mjws.robot import Joint, Robot
from mjws.spec import list_robots, load_robot, parse_spec

__version__ = "0.1.0"

__all__ = [
    "CheckError",
    "Joint",
    "MjwsError",
    "RenderError",
    "Robot",
    "SpecError",
    "__version__",
    "list_robots",
    "load_robot",
    "parse_spec",
]
