"""The fuzz kinds of issue 21 (Hardening II), built on the harness of ``tests/fuzzing.py``:

- ``json-type``: one field of a valid document of every format (a grid, a solution with its
  certificate, a scene, a poses file) replaced by a value of each JSON type;
- ``names``: a path argument of a command replaced by a name too long for the file system, or one
  holding a newline, a tab, quotes or a byte that is not UTF-8;
- ``sizes``: huge declared sizes (a DIMACS header, a grid's sides, a flag's count);
- ``concurrent``: ``bench table1`` into the folder of a sweep begun with the same arguments,
  while another process holds it as a running sweep does (the case must be refused: exit 2,
  nothing written into the folder);
- ``startup-interrupt``: a real ``muexact`` process of a cheap command, sent a SIGINT
  (Ctrl-C) 0-0.6 s after its entry module is imported, so during its imports too (exit 130 and
  the line ``muexact[ COMMAND]: interrupted``, or its normal answer if it finished first; never
  a traceback, a death by the signal or exit 1).

The judge is :func:`fuzzing.judge` (exit code 0/1/2, one stderr line for exit 2, no traceback,
inputs unchanged, an answer in time) plus, for ``concurrent``, the refusal.
"""

from __future__ import annotations

import copy
import json
import random
from typing import Any

import fuzzing

KINDS = ("json-type", "names", "sizes", "concurrent", "startup-interrupt")

#: one value of each JSON type
JSON_TYPES: list[Any] = [None, True, False, 0, 7, -1, 0.5, "", "x", [], [0], {}, {"a": 1}]

#: names that would split a line, hide in it, or that the file system refuses (NAME_MAX 255)
ODD_NAMES = ["x" * 300, "a\nb", "a\rb", "a\tb", "it's", 'say "x"', "bad\udcff", "line\u2028sep",
             "x" * 300 + "/y", "-", "--", " ", "a b"]

BENCH = ["bench", "table1", "--instances", "1", "--problems", "BL", "--planners", "rrt",
         "--tests", "sprt", "--p-max", "0.25", "--no-plots"]


