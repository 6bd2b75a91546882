"""The Monte Carlo workspace against closed forms, and its guarantees.

Voxel error: a voxel counts when any sample lands in it, so the occupied volume of a
fully sampled set exceeds the true volume by the boundary voxels' outside parts, about
half a voxel layer: ``(2/π)·L·h`` for a curve of length L in 2-D (Buffon: a curve crosses
``(4/π)·L/h`` squares of edge h) and ``(3/4)·S·h`` for a surface of area S in 3-D (a
plane crosses ``(3/2)·S/h²`` cubes on average). The tests allow ±50 % around that.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import mjws
from mjws.jit.streams import draw_configurations
from mjws.workspace.sampling import sample_workspace

TWO_R = """
name = "planar2r"
convention = "standard"
length_unit = "m"
angle_unit = "rad"
[[joint]]
type = "revolute"
a = 0.6
d = 0
alpha = 0
limits = ["-pi", "pi"]
[[joint]]
type = "revolute"
a = 0.4
d = 0
alpha = 0
limits = ["-pi", "pi"]
"""

SHELL = """
name = "spherical"
convention = "standard"
length_unit = "m"
angle_unit = "rad"
[[joint]]
type = "revolute"
a = 0
d = 0
alpha = "-pi/2"
limits = ["-pi", "pi"]
[[joint]]
type = "revolute"
a = 0
d = 0
alpha = "pi/2"
limits = ["-pi", "pi"]
[[joint]]
type = "prismatic"
a = 0
theta = 0
alpha = 0
limits = [0.3, 0.6]
"""


@pytest.mark.parametrize("method", ["uniform", "refine"])
def test_planar_2r_annulus_area(write_spec, method: str) -> None:
    robot = mjws.load_robot(write_spec(TWO_R))
    h = 0.01
    ws = sample_workspace(robot, 4_000_000, voxel=h, method=method)
    area = np.count_nonzero(ws.grid.sum(axis=2)) * h * h
    exact = math.pi * (1.0**2 - 0.2**2)
    excess = (2 / math.pi) * (2 * math.pi * (1.0 + 0.2)) * h  # half a boundary layer, both circles
    assert exact + 0.5 * excess < area < exact + 1.5 * excess, (area, exact, excess)
    assert 1.0 - 1e-4 < ws.max_reach_m <= 1.0 + 1e-12
    # The hole: no occupied column lies wholly inside r < 0.2.
    cols = np.argwhere(ws.grid.sum(axis=2) > 0)
    centres = np.asarray(ws.grid_origin_m[:2]) + (cols + 0.5) * h
    assert np.linalg.norm(centres, axis=1).min() > 0.2 - h


@pytest.mark.parametrize("method", ["uniform", "refine"])
def test_spherical_arm_shell_volume(write_spec, method: str) -> None:
    robot = mjws.load_robot(write_spec(SHELL))
    h = 0.02
    ws = sample_workspace(robot, 4_000_000, voxel=h, method=method)
    exact = 4 / 3 * math.pi * (0.6**3 - 0.3**3)
    excess = 0.75 * 4 * math.pi * (0.6**2 + 0.3**2) * h
    assert exact + 0.5 * excess < ws.volume_m3 < exact + 1.5 * excess, (ws.volume_m3, exact, excess)
    assert 0.6 - 1e-4 < ws.max_reach_m <= 0.6 + 1e-12
    np.testing.assert_allclose(ws.bbox_max_m, [0.6, 0.6, 0.6], atol=2e-3)


@pytest.mark.parametrize("name", mjws.list_robots())
def test_reach_is_bounded_by_the_link_lengths(name: str) -> None:
    robot = mjws.load_robot(name)
    ws = sample_workspace(robot, 200_000)
    assert ws.max_reach_m <= robot.reach_bound()
    assert np.all(np.asarray(ws.bbox_max_m) - robot.base[:3, 3] <= robot.reach_bound())


def test_wam_reach_matches_the_closed_form() -> None:
    ws = sample_workspace(mjws.load_robot("wam7"), 4_000_000)
    exact = math.hypot(0.55, 0.045) + math.hypot(0.3, 0.045) + 0.06
    assert exact - 2e-3 < ws.max_reach_m <= exact + 1e-12
    q = np.asarray(ws.max_reach_q)
    p = mjws.load_robot("wam7").fk(q)[:3, 3] - [0, 0, 0.346]
    assert np.linalg.norm(p) == pytest.approx(ws.max_reach_m, abs=1e-12)


@pytest.mark.parametrize("method", ["uniform", "kronecker"])
def test_kernel_draws_are_the_defined_stream(method: str) -> None:
    """The fused kernel's samples are the counter-based stream (mjws.jit.streams): its grid is the voxel
    histogram of fk(draws) and its farthest sample is the farthest of them (to 1e-14 rad: the kernel
    contracts ``lo + span·u`` into one fused multiply-add where numpy rounds twice, 1 ulp)."""
    from mjws.workspace.grid import grid_geometry

    for name, frame in (("wam6", None), ("wam7", 5), ("wam7", None), ("smokie", 3)):
        robot = mjws.load_robot(name)
        ws = sample_workspace(robot, 256, seed=11, frame=frame, method=method)
        q = draw_configurations(robot, 11, 0, 256, method)
        p = robot.fk(q, frame=frame)[:, :3, 3]
        idx = grid_geometry(robot, ws.voxel_m).index(p)
        expected = np.zeros(ws.grid.shape, dtype=np.int64)
        np.add.at(expected, tuple(idx.T), 1)
        np.testing.assert_array_equal(ws.grid, expected)
        far = int(np.argmax(np.linalg.norm(p - robot.base[:3, 3], axis=1)))
        np.testing.assert_allclose(ws.max_reach_q, q[far], rtol=0, atol=1e-14)


def test_captured_configurations_are_whole_rows_of_the_stream() -> None:
    """The WAM's 7th joint moves none of the points the kernel follows, so its loop does not draw it: a capture
    keeps the sample's index there and the joint is drawn after the blocks. Every captured configuration of a
    uniform pilot is still a whole row of the stream (all seven joints, to 1e-14 rad: the kernel's ``lo + span·u`` is
    one fused multiply-add), in its voxel, and the captures come in the stream's order."""
    from mjws.workspace.sampler import Sampler

    robot = mjws.load_robot("wam7")
    n = 1 << 14
    s = Sampler(robot, None, 8, 0.03)
    s.run(n)
    s.run(n, capture=True)  # samples n … 2n − 1, capturing in the voxels hit at most 3 times so far
    rows = draw_configurations(robot, 8, n, 2 * n)
    caps = np.concatenate([q for _, q in s.captures]).reshape(-1, robot.dof)
    voxels = np.concatenate([v for v, _ in s.captures])
    order = np.argsort(rows[:, 0])  # each capture's sample by its first joint, then the whole row compared
    at = order[np.clip(np.searchsorted(rows[order, 0], caps[:, 0] - 1e-14), 0, n - 1)]
    assert len(caps) > 100 and np.all(np.diff(at) > 0)
    np.testing.assert_allclose(caps, rows[at], rtol=0, atol=1e-14)
    ix, iy, iz = s.geometry.index(robot.fk(caps)[:, :3, 3]).T
    _, ny, nz = s.geometry.shape
    np.testing.assert_array_equal((ix * ny + iy) * nz + iz, voxels)


