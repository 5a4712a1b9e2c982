"""The seeded non-reduction benchmark grids of issue 4: 64 x 64, blobs of scenario obstacles.

Each instance: 64 x 64 cells, 10% of the cells static (chosen at random, never the start or the
goal), a single-cell footprint, start (0, 0), goal (63, 63), 20 maps of 2-4 scenarios with random
integer weights 1..10 normalised to exact probabilities, each scenario 1-3 obstacles, each
obstacle a random 4-connected blob of 5-30 cells, ``p_max = 3/10``. Instance ``k`` uses
``numpy.random.default_rng(seed + k)``.

    python benchmarks/random_grids.py --count 20 --out benchmarks/results/grids
"""

from __future__ import annotations

import argparse
from fractions import Fraction
from pathlib import Path

import numpy as np

from muexact.exact.grid import GridObstacle, GridProblem
from muexact.exact.gridio import dump_grid
from muexact.model import Map, Scenario
from muexact.oracle.instances import blob

SIDE = 64


def _blob(rng: np.random.Generator, size: int) -> frozenset[tuple[int, int]]:
    """A random 4-connected set of ``size`` cells grown from a uniform seed cell."""
    x, y = (int(v) for v in rng.integers(0, SIDE, size=2))
    return blob(rng, size, (x, y), (SIDE, SIDE))


def random_grid(seed: int) -> GridProblem:
    """Instance ``seed`` of the benchmark family (deterministic in ``seed``).

    >>> p = random_grid(0)
    >>> (p.width, p.height, len(p.maps), len(p.static), str(p.p_max))
    (64, 64, 20, 410, '3/10')
    """
    rng = np.random.default_rng(seed)
    start, goal = (0, 0), (SIDE - 1, SIDE - 1)
    free = [(x, y) for y in range(SIDE) for x in range(SIDE) if (x, y) not in (start, goal)]
    k_static = round(0.1 * SIDE * SIDE)
    static = frozenset(free[int(i)] for i in rng.choice(len(free), size=k_static, replace=False))
    maps = []
    for i in range(20):
        k = int(rng.integers(2, 5))
        weights = [int(w) for w in rng.integers(1, 11, size=k)]
        total = sum(weights)
        scenarios = []
        for j, w in enumerate(weights):
            obstacles = tuple(GridObstacle(_blob(rng, int(rng.integers(5, 31))))
                              for _ in range(int(rng.integers(1, 4))))
            scenarios.append(Scenario(Fraction(w, total), obstacles, f"m{i}s{j}"))
        maps.append(Map(tuple(scenarios), f"map{i}"))
    return GridProblem(
        width=SIDE, height=SIDE, start=start, goal=(goal,), maps=tuple(maps), static=static,
        p_max=Fraction(3, 10), extra={"name": f"random 64x64 grid, seed {seed}"},
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--count", type=int, default=20)
    ap.add_argument("--out", type=Path, required=True, help="directory for the .json files")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for k in range(args.count):
        dump_grid(random_grid(args.seed + k), args.out / f"grid64-{args.seed + k:03d}.json")


if __name__ == "__main__":
    main()
