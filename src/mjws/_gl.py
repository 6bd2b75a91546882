"""Choosing MuJoCo's OpenGL backend before ``mujoco`` is first imported.

MuJoCo reads ``MUJOCO_GL`` when it is imported, and an unusable value makes ``import
mujoco`` itself fail, which would take the whole package down with rendering. So, once,
before anything imports mujoco: default to ``egl`` (headless, Mesa's llvmpipe on machines
without a GPU), and if the value is unknown or its library is missing, remember why, drop
the variable for this process, and let :mod:`mjws.pictures.render` report it in one line while
everything that needs no GL still works.
"""

from __future__ import annotations

import ctypes.util
import os
import sys

__all__ = ["FIX", "GL_PROBLEM"]

FIX = "install Debian's libegl1 and libgl1-mesa-dri (then MUJOCO_GL=egl), or use MUJOCO_GL=osmesa with libosmesa6"
_LIBS = {"egl": "EGL", "osmesa": "OSMesa", "glfw": "glfw"}
_KNOWN = {"egl", "osmesa", "glfw", "cgl", "wgl"}

GL_PROBLEM: str | None = None

if "mujoco" not in sys.modules:
    os.environ.setdefault("MUJOCO_GL", "egl")
    _value = os.environ["MUJOCO_GL"]
    _lib = _LIBS.get(_value.lower())
    if _value.lower() not in _KNOWN:
        GL_PROBLEM = f"MUJOCO_GL={_value!r} is not an OpenGL backend (egl, osmesa, glfw)"
    elif _lib is not None and _value.lower() != "glfw" and ctypes.util.find_library(_lib) is None:
        GL_PROBLEM = f"MUJOCO_GL={_value} needs lib{_lib}, which is not installed"
    elif (
        _value.lower() == "glfw"
        and sys.platform.startswith("linux")
        and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    ):  # GLFW would print two warnings of its own before MuJoCo's error: say it once, here
        GL_PROBLEM = "MUJOCO_GL=glfw needs a display (DISPLAY is not set); for offscreen rendering use egl"
    if GL_PROBLEM is not None:
        del os.environ["MUJOCO_GL"]  # so that `import mujoco` works; rendering stays off
os.environ.setdefault("MPLBACKEND", "Agg")
