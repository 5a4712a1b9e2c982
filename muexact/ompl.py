"""OMPL's geometric planners with muexact's guarantee (the ``[ompl]`` extra: ``ompl==2.0.1``).

Interface (stable)::

    available() -> bool                          # whether the ompl package imports
    planner(name, space="se2", ...) -> Planner   # search(checker, rng, max_iterations)
    SPACES                                       # "se2", "dubins", "reeds-shepp"

``planner("RRTConnect")`` is a function of the :class:`~muexact.planning.contract.Planner`
shape: give it to :func:`muexact.planning.registry.register_planner` (or ``muexact plan
--planner ompl:RRTConnect``) and :func:`muexact.planning.plan` runs it. Inside, OMPL plans in
the scene's region (the bounds), towards the goal box (a ``GoalState`` at its centre, heading
up, with a threshold inside the box), on an SE2, Dubins or Reeds-Shepp space at the robot's
turning radius, with a state-validity checker and a motion validator backed by muexact's
checks on the run's world pool (:mod:`muexact.planning.scenes.motions`): legal footprint, and a risk
rule (the fraction of pool worlds hit by the pose, or by the motion's checked poses, at most a
threshold, first ``p_max``).

The guarantee. No per-state or per-motion rule bounds a path's risk. A path OMPL returns is
resampled (poses at most 0.05 m apart along OMPL's
own interpolation), checked legal, tested by the paper's path-level test on the pool, and then
offered to the run's certification gate (``checker.goal_reached``: fresh samples, see
:mod:`muexact.planning.check.gate`). Refused, the planner re-plans from scratch with 0.7 times the
threshold, until the iteration budget (motion checks) or ``time_limit`` is spent. So every
returned path is certified ``p_coll <= p_max`` at the gate's confidence, as ours are.

OMPL 2.0.1's defects (found in our tries, docs/ompl.md): PRM, PRM*, BIT* and FMT* hang when the
goal is a ``GoalSpace``, a ``GoalStates`` or a Python subclass of a goal, so the goal is OMPL's
own ``GoalState``; PRM on a Dubins space joins roadmap edges in both directions though a
Dubins curve is one-way, so a returned path may hold an unchecked motion: the legality check
and the gate refuse such a path and the planner re-plans. A termination condition written in
Python deadlocks PRM (its second thread waits for the GIL), so searches run in slices of
OMPL's own timed termination. OMPL's own sampling follows its
process-wide seed, set from the run's seed on first use (OMPL allows it once per process) and
PRM's roadmap grows on a thread: OMPL runs are not bit-for-bit reproducible, their guarantee is.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from muexact import interrupt
from muexact.errors import ParameterError
from muexact.planning.contract import Node, SearchResult

__all__ = ["available", "planner", "SPACES", "KNOWN_PLANNERS", "OmplPlanner", "OMPL_VERSION",
           "state_valid"]

#: the state spaces a planner may run on
SPACES = ("se2", "dubins", "reeds-shepp")

#: the version the extra pins (the index's 2.x wheels; their API is not the old Boost.Python one)
OMPL_VERSION = "2.0.1"

#: some of OMPL's geometric planners (any ``ompl.geometric`` planner class is accepted by name)
KNOWN_PLANNERS = ("RRTConnect", "RRTstar", "PRMstar", "PRM", "BITstar", "KPIECE1", "RRT",
                  "InformedRRTstar", "SORRTstar", "BKPIECE1", "LBKPIECE1", "FMT", "BFMT",
                  "AORRTC")

_SEEDED = False

#: seconds of one OMPL solve call (the search runs in such slices until a path or its budget)
SLICE_S = 0.25


def available() -> bool:
    """Whether OMPL's Python bindings import (``pip install 'muexact[ompl]'``)."""
    try:
        import ompl.base  # noqa: F401
        import ompl.geometric  # noqa: F401
    except ImportError:
        return False
    return True


def _modules() -> tuple[Any, Any, Any]:
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError:
        raise ParameterError("planner", f"OMPL planners need the ompl package: pip install "
                                        f"'muexact[ompl]' (ompl=={OMPL_VERSION})") from None
    return ob, og, ou


