"""Hypothesis strategies for muexact's objects: composable, public, for your own test suites.

Use them to test a planner or solver of your own against muexact's exact ground truth::

    from hypothesis import given
    from muexact import strategies as mst

    @given(mst.grid_problems(max_side=6))
    def test_my_solver(problem):
        answer = my_solver(problem)
        assert muexact.check_solution(problem, answer).valid

Every strategy draws exact ``Fraction`` probabilities; maps always sum to exactly 1.

For continuous planners, :func:`scenes` draws ``Scene`` objects (the paper's robot in a
rectangular region, static walls, fixed or Gaussian obstacles) and :func:`pose_paths` chains of
the scene's motion primitives from its start, the paths the continuous oracle calls legal
motions (they may still leave the region or hit a wall: that is for the judge to find)::

    @given(mst.scenes().flatmap(lambda s: mst.pose_paths(s).map(lambda p: (s, p))))
    def test_my_judge(case):
        scene, poses = case
        ...
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import TYPE_CHECKING

from hypothesis import strategies as st

from muexact.errors import ParameterError
from muexact.exact.grid import Cell, GridObstacle, GridProblem
from muexact.model import Map, Obstacle, Scenario

if TYPE_CHECKING:
    import numpy as np

    from muexact.planning.scenes.scene import Scene


def probabilities(max_denominator: int = 20) -> st.SearchStrategy[Fraction]:
    """Exact probabilities in [0, 1]."""
    return st.fractions(min_value=0, max_value=1, max_denominator=max_denominator)


@st.composite
def distributions(draw: st.DrawFn, min_size: int = 1, max_size: int = 4,
                  max_weight: int = 9) -> tuple[Fraction, ...]:
    """A categorical distribution: exact probabilities that sum to exactly 1 (zeros allowed)."""
    weights = draw(st.lists(st.integers(0, max_weight), min_size=min_size, max_size=max_size))
    if sum(weights) == 0:
        weights[draw(st.integers(0, len(weights) - 1))] = 1
    total = sum(weights)
    return tuple(Fraction(w, total) for w in weights)


@st.composite
def footprints(draw: st.DrawFn, max_cells: int = 3) -> tuple[Cell, ...]:
    """A 4-connected footprint containing the anchor offset (0, 0)."""
    cells = [(0, 0)]
    for _ in range(draw(st.integers(0, max_cells - 1))):
        x, y = draw(st.sampled_from(cells))
        dx, dy = draw(st.sampled_from(((1, 0), (-1, 0), (0, 1), (0, -1))))
        if (x + dx, y + dy) not in cells:
            cells.append((x + dx, y + dy))
    return tuple(cells)


def grid_problems(
    max_side: int = 6,
    max_maps: int = 3,
    max_scenarios: int = 3,
    max_obstacles: int = 2,
    max_footprint: int = 1,
    static_density: float = 0.2,
    *,
    min_side: int = 1,
) -> st.SearchStrategy[GridProblem]:
    """Valid MUFPP-S instances: legal start and goals; obstacles may share cells and lie on static.

    Width and height are drawn from ``min_side`` to ``max_side`` (raise ``min_side`` to keep out
    the one-row and one-column grids, where a path cannot turn). Goals are legal but not
    necessarily reachable, and ``p_max`` is any exact probability, so feasible and infeasible
    instances both occur. Side bounds no grid meets raise :class:`~muexact.errors.ParameterError`
    at once, not at the first draw.
    """
    for name, v in (("min_side", min_side), ("max_side", max_side)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ParameterError(name, f"must be a positive integer, got {v!r}")
    if min_side > max_side:
        raise ParameterError("min_side", f"{min_side} is above max_side {max_side}")
    return _grid_problems(min_side, max_side, max_maps, max_scenarios, max_obstacles,
                          max_footprint, static_density)


@st.composite
def _grid_problems(
    draw: st.DrawFn,
    min_side: int,
    max_side: int,
    max_maps: int,
    max_scenarios: int,
    max_obstacles: int,
    max_footprint: int,
    static_density: float,
) -> GridProblem:
    """The draw behind :func:`grid_problems` (its arguments already checked)."""
    w = draw(st.integers(min_side, max_side))
    h = draw(st.integers(min_side, max_side))
    cells = [(x, y) for x in range(w) for y in range(h)]
    fp = draw(footprints(max_footprint))
    static = frozenset(c for c in cells if draw(st.floats(0, 1)) < static_density)

    def legal(a: Cell) -> bool:
        return all(0 <= a[0] + dx < w and 0 <= a[1] + dy < h and (a[0] + dx, a[1] + dy)
                   not in static for dx, dy in fp)

    anchors = [(x, y) for x in range(-3, w + 3) for y in range(-3, h + 3) if legal((x, y))]
    if not anchors:  # make room: drop the static cells
        static = frozenset()
        anchors = [(x, y) for x in range(-3, w + 3) for y in range(-3, h + 3) if legal((x, y))]
    if not anchors:  # the footprint does not fit in the grid: shrink it to the anchor
        fp = ((0, 0),)
        anchors = cells
    start = draw(st.sampled_from(anchors))
    goal = tuple(draw(st.lists(st.sampled_from(anchors), min_size=1, max_size=2, unique=True)))
    pool: list[frozenset[Cell]] = []  # earlier obstacles, so scenarios can share cells
    maps = []
    for _ in range(draw(st.integers(0, max_maps))):
        probs = draw(distributions(1, max_scenarios))
        scenarios = []
        for p in probs:
            obstacles = []
            for _ in range(draw(st.integers(0, max_obstacles))):
                if pool and bool(draw(st.booleans())) and bool(draw(st.booleans())):
                    ob = draw(st.sampled_from(pool))
                else:
                    ob = frozenset(draw(st.lists(st.sampled_from(cells), min_size=1, max_size=3)))
                    pool.append(ob)
                obstacles.append(GridObstacle(ob))
            scenarios.append(Scenario(p, tuple(obstacles)))
        maps.append(Map(tuple(scenarios)))
    return GridProblem(width=w, height=h, start=start, goal=goal, maps=tuple(maps),
                       static=static, footprint=fp, p_max=draw(probabilities()))


@st.composite
def cnf_formulas(draw: st.DrawFn, max_vars: int = 8, max_clauses: int = 40,
                 clause_len: tuple[int, int] = (1, 3)) -> tuple[int, tuple[tuple[int, ...], ...]]:
    """A CNF formula as ``(num_vars, clauses)`` with DIMACS-style non-zero integer literals."""
    n = draw(st.integers(1, max_vars))
    lit = st.integers(1, n).flatmap(lambda v: st.sampled_from((v, -v)))
    clause = st.lists(lit, min_size=clause_len[0], max_size=clause_len[1]).map(tuple)
    clauses = draw(st.lists(clause, min_size=0, max_size=max_clauses))
    return n, tuple(clauses)


def _rectangle(x: float, y: float, w: float, h: float) -> tuple[tuple[float, float], ...]:
    return ((x, y), (x + w, y), (x + w, y + h), (x, y + h))


@st.composite
def scenes(draw: st.DrawFn, max_maps: int = 2, max_scenarios: int = 2, max_obstacles: int = 2,
           max_static: int = 2, deterministic: bool | None = None) -> Scene:
    """A valid ``Scene`` for the paper's robot (its footprint, speed and nine primitives).

    The region is 4-12 m wide and 3-10 m high; the start sits near the left edge, the goal box
    near the right; static walls (rectangles) lie clear of the start; each map's scenarios hold
    rectangular obstacles, fixed (zero covariance) when ``deterministic`` is True, Gaussian
    (a small diagonal covariance) when False, either when None. ``p_max`` is in (0, 1).
    """
    import dataclasses

    from muexact.planning.scenes.sceneio import builtin_scene

    robot = builtin_scene("BL")
    w = draw(st.integers(4, 12))
    h = draw(st.integers(3, 10))
    y0 = draw(st.floats(1.0, h - 1.0))
    start = (0.5, y0, draw(st.sampled_from((0.0, math.pi / 4, -math.pi / 4))))
    gy = draw(st.floats(0.0, h - 1.0))
    goal = ((w - 1.5, w - 0.5), (gy, gy + 1.0))
    static = []
    for _ in range(draw(st.integers(0, max_static))):
        x = draw(st.floats(2.0, w - 2.0))
        y = draw(st.floats(0.0, h - 1.0))
        static.append(_rectangle(x, y, 0.3, draw(st.floats(0.3, 1.0))))
    fixed = draw(st.booleans()) if deterministic is None else deterministic
    maps = []
    for _ in range(draw(st.integers(0, max_maps))):
        scenarios = []
        for p in draw(distributions(1, max_scenarios)):
            obstacles = []
            for _ in range(draw(st.integers(0, max_obstacles))):
                side = draw(st.floats(0.2, 1.0))
                mean = (draw(st.floats(1.5, w - 0.5)), draw(st.floats(0.5, h - 0.5)), 0.0)
                var = 0.0 if fixed else draw(st.floats(1e-4, 0.05))
                cov = ((var, 0.0, 0.0), (0.0, var, 0.0), (0.0, 0.0, 0.0))
                obstacles.append(Obstacle(_rectangle(0.0, 0.0, side, side), mean, cov))
            scenarios.append(Scenario(p, tuple(obstacles)))
        maps.append(Map(tuple(scenarios)))
    p_max = draw(st.fractions(min_value=Fraction(1, 100), max_value=Fraction(99, 100),
                              max_denominator=100))
    return dataclasses.replace(robot, region=(0.0, 0.0, float(w), float(h)), start=start,
                               goal_box=goal, maps=tuple(maps), static=tuple(static),
                               p_max=p_max, name="hypothesis scene", description=None)


@st.composite
def pose_paths(draw: st.DrawFn, scene: Scene, min_steps: int = 0,
               max_steps: int = 20) -> np.ndarray:
    """A path of ``scene``'s motion primitives from its start: an ``(n, 3)`` array of poses
    (``n - 1`` primitives drawn uniformly, ``min_steps <= n - 1 <= max_steps``)."""
    import numpy as np

    from muexact.planning.scenes.primitives import apply_primitives

    steps = draw(st.lists(st.integers(0, len(scene.angular_speeds) - 1), min_size=min_steps,
                          max_size=max_steps))
    poses = [np.asarray(scene.start, dtype=np.float64)]
    for k in steps:
        poses.append(apply_primitives(poses[-1], scene)[k])
    return np.array(poses)
