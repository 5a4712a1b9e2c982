"""``check_planner``: run a planner on instances with exact answers and judge it (docs/oracle.md).

Per run the returned path is replayed (``muexact.exact.grid.evaluate_path``) and its exact
``p_coll`` compared with ``p_max``; on a scene instance it is judged by
:func:`muexact.oracle.scene_check.judge_path` (legal motions, start, goal, certified ``p_coll``).
The verdict fails on an illegal path, a false infeasibility claim, a failed run, a violation rate
whose exact Clopper-Pearson lower bound exceeds the declared tolerance, or (only when asked) a
success rate whose upper bound is below the required one.
"""

from __future__ import annotations

import pickle
import statistics
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from muexact.errors import ParameterError
from muexact.exact.grid import GridProblem, evaluate_path
from muexact.exact.gridio import dump_grid, loads_grid
from muexact.names import VERDICTS
from muexact.oracle import stats
from muexact.oracle.runner import RunOutcome, invoke, load_planner
from muexact.oracle.scene_check import scene_row_fields
from muexact.oracle.scene_suite import SceneInstance
from muexact.oracle.suite import Answers, SuiteInstance, exact_answers
from muexact.planning.scenes.scene import Scene
from muexact.planning.scenes.sceneio import dump_scene, loads_scene
from muexact.rationals import fraction_to_str

FORMAT = "muexact-oracle/1"
#: answers computed for instances given without them, keyed by the instance's JSON text
_ANSWERS: dict[str, Answers] = {}
_CACHE_LIMIT = 4096


def answers_of(problem: GridProblem) -> Answers:
    """The exact answers of ``problem`` (computed once per distinct instance, then cached)."""
    key = dump_grid(problem)
    ans = _ANSWERS.get(key)
    if ans is None:
        if len(_ANSWERS) >= _CACHE_LIMIT:
            _ANSWERS.clear()
        ans = _ANSWERS[key] = exact_answers(problem)[0]
    return ans


def run_seed(seed: int, instance: int, run: int) -> int:
    """The seed of run ``run`` on instance ``instance``: ``SeedSequence([seed, instance, run])``'s
    first 32-bit word."""
    return int(np.random.SeedSequence([seed, instance, run]).generate_state(1)[0])


@dataclass(frozen=True)
class InstanceRow:
    """Per instance: the exact answers and what the planner's runs did."""

    name: str
    p_max: Fraction
    feasible: bool
    min_cost: int | None
    min_risk: Fraction | None
    runs: int
    paths: int
    violations: int
    illegal: int
    misses: int
    false_infeasible: int
    failed: int
    risks: tuple[Fraction, ...]
    cost_ratios: tuple[Fraction, ...]
    reasons: tuple[str, ...]
    seconds: float
    #: legal paths whose certified interval holds p_max (scene instances only)
    undecided: int = 0
    #: whether ``feasible`` is known (False for the paper's problems: misses not judged)
    known: bool = True

    def to_json(self) -> dict[str, Any]:
        """The row as JSON (fractions as strings; ``feasible`` null when not known)."""
        return {
            "name": self.name, "p_max": fraction_to_str(self.p_max),
            "feasible": self.feasible if self.known else None, "undecided": self.undecided,
            "min_cost": self.min_cost,
            "min_risk": None if self.min_risk is None else fraction_to_str(self.min_risk),
            "runs": self.runs, "paths": self.paths, "violations": self.violations,
            "illegal": self.illegal, "misses": self.misses,
            "false_infeasible": self.false_infeasible, "failed": self.failed,
            "risks": [fraction_to_str(r) for r in self.risks],
            "cost_ratios": [fraction_to_str(r) for r in self.cost_ratios],
            "reasons": list(self.reasons), "seconds": round(self.seconds, 6),
        }


