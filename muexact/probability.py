"""Eqs. (1)-(2) of the paper: a path's collision probability from per-obstacle probabilities.

The functions are generic in the number type: ``fractions.Fraction`` in gives an exact
``Fraction`` out (no float is ever created), floats give floats, and ``muexact.Interval`` gives
the exact range of ``p_coll`` over the given per-obstacle ranges (the formula is monotone).
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Sequence
from fractions import Fraction
from typing import Any, TypeVar

P = TypeVar("P")

#: A map's data for Eq. (2): one ``(p_ij, [p^k_ij for each obstacle k])`` pair per scenario.
MapTerms = Sequence[tuple[Any, Sequence[Any]]]


def scenario_p_coll(obstacle_probs: Iterable[P], one: Any = 1) -> Any:
    """``1 - prod_k (1 - p^k)``: the probability that a true scenario's obstacles are hit."""
    miss: Any = one
    for q in obstacle_probs:
        miss = miss * (one - q)
    return one - miss


def map_p_coll(terms: MapTerms, one: Any = 1) -> Any:
    """Eq. (2): ``sum_j p_ij * (1 - prod_k (1 - p^k_ij))`` for one map."""
    total: Any = 0
    for p, obstacle_probs in terms:
        total = total + p * scenario_p_coll(obstacle_probs, one)
    return total


def collision_probability(maps: Iterable[MapTerms], one: Any = 1) -> Any:
    """Eq. (1): ``1 - prod_i (1 - p_coll,i)`` over independent maps.

    >>> from fractions import Fraction as F
    >>> collision_probability([[(F(1, 2), [F(1)]), (F(1, 2), [])], [(F(1), [F(1, 3)])]])
    Fraction(2, 3)
    """
    safe: Any = one
    for terms in maps:
        safe = safe * (one - map_p_coll(terms, one))
    return one - safe


def p_coll_from_hits(
    scenario_probs: Sequence[Sequence[Any]], hit: Collection[tuple[int, int]]
) -> Any:
    """Deterministic case: every ``p^k`` is 0 or 1; a map contributes the mass of its hit scenarios.

    ``scenario_probs[i][j]`` is ``p_ij``; ``hit`` holds the ``(i, j)`` of scenarios the path hits.

    >>> from fractions import Fraction as F
    >>> p_coll_from_hits([[F(1, 2), F(1, 2)], [F(3, 10), F(7, 10)]], {(0, 0), (1, 1)})
    Fraction(17, 20)
    """
    safe: Any = Fraction(1)
    for i, probs in enumerate(scenario_probs):
        mass: Any = 0
        for j, p in enumerate(probs):
            if (i, j) in hit:
                mass = mass + p
        safe = safe * (1 - mass)
    return 1 - safe
