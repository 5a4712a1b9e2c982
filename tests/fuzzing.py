"""The fuzz campaign's harness, shared by ``tests/test_fuzz.py`` and ``benchmarks/bench_fuzz.py``.

Valid seed files of every format are built once (:func:`corpus`), mutated with a
:class:`random.Random` (:func:`make_case`), and each case is one ``muexact`` command line run
in process through :func:`muexact.cli.main`, in a forked child of this process so that a hang, a
crash of a compiled extension or a memory blow-up is caught and reported instead of taking the
run down (the child inherits the imported modules and compiled kernels, so a case costs
milliseconds, not an interpreter start-up). :func:`judge` is the oracle; it relies on nothing
but the process's outcome and the files on disk:

- the exit code is 0, 1 or 2, and nothing escaped ``main`` (no traceback, no crash, no hang);
- exit 2 prints exactly one line on stderr, and no stderr line looks like a traceback;
- no input file changed (hash before and after);
- ``check`` never exits 0 on a claim made false on purpose (a changed ``p_coll``, ``cost``,
  ``status``, an illegal path, a wrong risk clause in a certificate, or ``optimal: true`` on a
  path longer than one the seed solution proves safe).
"""

from __future__ import annotations

import copy
import hashlib
import io
import json
import os
import pickle
import random
import re
import resource
import select
import signal
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
SATLIB = ROOT / "benchmarks" / "data" / "satlib"

#: file kinds mutated, and the command-line values kind; then issue 21's (tests/fuzzing_ii.py)
KINDS = ("grid", "solution", "false-claim", "scene", "poses", "dimacs", "cli", "json-type",
         "names", "sizes", "concurrent", "startup-interrupt")
#: seconds a case may take before it counts as a hang: a case's work is kept small (see make_case)
#: and takes under a second on a quiet machine; the bound is generous because a loaded 2-core
#: machine (parallel test workers, a first compile from numba's cache) slows a case many times
CASE_TIMEOUT = 60.0
#: address space a case may add to this process before MemoryError (so a memory bomb is an answer)
CASE_MEMORY = 2 << 30

#: numbers and strings that have broken number readers elsewhere; RAW ones are spliced into JSON
#: text as they are (JSON allows 1e5000 and a 5000-digit integer; Python's json gives them as
#: float inf or a huge int)
RAW_NUMBERS = ["1e5000", "-1e5000", "1e-400", "1e308", "-0", "-0.0", "1e-14", "0.1e1",
               "1" + "0" * 5000, "-" + "9" * 400, "123456789012345678901234567890e-30", "0e99999"]
TEXT_VALUES = ["nan", "NaN", "inf", "-inf", "1e5000", "1e-400", "1e-1000", "1e-9999", "-0", "0",
               "1", "-1", "0.5", "1/3", "1/0", "0/0", "3/-4", "", " ", "1" * 5000, "1e999999999",
               "\ud800", "\udcff", "π", "٣", "0x10", "1_000", "+1", "1e100", "1e-100", "2**63",
               str(2 ** 63), str(-(2 ** 63) - 1), "0.15", "99/100", "true", "null", "--", "-h"]
JSON_VALUES: list[Any] = [0, 1, -1, 0.5, 2 ** 64, -(2 ** 63) - 1, 1e308, 5e-324, 1e-14, True,
                          False, None, "", "\ud800", "π", [], {}, [[]], [0], [0, 0],
                          [0, 0, 0], [[0, 0]], "1/2", "0", "1", "-1/2", "2", "1e-400", "x" * 300,
                          {"": None}]


class Raw:
    """A JSON number written as-is (see RAW_NUMBERS)."""

    def __init__(self, text: str) -> None:
        self.text = text


def dump_json(doc: Any) -> bytes:
    """JSON text of ``doc`` with its :class:`Raw` numbers spliced in."""
    raws: list[str] = []

    def swap(x: Any) -> Any:
        if isinstance(x, Raw):
            raws.append(x.text)
            return f"\x00RAW{len(raws) - 1}\x00"
        if isinstance(x, dict):
            return {k: swap(v) for k, v in x.items()}
        if isinstance(x, list):
            return [swap(v) for v in x]
        return x

    text = json.dumps(swap(doc))
    for i, raw in enumerate(raws):
        text = text.replace(json.dumps(f"\x00RAW{i}\x00"), raw)
    return text.encode("utf-8", "surrogatepass")


# --- the seed corpus --------------------------------------------------------------------------

