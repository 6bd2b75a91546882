"""DH table → MuJoCo model (MJCF): the robot file, the scene, the model folder.

Which file to open for which change:

* :mod:`~mjws.formats.mjcf.layout` — where each DH row's body, joint and ``frame<i>`` site sit;
* :mod:`~mjws.formats.mjcf.writer` — the MjSpec row loop, actuators, keyframe, :func:`build_mjcf`;
* :mod:`~mjws.formats.mjcf.geometry` — the primitive solids (capsules, housings, base column);
* :mod:`~mjws.formats.mjcf.inertia` — given or estimated masses and inertias;
* :mod:`~mjws.formats.mjcf.servos` — position-servo gains and armature;
* :mod:`~mjws.formats.mjcf.contacts` — excluded body pairs, links resting on the floor;
* :mod:`~mjws.formats.mjcf.precision` — full-precision numbers in the written XML;
* :mod:`~mjws.formats.mjcf.scene` — ``scene.xml`` (floor, lights, cameras), :func:`compile_model`;
* :mod:`~mjws.formats.mjcf.folder` — the model folder and its README.
"""

from mjws.formats.mjcf.folder import write_model_folder
from mjws.formats.mjcf.geometry import LinkGeometry, link_geometry
from mjws.formats.mjcf.scene import build_scene, compile_model, scene_extent
from mjws.formats.mjcf.servos import TIMESTEP
from mjws.formats.mjcf.writer import GRAVITY, build_mjcf, build_spec

__all__ = [
    "GRAVITY",
    "TIMESTEP",
    "LinkGeometry",
    "build_mjcf",
    "build_scene",
    "build_spec",
    "compile_model",
    "link_geometry",
    "scene_extent",
    "write_model_folder",
]
