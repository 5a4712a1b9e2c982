"""Built-in example problems (used by ``muexact demo``, the docs and the tests)."""

from __future__ import annotations

from fractions import Fraction as F

from muexact.exact.grid import Cell, GridObstacle, GridProblem
from muexact.model import Map, Scenario


def demo_grid() -> GridProblem:
    """A 7 x 5 MUFPP-S instance: a wall at x = 3 with two doors, each perhaps blocked.

    Map ``lidar``: the upper door (3, 3) is blocked with p = 1/10, else nothing was injected.
    Map ``cameras`` (two sensors disagree, p = 1/2 each): either the lower door (3, 1) is blocked,
    or there is an obstacle at (5, 3) just before the goal. With ``p_max = 1/4`` the lower door
    (risk 1/2) is out, and a safe path takes the upper door and steps round (5, 3): risk 1/10.
    """
    wall = frozenset((3, y) for y in range(5) if y not in (1, 3))
    lidar = Map((
        Scenario(F(1, 10), (GridObstacle(frozenset({(3, 3)})),), "upper door blocked"),
        Scenario(F(9, 10), (), "nothing injected"),
    ), "lidar")
    cameras = Map((
        Scenario(F(1, 2), (GridObstacle(frozenset({(3, 1)})),), "lower door blocked"),
        Scenario(F(1, 2), (GridObstacle(frozenset({(5, 3)})),), "obstacle before the goal"),
    ), "cameras")
    return GridProblem(
        width=7, height=5, start=(0, 0), goal=((6, 4),), maps=(lidar, cameras),
        static=wall, p_max=F(1, 4),
        extra={"name": "demo: two doors", "about": "the built-in example of muexact demo"},
    )


def demo_path() -> list[Cell]:
    """A shortest safe path of :func:`demo_grid` (10 moves, ``p_coll = 1/10``)."""
    return [(0, 0), (0, 1), (0, 2), (0, 3), (1, 3), (2, 3), (3, 3), (4, 3), (4, 4), (5, 4), (6, 4)]
