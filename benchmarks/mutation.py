"""A small mutation-testing runner for the checking modules: do their quick tests fail on a bug?

Run (in a git worktree with an editable install; it rewrites the module files in place, one
mutant at a time, and always puts the original back)::

    python benchmarks/mutation.py [--per-module 32] [--seed 21] [--timeout 240]
        [--modules exact/check.py,...] [--out benchmarks/results/mutation.json]
        [--rerun-survivors benchmarks/results/mutation.json]

Each mutant is one AST edit of one line (operators below), chosen by a seeded sample of every
possible edit of the module (docstrings left alone); the module's mapped quick tests
(:data:`TESTS`, ``-m "not slow"``, one process, stopping at the first failure) run against it
with a timeout. A mutant is *killed* when a test fails (or the run times out), *survived* when
all pass. ``--rerun-survivors`` runs the survivors of an earlier results file again (after new
tests were added) and writes the updated file. Results: JSON with every mutant's module, line,
operator, the line before and after, status and seconds.

Operators: comparison swaps (``<``/``<=``/``>``/``>=``, ``==``/``!=``, ``in``/``not in``,
``is``/``is not``), arithmetic swaps (``+``/``-``, ``*``/``/``, ``//``/``*``), integer constants
``+1`` / ``-1``, ``True``/``False`` swapped, ``not`` dropped, ``and``/``or`` swapped, ``if``/
``while`` conditions negated, returned values replaced by ``None``.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import random
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from pathlib import Path

from tqdm import tqdm

ROOT = Path(__file__).resolve().parents[1]

#: module (relative to the repository) -> its quick test files
TESTS: dict[str, list[str]] = {
    "muexact/exact/check.py": ["tests/test_check_claims.py", "tests/test_check_budget.py",
                               "tests/test_certificate_oracles.py", "tests/test_check_deadline.py",
                               "tests/test_certificate.py", "tests/test_grid.py"],
    "muexact/exact/certificate.py": ["tests/test_certificate_oracles.py",
                                     "tests/test_certificate.py",
                                     "tests/test_check_deadline.py"],
    "muexact/exact/rup.py": ["tests/test_rup.py", "tests/test_check_deadline.py",
                             "tests/test_certificate.py"],
    "muexact/probability.py": ["tests/test_probability.py"],
    "muexact/sequential/oc.py": ["tests/test_oc.py", "tests/test_pool_oc.py"],
    "muexact/sequential/pool.py": ["tests/test_pool_oc.py"],
    "muexact/planning/check/gate.py": ["tests/test_gate.py", "tests/test_guarantee.py"],
    "muexact/planning/check/certify.py": ["tests/test_certify_bounds.py", "tests/test_certify.py",
                                    "tests/test_certify_exact.py"],
    "reductions/sat_to_grid.py": ["tests/test_reduction.py"],
}

_CMP = {ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt, ast.Eq: ast.NotEq,
        ast.NotEq: ast.Eq, ast.In: ast.NotIn, ast.NotIn: ast.In, ast.Is: ast.IsNot,
        ast.IsNot: ast.Is}
_CMP_FLIP = {ast.Lt: ast.Gt, ast.Gt: ast.Lt, ast.LtE: ast.GtE, ast.GtE: ast.LtE}
_BIN = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult,
        ast.FloorDiv: ast.Mult}


@dataclass
class Mutant:
    """One edit: where (the ``index``-th node of a walk, its line), what, and how it fared."""

    module: str
    index: int
    kind: str
    line: int
    before: str
    after: str = ""
    status: str = "pending"
    seconds: float = 0.0
    failed_test: str = ""


def _docstring_nodes(tree: ast.AST) -> set[int]:
    """ids of the string constants that are docstrings (never mutated)."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                out.add(id(body[0].value))
    return out


