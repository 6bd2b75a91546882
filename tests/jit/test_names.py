"""Single-assignment names (mjws.jit.names): which names are renamed, that the renamed code computes what the code
computed (as plain Python, on hand-made functions and on the generated kernels), and that the compiled kernels give
the same bits both ways."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest

import mjws
from helpers import PART, shell
from mjws.dexterity import sampling as dexterity_sampling
from mjws.dexterity.kernel import dexterity_source
from mjws.jit import runtime
from mjws.jit.kernels import fk_source, jacobian_source
from mjws.jit.names import single_assignment
from mjws.workspace import sampler as sampler_mod
from mjws.workspace.kernel import kernel_methods, workspace_source

HAND_MADE = """
def f(x, out):
    acc = 0.0
    for j in range(3):
        t = x[j] * 2.0
        t = t + 1.0
        u = t * t
        out[j] = u
        acc = acc + u
        sr = 0 if j == 1 else j
    out[3] = acc
    for j in range(2):
        a = x[j]
        b = a + 1.0
        if b > 1.5:
            out[4 + j] = b
        c = a * 2.0
        out[6 + j] = c
    p, q = x[0], x[1]
    r = s = x[2]
    w = p + q
    w += r
    out[8] = w + s
    n = 2
    v = np.zeros(n, dtype=np.float64)
    dtype = v[0] + 3.0
    out[9] = dtype
"""


def _function(source: str, name: str):  # type: ignore[no-untyped-def]
    """Function ``name`` of ``source`` run as a module (``np`` in scope); a generated kernel's plain-Python function
    (its ``py_func``: not compiled, and not cached, as ``<kernel>`` has no file)."""
    env: dict[str, object] = {"np": np}
    exec(compile(source.replace("cache=True", "cache=False"), "<kernel>", "exec"), env)
    return getattr(env[name], "py_func", env[name])


def test_each_definition_of_a_block_local_temporary_gets_its_own_name() -> None:
    out = single_assignment(HAND_MADE)
    assert "t__0 = x[j] * 2.0" in out and "t__1 = t__0 + 1.0" in out and "u__0 = t__1 * t__1" in out
    assert "out[j] = u__0" in out and "acc = acc + u__0" in out
    assert "dtype__0 = v__0[0] + 3.0" in out and "np.zeros(n__0, dtype=np.float64)" in out  # a keyword: no name
    x = np.array([0.3, 0.9, -1.7])
    want, got = np.zeros(10), np.zeros(10)
    _function(HAND_MADE, "f")(x, want)
    _function(out, "f")(x, got)
    assert np.array_equal(want, got) and np.count_nonzero(want) >= 9


@pytest.mark.parametrize(
    ("name", "why"),
    [
        ("acc", "carried from one iteration to the next"),
        ("sr", "defined before any use in the only block naming it: renamed"),
        ("a", "used again after a nested block"),
        ("b", "named in an if line"),
        ("p", "a tuple target"),
        ("r", "a chained target"),
        ("w", "an augmented target"),
        ("n", "used as an argument only, but its block is fine: renamed"),
    ],
)
def test_names_that_may_live_past_their_block_are_kept(name: str, why: str) -> None:
    """A name is renamed only where every block that mentions it defines it first and nothing else names it."""
    out = single_assignment(HAND_MADE)
    renamed = re.search(rf"\b{name}__0\b", out) is not None
    assert renamed == (name in ("sr", "n")), why


def test_source_that_already_has_renamed_names_is_left_alone() -> None:
    once = single_assignment(HAND_MADE)
    assert single_assignment(once) == once
    plain = "def g(x):\n    return x\n"
    assert single_assignment(plain) == plain  # nothing to rename


@pytest.mark.parametrize("name", ["wam7", "gen3"])
def test_renamed_fk_and_jacobian_compute_what_the_generated_code_computes(name: str) -> None:
    """Run as plain Python (no compiler, no fused multiply-add): the same numbers, exactly."""
    robot = mjws.load_robot(name)
    q = np.random.default_rng(3).uniform(robot.limits[:, 0], robot.limits[:, 1], (40, robot.dof)).reshape(-1)
    for source, size in ((fk_source(robot, None), 16), (jacobian_source(robot, None), 6 * robot.dof)):
        renamed = single_assignment(source)
        assert renamed != source
        outs = []
        for text in (source, renamed):
            out = np.zeros(40 * size)
            attr = "fk" if size == 16 else "jac"
            with warnings.catch_warnings():  # the block's unused lanes hold whatever np.empty gave
                warnings.simplefilter("ignore", RuntimeWarning)
                _function(text, attr)(q, out, 0, 40)
            outs.append(out)
        assert np.array_equal(outs[0], outs[1]) and np.abs(outs[0]).max() > 0.1


def test_renamed_workspace_kernel_computes_what_the_generated_code_computes(monkeypatch) -> None:
    """The workspace kernel of a partial-turn shell (the angle-cut sweep cells), as plain Python on 700 samples of
    the uniform stream and then 700 refinement samples, capturing: grids, statistics, captures and cells equal."""
    robot = shell(PART)
    results = []
    for rename in (False, True):
        s = sampler_mod.Sampler(robot, None, 5, 0.05, threads=1)
        sp = s.sweep
        source = workspace_source(robot, None, kernel_methods("refine"), sp.joint, sp.mode, sp.ncut)
        fn = _function(single_assignment(source) if rename else source, "ws")
        monkeypatch.setattr(s, "_kernel", lambda *_, _fn=fn: _fn)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # numpy scalars wrap (the counters are mod 2^64)
            s.run(700, capture=True)
            s.run(700, "perturb", capture=True, seeds=s.sparse_seeds())
        caps = [x for c in s.captures for x in c]
        results.append([s.counts(), s.best_q, s.mn, s.mx, s.reach2, *caps, *(a for t in s.cells for a in t.values())])
    assert all(np.array_equal(a, b) for a, b in zip(*results, strict=True))
    assert results[0][0].sum() == 1400 and len(results[0][5]) > 0


def _machine_code(fn) -> list[str]:  # type: ignore[no-untyped-def]
    """The instructions of a kernel's one compiled signature, labels and symbols blanked."""
    asm = fn.inspect_asm(fn.signatures[0])
    lines = [line for line in asm.split("\n") if line.startswith("\t") and not line.strip().startswith(".")]
    return [re.sub(r"\.LBB\d+_\d+", "L", re.sub(r"_ZN\S+", "SYM", line)) for line in lines]


