"""Issue 12, inputs: every value parsed to its type, sane physical bounds checked once (mjws.core.limits).

Each case failed before the fix (a traceback, a silent wrong number, or MuJoCo's words); the
negative controls show the bound is not refusing everything near it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import mjws
from mjws.cli import main
from mjws.core import limits
from mjws.spec.expressions import parse_expression

HEAD = 'name = "arm"\nconvention = "standard"\nlength_unit = "m"\nangle_unit = "rad"\n'


def _rev(a: object = 0.1, d: object = 0.0, lim: str = "[-1, 1]", extra: str = "") -> str:
    return f'[[joint]]\ntype = "revolute"\na = {a}\nd = {d}\nalpha = 0.0\nlimits = {lim}\n{extra}\n'


def _one_error_line(capsys, argv: list[str]) -> str:
    """Runs the CLI, asserts exit 2 and exactly one stderr line with no traceback; returns the line."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err and "internal error" not in err, err
    return lines[0]


# ---- the spec: bounds, each naming file, joint and key ------------------------------------------


@pytest.mark.parametrize(
    ("joint", "key", "pattern"),
    [
        (_rev(a=1e308), "a", "1000 m bound on lengths"),
        (_rev(a=1001.0), "a", "1000 m bound on lengths"),
        (_rev(d="1" * 401), "d", "integer of 401 digits"),
        (_rev(lim=f"[-1, {'1' * 401}]"), "limits", "integer of 401 digits"),
        (_rev(lim="[-1e300, 1e300]"), "limits", "continuous"),
        (_rev(lim="[-7, 7]"), "limits", "wider than two turns"),
        (_rev(extra="offset = 1e300"), "offset", "4\\*pi bound on angles"),
        (_rev().replace("alpha = 0.0", "alpha = 1e300"), "alpha", "4\\*pi bound on angles"),
        (_rev(extra="mass = 1e-300"), "mass", "outside \\[1e-06, 1e\\+06\\] kg"),
        (_rev(extra="mass = 1.0\ncom = [0, 0, 0]\ninertia = [1e-20, 1e-20, 1e-20, 0, 0, 0]"), "inertia", "MuJoCo"),
        (_rev(extra="kp = 1e300"), "kp", "1e\\+09 bound"),
        (
            '[[joint]]\ntype = "prismatic"\na = 0.1\ntheta = 0.0\nalpha = 0.0\nlimits = [-1e6, 1e6]\n',
            "limits",
            "1000 m bound on prismatic limits",
        ),
    ],
)
def test_out_of_bounds_values_name_file_joint_key(write_spec, capsys, joint: str, key: str, pattern: str) -> None:
    path = write_spec(HEAD + joint + _rev())
    with pytest.raises(mjws.SpecError, match=pattern) as info:
        mjws.load_robot(path)
    assert info.value.joint == 1 and info.value.key == key and info.value.path == str(path)
    line = _one_error_line(capsys, ["show", str(path)])
    assert str(path) in line and "joint 1" in line and f"key '{key}'" in line


def test_values_at_the_bounds_are_accepted(write_spec) -> None:
    """Negative control: the bounds themselves are valid (and build, compile and step: test below)."""
    tau = 2 * math.pi
    robot = mjws.load_robot(
        write_spec(
            HEAD + "[base]\nxyz = [1000, 0, -1000]\n" + _rev(a=1000.0, lim=f"[{-tau!r}, {tau!r}]", extra="mass = 1e6")
        )
    )
    assert robot.joints[0].a == 1000.0 and robot.limits[0, 1] - robot.limits[0, 0] == 2 * tau


def test_base_and_tool_offsets_are_bounded(write_spec) -> None:
    with pytest.raises(mjws.SpecError, match="1000 m bound") as info:
        mjws.load_robot(write_spec(HEAD + "[base]\nxyz = [1e300, 0, 0]\n" + _rev()))
    assert info.value.key == "base"
    with pytest.raises(mjws.SpecError, match="1000 m bound") as info:
        mjws.load_robot(write_spec(HEAD + "[tool]\nxyz = [0, 0, 1e308]\n" + _rev()))
    assert info.value.key == "tool"


def test_a_zero_length_arm_is_refused(write_spec, capsys) -> None:
    path = write_spec(HEAD + _rev(a="-0.0", d="-0.0"))
    line = _one_error_line(capsys, ["workspace", str(path), "--samples", "1000"])
    assert "the arm has no length" in line and str(path) in line
    # The identity table stays a Robot for the kinematics (an invariant the FK tests use).
    ident = mjws.Robot("ident", "standard", (mjws.Joint("revolute", 0, 0, 0, 0, 0, (-1.0, 1.0), 0.0),))
    with pytest.raises(mjws.SpecError, match="no length"):
        mjws.sample_workspace(ident, 1000)


