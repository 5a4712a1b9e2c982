"""The numbers behind the teaching explorer page (``muexact explain``), computed here in Python.

For each truth assignment the page can show, an :class:`ExplorerState` holds the path it draws
(ids of shared drawing segments), the literal of every door or opening the path takes, the exact
``p_coll`` of that path with the Eqs. (1)-(2) terms behind it (per map, which scenarios it hits),
the verdict against ``p_max``, which clauses the assignment satisfies, and the decode of the path.
A model's path is the reduction's own witness (``assignment_to_path``); any other assignment takes
the true literal's opening in each variable gadget and, in a clause barrier none of whose literals
is true, the opening of the clause's first literal: it then hits both scenarios of that variable,
so its risk is above ``p_max`` and it does not decode. Formulas with up to
:data:`MAX_FULL_VARS` variables carry every assignment; larger ones the subset
:func:`carried_assignments` names. The page (``reductions.explorer_page``) only looks these up.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from itertools import product

from muexact.errors import InputError
from muexact.exact.grid import Cell, evaluate_path
from muexact.probability import collision_probability, map_p_coll
from reductions.dimacs import CNF
from reductions.sat_to_grid import (
    HIGH,
    LOW,
    MID,
    Assignment,
    Gadget,
    assignment_to_path,
    decode_path,
    reduce_cnf,
)

#: Formulas with at most this many variables carry all 2^n assignments.
MAX_FULL_VARS = 10
#: For larger formulas: at most this many satisfying assignments (python-sat's) are carried.
SUBSET_MODELS = 16
#: Widest grid (columns) the page draws, and most walls of a scene.
MAX_COLUMNS = 1500
MAX_STRIPS = 120

#: A drawing segment: a polyline (grid cells, or scene (x, y) in metres).
Segment = tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class MapTerm:
    """Eq. (2) for one map and one set of hit scenarios (``mask`` bit ``j`` = scenario ``j``)."""

    hit: tuple[str, ...]  # names of the hit scenarios ("x1", "¬x1")
    probabilities: tuple[Fraction, ...]  # their p_ij
    p_map: Fraction  # sum_j p_ij (1 - prod_k (1 - p^k_ij)), each p^k 0 or 1


@dataclass(frozen=True)
class ExplorerState:
    """What the page shows for one assignment (``key``: ``"1"``/``"0"`` per variable 1..n)."""

    key: str
    segments: tuple[int, ...]  # the path, as ids into Explorer.segments, in order
    doors: tuple[int, ...]  # the literal of the opening/door taken in each gadget/wall
    masks: tuple[int, ...]  # per map: which of its scenarios the path hits (bit mask)
    p_safe: Fraction | None  # prod_i (1 - p_coll,i), Eq. (1)'s product
    p_coll: Fraction | None  # None when no path exists (an empty clause)
    safe: bool  # p_coll <= p_max
    clauses: tuple[bool, ...]  # clause j satisfied by the assignment (from the formula)
    decoded: str  # "v 1 -2 3 0", or "none: <why>"


@dataclass(frozen=True)
class Explorer:
    """Everything the page embeds: the shared drawing data and the carried states."""

    kind: str  # "grid" or "scene"
    cnf: CNF
    p_max: Fraction
    map_names: tuple[str, ...]
    scenario_names: tuple[tuple[str, ...], ...]
    scenario_probs: tuple[tuple[Fraction, ...], ...]
    terms: dict[tuple[int, int], MapTerm]
    segments: tuple[Segment, ...]
    states: tuple[ExplorerState, ...]
    complete: bool  # every assignment carried
    carried: str  # what is carried, in words (shown on the page)
    no_path: str | None = None  # why no assignment has a path (an empty clause), if so


def literal_name(lit: int) -> str:
    """``x3`` / ``¬x3``."""
    return f"x{lit}" if lit > 0 else f"¬x{-lit}"


def key_of(values: Sequence[bool]) -> str:
    """The state key of an assignment: ``"1"`` or ``"0"`` per variable, variable 1 first."""
    return "".join("1" if v else "0" for v in values)


def carried_assignments(cnf: CNF) -> tuple[list[tuple[bool, ...]], bool, str]:
    """The assignments a page carries, whether that is all of them, and a sentence saying which.

    Up to :data:`MAX_FULL_VARS` variables: all ``2^n``. Beyond: all-false, each assignment with
    exactly one variable true, and up to :data:`SUBSET_MODELS` models found by python-sat.
    """
    n = cnf.num_vars
    if n <= MAX_FULL_VARS:
        every = [tuple(bool(b) for b in reversed(bits)) for bits in product((0, 1), repeat=n)]
        return every, True, ("the only assignment" if n == 0 else f"all {2 ** n} assignments")
    chosen = [tuple([False] * n)] + [tuple(v == k for v in range(n)) for k in range(n)]
    models = _models(cnf, SUBSET_MODELS)
    seen = set(chosen)
    chosen += [m for m in models if m not in seen]
    text = (f"{len(chosen)} of the 2^{n} assignments: all false, each with one variable true, "
            f"and {len(models)} satisfying assignment{'s' if len(models) != 1 else ''} found by "
            f"python-sat (the formula has more than {MAX_FULL_VARS} variables)")
    return chosen, False, text


def _models(cnf: CNF, limit: int) -> list[tuple[bool, ...]]:
    from pysat.solvers import Solver

    if any(not c for c in cnf.clauses):
        return []
    out = []
    with Solver(name="minisat22", bootstrap_with=[list(c) for c in cnf.clauses]) as s:
        for model in s.enum_models():
            out.append(Assignment.from_model(model, cnf.num_vars).values)
            if len(out) >= limit:
                break
    return out


def eq2_terms(names: Sequence[Sequence[str]], probs: Sequence[Sequence[Fraction]]
              ) -> dict[tuple[int, int], MapTerm]:
    """Eq. (2) for every map and every set of its scenarios a path may hit (obstacles are
    deterministic: each ``p^k`` is 1 when the path hits the obstacle, else absent)."""
    out = {}
    for i, row in enumerate(probs):
        for mask in range(1 << len(row)):
            hit = [j for j in range(len(row)) if mask >> j & 1]
            terms = [(p, [Fraction(1)] if j in hit else []) for j, p in enumerate(row)]
            out[(i, mask)] = MapTerm(tuple(names[i][j] for j in hit),
                                     tuple(row[j] for j in hit), map_p_coll(terms))
    return out


def risk_of(masks: Sequence[int], terms: dict[tuple[int, int], MapTerm]
            ) -> tuple[Fraction, Fraction]:
    """``(prod_i (1 - p_coll,i), p_coll)`` by Eq. (1) from each map's hit mask."""
    maps = [[(Fraction(1), [terms[(i, m)].p_map])] for i, m in enumerate(masks)]
    p = collision_probability(maps)
    return 1 - p, p


