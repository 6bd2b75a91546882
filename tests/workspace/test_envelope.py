"""The best-estimate envelope mesh: closed forms (volume, topology; boxes on and off the lattice), every
bundled arm (closed, against the continuum volume), the files it writes (formats, units, bound, header)
and the command. The outer and inner bounds: tests/workspace/test_bounds.py."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import trimesh

import mjws
from helpers import CASES, box
from mjws.cli import main
from mjws.workspace.envelope import envelope_mesh

# Closed forms at the default 2 cm voxels: (case, relative tolerance, Euler number, shells). 1 % is the
# issue's bound (measured -0.03 % full shell, +0.03 % partial, +0.4 % for the hollow torus, whose 0.05 m
# core is the sharpest curvature here: the samples' support overshoots a concave face by (h/2)²κ/2).
# Euler numbers: 2 per sphere-like shell (the full shell is an outer sphere and an inner void), 0 per torus.
CLOSED = [("full shell", 0.01, 4, 2), ("partial shell", 0.01, 2, 1), ("torus", 0.01, 0, 2)]


@pytest.mark.parametrize(("case", "rel", "euler", "shells"), CLOSED)
def test_envelope_of_closed_forms(case: str, rel: float, euler: int, shells: int) -> None:
    robot, exact, _ = CASES[case]
    env = mjws.sample_workspace(robot).envelope()
    assert env.watertight and env.winding_consistent
    assert env.euler_number == euler and env.shells == shells
    assert env.volume_m3 == pytest.approx(exact, rel=rel)
    # Outward normals: the signed volume is positive (an inward-wound mesh would read negative).
    assert env.trimesh().volume > 0


# A 0.3 × 0.5 × 0.7 m gantry box (three slides; the case, -11 % before the samples were used),
# its faces on the 2 cm lattice, half a voxel and a third of a voxel off it.
OFFSETS = [0.0, 0.01, 0.02 / 3]


@pytest.mark.parametrize("offset", OFFSETS, ids=["on the lattice", "half a voxel off", "a third off"])
def test_flat_faces_on_and_off_the_lattice(offset: float) -> None:
    """Within 1 % of the exact 0.105 m³ (measured -0.29 %, +0.22 %, +0.31 %); the control without the samples
    (the occupancy alone) loses half a voxel per face on the lattice (measured -14.6 %)."""
    o = offset
    robot = box((o, 0.3 + o), (0.1 + o, 0.6 + o), (-0.26 + o, 0.44 + o))
    ws = mjws.sample_workspace(robot, 4_000_000)
    env = ws.envelope()
    assert env.watertight and env.euler_number == 2 and env.moved_share > 0.9
    assert env.volume_m3 == pytest.approx(0.105, rel=0.01)
    if offset == 0.0:
        assert ws.envelope(boundary_samples=0).volume_m3 < 0.105 * 0.9


def test_the_level_and_inset_matter() -> None:
    """Controls: the plain 0.5 level of the binary field gives the voxel cover's overcount (+1.5 % and
    more on the shell), and no inset leaves +1 %: each correction moves the volume the stated way."""
    robot, exact, _ = CASES["full shell"]
    ws = mjws.sample_workspace(robot)
    plain = envelope_mesh(ws, inset=0.0, boundary_samples=0)
    assert plain.volume_m3 > exact * 1.005
    assert abs(ws.envelope(boundary_samples=0).volume_m3 - exact) < abs(plain.volume_m3 - exact)


@pytest.mark.slow
@pytest.mark.parametrize("name", mjws.list_robots())
def test_envelope_of_every_bundled_arm(name: str) -> None:
    """Closed, consistently wound, and enclosing the continuum volume within its stated error or 1 %
    (measured -0.2 … -0.7 %, the WAM -0.4 %)."""
    ws = mjws.sample_workspace(mjws.load_robot(name))
    env = ws.envelope()
    assert env.watertight and env.winding_consistent and env.volume_m3 > 0
    assert ws.volume_continuum_m3 is not None and ws.volume_continuum_err_m3 is not None
    allowed = max(ws.volume_continuum_err_m3, 0.01 * ws.volume_continuum_m3)
    assert abs(env.volume_m3 - ws.volume_continuum_m3) <= allowed
    # Every vertex lies within the reach bound (plus a voxel of smoothing) of DH frame 0's origin.
    frame0 = mjws.load_robot(name).base[:3, 3]
    assert np.linalg.norm(env.vertices - frame0, axis=1).max() <= ws.max_reach_m + 2 * ws.voxel_m


@pytest.mark.parametrize("suffix", [".stl", ".ply", ".obj", ".glb"])
def test_files_load_back_with_their_units(tmp_path, suffix: str) -> None:
    robot = CASES["partial shell"][0]
    env = mjws.sample_workspace(robot, 2_000_000).envelope()
    env.save(tmp_path / f"m{suffix}")
    env.save(tmp_path / f"mm{suffix}", units="mm")
    m = trimesh.load(tmp_path / f"m{suffix}", force="mesh")
    mm = trimesh.load(tmp_path / f"mm{suffix}", force="mesh")
    assert m.is_watertight and abs(m.volume) == pytest.approx(env.volume_m3, rel=1e-5)  # float32 in STL/GLB
    assert abs(mm.volume) == pytest.approx(env.volume_m3 * 1e9, rel=1e-5)
    head = (tmp_path / f"mm{suffix}").read_bytes()[:400]
    if suffix != ".glb":
        assert b"tool envelope, best bound, margin 0 mm; units mm; mounting frame" in head
    else:
        data = (tmp_path / f"mm{suffix}").read_bytes()
        assert b'"units":"mm"' in data and b'"bound":"best"' in data and b'"margin_m":0.0' in data


def test_envelope_command(tmp_path, capsys) -> None:
    out = tmp_path / "ur5e.stl"
    assert main(["envelope", "ur5e", "-o", str(out), "--samples", "2000000", "--json"]) == 0
    m = json.loads(capsys.readouterr().out)
    assert m["watertight"] and m["units"] == "m" and m["frame"] == "mounting" and out.is_file()
    # 2e6 samples leave the cover incomplete (the converged comparison is the slow test above).
    assert math.isfinite(m["volume_m3"]) and m["volume_m3"] == pytest.approx(m["volume_continuum_m3"], rel=0.1)
    assert main(["envelope", "ur5e", "-o", str(tmp_path / "x.step")]) == 2
    assert "mesh format must be one of .stl, .ply, .obj, .glb" in capsys.readouterr().err
    assert not (tmp_path / "x.step").exists()


def test_a_workspace_without_volume_has_no_envelope(write_spec) -> None:
    """A planar two-joint arm sweeps a flat disc: no solid block to mesh — one clear error, not a
    marching-cubes exception."""
    spec = write_spec(
        'name = "planar"\nconvention = "standard"\nlength_unit = "m"\nangle_unit = "deg"\n'
        '[[joint]]\ntype = "revolute"\na = 0.4\nd = 0\nalpha = 0\nlimits = [-170, 170]\n'
        '[[joint]]\ntype = "revolute"\na = 0.3\nd = 0\nalpha = 0\nlimits = [-150, 150]\n'
    )
    ws = mjws.sample_workspace(mjws.load_robot(spec), 2_000_000)
    with pytest.raises(mjws.ArgumentError, match="no voxel block of the workspace is solid enough"):
        ws.envelope()


def test_envelope_command_bounds(tmp_path, capsys) -> None:
    """``--bound outer`` writes its margin into the JSON and the file's header; the arm's swept volume is
    an outer bound only (exit 2, one line, nothing written)."""
    out = tmp_path / "ur5e_outer.ply"
    args = ["envelope", "ur5e", "-o", str(out), "--samples", "2000000", "--voxel", "0.05", "--json"]
    assert main([*args, "--bound", "outer"]) == 0
    m = json.loads(capsys.readouterr().out)
    assert m["bound"] == "outer" and m["of"] == "tool" and m["margin_m"] > 0 and m["watertight"]
    assert f"outer bound, margin {m['margin_m']:.4g} m; units m; mounting frame".encode() in out.read_bytes()[:400]
    bad = tmp_path / "arm.stl"
    assert main(["envelope", "ur5e", "-o", str(bad), "--of", "arm", "--bound", "inner"]) == 2
    err = capsys.readouterr().err
    assert "outer bound only" in err and len(err.strip().splitlines()) == 1 and not bad.exists()


def _split_shells(mesh: trimesh.Trimesh, min_component: float) -> tuple[trimesh.Trimesh, int]:
    """The definition: every shell made a mesh by ``mesh.split``, its volume trimesh's, the small ones dropped."""
    parts = mesh.split(only_watertight=False)
    vols = [abs(float(p.volume)) for p in parts]
    keep = [p for p, v in zip(parts, vols, strict=True) if v >= min_component * sum(vols)]
    return (trimesh.util.concatenate(keep) if len(keep) > 1 else keep[0]), len(keep)


