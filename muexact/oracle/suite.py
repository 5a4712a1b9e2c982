"""Certified instance suites: seeded grids with their exact answers (``muexact suite``).

An instance's answers are ``feasible``, ``min_cost`` (moves of the cheapest path with ``p_coll <=
p_max``) and ``min_risk`` (the least ``p_coll`` of any legal path), from ``muexact.exact.solvers``;
with ``certify`` the two solutions that prove them (min-cost, min-risk) carry certificates and are
checked with ``muexact.exact.check`` before they are kept. See docs/oracle.md for the budget rule.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from muexact import files, jsonio
from muexact.errors import FormatError, InputError, MuexactError, ParameterError
from muexact.exact.check import check_solution
from muexact.exact.grid import GridProblem
from muexact.exact.gridio import dump_grid, load_grid
from muexact.exact.solution import Solution
from muexact.exact.solvers import solve
from muexact.names import SCENE_KINDS, SUITE_KINDS
from muexact.oracle.instances import random_cnf, random_grid
from muexact.oracle.scene_suite import (
    SceneInstance,
    load_scene_entry,
    make_scene_instance,
    scene_entry,
    write_scene_instance,
)
from muexact.rationals import fraction_to_str
from reductions import reduce_cnf

FORMAT = "muexact-suite/1"
#: the answers file inside a suite folder
ANSWERS = "answers.json"
#: budgets are hundredths when the rule of :func:`budget_for` picks them
STEP = Fraction(1, 100)
#: the largest budget the rule picks: the paper's tests need p_max + 1/100 < 1
TOP = Fraction(98, 100)
#: draws of one instance before the generator gives up on its target (never reached in practice)
MAX_ATTEMPTS = 200


@dataclass(frozen=True)
class Answers:
    """The exact answers of one instance at its ``p_max``."""

    feasible: bool
    min_cost: int | None
    min_risk: Fraction | None


@dataclass(frozen=True)
class SuiteInstance:
    """One instance of a suite: its problem, kind, answers and (when certified) proofs."""

    name: str
    kind: str
    problem: GridProblem
    answers: Answers
    solutions: dict[str, Solution] = field(default_factory=dict, compare=False, repr=False)


def exact_answers(problem: GridProblem, *, certify: bool = False,
                  check: bool = False) -> tuple[Answers, dict[str, Solution]]:
    """Solve ``problem`` for min-cost and min-risk; the answers and the two solutions.

    ``certify`` asks for certificates; ``check`` re-verifies both solutions with the independent
    checker and raises ``AssertionError`` if one does not pass (a solver bug, never bad input).
    """
    sols = {obj: solve(problem, obj, "auto", certify=certify) for obj in ("min-cost", "min-risk")}
    for obj, sol in sols.items():
        if sol.status == "unknown":
            raise AssertionError(f"the exact {obj} solve stopped: {sol.stats.get('stopped')}")
        if check:
            rep = check_solution(problem, sol)
            if not rep.valid:
                bad = [c.claim for c in rep.claims if not c.holds]
                raise AssertionError(f"the {obj} solution does not check: {bad}")
    mc, mr = sols["min-cost"], sols["min-risk"]
    ans = Answers(
        feasible=mc.status == "feasible",
        min_cost=mc.cost if mc.status == "feasible" else None,
        min_risk=mr.p_coll if mr.status == "feasible" else None,
    )
    return ans, sols


#: the budget targets, used in turn: instance ``k`` aims at ``TARGETS[k % 3]``
TARGETS = ("infeasible", "tight", "loose")


def _hundredth_up(x: Fraction) -> Fraction:
    return Fraction(-((-x * 100) // 1), 100)


def budget_for(min_risk: Fraction | None, target: str) -> Fraction | None:
    """The budget rule (see docs/oracle.md): ``tight`` is the hundredth at or above ``min_risk``
    (at least 1/100), ``loose`` the hundredth at or above ``(min_risk + 1) / 2``, ``infeasible``
    the hundredth just below ``min_risk`` (half of it under 1/100); None when the target cannot
    be met in ``(0, 98/100]`` (then the instance is redrawn)."""
    if min_risk is None:
        return None
    if target == "tight":
        p = max(STEP, _hundredth_up(min_risk))
    elif target == "loose":
        p = max(STEP, _hundredth_up((min_risk + 1) / 2))
    elif min_risk == 0:
        return None
    else:
        p = _hundredth_up(min_risk) - STEP
        p = p if p > 0 else min_risk / 2
    return p if p <= TOP else None


def _rng(seed: int, index: int, attempt: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([seed, index, attempt]))


def make_instance(index: int, kind: str, *, seed: int = 0, max_side: int = 8,
                  max_scenarios: int = 12, p_max: Fraction | None = None,
                  certify: bool = False, check: bool = False) -> SuiteInstance | SceneInstance:
    """Instance ``index`` of the suite of ``seed`` (a pure function of its arguments).

    Without ``p_max`` the instance aims at ``TARGETS[index % 3]``; an attempt that cannot meet it
    is redrawn from the next sub-seed ``(seed, index, attempt)``. A reduced instance keeps the
    reduction's own budget (feasible iff its formula is satisfiable, and then ``min_risk`` equals
    ``p_max``): its formula is redrawn until it is satisfiable or not as the target asks.
    """
    if kind in SCENE_KINDS:  # a continuous instance (muexact.oracle.scene_suite)
        return make_scene_instance(index, kind, seed=seed)
    if kind not in SUITE_KINDS:
        raise ParameterError("kinds", f"unknown kind {kind!r}; choose from "
                                      f"{', '.join(SUITE_KINDS + SCENE_KINDS)}")
    target = TARGETS[index % 3]
    want = target != "infeasible"
    for attempt in range(MAX_ATTEMPTS):
        rng = _rng(seed, index, attempt)
        if kind == "random":
            prob = random_grid(rng, max_side, max_scenarios)
            risk = solve(prob, "min-risk", "auto", certify=False)  # places the budget
            if risk.status != "feasible":
                continue  # no legal path at all
            budget = p_max if p_max is not None else budget_for(risk.p_coll, target)
            if budget is None:
                continue
        else:
            nv = min(int(rng.integers(3, 6)), max(1, max_scenarios // 2))
            prob = reduce_cnf(random_cnf(rng, nv))
            budget = p_max
            if budget is None and (solve(prob, "feasible", "auto", certify=False).status
                                   == "feasible") != want:
                continue
        name = f"{index:04d}-{kind}"
        extra = dict(prob.extra)
        extra["name"] = f"muexact suite seed {seed}, instance {index} ({kind}, attempt {attempt})"
        prob = dataclasses.replace(prob, p_max=prob.p_max if budget is None else budget,
                                   extra=extra)
        ans, sols = exact_answers(prob, certify=certify, check=check)
        return SuiteInstance(name, kind, prob, ans, sols)
    raise AssertionError(f"instance {index} ({kind}): no draw met its target")  # pragma: no cover


def kind_of(index: int, kinds: Sequence[str]) -> str:
    """The kind of instance ``index``: kinds in turn, in blocks of the three targets."""
    return kinds[(index // 3) % len(kinds)]


def generate(count: int, *, seed: int = 0, kinds: Sequence[str] = SUITE_KINDS,
             max_side: int = 8, max_scenarios: int = 12, p_max: Fraction | None = None,
             certify: bool = False, check: bool = False,
             progress: Callable[[], None] | None = None) -> list[SuiteInstance | SceneInstance]:
    """``count`` instances; instance ``k`` has kind ``kinds[(k // 3) % len(kinds)]`` and target
    ``TARGETS[k % 3]`` (so each kind gets every target, and a third or more are infeasible)."""
    check_settings(count, seed, kinds, max_side, max_scenarios, p_max)
    out: list[SuiteInstance | SceneInstance] = []
    for k in range(count):
        out.append(make_instance(k, kind_of(k, kinds), seed=seed, max_side=max_side,
                                 max_scenarios=max_scenarios, p_max=p_max, certify=certify,
                                 check=check))
        if progress is not None:
            progress()
    return out


#: most instances, grid side and scenarios per map a suite may ask for: beyond, one instance's
#: exact answers (2^k worlds) or the suite's count would run for hours (docs/oracle.md)
MAX_COUNT = 10_000
MAX_SIDE_LIMIT = 64
MAX_SCENARIOS_LIMIT = 24


def check_settings(count: int, seed: int, kinds: Sequence[str], max_side: int,
                    max_scenarios: int, p_max: Fraction | None) -> None:
    """Refuse settings out of range in one line, before any instance is made."""
    if count < 1:
        raise ParameterError("--count", f"must be at least 1, got {count}")
    if count > MAX_COUNT:
        raise ParameterError("--count", f"{count} is above the limit of {MAX_COUNT}")
    if max_side > MAX_SIDE_LIMIT:
        raise ParameterError("--max-side", f"{max_side} is above the limit of {MAX_SIDE_LIMIT}")
    if max_scenarios > MAX_SCENARIOS_LIMIT:
        raise ParameterError("--max-scenarios", f"{max_scenarios} is above the limit of "
                                                f"{MAX_SCENARIOS_LIMIT}")
    if seed < 0:
        raise ParameterError("--seed", f"must be a non-negative integer, got {seed}")
    if not kinds:
        raise ParameterError("--kinds", "name at least one kind")
    for k in kinds:
        if k not in SUITE_KINDS + SCENE_KINDS:
            raise ParameterError("--kinds", f"unknown kind {k!r}; choose from "
                                            f"{', '.join(SUITE_KINDS + SCENE_KINDS)}")
    if any(k in SCENE_KINDS for k in kinds) and any(k in SUITE_KINDS for k in kinds):
        raise ParameterError("--kinds", "grid kinds (random, reduced) and scene kinds "
                                        "(scene-reduced, scene-paper) make separate suites: a "
                                        "planner plans on one or the other")
    if any(k in SCENE_KINDS for k in kinds) and p_max is not None:
        raise ParameterError("--p-max", "a scene suite keeps each instance's own budget (the "
                                        "reduction's, the paper's)")
    if max_side < 3:
        raise ParameterError("--max-side", f"must be at least 3, got {max_side}")
    if max_scenarios < 2:
        raise ParameterError("--max-scenarios", f"must be at least 2, got {max_scenarios}")
    if p_max is not None and not 0 <= p_max <= 1:
        raise ParameterError("--p-max", f"must lie in [0, 1], got {fraction_to_str(p_max)}")


def _frac(x: Fraction | None) -> str | None:
    return None if x is None else fraction_to_str(x)


def entry(inst: SuiteInstance | SceneInstance) -> dict[str, Any]:
    """The ``answers.json`` entry of an instance (see docs/oracle.md)."""
    if isinstance(inst, SceneInstance):
        return scene_entry(inst)
    return {
        "name": inst.name,
        "file": f"{inst.name}.json",
        "kind": inst.kind,
        "p_max": fraction_to_str(inst.problem.p_max),
        "feasible": inst.answers.feasible,
        "min_cost": inst.answers.min_cost,
        "min_risk": _frac(inst.answers.min_risk),
        "solutions": {obj: f"{inst.name}.{obj}.json" for obj in sorted(inst.solutions)},
    }


def prepare_folder(out: str | os.PathLike[str], force: bool) -> Path:
    """The suite's folder, by the rule of every output folder (:func:`muexact.files.output_folder`):
    a user's non-empty folder is refused unless ``force``; a missing one is created."""
    return Path(files.output_folder(out, "suite", force=force))


def write_instance(folder: Path, inst: SuiteInstance | SceneInstance) -> None:
    """Write an instance file and its solution files into ``folder``."""
    if isinstance(inst, SceneInstance):
        write_scene_instance(folder, inst)
        return
    dump_grid(inst.problem, folder / f"{inst.name}.json")
    for obj, sol in inst.solutions.items():
        jsonio.write_text(folder / f"{inst.name}.{obj}.json",
                          jsonio.dumps(sol.to_json()))


def answers_document(instances: Sequence[SuiteInstance | SceneInstance],
                     generator: dict[str, Any] | None = None) -> dict[str, Any]:
    """The ``muexact-suite/1`` document."""
    doc: dict[str, Any] = {"format": FORMAT}
    if generator is not None:
        doc["generator"] = generator
    doc["instances"] = [entry(i) for i in instances]
    return doc


def suite_files(folder: str | os.PathLike[str]) -> list[Path]:
    """The files :func:`load_suite` reads in ``folder`` (``answers.json`` and every instance file
    it names), for a command to protect from its own output; whatever cannot be listed is left
    to :func:`load_suite` to refuse."""
    root = Path(folder)
    out = [root / ANSWERS]
    try:
        doc = jsonio.read_json(root / ANSWERS)
    except (MuexactError, OSError):
        return out
    entries = doc.get("instances") if isinstance(doc, dict) else None
    for e in entries if isinstance(entries, list) else []:
        for key in ("file", "witness"):
            file = e.get(key) if isinstance(e, dict) else None
            if isinstance(file, str) and not Path(file).is_absolute():
                out.append(root / file)
    return out


def load_suite(folder: str | os.PathLike[str]) -> list[SuiteInstance | SceneInstance]:
    """Read a suite folder: every instance with the answers ``answers.json`` states."""
    root = Path(files.input_folder(folder))
    doc = jsonio.read_json(root / ANSWERS)
    where = str(root / ANSWERS)
    obj = jsonio.expect_object(doc, where)
    if obj.get("format") != FORMAT:
        raise FormatError(f"{where}: /format", f"expected \"{FORMAT}\", got "
                                               f"{jsonio.show(obj.get('format'))}")
    out: list[SuiteInstance | SceneInstance] = []
    for k, e in enumerate(jsonio.expect_array(obj.get("instances"), f"{where}: /instances")):
        at = f"{where}: /instances/{k}"
        e = jsonio.expect_object(e, at)
        for key in ("file", "feasible", "min_cost", "min_risk"):
            if key not in e:
                raise InputError(f"{at}/{key}", "missing required field")
        file = e["file"]
        if not isinstance(file, str) or Path(file).is_absolute() or ".." in Path(file).parts:
            raise InputError(f"{at}/file", "must be a path inside the suite folder")
        if isinstance(e.get("kind"), str) and e["kind"] in SCENE_KINDS:
            out.append(load_scene_entry(root, e, at))
            continue
        jsonio.boolean(e["feasible"], f"{at}/feasible")
        mc = None if e["min_cost"] is None else jsonio.integer(e["min_cost"], f"{at}/min_cost")
        mr = None if e["min_risk"] is None else jsonio.probability(e["min_risk"], f"{at}/min_risk")
        prob = load_grid(root / file)
        given_name, given_kind = e.get("name"), e.get("kind")
        name = given_name if isinstance(given_name, str) else Path(file).stem
        kind = given_kind if isinstance(given_kind, str) else "unknown"
        out.append(SuiteInstance(name, kind, prob, Answers(e["feasible"], mc, mr)))
    return out
