"""The study's four views, defined once for the MuJoCo cameras, the matplotlib figures and the renders.

As MATLAB's ``view`` in the paper: ``iso`` (MATLAB's ``view(3)``: azimuth −37.5°, elevation
30°), ``top`` (X-Y), ``side_xz`` (X-Z, seen from −y) and ``side_yz`` (Y-Z, seen from +x, MATLAB's
``view([1 0 0])``). Each view is the direction from the target towards the camera and the
image's x axis, in the mounting frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjws._types import ArrayF

__all__ = ["VIEWS", "VIEW_NAMES", "View", "view_frame"]


@dataclass(frozen=True)
class View:
    """One view.

    Attributes:
        name: ``iso``, ``top``, ``side_xz`` or ``side_yz`` (file names use it).
        title: Words for a figure title.
        toward_camera: Direction from the target to the camera (unit length not required).
        image_x: The image's x axis (made orthogonal to ``toward_camera``).
        axes: For the orthographic views, the mounting-frame axes shown horizontally and
            vertically (0 = x, 1 = y, 2 = z); ``None`` for the perspective-like ``iso``.
    """

    name: str
    title: str
    toward_camera: tuple[float, float, float]
    image_x: tuple[float, float, float]
    axes: tuple[int, int] | None

    @property
    def elevation_deg(self) -> float:
        """Elevation of the camera above the x-y plane [deg] (matplotlib's ``elev``)."""
        d = np.asarray(self.toward_camera) / np.linalg.norm(self.toward_camera)
        return round(math.degrees(math.asin(float(d[2]))), 9)

    @property
    def azimuth_deg(self) -> float:
        """Azimuth of the camera from +x about +z [deg] (matplotlib's ``azim``; MATLAB's is this + 90°)."""
        d = self.toward_camera
        return round(math.degrees(math.atan2(d[1], d[0])), 9)


_AZ, _EL = math.radians(-37.5), math.radians(30.0)  # MATLAB's view(3)
VIEWS: dict[str, View] = {
    v.name: v
    for v in (
        View(
            "iso",
            "isometric",
            (math.cos(_EL) * math.sin(_AZ), -math.cos(_EL) * math.cos(_AZ), math.sin(_EL)),
            (math.cos(_AZ), math.sin(_AZ), 0.0),
            None,
        ),
        View("top", "top view (X-Y)", (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0, 1)),
        View("side_xz", "side view (X-Z)", (0.0, -1.0, 0.0), (1.0, 0.0, 0.0), (0, 2)),
        View("side_yz", "side view (Y-Z)", (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (1, 2)),
    )
}
VIEW_NAMES = tuple(VIEWS)


def view_frame(view: str) -> tuple[ArrayF, ArrayF, ArrayF]:
    """Unit vectors ``(x_image, y_image, toward_camera)`` of one of :data:`VIEWS`."""
    v = VIEWS[view]
    d = np.asarray(v.toward_camera, dtype=np.float64)
    d /= np.linalg.norm(d)
    x = np.asarray(v.image_x, dtype=np.float64)
    x = x - d * (x @ d)
    x /= np.linalg.norm(x)
    return x, np.cross(d, x), d
