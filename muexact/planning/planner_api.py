"""``plan()``: one planning run end to end (scene, pool, test, checker, planner, certified p_coll).

The seed fixes everything: it is split (``numpy.random.SeedSequence.spawn``) into independent
streams for the world pool, the checker's world draws, the planner's own sampling and the
certification, so the same call gives the same path, counts and ``p_coll``.

Ctrl-C: inside :func:`muexact.interrupt.deferred` (as ``muexact plan`` runs it), a Ctrl-C stops
the search at its next iteration and the result comes back with ``interrupted`` set: ``solved``
only if the goal was reached before, ``p_coll`` ``None`` if certification had not finished.
Outside such a region Ctrl-C raises ``KeyboardInterrupt`` as usual.

Guarantee. With ``guarantee="certified"`` (the default) a goal candidate ends the search only if
a certification on fresh samples admits it (:mod:`muexact.planning.check.gate`): every solved result
then has ``certified_safe`` true, and with probability at least ``confidence`` no admitted path of
the run has ``p_coll > p_max`` (the repeated tries are counted by a union bound). ``p_coll`` is
that admitting certification. ``guarantee="none"`` is the paper's protocol: the search's test
alone decides, and the path is certified afterwards (``certified_unsafe`` then says when its
certified lower bound is above ``p_max``).

Timing follows the paper: ``time_s`` is the search (the planner's loop with every test it asks
for, and in the certified mode the gate's certifications, of which ``gate_s`` is the share);
``setup_s`` is building the decision table and the pool and loading the compiled kernels; the
certification after the search (mode ``none``) is timed apart in ``certify_s``.

Example::

    from muexact.planning import plan
    r = plan("MG-SU", planner="hybrid-astar", p_max=0.1, seed=1, mode="endpoints")
    r.solved, r.cost, r.p_coll.upper
"""

from __future__ import annotations

import gc
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING, Any

import numpy as np

from muexact import interrupt
from muexact.errors import InputError, ParameterError
from muexact.jsonio import brief
from muexact.names import GUARANTEES
from muexact.names import PLAN_TESTS as TESTS
from muexact.planning.registry import PLANNERS

if TYPE_CHECKING:  # imported where used, so that importing plan() stays cheap
    from muexact.planning.check.certify import CertifiedPCollision
    from muexact.planning.check.checker import ChanceConstraintChecker
    from muexact.planning.check.gate import CertificationGate
    from muexact.planning.check.worlds import WorldPool
    from muexact.planning.contract import SearchResult
    from muexact.planning.registry import RegisteredPlanner
    from muexact.planning.scenes.scene import Scene

__all__ = ["plan", "PlanResult", "Tree", "PLANNERS", "TESTS", "GUARANTEES"]


@dataclass(frozen=True)
class Tree:
    """The accepted search nodes, for pictures: poses (n, 3), parent ids, primitive ids."""

    poses: np.ndarray
    parents: np.ndarray
    primitives: np.ndarray

    def __len__(self) -> int:
        return len(self.parents)


