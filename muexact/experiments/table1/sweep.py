"""The Table I sweep as a list of independent, seeded plans, run resumably on processes or Dask.

:class:`SweepSpec` turns the arguments of ``muexact bench table1`` into the cells of the paper's
protocol (``paper_scenarios.json``: BL only at the ``p_max`` the paper used for it, a fresh pool
of 1000 worlds per instance, 5000 iterations, the paper's test settings) and each cell into its
instances. Every plan's seed is a hash of its identity (base seed, problem, planner, test,
guarantee, ``p_max``, mode, instance), so a plan gives the same result whatever else is in the
sweep, whichever executor runs it and however many workers there are: only the timings differ.

:func:`run_sweep` writes into its folder only: ``manifest.json`` (the arguments; a rerun with
others is refused) and ``runs.csv``, one row appended and flushed per finished plan, so a kill
loses only the plans in flight and a rerun does just what is missing. The executors (local
processes, ``dask.distributed``) live in :mod:`muexact.experiments.table1.sweep_exec`.

Example::

    spec = SweepSpec(instances=2, problems=("MG-SU",), planners=("rrt",), tests=("sprt",))
    len(spec.plans())  # 2 instances at each of the three p_max
"""

from __future__ import annotations

import csv
import hashlib
import io
import os
from collections.abc import Iterable
from dataclasses import asdict, dataclass, replace
from fractions import Fraction
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from muexact import files, jsonio
from muexact.errors import FormatError, InputError, ParameterError
from muexact.experiments.table1.names import SWEEP_PLANNERS, SWEEP_PRESETS, SWEEP_TESTS
from muexact.names import BUILTIN_PROBLEMS, GUARANTEES, HASTAR_RULES, MODES, RRT_EXPANSIONS
from muexact.planning.registry import BUILTIN
from muexact.rationals import fraction_to_str, parse_rational

__all__ = ["SweepSpec", "PlanSpec", "RUN_COLUMNS", "KEY_COLUMNS", "TIMING_COLUMNS",
           "plan_seed", "run_plan", "warm_up", "RunsFile", "prepare", "protocol",
           "MANIFEST_FORMAT"]

MANIFEST_FORMAT = "muexact-table1-sweep/1"
#: what identifies a plan (a row of ``runs.csv``)
KEY_COLUMNS = ("problem", "planner", "test", "guarantee", "p_max", "mode", "instance")
#: the columns that differ from run to run (everything else is fixed by the seed)
TIMING_COLUMNS = ("time_s", "setup_s", "certify_s", "gate_s")
RUN_COLUMNS = KEY_COLUMNS + (
    "seed", "solved", "certified_safe", "certified_unsafe", "iterations", "checks",
    "memo_misses", "tests", "samples", "nodes", "cost", "p_coll_lower", "p_coll_upper",
    "p_coll_estimate", "p_coll_mc", "time_s", "setup_s", "certify_s", "gate_tries", "gate_s")
#: the preset ``paper``: the paper's two tests as it ran them, the designed test certified
PAPER_PAIRS = (("sprt", "none"), ("ztest", "none"), ("designed", "certified"))


@lru_cache(maxsize=1)
def protocol() -> dict[str, Any]:
    """The ``protocol`` object of the shipped ``paper_scenarios.json`` (numbers as Fractions)."""
    text = resources.files("muexact.planning").joinpath("data/paper_scenarios.json").read_text(
        encoding="utf-8")
    return jsonio.expect_object(jsonio.loads(text, what="paper_scenarios.json")["protocol"],
                                "/protocol")


def spell_p_max(value: Fraction) -> str:
    """``p_max`` as the anchor file spells it (``0.1``), or exactly as ``a/b`` when not decimal."""
    for p in protocol()["p_max"]:
        if Fraction(str(p)) == value:
            return str(p)
    return fraction_to_str(value)