@dataclass(frozen=True)
class OracleReport:
    """The oracle's judgement: counts, rates with their bounds, rows, verdict and reasons."""

    verdict: str
    reasons: tuple[str, ...]
    runs: int
    paths: int
    violations: int
    violation_rate: float
    violation_lower: float
    max_violation_rate: Fraction
    feasible_runs: int
    successes: int
    success_rate: float | None
    success_upper: float | None
    min_success_rate: Fraction | None
    confidence: Fraction
    illegal: int
    false_infeasible: int
    failed: int
    misses: int
    cost_ratio_median: float | None
    risk_gap_median: float | None
    seconds_median: float | None
    rows: tuple[InstanceRow, ...]
    #: legal paths on scenes whose certified interval holds p_max (neither safe nor unsafe)
    undecided: int = 0

    @property
    def passed(self) -> bool:
        """True when the verdict is ``pass``."""
        return self.verdict == VERDICTS[0]

    def to_json(self) -> dict[str, Any]:
        """The ``muexact-oracle/1`` report document (see docs/oracle.md)."""
        return {
            "format": FORMAT, "verdict": self.verdict, "reasons": list(self.reasons),
            "runs": self.runs, "paths": self.paths, "violations": self.violations,
            "violation_rate": self.violation_rate, "violation_lower": self.violation_lower,
            "max_violation_rate": fraction_to_str(self.max_violation_rate),
            "feasible_runs": self.feasible_runs, "successes": self.successes,
            "success_rate": self.success_rate, "success_upper": self.success_upper,
            "min_success_rate": None if self.min_success_rate is None
            else fraction_to_str(self.min_success_rate),
            "confidence": fraction_to_str(self.confidence),
            "illegal": self.illegal, "false_infeasible": self.false_infeasible,
            "failed": self.failed, "misses": self.misses,
            "cost_ratio_median": self.cost_ratio_median,
            "risk_gap_median": self.risk_gap_median, "seconds_median": self.seconds_median,
            "instances": [r.to_json() for r in self.rows], "undecided": self.undecided,
            # every rate names its denominator (issue 21, item 14)
            "legal_paths": self.paths - self.illegal, "violation_rate_of": "legal_paths",
            "success_rate_of": "feasible_runs",
            "miss_rate": self.misses / self.feasible_runs if self.feasible_runs else None,
            "miss_rate_of": "feasible_runs",
        }

    def summary(self) -> str:
        """A few readable lines: the verdict, the counts, the reasons."""
        legal = self.paths - self.illegal
        lines = [
            f"verdict: {self.verdict.upper()} ({len(self.rows)} instances, {self.runs} runs)",
            f"paths: {self.paths} returned, {legal} legal; {self.violations} of the {legal} "
            f"legal paths violate p_max (rate {self.violation_rate:.4f} of legal paths, "
            f"{_pct(self.confidence)} lower bound {self.violation_lower:.4f}, tolerance "
            f"{fraction_to_str(self.max_violation_rate)})",
            f"feasible runs: {self.feasible_runs}, {self.successes} found a legal path within "
            "p_max" + ("" if self.success_rate is None else
                       f" (rate {self.success_rate:.4f} of feasible runs, upper bound "
                       f"{self.success_upper:.4f})")
            + f"; misses {self.misses} of {self.feasible_runs} feasible runs (no path or a "
            "failed run)",
            f"illegal paths {self.illegal} of {self.paths} returned, false infeasibility claims "
            f"{self.false_infeasible}, failed runs {self.failed} of {self.runs} runs",
        ]
        if self.undecided:
            lines.append(f"undecided: {self.undecided} legal paths whose certified p_coll "
                         "interval holds p_max (neither certified safe nor unsafe)")
        if self.cost_ratio_median is not None:
            lines.append(f"cost / min_cost: median {self.cost_ratio_median:.4f}")
        if self.risk_gap_median is not None:
            lines.append(f"p_coll - min_risk: median {self.risk_gap_median:.4f}")
        if self.seconds_median is not None:
            lines.append(f"time per run: median {self.seconds_median:.4f} s")
        lines += [f"reason: {r}" for r in self.reasons]
        return "\n".join(lines)


