"""The examples run and do what they say."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))

from reach_targets import reach_targets


@pytest.mark.parametrize("name", ["ur5e", "wam7"])
def test_differential_ik_reaches_its_targets(name: str) -> None:
    errors = reach_targets(name, targets=3, seconds=3.0)
    # 1 mm: what the servos leave after settling (gravity compensated), far below the 0.1-1 m moves.
    assert max(errors) < 1e-3, errors
