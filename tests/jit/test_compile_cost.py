"""Issue 24, the first run: what makes a new arm's kernels cheaper to compile changes no number.

* mjws's kernels compile at LLVM -O2 (:data:`~mjws.jit.compiling.KERNEL_OPT`), numba's other code at its own level;
  -O2 and -O3 give the same bits (compared here on a kernel's output);
* a ``ws`` kernel of several draws (a run's uniform and refinement draws share one; the Kronecker sequence has its
  own) gives the same bits as a kernel of one draw (compared on the grid, the statistics, the captures and the sweep
  cells);
* one ``fk`` kernel serves every DH frame on the way (the tool frame keeps its own, faster one).
"""

from __future__ import annotations

import numpy as np
import pytest
from numba.core import codegen, config

import mjws
from helpers import PART, shell
from mjws.jit import compiling, runtime
from mjws.jit.kernels import fk_source, jacobian_source
from mjws.workspace import sampler as sampler_mod
from mjws.workspace.kernel import METHODS, kernel_methods, workspace_source


def test_kernel_opt_sets_the_level_for_its_duration_only(monkeypatch) -> None:
    monkeypatch.delenv("NUMBA_OPT", raising=False)
    before = int(config.OPT)
    with compiling.kernel_opt():
        assert int(config.OPT) == compiling.KERNEL_OPT == 2
    assert int(config.OPT) == before
    monkeypatch.setenv("NUMBA_OPT", "1")  # the user's own choice is kept
    with compiling.kernel_opt():
        assert int(config.OPT) == before


def test_mjws_kernels_are_optimised_at_o2_and_others_at_numbas_level(monkeypatch, tmp_path) -> None:
    """The optimisation passes built while a kernel of mjws compiles are -O2's; a plain numba function's are not."""
    monkeypatch.delenv("NUMBA_OPT", raising=False)
    monkeypatch.setenv("MJWS_CACHE_DIR", str(tmp_path))
    seen: list[int] = []
    real = codegen.create_pass_builder

    def spy(tm, opt, **kwargs):  # type: ignore[no-untyped-def]
        seen.append(int(opt))
        return real(tm, opt=opt, **kwargs)

    monkeypatch.setattr(codegen, "create_pass_builder", spy)
    source = "import numba\n@numba.njit(cache=True)\ndef k(x, out):\n    out[0] = x[0] * 3.0 + 1.0\n"
    source += f"# {tmp_path.name}\n"  # a module no process has loaded
    out = np.zeros(1)
    runtime.module_kernel(source, "k")(np.array([2.0]), out)
    assert out[0] == 7.0
    assert max(seen) == 2  # numba's first, "cheap" pass is -O0 always: the full one is what the level sets
    seen.clear()
    import numba

    @numba.njit
    def plain(x: float) -> float:
        return x * 5.0

    assert plain(2.0) == 10.0
    assert max(seen) == int(config.OPT) == 3


def test_o2_and_o3_give_the_same_bits(monkeypatch, tmp_path) -> None:
    """The same fk source compiled at both levels (two modules: a comment tells them apart) on 20 000 poses."""
    monkeypatch.delenv("NUMBA_OPT", raising=False)
    monkeypatch.setenv("MJWS_CACHE_DIR", str(tmp_path))
    robot = mjws.load_robot("wam7")
    q = np.random.default_rng(0).uniform(-3, 3, (20_000, robot.dof))
    outs = []
    for level in (2, 3):
        fn = runtime.kernel_module(fk_source(robot, None) + f"# level {level}\n").fk
        out = np.empty((len(q), 4, 4))
        with compiling.kernel_opt():
            if level == 3:
                monkeypatch.setattr(config, "OPT", config._OptLevel(3))
            fn(q.reshape(-1), out.reshape(-1), 0, len(q))
        outs.append(out)
    assert np.array_equal(outs[0], outs[1])
    assert np.abs(outs[0][:, :3, 3]).max() > 0.1  # real poses, not zeros


@pytest.mark.parametrize("method", ["perturb", "kronecker"])
def test_one_kernel_of_every_draw_gives_the_bits_of_a_kernel_of_one(method: str, monkeypatch) -> None:
    """A pilot of the uniform stream, then 2^14 samples of ``method`` (capturing): through the kernel of every draw,
    through the kernels a run uses (:func:`~mjws.workspace.kernel.kernel_methods`), and through a uniform-only kernel
    and then a ``method``-only one, as before the merge."""
    robot = shell(PART)  # a partial turn: the angle-cut sweep cells too

    def run(pilot: tuple[str, ...], then: tuple[str, ...]) -> list[np.ndarray]:
        s = sampler_mod.Sampler(robot, None, 7, 0.03)
        sp = s.sweep
        kernels = [runtime.kernel_module(workspace_source(robot, None, m, sp.joint, sp.mode, sp.ncut)).ws
                   for m in (pilot, then)]  # fmt: skip
        monkeypatch.setattr(s, "_kernel", lambda *_: kernels[0])
        s.run(1 << 14, capture=True)
        seeds = s.sparse_seeds()
        monkeypatch.setattr(s, "_kernel", lambda *_: kernels[1])
        s.run(1 << 14, method, capture=True, seeds=seeds if method == "perturb" else None)
        caps = [x for c in s.captures for x in c]
        cells = [a for t in s.cells for a in t.values()]
        return [s.counts(), s.best_q, s.mn, s.mx, s.reach2, *caps, *cells]

    merged, single = run(METHODS, METHODS), run(("uniform",), (method,))
    used = run(kernel_methods("uniform"), kernel_methods(method))
    assert kernel_methods(method) == (("kronecker",) if method == "kronecker" else ("uniform", "perturb"))
    assert len(merged) == len(single) == len(used) > 7
    assert all(np.array_equal(a, b) for a, b in zip(merged, single, strict=True))
    assert all(np.array_equal(a, b) for a, b in zip(used, single, strict=True))
    assert merged[0].sum() == 2 << 14  # every sample counted
    assert len(merged[5]) > 0  # captures taken


