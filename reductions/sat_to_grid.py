"""The CNF -> MUFPP-S reduction of the paper's Appendix (Fig. 4), with witness maps both ways.

The instance is a strip three cells high. Each *gadget* (one per variable, then one per clause)
is a barrier: the middle row is static except for one *opening* cell per literal, and each
opening is a single-cell obstacle of the scenario of its literal. The robot runs along the bottom
row under the barrier, goes up through one opening and continues along the top row; a free
column between gadgets brings it back down. Every path from the start (left) to the goal (right)
occupies an opening of every gadget, so it hits at least one literal's scenario per variable and
per clause; ``p_coll <= p_max = 1 - (1/2)^n`` forbids hitting both scenarios of a variable. See
``docs/reduction.md`` for the layout formulas and the correctness argument.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from muexact import jsonio
from muexact.errors import InputError, ParameterError, PathError
from muexact.exact.grid import MAX_CELLS, MAX_SIDE, Cell, GridObstacle, GridProblem, evaluate_path
from muexact.exact.solution import Solution
from muexact.model import Map, Scenario
from reductions.dimacs import CNF, check_size

#: The value of ``extra["reduction"]["kind"]`` in reduced instances.
KIND = "cnf-to-mufpp-s/1"
#: Height of every reduced instance; rows of the strip.
HEIGHT = 3
LOW, MID, HIGH = 0, 1, 2

_HALF = Fraction(1, 2)


@dataclass(frozen=True)
class Gadget:
    """One barrier of the strip: columns ``x0 .. x0 + width - 1``, openings on the middle row.

    ``kind`` is ``"variable"`` (``index`` = the variable, 1-based) or ``"clause"`` (``index`` =
    the clause, 0-based); ``openings`` pairs each opening column with its literal.
    """

    kind: str
    index: int
    x0: int
    width: int
    openings: tuple[tuple[int, int], ...]

    def to_json(self) -> dict[str, Any]:
        """``{"kind", "variable"|"clause", "x0", "width", "openings": [{"cell", "literal"}]}``."""
        key = "variable" if self.kind == "variable" else "clause"
        return {
            "kind": self.kind, key: self.index, "x0": self.x0, "width": self.width,
            "openings": [{"cell": [x, MID], "literal": lit} for x, lit in self.openings],
        }


@dataclass(frozen=True)
class Layout:
    """Where every gadget of a formula goes: ``width`` columns by :data:`HEIGHT` rows."""

    width: int
    gadgets: tuple[Gadget, ...]

    @property
    def start(self) -> Cell:
        """The start anchor: the middle of the first column."""
        return (0, MID)

    @property
    def goal(self) -> Cell:
        """The goal anchor: the middle of the last column."""
        return (self.width - 1, MID)


@dataclass(frozen=True)
class Assignment:
    """A truth assignment: ``values[v - 1]`` is the value of variable ``v``.

    >>> Assignment((True, False, True)).dimacs()
    'v 1 -2 3 0'
    """

    values: tuple[bool, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", tuple(bool(v) for v in self.values))

    @property
    def num_vars(self) -> int:
        """Number of variables assigned."""
        return len(self.values)

    def literals(self) -> tuple[int, ...]:
        """The true literal of every variable, in variable order (``(1, -2, 3)``)."""
        return tuple(v if b else -v for v, b in enumerate(self.values, start=1))

    def is_true(self, literal: int) -> bool:
        """Whether ``literal`` is true under this assignment."""
        return self.values[abs(literal) - 1] == (literal > 0)

    def dimacs(self) -> str:
        """The assignment as a DIMACS solution line, ``v 1 -2 3 0``."""
        return " ".join(["v", *(str(x) for x in self.literals()), "0"])

    @classmethod
    def from_model(cls, model: Iterable[int], num_vars: int) -> Assignment:
        """From signed literals (a python-sat model); variables not mentioned are false.

        >>> Assignment.from_model([-1, 2], 3).values
        (False, True, False)
        """
        values = [False] * num_vars
        seen: dict[int, int] = {}
        for lit in model:
            if isinstance(lit, bool) or not isinstance(lit, int) or lit == 0:
                raise ParameterError("assignment", f"{lit!r} is not a nonzero integer literal")
            v = abs(lit)
            if v > num_vars:
                continue  # auxiliary variables of a solver are ignored
            if seen.get(v, lit) != lit:
                raise ParameterError("assignment", f"variable {v} is given both values")
            seen[v] = lit
            values[v - 1] = lit > 0
        return cls(tuple(values))


@dataclass(frozen=True)
class ReductionInfo:
    """What a reduced instance records about its formula (``extra["reduction"]``).

    ``scenario_literals[i][j]`` is the literal that scenario ``j`` of map ``i`` stands for.
    """

    cnf: CNF
    scenario_literals: tuple[tuple[int, ...], ...]
    layout: Layout


@dataclass(frozen=True)
class Decoding:
    """The outcome of decoding a path: ``ok`` when it is legal, within ``p_max`` and a model.

    ``reason`` says what failed; ``assignment`` is set whenever the path is legal and hits no
    variable's two scenarios, and ``falsified_clause`` names a clause it leaves false, if any.
    """

    ok: bool
    reason: str | None
    assignment: Assignment | None
    p_coll: Fraction | None
    falsified_clause: int | None = None


# ---------------------------------------------------------------------------- construction
def distinct_literals(clause: Sequence[int]) -> tuple[int, ...]:
    """The clause's literals with repeats removed, in order of first appearance (one opening each).

    >>> distinct_literals((3, -1, 3))
    (3, -1)
    """
    return tuple(dict.fromkeys(clause))


def layout(cnf: CNF) -> Layout:
    """Place the gadgets: variables ``1..n`` first, then clauses in input order.

    A gadget with ``k`` openings is ``2k + 2`` columns wide; one free goal column closes the
    strip, so ``width = 1 + sum(2 k_g + 2)``.

    >>> layout(CNF(1, ((1,),))).width
    11
    """
    gadgets: list[Gadget] = []
    x0 = 0
    for v in range(1, cnf.num_vars + 1):
        gadgets.append(Gadget("variable", v, x0, 6, ((x0 + 2, v), (x0 + 4, -v))))
        x0 += 6
    for k, clause in enumerate(cnf.clauses):
        lits = distinct_literals(clause)
        w = 2 * len(lits) + 2
        gadgets.append(Gadget("clause", k, x0, w,
                              tuple((x0 + 2 + 2 * t, lit) for t, lit in enumerate(lits))))
        x0 += w
    return Layout(x0 + 1, tuple(gadgets))


def predicted_size(cnf: CNF) -> tuple[int, int]:
    """``(width, height)`` of ``reduce_cnf(cnf)``: ``(1 + 6n + 2m + 2L, 3)``, ``L`` = distinct
    literal occurrences (repeats within a clause counted once).

    >>> predicted_size(CNF(3, ((1, -2, -3), (-1, -2, 3))))
    (35, 3)
    """
    n, m = cnf.num_vars, cnf.num_clauses
    total = sum(len(distinct_literals(c)) for c in cnf.clauses)
    return (1 + 6 * n + 2 * m + 2 * total, HEIGHT)


def reduce_cnf(cnf: CNF, name: str | None = None) -> GridProblem:
    """Build the MUFPP-S instance of ``cnf``: feasible iff ``cnf`` is satisfiable.

    One map per variable ``v`` with scenarios ``x{v}`` (the positive literal) and ``-x{v}``, each
    with probability 1/2 and ``1 + N(l)`` single-cell obstacles; ``p_max = 1 - (1/2)^n``.
    The instance records the formula and the literal of every scenario in
    ``extra["reduction"]`` (see ``docs/reduction.md``).

    >>> from reductions import CNF, reduce_cnf
    >>> prob = reduce_cnf(CNF(3, ((1, -2, -3), (-1, -2, 3))))
    >>> (prob.width, prob.height, str(prob.p_max))
    (35, 3, '7/8')
    """
    if not isinstance(cnf, CNF):
        raise ParameterError("cnf", f"expected a reductions.CNF, got {type(cnf).__name__}")
    check_size(cnf.num_vars, cnf.num_clauses, "formula")
    w, h = predicted_size(cnf)
    if w > MAX_SIDE or w * h > MAX_CELLS:
        raise InputError("formula", f"the instance would be {jsonio.brief(w)} x {h} cells, "
                                    "above the grid "
                                    f"limits ({MAX_SIDE} per side, {MAX_CELLS} cells)")
    lay = layout(cnf)
    n = cnf.num_vars
    static: set[Cell] = set()
    cells: list[list[list[Cell]]] = [[[], []] for _ in range(n)]
    for g in lay.gadgets:
        x0, x1 = g.x0, g.x0 + g.width - 1
        static.add((x0 + 1, HIGH))
        static.add((x1, LOW))
        static.update((x, MID) for x in range(x0 + 1, x1 + 1, 2))
        for x, lit in g.openings:
            cells[abs(lit) - 1][0 if lit > 0 else 1].append((x, MID))
    maps = tuple(
        Map((
            Scenario(_HALF, tuple(GridObstacle(frozenset((c,))) for c in cells[v - 1][0]),
                     f"x{v}"),
            Scenario(_HALF, tuple(GridObstacle(frozenset((c,))) for c in cells[v - 1][1]),
                     f"-x{v}"),
        ), f"x{v}")
        for v in range(1, n + 1)
    )
    extra: dict[str, Any] = {
        "name": name or f"CNF -> MUFPP-S ({n} variables, {cnf.num_clauses} clauses)",
        "reduction": reduction_record(cnf, lay),
    }
    return GridProblem(
        width=lay.width, height=HEIGHT, start=lay.start, goal=(lay.goal,), maps=maps,
        static=frozenset(static), footprint=((0, 0),), p_max=1 - _HALF ** n, extra=extra,
    )


def reduction_record(cnf: CNF, lay: Layout) -> dict[str, Any]:
    """The JSON object stored as ``extra["reduction"]`` of a reduced instance."""
    return {
        "kind": KIND,
        "variables": cnf.num_vars,
        "clauses": [list(c) for c in cnf.clauses],
        "maps": [{"variable": v, "scenarios": [v, -v]} for v in range(1, cnf.num_vars + 1)],
        "gadgets": [g.to_json() for g in lay.gadgets],
    }


# ---------------------------------------------------------------------------- reading it back
def _int(value: Any, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(where, f"expected an integer, got {jsonio.show(value)}")
    return value


def reduction_info(problem: GridProblem) -> ReductionInfo:
    """Read and validate ``extra["reduction"]`` of a reduced instance (InputError if absent/bad).

    >>> from reductions import CNF, reduce_cnf
    >>> reduction_info(reduce_cnf(CNF(1, ((1,),)))).scenario_literals
    ((1, -1),)
    """
    rec = problem.extra.get("reduction")
    if not isinstance(rec, Mapping):
        raise InputError("/reduction", "not a reduced instance (no \"reduction\" object); "
                                       "build one with muexact reduce")
    if rec.get("kind") != KIND:
        raise InputError("/reduction/kind", f"expected {KIND!r}, got {rec.get('kind')!r}")
    n = _int(rec.get("variables"), "/reduction/variables")
    raw_clauses = rec.get("clauses")
    if not isinstance(raw_clauses, list):
        raise InputError("/reduction/clauses", "expected an array of clauses")
    clauses = []
    for k, c in enumerate(raw_clauses):
        if not isinstance(c, list):
            raise InputError(f"/reduction/clauses/{k}", "expected an array of literals")
        clauses.append(tuple(_int(x, f"/reduction/clauses/{k}") for x in c))
    try:
        cnf = CNF(n, tuple(clauses))
    except InputError as exc:
        raise InputError(f"/reduction/{exc.where}", exc.problem) from None
    raw_maps = rec.get("maps")
    if not isinstance(raw_maps, list) or len(raw_maps) != len(problem.maps):
        raise InputError("/reduction/maps", f"expected an array with one entry per map "
                                            f"({len(problem.maps)})")
    lits: list[tuple[int, ...]] = []
    for i, m in enumerate(raw_maps):
        where = f"/reduction/maps/{i}/scenarios"
        sc = m.get("scenarios") if isinstance(m, Mapping) else None
        if not isinstance(sc, list) or len(sc) != len(problem.maps[i].scenarios):
            raise InputError(where, "expected one literal per scenario of the map")
        row = tuple(_int(x, where) for x in sc)
        for x in row:
            if x == 0 or abs(x) > n:
                raise InputError(where, f"literal {jsonio.brief(x)} is not one of the "
                                        f"{jsonio.brief(n)} variables")
        lits.append(row)
    width, height = predicted_size(cnf)  # before layout(): the record may claim 10**30 variables
    if (width, height) != (problem.width, problem.height):
        raise InputError("/width", f"a reduced instance of this formula is {jsonio.brief(width)} x "
                                   f"{height}, not {problem.width} x {problem.height}")
    return ReductionInfo(cnf, tuple(lits), layout(cnf))


def as_assignment(value: Assignment | Sequence[bool] | Iterable[int], num_vars: int) -> Assignment:
    """Accept an :class:`Assignment`, a list of booleans, or signed literals (a pysat model)."""
    if isinstance(value, Assignment):
        a = value
    else:
        items = list(value)
        if items and all(isinstance(b, bool) for b in items):
            a = Assignment(tuple(bool(b) for b in items))
        else:
            a = Assignment.from_model(items, num_vars)
    if a.num_vars != num_vars:
        raise ParameterError("assignment", f"assigns {a.num_vars} variables, the formula has "
                                           f"{num_vars}")
    return a


# ---------------------------------------------------------------------------- witness maps
def assignment_to_path(
    problem: GridProblem, assignment: Assignment | Sequence[bool] | Iterable[int]
) -> tuple[Cell, ...]:
    """The witness path of a satisfying assignment: legal, with ``p_coll <= p_max``.

    In each variable gadget it takes the opening of the true literal, in each clause barrier the
    opening of the clause's first true literal, so it hits exactly one scenario per map.
    Raises ParameterError when the assignment falsifies a clause.

    >>> from reductions import CNF, reduce_cnf
    >>> prob = reduce_cnf(CNF(1, ((1,),)))
    >>> assignment_to_path(prob, [1])[:4]
    ((0, 1), (0, 0), (1, 0), (2, 0))
    """
    info = reduction_info(problem)
    a = as_assignment(assignment, info.cnf.num_vars)
    bad = info.cnf.first_falsified(a.values)
    if bad is not None:
        raise ParameterError("assignment", f"falsifies clause {bad + 1} "
                                           f"{list(info.cnf.clauses[bad])}")
    path: list[Cell] = [info.layout.start]
    row = MID
    for g in info.layout.gadgets:
        x0, x1 = g.x0, g.x0 + g.width - 1
        xo = next(x for x, lit in g.openings if a.is_true(lit))
        # down the free column, along the bottom row, up through the opening, along the top row
        path.extend((x0, y) for y in range(row - 1, LOW - 1, -1))
        path.extend((x, LOW) for x in range(x0 + 1, xo + 1))
        path.extend(((xo, MID), (xo, HIGH)))
        path.extend((x, HIGH) for x in range(xo + 1, x1 + 1))
        path.append((x1 + 1, HIGH))
        row = HIGH
    gx = info.layout.goal[0]
    step = -1 if row > MID else 1
    path.extend((gx, y) for y in range(row + step, MID + step, step))
    return tuple(path)


def witness_solution(
    problem: GridProblem, assignment: Assignment | Sequence[bool] | Iterable[int]
) -> Solution:
    """A ``feasible`` :class:`~muexact.exact.solution.Solution` carrying the witness path and its
    exact ``p_coll`` and cost (as ``muexact check`` expects)."""
    path = assignment_to_path(problem, assignment)
    ev = evaluate_path(problem, path)
    return Solution(status="feasible", path=path, p_coll=ev.p_coll, cost=ev.cost,
                    method="reductions.assignment_to_path")


def decode_path(problem: GridProblem, path: Sequence[Sequence[int]]) -> Decoding:
    """Replay ``path`` on a reduced instance and read the assignment off the scenarios it hits.

    Variable ``v`` is true when the path hits the scenario of literal ``v``, false when it hits
    that of ``-v`` (a variable with neither, impossible on a legal path, is reported false).

    >>> from reductions import CNF, reduce_cnf
    >>> prob = reduce_cnf(CNF(1, ((-1,),)))
    >>> decode_path(prob, assignment_to_path(prob, [False])).assignment.dimacs()
    'v -1 0'
    """
    info = reduction_info(problem)
    ev = evaluate_path(problem, path)
    if not ev.legal or ev.p_coll is None:
        return Decoding(False, f"the path is illegal: {ev.reason}", None, None)
    if ev.p_coll > problem.p_max:
        return Decoding(False, f"p_coll {jsonio.brief(ev.p_coll)} > p_max "
                        f"{jsonio.brief(problem.p_max)}", None, ev.p_coll)
    values: list[bool | None] = [None] * info.cnf.num_vars
    for i, j in sorted(ev.hit_scenarios):
        lit = info.scenario_literals[i][j]
        v = abs(lit)
        if values[v - 1] is not None and values[v - 1] != (lit > 0):
            return Decoding(False, f"the path hits both x{v} and -x{v}", None, ev.p_coll)
        values[v - 1] = lit > 0
    a = Assignment(tuple(bool(b) for b in values))
    bad = info.cnf.first_falsified(a.values)
    if bad is not None:
        return Decoding(False, f"the assignment {a.dimacs()} falsifies clause {bad + 1} "
                               f"{list(info.cnf.clauses[bad])}", a, ev.p_coll, bad)
    return Decoding(True, None, a, ev.p_coll)


def path_to_assignment(problem: GridProblem, path: Sequence[Sequence[int]]) -> Assignment:
    """The satisfying assignment encoded by a legal path with ``p_coll <= p_max``.

    Raises PathError (with the reason) when the path is illegal, too risky, or (on a tampered
    instance) decodes to a non-model.

    >>> from reductions import CNF, reduce_cnf
    >>> prob = reduce_cnf(CNF(2, ((1, 2), (-1,))))
    >>> path_to_assignment(prob, assignment_to_path(prob, [-1, 2])).values
    (False, True)
    """
    d = decode_path(problem, path)
    if not d.ok or d.assignment is None:
        raise PathError(d.reason or "the path does not decode")
    return d.assignment


def scenario_labels(problem: GridProblem) -> dict[tuple[int, int], str]:
    """``(map, scenario) -> "x1" / "¬x1"`` for pictures of a reduced instance (empty otherwise)."""
    try:
        info = reduction_info(problem)
    except InputError:
        return {}
    return {(i, j): (f"x{lit}" if lit > 0 else f"¬x{-lit}")
            for i, row in enumerate(info.scenario_literals) for j, lit in enumerate(row)}
