"""Whole-process start-up of the ``muexact`` command (issue: --help < 0.3 s, check < 0.5 s).

Run: ``python benchmarks/bench_startup.py [--repeat 21]``. Prints medians (warm caches: one
untimed run first). Uses the ``muexact`` executable next to the running Python.
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tqdm import tqdm


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=21)
    args = ap.parse_args()
    exe = shutil.which("muexact", path=str(Path(sys.executable).parent)) or "muexact"

    with tempfile.TemporaryDirectory(prefix="muexact-startup-") as folder:
        _run(exe, Path(folder), args.repeat)


def _run(exe: str, tmp: Path, repeat: int) -> None:
    """Time the commands on the demo instance written into ``tmp``."""
    from muexact.exact.examples import demo_grid, demo_path
    from muexact.exact.gridio import dump_grid

    inst, sol = tmp / "inst.json", tmp / "sol.json"
    dump_grid(demo_grid(), inst)
    sol.write_text(json.dumps({"status": "feasible", "path": [list(a) for a in demo_path()]}))
    cases = {"muexact --help": [exe, "--help"],
             "muexact check (7x5 demo)": [exe, "check", str(inst), str(sol)]}
    for name, cmd in cases.items():
        subprocess.run(cmd, capture_output=True, check=False)  # warm the caches
        times = []
        for _ in tqdm(range(repeat), desc=name, leave=False):
            t0 = time.perf_counter()
            subprocess.run(cmd, capture_output=True, check=False)
            times.append(time.perf_counter() - t0)
        print(f"{name}: median {statistics.median(times) * 1000:.0f} ms, "
              f"min {min(times) * 1000:.0f} ms, max {max(times) * 1000:.0f} ms "
              f"over {repeat} runs")


if __name__ == "__main__":
    main()
