"""MuJoCo's process-wide settings, made before it is first used: its OpenGL backend, and its log.

MuJoCo reads ``MUJOCO_GL`` when it is imported, and an unusable value makes ``import
mujoco`` itself fail, which would take the whole package down with rendering. So, once,
before anything imports mujoco: default to ``egl`` (headless, Mesa's llvmpipe on machines
without a GPU), and if the value is unknown or its library is missing, remember why, drop
the variable for this process, and let :mod:`mjws.pictures.render` report it in one line while
everything that needs no GL still works.

MuJoCo's log: by default MuJoCo appends every warning to ``MUJOCO_LOG.TXT`` in the working folder
(through a symlink, if one is planted there) and prints it on stdout (inside ``--json`` output). Here
its log file is switched off and its warnings go to Python's :mod:`warnings` as
:class:`~mjws.errors.MjwsWarning` (the CLI prints one ``mjws: warning:`` line each), or, inside
:func:`mujoco_warnings`, to a list the caller reads (the extraction turns them into its own errors,
naming the file).
"""

from __future__ import annotations

import ctypes.util
import os
import sys
import threading
import warnings
from collections.abc import Iterator
from contextlib import contextmanager, suppress

from mjws.errors import MjwsWarning

__all__ = ["FIX", "GL_PROBLEM", "mujoco_warnings"]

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

_captured = threading.local()


def _warning(message: str) -> None:
    """MuJoCo's warning handler (called from C): into the caller's list, or a :class:`MjwsWarning`."""
    text = " ".join(str(message).split())
    sink = getattr(_captured, "sink", None)
    if sink is not None:
        sink.append(text)
        return
    with suppress(Exception):  # warnings turned into errors must not unwind through MuJoCo's C code
        warnings.warn(f"MuJoCo: {text}", MjwsWarning, stacklevel=2)


@contextmanager
def mujoco_warnings() -> Iterator[list[str]]:
    """Collects MuJoCo's warnings of this thread (one line each) instead of warning with them."""
    outer = getattr(_captured, "sink", None)
    _captured.sink = []
    try:
        yield _captured.sink
    finally:
        _captured.sink = outer


def _quiet_log() -> None:
    import mujoco

    config = mujoco.MjLogConfig.get()
    config.logto_file = False  # never a MUJOCO_LOG.TXT in the working folder
    config.set()
    mujoco.set_mju_user_warning(_warning)


_quiet_log()
