"""Whole-process time of the ``muexact`` command (issue 15: plan and certify <= 0.5 s, --help
< 0.3 s, median over the four problems and both planners, warm caches; issue 25: every command,
and the designed test's set-up, against another version of muexact in the same run).

Run: ``python benchmarks/bench_startup.py [--repeat 7] [--quick]``, or
``python benchmarks/bench_startup.py --against SRC [--repeat 5]`` to time every command of this
tree and of the muexact source tree ``SRC`` (a checkout of another commit: ``git archive main |
tar -x -C SRC``) interleaved, each as ``python -m muexact`` with its tree first on
``PYTHONPATH``, numba's JIT cache (``MUEXACT_AOT=0``) and a cache folder of its own
(``MUEXACT_CACHE_DIR``), warm (one untimed run first: the kernels compiled, the designed
test's design kept where the tree keeps one); plus the designed test's set-up alone (the
decision table of ``plan HG-HU --p-max 0.25 --test designed``, timed inside a process after
its imports). The command lines are in ``bench_commands_compare.py``. Runs ``muexact warmup`` first
(numba's cache and the ahead-of-time build), then times every command line with the kernels from
the ahead-of-time build (``aot``) and from numba's JIT cache (``jit``, ``MUEXACT_AOT=0``), the two
runs interleaved so both see the same load. Prints one median per command line and engine, and
the medians over the plan (and certify) lines. Every command runs once untimed first (caches and
Python's bytecode warm), as a user's second run would. Uses the ``muexact``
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

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))

#: the problems with the p_max of one cell of the issue's table each
PROBLEMS = {"MG-HU": "0.1", "MG-SU": "0.1", "HG-HU": "0.01", "BL": "0.25"}
PLANNERS = ("rrt", "hybrid-astar")
#: the fixed costs under every plan or certify: the interpreter, numpy, numba, one cached kernel
FLOORS = {
    "python -c pass": "pass",
    "python: import numpy": "import numpy",
    "python: import numba": "import numba",
    "python: one cached kernel": ("import numpy as np; from muexact.planning.native import "
                                  "kernels; "
                                  "kernels.convex_hit_pair(np.zeros((3, 2)), np.zeros((3, 2)))"),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=7, help="timed runs per command line (7)")
    ap.add_argument("--quick", action="store_true",
                    help="only --help, MG-SU with both planners and its certify")
    ap.add_argument("--against", metavar="SRC", default=None,
                    help="time every command of this tree and of the muexact tree SRC")
    args = ap.parse_args()
    if args.against:
        from bench_commands_compare import compare

        compare(Path(args.against).resolve(), ROOT, args.repeat)
        return
    exe = shutil.which("muexact", path=str(Path(sys.executable).parent)) or "muexact"
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONDONTWRITEBYTECODE", "MUEXACT_AOT")}
    warm = subprocess.run([exe, "warmup"], capture_output=True, text=True, env=env, check=False)
    print(warm.stdout.strip() or warm.stderr.strip(), flush=True)
    envs = {"aot": {**env, "MUEXACT_AOT": "1"}, "jit": {**env, "MUEXACT_AOT": "0"}}
    with tempfile.TemporaryDirectory(prefix="muexact-startup-") as folder:
        _run(exe, Path(folder), args.repeat, args.quick, envs)


def _time(cmd: list[str], repeat: int, envs: dict[str, dict[str, str]],
          name: str) -> dict[str, float]:
    """Median wall seconds of ``cmd`` per environment, ``repeat`` runs each, interleaved."""
    times: dict[str, list[float]] = {engine: [] for engine in envs}
    for env in envs.values():
        subprocess.run(cmd, capture_output=True, check=False, env=env)
    for _ in tqdm(range(repeat), desc=name, leave=False):
        for engine, env in envs.items():
            t0 = time.perf_counter()
            subprocess.run(cmd, capture_output=True, check=False, env=env)
            times[engine].append(time.perf_counter() - t0)
    medians = {engine: statistics.median(ts) for engine, ts in times.items()}
    shown = ", ".join(f"{engine} median {med * 1000:.0f} ms (min {min(times[engine]) * 1000:.0f})"
                      for engine, med in medians.items())
    print(f"{name}: {shown} over {repeat} runs", flush=True)
    return medians


def _run(exe: str, tmp: Path, repeat: int, quick: bool, envs: dict[str, dict[str, str]]) -> None:
    """Time the commands, writing inputs (the demo grid, planned paths) into ``tmp``."""
    from muexact.exact.examples import demo_grid, demo_path
    from muexact.exact.gridio import dump_grid

    inst, sol = tmp / "inst.json", tmp / "sol.json"
    dump_grid(demo_grid(), inst)
    sol.write_text(json.dumps({"status": "feasible", "path": [list(a) for a in demo_path()]}))
    env = envs["jit"]
    _time([exe, "--help"], repeat, {"-": env}, "muexact --help")
    py = sys.executable
    for name, code in FLOORS.items():  # what any process that loads a kernel pays
        _time([py, "-c", code], repeat, envs if "kernel" in name else {"-": env}, name)
    if not quick:
        _time([exe, "check", str(inst), str(sol)], repeat, {"-": env}, "muexact check (7x5 demo)")
        _time([exe, "warmup"], repeat, envs, "muexact warmup (warm)")
    problems = {"MG-SU": PROBLEMS["MG-SU"]} if quick else PROBLEMS
    plans: list[dict[str, float]] = []
    certs: list[dict[str, float]] = []
    for problem, p_max in problems.items():
        for planner in PLANNERS:
            cmd = [exe, "plan", problem, "--planner", planner, "--p-max", p_max]
            plans.append(_time(cmd, repeat, envs, " ".join(["muexact", *cmd[1:]])))
        for planner in PLANNERS:  # certify the first planner's solved path
            poses = tmp / f"{problem}-{planner}.json"
            subprocess.run([exe, "plan", problem, "--planner", planner, "--p-max", p_max,
                            "-o", str(poses)], capture_output=True, check=False, env=env)
            if not (poses.exists() and json.loads(poses.read_text()).get("solved")):
                continue
            cmd = [exe, "certify", problem, str(poses)]
            if subprocess.run(cmd, capture_output=True, check=False, env=env).returncode == 0:
                certs.append(_time(cmd, repeat, envs,
                                   f"muexact certify {problem} (its {planner} path)"))
                break
    for what, rows in (("plan", plans), ("certify", certs)):
        if rows:
            shown = ", ".join(f"{engine} {statistics.median(r[engine] for r in rows):.3f} s"
                              for engine in envs)
            print(f"{what}: median over {len(rows)} command lines: {shown}")


if __name__ == "__main__":
    main()