@dataclass
class Corpus:
    """Valid files of every format, as bytes, with the facts the false-claim mutations need."""

    grids: dict[str, bytes] = field(default_factory=dict)
    #: (grid name, solution name) -> a valid solution of that grid
    solutions: dict[tuple[str, str], bytes] = field(default_factory=dict)
    scenes: dict[str, bytes] = field(default_factory=dict)
    #: scene name -> a poses file planned on it
    poses: dict[str, bytes] = field(default_factory=dict)
    dimacs: dict[str, bytes] = field(default_factory=dict)


_CORPUS: Corpus | None = None

PAPER_EXAMPLE = "c the example of the paper, Fig. 4\np cnf 3 2\n1 -2 -3 0\n-1 -2 3 0\n"
UNSAT_SMALL = "p cnf 2 4\n1 2 0\n-1 2 0\n1 -2 0\n-1 -2 0\n"
TWO_BOXES = {
    "format": "muexact-scene/1", "name": "two boxes",
    "region": {"x_min": 0, "y_min": 0, "x_max": 6, "y_max": 6},
    "static": [[[0, 3], [2, 3], [2, 3.5], [0, 3.5]]],
    "robot": {"footprint": [[0, 0], [0.628, 0], [0.628, 0.3], [0, 0.3]], "forward_speed": 0.8,
              "angular_speeds_deg": [0, 22.5, 45, -22.5, -45], "duration": 0.6,
              "step_cost": 0.48},
    "start": [3.0, 0.2, 1.5707963267948966], "goal_box": {"x": [2.5, 3.5], "y": [4.5, 5.5]},
    "maps": [{"name": "camera", "scenarios": [
        {"p": "3/10", "obstacles": [{"polygon": [[0, 0], [1, 0], [1, 0.5], [0, 0.5]],
                                     "mean": [3.2, 2.5, 0], "cov_diag": [0.05, 0.05, 0.03]}]},
        {"p": "7/10", "obstacles": []}]}],
    "p_max": "1/4",
}


def corpus() -> Corpus:
    """Build (once per process) the seed files: every one is valid and accepted as it is."""
    global _CORPUS
    if _CORPUS is not None:
        return _CORPUS
    import muexact.cli  # noqa: F401 - loaded before the forks, so every child has it
    from muexact import jsonio
    from muexact.exact.examples import demo_grid
    from muexact.exact.gridio import grid_to_json
    from muexact.exact.solvers import solve
    from muexact.planning.planner_api import plan
    from muexact.planning.scenes.sceneio import builtin_scene, scene_to_json
    from reductions import parse_dimacs, reduce_cnf

    c = Corpus()
    problems = {
        "demo.json": demo_grid(),
        "paper.json": reduce_cnf(parse_dimacs(PAPER_EXAMPLE), name="paper example"),
        "unsat.json": reduce_cnf(parse_dimacs(UNSAT_SMALL), name="unsat"),
    }
    for name, problem in problems.items():
        c.grids[name] = jsonio.dumps(grid_to_json(problem)).encode()
    for objective, method in (("feasible", "sat"), ("min-cost", "auto"), ("min-risk", "sat"),
                              ("min-cost", "bnb"), ("feasible", "brute")):
        for name in ("demo.json", "paper.json", "unsat.json"):
            sol = solve(problems[name], objective, method)
            c.solutions[(name, f"{objective}-{method}")] = jsonio.dumps(sol.to_json()).encode()
    c.scenes["MG-SU.scene.json"] = jsonio.dumps(scene_to_json(builtin_scene("MG-SU"))).encode()
    c.scenes["boxes.scene.json"] = json.dumps(TWO_BOXES).encode()
    for scene_name, problem, mode in (("MG-SU.scene.json", "MG-SU", "swept"),
                                      ("boxes.scene.json", "boxes.scene.json", "endpoints")):
        src: Any = builtin_scene(problem) if problem == "MG-SU" else None
        if src is None:
            from muexact.planning.scenes.sceneio import parse_scene
            src = parse_scene(TWO_BOXES)
        r = plan(src, planner="hybrid-astar", test="sprt", p_max="0.25", seed=1, mode=mode,
                 certify=False)
        assert r.solved, f"seed plan on {scene_name} found no path"
        c.poses[scene_name] = json.dumps({
            "format": "muexact-poses/1", "scene": "scene.json", "poses": [list(p) for p in r.poses],
            "solved": True, "planner": "hybrid-astar", "test": "sprt", "p_max": "1/4",
            "seed": 1, "mode": mode, "cost": r.cost}).encode()
    c.dimacs["paper.cnf"] = PAPER_EXAMPLE.encode()
    c.dimacs["unsat.cnf"] = UNSAT_SMALL.encode()
    c.dimacs["uf20-01.cnf"] = (SATLIB / "uf20-91" / "uf20-01.cnf").read_bytes()
    c.dimacs["uuf50-01.cnf"] = (SATLIB / "uuf50-218" / "uuf50-01.cnf").read_bytes()
    _CORPUS = c
    return c


