"""Exceptions raised by mjws.

Every error mjws raises on purpose derives from :class:`MjwsError`, so a caller can
catch one type. Messages are one line and say what would have been accepted.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["ArgumentError", "ArgumentTypeError", "CheckError", "MjwsError", "MjwsWarning", "RenderError", "SpecError"]


class MjwsError(Exception):
    """Base class of every error mjws raises on purpose."""


class SpecError(MjwsError, ValueError):
    """A robot spec (file or values) is invalid.

    The message names the file, the joint number (1-based) and the key where they
    are known, and what would have been allowed.

    Attributes:
        path: The spec file, or ``None`` for a spec built in memory.
        joint: The 1-based joint number, or ``None`` for a top-level problem.
        key: The offending key, or ``None``.
        reason: The bare reason, without the location prefix.
    """

    def __init__(
        self,
        reason: str,
        *,
        path: str | Path | None = None,
        joint: int | None = None,
        key: str | None = None,
    ) -> None:
        self.path = None if path is None else str(path)
        self.joint = joint
        self.key = key
        self.reason = reason
        where = []
        if self.path is not None:
            where.append(self.path)
        if joint is not None:
            where.append(f"joint {joint}")
        if key is not None:
            where.append(f"key '{key}'")
        prefix = ": ".join([", ".join(where)]) + ": " if where else ""
        super().__init__(prefix + reason)


class ArgumentError(MjwsError, ValueError):
    """A bad argument to an mjws function or command (the message names the argument and what is allowed).

    A :class:`ValueError` too, so code written against the plain ``ValueError`` keeps working.
    """


class ArgumentTypeError(ArgumentError, TypeError):
    """An argument of the wrong type (a float or a bool where an integer is needed, a list for an array).

    Both an :class:`ArgumentError` and a :class:`TypeError`.
    """


class CheckError(MjwsError, ValueError):
    """A consistency check could not be run on the model it was given: the model is not one of
    this robot (a missing site or joint, another number of joints). A check that ran and found a
    disagreement is not an error: its report says ``passed = False``."""


class RenderError(MjwsError):
    """No OpenGL context could be created for offscreen rendering."""


class MjwsWarning(UserWarning):
    """Something mjws repaired or worked around (a damaged kernel-cache entry, a fallback folder);
    the CLI prints it as one ``mjws: warning:`` line."""