def test_the_number_of_rows_is_bounded(write_spec) -> None:
    mjws.load_robot(write_spec(HEAD + _rev(a=0.01) * limits.MAX_ROWS))  # control: at the bound
    with pytest.raises(mjws.SpecError, match=f"more than the bound of {limits.MAX_ROWS}") as info:
        mjws.load_robot(write_spec(HEAD + _rev(a=0.01) * (limits.MAX_ROWS + 1)))
    assert info.value.key == "joint"


# ---- nesting depth: SpecError, never RecursionError ---------------------------------------------


@pytest.mark.parametrize(
    ("value", "pattern"),
    [
        ("[" * 600 + "]" * 600, "nested too deeply"),
        ("{a = " * 400 + "1" + "}" * 400, "nested too deeply"),
        ('"' + "(" * 300 + "1" + ")" * 300 + '"', "not an expression"),
        ('"' + "(" * 40 + "1" + ")" * 40 + '"', "nested deeper than 32"),
        ('"' + "-" * 1000 + '1"', "not an expression"),
    ],
)
def test_deep_nesting_is_a_spec_error(write_spec, capsys, value: str, pattern: str) -> None:
    path = write_spec(HEAD + _rev(a=value))
    with pytest.raises(mjws.SpecError, match=pattern):
        mjws.load_robot(path)
    _one_error_line(capsys, ["show", str(path)])


def test_an_extends_chain_is_bounded(tmp_path) -> None:
    (tmp_path / "s0.toml").write_text(HEAD + _rev())
    for k in range(1, 40):
        (tmp_path / f"s{k}.toml").write_text(f'name = "s{k}"\nextends = "s{k - 1}.toml"\n')
    assert mjws.load_robot(tmp_path / "s10.toml").name == "s10"  # control: a short chain loads
    with pytest.raises(mjws.SpecError, match="'extends' chain longer than 16") as info:
        mjws.load_robot(tmp_path / "s39.toml")
    assert info.value.key == "extends"


def test_expressions_are_ascii_and_bounded() -> None:
    assert parse_expression("-" * 31 + "1") == -1.0  # an odd run of signs, read in a loop
    assert parse_expression("(" * 32 + "2" + ")" * 32) == 2.0  # control: at the depth bound
    for text in ("١", "１", "1\u00a0+ 1", "²"):
        with pytest.raises(ValueError, match="unexpected character"):
            parse_expression(text)


# ---- library arguments: types and ranges, naming the argument -------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "error", "pattern"),
    [
        ({"seed": 2**70}, mjws.ArgumentError, r"seed must be an integer in \[0, 2\*\*64\)"),
        ({"seed": -1}, mjws.ArgumentError, "seed must be"),
        ({"seed": 1.5}, TypeError, "seed must be"),
        ({"seed": True}, TypeError, "seed must be"),
        ({"samples": 2**63}, mjws.ArgumentError, "samples must be a positive integer and <= 1099511627776"),
        ({"samples": 1e20}, TypeError, "samples must be"),
        ({"samples": 1.0}, TypeError, "samples must be"),
        ({"voxel": True}, TypeError, "voxel must be a positive length"),
        ({"voxel": 100.0}, mjws.ArgumentError, "larger than the arm's reach bound"),
        ({"voxel": 1e308}, mjws.ArgumentError, "larger than the arm's reach bound"),
        ({"voxel": 5e-324}, mjws.ArgumentError, "needs a larger grid"),
        ({"points": -1}, mjws.ArgumentError, "points must be"),
    ],
)
def test_sample_workspace_arguments(kwargs: dict, error: type, pattern: str) -> None:
    with pytest.raises(error, match=pattern):
        mjws.sample_workspace("wam7", **({"samples": 1000} | kwargs))


def test_sample_workspace_takes_a_name_or_a_robot() -> None:
    by_name = mjws.sample_workspace("smokie", 20_000, voxel=0.05, points=10)
    by_robot = mjws.sample_workspace(mjws.load_robot("smokie"), 20_000, voxel=0.05, points=10)
    assert by_name.volume_m3 == by_robot.volume_m3 > 0
    with pytest.raises(TypeError, match=r"robot must be an mjws\.Robot"):
        mjws.sample_workspace(42, 1000)  # type: ignore[arg-type]


def test_seeds_near_2_64_are_distinct_not_aliased() -> None:
    """A seed is used whole: 2**64 - 1 is not seed -1's alias any more because -1 is refused."""
    r = mjws.load_robot("smokie")
    a = mjws.sample_workspace(r, 4096, seed=2**64 - 1, voxel=0.05, points=0)
    b = mjws.sample_workspace(r, 4096, seed=0, voxel=0.05, points=0)
    assert a.seed == 2**64 - 1 and a.max_reach_m != b.max_reach_m