@dataclass(frozen=True)
class PlanResult:
    """What one planning run returns (``to_json`` is the ``muexact plan --json`` document).

    ``checks`` counts footprint-segment-against-world evaluations, ``memo_misses`` the (node,
    world) results filled in (checks plus those settled by a colliding prefix), ``tests`` the
    sequential tests run and ``samples`` the world draws they made; ``p_coll`` is the certified
    collision probability of the returned path on the original scene (``None`` if not solved or
    not asked for, or interrupted); ``interrupted`` says a Ctrl-C stopped the run. ``tree``,
    ``scene`` and ``world_pool`` (the pool planned against; ``None`` for a baseline, whose pool
    belongs to the collapsed scene) are kept for pictures.

    ``planner_options`` are the keywords the search was given (``{"expand": "all"}``, say).
    ``guarantee`` is ``"certified"`` or ``"none"`` (see the module docstring); ``gate_tries``
    counts the goal candidates the gate certified and ``gate_s`` their time (inside ``time_s``).
    ``certified_safe``: ``p_coll.upper <= p_max``; ``certified_unsafe``: ``p_coll.lower > p_max``
    (both False without a ``p_coll``); ``certification`` says which, or ``"undecided"`` when the
    certified interval straddles ``p_max`` (a path neither certified safe nor unsafe).
    ``stop_reason`` is why the search stopped, one of
    :data:`~muexact.planning.contract.STOP_REASONS` (inferred when a planner does not say).
    """

    problem: str
    planner: str
    test: str
    p_max: Fraction
    seed: int
    mode: str
    pool: int
    max_iterations: int
    solved: bool
    poses: tuple[tuple[float, float, float], ...]
    cost: float | None
    iterations: int
    checks: int
    memo_misses: int
    tests: int
    samples: int
    nodes: int
    time_s: float
    setup_s: float
    certify_s: float
    p_coll: CertifiedPCollision | None = None
    interrupted: bool = False
    guarantee: str = "none"
    confidence: float = 0.99
    gate_tries: int = 0
    gate_s: float = 0.0
    margin: Fraction = Fraction(0)
    stop_reason: str | None = None
    planner_options: dict[str, Any] = field(default_factory=dict)
    tree: Tree | None = field(default=None, repr=False, compare=False)
    scene: Scene | None = field(default=None, repr=False, compare=False)
    world_pool: WorldPool | None = field(default=None, repr=False, compare=False)

    @property
    def certified_safe(self) -> bool:
        """The reported certified upper bound of ``p_coll`` is at most ``p_max`` (exactly)."""
        return self.p_coll is not None and Fraction(self.p_coll.upper) <= self.p_max

    @property
    def certified_unsafe(self) -> bool:
        """The reported certified lower bound of ``p_coll`` is above ``p_max`` (exactly)."""
        return self.p_coll is not None and Fraction(self.p_coll.lower) > self.p_max

    @property
    def certification(self) -> str | None:
        """``"safe"``, ``"unsafe"``, ``"undecided"`` (the certified interval holds ``p_max``,
        or its upper bound is above it while the lower one is not), or ``None`` without a
        ``p_coll``."""
        if self.p_coll is None:
            return None
        return ("safe" if self.certified_safe else "unsafe" if self.certified_unsafe
                else "undecided")

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (the tree left out)."""
        return {
            "problem": self.problem, "planner": self.planner, "test": self.test,
            "p_max": str(self.p_max), "seed": self.seed, "mode": self.mode, "pool": self.pool,
            "max_iterations": self.max_iterations, "solved": self.solved,
            "poses": [list(p) for p in self.poses], "cost": self.cost,
            "iterations": self.iterations, "checks": self.checks,
            "memo_misses": self.memo_misses, "tests": self.tests,
            "samples": self.samples, "nodes": self.nodes, "time_s": self.time_s,
            "setup_s": self.setup_s, "certify_s": self.certify_s,
            "p_coll": None if self.p_coll is None else self.p_coll.to_json(),
            "interrupted": self.interrupted, "guarantee": self.guarantee,
            "confidence": self.confidence, "certified_safe": self.certified_safe,
            "certified_unsafe": self.certified_unsafe, "certification": self.certification,
            "stop_reason": self.stop_reason, "gate_tries": self.gate_tries,
            "gate_s": self.gate_s, "margin": str(self.margin),
            "planner_options": dict(self.planner_options),
        }


def _positive_int(value: Any, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ParameterError(name, f"must be a positive integer, got {value!r}")
    return int(value)


def _planner_options(options: Any, accepted: tuple[str, ...], planner: str) -> dict[str, Any]:
    """``planner_options`` as a dict, every key one the planner takes (else ParameterError)."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise ParameterError("planner_options", f"expected a mapping of option names to values, "
                                                f"got {type(options).__name__}")
    for key in options:
        if key not in accepted:
            takes = f"it takes {', '.join(accepted)}" if accepted else "it takes none"
            raise ParameterError("planner_options", f"planner {planner!r} has no option "
                                                    f"{key!r}; {takes}")
    return dict(options)