def test_compiled_kernels_give_the_same_bits_renamed_or_not(monkeypatch, tmp_path) -> None:
    """Compiled (in a new cache folder, so numba compiles here): the workspace kernel (uniform, then refinement,
    capturing) and the dexterity map kernel, from the generated source and from the renamed one (what mjws runs:
    its cache file holds the new names): the same machine code, instruction for instruction, and the same bits.
    (The UR5e's and the WAM's fk, Jacobian, workspace and dexterity kernels were compared the same way by hand.)"""
    monkeypatch.setenv("MJWS_CACHE_DIR", str(tmp_path))
    robot = shell(PART)  # small kernels, every part of them: a partial turn's sweep cells, three joints' Jacobian
    kernels: dict[bool, object] = {}

    def workspace(rename: bool) -> list[np.ndarray]:
        s = sampler_mod.Sampler(robot, None, 9, 0.04)
        sp = s.sweep
        source = workspace_source(robot, None, kernel_methods("refine"), sp.joint, sp.mode, sp.ncut)
        fn = runtime.kernel_module(source + f"# rename={rename}\n", rename=rename).ws
        kernels[rename] = fn
        monkeypatch.setattr(s, "_kernel", lambda *_: fn)
        s.run(1 << 15, capture=True)
        s.run(1 << 15, "perturb", capture=True, seeds=s.sparse_seeds())
        return [s.counts(), s.best_q, s.mn, s.mx, s.reach2, *(x for c in s.captures for x in c)]

    def dexterity(rename: bool) -> list[np.ndarray]:
        def kernel(robot: mjws.Robot, kind: str, frame: int | None, layout: str):  # type: ignore[no-untyped-def]
            source = dexterity_source(robot, frame, layout=layout) + f"# rename={rename}\n"
            kernels[rename] = runtime.kernel_module(source, rename=rename).dx
            return kernels[rename]

        monkeypatch.setattr(dexterity_sampling, "_kernel", kernel)
        m = dexterity_sampling.dexterity_map(robot, 1 << 16, seed=4)
        return [v for _, v in sorted(vars(m).items()) if isinstance(v, np.ndarray)]

    for run in (workspace, dexterity):
        raw, renamed = run(False), run(True)
        assert len(raw) == len(renamed) > 4
        assert all(np.array_equal(a, b, equal_nan=a.dtype.kind == "f") for a, b in zip(raw, renamed, strict=True))
        code = [_machine_code(kernels[rename]) for rename in (False, True)]
        assert len(code[0]) > 500 and code[0] == code[1]
    files = {r: Path(runtime.kernel_module(fk_source(robot, None) + f"# rename={r}\n", rename=r).__file__ or "")
             for r in (False, True)}  # fmt: skip
    assert "__0 = " in files[True].read_text() and "__0 = " not in files[False].read_text()


def test_the_workspace_kernels_written_out_extremes_are_numbas_min_and_max() -> None:
    """The lanes' extremes the kernel writes out (``_extreme_lines``) against numba's ``min()``/``max()`` of the same
    lanes, compiled side by side: NaN first, in the middle or absent, ties of -0.0 and 0.0 (the first kept), infinities.
    Compared bit for bit (a NaN equals a NaN)."""
    import numba

    from mjws.workspace.kernel import _extreme_lines

    n = 16
    rows = [(f"out[{r}]", r * n, op) for r, op in enumerate("<><>")]
    lines = _extreme_lines(rows, n)
    source = "def mine(sc, out):\n" + "\n".join("    " + line for line in lines) + "\n"
    source += "def numbas(sc, out):\n" + "".join(
        f"    out[{r}] = sc[{r * n}:{(r + 1) * n}].{'min' if op == '<' else 'max'}()\n" for r, op in enumerate("<><>")
    )
    mine, numbas = numba.njit(_function(source, "mine")), numba.njit(_function(source, "numbas"))
    rng = np.random.default_rng(2)
    cases = [rng.normal(size=4 * n) for _ in range(20)]
    for k, case in enumerate(cases):
        case[rng.integers(0, 4 * n, 3)] = [np.nan, 0.0, -0.0][k % 3] if k % 4 else np.inf
        if k % 5 == 0:
            case[: 4 * n : n] = -0.0 if k % 2 else np.nan  # the first lane of every row
    cases.append(np.tile(np.r_[-0.0, 0.0], 2 * n))
    cases.append(np.tile(np.r_[0.0, -0.0], 2 * n))
    for case in cases:
        a, b = np.zeros(4), np.zeros(4)
        mine(case, a)
        numbas(case, b)
        nan = np.isnan(a)
        assert np.array_equal(nan, np.isnan(b))
        assert np.array_equal(a[~nan], b[~nan]) and np.array_equal(np.signbit(a[~nan]), np.signbit(b[~nan]))
