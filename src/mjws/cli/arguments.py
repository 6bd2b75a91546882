"""The command line's parser and argument types: one-line usage errors, numbers checked as they are read.

:class:`Parser` raises :class:`UsageError` (exit 2, one line) instead of printing argparse's usage, and refuses a
one-value positional that Python 3.11's argparse hands back as a list; the types read integers (digits, or
``1e6`` where exact), counts within bounds, seeds, DH frames and finite, positive lengths.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Sequence
from fractions import Fraction
from typing import NoReturn

from mjws.core.limits import MAX_SEED

__all__ = ["Parser", "UsageError", "count", "finite_float", "frame", "integer", "length", "positive_float", "seed"]


class UsageError(Exception):
    """Bad command-line usage (exit 2)."""


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, no usage dump
        raise UsageError(f"{message} (see 'mjws {self.prog.split()[-1]} --help')" if " " in self.prog else message)

    def parse_known_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: argparse.Namespace | None = None
    ) -> tuple[argparse.Namespace, list[str]]:
        """argparse's parse, and a positional of one value that came back as a list refused as missing: Python
        3.11's argparse gives it ``[]`` when ``--`` is repeated (``mjws reach smokie -- --``)."""
        ns, rest = super().parse_known_args(args, namespace)
        missing = [a for a in self._positionals._group_actions
                   if a.nargs is None and isinstance(getattr(ns, a.dest, None), list)]  # fmt: skip
        if missing:
            names = ", ".join(a.metavar if isinstance(a.metavar, str) else a.dest for a in missing)
            self.error(f"the following arguments are required: {names}")
        return ns, rest


def integer(text: str, what: str) -> int:
    """An integer written as digits, or as ``1e6`` where that is exactly an integer (``1.5e0`` is not)."""
    t = text.strip().replace("_", "")
    if t.lstrip("+-").isdigit() and t.isascii():
        return int(t)
    if t.isascii() and "e" in t.lower():
        mantissa, _, exponent = t.lower().partition("e")
        try:
            value = Fraction(mantissa) * Fraction(10) ** int(exponent)
        except (ValueError, ZeroDivisionError, OverflowError):
            value = None
        if value is not None and value.denominator == 1 and int(exponent) <= 30:
            return int(value)
    raise argparse.ArgumentTypeError(f"must be {what}, got {text!r}")


def count(low: int, high: int) -> Callable[[str], int]:
    """An integer option in ``[low, high]`` (the message states the range)."""
    top = f"2**{high.bit_length() - 1}" if high > 1 << 30 and high & (high - 1) == 0 else str(high)
    what = f"a positive integer (at most {top})" if low == 1 else f"an integer in {low}..{top}"

    def parse(text: str) -> int:
        value = integer(text, what)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be {what}, got {text!r}")
        return value

    return parse


def seed(text: str) -> int:
    value = integer(text, "an integer in [0, 2**64)")
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"must be an integer in [0, 2**64), got {text!r}")
    return value


def frame(text: str) -> int:
    return integer(text, "a DH frame number")


def finite_float(text: str) -> float:
    """A finite number of either sign (a coordinate [m], an angle [rad]); ``nan`` and ``inf`` are refused."""
    try:
        value = float(text) if text.strip().isascii() else math.nan
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def length(text: str) -> float:
    """A finite length >= 0 [m]."""
    value = finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a length >= 0 in metres, got {text!r}")
    return value


def positive_float(text: str) -> float:
    try:
        value = float(text) if text.strip().isascii() else math.nan
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value
