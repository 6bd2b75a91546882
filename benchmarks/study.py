"""Wall time of `mjws study smokie wam6 --samples 20000`, first run (empty kernel cache) and second run.

    .venv/bin/python benchmarks/study.py

Runs the CLI in subprocesses with a fresh MJWS_CACHE_DIR, so the first run compiles every
kernel it needs, as on a new machine; the second finds them cached.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, MJWS_CACHE_DIR=str(Path(tmp) / "cache"))
        times = []
        for run in ("first (cold kernel cache)", "second (warm)"):
            out = Path(tmp) / f"out{len(times)}"
            t0 = time.perf_counter()
            cmd = [
                sys.executable,
                "-m",
                "mjws.cli.app",
                "study",
                "smokie",
                "wam6",
                "--samples",
                "20000",
                "--out",
                str(out),
            ]
            subprocess.run(cmd, env=env, check=True, capture_output=True)
            times.append((run, time.perf_counter() - t0))
            pngs = sorted(p.name for p in (out / "wam6").glob("*.png"))
            assert len(pngs) >= 9, pngs
    print("# mjws study smokie wam6 --samples 20000 (every image, report, checks)\n")
    print("| run | wall seconds | budget |")
    print("|---|---:|---:|")
    for run, seconds in times:
        print(f"| {run} | {seconds:.1f} | 60 |")


if __name__ == "__main__":
    main()
