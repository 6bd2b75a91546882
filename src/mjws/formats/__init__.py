"""Robots in and out of other formats: MJCF and URDF written, any URDF/MJCF arm read, the cross-check.

Above :mod:`mjws.spec` (a model folder carries its spec) and below everything that samples. Which module for
what:

* :mod:`~mjws.formats.mjcf` — the MuJoCo model, its scene and the model folder (a package of its own);
* :mod:`~mjws.formats.urdf` — the same model as URDF;
* :mod:`~mjws.formats.intake` — a URDF or MJCF file read and checked for the extraction (ranges, numbers, loops);
* :mod:`~mjws.formats.extract` — the exact DH table of a serial chain in a URDF or MJCF file;
* :mod:`~mjws.formats.load` — :func:`load_robot`: a bundled name, a spec, a URDF or an MJCF file;
* :mod:`~mjws.formats.inputs` — the files a robot argument reads (refused when not regular files);
* :mod:`~mjws.formats.crosscheck` — proof that the MJCF and the analytic kinematics agree;
* :mod:`~mjws.formats.sites` — which of the model's sites stands for which DH frame, and their errors against ``fk``;
* :mod:`~mjws.formats.poses` — task pose files (``.csv`` / ``.npy``).

The cross-check function is :func:`mjws.crosscheck` (from :mod:`mjws.formats.crosscheck`, which keeps its name).
"""

from mjws.formats.crosscheck import CrosscheckReport
from mjws.formats.load import as_robot, load_robot
from mjws.formats.mjcf import build_mjcf, build_scene, compile_model, write_model_folder
from mjws.formats.urdf import build_urdf

__all__ = [
    "CrosscheckReport",
    "as_robot",
    "build_mjcf",
    "build_scene",
    "build_urdf",
    "compile_model",
    "load_robot",
    "write_model_folder",
]