def door_choice(lits: Sequence[int], values: Sequence[bool]) -> int:
    """Which opening of a gadget with literals ``lits`` the page's path takes: the first true
    literal's, else the first (a false literal: the path then hits both sides of a variable)."""
    a = Assignment(tuple(values))
    return next((t for t, lit in enumerate(lits) if a.is_true(lit)), 0)


def clause_truth(cnf: CNF, values: Sequence[bool]) -> tuple[bool, ...]:
    """Whether each clause holds, straight from the formula."""
    a = Assignment(tuple(values))
    return tuple(any(a.is_true(lit) for lit in c) for c in cnf.clauses)


def _grid_segments(gadgets: Sequence[Gadget]) -> list[list[list[Cell]]]:
    """``out[g][t]``: the cells the path visits in gadget ``g`` through its opening ``t`` (as
    ``assignment_to_path`` walks it: down the free column, along the bottom, up, along the top)."""
    out = []
    row = MID
    for g in gadgets:
        x0, x1 = g.x0, g.x0 + g.width - 1
        per = []
        for xo, _lit in g.openings:
            cells = [(x0, y) for y in range(row - 1, LOW - 1, -1)]
            cells += [(x, LOW) for x in range(x0 + 1, xo + 1)]
            cells += [(xo, MID), (xo, HIGH)]
            cells += [(x, HIGH) for x in range(xo + 1, x1 + 2)]
            per.append(cells)
        out.append(per)
        row = HIGH
    return out


