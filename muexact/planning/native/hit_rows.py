"""Complete memo rows: every pool world a node's path collides in (for label-setting planners).

The checker's memo knows a node's result only in the worlds its tests drew (see
:mod:`muexact.planning.check.memo`). A planner that compares paths by what they hit
(:mod:`muexact.planning.planners.hybrid_astar_labels`) needs the whole row, so
:meth:`~muexact.planning.check.checker.ChanceConstraintChecker.hit_set` fills in the unknown worlds
of a chain of nodes, top down, with :func:`fill_rows` (compiled) or :func:`fill_rows_python`
(the reference engine): a world is hit at a node if its parent's path is hit there, else the
node's own segment is evaluated against it. Filling adds no draws and changes no test's
answer (a result is a fact about the path and the world); it does count as checks.

Example::

    bits = checker.hit_set(node)            # an int: bit w set iff the path hits world w
"""

from __future__ import annotations

from typing import Any

import numpy as np

from muexact.planning.native.compiled import njit
from muexact.planning.native.kernels import FREE, HIT, UNKNOWN, segment_hits_world

__all__ = ["fill_rows", "fill_rows_python", "row_bits"]


@njit(cache=True)
def fill_rows(chain, state, parent, seg_off, seg_len, pfw, pbox, ubox,
              fpn, start, verts, nv, aabb):
    """Fill every unknown world of the rows ``chain`` (i8, parents before children; each
    parent complete or earlier in ``chain``): returns (checks, fills)."""
    checks = fills = 0
    size = state.shape[1]
    for i in range(chain.shape[0]):
        node = chain[i]
        par = parent[node]
        o = seg_off[node]
        hi = o + seg_len[node]
        ux0, uy0, ux1, uy1 = ubox[node, 0], ubox[node, 1], ubox[node, 2], ubox[node, 3]
        for w in range(size):
            if state[node, w] != UNKNOWN:
                continue
            fills += 1
            if par >= 0 and state[par, w] == HIT:
                state[node, w] = HIT
                continue
            checks += 1
            hit = segment_hits_world(w, start, verts, nv, aabb, pfw, pbox, fpn, o, hi,
                                     ux0, uy0, ux1, uy1)
            state[node, w] = HIT if hit else FREE
    return checks, fills


def fill_rows_python(chain: list[int], store: Any, pool: Any) -> tuple[int, int]:
    """:func:`fill_rows` with numpy and ``pool.collides`` (the reference engine)."""
    checks = fills = 0
    state, parent = store.state, store.parent
    for node in chain:
        unknown = np.flatnonzero(state[node] == UNKNOWN)
        fills += int(unknown.size)
        par = int(parent[node])
        if par >= 0:
            inherited = state[par, unknown] == HIT
            state[node, unknown[inherited]] = HIT
            unknown = unknown[~inherited]
        if unknown.size:
            hit = pool.collides(store.segment(node), unknown)
            state[node, unknown] = np.where(hit, HIT, FREE)
            checks += int(unknown.size)
    return checks, fills


def row_bits(row: np.ndarray) -> int:
    """A complete memo row as an int whose bit ``w`` is set iff world ``w`` is hit."""
    return int.from_bytes(np.packbits(row == HIT, bitorder="little").tobytes(), "little")
