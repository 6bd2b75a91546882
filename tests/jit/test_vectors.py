"""The kernels' vector width (:mod:`mjws.jit.vectors`): 512 bits by default where the CPU has AVX-512, whichever
of mjws's modules imports numba first; ``MJWS_VECTOR_BITS=256`` keeps numba's default. Each case runs in a fresh
interpreter (numba reads its CPU features once, at its import), with the host's CPU features replaced by a
stand-in with or without AVX-512, so every case runs on every CPU. That the two widths give the same bits is
``tests/workspace/test_workspace.py::test_same_numbers_with_512_bit_vectors``."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

# A stand-in for llvmlite's host features (a dict with ``flatten()``), installed before anything imports numba;
# then the module named in argv[2] is imported first, as a user's program would, and numba's setting printed.
_RUN = """
import json, sys, warnings
import llvmlite.binding as llvm

class Features(dict):
    def flatten(self):
        return ",".join(("+" if v else "-") + k for k, v in sorted(self.items()))

avx512 = sys.argv[1] == "avx512"
llvm.get_host_cpu_features = lambda: Features(avx2=True, fma=True, avx512f=avx512)
if sys.argv[3] == "numba-first":
    import numba
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    __import__(sys.argv[2])
    import mjws.jit.runtime as runtime
    runtime.configure_vectors()  # as the first kernel's load does
from numba.core import config
print(json.dumps([config.CPU_FEATURES, [str(w.message) for w in caught]]))
"""


def _run(cpu: str, module: str, bits: str | None = None, order: str = "mjws-first") -> tuple[str | None, list[str]]:
    env = {k: v for k, v in os.environ.items() if k not in ("MJWS_VECTOR_BITS", "NUMBA_CPU_FEATURES")}
    if bits is not None:
        env["MJWS_VECTOR_BITS"] = bits
    proc = subprocess.run([sys.executable, "-c", _RUN, cpu, module, order], capture_output=True, text=True,
                          env=env, check=True)  # fmt: skip
    features, warned = json.loads(proc.stdout)
    return features, warned


@pytest.mark.parametrize("module", ["mjws.jit.runtime", "mjws.workspace.arm", "mjws.study.runner", "mjws.cli.app"])
def test_512_bits_by_default_on_avx512_whichever_module_comes_first(module: str) -> None:
    """Before 0.3.3 ``mjws.workspace.arm`` (and through it the study and the CLI) imported numba before the
    width was applied, and ``MJWS_VECTOR_BITS=512`` had no effect there: now each of them gets it."""
    features, warned = _run("avx512", module)
    assert features is not None and features.endswith(",-prefer-256-bit") and "+avx512f" in features
    assert warned == []
    features, warned = _run("avx512", module, "512")
    assert features is not None and features.endswith(",-prefer-256-bit")
    assert warned == []


def test_256_bits_asked_for_or_no_avx512() -> None:
    assert _run("avx512", "mjws.workspace.arm", "256") == (None, [])
    assert _run("avx2", "mjws.workspace.arm") == (None, [])  # numba's default: nothing to change, nothing said
    features, warned = _run("avx2", "mjws.workspace.arm", "512")
    assert features is None and warned == ["MJWS_VECTOR_BITS=512 has no effect: this CPU has no AVX-512"]


def test_numba_imported_first_keeps_numbas_default() -> None:
    """The user's program imported numba before mjws: its features are fixed; the default says nothing, an
    explicit 512 says it had no effect."""
    assert _run("avx512", "mjws.workspace.arm", order="numba-first") == (None, [])
    features, warned = _run("avx512", "mjws.workspace.arm", "512", order="numba-first")
    assert features is None
    assert warned == ["MJWS_VECTOR_BITS=512 has no effect: numba was imported before mjws compiled its first kernel"]


def test_a_bad_width_is_refused_when_the_first_kernel_loads() -> None:
    """Importing a module that imports numba does not raise (a CLI command reports it in one line instead)."""
    env = dict(os.environ, MJWS_VECTOR_BITS="1024")
    code = "import mjws.workspace.arm, mjws.jit.runtime as r\ntry:\n    r.configure_vectors()\nexcept Exception as e:\n"
    code += "    print(e)\n"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert proc.stdout.strip() == "MJWS_VECTOR_BITS must be 256 or 512, got '1024'"
    cli = subprocess.run([sys.executable, "-m", "mjws.cli", "workspace", "smokie", "--samples", "1000"],
                         capture_output=True, text=True, env=env)  # fmt: skip
    assert cli.returncode == 2
    assert cli.stderr.strip().splitlines() == ["mjws: error: MJWS_VECTOR_BITS must be 256 or 512, got '1024'"]