@dataclass(frozen=True)
class PlanSpec:
    """One plan of the sweep: a cell of the table, an instance number and its derived seed."""

    problem: str
    planner: str
    test: str
    guarantee: str
    p_max: str
    mode: str
    instance: int
    seed: int
    rrt_expand: str = "one"
    hastar_rules: str = "muexact"
    primitive_duration: str = ""

    def key(self) -> tuple[str, ...]:
        """The identity of the plan as the strings of its ``runs.csv`` row."""
        return (self.problem, self.planner, self.test, self.guarantee, self.p_max, self.mode,
                str(self.instance))


def plan_seed(base: int, problem: str, planner: str, test: str, guarantee: str, p_max: str,
              mode: str, instance: int) -> int:
    """A 63-bit seed from a plan's identity (SHA-256): independent of the rest of the sweep."""
    ident = f"muexact-table1|{base}|{problem}|{planner}|{test}|{guarantee}|{p_max}|{mode}|" \
            f"{instance}"
    return int.from_bytes(hashlib.sha256(ident.encode()).digest()[:8], "little") >> 1


def _choices(values: Iterable[str], allowed: Iterable[str], flag: str) -> tuple[str, ...]:
    values, allowed = tuple(values), tuple(allowed)
    if not values:
        raise ParameterError(flag, "needs at least one value")
    for v in values:
        if v not in allowed:
            raise ParameterError(flag, f"unknown value {v!r}; choose from {', '.join(allowed)}")
    if len(set(values)) != len(values):
        raise ParameterError(flag, "names a value twice")
    return values


