"""The solvers' placement graphs, floods and cuts against networkx, built from the grid definition.

The reference knows only what the problem says: a placement (anchor) is legal when every cell of
the footprint lies in the grid and off the static cells, moves are the 4 unit steps between legal
placements, and a placement hits scenario ``k`` (maps in order, scenarios in order) when a cell of
its footprint lies in one of the scenario's obstacles. Every graph question the solvers ask is
then asked of ``networkx`` on that graph, on the Python path and on the numpy path.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import networkx as nx
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from muexact import strategies as mst
from muexact.exact.grid import Cell, GridProblem
from muexact.exact.solvers import graph, large
from muexact.exact.solvers.common import INF
from muexact.exact.solvers.graph import CellGraph, NodeGraph
from muexact.exact.solvers.reach import cost_cuts, layered_cuts

pytestmark = pytest.mark.slow  # property tests against networkx

Hits = dict[Cell, frozenset[int]]


def _reference(problem: GridProblem) -> tuple[nx.Graph, Hits]:
    """The placement graph and each placement's scenarios, from the problem's fields only."""
    w, h, fp, static = problem.width, problem.height, problem.footprint, problem.static

    def legal(x: int, y: int) -> bool:
        return all(0 <= x + dx < w and 0 <= y + dy < h and (x + dx, y + dy) not in static
                   for dx, dy in fp)

    g = nx.grid_2d_graph(w, h)
    g.remove_nodes_from([a for a in list(g) if not legal(*a)])
    cells_of = [frozenset(c for o in s.obstacles for c in o.cells)
                for m in problem.maps for s in m.scenarios]
    hits = {(x, y): frozenset(k for k, cells in enumerate(cells_of)
                              if any((x + dx, y + dy) in cells for dx, dy in fp))
            for x, y in g}
    return g, hits


def _within(g: nx.Graph, hits: Hits, allowed: frozenset[int]) -> nx.Graph:
    """The placements whose scenarios all lie in ``allowed``."""
    return g.subgraph([a for a in g if hits[a] <= allowed])


def _avoiding(g: nx.Graph, hits: Hits, cut: frozenset[int]) -> nx.Graph:
    """The placements that hit none of ``cut``."""
    return g.subgraph([a for a in g if not hits[a] & cut])


def _dist_to_goal(g: nx.Graph, problem: GridProblem) -> int | None:
    """Fewest moves start -> any goal in ``g`` (None if no goal is reachable)."""
    if problem.start not in g:
        return None
    d = nx.single_source_shortest_path_length(g, problem.start)
    found = [d[q] for q in problem.goal if q in d]
    return min(found) if found else None


def _set(mask: int) -> frozenset[int]:
    return frozenset(k for k in range(mask.bit_length()) if mask >> k & 1)


def _mask(keys: frozenset[int]) -> int:
    return sum(1 << k for k in keys)


@contextmanager
def _path(numpy: bool, astar: bool) -> Iterator[None]:
    """Force the numpy path of the graphs on small grids (and A* or the flood for its paths)."""
    saved = graph.NUMPY_BFS_CELLS, large.ASTAR_EXPANSIONS
    if numpy:
        graph.NUMPY_BFS_CELLS = 0
        if not astar:
            large.ASTAR_EXPANSIONS = 0
    try:
        yield
    finally:
        graph.NUMPY_BFS_CELLS, large.ASTAR_EXPANSIONS = saved


problems = mst.grid_problems(max_side=7, max_maps=3, max_scenarios=3, max_obstacles=2,
                             max_footprint=3, static_density=0.25)
SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(problems, st.data(), st.booleans(), st.booleans())
def test_cell_graph_paths_and_distances(problem: GridProblem, data: st.DataObject, numpy: bool,
                                        astar: bool) -> None:
    g, hits = _reference(problem)
    n = sum(len(m.scenarios) for m in problem.maps)
    allowed = frozenset(data.draw(st.sets(st.integers(0, max(n - 1, 0)), max_size=n)))
    sub = _within(g, hits, allowed)
    with _path(numpy, astar):
        cg = CellGraph(problem)
        assert cg.large == numpy
        path = cg.shortest_path(_mask(allowed))
        dist = cg.distances(_mask(allowed))
        static = cg.goal_dist()[cg.start]
        cells = None if path is None else cg.path_cells(path)
        ours = {c: d for v, d in enumerate(dist) if d < INF for c in cg.path_cells([v])}
    want = _dist_to_goal(sub, problem)
    if want is None:
        assert cells is None
    else:
        assert cells is not None and len(cells) - 1 == want
        assert cells[0] == problem.start and cells[-1] in problem.goal
        assert all(sub.has_edge(a, b) for a, b in zip(cells, cells[1:], strict=False))
    assert ours == (nx.single_source_shortest_path_length(sub, problem.start)
                    if problem.start in sub else {})
    want_static = _dist_to_goal(g, problem)
    assert static == (INF if want_static is None else want_static)


@SETTINGS
@given(problems, st.data(), st.booleans())
def test_node_graph_merges_equal_hit_sets(problem: GridProblem, data: st.DataObject,
                                          numpy: bool) -> None:
    g, hits = _reference(problem)
    same = nx.Graph()
    same.add_nodes_from(g)
    same.add_edges_from((a, b) for a, b in g.edges if hits[a] == hits[b])
    n = sum(len(m.scenarios) for m in problem.maps)
    allowed = frozenset(data.draw(st.sets(st.integers(0, max(n - 1, 0)), max_size=n)))
    with _path(numpy, True):
        ng = NodeGraph(CellGraph(problem))
        got = ng.path_mask(_mask(allowed))
    assert len(ng) == nx.number_connected_components(same)
    reachable = _dist_to_goal(_within(g, hits, allowed), problem) is not None
    assert (got is not None) == reachable
    if got is not None:  # the hit set of a real path within allowed
        assert _set(got) <= allowed
        assert _dist_to_goal(_within(g, hits, _set(got)), problem) is not None


@SETTINGS
@given(problems, st.data(), st.booleans())
def test_layered_cuts_are_valid(problem: GridProblem, data: st.DataObject, numpy: bool) -> None:
    g, hits = _reference(problem)
    n = sum(len(m.scenarios) for m in problem.maps)
    hit = frozenset(data.draw(st.sets(st.integers(0, max(n - 1, 0)), max_size=n)))
    excluded = frozenset(data.draw(st.sets(st.integers(0, max(n - 1, 0)), max_size=n))) - hit
    with _path(numpy, True):
        fl = layered_cuts(NodeGraph(CellGraph(problem)), _mask(hit), _mask(excluded))
    for cut in fl.cuts:  # every start-goal path hits a scenario of the cut
        assert _dist_to_goal(_avoiding(g, hits, _set(cut)), problem) is None, _set(cut)
    if fl.reached:  # a path through the opened scenarios, none of them excluded
        assert _set(fl.opened) >= hit and not _set(fl.opened) & excluded
        assert _dist_to_goal(_within(g, hits, _set(fl.opened)), problem) is not None
    else:  # the conflict: a cut inside the excluded scenarios
        assert fl.conflict is not None and _set(fl.conflict) <= excluded
    if not excluded:  # with nothing excluded the flood gets through whenever a path exists
        assert fl.reached == (_dist_to_goal(g, problem) is not None)


@SETTINGS
@given(problems, st.data(), st.booleans())
def test_cost_cuts_are_valid(problem: GridProblem, data: st.DataObject, numpy: bool) -> None:
    g, hits = _reference(problem)
    n = sum(len(m.scenarios) for m in problem.maps)
    h = frozenset(data.draw(st.sets(st.integers(0, max(n - 1, 0)), max_size=n)))
    within_h = _dist_to_goal(_within(g, hits, h), problem)
    # the solver's precondition: no path of fewer than ``bound`` moves within h
    top = within_h if within_h is not None else g.number_of_nodes() + 1
    bound = data.draw(st.integers(0, top))
    with _path(numpy, True):
        cuts = cost_cuts(CellGraph(problem), _mask(h), bound, data.draw(st.integers(1, 3)))
    for cut in cuts:  # every path of fewer than bound moves hits a scenario of the cut
        d = _dist_to_goal(_avoiding(g, hits, _set(cut)), problem)
        assert d is None or d >= bound, (_set(cut), d, bound)
