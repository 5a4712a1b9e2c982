"""Eqs. (1)-(2): agreement with direct enumeration, monotonicity, invariances, number types."""

from __future__ import annotations

import itertools
from fractions import Fraction as F

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from muexact.interval import Interval
from muexact.probability import (
    collision_probability,
    map_p_coll,
    p_coll_from_hits,
    scenario_p_coll,
)


@st.composite
def map_probs(draw: st.DrawFn) -> list[list[F]]:
    """Random maps, each a list of exact scenario probabilities summing to 1."""
    maps = []
    for _ in range(draw(st.integers(0, 4))):
        weights = draw(st.lists(st.integers(0, 9), min_size=1, max_size=4))
        if sum(weights) == 0:
            weights[0] = 1
        total = sum(weights)
        maps.append([F(w, total) for w in weights])
    return maps


@st.composite
def probs_and_hits(draw: st.DrawFn) -> tuple[list[list[F]], set[tuple[int, int]]]:
    maps = draw(map_probs())
    hits = {(i, j) for i, m in enumerate(maps) for j in range(len(m)) if draw(st.booleans())}
    return maps, hits


def enumerate_joint(maps: list[list[F]], hits: set[tuple[int, int]]) -> F:
    """Sum over every joint outcome (one scenario per map) of its probability times collision."""
    total = F(0)
    for choice in itertools.product(*[range(len(m)) for m in maps]):
        prob = F(1)
        for i, j in enumerate(choice):
            prob *= maps[i][j]
        if any((i, j) in hits for i, j in enumerate(choice)):
            total += prob
    return total


@settings(max_examples=200, deadline=None)
@given(probs_and_hits())
def test_hits_formula_equals_enumeration(data: tuple[list[list[F]], set[tuple[int, int]]]) -> None:
    maps, hits = data
    got = p_coll_from_hits(maps, hits)
    assert isinstance(got, F)
    assert got == enumerate_joint(maps, hits)


@st.composite
def obstacle_model(draw: st.DrawFn) -> list[list[tuple[F, list[F]]]]:
    maps = draw(map_probs())
    out = []
    for m in maps:
        terms = []
        for p in m:
            obs = draw(st.lists(st.fractions(min_value=0, max_value=1, max_denominator=12),
                                max_size=3))
            terms.append((p, obs))
        out.append(terms)
    return out


def enumerate_obstacles(model: list[list[tuple[F, list[F]]]]) -> F:
    """Joint enumeration over scenarios and over each obstacle's hit/miss outcome."""
    total = F(0)
    for choice in itertools.product(*[range(len(m)) for m in model]):
        prob = F(1)
        obstacles: list[F] = []
        for i, j in enumerate(choice):
            p, obs = model[i][j]
            prob *= p
            obstacles.extend(obs)
        if prob == 0:
            continue
        for outcome in itertools.product((False, True), repeat=len(obstacles)):
            q = F(1)
            for hit, pk in zip(outcome, obstacles, strict=True):
                q *= pk if hit else 1 - pk
            if any(outcome):
                total += prob * q
    return total


@pytest.mark.slow
@settings(max_examples=100, deadline=None)
@given(obstacle_model())
def test_general_formula_equals_enumeration(model: list[list[tuple[F, list[F]]]]) -> None:
    assert collision_probability(model) == enumerate_obstacles(model)


@settings(max_examples=25, deadline=None)
@given(obstacle_model())
def test_each_equation_equals_enumeration(model: list[list[tuple[F, list[F]]]]) -> None:
    """The quick slice of the enumeration oracle, equation by equation, with the default
    ``one`` (Eq. (1) over maps, Eq. (2) for a map, the product rule for a scenario)."""
    assert collision_probability(model) == enumerate_obstacles(model)
    for terms in model:
        assert map_p_coll(terms) == enumerate_obstacles([terms])
        for _, obs in terms:
            assert scenario_p_coll(obs) == enumerate_obstacles([[(F(1), obs)]])


@settings(max_examples=150, deadline=None)
@given(probs_and_hits(), st.data())
def test_monotone_in_hit_set(data: tuple[list[list[F]], set[tuple[int, int]]],
                             more: st.DataObject) -> None:
    maps, hits = data
    all_pairs = [(i, j) for i, m in enumerate(maps) for j in range(len(m))]
    extra = more.draw(st.sets(st.sampled_from(all_pairs)) if all_pairs else st.just(set()))
    assert p_coll_from_hits(maps, hits) <= p_coll_from_hits(maps, hits | extra)


@pytest.mark.slow
@settings(max_examples=100, deadline=None)
@given(obstacle_model(), st.randoms(use_true_random=False))
def test_invariant_under_reordering(model: list[list[tuple[F, list[F]]]], rnd) -> None:  # type: ignore[no-untyped-def]
    shuffled = [list(m) for m in model]
    for m in shuffled:
        rnd.shuffle(m)
    rnd.shuffle(shuffled)
    assert collision_probability(shuffled) == collision_probability(model)


def test_edge_cases() -> None:
    # no maps: nothing can be hit
    assert p_coll_from_hits([], set()) == 0
    # a map with a single scenario of probability 1, hit: certain collision
    assert p_coll_from_hits([[F(1)]], {(0, 0)}) == 1
    # a scenario with no obstacles never collides
    assert collision_probability([[(F(1, 2), []), (F(1, 2), [])]]) == 0
    # p = 0 scenarios contribute nothing even when hit
    assert p_coll_from_hits([[F(0), F(1)]], {(0, 0)}) == 0


def test_floats_and_intervals() -> None:
    model_f = [[(0.5, [1.0]), (0.5, [0.25])], [(1.0, [0.5])]]
    got = collision_probability(model_f)
    assert isinstance(got, float)
    exact = collision_probability([[(F(1, 2), [F(1)]), (F(1, 2), [F(1, 4)])], [(F(1), [F(1, 2)])]])
    assert abs(got - float(exact)) < 1e-12
    lo = collision_probability([[(F(1, 2), [F(1, 10)])], [(F(1), [F(1, 5)])]])
    hi = collision_probability([[(F(1, 2), [F(3, 10)])], [(F(1), [F(2, 5)])]])
    iv = collision_probability([[(F(1, 2), [Interval(F(1, 10), F(3, 10))])],
                                [(F(1), [Interval(F(1, 5), F(2, 5))])]])
    assert isinstance(iv, Interval)
    assert (iv.lower, iv.upper) == (lo, hi)