def _pct(c: Fraction) -> str:
    return f"{float(c) * 100:g}%"


def _as_instances(instances: Iterable[Any]) -> list[SuiteInstance | SceneInstance]:
    out: list[SuiteInstance | SceneInstance] = []
    for k, item in enumerate(instances):
        if isinstance(item, (SuiteInstance, SceneInstance)):
            out.append(item)
        elif isinstance(item, Scene):
            if item.p_max is None:
                raise ParameterError("instances", f"item {k}: the scene has no p_max")
            out.append(SceneInstance(item.name or f"instance {k}", "given", item, None))
        elif isinstance(item, GridProblem):
            name = item.extra.get("name") if isinstance(item.extra.get("name"), str) else None
            out.append(SuiteInstance(name or f"instance {k}", "given", item, answers_of(item)))
        else:
            raise ParameterError("instances", f"item {k} is a {type(item).__name__}, not a "
                                              "GridProblem, Scene, SuiteInstance or "
                                              "SceneInstance")
    if not out:
        raise ParameterError("instances", "no instances to check the planner on")
    return out


def _dump(problem: Any) -> str:
    return dump_scene(problem) if isinstance(problem, Scene) else dump_grid(problem)


def _worker(spec: Any, text: str, p_max: Fraction, seed: int, scene: bool = False) -> RunOutcome:
    plan = load_planner(spec) if isinstance(spec, str) else spec
    return invoke(plan, loads_scene(text) if scene else loads_grid(text), p_max, seed)


def _budget(inst: SuiteInstance | SceneInstance) -> Fraction:
    """The instance's ``p_max`` (a scene instance without one is refused when it is read)."""
    p_max = inst.problem.p_max
    if p_max is None:
        raise ParameterError("instances", f"{inst.name}: the scene has no p_max")
    return p_max


def _outcomes(plan: Any, insts: Sequence[SuiteInstance | SceneInstance], runs: int, seed: int,
              workers: int, progress: Any) -> list[list[RunOutcome]]:
    tasks = [(i, r) for i in range(len(insts)) for r in range(runs)]
    out: list[list[RunOutcome]] = [[] for _ in insts]
    if workers <= 1:
        fn = load_planner(plan) if isinstance(plan, str) else plan
        for i, r in tasks:
            p = insts[i].problem
            out[i].append(invoke(fn, p, _budget(insts[i]), run_seed(seed, i, r)))
            if progress is not None:
                progress()
        return out
    try:
        pickle.dumps(plan)
    except Exception:  # a lambda, a closure, a local function...
        raise ParameterError("workers", "the planner cannot be sent to worker processes; pass "
                                        "it as \"MODULE:FUNC\" text") from None
    texts = [_dump(x.problem) for x in insts]
    with ProcessPoolExecutor(max_workers=workers) as ex:
        futs = [ex.submit(_worker, plan, texts[i], _budget(insts[i]), run_seed(seed, i, r),
                          isinstance(insts[i], SceneInstance))
                for i, r in tasks]
        for (i, _r), f in zip(tasks, futs, strict=True):
            try:
                res = f.result()
            except Exception as exc:  # a worker that died is a failed run
                res = RunOutcome("failed", None, f"worker failed: {type(exc).__name__}: {exc}")
            out[i].append(res)
            if progress is not None:
                progress()
    return out