def grid_explorer(cnf: CNF, progress: Callable[[int], None] | None = None) -> Explorer:
    """The explorer data of the grid reduction (``reduce_cnf``) of ``cnf``."""
    from reductions.sat_to_grid import predicted_size, reduction_info

    width, _ = predicted_size(cnf)  # before building it
    if width > MAX_COLUMNS:
        raise InputError("formula", f"its grid is {width} columns wide; the explorer "
                                    f"page draws at most {MAX_COLUMNS}")
    problem = reduce_cnf(cnf)
    info = reduction_info(problem)
    gadgets = info.layout.gadgets
    names = tuple(tuple(literal_name(lit) for lit in row) for row in info.scenario_literals)
    probs = problem.scenario_probs
    terms = eq2_terms(names, probs)
    per = _grid_segments(gadgets)
    start = problem.start
    goal_x = problem.width - 1
    tail: list[Cell] = [(goal_x, MID)] if gadgets else []
    segments: list[Segment] = [((float(start[0]), float(start[1])),)]
    ids: list[list[int]] = []
    for cells_by_t in per:
        ids.append([])
        for cells in cells_by_t:
            ids[-1].append(len(segments))
            segments.append(tuple((float(x), float(y)) for x, y in cells))
    segments.append(tuple((float(x), float(y)) for x, y in tail))
    empty = next((k for k, c in enumerate(cnf.clauses) if not c), None)
    no_path = (None if empty is None else
               f"clause c{empty + 1} is empty: its barrier is a solid wall, so no path reaches "
               f"the goal under any assignment")
    carried, complete, text = carried_assignments(cnf)
    states = []
    for k, values in enumerate(carried):
        if progress is not None:
            progress(k)
        truth = clause_truth(cnf, values)
        if no_path is not None:
            states.append(ExplorerState(key_of(values), (), (), (0,) * cnf.num_vars, None, None,
                                        False, truth, "none: no path reaches the goal"))
            continue
        choice = [door_choice([lit for _, lit in g.openings], values) for g in gadgets]
        seg_ids = (0, *(ids[g][t] for g, t in enumerate(choice)), len(segments) - 1)
        path = [c for s in seg_ids for c in segments[s]]
        cells = [(int(x), int(y)) for x, y in path]
        if all(truth):  # a model: the page draws the reduction's own witness path
            assert cells == list(assignment_to_path(problem, values)), "witness path mismatch"
        ev = evaluate_path(problem, cells)
        assert ev.legal and ev.p_coll is not None, ev.reason
        masks = tuple(sum(1 << j for (i2, j) in ev.hit_scenarios if i2 == i)
                      for i in range(len(problem.maps)))
        p_safe, p = risk_of(masks, terms)
        assert p == ev.p_coll, (p, ev.p_coll)  # Eqs. (1)-(2) term by term = evaluate_path
        d = decode_path(problem, cells)
        decoded = d.assignment.dimacs() if d.ok and d.assignment else f"none: {d.reason}"
        doors = tuple(gadgets[g].openings[t][1] for g, t in enumerate(choice))
        states.append(ExplorerState(key_of(values), seg_ids, doors, masks, p_safe, p,
                                    p <= problem.p_max, truth, decoded))
    return Explorer("grid", cnf, problem.p_max, tuple(m.name or f"map {i}" for i, m in
                                                      enumerate(problem.maps)),
                    names, probs, terms, tuple(segments), tuple(states), complete, text, no_path)
