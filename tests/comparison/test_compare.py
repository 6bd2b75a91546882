"""``mjws compare``: records equal to the single-arm commands' JSON, the results cache, the errors, the pictures.

Cheap settings throughout (2^18 samples, 5 cm workspace voxels: the envelope's marching cubes dominate and
scale with the grid), two bundled arms whose kernels the rest of the suite compiles anyway, one shared
module-scoped comparison.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import mjws
from mjws.cli.app import main
from mjws.comparison.arms import MATCH_TOL, claim_match, spec_mass
from mjws.core.io import json_text
from mjws.study import cache as rcache

ARMS = ["ur5e", "panda"]
N = 1 << 18
VOXEL = 0.05
TIMING = {"seconds", "samples_per_s"}  # wall time: the only keys two runs of the same settings may differ in


@pytest.fixture(scope="module")
def shared(tmp_path_factory: pytest.TempPathFactory) -> tuple[mjws.Comparison, Path, Path]:
    root = tmp_path_factory.mktemp("compare")
    result = mjws.compare(ARMS, samples=N, voxel=VOXEL, out_dir=root / "out", cache=root / "cache")
    return result, root / "out", root / "cache"


def _cli_json(capsys: pytest.CaptureFixture[str], args: list[str]) -> dict:
    capsys.readouterr()
    assert main(args) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("arm", ARMS)
def test_records_equal_the_single_arm_commands(shared, arm, capsys) -> None:
    """The same seed and settings through ``mjws workspace --json`` and ``mjws dexterity --json``: every number
    equal, exactly (the same functions; a second implementation would differ in the last bits)."""
    result, _, _ = shared
    rec = next(r for r in json.loads(json_text(result.to_json()))["arms"] if r["robot"] == arm)
    ws = _cli_json(capsys, ["workspace", arm, "--samples", str(N), "--voxel", str(VOXEL), "--json"])
    dx = _cli_json(capsys, ["dexterity", arm, "--samples", str(N), "--json"])
    assert {k: v for k, v in rec["workspace"].items() if k not in TIMING} == {
        k: v for k, v in ws.items() if k not in TIMING
    }
    assert {k: v for k, v in rec["dexterity"].items() if k not in TIMING} == {
        k: v for k, v in dx.items() if k not in TIMING
    }
    for key in ("shoulder_reach_m", "horizontal_reach_m", "wrist_centre_reach_m", "max_reach_m",
                "volume_continuum_m3", "volume_continuum_err_m3"):  # fmt: skip
        assert rec[key] == ws[key], key
    for key in ("dexterous_volume_m3", "index_mean", "manipulability_max", "manipulability_length_m"):
        assert rec[key] == dx[key], key
    assert rec["dof"] == mjws.load_robot(arm).dof


def test_files_written_and_table_rows(shared) -> None:
    result, out, _ = shared
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(mjws.comparison.runner.FILES)
    for name in names:
        if name.endswith(".png"):
            assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = (out / "compare.md").read_text()
    assert text.count("\n| `") == len(ARMS)  # a row per arm
    assert json.loads((out / "compare.json").read_text()) == json.loads(json_text(result.to_json()))
    page = (out / "compare.html").read_text(encoding="utf-8")
    assert "data:image/png;base64," in page or "data:image/webp;base64," in page  # the pictures inlined
    assert 'compare_side.png"' not in page and '<script src="http' not in page  # no link out, no CDN
    assert all(f"3-D view: {arm}" in page for arm in ARMS)  # each arm's scene


def test_second_run_hits_the_cache(shared, monkeypatch) -> None:
    """Nothing is sampled again: the sampling functions would fail if called."""
    first, _, cache = shared

    def refuse(*args, **kwargs):
        raise AssertionError("sampled again despite the cache")

    monkeypatch.setattr(rcache, "sample_workspace", refuse)
    monkeypatch.setattr(rcache, "dexterity_map", refuse)
    again = mjws.compare(ARMS, samples=N, voxel=VOXEL, cache=cache)
    assert [a.cache for a in again.arms] == [{"workspace": "hit", "dexterity": "hit"}] * 2
    for a, b in zip(first.arms, again.arms, strict=True):
        assert a.record()["workspace"] == b.record()["workspace"]
        assert a.record()["dexterity"] == b.record()["dexterity"]
        assert np.array_equal(a.workspace.grid, b.workspace.grid) and np.array_equal(a.dexterity.bits, b.dexterity.bits)


def test_a_changed_spec_or_setting_misses(shared, tmp_path) -> None:
    _, _, cache = shared
    ur5e = mjws.load_robot("ur5e")
    spec = tmp_path / "ur5e.toml"
    spec.write_text(mjws.spec_toml(ur5e).replace('name = "ur5e"', 'name = "ur5e_copy"'))
    robot = mjws.load_robot(spec)
    _, status = rcache.cached_workspace(robot, N, voxel=VOXEL, cache=cache)
    assert status == "miss"  # another name: another spec text
    _, status = rcache.cached_workspace(ur5e, N, voxel=VOXEL, seed=1, cache=cache)
    assert status == "miss"
    _, status = rcache.cached_workspace(ur5e, N, voxel=VOXEL, cache=cache)
    assert status == "hit"
    assert rcache.cache_key(ur5e, {"a": 1}) != rcache.cache_key(robot, {"a": 1})


@pytest.mark.parametrize("damage", ["flip", "truncate", "entry"])
def test_a_damaged_entry_is_recomputed_not_trusted(shared, tmp_path, damage) -> None:
    first, _, _ = shared
    cache = tmp_path / "cache"
    robot = first.arms[0].robot
    ws, status = rcache.cached_workspace(robot, N, voxel=VOXEL, cache=cache)
    assert status == "miss"
    (entry,) = [p for p in cache.iterdir() if not p.name.startswith(".")]
    npz = entry / "result.npz"
    data = bytearray(npz.read_bytes())
    if damage == "flip":
        data[len(data) // 2] ^= 0xFF
        npz.write_bytes(bytes(data))
    elif damage == "truncate":
        npz.write_bytes(bytes(data[: len(data) // 3]))
    else:
        (entry / "entry.json").write_text("{not json")
    warnings: list[str] = []
    again, status = rcache.cached_workspace(robot, N, voxel=VOXEL, cache=cache, warn=warnings.append)
    assert status == "recomputed" and len(warnings) == 1 and "damaged" in warnings[0]
    assert {k: v for k, v in again.metrics().items() if k not in TIMING} == {
        k: v for k, v in ws.metrics().items() if k not in TIMING
    }
    _, status = rcache.cached_workspace(robot, N, voxel=VOXEL, cache=cache)
    assert status == "hit"  # rewritten whole


def test_the_cache_folder_is_private(shared) -> None:
    _, _, cache = shared
    assert cache.stat().st_mode & 0o077 == 0
    cache.chmod(0o777)
    try:
        warnings: list[str] = []
        _, status = rcache.cached_map(mjws.load_robot("ur5e"), 1 << 16, cache=cache, warn=warnings.append)
        assert status == "off" and "not usable" in warnings[0]
    finally:
        cache.chmod(0o700)


def test_workspace_file_round_trip(shared, tmp_path) -> None:
    first, _, _ = shared
    ws = first.arms[1].workspace
    ws.save(tmp_path / "w.npz")
    back = rcache.load_workspace(tmp_path / "w.npz")
    assert back.metrics() == ws.metrics()
    assert np.array_equal(back.points, ws.points) and np.array_equal(back.grid, ws.grid)


def test_claim_matching() -> None:
    """Against the claims' own figures: a reach 0.5 % off matches, 2 % off does not; the nearest is named."""
    iiwa = claim_match("iiwa14", {"shoulder_reach_m": 0.946, "wrist_centre_reach_m": 0.82 * 1.005})
    assert iiwa is not None and iiwa["matches"] == ["wrist_centre_reach_m"]
    ur = claim_match("ur5e", {"shoulder_reach_m": 0.85 * (1 + 2 * MATCH_TOL), "horizontal_reach_m": 0.99})
    assert ur is not None and ur["matches"] == [] and ur["nearest"] == "shoulder_reach_m"
    assert ur["delta_m"] == pytest.approx(0.85 * 2 * MATCH_TOL, rel=1e-12)
    assert claim_match("no_such_arm", {}) is None


