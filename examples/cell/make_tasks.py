"""Writes ``tasks.csv`` for the example cell: 30 top-down picks over the fixture, 20 side insertions into the panel.

Run from the repository root: ``python examples/cell/make_tasks.py``. Quaternions in MuJoCo's order (w, x, y, z);
the tool's z axis is its approach direction.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

DOWN = (0.0, 1.0, 0.0, 0.0)  # tool z along -world z: a half turn about x
SIDE = (math.cos(math.pi / 4), 0.0, math.sin(math.pi / 4), 0.0)  # tool z along +world x: a quarter turn about y


def rows() -> list[list[object]]:
    out: list[list[object]] = []
    for i in range(5):  # picks: 5 × 6 over the fixture plate, 5 cm above its top (z = 0.8)
        for j in range(6):
            x, y = 0.58 + 0.06 * i, -0.25 + 0.1 * j
            out.append([f"pick {i + 1}.{j + 1}", round(x, 4), round(y, 4), 0.85, *DOWN, 1.0])
    for i in range(4):  # insertions: 4 × 5 into the panel's face at x = 0.96, approached along +x
        for j in range(5):
            y, z = -0.2 + 0.1 * j, 0.85 + 0.1 * i
            out.append([f"insert {i + 1}.{j + 1}", 0.9, round(y, 4), round(z, 4), *SIDE, 2.0])
    return out


def main() -> None:
    path = Path(__file__).with_name("tasks.csv")
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["name", "x", "y", "z", "qw", "qx", "qy", "qz", "weight"])
        w.writerows(rows())
    print(path)


if __name__ == "__main__":
    main()
