"""Every command's whole-process time, and the designed test's set-up, in two muexact trees
(issue 25, items 1-3), interleaved so both see the same load; the command lines of
:data:`COMMANDS` on small inputs written once into a temporary folder.

Run through ``python benchmarks/bench_startup.py --against SRC [--repeat 5]`` (this file's
:func:`compare`), or ``python benchmarks/bench_commands_compare.py SRC [--repeat 5]``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tqdm import tqdm

#: a satisfiable 3-SAT formula with 4 variables (its reduction: a small grid)
CNF = "p cnf 4 5\n1 2 -3 0\n-1 3 4 0\n2 -4 1 0\n-2 -3 -4 0\n3 4 1 0\n"

#: name -> arguments after ``muexact`` ({t}: the folder of inputs)
COMMANDS = {
    "--help": ["--help"],
    "check (7x5 demo grid)": ["check", "{t}/inst.json", "{t}/sol.json"],
    "solve (7x5 demo grid)": ["solve", "{t}/inst.json"],
    "reduce (4 variables)": ["reduce", "{t}/f.cnf", "-o", "{t}/red.json"],
    "decode (its solution)": ["decode", "{t}/red0.json", "{t}/redsol.json"],
    "witness (its model)": ["witness", "{t}/red0.json", "{t}/model.txt", "-o", "{t}/wit.json"],
    "render (7x5 demo grid, svg)": ["render", "{t}/inst.json", "-o", "{t}/g.svg"],
    "oc --test sprt": ["oc", "--test", "sprt", "--p-max", "0.1", "--true-p", "0.05"],
    "oc --test designed": ["oc", "--test", "designed", "--p-max", "0.1", "--true-p", "0.05"],
    "plan MG-SU rrt 0.1 (sprt)": ["plan", "MG-SU", "--planner", "rrt", "--p-max", "0.1"],
    "plan HG-HU rrt 0.25 --test sprt": ["plan", "HG-HU", "--planner", "rrt", "--p-max", "0.25",
                                        "--test", "sprt"],
    "plan HG-HU rrt 0.25 --test designed": ["plan", "HG-HU", "--planner", "rrt", "--p-max",
                                            "0.25", "--test", "designed"],
    "certify MG-SU (its rrt path)": ["certify", "MG-SU", "{t}/poses.json"],
    "suite --count 3": ["suite", "--out", "{t}/suite", "--count", "3", "--force"],
    "oracle exact_planner --generate 50 --runs 4": [
        "oracle", "--planner", "muexact.oracle.examples:exact_planner", "--generate", "50",
        "--runs", "4"],
    "warmup --jit-only (warm)": ["warmup", "--jit-only", "--quiet"],
}

#: the designed test's set-up as ``muexact plan HG-HU --p-max 0.25 --test designed`` builds it
#: (pool of 1000 worlds), timed after the imports; prints milliseconds
SETUP = """
import time
from fractions import Fraction
from muexact.sequential import decision_table
t0 = time.perf_counter()
decision_table("designed", Fraction(1, 4), pool=1000)
print((time.perf_counter() - t0) * 1000)
"""


#: every process runs in the inputs' folder: ``python -m`` puts the working directory first on
#: ``sys.path``, before ``PYTHONPATH``, so a run from a source tree would import that tree
CWD: dict[str, str] = {}


def _env(tree: Path, cache: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONDONTWRITEBYTECODE", "MUEXACT_DESIGN_CACHE")}
    env.update({"PYTHONPATH": str(tree), "MUEXACT_AOT": "0", "MUEXACT_CACHE_DIR": str(cache)})
    return env


def _inputs(tmp: Path, env: dict[str, str]) -> None:
    """The input files, written with this tree's command line."""
    from muexact.exact.examples import demo_grid, demo_path
    from muexact.exact.gridio import dump_grid

    dump_grid(demo_grid(), tmp / "inst.json")
    (tmp / "sol.json").write_text(json.dumps({"status": "feasible",
                                              "path": [list(a) for a in demo_path()]}))
    (tmp / "f.cnf").write_text(CNF)
    run = [sys.executable, "-m", "muexact"]
    subprocess.run([*run, "reduce", str(tmp / "f.cnf"), "-o", str(tmp / "red0.json")],
                   check=True, capture_output=True, env=env, cwd=CWD["dir"])
    subprocess.run([*run, "solve", str(tmp / "red0.json"), "-o", str(tmp / "redsol.json")],
                   check=True, capture_output=True, env=env, cwd=CWD["dir"])
    model = subprocess.run([*run, "decode", str(tmp / "red0.json"), str(tmp / "redsol.json")],
                           capture_output=True, text=True, env=env,
                           cwd=CWD["dir"]).stdout
    (tmp / "model.txt").write_text(model)
    subprocess.run([*run, "plan", "MG-SU", "--planner", "rrt", "--p-max", "0.1", "-o",
                    str(tmp / "poses.json")], check=True, capture_output=True, env=env,
                   cwd=CWD["dir"])