def _row(inst: SuiteInstance, outcomes: list[RunOutcome]) -> InstanceRow:
    p, ans = inst.problem, inst.answers
    paths = violations = illegal = misses = false_inf = failed = 0
    risks: list[Fraction] = []
    ratios: list[Fraction] = []
    reasons: list[str] = []
    for r, o in enumerate(outcomes):
        if o.outcome == "path":
            paths += 1
            ev = evaluate_path(p, o.path)
            if not ev.legal or ev.p_coll is None or ev.cost is None:
                illegal += 1
                reasons.append(f"run {r}: illegal path: {ev.reason}")
                continue
            risks.append(ev.p_coll)
            if ev.p_coll > p.p_max:
                violations += 1
            if ans.min_cost:
                ratios.append(Fraction(ev.cost, ans.min_cost))
            within = ev.p_coll <= p.p_max
            if (within and not ans.feasible) or (within and ans.min_cost is not None
                                                 and ev.cost < ans.min_cost) or (
                    ans.min_risk is not None and ev.p_coll < ans.min_risk):
                reasons.append(f"run {r}: a path ({ev.cost} moves, p_coll "
                               f"{fraction_to_str(ev.p_coll)}) contradicts the exact answers")
        elif o.outcome == "infeasible":
            if ans.feasible:
                false_inf += 1
                reasons.append(f"run {r}: claims infeasible; a path with p_coll <= p_max exists")
        elif o.outcome == "failed":
            failed += 1
            reasons.append(f"run {r}: failed: {o.reason}")
            misses += ans.feasible
        elif ans.feasible:
            misses += 1
    return InstanceRow(
        inst.name, p.p_max, ans.feasible, ans.min_cost, ans.min_risk, len(outcomes), paths,
        violations, illegal, misses, false_inf, failed, tuple(risks), tuple(ratios),
        tuple(reasons), sum(o.seconds for o in outcomes),
    )


def _scene_row(inst: SceneInstance, outcomes: list[RunOutcome], seeds: list[int],
               conf: Fraction) -> InstanceRow:
    return InstanceRow(**scene_row_fields(inst, outcomes, seeds, conf))