def planner(name: str, *, space: str = "se2", time_limit: float = 30.0,
            spacing: float = 0.05, goal_threshold: float | None = None,
            threshold: float | None = None) -> OmplPlanner:
    """OMPL's geometric planner ``name`` as a muexact planner (see the module docstring).

    ``space``: one of :data:`SPACES`; ``time_limit``: seconds for the whole search (all
    re-plans); ``spacing``: the largest footprint move (m) between the checked poses of a
    motion and between the returned poses; ``goal_threshold``: the goal state's OMPL distance
    threshold (default 0.9 of the chosen goal state's distance to the box's nearest side, so a
    satisfied state lies in it); ``threshold``: the risk rule's first fraction of pool worlds
    a state or motion may hit (default ``p_max``; times 0.7 at each re-plan).

    >>> planner("NoSuchPlanner")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    muexact.errors.ParameterError: planner: unknown OMPL planner 'NoSuchPlanner'; try RRTConnect...
    """
    if not isinstance(name, str) or not name:
        raise ParameterError("planner", f"an OMPL planner's name is a non-empty string, got "
                                        f"{name!r}")
    some = ", ".join(KNOWN_PLANNERS[:7])
    if available():
        ob, og, _ = _modules()
        cls = getattr(og, name, None)
        if not (isinstance(cls, type) and issubclass(cls, ob.Planner)):
            raise ParameterError("planner", f"unknown OMPL planner {name!r}; try {some}, ...")
    elif name not in KNOWN_PLANNERS:
        raise ParameterError("planner", f"unknown OMPL planner {name!r}; try {some}, ...")
    if space not in SPACES:
        raise ParameterError("space", f"unknown space {space!r}; choose one of "
                                      f"{', '.join(SPACES)}")
    for key, v in (("time_limit", time_limit), ("spacing", spacing)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0 \
                or not math.isfinite(v):
            raise ParameterError(key, f"must be a positive number, got {v!r}")
    if goal_threshold is not None and not (isinstance(goal_threshold, (int, float))
                                           and goal_threshold > 0):
        raise ParameterError("goal_threshold", f"must be a positive number, got "
                                               f"{goal_threshold!r}")
    if threshold is not None and not (isinstance(threshold, (int, float))
                                      and 0 <= threshold <= 1):
        raise ParameterError("threshold", f"must be a fraction in [0, 1], got {threshold!r}")
    return OmplPlanner(name, space, float(time_limit), float(spacing), goal_threshold,
                       threshold)


class OmplPlanner:
    """``OmplPlanner(name, space, ...)(checker, rng, max_iterations) -> SearchResult``.

    ``max_iterations`` bounds the motion checks (calls of the motion validator) over all
    re-plans. After a run, ``attempts`` holds one line per OMPL solve (threshold, outcome).
    """

    def __init__(self, name: str, space: str, time_limit: float, spacing: float,
                 goal_threshold: float | None, threshold: float | None = None) -> None:
        self.name = name
        self.space = space
        self.time_limit = time_limit
        self.spacing = spacing
        self.goal_threshold = goal_threshold
        self.threshold = threshold
        self.attempts: list[dict[str, Any]] = []

    def __repr__(self) -> str:
        return f"ompl:{self.name} ({self.space})"

    def __call__(self, checker: Any, rng: np.random.Generator,
                 max_iterations: int, /) -> SearchResult:
        scene = getattr(checker, "scene", None)
        pool = getattr(checker, "pool", None)
        gate = getattr(checker, "goal_gate", None)
        if scene is None or pool is None:
            raise ParameterError("checker", "an OMPL planner needs muexact's checker (its scene "
                                            "and world pool)")
        if gate is None or not hasattr(gate, "p_max"):
            raise ParameterError("guarantee", "OMPL planners run only with the certified "
                                              "guarantee (guarantee='certified', the default)")
        gate.motion = "poses"  # the candidates are poses at most `spacing` apart
        ob, og, ou = _modules()
        _seed(ou, rng)
        deadline = time.perf_counter() + self.time_limit
        budget = {"left": int(max_iterations), "used": 0}
        threshold = float(gate.p_max) if self.threshold is None else float(self.threshold)
        table = _path_table(gate.p_max)
        self.attempts = []
        while True:
            used_before = budget["used"]
            result = self._solve(ob, og, scene, pool, threshold, budget, deadline)
            if result is None:
                stop = ("interrupted" if interrupt.requested()
                        else "time-limit" if time.perf_counter() >= deadline
                        else "iteration-limit" if budget["left"] <= 0 else "exhausted")
                self.attempts.append({"threshold": threshold, "outcome": "no path"})
                if stop != "exhausted" or budget["used"] == used_before:
                    return SearchResult(False, None, budget["used"], stop == "interrupted",
                                        stop_reason=stop)
            else:
                verdict = self._judge(checker, scene, pool, result, table, rng)
                self.attempts.append({"threshold": threshold, "outcome": verdict[0]})
                if verdict[1] is not None:
                    return SearchResult(True, verdict[1], budget["used"], stop_reason="goal")
            if budget["left"] <= 0 or time.perf_counter() >= deadline:
                return SearchResult(False, None, budget["used"], False,
                                    stop_reason="time-limit" if budget["left"] > 0
                                    else "iteration-limit")
            # refused (or nothing found): re-plan from scratch with a stricter rule
            threshold = threshold * 0.7 if threshold * pool.size >= 1 else 0.0

    # ------------------------------------------------------------------ one OMPL solve
    def _solve(self, ob: Any, og: Any, scene: Any, pool: Any, threshold: float,
               budget: dict[str, int], deadline: float) -> np.ndarray | None:
        """One OMPL solve; the path as dense poses (n, 3) along OMPL's interpolation, or None."""
        from muexact.planning.scenes import motions
        from muexact.planning.scenes.geometry import footprint_in_region

        space = _space(ob, self.space, scene)
        setup = og.SimpleSetup(space)
        si = setup.getSpaceInformation()
        reach = motions.footprint_reach(scene)
        rho = motions.turning_radius(scene) if self.space != "se2" else math.inf
        spacing = self.spacing

        def state_ok(s: Any) -> bool:
            return state_valid(scene, pool, (s.getX(), s.getY(), s.getYaw()), threshold)

        cap = budget["used"] + (budget["left"] if budget["left"] < 100 else budget["left"] // 2)

        def motion_ok(a: Any, b: Any) -> bool:
            if budget["left"] <= 0 or budget["used"] >= cap:
                return False  # the budget is spent: nothing more grows until the slice ends
            budget["left"] -= 1
            budget["used"] += 1
            pts = _interpolate(space, a, b, reach, rho, spacing, self.space)[1:]
            if not np.all(footprint_in_region(scene, pts)):
                return False
            return bool(np.count_nonzero(pool.collides_all(pts)) <= threshold * pool.size)

        class Motions(ob.MotionValidator):
            def checkMotion(self, a: Any, b: Any) -> bool:  # (OMPL's name)
                return motion_ok(a, b)

        setup.setStateValidityChecker(state_ok)
        validator = Motions(si)
        si.setMotionValidator(validator)
        start = space.allocState()
        start.setX(float(scene.start[0]))
        start.setY(float(scene.start[1]))
        start.setYaw((float(scene.start[2]) + math.pi) % (2 * math.pi) - math.pi)  # [-pi, pi)
        setup.setStartState(start)
        found = _goal_pose(scene, lambda p: state_valid(scene, pool, p, threshold))
        if found is None:
            return None
        (gx, gy, gth), room = found
        goal_state = space.allocState()
        goal_state.setX(gx)
        goal_state.setY(gy)
        goal_state.setYaw(gth)
        goal = ob.GoalState(si)
        goal.setState(goal_state)
        goal.setThreshold(self.goal_threshold if self.goal_threshold is not None
                          else 0.9 * room)
        setup.setGoal(goal)
        setup.setPlanner(getattr(og, self.name)(si))

        def spent() -> bool:
            return bool(budget["left"] <= 0 or budget["used"] >= cap
                        or time.perf_counter() >= deadline or interrupt.requested())

        # OMPL's own timed termination, in slices: a termination condition written in Python is
        # also evaluated on PRM's second thread, which then waits for the GIL forever (a hang)
        while not spent():
            t0 = time.perf_counter()
            setup.solve(max(0.01, min(SLICE_S, deadline - t0)))
            early = time.perf_counter() - t0 < 0.9 * SLICE_S  # a planner that stops at a path
            if setup.haveExactSolutionPath() and early:
                break
        if not setup.haveExactSolutionPath():
            return None
        path = setup.getSolutionPath()
        states = [path.getState(i) for i in range(path.getStateCount())]
        parts = [np.asarray(scene.start, dtype=np.float64).reshape(1, 3)]
        for a, b in zip(states, states[1:], strict=False):
            parts.append(_interpolate(space, a, b, reach, rho, spacing, self.space)[1:])
        return np.concatenate(parts)

    # ------------------------------------------------------------------ the guarantee
    def _judge(self, checker: Any, scene: Any, pool: Any, dense: np.ndarray, table: Any,
               rng: np.random.Generator) -> tuple[str, Node | None]:
        """Legal, the path-level test on the pool, then the gate: (outcome, goal node or None)."""
        from muexact.planning.scenes import motions

        if not checker.in_goal(dense[-1]):
            return "not in the goal box", None
        test = motions.path_test(scene, pool, dense, table, rng, "poses", self.spacing)
        if not test.legal:
            return "illegal motion (leaves the region or touches a static polygon)", None
        if not test.accepted:
            return f"path test refused ({test.hits}/{test.drawn} worlds hit)", None
        node = checker.root
        nodes = checker.nodes
        cost = 0.0
        for k in range(1, len(dense)):
            cost += math.hypot(*(dense[k, :2] - dense[k - 1, :2]))
            child = Node(len(nodes), tuple(float(v) for v in dense[k]),  # type: ignore[arg-type]
                         node.index, -1, node.depth + 1, cost)
            nodes.append(child)
            node = child
        if checker.goal_reached(node):
            return "certified", node
        return "gate refused", None


def state_valid(scene: Any, pool: Any, pose: Any, threshold: float) -> bool:
    """The state-validity rule: legal footprint, at most ``threshold`` of the pool's worlds hit."""
    from muexact.planning.scenes.geometry import footprint_in_region

    p = np.array([[float(pose[0]), float(pose[1]), float(pose[2])]])
    if not footprint_in_region(scene, p)[0]:
        return False
    return bool(np.count_nonzero(pool.collides_all(p)) <= threshold * pool.size)


def _goal_pose(scene: Any, ok: Any) -> tuple[tuple[float, float, float], float] | None:
    """A valid goal state in the goal box, nearest its centre on a 5 x 5 grid (heading up, then
    the other 7 of 8 headings), and its room: the distance to the box's nearest side."""
    (gx0, gx1), (gy0, gy1) = scene.goal_box
    cx, cy = 0.5 * (gx0 + gx1), 0.5 * (gy0 + gy1)
    cells = [(gx0 + (gx1 - gx0) * (i + 0.5) / 5, gy0 + (gy1 - gy0) * (j + 0.5) / 5)
             for i in range(5) for j in range(5)]
    cells.sort(key=lambda c: (math.hypot(c[0] - cx, c[1] - cy), c))
    headings = [math.pi / 2 + k * math.pi / 4 for k in range(8)]
    for x, y in cells:
        for th in headings:
            th = (th + math.pi) % (2 * math.pi) - math.pi  # OMPL's SO2 range [-pi, pi)
            if ok((x, y, th)):
                room = min(x - gx0, gx1 - x, y - gy0, gy1 - y)
                return (x, y, th), room
    return None


def _path_table(p_max: Any) -> Any:
    from muexact.sequential import decision_table

    return decision_table("sprt", p_max)


def _seed(ou: Any, rng: np.random.Generator) -> None:
    """Set OMPL's process-wide seed from the run's stream (possible once per process)."""
    global _SEEDED
    ou.setLogLevel(ou.LOG_NONE)
    seed = int(rng.integers(1, 2 ** 31 - 1))
    if not _SEEDED:
        ou.RNG.setSeed(seed)
        _SEEDED = True


def _space(ob: Any, kind: str, scene: Any) -> Any:
    from muexact.planning.scenes import motions

    if kind == "se2":
        space = ob.SE2StateSpace()
    elif kind == "dubins":
        space = ob.DubinsStateSpace(motions.turning_radius(scene))
    else:
        space = ob.ReedsSheppStateSpace(motions.turning_radius(scene))
    x0, y0, x1, y1 = (float(v) for v in scene.region)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, x0)
    bounds.setHigh(0, x1)
    bounds.setLow(1, y0)
    bounds.setHigh(1, y1)
    space.setBounds(bounds)
    return space


def _interpolate(space: Any, a: Any, b: Any, reach: float, rho: float, spacing: float,
                 kind: str) -> np.ndarray:
    """Poses along OMPL's motion a -> b (both included), no footprint point moving more than
    ``spacing`` between two: SE2 by the travel bound, Dubins / Reeds-Shepp by length (1 + r/rho).
    """
    from muexact.planning.scenes import motions

    pa = (a.getX(), a.getY(), a.getYaw())
    pb = (b.getX(), b.getY(), b.getYaw())
    if kind == "se2":
        bound = motions.travel(pa, pb, reach)
    else:
        bound = space.distance(a, b) * (1 + reach / rho)
    m = max(1, math.ceil(bound / spacing - 1e-9))
    out = np.empty((m + 1, 3))
    out[0] = pa
    s = space.allocState()
    for i in range(1, m):
        space.interpolate(a, b, i / m, s)
        out[i] = (s.getX(), s.getY(), s.getYaw())
    out[m] = pb
    return out
