"""SHA-256 of every generated kernel source, for every bundled robot and every variant the samplers build.

A refactor that must leave the kernels alone (no cache entry or number moves) compares this script's output
before and after: ``python benchmarks/kernel_hashes.py > before.txt`` ... ``diff before.txt after.txt``.
Nothing is compiled; the generators are called directly, so it runs in seconds.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib


def _find(*names: str):  # the generators' homes before and after the package split
    for name in names:
        module, _, attr = name.rpartition(".")
        try:
            return getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError):
            continue
    raise ImportError(names)


def main() -> None:
    list_robots = _find("mjws.list_robots")
    load_robot = _find("mjws.load_robot")
    fk_source = _find("mjws.jit.runtime.kernels.fk_source", "mjws.jit.kernels.fk_source")
    jacobian_source = _find("mjws.jit.runtime.kernels.jacobian_source", "mjws.jit.kernels.jacobian_source")
    workspace_source = _find("mjws.workspace.result.kernel.workspace_source", "mjws.workspace.kernel.workspace_source")
    dexterity_source = _find("mjws.dexterity.map.kernel.dexterity_source", "mjws.dexterity.kernel.dexterity_source")
    total = hashlib.sha256()
    for name in list_robots():
        robot = load_robot(name)
        sources: dict[str, str] = {}
        for frame in [None, *range(robot.dof + 1)]:
            sources[f"fk/{frame}"] = fk_source(robot, frame)
            sources[f"jac/{frame}"] = jacobian_source(robot, frame)
        for kind in ("fk_frames_source", "jacobian_frames_source"):  # 0.3.1 on: one kernel for every frame
            with contextlib.suppress(ImportError):
                sources[kind] = _find(f"mjws.jit.kernels.{kind}")(robot)
        with contextlib.suppress(ImportError):  # before 0.3.9: the cross-check's own kernel
            sources["cc"] = _find("mjws.jit.runtime.kernels.crosscheck_source", "mjws.jit.kernels.crosscheck_source")(
                robot
            )
        sweep = robot.free[0]
        for frame in (None, robot.dof):
            draws = ("uniform", "kronecker", "perturb", ("uniform", "perturb"), ("uniform", "perturb", "kronecker"))
            for method in draws:
                for mode, ncut in ((0, 1), (1, 1), (2, 1), (2, 3), (3, 1)):
                    tag = method if isinstance(method, str) else "+".join(m[0] for m in method)
                    sources[f"ws/{frame}/{tag}/{mode}/{ncut}"] = workspace_source(
                        robot, frame, method, sweep, mode, ncut
                    )
            for layout in ("voxels", "rings", "sectors"):
                sources[f"dx/{frame}/{layout}"] = dexterity_source(robot, frame, layout=layout)
        for key, text in sources.items():
            digest = hashlib.sha256(text.encode()).hexdigest()
            total.update(digest.encode())
            print(f"{name:8s} {key:28s} {digest[:16]}")
    print(f"all {total.hexdigest()}")


if __name__ == "__main__":
    main()