def test_clean_shells_keeps_the_shells_split_keeps() -> None:
    """``clean_shells`` sums each shell's volume over its faces instead of making a mesh per shell: against the
    definition on a mesh of 40 shells far from the origin (two large spheres, an inner void with inward normals,
    bubbles of every size), the same shells kept, the same vertices and faces, at thresholds that keep most of
    them, a few, and one."""
    from mjws.workspace.surface import clean_shells

    rng = np.random.default_rng(4)
    balls = [trimesh.creation.icosphere(3, 1.0), trimesh.creation.icosphere(2, 0.8)]
    balls[1].apply_translation([3.0, 0.0, 0.0])
    void = trimesh.creation.icosphere(2, 0.4)
    void.invert()
    balls.append(void)
    for _ in range(37):
        bubble = trimesh.creation.icosphere(1, float(rng.uniform(0.01, 0.3)))
        bubble.apply_translation(rng.uniform(-6.0, 6.0, 3) + np.array([0.0, 0.0, 8.0]))
        balls.append(bubble)
    mesh = trimesh.util.concatenate(balls)
    mesh.apply_translation([100.0, -50.0, 20.0])  # far from the origin, as a cell's coordinates can be
    counts = []
    for min_component in (1e-4, 3e-3, 0.05, 0.5):
        got, kept = clean_shells(mesh, min_component)
        want, want_kept = _split_shells(mesh, min_component)
        assert kept == want_kept
        assert np.array_equal(got.vertices, want.vertices) and np.array_equal(got.faces, want.faces)
        counts.append(kept)
    assert counts[0] > counts[1] > counts[2] > counts[3] == 1 and counts[2] >= 2