def _planner_specs(planners: Iterable[str]) -> None:
    """``--planners``: sweep planners, or any planner spec (``MODULE:FUNC``, ``FILE.py:FUNC``,
    ``ompl:NAME``, an entry point), each resolved now so a bad one is refused before any run;
    a built-in that is not a sweep planner (``greedy``) stays refused."""
    from muexact.planning.planner_spec import resolve_planner, spec_kind

    values = _choices(planners, planners, "--planners")
    for v in values:
        if v not in SWEEP_PLANNERS and spec_kind(v) == "name":  # greedy: not a sweep's
            raise ParameterError("--planners", f"unknown value {v!r}; choose from "
                                               f"{', '.join(SWEEP_PLANNERS)} or a planner spec "
                                               "(ompl:NAME, MODULE:FUNC, FILE.py:FUNC, an entry "
                                               "point)")
        if v not in SWEEP_PLANNERS:
            try:
                resolve_planner(v)
            except ParameterError as exc:
                raise ParameterError("--planners", exc.problem) from None


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep plans: the cells (cross product of the lists, or the ``paper`` preset's
    test/guarantee pairs filtered by them) and ``instances`` plans per cell.

    ``p_max`` entries are decimal or ``a/b`` texts, read exactly; BL runs only at the protocol's
    ``p_max_used_for_BL``. ``rrt_expand`` is the built-in RRT's ``expand`` option,
    ``hastar_rules`` Hybrid A*'s ``rules``, ``primitive_duration`` the seconds a primitive drives
    (empty: the scene's own); they are in the manifest, not in the plans' seeds, so every
    variant of one instance plans against the same worlds. With the ``paper`` preset they apply
    to the paper's cells (SPRT, z-test); the designed test's cells, muexact's own row, run
    muexact's planners with their defaults.
    """

    instances: int = 200
    problems: tuple[str, ...] = BUILTIN_PROBLEMS
    planners: tuple[str, ...] = SWEEP_PLANNERS[:2]
    tests: tuple[str, ...] = ("sprt", "ztest")
    guarantees: tuple[str, ...] = ("none",)
    p_max: tuple[str, ...] = ("0.01", "0.1", "0.25")
    preset: str = "none"
    mode: str = "endpoints"
    seed: int = 0
    rrt_expand: str = "one"
    hastar_rules: str = "muexact"
    primitive_duration: str = ""

    def __post_init__(self) -> None:
        if isinstance(self.instances, bool) or not isinstance(self.instances, int) \
                or self.instances < 1:
            raise ParameterError("--instances", f"must be a positive integer, got "
                                                f"{self.instances!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ParameterError("--seed", f"must be a non-negative integer, got {self.seed!r}")
        _choices(self.problems, BUILTIN_PROBLEMS, "--problems")
        _planner_specs(self.planners)
        _choices(self.tests, SWEEP_TESTS, "--tests")
        _choices(self.guarantees, GUARANTEES, "--guarantee")
        _choices((self.preset,), SWEEP_PRESETS, "--preset")
        _choices((self.mode,), MODES, "--mode")
        _choices((self.rrt_expand,), RRT_EXPANSIONS, "--rrt-expand")
        _choices((self.hastar_rules,), HASTAR_RULES, "--hastar-rules")
        if self.primitive_duration:
            object.__setattr__(self, "primitive_duration",
                               fraction_to_str(_duration(self.primitive_duration)))
        spelled = tuple(spell_p_max(_p_max(p)) for p in self.p_max)
        _choices(spelled, spelled, "--p-max")
        object.__setattr__(self, "p_max", spelled)

    def pairs(self) -> list[tuple[str, str]]:
        """The (test, guarantee) pairs run in every cell."""
        if self.preset == "paper":
            return [(t, g) for t, g in PAPER_PAIRS if t in self.tests and g in self.guarantees]
        return [(t, g) for t in self.tests for g in self.guarantees]

    def cells(self) -> list[tuple[str, str, str, str, str]]:
        """``(p_max, problem, planner, test, guarantee)`` in the anchor file's order."""
        bl = {Fraction(str(p)) for p in protocol()["p_max_used_for_BL"]}
        out = []
        for pm in self.p_max:
            for problem in self.problems:
                if problem == "BL" and parse_rational(pm) not in bl:
                    continue
                for planner in self.planners:
                    for test, guarantee in self.pairs():
                        out.append((pm, problem, planner, test, guarantee))
        if not out:
            raise ParameterError("--problems", "these arguments leave no cell to run (BL runs "
                                               "only at p_max 0.25; the paper preset runs sprt "
                                               "and ztest with guarantee none, designed with "
                                               "certified)")
        return out

    def plans(self) -> list[PlanSpec]:
        """Every plan of the sweep, cell by cell."""
        out = []
        for pm, problem, planner, test, g in self.cells():
            # the paper preset's own row (the designed test) runs muexact's planners as they are
            own = self.preset == "paper" and test == "designed"
            how = ("one", "muexact", "") if own else (self.rrt_expand, self.hastar_rules,
                                                      self.primitive_duration)
            out += [PlanSpec(problem, planner, test, g, pm, self.mode, i,
                             plan_seed(self.seed, problem, planner, test, g, pm, self.mode, i),
                             *how)
                    for i in range(self.instances)]
        return out

    def manifest(self) -> dict[str, Any]:
        """The arguments that fix the results (not the executor or the workers)."""
        d = asdict(self)
        d = {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}
        return {"format": MANIFEST_FORMAT, "arguments": d,
                "protocol": {"pool": int(protocol()["world_pool_size"]),
                             "max_iterations": int(protocol()["max_iterations"])}}


def _p_max(text: str) -> Fraction:
    try:
        value = parse_rational(str(text), max_digits=FLAG_DIGITS, max_exponent=FLAG_DIGITS)
    except (ValueError, ZeroDivisionError) as exc:
        raise ParameterError("--p-max", f"{text!r}: {exc}") from None
    if not 0 < value < 1:
        raise ParameterError("--p-max", f"{text!r} must lie strictly between 0 and 1")
    return value


#: digits and decimal exponent a sweep's numbers may have (they name cells and rows of runs.csv)
FLAG_DIGITS = 100

#: shortest primitive a sweep drives, in seconds (a shorter one would not move the robot)
MIN_DURATION = Fraction(1, 1000)


def _duration(text: str) -> Fraction:
    try:
        value = parse_rational(str(text), max_digits=FLAG_DIGITS, max_exponent=FLAG_DIGITS)
    except (ValueError, ZeroDivisionError) as exc:
        raise ParameterError("--primitive-duration", f"{text!r}: {exc}") from None
    if not MIN_DURATION <= value <= 10:
        raise ParameterError("--primitive-duration", f"{text!r} must lie in [0.001, 10] seconds")
    return value


def scene_for(spec: PlanSpec) -> Any:
    """The built-in scene of the plan, its primitives driven ``primitive_duration`` s if set."""
    from muexact.planning.scenes.sceneio import builtin_scene

    scene = builtin_scene(spec.problem)
    if spec.primitive_duration:
        scene = replace(scene, duration=float(parse_rational(spec.primitive_duration)))
    return scene


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, float):
        return repr(value)
    return str(value)


