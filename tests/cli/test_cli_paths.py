"""Issue 21, items 2, 8 and 17: an output is never one of the inputs and has the suffix of what is written;
every input is a regular file (a FIFO would block forever); every output is checked before any work."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import mjws
from mjws.cli import main
from mjws.core import io

ARM = """<mujoco model="arm">
  <compiler angle="radian" meshdir="meshes"/>
  <asset><mesh name="link" file="link.stl"/><texture name="t" type="2d" file="tex.png"/></asset>
  <include file="extra.xml"/>
  <worldbody>
    <body name="l1">
      <joint name="j1" type="hinge" axis="0 0 1" range="-2 2"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02"/>
      <body name="l2" pos="0.3 0 0">
        <joint name="j2" type="hinge" axis="0 1 0" range="-2 2"/>
        <geom type="mesh" mesh="link"/>
        <site name="tip" pos="0.2 0 0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""
SPEC = 'name = "arm"\nconvention = "standard"\nlength_unit = "m"\nangle_unit = "rad"\n' + (
    '[[joint]]\ntype = "revolute"\na = 0.3\nd = 0.1\nalpha = 0.5\nlimits = [-2, 2]\n' * 2
)


def _model(folder: Path) -> Path:
    """An MJCF arm with a mesh, a texture and an include (all regular files)."""
    import imageio.v3 as iio
    import trimesh

    (folder / "meshes").mkdir(parents=True)
    trimesh.creation.box(extents=(0.2, 0.05, 0.05)).export(folder / "meshes" / "link.stl")
    iio.imwrite(folder / "tex.png", np.zeros((4, 4, 3), np.uint8))
    (folder / "extra.xml").write_text('<mujoco><default><geom rgba="1 0 0 1"/></default></mujoco>\n')
    (folder / "arm.xml").write_text(ARM)
    return folder / "arm.xml"


@pytest.fixture
def no_work(monkeypatch):
    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("work started before the output paths were checked")

    for target in ("mjws.cli.commands.sample_workspace", "mjws.dexterity.sampling.dexterity_map"):
        monkeypatch.setattr(target, refuse)


def _refused(capsys, argv: list[str], *needles: str) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("mjws: error: "), err
    for needle in needles:
        assert needle in err, (needle, err)
    return err


def test_an_output_that_is_an_input_is_refused(tmp_path, capsys, no_work) -> None:
    xml = _model(tmp_path / "model")
    spec = tmp_path / "arm.toml"
    spec.write_text(SPEC)
    link = tmp_path / "link.toml"
    link.symlink_to(spec)
    poses = tmp_path / "poses.csv"
    poses.write_text("x,y,z,qw,qx,qy,qz\n0.3,0.1,0.4,1,0,0,0\n")
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(mjws.build_urdf(mjws.load_robot(spec)))
    before = {p: p.read_bytes() for p in (xml, spec, urdf, poses, xml.parent / "meshes" / "link.stl")}
    cases = [
        (["dh", str(urdf), "-o", str(urdf)], urdf),
        (["dh", str(spec), "-o", str(link)], link),  # the same file through a link
        (["dh", str(xml), "-o", str(xml)], xml),
        (["workspace", str(spec), "--samples", "1000", "-o", str(spec)], spec),
        (["dexterity", str(spec), "--samples", "1000", "-o", str(spec)], spec),
        (["envelope", str(xml), "--samples", "1000", "-o", str(xml.parent / "meshes" / "link.stl")], None),  # a mesh
        (["build", str(xml), "-o", str(xml.parent)], xml),  # would write arm.xml over the model it reads
    ]
    for argv, named in cases:
        _refused(capsys, argv, "is the input", "choose another output", *([str(named)] if named else []))
    assert {p: p.read_bytes() for p in before} == before  # every input untouched
    assert main(["dh", str(urdf), "-o", str(tmp_path / "new.toml")]) == 0  # control: another path is written
    capsys.readouterr()
    study = tmp_path / "out"
    (study / "arm").mkdir(parents=True)
    inside = study / "arm" / "arm.toml"
    inside.write_text(SPEC)
    _refused(capsys, ["study", str(inside), "--out", str(study)], f"{study / 'arm'}: holds the input")
    assert inside.read_text() == SPEC


def test_an_output_whose_suffix_is_not_what_is_written_is_refused(tmp_path, capsys, no_work) -> None:
    poses = tmp_path / "poses.csv"
    spec = tmp_path / "arm.toml"
    spec.write_text(SPEC)
    for argv, needle in [
        (["dexterity", "ur5e", "--samples", "1000", "-o", str(poses)], "written as .npz"),
        (["workspace", str(spec), "--samples", "1000", "-o", str(tmp_path / "w.toml")], "written as .npz"),
        (["workspace", str(spec), "--samples", "1000", "-o", str(tmp_path / "w")], "not no suffix"),
        (["dh", "ur5e", "-o", str(tmp_path / "ur5e.urdf")], "written as .toml"),
        (["envelope", "ur5e", "-o", str(tmp_path / "e.npz")], "mesh format must be one of"),
    ]:
        _refused(capsys, argv, needle)
    assert not poses.exists() and not list(tmp_path.glob("w*"))
    assert main(["dh", "smokie", "-o", str(tmp_path / "S.TOML")]) == 0  # the suffix in any case
    assert mjws.load_robot(tmp_path / "S.TOML").dof == 6


