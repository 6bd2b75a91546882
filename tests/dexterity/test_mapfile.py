"""Map files: a map is used only for the arm it was made of (by kinematics, not name); a crafted or damaged
map file is one ``ArgumentError`` line (exit 2), never a traceback, a ``MemoryError`` or silent zeros.

The crafted files are the issue's classes (a negative or zero voxel, an unknown symmetry, zero
directions, short arrays, a header declaring terabytes, ...) and hypothesis mutations of a real map.
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
import zipfile
from pathlib import Path

import numpy as np
import numpy.lib.format as npy
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import mjws
from mjws.cli import main
from mjws.dexterity.map import DexterityMap
from mjws.dexterity.sampling import dexterity_map
from mjws.formats.extract import robot_from_mjcf_text
from mjws.formats.mjcf import build_mjcf
from mjws.kinematics.transforms import matrix_to_quat


@pytest.fixture(scope="module")
def ur5e_map(tmp_path_factory) -> tuple[DexterityMap, Path, dict[str, np.ndarray]]:
    m = dexterity_map(mjws.load_robot("ur5e"), 20_000, seed=3)
    path = tmp_path_factory.mktemp("map") / "ur5e.npz"
    m.save(path)
    with np.load(path) as z:
        members = {k: z[k] for k in z.files}
    return m, path, members


def _meta(members: dict[str, np.ndarray]) -> dict:
    return json.loads(str(members["meta"]))


def _write(path: Path, members: dict[str, np.ndarray], meta: dict | None = None) -> Path:
    out = dict(members)
    if meta is not None:
        out["meta"] = np.asarray(json.dumps(meta))
    np.savez(path, **out)
    return path


def _pose_file(tmp_path: Path) -> Path:
    robot = mjws.load_robot("ur5e")
    T = robot.fk(robot.home)
    poses = tmp_path / "p.csv"
    poses.write_text("x,y,z,qw,qx,qy,qz\n" + ",".join(repr(float(v)) for v in [*T[:3, 3], *matrix_to_quat(T[:3, :3])]))
    return poses


# ---- item 4: the arm, by its kinematics --------------------------------------------------------------------


def test_a_map_of_another_arm_of_the_same_name_is_refused(ur5e_map, tmp_path, capsys) -> None:
    m, path, _ = ur5e_map
    ur5e = mjws.load_robot("ur5e")
    longer = dataclasses.replace(ur5e, joints=(dataclasses.replace(ur5e.joints[0], d=0.2625), *ur5e.joints[1:]))
    with pytest.raises(mjws.ArgumentError, match=r"a map of another 'ur5e' \(row 1's d is 0.1625 in the map, 0.2625"):
        m.check_robot(longer)
    # The case, end to end: a spec named ur5e with d1 10 cm longer, answered from the bundled map.
    text = (Path(mjws.load_robot("ur5e").path or "").read_text()).replace("d = 0.1625", "d = 0.2625", 1)
    spec = tmp_path / "ur5e.toml"
    spec.write_text(text)
    assert mjws.load_robot(spec).name == "ur5e"
    assert main(["reach", str(spec), str(_pose_file(tmp_path)), "--map", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(path) in err and "row 1's d" in err, err
    for change in (
        {"tool": ur5e.tool @ _shift(0.001)},
        {"base": _shift(0.01)},
        {"joints": (*ur5e.joints[:2], dataclasses.replace(ur5e.joints[2], limits=(-3.0, 3.0)), *ur5e.joints[3:])},
    ):
        with pytest.raises(mjws.ArgumentError, match="a map of another 'ur5e'"):
            m.check_robot(dataclasses.replace(ur5e, **change))
    with pytest.raises(mjws.ArgumentError, match="a map of 'ur5e', not of 'wam7'"):
        m.check_robot(mjws.load_robot("wam7"))


def _shift(x: float) -> np.ndarray:
    T = np.eye(4)
    T[0, 3] = x
    return T


def test_the_same_arm_passes_whatever_its_name_or_convention(ur5e_map) -> None:
    """The comparison is of kinematics: the UR5e re-extracted from its own MJCF in the modified convention
    (other rows, base and tool; the same arm) and a renamed copy both pass."""
    m, path, _ = ur5e_map
    ur5e = mjws.load_robot("ur5e")
    modified = robot_from_mjcf_text(build_mjcf(ur5e), tip="attachment_site", convention="modified")
    assert modified.convention == "modified"
    m.check_robot(modified)
    m.check_robot(dataclasses.replace(ur5e, name="my_arm"))
    DexterityMap.load(path, robot=ur5e)  # the loader's own check


def test_a_map_without_kinematics_is_not_used(ur5e_map) -> None:
    m, _, _ = ur5e_map
    with pytest.raises(mjws.ArgumentError, match="does not record its robot's kinematics"):
        dataclasses.replace(m, kinematics="").check_robot(mjws.load_robot("ur5e"))


# ---- items 6, 14: every field checked before use ------------------------------------------------------------


def _huge_header_member(shape: tuple[int, ...], dtype: str) -> bytes:
    buf = io.BytesIO()
    npy.write_array_header_1_0(buf, {"descr": dtype, "fortran_order": False, "shape": shape})
    return buf.getvalue() + b"\0" * 64


CRAFTED_META = {
    "negative voxel": ("voxel_m", -0.05, "'voxel_m' must be a positive finite number"),
    "zero voxel": ("voxel_m", 0.0, "'voxel_m' must be a positive"),
    "another voxel": ("voxel_m", 0.04, "'shape'"),
    "unknown symmetry": ("symmetry", "spiral", "'symmetry' must be one of"),
    "wrong symmetry": ("symmetry", "none", "'symmetry' 'none': the map's arm gives 'revolution'"),
    "zero directions": ("directions", 0, "'directions' must be an integer in 1"),
    "other directions": ("directions", 150, "is not the partition"),
    "huge shape": ("shape", [1, 10**6, 10**6], "'shape'"),
    "nan origin": ("grid_origin_m", [float("nan"), 0, 0], "'grid_origin_m' must be a list of 3 finite"),
    "moved axis": ("axis", [0.0] * 12, "'axis' is not where"),
    "bool samples": ("samples", True, "'samples' must be an integer"),
    "string seed": ("seed", "0", "'seed' must be an integer"),
    "frame too far": ("frame", 99, "'frame' 99 is not a DH frame"),
    "no kinematics": ("kinematics", None, "no 'kinematics'"),
    "bad kinematics": ("kinematics", "name = 1", "not a valid spec"),
    "other length": ("manipulability_length_m", 2.0, "reach bound"),
    "big int": ("voxel_m", 10**400, "'voxel_m' must be a positive finite"),
}


@pytest.mark.parametrize("case", sorted(CRAFTED_META))
def test_crafted_metadata_is_one_argument_error(ur5e_map, tmp_path, case: str) -> None:
    _, _, members = ur5e_map
    key, value, pattern = CRAFTED_META[case]
    meta = _meta(members)
    if value is None:
        del meta[key]
    else:
        meta[key] = value
    path = _write(tmp_path / "bad.npz", members, meta)
    with pytest.raises(mjws.ArgumentError, match=pattern) as info:
        DexterityMap.load(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def _array_cases(members: dict[str, np.ndarray]) -> dict[str, tuple[dict[str, object], str]]:
    bits, hits = members["bits"], members["hits"]
    spare = bits.copy()
    spare[0, -1] |= np.uint64(1) << np.uint64(63)  # past the last of 200·12 = 2400 cells (38 words)
    orphan = bits.copy()
    empty = int(np.flatnonzero(hits.reshape(-1) == 0)[0])
    orphan[empty, 0] = np.uint64(1)
    return {
        "short hits": ({"hits": hits.reshape(-1)[:10]}, "'hits' must be a uint32 array of shape"),
        "short bits": ({"bits": bits[:5]}, "'bits' must be a uint64 array of shape"),
        "float bits": ({"bits": bits.astype(np.float64)}, "'bits' must be a uint64"),
        "complex hits": ({"hits": hits.astype(np.complex128)}, "'hits' must be a uint32"),
        "spare bits": ({"bits": spare}, "past the last orientation cell"),
        "bits without hits": ({"bits": orphan}, "cells with no samples"),
        "nan manipulability": ({"manip_max": np.full_like(members["manip_max"], np.nan)}, "'manip_max' must hold"),
        "condition above 1": ({"cond_max": np.full_like(members["cond_max"], 2.0)}, "'cond_max' must hold"),
        "meta of numbers": ({"meta": np.zeros(3)}, "'meta' must be a text"),
        "meta not json": ({"meta": np.asarray("{nope")}, "not valid JSON"),
        "meta a list": ({"meta": np.asarray("[1, 2]")}, "must be a JSON object"),
        "deep json": ({"meta": np.asarray("[" * 100_000 + "]" * 100_000)}, "not valid JSON"),
        "no bits": ({"bits": None}, "no 'bits'"),
    }


def test_crafted_arrays_are_one_argument_error(ur5e_map, tmp_path) -> None:
    _, _, members = ur5e_map
    for case, (change, pattern) in _array_cases(members).items():
        out = {k: v for k, v in {**members, **change}.items() if v is not None}
        path = _write(tmp_path / f"{case.replace(' ', '_')}.npz", out)  # type: ignore[arg-type]
        with pytest.raises(mjws.ArgumentError, match=pattern) as info:
            DexterityMap.load(path)
        assert str(path) in str(info.value) and "\n" not in str(info.value), case


def test_a_header_declaring_terabytes_is_refused_before_any_allocation(ur5e_map, tmp_path) -> None:
    """A 2 kB file whose bits header declares (2^40, 38) words: refused from the header (no MemoryError)."""
    _, _, members = ur5e_map
    path = tmp_path / "huge.npz"
    with zipfile.ZipFile(path, "w") as zf:
        for name in ("meta", "hits"):
            buf = io.BytesIO()
            np.save(buf, members[name])
            zf.writestr(f"{name}.npy", buf.getvalue())
        zf.writestr("bits.npy", _huge_header_member((1 << 40, 38), "<u8"))
    with pytest.raises(mjws.ArgumentError, match=r"'bits' must be a uint64 array of shape"):
        DexterityMap.load(path)
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("meta.npy", _huge_header_member((), "<U100000000"))
        zf.writestr("bits.npy", b"")
        zf.writestr("hits.npy", b"")
    with pytest.raises(mjws.ArgumentError, match=r"\(meta\).*declares .* more than"):
        DexterityMap.load(path)


@pytest.mark.parametrize("kind", ["npy", "text", "empty", "cut", "pickle", "folder"])
def test_files_that_are_not_maps(ur5e_map, tmp_path, kind: str) -> None:
    _, path, members = ur5e_map
    bad = tmp_path / "x.npz"
    if kind == "npy":
        np.save(tmp_path / "x.npy", members["bits"])
        (tmp_path / "x.npy").rename(bad)
    elif kind == "text":
        bad.write_text("hello")
    elif kind == "empty":
        bad.write_bytes(b"")
    elif kind == "cut":
        bad.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    elif kind == "pickle":
        np.savez(bad, **{**members, "hits": np.array([object()], dtype=object)})
    else:
        bad.mkdir()
    with pytest.raises(mjws.ArgumentError, match=str(bad)):
        DexterityMap.load(bad)


def test_crafted_maps_exit_2_from_the_command_line(ur5e_map, tmp_path, capsys) -> None:
    _, _, members = ur5e_map
    poses = str(_pose_file(tmp_path))
    cases = [(k, v) for k, (key, v, _) in CRAFTED_META.items()][:6]
    for n, (case, value) in enumerate(cases):
        meta = _meta(members)
        meta[CRAFTED_META[case][0]] = value
        path = _write(tmp_path / f"m{n}.npz", members, meta)
        assert main(["reach", "ur5e", poses, "--map", str(path)]) == 2, case
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "internal error" not in err, (case, err)


# ---- fuzzing ------------------------------------------------------------------------------------------------

_JSON = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        st.integers(-(10**30), 10**30),
        st.floats(allow_nan=True, allow_infinity=True),
        st.text(max_size=8),
    ),
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=4), inner, max_size=3)),
    max_leaves=8,
)
_META_KEYS = ["robot", "voxel_m", "grid_origin_m", "shape", "directions", "rolls", "asked", "samples", "seed",
              "converged", "est_remaining_rel", "seconds", "spec", "symmetry", "axis", "manipulability_length_m",
              "frame", "kinematics"]  # fmt: skip
_ARRAYS = st.sampled_from(
    [np.zeros(0), np.zeros((3, 3)), np.ones((1, 1, 1), dtype=np.uint32), np.zeros(5, dtype=np.uint64),
     np.array(["a"]), np.zeros((2, 2), dtype=np.complex64), np.full(4, np.inf), None]
)  # fmt: skip


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    meta_changes=st.dictionaries(st.sampled_from(_META_KEYS), _JSON, max_size=3),
    array_changes=st.dictionaries(
        st.sampled_from(["bits", "hits", "manip_max", "manip_mean", "cond_max", "cond_mean"]), _ARRAYS, max_size=2
    ),
    flip=st.one_of(st.none(), st.tuples(st.integers(0, 10**6), st.integers(1, 255))),
)
def test_fuzzed_maps_load_or_raise_one_argument_error(ur5e_map, tmp_path, meta_changes, array_changes, flip) -> None:
    m, _, members = ur5e_map
    meta = {**_meta(members), **meta_changes}
    out = {k: v for k, v in {**members, **array_changes}.items() if v is not None}
    path = _write(tmp_path / "fuzz.npz", out, meta)
    if flip is not None:
        data = bytearray(path.read_bytes())
        data[flip[0] % len(data)] ^= flip[1]
        path.write_bytes(bytes(data))
    try:
        back = DexterityMap.load(path, robot=mjws.load_robot("ur5e"))
    except mjws.ArgumentError as exc:
        assert "\n" not in str(exc) and str(path) in str(exc)
        return
    # Whatever loads answers like the real map: its index and bits are the real ones where the changes kept
    # them (a change the checks let through did not touch what the answers are made of).
    T = mjws.load_robot("ur5e").fk(np.random.default_rng(0).uniform(-3, 3, (50, 6)))
    idx = back.index_at(T)
    assert idx.shape == (50,) and np.all((idx >= 0) & (idx <= 1)) and back.reached(T).shape == (50,)
    np.testing.assert_array_equal(back.bits, m.bits)
    assert math.isfinite(back.reachable_volume_m3())
