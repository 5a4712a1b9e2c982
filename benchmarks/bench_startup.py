"""Whole-process time of the ``muexact`` command (issue 15: plan and certify <= 0.5 s, --help
< 0.3 s, median over the four problems and both planners, warm numba cache).

Run: ``python benchmarks/bench_startup.py [--repeat 7] [--quick]``. Prints one median per command
line and the median over the plan (and certify) lines. Every command runs once untimed first
(numba's cache and Python's bytecode warm), as a user's second run would. Uses the ``muexact``
executable next to the running Python, with ``PYTHONDONTWRITEBYTECODE`` removed from the
environment (an installed package has its ``.pyc`` files; a process that may not write them
compiles every module from source on every start).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tqdm import tqdm

#: the problems with the p_max of one cell of the issue's table each
PROBLEMS = {"MG-HU": "0.1", "MG-SU": "0.1", "HG-HU": "0.01", "BL": "0.25"}
PLANNERS = ("rrt", "hybrid-astar")
#: the fixed costs under every plan or certify: the interpreter, numpy, numba, one cached kernel
FLOORS = {
    "python -c pass": "pass",
    "python: import numpy": "import numpy",
    "python: import numba": "import numba",
    "python: one cached kernel": ("import numpy as np; from muexact.planning import kernels; "
                                  "kernels.union_box(np.zeros((1, 1, 4)))"),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=7, help="timed runs per command line (7)")
    ap.add_argument("--quick", action="store_true",
                    help="only --help, MG-SU with both planners and its certify")
    args = ap.parse_args()
    exe = shutil.which("muexact", path=str(Path(sys.executable).parent)) or "muexact"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    with tempfile.TemporaryDirectory(prefix="muexact-startup-") as folder:
        _run(exe, Path(folder), args.repeat, args.quick, env)


def _time(cmd: list[str], repeat: int, env: dict[str, str], name: str) -> float:
    """Median wall seconds of ``cmd`` over ``repeat`` runs after one untimed run."""
    subprocess.run(cmd, capture_output=True, check=False, env=env)
    times = []
    for _ in tqdm(range(repeat), desc=name, leave=False):
        t0 = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=False, env=env)
        times.append(time.perf_counter() - t0)
    med = statistics.median(times)
    print(f"{name}: median {med * 1000:.0f} ms, min {min(times) * 1000:.0f} ms, "
          f"max {max(times) * 1000:.0f} ms over {repeat} runs", flush=True)
    return med


def _run(exe: str, tmp: Path, repeat: int, quick: bool, env: dict[str, str]) -> None:
    """Time the commands, writing inputs (the demo grid, planned paths) into ``tmp``."""
    from muexact.exact.examples import demo_grid, demo_path
    from muexact.exact.gridio import dump_grid

    inst, sol = tmp / "inst.json", tmp / "sol.json"
    dump_grid(demo_grid(), inst)
    sol.write_text(json.dumps({"status": "feasible", "path": [list(a) for a in demo_path()]}))
    _time([exe, "--help"], repeat, env, "muexact --help")
    py = sys.executable
    for name, code in FLOORS.items():  # what any process that loads a kernel pays
        _time([py, "-c", code], repeat, env, name)
    if not quick:
        _time([exe, "check", str(inst), str(sol)], repeat, env, "muexact check (7x5 demo)")
        _time([exe, "warmup"], repeat, env, "muexact warmup (warm)")
    problems = {"MG-SU": PROBLEMS["MG-SU"]} if quick else PROBLEMS
    plans, certs = [], []
    for problem, p_max in problems.items():
        for planner in PLANNERS:
            cmd = [exe, "plan", problem, "--planner", planner, "--p-max", p_max]
            plans.append(_time(cmd, repeat, env, " ".join(["muexact", *cmd[1:]])))
        for planner in PLANNERS:  # certify the first planner's solved path
            poses = tmp / f"{problem}-{planner}.json"
            subprocess.run([exe, "plan", problem, "--planner", planner, "--p-max", p_max,
                            "-o", str(poses)], capture_output=True, check=False, env=env)
            if not (poses.exists() and json.loads(poses.read_text()).get("solved")):
                continue
            cmd = [exe, "certify", problem, str(poses)]
            if subprocess.run(cmd, capture_output=True, check=False, env=env).returncode == 0:
                certs.append(_time(cmd, repeat, env,
                                   f"muexact certify {problem} (its {planner} path)"))
                break
    print(f"plan: median over {len(plans)} command lines {statistics.median(plans):.3f} s")
    if certs:
        print(f"certify: median over {len(certs)} command lines "
              f"{statistics.median(certs):.3f} s")


if __name__ == "__main__":
    main()