def compare(other: Path, ours: Path, repeat: int) -> None:
    """Print, per command line, the median wall time of both trees and their ratio."""
    with tempfile.TemporaryDirectory(prefix="muexact-compare-") as folder:
        tmp = Path(folder)
        CWD["dir"] = folder
        sides = {other.name: _env(other, tmp / "cache-other"),
                 f"{ours.name} (this)": _env(ours, tmp / "cache-this")}
        _inputs(tmp, sides[f"{ours.name} (this)"])
        print(f"python {sys.version.split()[0]}; load average {os.getloadavg()[0]:.1f} at the "
              f"start; medians of {repeat} runs of the whole process: wall seconds, and CPU "
              "seconds (user + system, children included; less sensitive to a loaded "
              "machine)", flush=True)
        names = list(sides)
        for name, words in COMMANDS.items():
            cmd = [sys.executable, "-m", "muexact", *(w.format(t=tmp) for w in words)]
            times, cpu = _interleaved(cmd, sides, repeat, name)
            a, b = (statistics.median(times[n]) for n in names)
            ca, cb = (statistics.median(cpu[n]) for n in names)
            print(f"{name}: wall {names[0]} {a:.3f} s, {names[1]} {b:.3f} s ({a / b:.1f}x); "
                  f"CPU {ca:.3f} s, {cb:.3f} s ({ca / cb:.1f}x)", flush=True)
        setup = {n: [] for n in names}
        for env in sides.values():  # untimed: a first use of the parameters
            subprocess.run([sys.executable, "-c", SETUP], capture_output=True, env=env,
                           cwd=CWD["dir"])
        for _ in tqdm(range(repeat), desc="designed set-up", leave=False):
            for n, env in sides.items():
                out = subprocess.run([sys.executable, "-c", SETUP], capture_output=True,
                                     text=True, env=env, check=True,
                                     cwd=CWD["dir"])
                setup[n].append(float(out.stdout.strip().splitlines()[-1]))
        a, b = (statistics.median(setup[n]) for n in names)
        print(f"designed test's set-up (HG-HU 0.25, pool 1000, after the imports): "
              f"{names[0]} {a:.1f} ms, {names[1]} {b:.1f} ms ({a / b:.0f}x); load average "
              f"{os.getloadavg()[0]:.1f} at the end", flush=True)


def _interleaved(cmd: list[str], sides: dict[str, dict[str, str]], repeat: int,
                 name: str) -> tuple[dict[str, list[float]], dict[str, list[float]]]:
    """Wall seconds and CPU seconds (user + system, of the process and its children) per side."""
    times: dict[str, list[float]] = {n: [] for n in sides}
    cpu: dict[str, list[float]] = {n: [] for n in sides}
    for n, env in sides.items():  # warm: kernels compiled, bytecode written, designs kept
        done = subprocess.run(cmd, capture_output=True, text=True, env=env,
                           cwd=CWD["dir"])
        if done.returncode not in (0, 1):
            print(f"  note: {name} exits {done.returncode} on {n}: "
                  f"{done.stderr.strip().splitlines()[-1:]}", flush=True)
    for _ in tqdm(range(repeat), desc=name, leave=False):
        for n, env in sides.items():
            r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            subprocess.run(cmd, capture_output=True, env=env, cwd=CWD["dir"])
            times[n].append(time.perf_counter() - t0)
            r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu[n].append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
    return times, cpu


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("other", help="the other muexact source tree")
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per command line (5)")
    cli = ap.parse_args()
    compare(Path(cli.other).resolve(), Path(__file__).resolve().parents[1], cli.repeat)
