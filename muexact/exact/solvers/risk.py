"""Exact risk arithmetic on scenario bitmasks: ``p_coll`` of hit sets, minimal too-risky subsets.

Scenario ``k`` (maps in order, scenarios in order) is bit ``1 << k``; a set of scenarios is a
Python int. Everything here is exact ``Fraction`` arithmetic (Eqs. (1)-(2)): the masses of the
scenarios hit in one map add up, and the maps combine as ``1 - prod(1 - mass_i)``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from fractions import Fraction

from muexact.exact.grid import GridProblem


def bits(mask: int) -> Iterator[int]:
    """The indices of the set bits of ``mask``, lowest first."""
    while mask:
        low = mask & -mask
        yield low.bit_length() - 1
        mask ^= low


class Scenarios:
    """The scenarios of a problem as indices, with exact, cached ``p_coll`` of hit sets."""

    def __init__(self, problem: GridProblem) -> None:
        keys: list[tuple[int, int]] = []
        probs: list[Fraction] = []
        map_of: list[int] = []
        for i, m in enumerate(problem.maps):
            for j, s in enumerate(m.scenarios):
                keys.append((i, j))
                probs.append(s.p)
                map_of.append(i)
        self.keys = tuple(keys)
        self.probs = tuple(probs)
        self.map_of = tuple(map_of)
        self.n_maps = len(problem.maps)
        self.n = len(keys)
        self.index = {k: n for n, k in enumerate(keys)}
        self._cache: dict[int, Fraction] = {}

    def p_coll(self, mask: int) -> Fraction:
        """Exact Eqs. (1)-(2) for a path hitting exactly the scenarios in ``mask``."""
        got = self._cache.get(mask)
        if got is not None:
            return got
        mass: dict[int, Fraction] = {}
        for k in bits(mask):
            i = self.map_of[k]
            mass[i] = mass.get(i, Fraction(0)) + self.probs[k]
        safe = Fraction(1)
        for v in mass.values():
            safe *= 1 - v
        p = 1 - safe
        if len(self._cache) < 1_000_000:
            self._cache[mask] = p
        return p

    def keys_of(self, mask: int) -> frozenset[tuple[int, int]]:
        """The ``(i, j)`` pairs of a mask."""
        return frozenset(self.keys[k] for k in bits(mask))

    def minimal_subset(self, mask: int, too_risky: Callable[[Fraction], bool]) -> int:
        """A subset of ``mask`` that is still ``too_risky`` and loses that when any bit is dropped.

        Greedy: try to drop the least probable scenarios first, so the clause keeps few, heavy
        scenarios. ``p_coll`` is monotone in the hit set, so one pass gives a minimal subset.
        Each trial updates one map's factor of ``prod (1 - mass_i)`` (exact), not the whole sum.
        """
        acc = RiskSum(self, mask)
        cur = mask
        for k in sorted(bits(mask), key=lambda k: self.probs[k]):
            if too_risky(acc.p_without(k)):
                acc.remove(k)
                cur &= ~(1 << k)
        return cur


class RiskSum:
    """``p_coll`` of a hit set kept as per-map masses, for cheap exact one-scenario changes."""

    def __init__(self, scen: Scenarios, mask: int) -> None:
        self.scen = scen
        self.mass: dict[int, Fraction] = {}
        for k in bits(mask):
            i = scen.map_of[k]
            self.mass[i] = self.mass.get(i, Fraction(0)) + scen.probs[k]
        self.zeros = 0  # maps whose factor 1 - mass is 0
        self.prod = Fraction(1)  # product of the nonzero factors
        for m in self.mass.values():
            if m == 1:
                self.zeros += 1
            else:
                self.prod *= 1 - m

    def p(self) -> Fraction:
        """The current ``p_coll``."""
        return Fraction(1) if self.zeros else 1 - self.prod

    def _with(self, i: int, new_mass: Fraction) -> tuple[int, Fraction]:
        old = self.mass.get(i, Fraction(0))
        zeros, prod = self.zeros, self.prod
        if old == 1:
            zeros -= 1
        else:
            prod = prod / (1 - old)
        if new_mass == 1:
            zeros += 1
        else:
            prod = prod * (1 - new_mass)
        return zeros, prod

    def p_with(self, k: int) -> Fraction:
        """``p_coll`` after adding scenario ``k`` (not in the set)."""
        i = self.scen.map_of[k]
        zeros, prod = self._with(i, self.mass.get(i, Fraction(0)) + self.scen.probs[k])
        return Fraction(1) if zeros else 1 - prod

    def p_without(self, k: int) -> Fraction:
        """``p_coll`` after removing scenario ``k`` (in the set)."""
        i = self.scen.map_of[k]
        zeros, prod = self._with(i, self.mass[i] - self.scen.probs[k])
        return Fraction(1) if zeros else 1 - prod

    def remove(self, k: int) -> None:
        """Remove scenario ``k`` (in the set)."""
        i = self.scen.map_of[k]
        new = self.mass[i] - self.scen.probs[k]
        self.zeros, self.prod = self._with(i, new)
        self.mass[i] = new

