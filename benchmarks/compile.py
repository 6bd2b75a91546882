"""A new arm's first run: compile seconds per kernel, and `mjws workspace` cold (empty kernel cache) vs warm.

    python benchmarks/compile.py [ROBOT_OR_SPEC ...]

Default: ``ur5e`` and ``ur5e-edit``, a copy of ur5e's spec with one link 1 mm longer (every kernel new, the
same size). Per robot, each in fresh processes on a fresh, empty ``MJWS_CACHE_DIR``:

* the kernels one ``mjws workspace`` run at the defaults compiles, each compiled alone in this process
  (seconds, source lines, and numba's split: type inference / lowering, LLVM included);
* ``mjws workspace ROBOT`` with the cache empty (cold), with ``MJWS_COMPILE_AHEAD=0`` too (every kernel
  compiled in the one process, as before issue 24), then with the cache warm; wall seconds and cold/warm.

The machine is shared in development: the load average is printed with every timing.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import cpu_model, machine

os.environ.setdefault("MUJOCO_GL", "egl")


def load() -> str:
    return "load average " + " ".join(f"{v:.2f}" for v in os.getloadavg())


def edited_spec(folder: Path) -> Path:
    """ur5e's spec with the upper arm (joint 2's ``a``) 1 mm longer."""
    from mjws.spec.catalog import bundled_spec

    spec = bundled_spec("ur5e")
    text = spec.read_text() if spec is not None else ""
    if "a = -0.425" not in text:
        raise SystemExit("ur5e.toml changed: update benchmarks/compile.py")
    path = folder / "ur5e-edit.toml"
    path.write_text(text.replace('name = "ur5e"', 'name = "ur5e_edit"').replace("a = -0.425", "a = -0.426", 1))
    return path


def per_kernel(robot_arg: str) -> list[tuple[str, int, float, float, float, float]]:
    """(kernel, source lines, seconds, SSA s, type inference s, lowering s) of each kernel a default run compiles,
    and of the dexterity map's and the cross-check's (a study's: the DH frames' ``fk``; 0.3.8 and before its
    own ``cc`` kernel)."""
    from mjws.dexterity.sampling import dexterity_map
    from mjws.formats.crosscheck import crosscheck
    from mjws.formats.load import as_robot
    from mjws.jit import runtime
    from mjws.workspace.sampler import Sampler

    robot = as_robot(Path(robot_arg) if robot_arg.endswith(".toml") else robot_arg)
    s = Sampler(robot, None, 0, 0.02, capture=True)
    rows = []
    # A default run's kernels; a study compiles the dexterity map's and the DH frames' fk (the cross-check's) too.
    kernels = (("ws (the uniform and refinement draws)", "ws", lambda: s.draw(1 << 12, "uniform", capture=True)),
               ("fk", "fk", lambda: robot.fk(np.zeros((4, robot.dof)))),
               ("dx (dexterity map)", "dx", lambda: dexterity_map(robot, 1 << 12)),
               ("fk_frames (every DH frame: the cross-check's)", "fk_frames",
                lambda: crosscheck(robot, samples=64, stepped_targets=0)))  # fmt: skip
    for name, kind, run in kernels:
        t0 = time.perf_counter()
        run()  # compiles on the first call
        sec = time.perf_counter() - t0
        fn = runtime._by_robot[robot][next(k for k in runtime._by_robot[robot] if k[0].startswith(kind))].fn
        lines = Path(sys.modules[fn.py_func.__module__].__file__ or "").read_text().count("\n")
        rows.append((name, lines, sec, *_split(fn)))
    return rows


def _split(fn) -> tuple[float, float, float]:
    """numba's seconds in SSA reconstruction, type inference and lowering (LLVM included) of a kernel's compile."""
    times = next(iter(fn.get_metadata().values()))["pipeline_times"]["nopython"]
    pick = {k.split("_", 1)[1]: v.run for k, v in times.items()}
    return (pick.get("reconstruct_ssa", 0.0), pick.get("nopython_type_inference", 0.0),
            pick.get("native_lowering", 0.0))  # fmt: skip


def cli(robot_arg: str, cache: Path, **env: str) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "mjws.cli", "workspace", robot_arg], check=True, stdout=subprocess.DEVNULL,
                   env={**os.environ, "MJWS_CACHE_DIR": str(cache), **env})  # fmt: skip
    return time.perf_counter() - t0


def main() -> None:
    if len(sys.argv) > 2 and sys.argv[1] == "--per-kernel":  # the child that compiles each kernel alone
        for name, lines, sec, ssa, typing, lowering in per_kernel(sys.argv[2]):
            print(f"| {name} | {lines} | {sec:.2f} | {ssa:.2f} | {typing:.2f} | {lowering:.2f} |")
        return
    print(machine())
    print(f"CPU: {cpu_model()}")
    with tempfile.TemporaryDirectory(prefix="mjws-compile-bench-") as tmp:
        robots = sys.argv[1:] or ["ur5e", str(edited_spec(Path(tmp)))]
        for k, robot in enumerate(robots):
            label = Path(robot).stem if robot.endswith(".toml") else robot
            print(f"\n## {label}\n\n{load()}\n\n| kernel | lines | compile s | SSA s | type inference s | lowering s |")
            print("|---|---:|---:|---:|---:|---:|", flush=True)
            fresh = Path(tmp) / f"per-kernel-{k}"
            subprocess.run([sys.executable, __file__, "--per-kernel", robot], check=True,
                           env={**os.environ, "MJWS_CACHE_DIR": str(fresh), "MJWS_COMPILE_AHEAD": "0"})  # fmt: skip
            print(f"\n{load()}")
            alone = cli(robot, Path(tmp) / f"alone-{k}", MJWS_COMPILE_AHEAD="0")
            cache = Path(tmp) / f"cli-{k}"
            cold = cli(robot, cache)
            warm = min(cli(robot, cache) for _ in range(2))
            print(
                f"`mjws workspace {label}`: cold {cold:.1f} s (compiling in one process: {alone:.1f} s), warm "
                f"{warm:.1f} s: cold/warm {cold / warm:.2f} ({alone / warm:.2f} in one process); {load()}"
            )


if __name__ == "__main__":
    main()
