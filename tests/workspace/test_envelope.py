"""The envelope mesh: closed forms (volume, topology), every bundled arm (closed, against the continuum
volume), the files it writes (formats, units, header) and the command."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import trimesh

import mjws
from helpers import CASES
from mjws.cli import main
from mjws.workspace.envelope import envelope_mesh

# Closed forms at the default 2 cm voxels: (case, relative tolerance, Euler number, shells). The shells'
# 1 % is the bound (measured -0.07 % full, -0.24 % partial); the torus's tube (0.2 m radius around
# a 0.05 m hollow core, two toroidal shells) is the sharpest curvature here (measured -1.4 %). Euler
# numbers: 2 per sphere-like shell (the full shell is an outer sphere and an inner void), 0 per torus.
CLOSED = [("full shell", 0.01, 4, 2), ("partial shell", 0.01, 2, 1), ("torus", 0.02, 0, 2)]


@pytest.mark.parametrize(("case", "rel", "euler", "shells"), CLOSED)
def test_envelope_of_closed_forms(case: str, rel: float, euler: int, shells: int) -> None:
    robot, exact, _ = CASES[case]
    env = mjws.sample_workspace(robot).envelope()
    assert env.watertight and env.winding_consistent
    assert env.euler_number == euler and env.shells == shells
    assert env.volume_m3 == pytest.approx(exact, rel=rel)
    # Outward normals: the signed volume is positive (an inward-wound mesh would read negative).
    assert env.trimesh().volume > 0


def test_the_level_and_inset_matter() -> None:
    """Controls: the plain 0.5 level of the binary field gives the voxel cover's overcount (+1.5 % and
    more on the shell), and no inset leaves +1 %: each correction moves the volume the stated way."""
    robot, exact, _ = CASES["full shell"]
    ws = mjws.sample_workspace(robot)
    plain = envelope_mesh(ws, inset=0.0)
    assert plain.volume_m3 > exact * 1.005
    assert abs(ws.envelope().volume_m3 - exact) < abs(plain.volume_m3 - exact)


@pytest.mark.slow
@pytest.mark.parametrize("name", mjws.list_robots())
def test_envelope_of_every_bundled_arm(name: str) -> None:
    """Closed, consistently wound, and enclosing the continuum volume within its stated error or 1 %
    (measured -0.2 … -0.7 %)."""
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
        assert b"units mm; mounting frame" in head
    else:
        assert b'"units":"mm"' in (tmp_path / f"mm{suffix}").read_bytes()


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