def test_points_are_the_uniform_stream_whatever_the_method() -> None:
    """The plotting subsample is iid uniform in joint space, also when refinement drew most samples."""
    robot = mjws.load_robot("wam7")
    ws = sample_workspace(robot, 200_000, seed=2, method="refine", points=50_000)
    q = draw_configurations(robot, 2, 0, 50_000)
    np.testing.assert_allclose(ws.points, robot.fk(q)[:, :3, 3], rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", ["uniform", "refine"])
def test_same_seed_same_numbers_at_any_thread_count(monkeypatch, method: str) -> None:
    robot = mjws.load_robot("smokie")
    results = []
    for threads in ("1", "2", "3"):
        monkeypatch.setenv("MJWS_NUM_THREADS", threads)
        results.append(sample_workspace(robot, 3_000_000, seed=5, method=method))
    for other in results[1:]:
        np.testing.assert_array_equal(other.grid, results[0].grid)
        np.testing.assert_array_equal(other.points, results[0].points)
        a, b = results[0].metrics(), other.metrics()
        for key in ("seconds", "samples_per_s"):
            a.pop(key), b.pop(key)
        assert a == b
    assert results[0].samples == 3_000_000
    monkeypatch.setenv("MJWS_NUM_THREADS", "2")
    assert sample_workspace(robot, 3_000_000, seed=6, method=method).volume_m3 != results[0].volume_m3


def test_cli_deterministic_under_numba_num_threads() -> None:
    outs = []
    for threads in ("1", "2"):
        env = dict(os.environ, NUMBA_NUM_THREADS=threads)
        env.pop("MJWS_NUM_THREADS", None)
        proc = subprocess.run(
            [sys.executable, "-m", "mjws.cli", "workspace", "wam7", "--samples", "1000000", "--seed", "3", "--json"],
            capture_output=True, text=True, env=env, check=True,
        )  # fmt: skip
        m = json.loads(proc.stdout)
        outs.append({k: v for k, v in m.items() if k not in ("seconds", "samples_per_s")})
    assert outs[0] == outs[1]
    assert outs[0]["samples"] == 1_000_000


_VECTOR_RUN = """
import hashlib, json, sys
import mjws
from mjws.dexterity.sampling import dexterity_map
from mjws.workspace.sampling import sample_workspace
out = {}
for name, method in (("wam7", "uniform"), ("wam7", "refine"), ("smokie", "uniform")):
    ws = sample_workspace(mjws.load_robot(name), 1_000_003, seed=4, method=method)
    m = ws.metrics()
    m.pop("seconds"), m.pop("samples_per_s")
    out[name + " " + method] = [hashlib.sha256(ws.grid.tobytes()).hexdigest(), json.dumps(m, sort_keys=True)]
for name in ("ur5e", "wam7"):
    d = dexterity_map(mjws.load_robot(name), 300_001, seed=4)
    out[name + " map"] = [hashlib.sha256(d.bits.tobytes() + d.manip_max.tobytes() + d.cond_max.tobytes()).hexdigest()]
wam = mjws.load_robot("wam7")
import numpy as np
from mjws.jit.streams import random_configurations
q = random_configurations(wam, 100_003, np.random.default_rng(4))
out["wam7 fk"] = [hashlib.sha256(wam.fk(q).tobytes() + wam.jacobian(q[:1000]).tobytes()).hexdigest()]
from numba.core import config
print(json.dumps([out, config.CPU_FEATURES]))
"""


@pytest.mark.slow
def test_same_numbers_with_512_bit_vectors() -> None:
    """``MJWS_VECTOR_BITS=512`` (more lanes per instruction on an AVX-512 CPU) changes speed, not results:
    the workspace grids and metrics (uniform, refine, a full and a partial turn) and dexterity maps are
    bit-identical to the default's, each in a fresh process (numba reads its CPU features once). So is the code an
    AVX2 CPU gets (a Zen 2's: LLVM's ``znver2``, every AVX-512 feature off): integer indices, plain stores and the
    unit doubles made of their bits (:mod:`mjws.jit.bits`), run here on this CPU."""
    import llvmlite.binding as llvm

    host = llvm.get_host_cpu_features()
    if not host.get("avx512f", False):
        pytest.skip("this CPU has no AVX-512")
    avx2 = ",".join(
        ("+" if v and "512" not in k and not k.startswith("avx10") else "-") + k for k, v in sorted(host.items())
    )
    runs, features = [], []
    for bits in ("256", "512", "avx2"):
        env = dict(os.environ, MJWS_VECTOR_BITS=bits)
        env.pop("NUMBA_CPU_FEATURES", None)
        if bits == "avx2":
            env.update(MJWS_VECTOR_BITS="256", NUMBA_CPU_NAME="znver2", NUMBA_CPU_FEATURES=avx2)
        proc = subprocess.run([sys.executable, "-c", _VECTOR_RUN], capture_output=True, text=True, env=env, check=True)
        out, feature_text = json.loads(proc.stdout)
        runs.append(out)
        features.append(feature_text)
    assert runs[0] == runs[1] == runs[2]
    assert len(runs[0]) == 6
    assert features[0] is None and "-prefer-256-bit" in features[1]  # each run had the width it asked for
    assert "-avx512dq" in features[2] and "+avx2" in features[2]


def test_vector_bits_setting_is_checked(monkeypatch) -> None:
    import mjws.jit.vectors as vectors

    monkeypatch.setattr(vectors, "_done", False)
    monkeypatch.setenv("MJWS_VECTOR_BITS", "1024")
    with pytest.raises(mjws.errors.ArgumentError, match="MJWS_VECTOR_BITS must be 256 or 512, got '1024'"):
        vectors.configure_vectors()
    monkeypatch.setattr(vectors, "_done", False)
    monkeypatch.setenv("MJWS_VECTOR_BITS", "512")
    monkeypatch.delenv("NUMBA_CPU_FEATURES", raising=False)
    # numba is imported in this process by now: the setting cannot take effect, and says so
    import numba  # noqa: F401

    with pytest.warns(mjws.errors.MjwsWarning, match="no effect"):
        vectors.configure_vectors()
    assert "NUMBA_CPU_FEATURES" not in os.environ


# Measured in a fresh interpreter with tracemalloc, which numpy reports every array to: the peak of
# what the sampling itself allocates (grids, sweep cells, chunk buffers, anything it would keep).
# ru_maxrss, the process's peak resident set, also counts numba's LLVM compiling a kernel, which can
# exceed the sampling's own memory and hide it.
PEAK_GROWTH = """
import json, sys, tracemalloc
import mjws
method, warm, samples, points = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
robot = mjws.load_robot("wam7")
mjws.sample_workspace(robot, warm, method=method, points=0)  # compiled, pools warm
tracemalloc.start()
ws = mjws.sample_workspace(robot, samples, method=method, points=points)
peak = tracemalloc.get_traced_memory()[1]
from mjws.workspace.continuum import cell_bytes, plan
from mjws.workspace.grid import grid_geometry
cells = cell_bytes(plan(robot, None, grid_geometry(robot, 0.02)))
print(json.dumps({"grown_mib": peak / 2**20, "grid_mib": ws.grid.nbytes / 2**20, "cells_mib": cells / 2**20,
                  "threads": mjws.jit.runtime.num_threads(), "samples": ws.samples, "points": len(ws.points),
                  "method": method, "dof": robot.dof}))
"""


def peak_growth(method: str, warm: int, samples: int, points: int = 0) -> dict:
    """Peak memory [MiB] allocated by ``sample_workspace(samples)`` in a fresh process, after a warm-up."""
    args = [method, str(warm), str(samples), str(points)]
    env = dict(os.environ)  # MUJOCO_GL, MJWS_NUM_THREADS, MJWS_CACHE_DIR, NUMBA_* as the tests run
    proc = subprocess.run(
        [sys.executable, "-c", PEAK_GROWTH, *args], capture_output=True, text=True, env=env, check=False
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("method", "warm", "samples"),
    [
        ("uniform", 1_000_000, 100_000_000),  # positions alone would be 2.4 GB
        # Refinement keeps at most one captured configuration per voxel, whatever the sample count.
        ("refine", 1 << 22, 1 << 25),
    ],
)
def test_memory_is_bounded_by_the_grid(method: str, warm: int, samples: int) -> None:
    m = peak_growth(method, warm, samples)
    assert m["samples"] == samples and m["points"] == 0
    assert m["grown_mib"] < bound_mib(m), m


def bound_mib(m: dict) -> float:
    """What a run may hold, whatever its sample count: a few grids (one per thread, the sum, the
    refinement marks), the sweep cells (one set per thread, the merged set and the covers built from
    it: threads + 4 sets), chunk buffers (64 MiB) and, refining, the captured configurations of one
    kernel call (at most 2^20 of (dof + 1) float64, held twice while merging)."""
    captures = 2 * (1 << 20) * (m["dof"] + 1) * 8 / 2**20 if m["method"] == "refine" else 0.0
    return 8 * m["grid_mib"] + (m["threads"] + 4) * m["cells_mib"] + 64 + captures


@pytest.mark.slow
def test_memory_probe_sees_stored_positions() -> None:
    # Control for the test above: keeping 8M positions (192 MB of float64) must push the growth past
    # the same bound, so a sampler that stored its positions or poses would fail it.
    m = peak_growth("uniform", 1_000_000, 8_000_000, points=8_000_000)
    assert m["points"] == 8_000_000
    assert m["grown_mib"] > bound_mib(m), m


def test_convergence_mode_reports_its_history() -> None:
    ws = sample_workspace(mjws.load_robot("wam7"))
    assert ws.converged and ws.est_remaining_rel is not None and ws.est_remaining_rel < 0.01
    samples = [n for n, _ in ws.convergence]
    assert samples == sorted(samples) and samples[-1] == ws.samples
    assert all(b == 2 * a for a, b in itertools.pairwise(samples))
    volumes = [v for _, v in ws.convergence]
    assert volumes == sorted(volumes) and volumes[-1] == ws.volume_m3


def test_refine_beats_uniform_at_equal_budget() -> None:
    ws = sample_workspace(mjws.load_robot("smokie"), 4_000_000, method="refine")
    assert ws.baseline_uniform_volume_m3 is not None
    assert ws.volume_m3 > 1.05 * ws.baseline_uniform_volume_m3
    assert ws.samples == 4_000_000


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"samples": -5}, "samples must be a positive integer"),
        ({"samples": 0}, "samples must be a positive integer"),
        ({"voxel": 0.0}, "voxel must be a positive length"),
        ({"voxel": float("nan")}, "voxel must be a positive length"),
        ({"voxel": 1e-5}, "needs a .* grid"),
        ({"frame": 8}, r"frame must be None \(the tool\) or an int in 0..7"),
        ({"tol": 0.0}, r"tol must be in \(0, 1\)"),
        ({"method": "sobol"}, "method must be"),
    ],
)
def test_bad_arguments(kwargs, pattern) -> None:
    with pytest.raises(mjws.ArgumentError, match=pattern):
        sample_workspace(mjws.load_robot("wam7"), **({"samples": 1000} | kwargs))


