"""numpy array files read safely: the header first, then the data only if its shape, dtype and size are acceptable.

``np.load`` allocates whatever shape a file's header claims (a 2 MB file can ask for terabytes) and
reads a pickle where allowed. Here the ``.npy`` header is read on its own, the caller's check sees
the declared shape and dtype, the size is held to a stated bound, and only then is the data read
(never as a pickle). Every problem is one :class:`~mjws.errors.ArgumentError` naming the file.
"""

from __future__ import annotations

import math
import tokenize
import warnings
import zipfile
from collections.abc import Callable
from contextlib import AbstractContextManager
from typing import IO, Any

import numpy as np
import numpy.lib.format as npy

from mjws.errors import ArgumentError

__all__ = ["READ_ERRORS", "read_npy", "real_kind"]

#: What a damaged file raises while numpy or zipfile read it (numpy parses the header with ``ast``, whose
#: tokenizer raises its own error on an unclosed bracket; found by the fuzz tests).
READ_ERRORS = (OSError, ValueError, EOFError, zipfile.BadZipFile, zipfile.LargeZipFile, KeyError, SyntaxError,
               TypeError, OverflowError, RecursionError, tokenize.TokenError)  # fmt: skip

Check = Callable[[tuple[int, ...], np.dtype[Any]], None]


def real_kind(dtype: np.dtype[Any]) -> bool:
    """A plain (unstructured) integer, unsigned or floating-point dtype: no complex, bool, string or object."""
    return dtype.fields is None and dtype.subdtype is None and dtype.kind in "iuf"


def read_npy(
    opener: Callable[[], AbstractContextManager[IO[bytes]]],
    label: str,
    *,
    max_bytes: int,
    check: Check | None = None,
) -> np.ndarray[Any, Any]:
    """The array of the ``.npy`` stream that ``opener()`` opens (twice: header, then data).

    Args:
        opener: Opens the stream from its start (``lambda: open(path, "rb")``, a zip member's ``open``).
        label: Names the file (and member) in errors.
        max_bytes: The most the array may hold.
        check: Called with the declared shape and dtype before any data is read; raises
            :class:`~mjws.errors.ArgumentError` to refuse them.

    Raises:
        ArgumentError: Not a ``.npy`` stream, refused by ``check``, larger than ``max_bytes``, or damaged.
    """
    try:
        # numpy parses the header's dict with ast.literal_eval (nothing is run), which warns of a damaged header's
        # invalid escape sequences (SyntaxWarning on Python 3.12+, shown by default): the error below says it instead.
        with opener() as fh, warnings.catch_warnings():
            warnings.simplefilter("ignore", SyntaxWarning)
            warnings.simplefilter("ignore", DeprecationWarning)
            version = npy.read_magic(fh)
            if version == (1, 0):
                shape, _, dtype = npy.read_array_header_1_0(fh)
            elif version == (2, 0):
                shape, _, dtype = npy.read_array_header_2_0(fh)
            else:
                raise ArgumentError(f"{label}: a .npy format version {version} mjws does not read (1.0 or 2.0)")
    except ArgumentError:
        raise
    except READ_ERRORS as exc:
        raise ArgumentError(f"{label}: not a numpy .npy array ({_short(exc)})") from None
    if any(d < 0 for d in shape):
        raise ArgumentError(f"{label}: its header declares a negative shape {tuple(shape)}")
    if dtype.hasobject:
        raise ArgumentError(f"{label}: holds Python objects (a pickle), which mjws never reads")
    if check is not None:
        check(tuple(shape), dtype)
    size = math.prod(shape) * dtype.itemsize
    if size > max_bytes:
        raise ArgumentError(
            f"{label}: its header declares {_bytes(size)} of data ({shape}, {dtype}), more than the "
            f"{_bytes(max_bytes)} bound"
        )
    try:
        with opener() as fh:
            out = npy.read_array(fh, allow_pickle=False)
    except READ_ERRORS as exc:
        raise ArgumentError(f"{label}: damaged or cut short ({_short(exc)})") from None
    return out


def _short(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return (text[:200] + " …") if len(text) > 200 else (text or type(exc).__name__)


def _bytes(n: int) -> str:
    return f"{n / 2**30:.3g} GiB" if n >= 2**30 else f"{n / 2**20:.3g} MiB"