def test_spec_mass() -> None:
    assert spec_mass(mjws.load_robot("smokie")) == (18.4, "the spec's total mass")  # the paper's total
    gen3 = mjws.load_robot("gen3")
    mass, why = spec_mass(gen3)
    # Kinova's seven link masses (gen3.toml, from ros_kortex), added by hand
    assert mass == pytest.approx(1.3773 + 1.1636 + 1.1636 + 0.9302 + 0.6781 + 0.6781 + 0.5006, rel=1e-12)
    assert "moving-link masses" in why
    assert spec_mass(mjws.load_robot("iiwa14")) == (None, None)  # KUKA publishes no link masses


def _one_error_line(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mjws: error: "), err
    return err[0]


def test_errors_exit_2_with_one_line(tmp_path, capsys) -> None:
    out = str(tmp_path / "out")
    assert main(["compare", "--out", out]) == 2
    assert "ROBOT" in _one_error_line(capsys)
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    text = mjws.spec_toml(mjws.load_robot("ur5e"))
    (a / "arm.toml").write_text(text)
    (b / "arm.toml").write_text(text)
    assert main(["compare", str(a / "arm.toml"), str(b / "arm.toml"), "--out", out]) == 2
    assert "two arms are named 'ur5e'" in _one_error_line(capsys)
    assert main(["compare", "ur5e", "ur5e", "--out", out]) == 2
    assert "given twice" in _one_error_line(capsys)
    (tmp_path / "bad.toml").write_text(text.replace("[[joint]]", "[[joint]]\nbogus = 1", 1))
    assert main(["compare", "ur5e", str(tmp_path / "bad.toml"), "--out", out]) == 2
    line = _one_error_line(capsys)
    assert "bad.toml" in line and "bogus" in line
    assert main(["compare", "ur5e", "panda", "--out", str(tmp_path / "a" / "arm.toml")]) == 2
    assert "not a folder" in _one_error_line(capsys)
    assert not (tmp_path / "out").exists()  # refused before any work


@pytest.mark.slow
def test_tasks_and_shoulder_alignment(tmp_path) -> None:
    """With tasks each arm is placed (its record's placement is the Placement's best) and drawn."""
    ur5e = mjws.load_robot("ur5e")
    q = np.array([[0.3, -1.2, 1.4, -1.5, -1.4, 0.2], [-0.4, -1.6, 1.0, -0.9, -1.6, 0.0]])
    tasks = ur5e.fk(q)
    tasks[:, 0, 3] += 0.5
    result = mjws.compare(ARMS, samples=N, voxel=VOXEL, tasks=tasks, out_dir=tmp_path, align="shoulder",
                          cache=tmp_path / "cache")  # fmt: skip
    assert (tmp_path / "compare_tasks.png").is_file()
    for arm in result.arms:
        rec = arm.record()
        assert arm.placement is not None
        assert rec["placement"]["coverage"] == arm.placement.best["coverage"]
        assert rec["placement"]["worst_manipulability"] == arm.placement.candidates[0]["worst_manipulability"]
    assert "verified coverage" in (tmp_path / "compare.md").read_text()


@pytest.mark.slow
def test_compare_after_a_study_reuses_its_results(tmp_path, monkeypatch) -> None:
    """The study stores each arm's workspace and map; comparing the same arm at the same settings samples
    nothing (the sampling functions would fail) and gives the study's own numbers."""
    from mjws.study.runner import run_study

    cache = tmp_path / "cache"
    n = 1 << 15  # any count: the cache is keyed by it (a quarter of the arm's swept volume's configurations of N's)
    done = run_study(["ur5e"], samples=n, dexterity_samples=n, out_dir=tmp_path / "study", check_samples=100,
                     render_size=64, animation=False, cache=cache)  # fmt: skip

    def refuse(*args, **kwargs):
        raise AssertionError("sampled again after the study")

    monkeypatch.setattr(rcache, "sample_workspace", refuse)
    monkeypatch.setattr(rcache, "dexterity_map", refuse)
    again = mjws.compare(["ur5e"], samples=n, cache=cache)
    assert again.arms[0].cache == {"workspace": "hit", "dexterity": "hit"}
    study_metrics = json.loads((tmp_path / "study" / "ur5e" / "metrics.json").read_text())
    assert study_metrics["volume_continuum_m3"] == again.arms[0].record()["volume_continuum_m3"]
    assert study_metrics["dexterity"] == json.loads(json_text(again.arms[0].record()["dexterity"]))
    assert done.robots[0].workspace.metrics() == again.arms[0].workspace.metrics()


@pytest.mark.slow
def test_the_command_prints_the_same_records(shared, tmp_path, capsys) -> None:
    """``mjws compare --json`` at the fixture's settings (computed afresh: --no-cache) prints its record."""
    result, _, _ = shared
    args = ["compare", ARMS[0], "--samples", str(N), "--voxel", str(VOXEL), "--out", str(tmp_path), "--no-cache"]
    printed = _cli_json(capsys, [*args, "--json"])
    expected = json.loads(json_text(result.to_json()))
    assert printed["settings"] == expected["settings"] and len(printed["arms"]) == 1
    for got, want in zip(printed["arms"], expected["arms"][:1], strict=True):
        assert got["cache"] == {"workspace": "off", "dexterity": "off"}
        for key in ("workspace", "dexterity"):
            assert {k: v for k, v in got[key].items() if k not in TIMING} == {
                k: v for k, v in want[key].items() if k not in TIMING
            }
        assert {k: v for k, v in got.items() if k not in ("workspace", "dexterity", "cache")} == {
            k: v for k, v in want.items() if k not in ("workspace", "dexterity", "cache")
        }
    assert (tmp_path / "compare.json").is_file()


@pytest.mark.parametrize("name", ["ur5e", "panda", "iiwa14", "gen3"])
def test_the_side_view_stands_upright(name) -> None:
    """The side view's height runs up the mounting z whichever way joint 1's axis points: the shoulder's height
    is its z from the DH table (the Gen3's frame 0 is turned over: d1 = 156.4 + 128.4 mm up, drawn up). The
    data sheet and the comparison share these coordinates, so both stand upright."""
    from mjws.comparison.styles import shoulder_home
    from mjws.pictures.datasheet import side_coordinates

    robot = mjws.load_robot(name)
    expected = {"ur5e": 0.1625, "panda": 0.333, "iiwa14": 0.36, "gen3": 0.2848}[name]  # the specs' d1 [m]
    h, v = side_coordinates(robot, shoulder_home(robot)[None])[0]
    assert v == pytest.approx(expected, abs=1e-12) and h == pytest.approx(0.0, abs=1e-12)


def test_each_arm_has_its_own_colour_dashes_and_marker() -> None:
    from mjws.comparison.styles import style

    looks = [style(i) for i in range(8)]
    for attr in ("color", "linestyle", "marker"):
        assert len({str(getattr(s, attr)) for s in looks}) == 8, attr


def test_the_least_recently_used_entries_go(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(rcache, "MAX_ENTRIES", 2)
    robot = mjws.load_robot("ur5e")
    for seed in (1, 2):
        rcache.cached_workspace(robot, 1 << 12, seed=seed, voxel=VOXEL, cache=tmp_path)
    assert rcache.cached_workspace(robot, 1 << 12, seed=1, voxel=VOXEL, cache=tmp_path)[1] == "hit"  # touched
    rcache.cached_workspace(robot, 1 << 12, seed=3, voxel=VOXEL, cache=tmp_path)  # a third: seed 2's goes
    assert len([p for p in tmp_path.iterdir() if not p.name.startswith(".")]) == 2
    assert rcache.cached_workspace(robot, 1 << 12, seed=1, voxel=VOXEL, cache=tmp_path)[1] == "hit"
    assert rcache.cached_workspace(robot, 1 << 12, seed=2, voxel=VOXEL, cache=tmp_path)[1] == "miss"