def _edits(node: ast.AST) -> Iterator[str]:
    """The kinds of edit that apply to ``node``."""
    if isinstance(node, ast.Compare):
        for k, op in enumerate(node.ops):
            if type(op) in _CMP:
                yield f"cmp{k}:swap"
            if type(op) in _CMP_FLIP:
                yield f"cmp{k}:flip"
    elif isinstance(node, ast.BinOp) and type(node.op) in _BIN:
        yield "bin:swap"
    elif isinstance(node, ast.Constant) and type(node.value) is int:
        yield "const:+1"
        yield "const:-1"
    elif isinstance(node, ast.Constant) and type(node.value) is bool:
        yield "bool:flip"
    elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
        yield "not:drop"
    elif isinstance(node, ast.BoolOp):
        yield "boolop:swap"
    elif isinstance(node, (ast.If, ast.While)):
        yield "cond:negate"
    elif isinstance(node, ast.Return) and node.value is not None and not (
            isinstance(node.value, ast.Constant) and node.value.value is None):
        yield "return:none"


def _nodes(tree: ast.AST) -> list[ast.AST]:
    """Every node in a fixed order (the walk's), docstrings left out."""
    skip = _docstring_nodes(tree)
    return [n for n in ast.walk(tree) if id(n) not in skip]


def candidates(module: str, source: str) -> list[Mutant]:
    """Every possible mutant of ``source`` (a module's text)."""
    tree = ast.parse(source)
    lines = source.splitlines()
    out = []
    for i, node in enumerate(_nodes(tree)):
        for kind in _edits(node):
            line = getattr(node, "lineno", 0)
            out.append(Mutant(module, i, kind, line, lines[line - 1].strip() if line else ""))
    return out


def _apply(node: ast.AST, kind: str) -> ast.AST | None:
    """Edit ``node`` in place (or return its replacement)."""
    head, _, how = kind.partition(":")
    if head.startswith("cmp"):
        assert isinstance(node, ast.Compare)
        k = int(head[3:])
        table = _CMP if how == "swap" else _CMP_FLIP
        node.ops[k] = table[type(node.ops[k])]()
    elif head == "bin":
        assert isinstance(node, ast.BinOp)
        node.op = _BIN[type(node.op)]()
    elif head == "const":
        assert isinstance(node, ast.Constant)
        node.value = node.value + (1 if how == "+1" else -1)
    elif head == "bool":
        assert isinstance(node, ast.Constant)
        node.value = not node.value
    elif head == "not":
        assert isinstance(node, ast.UnaryOp)
        return node.operand
    elif head == "boolop":
        assert isinstance(node, ast.BoolOp)
        node.op = ast.Or() if isinstance(node.op, ast.And) else ast.And()
    elif head == "cond":
        assert isinstance(node, (ast.If, ast.While))
        node.test = ast.UnaryOp(ast.Not(), node.test)
    elif head == "return":
        assert isinstance(node, ast.Return)
        node.value = ast.Constant(None)
    return None


def mutate(source: str, m: Mutant) -> str:
    """The source of mutant ``m`` (the whole module unparsed; one node changed)."""
    tree = ast.parse(source)
    target = _nodes(tree)[m.index]
    replacement = _apply(target, m.kind)
    if replacement is not None:  # swap the node for its operand in its parent
        for parent in ast.walk(tree):
            for field, value in ast.iter_fields(parent):
                if value is target:
                    setattr(parent, field, replacement)
                elif isinstance(value, list):
                    for k, item in enumerate(value):
                        if item is target:
                            value[k] = replacement
    ast.fix_missing_locations(tree)
    text = ast.unparse(tree)
    new_lines = text.splitlines()
    m.after = ast.unparse(replacement if replacement is not None else target).splitlines()[0] \
        if new_lines else ""
    return text + "\n"


def _clear_bytecode(path: Path) -> None:
    for pyc in (path.parent / "__pycache__").glob(f"{path.stem}.*.pyc"):
        pyc.unlink(missing_ok=True)


