"""``mjws compare``: several arms side by side (:func:`mjws.comparison.runner.compare`), printed as a table."""

from __future__ import annotations

import argparse
import sys

from mjws.core.io import check_input_file, json_text
from mjws.errors import ArgumentError

__all__ = ["cmd_compare"]


def cmd_compare(args: argparse.Namespace) -> int:
    from mjws.comparison.runner import check_outputs, compare  # matplotlib only for the commands that draw
    from mjws.comparison.table import table_rows

    if args.scene is not None and args.tasks is None:
        raise ArgumentError("--scene is the cell of --tasks: give the task poses too")
    for path in (args.tasks, args.scene):
        if path is not None:
            check_input_file(path)
    check_outputs(args.out, args.robots, tasks=args.tasks is not None)  # before any work
    result = compare(args.robots, samples=args.samples, dexterity_samples=args.dexterity_samples, seed=args.seed,
                     voxel=args.voxel, tasks=args.tasks, scene=args.scene, z=args.z, out_dir=args.out,
                     align=args.align, cache=not args.no_cache)  # fmt: skip
    data = result.to_json()
    if args.json:
        print(json_text(data))
        return 0
    rows = table_rows(data)
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for r in rows:
        print("  ".join(cell.ljust(w) for cell, w in zip(r, widths, strict=True)).rstrip())
    print(f"wrote {len(result.files)} files into {args.out}: compare.md, compare.json, the pictures", file=sys.stderr)
    return 0
