"""Seeded random instances for suites and the oracle: small grids, and random 3-SAT reductions.

Everything is drawn from a ``numpy.random.Generator``, so an instance is a pure function of its
seed. :func:`blob` grows a random 4-connected set of cells (obstacles, footprints); the benchmark
family of ``benchmarks/random_grids.py`` uses it too. Probabilities are exact: integer weights
normalised to ``Fraction``.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from muexact.exact.grid import MOVES, Cell, GridObstacle, GridProblem
from muexact.model import Map, Scenario
from reductions import CNF

#: the clause-to-variable ratio of the hardest random 3-SAT formulas (the phase transition)
SAT_RATIO = 4.26


def blob(rng: np.random.Generator, size: int, origin: Cell,
         bounds: tuple[int, int] | None = None) -> frozenset[Cell]:
    """A random 4-connected set of ``size`` cells grown from ``origin``.

    Each step picks a uniform cell of the set and a uniform direction and adds the neighbour when
    it is new (and inside ``bounds = (width, height)`` when given). ``size`` must fit in
    ``bounds``.
    """
    cells = [origin]
    seen = {origin}
    while len(cells) < size:
        cx, cy = cells[int(rng.integers(len(cells)))]
        dx, dy = MOVES[int(rng.integers(4))]
        c = (cx + dx, cy + dy)
        if c in seen:
            continue
        if bounds is not None and not (0 <= c[0] < bounds[0] and 0 <= c[1] < bounds[1]):
            continue
        seen.add(c)
        cells.append(c)
    return frozenset(cells)


def exact_distribution(weights: list[int]) -> tuple[Fraction, ...]:
    """Integer weights (positive sum) as exact probabilities that sum to exactly 1."""
    total = sum(weights)
    return tuple(Fraction(w, total) for w in weights)


def random_grid(rng: np.random.Generator, max_side: int = 8, max_scenarios: int = 12,
                p_max: Fraction = Fraction(0)) -> GridProblem:
    """A small random grid: walls, a footprint of 1-3 cells, maps of 2-3 scenarios.

    Width and height are uniform in ``3..max_side``; about 15% of the cells are static; one to
    four maps with at most ``max_scenarios`` scenarios in all, each scenario with integer weight
    1..10 and 0-2 blob obstacles of 1-4 cells (the first scenario of a map may be empty: "nothing
    there"); start and goal are two distinct legal placements, drawn uniformly.
    """
    side = max(3, int(max_side))
    w, h = int(rng.integers(3, side + 1)), int(rng.integers(3, side + 1))
    fp = tuple(sorted(blob(rng, int(rng.integers(1, 4)), (0, 0))))
    if (0, 0) in fp:  # the anchor first, the rest in a fixed order
        fp = ((0, 0),) + tuple(c for c in fp if c != (0, 0))
    cells = [(x, y) for y in range(h) for x in range(w)]
    static = frozenset(c for c in cells if rng.random() < 0.15)

    def legal(a: Cell) -> bool:
        return all(0 <= a[0] + dx < w and 0 <= a[1] + dy < h and (a[0] + dx, a[1] + dy)
                   not in static for dx, dy in fp)

    anchors = [c for c in cells if legal(c)]
    if len(anchors) < 2:  # no room: drop the walls and shrink the robot to one cell
        static, fp, anchors = frozenset(), ((0, 0),), cells
    k = rng.choice(len(anchors), size=2, replace=False)
    start, goal = anchors[int(k[0])], anchors[int(k[1])]
    maps = []
    left = max(2, int(max_scenarios))
    for _ in range(int(rng.integers(1, 5))):
        if left < 2:
            break
        n = int(rng.integers(2, min(3, left) + 1))
        left -= n
        probs = exact_distribution([int(v) for v in rng.integers(1, 11, size=n)])
        scenarios = []
        for j, p in enumerate(probs):
            count = int(rng.integers(0 if j == 0 else 1, 3))
            obstacles = []
            for _ in range(count):
                size = int(rng.integers(1, 5))
                origin = cells[int(rng.integers(len(cells)))]
                obstacles.append(GridObstacle(blob(rng, size, origin, (w, h))))
            scenarios.append(Scenario(p, tuple(obstacles)))
        maps.append(Map(tuple(scenarios)))
    return GridProblem(width=w, height=h, start=start, goal=(goal,), maps=tuple(maps),
                       static=static, footprint=fp, p_max=p_max)


def random_cnf(rng: np.random.Generator, num_vars: int, ratio: float = SAT_RATIO) -> CNF:
    """A uniform random 3-SAT formula: ``round(ratio * num_vars)`` clauses of 3 distinct variables,
    each negated with probability 1/2 (a ``reductions.CNF``)."""
    m = max(1, round(ratio * num_vars))
    clauses = []
    for _ in range(m):
        vs = rng.choice(num_vars, size=3, replace=False) + 1
        signs = rng.integers(0, 2, size=3) * 2 - 1
        clauses.append(tuple(int(v * s) for v, s in zip(vs, signs, strict=True)))
    return CNF(num_vars, tuple(clauses))