def test_picture_paths_are_checked_before_the_map_is_written(tmp_path, capsys, no_work) -> None:
    plots = tmp_path / "plots"
    (plots / "dexterity_index.png").mkdir(parents=True)  # a folder where a picture goes
    out = tmp_path / "map.npz"
    _refused(capsys, ["dexterity", "smokie", "--samples", "1000", "-o", str(out), "--plots", str(plots)],
             "dexterity_index.png", "is a folder")  # fmt: skip
    assert not out.exists()
    assert io.check_output_file(tmp_path / "a" / "b.png", parent_made=True) == tmp_path / "a" / "b.png"


_FIFO_CASES = r"""
import json, os, sys
from mjws.cli import main
base, cases = sys.argv[1], json.loads(sys.argv[2])
out = {}
for name, argv in cases.items():
    rc = main(argv)
    out[name] = rc
print(json.dumps(out))
"""


def test_fifos_are_never_opened(tmp_path) -> None:
    """A FIFO as a spec, a mesh, an include, a texture, a map and a pose file: one line each, at once. Run in a
    subprocess with a timeout, so that a regression (a blocked ``open``) fails instead of hanging."""
    spec = tmp_path / "arm.toml"
    spec.write_text(SPEC)
    poses = tmp_path / "poses.csv"
    poses.write_text("x,y,z,qw,qx,qy,qz\n0.3,0.1,0.4,1,0,0,0\n")
    models = {}
    for part in ("meshes/link.stl", "extra.xml", "tex.png"):
        xml = _model(tmp_path / part.replace("/", "_"))
        (xml.parent / part).unlink()
        os.mkfifo(xml.parent / part)
        models[part] = xml
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    spec_fifo, map_fifo, pose_fifo = tmp_path / "spec.toml", tmp_path / "map.npz", tmp_path / "poses.npy"
    for p in (spec_fifo, map_fifo, pose_fifo):
        os.mkfifo(p)
    (tmp_path / "child.toml").write_text('name = "child"\nextends = "spec.toml"\n')
    cases = {
        "spec": ["show", str(spec_fifo)],
        "extended spec": ["show", str(tmp_path / "child.toml")],
        "mesh": ["dh", str(models["meshes/link.stl"])],
        "include": ["dh", str(models["extra.xml"])],
        "texture": ["check", str(models["tex.png"]), "--samples", "10", "--targets", "0"],
        "map": ["reach", str(spec), str(poses), "--map", str(map_fifo)],
        "poses": ["reach", str(spec), str(pose_fifo)],
        "model": ["dh", str(fifo.with_suffix(".xml"))],
    }
    os.mkfifo(fifo.with_suffix(".xml"))
    env = {**os.environ, "MJWS_NUM_THREADS": "1"}
    proc = subprocess.run([sys.executable, "-c", _FIFO_CASES, str(tmp_path), json.dumps(cases)], env=env,
                          capture_output=True, text=True, timeout=120)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout) == dict.fromkeys(cases, 2)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == len(cases), proc.stderr
    assert all(ln.startswith("mjws: error: ") and "is a FIFO, not a regular file" in ln for ln in lines), lines
    for part, xml in models.items():
        assert any(str(xml) in ln and str(xml.parent / part) in ln for ln in lines), part


def test_input_problem_names_each_kind(tmp_path) -> None:
    os.mkfifo(tmp_path / "p")
    assert io.input_problem(tmp_path / "p") == "is a FIFO, not a regular file: mjws reads only regular files"
    assert io.input_problem(tmp_path) == "is a folder, not a file"
    assert io.input_problem(tmp_path / "none") == "no such file"
    if Path("/dev/null").exists():
        assert "is a device" in (io.input_problem("/dev/null") or "")
    (tmp_path / "f").write_text("x")
    (tmp_path / "l").symlink_to(tmp_path / "f")
    assert io.input_problem(tmp_path / "f") is None and io.input_problem(tmp_path / "l") is None
    with pytest.raises(mjws.ArgumentError, match="is a FIFO"):
        io.check_input_file(tmp_path / "p")


def test_model_references_follow_includes_and_urdf_bare_names(tmp_path) -> None:
    from mjws.formats.inputs import model_references, robot_inputs

    xml = _model(tmp_path / "m")
    (xml.parent / "extra.xml").write_text('<mujoco><include file="deeper.xml"/></mujoco>')
    (xml.parent / "deeper.xml").write_text("<mujoco/>")
    found = {p.name for p in model_references(xml)}
    assert found == {"arm.xml", "link.stl", "tex.png", "extra.xml", "deeper.xml"}
    urdf = tmp_path / "u" / "arm.urdf"
    urdf.parent.mkdir()
    (urdf.parent / "link.stl").write_text("solid x\nendsolid x\n")
    urdf.write_text(
        textwrap.dedent("""\
        <robot name="arm"><link name="a"><visual><geometry><mesh filename="package://arm/meshes/link.stl"/>
        </geometry></visual></link></robot>""")
    )
    assert [p.name for p in model_references(urdf)] == ["arm.urdf", "link.stl"]  # MuJoCo strips the path
    child = tmp_path / "child.toml"
    child.write_text('name = "c"\nextends = "wam7"\n')
    assert [p.name for p in robot_inputs(child)] == ["child.toml", "wam7.toml"]
    assert [p.name for p in robot_inputs("wam6")][:1] == ["wam6.toml"]