# --- mutations --------------------------------------------------------------------------------

def _nodes(doc: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path into a JSON document (keys and indices), the root included."""
    out = [path]
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _nodes(v, (*path, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc[:40]):
            out += _nodes(v, (*path, i))
    return out


def _get(doc: Any, path: tuple[Any, ...]) -> Any:
    for k in path:
        doc = doc[k]
    return doc


def _value(rnd: random.Random, old: Any) -> Any:
    """A replacement for a JSON value: an edge-case number or string, another type, or a tweak."""
    roll = rnd.random()
    if roll < 0.3:
        return Raw(rnd.choice(RAW_NUMBERS))
    if roll < 0.5:
        return rnd.choice(TEXT_VALUES)
    if roll < 0.8:
        return copy.deepcopy(rnd.choice(JSON_VALUES))
    if isinstance(old, bool):
        return not old
    if isinstance(old, int):
        return old + rnd.choice([-1, 1, -old - 1, 10 ** rnd.randint(2, 30)])
    if isinstance(old, float):
        return old * rnd.choice([-1, 0, 1e10, 1e-10, 1 + 1e-15])
    if isinstance(old, str) and old:
        i = rnd.randrange(len(old))
        return old[:i] + rnd.choice(["", "0", "/", ".", "e", "-", "\ud800", "9" * 50]) + old[i + 1:]
    if isinstance(old, list):
        return old * rnd.choice([0, 2, 50])
    return {"x": old}


def mutate_json(doc: Any, rnd: random.Random, count: int | None = None) -> Any:
    """``count`` (1-3) random structural edits: replace a value, drop or repeat an element, add or
    drop a key."""
    doc = copy.deepcopy(doc)
    for _ in range(count or rnd.randint(1, 3)):
        path = rnd.choice(_nodes(doc))
        if not path:
            doc = _value(rnd, doc) if rnd.random() < 0.3 else doc
            continue
        parent, key = _get(doc, path[:-1]), path[-1]
        op = rnd.random()
        if op < 0.6:
            parent[key] = _value(rnd, parent[key])
        elif op < 0.75:
            del parent[key]
        elif op < 0.85 and isinstance(parent, list):
            parent.insert(key, copy.deepcopy(parent[key]))
        elif isinstance(parent, dict):
            parent[rnd.choice(["extra", "format", "p_max", "poses", "status", "mode"])] = \
                _value(rnd, None)
        else:
            parent[key] = [parent[key]]
    return doc


def mutate_bytes(data: bytes, rnd: random.Random) -> bytes:
    """A byte-level edit: truncate, flip, insert junk, empty, or invalid UTF-8."""
    op = rnd.randrange(6)
    i = rnd.randrange(len(data) + 1)
    if op == 0:
        return data[:i]
    if op == 1 and data:
        j = min(i, len(data) - 1)
        return data[:j] + bytes([data[j] ^ (1 << rnd.randrange(8))]) + data[j + 1:]
    if op == 2:
        return data[:i] + rnd.choice([b"\x00", b"\xff\xfe", b"\xed\xa0\x80", b"{", b"]", b"\n",
                                      b"e99999", b"0" * 5000, b"\"\\ud800\""]) + data[i:]
    if op == 3:
        return rnd.choice([b"", b" ", b"\n", b"null", b"[]", b"{}", b"0", b"\"\""])
    if op == 4:
        return b"\xef\xbb\xbf" + data  # a UTF-8 byte-order mark
    return data + data[: rnd.randrange(len(data) + 1)]


def mutate_dimacs(text: str, rnd: random.Random) -> bytes:
    """Token- and line-level edits of a DIMACS formula."""
    lines = text.splitlines()
    for _ in range(rnd.randint(1, 3)):
        if not lines:
            lines = [""]
        k = rnd.randrange(len(lines))
        toks = lines[k].split()
        op = rnd.random()
        if op < 0.5 and toks:
            t = rnd.randrange(len(toks))
            toks[t] = rnd.choice(TEXT_VALUES + ["0", "-0", "21", "-21", "999999999999",
                                                "1" + "0" * 5000, "p", "cnf", "%", "c"])
            lines[k] = " ".join(toks)
        elif op < 0.65:
            del lines[k]
        elif op < 0.8:
            lines.insert(k, lines[k])
        else:
            lines.insert(k, rnd.choice(["p cnf 3 2", "p cnf 0 0", "p cnf -1 5", "%", "0", "",
                                        "p cnf 99999999999999 1", "1 -1 0", "c \ud800"]))
    return "\n".join(lines).encode("utf-8", "surrogatepass") + rnd.choice([b"", b"\n"])


# --- false claims -----------------------------------------------------------------------------

def false_claim(grid: bytes, sol: bytes, rnd: random.Random) -> tuple[bytes, str] | None:
    """A solution whose claims include one that is false by construction, and what was falsified;
    None when this seed admits none of the edits picked."""
    from muexact.exact.gridio import parse_grid

    doc = json.loads(sol)
    problem = parse_grid(json.loads(grid))
    path = doc.get("path")
    choices = ["status", "risk-clause", "optimal-detour"]
    if path:
        choices += ["p_coll", "cost", "path"]
    what = rnd.choice(choices)
    if what == "p_coll":
        true = Fraction(doc["p_coll"])
        delta = Fraction(1, rnd.choice([2, 3, 7, 10 ** 9, 10 ** 40]))
        doc["p_coll"] = str(true - delta if true >= delta else true + delta)
    elif what == "cost":
        doc["cost"] = doc["cost"] + rnd.choice([-1, 1, 2, 10 ** 20])
    elif what == "path":
        if len(path) < 3:
            return None
        i = rnd.randrange(1, len(path) - 1)
        doc["path"] = path[:i] + path[i + 1:]  # skips a cell: not a move (or a different path
        doc["cost"] = None  # whose claims are not re-stated)
        doc["p_coll"] = None
        if _legal(problem, doc["path"]):
            return None
    elif what == "status":
        if doc["status"] == "feasible":
            doc["status"] = "infeasible"
        elif doc["status"] == "infeasible":
            doc["status"] = "feasible"  # with no path: a feasible answer needs one
        else:
            return None
    elif what == "risk-clause":  # an infeasible answer needs a certificate that verifies
        cert = doc.get("certificate") if doc["status"] == "infeasible" else None
        risks = [c for c in (cert or {}).get("clauses", []) if c.get("kind") == "risk"]
        if not risks:
            return None
        clause = rnd.choice(risks)
        true = Fraction(clause["p_coll"])
        clause["p_coll"] = str(true / 2 if true else Fraction(1, 2))
    elif what == "optimal-detour":
        detour = _detour(problem, path) if path and doc["status"] == "feasible" else None
        if detour is None or doc["objective"] != "min-cost":
            return None
        from muexact.exact.grid import evaluate_path
        ev = evaluate_path(problem, [tuple(c) for c in detour])
        doc.update({"path": detour, "cost": len(detour) - 1, "optimal": True,
                    "p_coll": str(ev.p_coll)})
        doc.pop("certificate", None)
        if ev.p_coll > problem.p_max:
            doc["status"] = "feasible"  # also false; still a false claim
    return dump_json(doc), what


def _legal(problem: Any, path: list[list[int]]) -> bool:
    from muexact.exact.grid import evaluate_path

    try:
        return evaluate_path(problem, [tuple(c) for c in path]).legal  # type: ignore[no-any-return]
    except Exception:
        return False


def _detour(problem: Any, path: list[list[int]]) -> list[list[int]] | None:
    """The path with a step out and back inserted (legal, two moves longer), if there is one."""
    for i, (x, y) in enumerate(path):
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            cand = path[: i + 1] + [[x + dx, y + dy], [x, y]] + path[i + 1:]
            if _legal(problem, cand):
                return cand
    return None


# --- cases ------------------------------------------------------------------------------------

@dataclass
class Case:
    """One command line and the files it runs on."""

    kind: str
    argv: list[str]
    files: dict[str, bytes]
    #: for ``check``: the claim made false on purpose (check must not exit 0)
    false: str | None = None
    note: str = ""
    #: a folder another process holds (as a running sweep does) while the case runs: the case
    #: must be refused (exit 2) and write nothing into it
    hold: str | None = None
    #: seconds after its start at which the case's real process gets a SIGINT (Ctrl-C), for
    #: the moments before muexact's main exists (imports); None: run in a forked child as usual
    interrupt_after: float | None = None

    @property
    def command(self) -> str:
        return self.argv[0]

    def files_in(self, folder: str) -> set[str]:
        """The names of the case's files inside ``folder``."""
        return {n.split("/", 1)[1] for n in self.files if n.startswith(folder + "/")}


PLAN_CHEAP = ["--max-iterations", "150", "--pool", "60"]
CERTIFY_CHEAP = ["--samples", "300", "--mc-samples", "300"]


def make_case(kind: str, rnd: random.Random) -> Case:
    """One random case of ``kind`` (see KINDS), built from the corpus."""
    c = corpus()
    if kind == "grid":
        name = rnd.choice(sorted(c.grids))
        data = c.grids[name]
        bad = (mutate_bytes(data, rnd) if rnd.random() < 0.25
               else dump_json(mutate_json(json.loads(data), rnd)))
        sols = [v for (g, _), v in c.solutions.items() if g == name]
        files = {"inst.json": bad, "sol.json": rnd.choice(sols)}
        argv = rnd.choice([
            ["check", "inst.json", "sol.json"],
            ["solve", "inst.json", "--time-limit", "2", "--objective",
             rnd.choice(["feasible", "min-cost", "min-risk"]), "-o", "out.json"],
            ["solve", "inst.json", "--time-limit", "2", "--method", rnd.choice(["sat", "bnb"]),
             "--json"],
            ["decode", "inst.json", "sol.json"],
            ["render", "inst.json", "--solution", "sol.json", "-o", "out.svg"],
        ])
        return Case(kind, argv, files, note=name)
    if kind in ("solution", "false-claim"):
        (gname, sname) = rnd.choice(sorted(c.solutions))
        data = c.solutions[(gname, sname)]
        if kind == "false-claim":
            made = false_claim(c.grids[gname], data, rnd)
            if made is None:
                return make_case(kind, rnd)
            bad, what = made
            return Case(kind, ["check", "inst.json", "sol.json", *rnd.choice([[], ["--json"]])],
                        {"inst.json": c.grids[gname], "sol.json": bad}, false=what,
                        note=f"{gname} {sname}")
        bad = (mutate_bytes(data, rnd) if rnd.random() < 0.25
               else dump_json(mutate_json(json.loads(data), rnd)))
        argv = rnd.choice([["check", "inst.json", "sol.json"],
                           ["check", "inst.json", "sol.json", "--json"],
                           ["decode", "inst.json", "sol.json"],
                           ["render", "inst.json", "--solution", "sol.json", "-o", "out.png"]])
        return Case(kind, argv, {"inst.json": c.grids[gname], "sol.json": bad},
                    note=f"{gname} {sname}")
    if kind == "scene":
        name = rnd.choice(sorted(c.scenes))
        data = c.scenes[name]
        bad = (mutate_bytes(data, rnd) if rnd.random() < 0.2
               else dump_json(mutate_json(json.loads(data), rnd)))
        files = {"scene.json": bad, "poses.json": c.poses[name]}
        argv = rnd.choice([
            ["plan", "scene.json", "--planner", rnd.choice(["rrt", "hybrid-astar"]),
             "--mode", "endpoints", *PLAN_CHEAP, "-o", "out.json",
             *rnd.choice([[], ["--p-max", "0.25"]])],
            ["certify", "scene.json", "poses.json", *CERTIFY_CHEAP],
            ["certify", "scene.json", "poses.json", "--mode", "endpoints", *CERTIFY_CHEAP,
             "--json"],
        ])
        return Case(kind, argv, files, note=name)
    if kind == "poses":
        name = rnd.choice(sorted(c.poses))
        data = c.poses[name]
        bad = (mutate_bytes(data, rnd) if rnd.random() < 0.2
               else dump_json(mutate_json(json.loads(data), rnd)))
        mode = json.loads(data)["mode"]
        argv = ["certify", "scene.json", "poses.json", *CERTIFY_CHEAP,
                *rnd.choice([[], ["--mode", mode], ["--json"]])]
        return Case(kind, argv, {"scene.json": c.scenes[name], "poses.json": bad}, note=name)
    if kind == "dimacs":
        name = rnd.choice(sorted(c.dimacs))
        data = c.dimacs[name]
        bad = (mutate_bytes(data, rnd) if rnd.random() < 0.3
               else mutate_dimacs(data.decode(), rnd))
        argv = ["reduce", "f.cnf", "-o", "out.json"]
        if rnd.random() < 0.1 and name in ("paper.cnf", "unsat.cnf"):
            argv += ["--render", "out.svg"]
        roll = rnd.random()
        if roll < 0.25:  # the explorer page reads the same files (its scene page is the costly one)
            argv = ["explain", "f.cnf", "-o", "out.html",
                    *(["--scene"] if roll < 0.04 and name in ("paper.cnf", "unsat.cnf") else [])]
        return Case(kind, argv, {"f.cnf": bad}, note=name)
    if kind == "cli":
        return _cli_case(rnd)
    import fuzzing_ii

    return fuzzing_ii.make_case(kind, rnd)


def _cli_case(rnd: random.Random) -> Case:
    """Valid files and one or two flags given edge-case values."""
    c = corpus()

    def val() -> str:
        return rnd.choice(TEXT_VALUES) if rnd.random() < 0.85 else str(rnd.randint(-5, 10 ** 6))

    files = {"inst.json": c.grids["demo.json"], "sol.json": c.solutions[("demo.json",
                                                                         "min-cost-auto")],
             "scene.json": c.scenes["MG-SU.scene.json"], "poses.json": c.poses["MG-SU.scene.json"]}
    def small() -> str:  # a size or count: bad text, or an int small enough to stay cheap
        text = rnd.choice(TEXT_VALUES)
        return str(rnd.randint(-3, 3)) if text.lstrip("+-").isdigit() else text

    command = rnd.choice(["oc", "oc", "plan", "certify", "solve", "render", "suite", "witness",
                          "bench", "oracle"])
    if command == "suite":
        argv = ["suite", "--out", "suite-out", "--count", "2", "--max-side", "4"]
        flag = rnd.choice(["--count", "--seed", "--kinds", "--max-side", "--max-scenarios",
                           "--p-max", "--p-max"])
        argv += [flag, val() if flag in ("--seed", "--p-max", "--kinds") else small()]
    elif command == "witness":
        files["model.txt"] = rnd.choice([f"v {val()} 0\n", f"v 1 -2 {val()} 0\n", val(),
                                         "v 1 2 3 4 5 0\n", "v 0\n", "c nothing\n"]).encode(
            "utf-8", "surrogatepass")
        files["paper.json"] = c.grids["paper.json"]
        argv = ["witness", rnd.choice(["paper.json", "inst.json", "scene.json"]), "model.txt",
                "-o", "out.json"]
    elif command == "bench":
        argv = ["bench", "table1", "--out", "t1", "--instances", "1", "--problems", "BL",
                "--planners", "hybrid-astar", "--tests", "sprt", "--p-max", "0.25", "--no-plots"]
        flag = rnd.choice(["--instances", "--problems", "--planners", "--tests", "--p-max",
                           "--guarantee", "--seed", "--mode", "--workers"])
        argv += [flag, small() if flag in ("--instances", "--workers") else val()]
    elif command == "oracle":
        argv = ["oracle", "--planner", "muexact.oracle.examples:exact_planner", "--generate",
                "2", "--runs", "1"]
        flag = rnd.choice(["--generate", "--seed", "--runs", "--max-violation-rate",
                           "--min-success-rate", "--confidence", "--timeout", "--workers",
                           "--planner"])
        argv += [flag, small() if flag in ("--generate", "--runs", "--workers") else val()]
    elif command == "oc":
        argv = ["oc", "--test", rnd.choice(["sprt", "ztest", "designed"]), "--p-max", "0.1",
                "--true-p", "0.09"]
        for _ in range(rnd.randint(1, 2)):
            flag = rnd.choice(["--p-max", "--true-p", "--true-p", "--alpha", "--beta",
                               "--half-width", "--max-samples", "--step", "--first-step",
                               "--initial-samples", "--power-fraction"])
            argv += [flag, val()]
        if "designed" in argv:  # a design costs about 0.3 s; keep the campaign's pace
            argv += ["--max-samples", "100"] if "--max-samples" not in argv else []
    elif command == "plan":
        argv = ["plan", rnd.choice(["MG-SU", "scene.json"]), "--planner",
                rnd.choice(["rrt", "hybrid-astar"]), "--test",
                rnd.choice(["sprt", "ztest", "most-likely"]), "--p-max", "0.25", *PLAN_CHEAP]
        flag = rnd.choice(["--p-max", "--p-max", "--alpha", "--beta", "--half-width",
                           "--max-samples", "--seed", "--pool", "--max-iterations"])
        argv += [flag, val()]
    elif command == "certify":
        argv = ["certify", "scene.json", "poses.json", *CERTIFY_CHEAP]
        argv += [rnd.choice(["--confidence", "--samples", "--mc-samples", "--seed"]), val()]
    elif command == "solve":
        argv = ["solve", "inst.json", "--time-limit", val(), "-o", "out.json"]
    else:
        argv = ["render", "inst.json", "--solution", "sol.json", "-o",
                rnd.choice(["out.svg", "out.png"]),
                rnd.choice(["--title", "--panels"]), val()]
    return Case("cli", argv, {n: d for n, d in files.items() if n in argv})


# --- running and judging ----------------------------------------------------------------------

@dataclass
class Outcome:
    """What one case did."""

    code: int | None  # the exit code, None when there was none (hang, crash)
    stdout: str = ""
    stderr: str = ""
    escaped: str | None = None  # the traceback of an exception that escaped main
    changed: list[str] = field(default_factory=list)  # input files changed
    seconds: float = 0.0
    died: str | None = None  # "hang" or "signal N"


def _digest(folder: Path, names: list[str]) -> dict[str, str]:
    out = {}
    for n in names:
        p = folder / n
        out[n] = hashlib.sha256(p.read_bytes()).hexdigest() if p.exists() else "missing"
    return out


def _child(case: Case, folder: Path, wfd: int) -> None:
    """Run the case in this forked child and send the Outcome down ``wfd``; never returns."""
    code: int | None = None
    escaped = None
    out_b, err_b = io.BytesIO(), io.BytesIO()
    try:
        os.chdir(folder)
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        used = _vm_bytes()
        if used:
            resource.setrlimit(resource.RLIMIT_AS, (used + CASE_MEMORY, hard))
        # as muexact's main leaves a terminal's (cli._tolerant_stdout): UTF-8, escaping what it
        # cannot encode (a file name's byte that is not UTF-8), on stdout and stderr alike
        sys.stdout = io.TextIOWrapper(out_b, encoding="utf-8", errors="backslashreplace")
        sys.stderr = io.TextIOWrapper(err_b, encoding="utf-8", errors="backslashreplace")
        from muexact.cli import main  # imported by corpus(), so already in this process
        try:
            code = main(case.argv)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        except BaseException:  # anything escaping main is the finding
            escaped = traceback.format_exc()
        for s in (sys.stdout, sys.stderr):
            try:
                s.flush()
            except Exception:
                pass
    except BaseException:  # a failure of the harness itself
        escaped = "harness: " + traceback.format_exc()
    result = (code, out_b.getvalue().decode("utf-8", "replace")[-20000:],
              err_b.getvalue().decode("utf-8", "replace")[-20000:], escaped)
    data = pickle.dumps(result)
    with os.fdopen(wfd, "wb") as w:
        w.write(data)
    os._exit(0)


def _vm_bytes() -> int:
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def run_case(case: Case, folder: Path, timeout: float = CASE_TIMEOUT) -> Outcome:
    """Write the case's files into the empty ``folder``, run it in a forked child, and report."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in case.files.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_bytes(data)
    before = _digest(folder, list(case.files))
    if case.interrupt_after is not None:
        return _run_interrupted(case, folder, timeout, before)
    holder = _hold(folder / case.hold) if case.hold else None
    try:
        out = _run_forked(case, folder, timeout, before)
        if case.hold:  # nothing may be written into the held folder (but the holder's lock)
            out.changed += [f"{case.hold}/{n}" for n in sorted(os.listdir(folder / case.hold))
                            if n != ".muexact-lock" and n not in case.files_in(case.hold)]
        return out
    finally:
        if holder is not None:
            os.close(holder[1])  # the holder reads end-of-file and lets go
            os.waitpid(holder[0], 0)


def _run_interrupted(case: Case, folder: Path, timeout: float,
                     before: dict[str, str]) -> Outcome:
    """Run the case as a real ``muexact`` process and send it a SIGINT
    ``case.interrupt_after`` seconds after its entry module (``muexact.__main__``, whose first
    lines install the guard) was imported, as Python's import log on stderr shows: what runs
    before it is the interpreter's own start, which no program can guard (docs/reliability.md).
    """
    import subprocess

    t0 = time.perf_counter()
    # as the console script runs it (``python -m muexact`` runs the module as __main__, which
    # the import log does not name)
    entry = "import sys; from muexact.__main__ import main; sys.exit(main())"
    proc = subprocess.Popen([sys.executable, "-c", entry, *case.argv], cwd=folder,
                            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE,
                            env={**os.environ, "PYTHONPROFILEIMPORTTIME": "1"})
    assert proc.stderr is not None
    seen = b""
    deadline = time.monotonic() + timeout
    while (not any(ln.endswith(b"| muexact.__main__") for ln in seen.splitlines())
           and time.monotonic() < deadline):
        ready, _, _ = select.select([proc.stderr], [], [], 1.0)
        chunk = os.read(proc.stderr.fileno(), 1 << 16) if ready else b""
        if ready and not chunk:
            break  # it ended (or closed stderr) before its entry point: nothing to interrupt
        seen += chunk
    time.sleep(case.interrupt_after or 0.0)
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    died = None
    try:
        out_b, err_b = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out_b, err_b = proc.communicate()
        died = "hang"
    code = proc.returncode
    if died is None and code < 0:
        died = f"signal {-code}"
    err = "\n".join(ln for ln in (seen + err_b).decode("utf-8", "replace").splitlines()
                    if not ln.startswith("import time:"))
    changed = [n for n, h in _digest(folder, list(case.files)).items() if before[n] != h]
    return Outcome(None if died else code, out_b.decode("utf-8", "replace")[-20000:],
                   err[-20000:], None, changed, time.perf_counter() - t0, died)


def _hold(folder: Path) -> tuple[int, int]:
    """A forked process holding ``folder`` (muexact.files.held_folder) until the returned write
    descriptor closes; (pid, descriptor), once it holds the folder."""
    folder.mkdir(parents=True, exist_ok=True)
    ready_r, ready_w = os.pipe()
    stop_r, stop_w = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the holder
        os.close(ready_r)
        os.close(stop_w)
        from muexact import files

        with files.held_folder(folder, "bench table1"):
            os.write(ready_w, b"held")
            os.read(stop_r, 1)
        os._exit(0)
    os.close(ready_w)
    os.close(stop_r)
    assert os.read(ready_r, 4) == b"held"
    os.close(ready_r)
    return pid, stop_w


def _run_forked(case: Case, folder: Path, timeout: float, before: dict[str, str]) -> Outcome:
    rfd, wfd = os.pipe()
    t0 = time.perf_counter()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        os.close(rfd)
        _child(case, folder, wfd)
    os.close(wfd)
    chunks = []
    died = None
    deadline = t0 + timeout
    with os.fdopen(rfd, "rb") as r:
        while True:
            left = deadline - time.perf_counter()
            if left <= 0:
                died = "hang"
                os.kill(pid, signal.SIGKILL)
                break
            ready, _, _ = select.select([r], [], [], min(left, 1.0))
            if ready:
                chunk = os.read(r.fileno(), 1 << 16)
                if not chunk:
                    break
                chunks.append(chunk)
    _, status = os.waitpid(pid, 0)
    seconds = time.perf_counter() - t0
    if died is None and os.WIFSIGNALED(status):
        died = f"signal {os.WTERMSIG(status)}"
    changed = [n for n, h in _digest(folder, list(case.files)).items() if before[n] != h]
    if died is not None or not chunks:
        return Outcome(None, changed=changed, seconds=seconds, died=died or "no result")
    code, out, err, escaped = pickle.loads(b"".join(chunks))
    return Outcome(code, out, err, escaped, changed, seconds)


def judge(case: Case, out: Outcome) -> list[str]:
    """The promises a case broke (empty: it kept them all)."""
    bad = []
    if out.died:
        bad.append("no answer within the time bound" if out.died == "hang"
                   else f"the process died ({out.died})")
    if out.escaped:
        bad.append(f"traceback: {error_line(out.escaped)}")
    codes = (0, 1, 2, 130) if case.interrupt_after is not None else (0, 1, 2)
    if out.code is not None and out.code not in codes:
        bad.append(f"exit code {out.code}")
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    if out.code == 2 and len(lines) != 1:
        bad.append(f"exit 2 with {len(lines)} lines on stderr")
    if out.code == 130 and not (lines and _INTERRUPTED.match(lines[-1])):
        bad.append(f"exit 130 without 'muexact[ COMMAND]: interrupted' as its last line "
                   f"({lines[-1:]})")
    if "Traceback (most recent call last)" in out.stderr:
        bad.append("a traceback on stderr")
    if out.changed:
        bad.append(f"input changed: {', '.join(out.changed)}")
    if case.false and out.code == 0:
        bad.append(f"check accepted a false claim ({case.false})")
    if case.hold and out.code != 2:
        bad.append(f"ran into a folder another process holds (exit {out.code})")
    return bad


_INTERRUPTED = re.compile(r"^muexact( [a-z0-9-]+)*: interrupted")
_EXC_LINE = re.compile(r"^[A-Za-z_][\w.]*(Error|Exception|Zero|Overflow|Interrupt|Exit)\w*(:|$)")


def error_line(tb: str) -> str:
    """The line of a traceback that names the exception (not a multi-line message's tail)."""
    lines = [ln for ln in tb.strip().splitlines() if _EXC_LINE.match(ln)]
    return (lines[-1] if lines else tb.strip().splitlines()[-1])[:120]


def signature(case: Case, out: Outcome, problems: list[str]) -> str:
    """A short key that groups failures of one cause (command, what broke, the error line)."""
    detail = ""
    if out.escaped:
        detail = error_line(out.escaped)
    elif out.code == 2 and out.stderr:
        detail = out.stderr.strip().splitlines()[0][:60]
    heads = sorted({p.split(":")[0] for p in problems})
    return f"{case.command} | {'; '.join(heads)} | {detail}"


def reproducer(case: Case) -> dict[str, Any]:
    """A case as JSON: the command line and the files (text where it is text)."""
    files = {}
    for name, data in case.files.items():
        try:
            text = data.decode("utf-8")
            files[name] = text if len(text) < 4000 else text[:4000] + "...(cut)"
        except UnicodeDecodeError:
            files[name] = {"bytes_hex": data[:2000].hex()}
    return {"argv": ["muexact", *case.argv], "files": files, "false_claim": case.false,
            "seed_file": case.note}


Runner = Callable[[Case, Path], Outcome]