def check_planner(plan: Any, instances: Iterable[Any], *, runs: int = 4,
                  max_violation_rate: Any = 0, min_success_rate: Any = None,
                  confidence: Any = Fraction(99, 100), seed: int = 0, workers: int = 1,
                  progress: Any = None) -> OracleReport:
    """Run ``plan`` ``runs`` times per instance and judge it against the exact answers.

    ``plan`` is ``plan(problem, p_max, seed) -> path | None`` (a path is a list of ``[x, y]``
    anchors; a :class:`~muexact.exact.solution.Solution` is accepted too), a
    :class:`~muexact.oracle.runner.CommandPlanner`, or a ``"MODULE:FUNC"`` text (needed for
    ``workers > 1`` with a function defined in ``__main__``). ``instances`` are
    ``GridProblem`` (answers computed and cached) or :class:`SuiteInstance` (answers given),
    or continuous: :class:`~muexact.oracle.scene_suite.SceneInstance` (or a ``Scene`` with its
    ``p_max``, feasibility unknown), on which ``plan(scene, p_max, seed)`` returns poses
    ``[x, y, theta]`` or None and each path is judged by
    :func:`~muexact.oracle.scene_check.judge_path`.
    Rates and ``confidence`` are exact (Fraction, int, or a text / float read as a decimal).
    ``progress``, when given, is called once after each run (e.g. a tqdm bar's ``update``).
    """
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise ParameterError("runs", f"must be a positive integer, got {runs!r}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError("workers", f"must be a positive integer, got {workers!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ParameterError("seed", f"must be a non-negative integer, got {seed!r}")
    tol = stats.check_rate(max_violation_rate, "max_violation_rate")
    need = None if min_success_rate is None else stats.check_rate(min_success_rate,
                                                                   "min_success_rate")
    conf = stats.check_confidence(confidence)
    insts = _as_instances(instances)
    outcomes = _outcomes(plan, insts, runs, seed, workers, progress)
    rows = tuple(_scene_row(x, o, [run_seed(seed, i, r) for r in range(len(o))], conf)
                 if isinstance(x, SceneInstance) else _row(x, o)
                 for i, (x, o) in enumerate(zip(insts, outcomes, strict=True)))
    return judge(rows, tol, need, conf, [o.seconds for os_ in outcomes for o in os_])


def judge(rows: Sequence[InstanceRow], tol: Fraction, need: Fraction | None, conf: Fraction,
          seconds: Sequence[float] = ()) -> OracleReport:
    """The verdict over the rows (see the module docstring)."""
    n_runs = sum(r.runs for r in rows)
    legal = sum(r.paths - r.illegal for r in rows)
    viol = sum(r.violations for r in rows)
    illegal = sum(r.illegal for r in rows)
    false_inf = sum(r.false_infeasible for r in rows)
    failed = sum(r.failed for r in rows)
    misses = sum(r.misses for r in rows)
    f_runs = sum(r.runs for r in rows if r.feasible)
    succ = sum(r.paths - r.illegal - r.violations for r in rows if r.feasible)
    undecided = sum(r.undecided for r in rows)
    reasons = []
    if illegal:
        first = next(f"{r.name}: {x}" for r in rows for x in r.reasons if "illegal" in x)
        reasons.append(f"{illegal} illegal path(s), e.g. {first}")
    if false_inf:
        first = next(r.name for r in rows if r.false_infeasible)
        reasons.append(f"{false_inf} false infeasibility claim(s), e.g. on {first}")
    if failed:
        first = next(f"{r.name}: {x}" for r in rows for x in r.reasons if "failed" in x)
        reasons.append(f"{failed} failed run(s), e.g. {first}")
    wrong = [f"{r.name}: {x}" for r in rows for x in r.reasons if "contradicts" in x]
    if wrong:
        reasons.append(f"{len(wrong)} path(s) contradict the stated exact answers (wrong "
                       f"answers?), e.g. {wrong[0]}")
    if stats.lower_bound_exceeds(viol, legal, tol, conf):
        worst = max(rows, key=lambda r: r.violations)
        reasons.append(f"{viol} of {legal} returned paths exceed p_max: the {_pct(conf)} lower "
                       f"bound of the violation rate, {stats.cp_lower(viol, legal, conf):.4f}, "
                       f"is above the tolerance {fraction_to_str(tol)} (most on {worst.name}: "
                       f"{worst.violations} of {worst.runs} runs)")
    s_rate = s_upper = None
    if f_runs:
        s_rate, s_upper = succ / f_runs, stats.cp_upper(succ, f_runs, conf)
    if need is not None and f_runs and stats.upper_bound_below(succ, f_runs, need, conf):
        reasons.append(f"{succ} of {f_runs} runs on feasible instances found a path within "
                       f"p_max: the {_pct(conf)} upper bound of the success rate, "
                       f"{s_upper:.4f}, is below the required {fraction_to_str(need)}")
    ratios = [float(x) for r in rows for x in r.cost_ratios]
    gaps = [float(x - r.min_risk) for r in rows if r.min_risk is not None for x in r.risks]
    return OracleReport(
        verdict=VERDICTS[1] if reasons else VERDICTS[0], reasons=tuple(reasons), runs=n_runs,
        paths=legal + illegal, violations=viol, violation_rate=viol / legal if legal else 0.0,
        violation_lower=stats.cp_lower(viol, legal, conf) if legal else 0.0,
        max_violation_rate=tol, feasible_runs=f_runs, successes=succ, success_rate=s_rate,
        success_upper=s_upper, min_success_rate=need, confidence=conf, illegal=illegal,
        false_infeasible=false_inf, failed=failed, misses=misses,
        cost_ratio_median=statistics.median(ratios) if ratios else None,
        risk_gap_median=statistics.median(gaps) if gaps else None,
        seconds_median=statistics.median(seconds) if seconds else None, rows=tuple(rows),
        undecided=undecided,
    )


def assert_planner_ok(plan: Any, instances: Iterable[Any], **options: Any) -> OracleReport:
    """:func:`check_planner`, raising ``AssertionError`` with the summary when it fails."""
    report = check_planner(plan, instances, **options)
    if not report.passed:
        raise AssertionError("the oracle rejects the planner\n" + report.summary())
    return report