def test_cli_json_and_npz(tmp_path, capsys) -> None:
    from mjws.cli import main

    out = tmp_path / "ws.npz"
    assert (
        main(["workspace", "wam6", "--samples", "200000", "--voxel", "0.05", "--frame", "5", "--json", "-o", str(out)])
        == 0
    )
    m = json.loads(capsys.readouterr().out)
    for key in ("samples", "seed", "max_reach_m", "volume_m3", "voxel_m", "bbox_min_m", "bbox_max_m"):
        assert key in m
    assert m["samples"] == 200_000 and m["voxel_m"] == 0.05 and m["frame"] == 5
    data = np.load(out)
    assert json.loads(str(data["metrics"]))["volume_m3"] == m["volume_m3"]
    assert data["grid"].sum() == 200_000 and data["points"].shape == (100_000, 3)
    assert main(["workspace", "wam6", "--samples", "-3"]) == 2


def test_collision_aware_workspace() -> None:
    from mjws.workspace.collisions import in_collision

    robot = mjws.load_robot("wam7")
    ws = sample_workspace(robot, 100_000, collisions=True, collision_samples=20_000)
    c = ws.collisions
    assert c is not None and c["samples"] == 20_000
    assert 0.0 < c["rejected_fraction"] < 1.0
    assert c["free_volume_m3"] < c["volume_m3"]
    folded = robot.home.copy()
    folded[1], folded[3] = 2.0, 3.1  # shoulder forward and elbow fully bent: the hand hits the base
    assert in_collision(robot, np.stack([robot.home, folded])).tolist() == [False, True]