def plan(problem: Any, planner: str = "rrt", test: str = "sprt", p_max: Any = None,
         seed: int = 0, pool: int = 1000, max_iterations: int = 5000, mode: str = "swept",
         *, guarantee: str = "certified", certify: bool = True, confidence: float = 0.99,
         mc_samples: int = 10000, engine: str = "compiled", margin: Any = 0,
         planner_options: Mapping[str, Any] | None = None, **test_options: Any) -> PlanResult:
    """Plan on ``problem`` and certify the path: validate, set up, search, certify.

    Parameters
    ----------
    problem
        A :class:`~muexact.planning.scenes.scene.Scene`, a built-in problem's name (``MG-HU``,
        ``MG-SU``, ``HG-HU``, ``BL``) or the path of a ``muexact-scene/1`` file.
    planner
        A built-in name (``rrt``, ``hybrid-astar``, ``hybrid-astar-labels``, ``greedy``), one
        added by ``register_planner``, or any spec of :mod:`muexact.planning.planner_spec`
        (``MODULE:FUNC``, ``FILE.py:FUNC``, ``ompl:NAME``, an entry point ``muexact.planners``).
    test
        The search's sequential test: ``sprt``, ``ztest``, ``designed``, or a baseline
        (``all-real``, ``most-likely``: the SPRT on a collapsed scene, see
        :mod:`muexact.planning.check.baselines`).
    p_max
        The collision bound, an exact number (``"0.1"``, a ``Fraction``; a float is taken
        exactly); default the scene's own ``p_max``.
    seed
        A non-negative integer that fixes everything (split into the pool's, the checker's, the
        planner's and the certification's streams).
    pool
        How many worlds the pool pre-draws (at most ``worlds.MAX_DRAWS``).
    max_iterations
        The planner's iteration cap (positive).
    mode
        ``swept`` (every primitive's sweep checked) or ``endpoints`` (its end poses only).
    guarantee
        ``certified`` (default: a goal candidate is admitted only by a certification on fresh
        samples at ``confidence``) or ``none`` (the paper's protocol).
    certify
        With ``guarantee="none"``, whether the returned path is certified after the search
        (``False`` skips it); in the certified mode the admitting certification is the search's.
    confidence
        The certifications' confidence, strictly between 0 and 1.
    mc_samples
        Monte Carlo samples of each certification's estimate.
    engine
        ``compiled`` (the kernels) or ``python`` (the checker's plain-Python reference).
    margin
        In ``[0, 1)``: the search's tests run at ``p_max (1 - margin)`` (their settings the
        defaults for that bound), so that fewer goal candidates fail the gate at ``p_max``.
    planner_options
        Keywords for the search, for example ``{"expand": "all"}`` for the built-in RRT (the
        paper's expansion, see :mod:`muexact.planning.planners.rrt`); a key the planner does not
        take is refused.
    **test_options
        The test's settings (``alpha``, ``beta``, ``half_width``, ``max_samples``, ...),
        default the paper's for ``p_max``.

    Returns
    -------
    PlanResult
        The path (if solved), the search's counts and times, and the certified ``p_coll``.

    Raises
    ------
    ParameterError
        A parameter out of its range or not a choice, naming it.
    InputError
        A scene file that cannot be read or planned on, naming the file and the field.

    Example::

        r = plan("BL", planner="rrt", test="sprt", p_max="0.25", seed=3, mode="endpoints")
        print(r.solved, r.iterations, r.checks, r.time_s)
    """
    t0 = time.perf_counter()
    settings = _validate(problem, planner, test, p_max, seed, pool, max_iterations, mode,
                         guarantee, confidence, margin, planner_options)
    run = _set_up(settings, engine=engine, mc_samples=mc_samples, test_options=test_options)
    setup_s = time.perf_counter() - t0

    t1 = time.perf_counter()
    found = _search(settings, run)
    time_s = time.perf_counter() - t1

    t2 = time.perf_counter()
    poses, cost, p_coll = _certify(settings, run, found, certify=certify,
                                   mc_samples=mc_samples)
    certify_s = time.perf_counter() - t2
    return _result(settings, run, found, poses, cost, p_coll,
                   times=(time_s, setup_s, certify_s))


@dataclass(frozen=True)
class _Settings:
    """``plan()``'s arguments once validated: the names as given, the numbers exact."""

    problem: Any
    planner: str
    search: RegisteredPlanner  # the planner's search, options and warm-up
    planner_options: dict[str, Any]
    test: str
    mode: str
    seed: int
    pool: int
    max_iterations: int
    scene: Scene  # planned on (before a baseline collapses it)
    p_max: Fraction
    margin: Fraction
    guarantee: str
    confidence: Fraction
    confidence_given: Any  # as the caller gave it: certify_path reads it itself


@dataclass(frozen=True)
class _Run:
    """What the set-up made for one search: the checker (over its pool and table), the gate in
    the certified mode, and the random streams still to use."""

    checker: ChanceConstraintChecker
    worlds: WorldPool
    gate: CertificationGate | None
    baseline: bool
    s_plan: np.random.SeedSequence
    s_cert: np.random.SeedSequence


