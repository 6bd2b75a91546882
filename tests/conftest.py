"""Test configuration: headless rendering, shared helpers."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("MPLBACKEND", "Agg")

from pathlib import Path

import numpy as np
import pytest

import mjws


def random_q(robot: mjws.Robot, n: int, seed: int) -> np.ndarray:
    """``(n, dof)`` configurations uniform in the limits."""
    rng = np.random.default_rng(seed)
    lo, hi = robot.limits.T
    return lo + (hi - lo) * rng.random((n, robot.dof))


@pytest.fixture
def write_spec(tmp_path: Path):
    """Writes TOML text to a file and returns its path."""

    def _write(text: str, name: str = "robot.toml") -> Path:
        path = tmp_path / name
        path.write_text(text)
        return path

    return _write


def random_robot(
    seed: int, *, n: int | None = None, convention: str | None = None, prismatic: bool = True
) -> mjws.Robot:
    """A random but valid robot: arbitrary twists, offsets, base and tool, some prismatic and locked joints."""
    from mjws.transforms import xyz_rpy_to_transform

    rng = np.random.default_rng(seed)
    n = n or int(rng.integers(2, 8))
    joints = []
    for _ in range(n):
        kind = "prismatic" if prismatic and rng.random() < 0.3 else "revolute"
        lo = float(rng.uniform(-3.0, 0.0)) if kind == "revolute" else float(rng.uniform(-0.2, 0.0))
        hi = float(rng.uniform(0.1, 3.0)) if kind == "revolute" else float(rng.uniform(0.05, 0.4))
        joints.append(
            mjws.Joint(
                type=kind,
                a=float(rng.uniform(-0.5, 0.5)),
                alpha=float(rng.uniform(-np.pi, np.pi)),
                d=float(rng.uniform(-0.3, 0.3)) if kind == "revolute" else 0.0,
                theta=float(rng.uniform(-np.pi, np.pi)) if kind == "prismatic" else 0.0,
                offset=float(rng.uniform(-1, 1)) * (1.0 if kind == "revolute" else 0.1),
                limits=(lo, hi),
                home=0.0 if lo <= 0.0 <= hi else lo,
            )
        )
    locked = {int(i): joints[int(i)].home for i in rng.choice(n, size=int(rng.integers(0, n)), replace=False)}
    return mjws.Robot(
        name=f"random{seed}",
        convention=convention or ("standard" if rng.random() < 0.5 else "modified"),  # type: ignore[arg-type]
        joints=tuple(joints),
        base=xyz_rpy_to_transform(rng.uniform(-0.3, 0.3, 3), rng.uniform(-np.pi, np.pi, 3)),
        tool=xyz_rpy_to_transform(rng.uniform(-0.1, 0.1, 3), rng.uniform(-np.pi, np.pi, 3)),
        locked=locked,
    )