@pytest.mark.parametrize("name", ["wam7", "gen3"])
def test_the_frames_kernel_agrees_with_each_frames_own_kernel(name: str) -> None:
    """``Robot.fk(q, frame=k)`` for a DH frame on the way runs the one kernel of every frame. Against the kernel made
    for that frame alone (compiled here from :func:`fk_source`, as before): the same linear forms, but where a
    product also feeds a later frame LLVM does not fuse it into an FMA, so an entry may differ by its last bit —
    at most 2 ulp of 1 (4.4e-16; measured 2.2e-16 on wam7, gen3, ur5e, panda), and most entries are equal."""
    robot = mjws.load_robot(name)
    q = np.random.default_rng(1).uniform(robot.limits[:, 0], robot.limits[:, 1], (3000, robot.dof))
    for frame in (1, 2, robot.n_joints // 2, robot.n_joints):
        alone = runtime.kernel_module(fk_source(robot, frame)).fk
        want = np.empty((len(q), 4, 4))
        alone(q.reshape(-1), want.reshape(-1), 0, len(q))
        got = robot.fk(q, frame=frame)
        assert np.abs(got - want).max() <= 2 * np.finfo(float).eps, frame
        assert np.mean(got == want) > 0.9, frame
        assert frame == 1 or np.ptp(got[:, :3, :3], axis=0).max() > 0.5  # real poses: joint 1 turns them


def test_the_typing_memo_changes_no_instruction(tmp_path) -> None:
    """The fused workspace kernel of a partial-turn shell (every draw, the sweep cells) compiled in two fresh
    processes, with the memo and with ``MJWS_TYPING_MEMO=0``: the same LLVM IR, character for character; and the
    memo was used (it holds entries)."""
    import os
    import subprocess
    import sys

    code = (
        "import hashlib, sys\nsys.path.insert(0, 'tests')\nfrom helpers import PART, shell\n"
        "from mjws.jit import compiling, runtime\nfrom mjws.workspace.kernel import workspace_source\n"
        "from mjws.workspace.sampler import Sampler\n"
        "s = Sampler(shell(PART), None, 0, 0.03, threads=1)\nsp = s.sweep\n"
        "fn = runtime.kernel_module(workspace_source(s.robot, None, sweep=sp.joint, mode=sp.mode, ncut=sp.ncut)).ws\n"
        "s._kernel = lambda *_: runtime.OneCompile(fn, runtime._writable_cache() / 'x.lock')\ns.run(1000)\n"
        "print(hashlib.sha256(fn.inspect_llvm(fn.signatures[0]).encode()).hexdigest(), len(compiling._MEMO))\n"
    )
    out = []
    for memo in ("1", "0"):
        env = {**os.environ, "MJWS_CACHE_DIR": str(tmp_path / memo), "MJWS_TYPING_MEMO": memo}
        run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
        assert run.returncode == 0, run.stderr
        out.append(run.stdout.split())
    assert out[0][0] == out[1][0]
    assert int(out[0][1]) > 100 and int(out[1][1]) == 0


@pytest.mark.parametrize("name", ["wam7", "gen3"])
def test_the_jacobian_frames_kernel_agrees_with_each_frames_own_kernel(name: str) -> None:
    """``Robot.jacobian(q, frame=k)`` likewise runs one kernel for every frame on the way. Against the kernel made
    for that frame alone: within 1e-15 (entries up to ~1.3 m per rad; measured at most 4.4e-16 on wam7, gen3, ur5e and
    panda, the FMAs LLVM fuses differing), most entries equal, and the columns of the joints from the frame on zero."""
    robot = mjws.load_robot(name)
    q = np.random.default_rng(2).uniform(robot.limits[:, 0], robot.limits[:, 1], (2000, robot.dof))
    for frame in (0, 2, robot.n_joints // 2, robot.n_joints):
        alone = runtime.kernel_module(jacobian_source(robot, frame)).jac
        want = np.zeros((len(q), 6, robot.dof))
        alone(q.reshape(-1), want.reshape(-1), 0, len(q))
        got = robot.jacobian(q, frame=frame)
        assert np.abs(got - want).max() <= 1e-15, frame
        assert np.mean(got == want) > 0.7, frame
        after = [k for k, row in enumerate(robot.free) if row >= frame]
        assert not got[:, :, after].any()
        assert frame == 0 or np.abs(got).max() > 0.1
