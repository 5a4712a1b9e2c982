"""The compiled kernels' arguments as named groups of arrays (NamedTuples numba passes as they are).

The checker's groups (:class:`CheckerArrays` and its parts), a compiled loop's view of the tree
(:class:`TreeArrays`, :class:`LoopArrays`) and each compiled loop's own state (``Hybrid*``,
``RRT*``).

A kernel takes a few groups (:class:`MemoArrays`, :class:`TableArrays`, ...) instead of dozens of
positional arrays, and reads a field by its name (``memo.state``). Each field's annotation names
its dtype and dimensions (``I8_1``: int64, one dimension), so a group's :func:`placeholder`
(one-element arrays of the declared types, for a warm-up call that compiles the one signature a
search uses) is derived from the declaration, never typed a second time; a test checks a real
checker's groups against the declarations. The checker's counters, while a compiled loop runs,
are one int64 array indexed by the constants below (:data:`COUNTERS`, in order).

This module imports numpy only (no numba), so the checker and the loops share it.
"""

from __future__ import annotations

from typing import Annotated, Any, NamedTuple, TypeVar, get_args, get_origin, get_type_hints

import numpy as np

__all__ = ["FootprintArrays", "PieceArrays", "PrimitiveArrays", "SceneArrays", "MemoArrays",
           "TableArrays", "CheckerArrays", "TreeArrays", "LoopArrays", "HybridState", "HybridGrid",
           "HybridConsts", "RRTTree", "RRTSuccessors", "RRTConsts", "COUNTERS",
           "placeholder", "declared", "leaves"]

#: an array field's type: ``Annotated[np.ndarray, dtype code, dimensions]``
F8_1 = Annotated[np.ndarray, "f8", 1]
F8_2 = Annotated[np.ndarray, "f8", 2]
F8_3 = Annotated[np.ndarray, "f8", 3]
F8_4 = Annotated[np.ndarray, "f8", 4]
I8_1 = Annotated[np.ndarray, "i8", 1]
I8_2 = Annotated[np.ndarray, "i8", 2]
I1_1 = Annotated[np.ndarray, "i1", 1]
I1_2 = Annotated[np.ndarray, "i1", 2]
B1_1 = Annotated[np.ndarray, "b1", 1]
B1_2 = Annotated[np.ndarray, "b1", 2]

_DTYPES = {"i8": np.int64, "f8": np.float64, "i1": np.int8, "b1": np.bool_}


class FootprintArrays(NamedTuple):
    """A footprint's convex pieces about its centroid: ``verts`` (F, V, 2), ``nv`` (F,)."""

    verts: F8_3
    nv: I8_1
    centroid: F8_1


class PieceArrays(NamedTuple):
    """Obstacle pieces grouped by world (CSR): world ``w`` owns ``start[w]:start[w + 1]``."""

    start: I8_1
    verts: F8_3
    nv: I8_1
    aabb: F8_2


class PrimitiveArrays(NamedTuple):
    """The primitives' checked poses from the origin: primitive ``k`` owns rows
    ``off[k]:off[k + 1]`` of ``local`` (its end pose last), ``lens[k]`` of them."""

    local: F8_2
    off: I8_1
    lens: I8_1


class SceneArrays(NamedTuple):
    """What the successors of a pose need: primitives, footprint, region box, static map."""

    prims: PrimitiveArrays
    footprint: FootprintArrays
    region: F8_1
    static: PieceArrays


class MemoArrays(NamedTuple):
    """The node store (:class:`~muexact.planning.check.memo.NodeStore`): per node row its memo row,
    parent, checked poses and placed footprint, and the test's scratch arrays."""

    state: I1_2
    parent: I8_1
    seg_off: I8_1
    seg_len: I8_1
    segs: F8_2
    pfw: F8_4
    pbox: F8_3
    ubox: F8_2
    lv: I8_2
    chain: I8_2
    mark: B1_1


class TableArrays(NamedTuple):
    """The sequential test: the drawn world indices, its check points and verdict table."""

    draws: I8_1
    cps: I8_1
    verdict: I1_2


class CheckerArrays(NamedTuple):
    """Everything the checker's kernels read: the scene's, the memo's, the test's and the
    pool's (the footprint the pool was placed with, its pieces)."""

    scene: SceneArrays
    memo: MemoArrays
    table: TableArrays
    footprint: FootprintArrays
    pool: PieceArrays


class TreeArrays(NamedTuple):
    """A compiled loop's view of the accepted nodes and the checker's counters.

    ``counters`` (int64, indexed by :data:`COUNTERS`' constants), per node row the end pose,
    cost, depth and primitive, and ``log`` (rows ``parent, primitive, child row or -1``): every
    answer given, in the order the Python path records them.
    """

    counters: I8_1
    pose: F8_2
    cost: F8_1
    depth: I8_1
    prim: I8_1
    log: I8_2