@pytest.mark.parametrize(
    ("call", "error", "pattern"),
    [
        (lambda: mjws.crosscheck(mjws.load_robot("smokie"), samples=True), TypeError, "samples"),
        (lambda: mjws.crosscheck(mjws.load_robot("smokie"), stepped_targets=10**8), mjws.ArgumentError, "<= 1000"),
        (lambda: mjws.crosscheck(mjws.load_robot("smokie"), seed=-1), mjws.ArgumentError, "seed"),
        (lambda: mjws.solve_ik(mjws.load_robot("smokie"), np.eye(4), restarts=1.5), TypeError, "restarts"),
        (lambda: mjws.solve_ik(mjws.load_robot("smokie"), np.eye(4), seed=2**64), mjws.ArgumentError, "seed"),
        (lambda: mjws.dexterity_map(mjws.load_robot("smokie"), 10, seed=1.5), TypeError, "seed"),
        (lambda: mjws.dexterity_map(mjws.load_robot("smokie"), 10, voxel=True), TypeError, "voxel"),
    ],
)
def test_one_argument_check_everywhere(call, error: type, pattern: str) -> None:
    with pytest.raises(error, match=pattern):
        call()


def test_fk_out_and_q_are_checked() -> None:
    r = mjws.load_robot("wam7")
    q = np.zeros((3, 7))
    ro = np.zeros((3, 4, 4))
    ro.setflags(write=False)
    with pytest.raises(mjws.ArgumentError, match="out must be a writeable array"):
        r.fk(q, out=ro)
    with pytest.raises(TypeError, match="out must be a numpy array"):
        r.fk(q, out=[[0.0] * 4] * 4)  # type: ignore[arg-type]
    for bad in (np.nan, np.inf, -np.inf, 1e17, -1001.0):
        qb = q.copy()
        qb[1, 3] = bad
        with pytest.raises(mjws.ArgumentError, match="must be finite and within ±1000"):
            r.fk(qb)
        with pytest.raises(mjws.ArgumentError, match="must be finite and within ±1000"):
            r.jacobian(qb)
    q[1, 3] = 1000.0  # control: at the bound, and still exact there
    np.testing.assert_allclose(r.fk(q), r.fk_reference(q), rtol=0, atol=1e-12)
    with pytest.raises(TypeError, match="q for wam7 must be an array of numbers"):
        r.fk("0 0 0 0 0 0 0")  # type: ignore[arg-type]


def test_a_robot_of_dicts_is_refused_at_construction() -> None:
    row = {"type": "revolute", "a": 0.1, "alpha": 0.0, "d": 0.0, "theta": 0.0, "offset": 0.0}
    with pytest.raises(TypeError, match=r"joints\[0\] must be an mjws.Joint, got dict"):
        mjws.Robot("x", "standard", [row])  # type: ignore[list-item]


# ---- the command line: options parsed to their type, naming the option ---------------------------


@pytest.mark.parametrize(
    ("argv", "pattern"),
    [
        (["workspace", "wam7", "--seed", "-1"], r"argument --seed: must be an integer in \[0, 2\*\*64\)"),
        (["workspace", "wam7", "--seed", str(2**70)], "argument --seed"),
        (["check", "wam7", "--seed", "-1"], "argument --seed"),
        (["study", "wam7", "--seed", "-1"], "argument --seed"),
        (["workspace", "wam7", "--samples", "1.5e0"], r"--samples: must be a positive integer \(at most 2\*\*40\)"),
        (["workspace", "wam7", "--samples", "1e20"], "argument --samples"),
        (["workspace", "wam7", "--samples", str(2**63)], "argument --samples"),
        (["workspace", "wam7", "--samples", "１０"], "argument --samples"),
        (["check", "wam7", "--targets", "-1"], r"argument --targets: must be an integer in 0..1000, got '-1'"),
        (["check", "wam7", "--targets", "100000000"], "argument --targets"),
        (["check", "wam7", "--samples", "1e9"], r"argument --samples: must be a positive integer \(at most 10000000\)"),
        (["workspace", "wam7", "--voxel", "1e308"], "larger than the arm's reach bound"),
        (["workspace", "wam7", "--voxel", "100"], "larger than the arm's reach bound"),
        (["workspace", "wam7", "--voxel", "٠.١"], "argument --voxel"),
    ],
)
def test_cli_options(capsys, argv: list[str], pattern: str) -> None:
    import re

    line = _one_error_line(capsys, argv)
    assert re.search(pattern, line), line
    assert "samples_a" not in line and "stepped_targets" not in line  # the option's name, not the API's