def run_tests(tests: list[str], timeout: float) -> tuple[str, float, str]:
    """(``killed``/``survived``/``timeout``, seconds, first failing test) of one test run."""
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}
    cmd = [sys.executable, "-m", "pytest", "-q", "-x", "-n", "0", "-p", "no:cacheprovider",
           "-m", "not slow", *tests]
    t0 = time.perf_counter()
    try:
        r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired:
        return "timeout", time.perf_counter() - t0, ""
    secs = time.perf_counter() - t0
    if r.returncode == 0:
        return "survived", secs, ""
    failed = next((ln.split()[1] for ln in r.stdout.splitlines() if ln.startswith("FAILED")), "")
    return ("killed" if r.returncode == 1 else f"killed (exit {r.returncode})"), secs, failed


def run_mutant(m: Mutant, source: str, timeout: float) -> None:
    """Write the mutant over its module, run the mapped tests, always restore the original."""
    path = ROOT / m.module
    text = mutate(source, m)
    try:
        path.write_text(text)
        _clear_bytecode(path)
        m.status, m.seconds, m.failed_test = run_tests(TESTS[m.module], timeout)
    finally:
        path.write_text(source)
        _clear_bytecode(path)


def summarise(mutants: list[Mutant]) -> dict[str, dict[str, int]]:
    """Per module: mutants run, killed (a test failed or the run timed out), survived; mutants
    never run (a run stopped early) are left out."""
    summary: dict[str, dict[str, int]] = {}
    for m in mutants:
        if m.status == "pending":
            continue
        s = summary.setdefault(m.module, {"mutants": 0, "killed": 0, "survived": 0})
        s["mutants"] += 1
        s["survived" if m.status == "survived" else "killed"] += 1
    return summary


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-module", type=int, default=32)
    ap.add_argument("--seed", type=int, default=21)
    ap.add_argument("--timeout", type=float, default=240.0)
    ap.add_argument("--modules", default=",".join(TESTS))
    ap.add_argument("--out", default="benchmarks/results/mutation.json")
    ap.add_argument("--rerun-survivors", default=None, metavar="RESULTS")
    args = ap.parse_args()
    out = ROOT / args.out
    if args.rerun_survivors:
        doc = json.loads((ROOT / args.rerun_survivors).read_text())
        mutants = [Mutant(**m) for m in doc["mutants"]]
        todo = [m for m in mutants if m.status == "survived"]
        doc.setdefault("reruns", []).append(
            " ".join(["python", "benchmarks/mutation.py", *sys.argv[1:]]))
    else:
        mutants = []
        for module in args.modules.split(","):
            if module not in TESTS:
                raise SystemExit(f"mutation.py: no tests mapped for {module!r}")
            pool = candidates(module, (ROOT / module).read_text())
            rng = random.Random(f"{args.seed}:{module}")
            chosen = rng.sample(pool, min(args.per_module, len(pool)))
            mutants.extend(sorted(chosen, key=lambda m: (m.line, m.index, m.kind)))
        todo = mutants
        doc = {"command": " ".join(["python", "benchmarks/mutation.py", *sys.argv[1:]]),
               "seed": args.seed, "per_module": args.per_module}
    sources = {m.module: (ROOT / m.module).read_text() for m in todo}
    for module in sorted(sources):  # the unmutated module must pass its tests
        status, secs, failed = run_tests(TESTS[module], args.timeout)
        if status != "survived":
            raise SystemExit(f"mutation.py: the tests of {module} fail unmutated ({failed})")
    t0 = time.perf_counter()
    for m in tqdm(todo, desc="mutants", unit="mutant"):
        run_mutant(m, sources[m.module], args.timeout)
        doc["mutants"] = [asdict(x) for x in mutants]
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(doc, indent=1) + "\n")  # after each mutant: resumable reading
    doc["summary"] = summarise(mutants)
    doc["seconds"] = round(time.perf_counter() - t0, 1)
    out.write_text(json.dumps(doc, indent=1) + "\n")
    for module, s in doc["summary"].items():
        print(f"{module}: {s['killed']} of {s['mutants']} killed")
    for m in mutants:
        if m.status == "survived":
            print(f"  survived {m.module}:{m.line} {m.kind}: {m.before}  ->  {m.after}")


if __name__ == "__main__":
    main()