class LoopArrays(NamedTuple):
    """What a compiled planner loop receives from a checker: the tree and the checker's arrays."""

    tree: TreeArrays
    checker: CheckerArrays


class HybridState(NamedTuple):
    """The loop's own arrays: its int64 state ``iv`` (slots ``_HEAP``...; ``_RULES`` 0: ours,
    1: the published code's), the heap's entries ``hk`` (keys ``f, h, 0, 0`` or ``f, cx, cy,
    heading``) and ``hi`` (``counter, node, cell``), ``closed`` and ``best`` (``g``, or ``f``
    under the published rules) per cell, the children still waiting for a test in the current
    expansion ``wk`` (primitive) and ``wc`` (cell ``x, y, heading, index``)."""

    iv: I8_1
    hk: F8_2
    hi: I8_2
    closed: I1_1
    best: F8_1
    wk: I8_1
    wc: I8_2


class HybridGrid(NamedTuple):
    """The cell grid: its first cell ``x0, y0``, its size ``nx, ny``, heading bins ``headings``
    and the rule's ``nth`` (cell ``(cx, cy, h)`` is ``((cx - x0) * ny + cy - y0) * headings +
    h``)."""

    x0: int
    y0: int
    nx: int
    ny: int
    headings: int
    nth: int


class HybridConsts(NamedTuple):
    """The search's numbers: goal box, goal centre, step, cell sizes, and whether a goal
    candidate ends the search here (``stop_at_goal`` 1.0: no gate)."""

    goal_x0: float
    goal_x1: float
    goal_y0: float
    goal_y1: float
    goal_x: float
    goal_y: float
    step: float
    xy_cell: float
    theta_cell: float
    stop_at_goal: float


class RRTTree(NamedTuple):
    """The RRT's own tree: per entry its ``x, y``, heading's cosine and sine, whether it may
    still be picked (``alive``), scratch for the metric, the primitives tried (bits) and its
    checker row (``entry``)."""

    xs: F8_1
    ys: F8_1
    cs: F8_1
    sn: F8_1
    alive: B1_1
    scratch: F8_2
    tried: I8_1
    entry: I8_1


class RRTSuccessors(NamedTuple):
    """Per checker row, its successors once computed (``have``): end poses, whether each
    primitive stays inside, the checked poses."""

    have: I1_1
    ends: F8_3
    inside: B1_2
    cat: F8_3


class RRTConsts(NamedTuple):
    """The RRT's numbers: goal bias, region, goal centre, step, goal box, and whether a goal
    candidate ends the search here (``stop_at_goal`` 1.0: no gate)."""

    goal_bias: float
    x0: float
    y0: float
    x1: float
    y1: float
    goal_x: float
    goal_y: float
    goal_t: float
    step: float
    goal_x0: float
    goal_x1: float
    goal_y0: float
    goal_y1: float
    stop_at_goal: float


#: the checker's counters in ``TreeArrays.counters``, by index (the constants below)
COUNTERS = ("dpos", "seg_end", "nodes", "checks", "memo_misses", "tests", "samples",
            "refused_static", "refused_test", "log")
DPOS, SEG_END, NODES, CHECKS, MEMO_MISSES, TESTS, SAMPLES, REFUSED_STATIC, REFUSED_TEST, LOG = \
    range(len(COUNTERS))

T = TypeVar("T")


def declared(group: type) -> dict[str, Any]:
    """A group's fields and their declared types: ``(dtype code, dimensions)`` for an array,
    the NamedTuple class for a nested group, ``float`` or ``int`` for a number.

    >>> declared(TableArrays)
    {'draws': ('i8', 1), 'cps': ('i8', 1), 'verdict': ('i1', 2)}
    """
    hints = get_type_hints(group, include_extras=True)
    out: dict[str, Any] = {}
    for name in hints:  # a NamedTuple's annotations are its fields, in order
        hint = hints[name]
        out[name] = get_args(hint)[1:] if get_origin(hint) is Annotated else hint
    return out


def placeholder(group: type[T]) -> T:
    """A group of one-element zero arrays (zero numbers) of the declared types, recursively.

    >>> [a.shape for a in placeholder(TableArrays)]
    [(1,), (1,), (1, 1)]
    """
    values = []
    for kind in declared(group).values():
        if isinstance(kind, tuple):
            code, ndim = kind
            values.append(np.zeros((1,) * ndim, dtype=_DTYPES[code]))
        elif kind in (float, int):
            values.append(kind(0))
        else:
            values.append(placeholder(kind))
    return group(*values)


def leaves(value: Any) -> list[Any]:
    """The arrays and numbers of a group (or a tuple of groups), depth first, in field order.

    >>> [getattr(a, "shape", a) for a in leaves((placeholder(TableArrays), 2.0))]
    [(1,), (1,), (1, 1), 2.0]
    """
    if isinstance(value, tuple):
        return [leaf for item in value for leaf in leaves(item)]
    return [value]