def test_cli_integer_forms_still_accepted(capsys) -> None:
    """Negative control: 1e4 and 10_000 are integers."""
    assert main(["workspace", "smokie", "--samples", "1e4", "--voxel", "0.1", "--json"]) == 0
    assert main(["workspace", "smokie", "--samples", "10_000", "--voxel", "0.1", "--seed", str(2**64 - 1)]) == 0


@pytest.mark.parametrize("value", ["0", "-3", "1000", "two"])
def test_thread_count_bounds(monkeypatch, capsys, value: str) -> None:
    monkeypatch.setenv("MJWS_NUM_THREADS", value)
    line = _one_error_line(capsys, ["workspace", "smokie", "--samples", "1000", "--voxel", "0.1"])
    assert f"MJWS_NUM_THREADS must be an integer in 1..{limits.MAX_THREADS}, got '{value}'" in line


# ---- a model that validates builds, compiles and steps ------------------------------------------


@pytest.mark.parametrize(
    "text",
    [
        HEAD + _rev(a=1000.0) + _rev(a=1000.0),  # 2 km: perspective cameras (fovy < 180)
        HEAD + '[[joint]]\ntype = "prismatic"\na = 0.0\ntheta = 0.0\nalpha = 0.0\nlimits = [-1000, 1000]\n' + _rev(),
        HEAD + _rev(a=0.0006) + _rev(a=0.0006),
        HEAD + _rev(extra="mass = 1e-6\ncom = [0, 0, 0]\ninertia = [1e-12, 1e-12, 1e-12, 0, 0, 0]") + _rev(),
        HEAD + _rev(extra="mass = 1e6\ncom = [0, 0, 0]\ninertia = [1e6, 1e6, 1e6, 0, 0, 0]") + _rev(),
        HEAD.replace("rad\n", "rad\nmass = 1e-6\n") + _rev() + _rev(),
        HEAD + "[base]\nxyz = [1000, -1000, 1000]\n" + _rev(a=0.05) * limits.MAX_ROWS,
    ],
    ids=["2km", "prismatic-1km", "1mm", "light", "heavy", "total-1mg", "far-32-rows"],
)
def test_valid_models_at_the_bounds_compile_and_step(write_spec, text: str) -> None:
    import mujoco

    robot = mjws.load_robot(write_spec(text))
    model = mjws.compile_model(robot)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    for _ in range(500):
        mujoco.mj_step(model, data)
    assert np.all(np.isfinite(data.qpos))
    assert all(w.number == 0 for w in data.warning)


def test_mujoco_errors_are_translated(monkeypatch) -> None:
    """Whatever MuJoCo still refuses is one line naming the robot's spec and what to change."""
    import mujoco

    def refuse(*args: object, **kwargs: object) -> None:
        raise ValueError("Error: mass and inertia of moving bodies must be larger than mjMINVAL\nElement 'link1'")

    robot = mjws.load_robot("smokie")
    monkeypatch.setattr(mujoco.MjModel, "from_xml_string", refuse)
    with pytest.raises(mjws.SpecError, match=r"MuJoCo cannot compile smokie.s model .*mjMINVAL Element") as info:
        mjws.compile_model(robot)
    assert "\n" not in str(info.value) and info.value.path == robot.path


# ---- the small ones ------------------------------------------------------------------------------


def test_an_override_reports_the_key_at_fault(tmp_path) -> None:
    (tmp_path / "p.toml").write_text(HEAD + _rev(extra="home = 0.5"))
    (tmp_path / "home.toml").write_text(
        'name = "c"\nextends = "p.toml"\n[override.joint1]\nlimits = [-0.2, 0.2]\nhome = 0.5\n'
    )
    (tmp_path / "wide.toml").write_text(
        'name = "c"\nextends = "p.toml"\n[override.joint1]\nlimits = [-20, 20]\nhome = 0.5\n'
    )
    with pytest.raises(mjws.SpecError, match="outside the limits") as info:
        mjws.load_robot(tmp_path / "home.toml")
    assert info.value.key == "home" and info.value.joint == 1
    with pytest.raises(mjws.SpecError, match="4\\*pi bound") as info:
        mjws.load_robot(tmp_path / "wide.toml")
    assert info.value.key == "limits"


def test_glfw_without_a_display_is_one_line(tmp_path) -> None:
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["MUJOCO_GL"] = "glfw"
    argv = ["dexterity", "smokie", "--samples", "1000", "--voxel", "0.2", "--plots", str(tmp_path)]
    run = subprocess.run(
        [sys.executable, "-m", "mjws.cli", *argv], env=env, capture_output=True, text=True, timeout=300
    )
    assert run.returncode == 0
    noise = [line for line in run.stderr.splitlines() if not line.startswith(str(tmp_path))]
    assert len(noise) == 1 and "MUJOCO_GL=glfw needs a display" in noise[0], run.stderr
