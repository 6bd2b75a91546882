"""Pose files: a ``.npy`` header is checked before its data is read (no terabyte allocation from a tiny file),
complex or non-numeric arrays are refused (not silently cast), suffixes in any case; fuzzed files either
load as valid rows or raise one ``ArgumentError`` line naming the file."""

from __future__ import annotations

import io
import math
import tracemalloc

import numpy as np
import numpy.lib.format as npy
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import mjws
from mjws.cli import main
from mjws.formats import poses
from mjws.formats.poses import load_poses

GOOD = np.array([[0.1, 0.2, 0.3, 1.0, 0.0, 0.0, 0.0], [0.4, 0.0, 0.5, 0.0, 1.0, 0.0, 0.0]])


def _header_only(path, shape: tuple[int, ...], descr: str = "<f8") -> None:
    with path.open("wb") as fh:
        npy.write_array_header_1_0(fh, {"descr": descr, "fortran_order": False, "shape": shape})
        fh.write(b"\0" * 56)


def test_a_huge_declared_shape_is_refused_from_the_header(tmp_path, capsys) -> None:
    """2^40 rows declared in a 200-byte file: refused in one line, allocating nothing near it (tracemalloc
    sees numpy's allocations; 10 MB is far below the 61 TB asked and far above the reader's own needs)."""
    path = tmp_path / "huge.npy"
    _header_only(path, (1 << 40, 7))
    tracemalloc.start()
    try:
        with pytest.raises(mjws.ArgumentError, match=r"huge.npy: 1099511627776 poses, more than the bound"):
            load_poses(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 10e6
    assert main(["reach", "ur5e", str(path)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "internal error" not in err


def test_a_header_with_an_invalid_escape_is_refused_without_a_warning(tmp_path) -> None:
    """numpy reads the header's dict with ``ast.literal_eval``, which warns of an invalid escape sequence (a
    SyntaxWarning, printed by default on Python 3.12+; a DeprecationWarning before): the file is refused in one
    error line and nothing else is said (every warning recorded here)."""
    import warnings

    path = tmp_path / "esc.npy"
    head = b"{'descr': '<f8', 'fortran_order': False, 'shape': (2, 7), 'x': '\\q'}"
    assert head.count(b"\\") == 1  # one backslash before q: an invalid escape in the literal
    pad = 64 - (10 + len(head) + 1) % 64
    path.write_bytes(b"\x93NUMPY\x01\x00" + (len(head) + pad + 1).to_bytes(2, "little") + head + b" " * pad + b"\n")
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        with pytest.raises(mjws.ArgumentError, match=r"esc\.npy: "):
            load_poses(path)
    assert seen == []


def test_a_short_file_under_its_header_is_refused(tmp_path) -> None:
    path = tmp_path / "cut.npy"
    _header_only(path, (1000, 7))
    with pytest.raises(mjws.ArgumentError, match=r"cut\.npy: damaged or cut short"):
        load_poses(path)


@pytest.mark.parametrize(
    ("array", "pattern"),
    [
        (GOOD.astype(np.complex128), "must be a real-valued .* got complex"),
        (GOOD > 0, "got bool"),
        (GOOD.astype(str), "got <U"),
        (np.zeros(3, dtype=[("x", "f8"), ("y", "f8")]), "must be a real-valued"),
        (GOOD.reshape(2, 7, 1), r"got float64 \(2, 7, 1\)"),
        (np.array([object()] * 7, dtype=object).reshape(1, 7), "holds Python objects"),
    ],
)
def test_arrays_that_are_not_real_rows_are_refused(tmp_path, array: np.ndarray, pattern: str) -> None:
    path = tmp_path / "p.npy"
    np.save(path, array, allow_pickle=True)
    with pytest.raises(mjws.ArgumentError, match=pattern):
        load_poses(path)


def test_integer_and_float32_rows_and_upper_case_suffixes_are_accepted(tmp_path) -> None:
    for name, array in (("a.NPY", GOOD), ("b.npy", GOOD.astype(np.float32)), ("c.npy", np.rint(GOOD).astype(int))):
        np.save(tmp_path / "t.npy", array)
        (tmp_path / "t.npy").rename(tmp_path / name)
        np.testing.assert_array_equal(load_poses(tmp_path / name), array.astype(np.float64))
    (tmp_path / "d.CSV").write_text("x,y,z,qw,qx,qy,qz\n0.1,0.2,0.3,1,0,0,0\n")
    np.testing.assert_array_equal(load_poses(tmp_path / "d.CSV"), GOOD[:1])


def test_huge_values_are_refused_without_numpy_warnings(tmp_path, recwarn) -> None:
    path = tmp_path / "p.csv"
    path.write_text("x,y,z,qw,qx,qy,qz\n0,0,0,1e200,1e200,0,0\n")
    with pytest.raises(mjws.ArgumentError, match=r"row 1: quaternion .* has norm inf"):
        load_poses(path)
    path.write_text("x,y,z,qw,qx,qy,qz\n0,2e6,0,1,0,0,0\n")
    with pytest.raises(mjws.ArgumentError, match="row 1, column y: beyond the 1e"):
        load_poses(path)
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]


def test_more_rows_than_the_bound_are_refused(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(poses, "MAX_POSES", 3)
    np.save(tmp_path / "p.npy", np.tile(GOOD, (2, 1)))
    with pytest.raises(mjws.ArgumentError, match="4 poses, more than the bound of 3"):
        load_poses(tmp_path / "p.npy")
    (tmp_path / "p.csv").write_text("x,y,z,qw,qx,qy,qz\n" + "0,0,0,1,0,0,0\n" * 4)
    with pytest.raises(mjws.ArgumentError, match="more than the bound of 3 poses"):
        load_poses(tmp_path / "p.csv")


def _npy_bytes(array: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, array)
    return buf.getvalue()


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    kind=st.sampled_from(["npy", "csv"]),
    cut=st.integers(0, 400),
    noise=st.binary(max_size=16),
    where=st.integers(0, 400),
    shape=st.sampled_from([(2, 7), (0, 7), (7,), (2, 6), (3, 7, 1), (1 << 50, 7), (-1, 7)]),
    text=st.text(alphabet=st.sampled_from(list("0123456789.,-e\n naifx")), max_size=80),
)
def test_fuzzed_pose_files_load_or_raise_one_argument_error(tmp_path, kind, cut, noise, where, shape, text) -> None:
    path = tmp_path / f"p.{kind}"
    if kind == "npy":
        data = bytearray(_npy_bytes(GOOD))
        if shape != (2, 7):
            buf = io.BytesIO()
            npy.write_array_header_1_0(buf, {"descr": "<f8", "fortran_order": False, "shape": shape})
            data = bytearray(buf.getvalue()) + data[128:]
        data[where % (len(data) + 1) : where % (len(data) + 1)] = noise
        path.write_bytes(bytes(data[: max(cut, 10)] if cut < 300 else data))
    else:
        path.write_text("x,y,z,qw,qx,qy,qz\n" + text, encoding="utf-8")
    try:
        rows = load_poses(path)
    except mjws.ArgumentError as exc:
        assert "\n" not in str(exc) and str(path) in str(exc)
        return
    assert rows.ndim == 2 and rows.shape[1] == 7 and len(rows) >= 1 and np.isfinite(rows).all()
    assert np.allclose(np.linalg.norm(rows[:, 3:], axis=1), 1.0, atol=1e-6, rtol=0) and math.isfinite(rows.sum())
