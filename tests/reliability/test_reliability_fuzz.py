"""Issue 12, fuzzing: random spec files and random argument vectors never give a traceback.

A spec either loads or raises :class:`~mjws.SpecError`; the CLI either succeeds or exits 2 with
exactly one stderr line. Bounded (``max_examples``, ``deadline``) to run in seconds.
"""

from __future__ import annotations

import json
import string

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import mjws
from mjws.cli import main

_KEYS = ["name", "convention", "length_unit", "angle_unit", "source", "extends", "mass", "joint", "base", "tool",
         "type", "a", "d", "alpha", "theta", "offset", "limits", "home", "direction", "com", "inertia", "kp",
         "lock", "override", "joint1", "xyz", "rpy", "quat", "matrix"]  # fmt: skip
_WORDS = ["revolute", "prismatic", "fixed", "standard", "modified", "m", "cm", "mm", "rad", "deg",
          "continuous", "pi", "-pi/2", "(1+2)*3", "1e308", "١", "wam7", "x.toml", "-" * 40 + "1",
          "(" * 40 + "1" + ")" * 40]  # fmt: skip

_scalars = st.one_of(
    st.integers(min_value=-(10**450), max_value=10**450),
    st.floats(allow_nan=False),  # TOML has nan/inf, written below as words
    st.sampled_from(_WORDS),
    st.text(string.printable + "١１π", max_size=12),
    st.booleans(),
)
_values = st.recursive(
    _scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.sampled_from(_KEYS), inner, max_size=4)),
    max_leaves=12,
)


def _toml_value(v: object) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v).replace("inf", "inf")
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    assert isinstance(v, dict)
    return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"


_base = {"name": "arm", "convention": "standard", "length_unit": "m", "angle_unit": "rad"}
_joint = {"type": "revolute", "a": 0.1, "d": 0.0, "alpha": 0.0, "limits": [-1, 1]}


@st.composite
def _specs(draw: st.DrawFn) -> str:
    top = dict(_base)
    for key in draw(st.lists(st.sampled_from(_KEYS[:8]), max_size=3)):
        top[key] = draw(_values)
    if draw(st.booleans()):
        del top[draw(st.sampled_from(sorted(top)))]
    rows = []
    for _ in range(draw(st.integers(0, 3))):
        row = dict(_joint)
        for key in draw(st.lists(st.sampled_from(_KEYS), max_size=3)):
            row[key] = draw(_values)
        rows.append(row)
    lines = [f"{k} = {_toml_value(v)}" for k, v in top.items() if k != "joint"]
    if "joint" in top:
        lines.append(f"joint = {_toml_value(top['joint'])}")
    for row in rows:
        lines.append("[[joint]]")
        lines += [f"{k} = {_toml_value(v)}" for k, v in row.items()]
    text = "\n".join(lines) + "\n"
    if draw(st.booleans()):  # and now and then raw damage
        cut = draw(st.integers(0, len(text)))
        text = text[:cut] + draw(st.text(max_size=8)) + text[cut:]
    return text


@settings(max_examples=150, deadline=2000, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=_specs())
def test_random_specs_load_or_raise_spec_error(tmp_path, text: str) -> None:
    path = tmp_path / "fuzz.toml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        robot = mjws.load_robot(path)
    except mjws.SpecError as exc:
        assert "\n" not in exc.reason or "TOML" in exc.reason
        return
    assert robot.dof >= 1 and robot.reach_bound() <= 33 * 2 * 1000.0


_OPTS = ["--samples", "--seed", "--voxel", "--frame", "--targets", "--tol", "--method", "--directions", "--rolls",
         "--json", "-o", "--out", "--tip", "--convention", "--pos-tol", "--bogus"]  # fmt: skip
_ARGS = ["1", "0", "-1", "1.5", "1e20", "1.5e0", "2e3", str(2**64), str(2**70), "nan", "inf", "-inf", "1e308",
         "0.1", "100", "١", "wam7", "smokie", "nope", "/dev/null", "", "refine", "x\ny", "--", "-3"]  # fmt: skip


@settings(max_examples=120, deadline=10_000, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    command=st.sampled_from(["show", "workspace", "check", "dexterity", "build", "dh", "reach", "list", "nope"]),
    robot=st.sampled_from(["smokie", "wam7", "no-such", "/dev/null", "", "x.toml", "١"]),
    rest=st.lists(st.one_of(st.sampled_from(_OPTS), st.sampled_from(_ARGS)), max_size=5),
)
def test_random_argv_exits_0_1_or_2_with_one_line(capsys, monkeypatch, tmp_path, command, robot, rest) -> None:
    monkeypatch.chdir(tmp_path)
    argv = [command, robot, *rest]
    # Bounded work: a valid run of a slow command is cut down, not fuzzed for time.
    if command in ("workspace", "dexterity", "check") and "--samples" not in rest:
        argv += ["--samples", "1000"]
    if command == "build":
        argv += ["-o", str(tmp_path / "model")]  # never into the bundled models/ folder
    if command == "check" and "--targets" not in rest:
        argv += ["--targets", "0"]
    status = main(argv)
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err, (argv, err)
    if status == 2:
        assert len(err.strip().splitlines()) == 1, (argv, err)
    else:
        assert status in (0, 1), (argv, status, err)