def field_paths(doc: Any, items: int = 6,
                path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path into ``doc`` (object keys; the first ``items`` items of each array), the root
    too (shared with tests/test_json_types.py)."""
    out = [path]
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += field_paths(v, items, (*path, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc[:items]):
            out += field_paths(v, items, (*path, i))
    return out


def replaced(doc: Any, path: tuple[Any, ...], value: Any) -> Any:
    """A copy of ``doc`` with the field at ``path`` replaced by ``value``."""
    if not path:
        return copy.deepcopy(value)
    new = copy.deepcopy(doc)
    parent = new
    for k in path[:-1]:
        parent = parent[k]
    parent[path[-1]] = copy.deepcopy(value)
    return new


def make_case(kind: str, rnd: random.Random) -> fuzzing.Case:
    """One random case of ``kind`` (see KINDS)."""
    c = fuzzing.corpus()
    if kind == "json-type":
        return _json_type(c, rnd)
    if kind == "names":
        return _names(c, rnd)
    if kind == "sizes":
        return _sizes(c, rnd)
    if kind == "concurrent":  # the folder of a sweep begun with the same arguments, held
        from muexact import jsonio
        from muexact.experiments.table1.sweep import SweepSpec

        seed = rnd.randint(0, 9)
        spec = SweepSpec(instances=1, problems=("BL",), planners=("rrt",), tests=("sprt",),
                         p_max=("0.25",), seed=seed)
        manifest = jsonio.dumps_pretty(spec.manifest()).encode()
        return fuzzing.Case(kind, [*BENCH, "--out", "t1", "--seed", str(seed)],
                            {"t1/manifest.json": manifest}, hold="t1")
    if kind == "startup-interrupt":
        return _startup_interrupt(c, rnd)
    raise ValueError(f"unknown kind {kind!r}")


def _startup_interrupt(c: fuzzing.Corpus, rnd: random.Random) -> fuzzing.Case:
    """A cheap command as a real process, interrupted early (during the imports, or soon after)."""
    files = {"inst.json": c.grids["demo.json"],
             "sol.json": c.solutions[("demo.json", "min-cost-auto")],
             "f.cnf": c.dimacs["paper.cnf"], "scene.json": c.scenes["MG-SU.scene.json"]}
    argv = rnd.choice([
        ["--help"], ["check", "inst.json", "sol.json"], ["solve", "inst.json", "--json"],
        ["reduce", "f.cnf", "-o", "out.json"], ["explain", "f.cnf", "-o", "out.html"],
        ["oc", "--test", "sprt", "--p-max", "0.1", "--true-p", "0.09"],
        ["plan", "scene.json", "--planner", "rrt", "--p-max", "0.25", *fuzzing.PLAN_CHEAP],
        ["oracle", "--planner", "muexact.oracle.examples:exact_planner", "--generate", "2",
         "--runs", "1"],
    ])
    # after the entry module: at once and in the first milliseconds (the command line's own
    # imports), then anywhere in a cheap command's life
    delay = rnd.choice([0.0, 0.0, rnd.uniform(0.0, 0.01), rnd.uniform(0.0, 0.15),
                        rnd.uniform(0.0, 0.6)])
    return fuzzing.Case("startup-interrupt", argv,
                        {n: d for n, d in files.items() if n in argv}, interrupt_after=delay)


def _json_type(c: fuzzing.Corpus, rnd: random.Random) -> fuzzing.Case:
    fmt = rnd.choice(["grid", "solution", "scene", "poses"])
    value = rnd.choice(JSON_TYPES)
    if fmt in ("grid", "solution"):
        (gname, sname) = rnd.choice(sorted(c.solutions))
        grid, sol = c.grids[gname], c.solutions[(gname, sname)]
        target = json.loads(grid if fmt == "grid" else sol)
        bad = json.dumps(replaced(target, rnd.choice(field_paths(target)), value)).encode()
        files = {"inst.json": bad if fmt == "grid" else grid,
                 "sol.json": bad if fmt == "solution" else sol}
        argv = rnd.choice([["check", "inst.json", "sol.json"],
                           ["check", "inst.json", "sol.json", "--json"],
                           ["decode", "inst.json", "sol.json"]])
        return fuzzing.Case("json-type", argv, files, note=f"{fmt} {gname} {sname}")
    name = rnd.choice(sorted(c.poses))
    scene, poses = c.scenes[name], c.poses[name]
    target = json.loads(scene if fmt == "scene" else poses)
    bad = json.dumps(replaced(target, rnd.choice(field_paths(target)), value)).encode()
    files = {"scene.json": bad if fmt == "scene" else scene,
             "poses.json": bad if fmt == "poses" else poses}
    return fuzzing.Case("json-type", ["certify", "scene.json", "poses.json",
                                      *fuzzing.CERTIFY_CHEAP], files, note=f"{fmt} {name}")


def _names(c: fuzzing.Corpus, rnd: random.Random) -> fuzzing.Case:
    odd = rnd.choice(ODD_NAMES)
    files = {"inst.json": c.grids["demo.json"],
             "sol.json": c.solutions[("demo.json", "min-cost-auto")],
             "f.cnf": c.dimacs["paper.cnf"]}
    argv = rnd.choice([
        ["check", odd, "sol.json"], ["check", "inst.json", odd],
        ["solve", "inst.json", "-o", odd], ["solve", odd, "-o", "out.json"],
        ["reduce", "f.cnf", "-o", odd], ["reduce", odd, "-o", "out.json"],
        ["reduce", "f.cnf", "-o", "out.json", "--render", odd + ".svg"],
        ["render", "inst.json", "-o", odd + ".svg"], ["decode", odd, "sol.json"],
        ["suite", "--count", "1", "--max-side", "4", "--out", odd],
        [*BENCH, "--out", odd], ["demo", "--out", odd + "/" + "y" * 300],
        ["oracle", "--suite", odd, "--planner", "muexact.oracle.examples:exact_planner"],
        ["oracle", "--generate", "1", "--planner", "muexact.oracle.examples:exact_planner",
         "-o", odd],
        ["plan", "MG-HU", "--p-max", "0.1", *fuzzing.PLAN_CHEAP, "-o", odd],
        ["certify", "MG-HU", odd],
    ])
    if rnd.random() < 0.3 and odd != "-":  # a name that exists: a folder (or file) of it
        files = {**files, odd.split("/")[0] + "/keep.txt": b"the user's"} if len(odd) < 200 \
            else files
    return fuzzing.Case("names", argv, files, note=ascii(odd))


def _sizes(c: fuzzing.Corpus, rnd: random.Random) -> fuzzing.Case:
    big = rnd.choice(["100000", "99999999999", str(10 ** 30), "1" + "0" * 5000, "10001",
                      "20001", "1e9", "-1"])
    roll = rnd.random()
    if roll < 0.4:
        text = rnd.choice([f"p cnf {big} 1\n1 0\n", f"p cnf 3 {big}\n1 0\n",
                           f"p cnf {big} {big}\n"]).encode()
        return fuzzing.Case("sizes", ["reduce", "f.cnf", *rnd.choice([[], ["--scene"]]),
                                      "-o", "out.json"], {"f.cnf": text}, note=big)
    if roll < 0.7:
        doc = json.loads(c.grids["demo.json"])
        doc[rnd.choice(["width", "height"])] = fuzzing.Raw(big)
        return fuzzing.Case("sizes", ["solve", "inst.json", "--time-limit", "2", "-o",
                                      "out.json"], {"inst.json": fuzzing.dump_json(doc)},
                            note=big)
    flag = rnd.choice([["oc", "--p-max", "0.1", "--true-p", "0.1", "--max-samples", big],
                       ["plan", "MG-HU", "--p-max", "0.1", "--pool", big],
                       ["plan", "MG-HU", "--p-max", "0.1", "--max-iterations", big,
                        "--pool", "60"],
                       ["suite", "--out", "s", "--count", big],
                       [*BENCH, "--out", "t1", "--workers", big],
                       ["certify", "MG-HU", "poses.json", "--samples", big]])
    files = {"poses.json": c.poses["MG-SU.scene.json"]} if "certify" in flag else {}
    return fuzzing.Case("sizes", flag, files, note=big)