_WARM: set[tuple[str, str]] = set()


def warm_up(planners: Iterable[str] = SWEEP_PLANNERS, mode: str = "endpoints") -> None:
    """Load every compiled kernel a plan uses (search and certification) once in this process."""
    from muexact.planning.planner_api import plan

    for planner in planners:
        if (planner, mode) not in _WARM:
            # a whole (short) plan: it reaches the goal, so the certification kernels load too
            plan("MG-SU", planner=planner, test="sprt", p_max="0.25", seed=0, pool=100,
                 mode=mode, mc_samples=100)
            _WARM.add((planner, mode))


def _sweep_options(planner: str) -> tuple[tuple[str, str], ...]:
    """The (planner option, PlanSpec field) pairs a built-in planner takes from its cell; none
    for any other planner spec (``MODULE:FUNC``, ``FILE.py:FUNC``, ``ompl:NAME``, ...)."""
    record = BUILTIN.get(planner)
    return () if record is None else record.sweep_options


def run_plan(spec: PlanSpec) -> dict[str, str] | None:
    """Run one plan as the protocol says; its ``runs.csv`` row, or ``None`` if interrupted."""
    from muexact.planning.planner_api import plan

    proto = protocol()
    options = {opt: getattr(spec, field)
               for opt, field in _sweep_options(spec.planner)} or None
    r = plan(scene_for(spec), planner=spec.planner, test=spec.test, p_max=spec.p_max,
             seed=spec.seed, pool=int(proto["world_pool_size"]),
             max_iterations=int(proto["max_iterations"]), mode=spec.mode, guarantee=spec.guarantee,
             planner_options=options)
    if r.interrupted:
        return None
    pc = r.p_coll
    safe, unsafe = r.certified_safe, r.certified_unsafe
    values = {
        "problem": spec.problem, "planner": spec.planner, "test": spec.test,
        "guarantee": spec.guarantee, "p_max": spec.p_max, "mode": spec.mode,
        "instance": spec.instance, "seed": spec.seed, "solved": r.solved,
        "certified_safe": bool(safe) and r.solved,
        "certified_unsafe": bool(unsafe) and r.solved,
        "iterations": r.iterations, "checks": r.checks, "memo_misses": r.memo_misses,
        "tests": r.tests, "samples": r.samples, "nodes": r.nodes, "cost": r.cost,
        "p_coll_lower": None if pc is None else pc.lower,
        "p_coll_upper": None if pc is None else pc.upper,
        "p_coll_estimate": None if pc is None else pc.estimate,
        "p_coll_mc": None if pc is None else pc.mc,
        "time_s": r.time_s, "setup_s": r.setup_s, "certify_s": r.certify_s,
        "gate_tries": r.gate_tries, "gate_s": r.gate_s,
    }
    return {k: _cell(values[k]) for k in RUN_COLUMNS}