def _validate(problem: Any, planner: str, test: str, p_max: Any, seed: Any, pool: Any,
              max_iterations: Any, mode: str, guarantee: str, confidence: Any, margin: Any,
              planner_options: Any) -> _Settings:
    """Every argument checked, in the order of the signature's meaning (the first bad one is
    the one named); loads the scene, since a missing ``p_max`` is the scene's."""
    from muexact.planning.check.checker import MODES
    from muexact.planning.check.worlds import MAX_DRAWS
    from muexact.planning.scenes.scene import Scene
    from muexact.planning.scenes.sceneio import load_scene
    from muexact.sequential.params import as_fraction

    if guarantee not in GUARANTEES:
        raise ParameterError("guarantee", f"unknown guarantee {guarantee!r}; choose one of "
                                          f"{', '.join(GUARANTEES)}")
    conf = as_fraction(confidence, "confidence")
    if not 0 < conf < 1:
        raise ParameterError("confidence", f"must lie strictly between 0 and 1, got "
                                           f"{brief(conf)}")
    from muexact.planning.planner_spec import resolve_planner

    search = resolve_planner(planner)  # any planner spec (see muexact.planning.planner_spec)
    popts = _planner_options(planner_options, search.options, planner)
    if test not in TESTS:
        raise ParameterError("test", f"unknown test {test!r}; choose one of {', '.join(TESTS)}")
    if mode not in MODES:
        raise ParameterError("mode", f"expected one of {', '.join(MODES)}, got {mode!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError("seed", f"must be a non-negative integer, got {seed!r}")
    pool_size = _positive_int(pool, "pool")
    if pool_size > MAX_DRAWS:
        raise ParameterError("pool", f"{pool_size} worlds exceed the limit of {MAX_DRAWS}")
    iterations = _positive_int(max_iterations, "max_iterations")  # 0 would solve nothing
    scene = problem if isinstance(problem, Scene) else load_scene(problem)
    if p_max is None:
        if scene.p_max is None:
            raise ParameterError("p_max", "the scene has no p_max of its own, so one must be "
                                          "given")
        p_max = scene.p_max
    pm = as_fraction(p_max, "p_max")
    if not 0 <= pm <= 1:
        raise ParameterError("p_max", f"must lie in [0, 1], got {brief(pm)}")
    mg = as_fraction(margin, "margin")
    if not 0 <= mg < 1:
        raise ParameterError("margin", f"must lie in [0, 1), got {brief(mg)}")
    return _Settings(problem=problem, planner=planner, search=search, planner_options=popts,
                     test=test, mode=mode, seed=int(seed), pool=pool_size,
                     max_iterations=iterations, scene=scene, p_max=pm, margin=mg,
                     guarantee=guarantee, confidence=conf, confidence_given=confidence)


def _set_up(s: _Settings, *, engine: str, mc_samples: int,
            test_options: dict[str, Any]) -> _Run:
    """The decision table, the world pool, the gate and the checker, and the kernels loaded
    (all timed as ``setup_s``)."""
    from muexact.planning.check import checker as checker_mod
    from muexact.planning.check.baselines import BASELINES, baseline_scene
    from muexact.planning.check.gate import CertificationGate
    from muexact.planning.check.worlds import WorldPool
    from muexact.planning.native import jitcache
    from muexact.planning.scenes.sceneio import BUILTIN
    from muexact.sequential import decision_table

    baseline = s.test in BASELINES
    kind = "sprt" if baseline else s.test
    # the designed test is designed for the pool it runs on (effective type-I error <= alpha)
    for_pool = {"pool": s.pool} if kind == "designed" else {}
    table = decision_table(kind, s.p_max * (1 - s.margin), **for_pool, **test_options)
    plan_scene = baseline_scene(s.scene, s.test) if baseline else s.scene
    s_pool, s_check, s_plan, s_cert = np.random.SeedSequence(s.seed).spawn(4)
    worlds = WorldPool(plan_scene, s.pool, np.random.default_rng(s_pool))
    gate = None
    if s.guarantee == "certified":  # about the original scene, also for a baseline
        gate = CertificationGate(s.scene, s.p_max, s.confidence, s_cert, mode=s.mode,
                                 mc_samples=mc_samples)
    try:
        checker = checker_mod.ChanceConstraintChecker(plan_scene, worlds, table,
                                                      rng=np.random.default_rng(s_check),
                                                      mode=s.mode, engine=engine, goal_gate=gate)
    except InputError as exc:  # e.g. a primitive sweeping too many poses: name the scene file
        problem = s.problem
        if isinstance(problem, (str, os.PathLike)) and str(problem).upper() not in BUILTIN:
            raise type(exc)(f"{problem}: /{exc.where}", exc.problem) from None
        raise
    if engine == "compiled":
        jitcache.notice_if_cold(jitcache.search_kernels(s.planner))
    checker.warm_up()
    if s.search.warm_up is not None:
        s.search.warm_up()
    return _Run(checker=checker, worlds=worlds, gate=gate, baseline=baseline, s_plan=s_plan,
                s_cert=s_cert)


def _search(s: _Settings, run: _Run) -> SearchResult:
    """The planner's search (timed as ``time_s``); a goal the planner stopped on is put to the
    gate if the planner did not, and a stop reason outside the contract is refused."""
    from muexact.planning.contract import STOP_REASONS, SearchResult

    if interrupt.requested():  # Ctrl-C during set-up (a first compilation, say)
        found = SearchResult(False, None, 0, interrupted=True, stop_reason="interrupted")
    else:
        # no cycle collection during the search: reference counts free its garbage
        collecting = gc.isenabled()
        gc.disable()
        try:
            found = s.search.search(run.checker, np.random.default_rng(run.s_plan),
                                    s.max_iterations, **s.planner_options)
        finally:
            if collecting:
                gc.enable()
        if run.gate is not None and found.solved and found.goal is not None \
                and not run.checker.goal_reached(found.goal):  # it stopped on in_goal
            found = SearchResult(False, None, found.iterations, found.interrupted,
                                 stop_reason="goal-refused")
    if found.stop_reason is not None and found.stop_reason not in STOP_REASONS:
        raise ParameterError("stop_reason", f"planner {s.planner!r} returned "
                                            f"{brief(found.stop_reason)}; expected one of "
                                            f"{', '.join(STOP_REASONS)}")
    return found


def _certify(s: _Settings, run: _Run, found: SearchResult, *, certify: bool, mc_samples: int
             ) -> tuple[tuple[tuple[float, float, float], ...], float | None,
                        CertifiedPCollision | None]:
    """The found path's poses, cost and certified ``p_coll``: the gate's admitting
    certification, or (mode ``none``) one made now on the original scene, unless skipped or
    interrupted (timed as ``certify_s``)."""
    poses: tuple[tuple[float, float, float], ...] = ()
    cost = None
    p_coll = None
    if found.solved and found.goal is not None:
        poses = tuple(run.checker.path(found.goal))
        cost = float(found.goal.cost)
        if run.gate is not None:
            p_coll = run.gate.admitted
        elif certify and not interrupt.requested():
            from muexact.planning.check.certify import certify_path

            try:
                p_coll = certify_path(s.scene, np.asarray(poses), mode=s.mode,
                                      confidence=s.confidence_given,
                                      rng=np.random.default_rng(run.s_cert),
                                      mc_samples=mc_samples)
            except KeyboardInterrupt:  # raised by certify_path between kernels on a request
                if not interrupt.requested():
                    raise
    return poses, cost, p_coll


def _result(s: _Settings, run: _Run, found: SearchResult,
            poses: tuple[tuple[float, float, float], ...], cost: float | None,
            p_coll: CertifiedPCollision | None,
            *, times: tuple[float, float, float]) -> PlanResult:
    """The :class:`PlanResult` of a run: its counts read from the checker, its tree kept."""
    time_s, setup_s, certify_s = times
    checker, gate = run.checker, run.gate
    nodes = checker.nodes
    tree = Tree(np.asarray([n.pose for n in nodes], dtype=float).reshape(-1, 3),
                np.asarray([n.parent for n in nodes], dtype=np.int64),
                np.asarray([n.primitive for n in nodes], dtype=np.int64))
    problem = s.problem
    return PlanResult(
        problem=s.scene.name or (problem if isinstance(problem, str) else "scene"),
        planner=s.planner, test=s.test, p_max=s.p_max, seed=s.seed, mode=s.mode, pool=s.pool,
        max_iterations=s.max_iterations, solved=bool(found.solved), poses=poses, cost=cost,
        iterations=int(found.iterations), checks=int(checker.checks),
        memo_misses=int(checker.memo_misses), tests=int(checker.tests),
        samples=int(checker.samples), nodes=len(nodes), time_s=time_s, setup_s=setup_s,
        certify_s=certify_s, p_coll=p_coll,
        interrupted=bool(found.interrupted or interrupt.requested()), tree=tree, scene=s.scene,
        world_pool=None if run.baseline else run.worlds, guarantee=s.guarantee,
        confidence=float(s.confidence), gate_tries=0 if gate is None else gate.tries,
        gate_s=0.0 if gate is None else gate.seconds, margin=s.margin,
        stop_reason=found.stop_reason or inferred_stop_reason(found, s.max_iterations),
        planner_options=s.planner_options)


def inferred_stop_reason(found: SearchResult, max_iterations: int) -> str:
    """Why a search stopped when its planner did not say: ``interrupted``, ``goal``,
    ``iteration-limit`` (all iterations used), else ``exhausted`` (it gave up before the cap)."""
    if found.interrupted:
        return "interrupted"
    if found.solved:
        return "goal"
    return "iteration-limit" if found.iterations >= max_iterations else "exhausted"