class RunsFile:
    """``runs.csv`` of a sweep folder: the rows there, and one row appended (and flushed) at a time.

    A last line cut short by a kill is dropped on opening, so the file always holds whole rows.
    A plan is counted once: a later row with the key of an earlier one (a file edited or joined
    by hand) is skipped on reading, and counted in ``duplicates``.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self.rows: list[dict[str, str]] = []
        self.duplicates = 0
        if path.exists():
            self._load()
        self._fh: io.TextIOWrapper | None = None

    def _load(self) -> None:
        raw = self.path.read_bytes()
        if raw and not raw.endswith(b"\n"):  # a row cut short by a kill: drop it
            cut = raw.rfind(b"\n") + 1
            with open(self.path, "r+b") as fh:
                fh.truncate(cut)
            raw = raw[:cut]
        text = raw.decode("utf-8", errors="replace")
        if not text:
            return
        reader = csv.reader(io.StringIO(text))
        header = tuple(next(reader))
        if header != RUN_COLUMNS:
            raise FormatError(str(self.path), "is not a runs file of this muexact version "
                                              "(other columns); use another --out")
        seen: set[tuple[str, ...]] = set()
        for line, fields in enumerate(reader, start=2):
            if len(fields) != len(RUN_COLUMNS):
                raise FormatError(str(self.path), f"line {line} has {len(fields)} fields, "
                                                  f"expected {len(RUN_COLUMNS)}")
            row = dict(zip(RUN_COLUMNS, fields, strict=True))
            key = tuple(row[k] for k in KEY_COLUMNS)
            if key in seen:
                self.duplicates += 1
                continue
            seen.add(key)
            self.rows.append(row)

    def done(self) -> set[tuple[str, ...]]:
        """The keys of the plans already there."""
        return {tuple(r[k] for k in KEY_COLUMNS) for r in self.rows}

    def append(self, row: dict[str, str]) -> None:
        """Write one finished plan as one line, flushed at once."""
        if self._fh is None:
            new = not self.path.exists() or self.path.stat().st_size == 0
            self._fh = open(self.path, "a", newline="", encoding="utf-8")
            if new:
                self._fh.write(_line(RUN_COLUMNS))
        self._fh.write(_line([row[k] for k in RUN_COLUMNS]))
        self._fh.flush()
        self.rows.append(row)

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None


def _line(fields: Iterable[str]) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(list(fields))
    return buf.getvalue()


def prepare(spec: SweepSpec,
            out: str | os.PathLike[str]) -> tuple[RunsFile, list[PlanSpec]]:
    """Make ``out`` a sweep folder for ``spec`` (refusing one made with other arguments) and
    return its runs file with the plans still to run."""
    folder = prepare_folder(spec, out)
    manifest = folder / "manifest.json"
    if not manifest.exists():
        jsonio.write_text(manifest, jsonio.dumps_pretty(spec.manifest()))
    rf = RunsFile(folder / "runs.csv")
    done = rf.done()
    return rf, [p for p in spec.plans() if p.key() not in done]


def prepare_folder(spec: SweepSpec, out: str | os.PathLike[str]) -> Path:
    """Make ``out`` the sweep folder of ``spec`` (its manifest is written by :func:`prepare`): a
    new or empty folder, or one holding the same manifest (resumed); anything else is refused in
    one line. Nothing but the folder and its mark is written, so it can run before the folder is
    held."""
    folder = Path(out)
    manifest = folder / "manifest.json"
    runs = folder / "runs.csv"
    wanted = spec.manifest()
    if os.path.isfile(manifest):  # os.path's tests never raise (a name too long: False)
        have = jsonio.read_json(manifest)
        if have != wanted:
            raise InputError(str(folder), f"holds a sweep made with other arguments "
                                          f"({_difference(have, wanted)}); give the same "
                                          "arguments to resume it, or another --out")
    elif os.path.lexists(runs):
        raise InputError(str(folder), "has a runs.csv but no manifest.json; refusing to mix "
                                      "sweeps (use another --out)")
    files.output_folder(folder, "bench table1", force=None, own="manifest.json")
    return folder


def _difference(have: Any, wanted: dict[str, Any]) -> str:
    """The first argument that differs, as ``--name there vs here``."""
    if not isinstance(have, dict) or have.get("format") != MANIFEST_FORMAT:
        return "not a table1 sweep manifest"
    a, b = have.get("arguments", {}), wanted["arguments"]
    for k in b:
        if a.get(k) != b[k]:
            flag = {"guarantees": "guarantee"}.get(k, k).replace("_", "-")
            return f"--{flag} {_show(a.get(k))} there, {_show(b[k])} here"
    return "another protocol"


def _show(v: Any) -> str:
    return ",".join(map(str, v)) if isinstance(v, list) else str(v)
