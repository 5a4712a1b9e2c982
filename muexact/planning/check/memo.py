"""The checker's memo: one object holding every node array, and the plain-Python test engine.

:class:`NodeStore` keeps, per node row (accepted nodes, then the candidate under test), its
parent, its checked poses (``segs[seg_off:seg_off + seg_len]``), the footprint placed at them
(``pfw``, ``pbox``, their union box ``ubox``) and one memo row over the pool (``state``:
:data:`UNKNOWN`, :data:`FREE` or :data:`HIT` per world), plus the compiled test's scratch arrays.
:meth:`NodeStore.arrays` hands them to :func:`muexact.planning.native.kernels.test_batch` by name.

:func:`python_test` is the reference engine (``engine="python"``): the same walk up and down the
tree as the compiled ``_test_row``, written with numpy and ``WorldPool.collides``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from muexact.planning.native import kernels
from muexact.planning.native.kernel_arrays import MemoArrays
from muexact.planning.native.kernels import FREE, HIT, UNKNOWN

__all__ = ["UNKNOWN", "FREE", "HIT", "NodeStore", "python_test"]


class NodeStore:
    """The arrays of a search tree's nodes, grown on demand (see the module docstring).

    ``size`` worlds per memo row; ``footprint`` a
    :class:`~muexact.planning.scenes.polygons.Footprint`;
    ``nmax`` the most draws of one test (the last check point).
    """

    def __init__(self, size: int, footprint: Any, nmax: int, cap: int = 256) -> None:
        self.size = size
        self.footprint = footprint
        nf, nv = footprint.verts.shape[:2]
        self.state = np.zeros((cap, size), dtype=np.int8)
        self.parent = np.full(cap, -1, dtype=np.int64)
        self.seg_off = np.zeros(cap, dtype=np.int64)
        self.seg_len = np.zeros(cap, dtype=np.int64)
        self.segs = np.zeros((cap * 4, 3))
        self.pfw = np.zeros((cap * 4, nf, nv, 2))
        self.pbox = np.zeros((cap * 4, nf, 4))
        self.ubox = np.zeros((cap, 4))
        self.lv = np.zeros((64, nmax), dtype=np.int64)  # worlds per level of a tree walk
        self.chain = np.zeros((64, 2), dtype=np.int64)  # (node, worlds) per level
        self.mark = np.zeros(size, dtype=bool)
        #: end of the accepted nodes' poses in ``segs``
        self.seg_end = 0

    def arrays(self) -> MemoArrays:
        """The arrays as the kernels take them (a new group after the store grows)."""
        return MemoArrays(self.state, self.parent, self.seg_off, self.seg_len, self.segs,
                          self.pfw, self.pbox, self.ubox, self.lv, self.chain, self.mark)

    def _grow_poses(self, keep: int, need: int) -> None:
        cap = max(need, 2 * self.segs.shape[0])
        for name in ("segs", "pfw", "pbox"):
            old = getattr(self, name)
            new = np.zeros((cap,) + old.shape[1:])
            new[:keep] = old[:keep]
            setattr(self, name, new)

    def reserve(self, rows: int, poses: int, depth: int) -> None:
        """Room for ``rows`` node rows, ``poses`` more poses and a tree walk ``depth`` deep."""
        while self.state.shape[0] < rows:
            n = self.state.shape[0]
            cap = 2 * n
            new = np.zeros((cap, self.size), dtype=np.int8)
            new[:n] = self.state
            self.state = new
            self.parent = np.resize(self.parent, cap)
            self.seg_off = np.resize(self.seg_off, cap)
            self.seg_len = np.resize(self.seg_len, cap)
            self.ubox = np.resize(self.ubox, (cap, 4))
        if self.seg_end + poses > self.segs.shape[0]:
            self._grow_poses(self.seg_end, self.seg_end + poses)
        if depth + 1 > self.lv.shape[0]:
            n = max(depth + 1, 2 * self.lv.shape[0])
            self.lv = np.zeros((n, self.lv.shape[1]), dtype=np.int64)
            self.chain = np.zeros((n, 2), dtype=np.int64)

    def store_segment(self, idx: int, seg: np.ndarray) -> None:
        """Keep node row ``idx``'s poses (right after row ``idx - 1``'s) and place the footprint."""
        off = int(self.seg_off[idx - 1] + self.seg_len[idx - 1]) if idx else 0
        need = off + len(seg)
        if need > self.segs.shape[0]:
            self._grow_poses(off, need)
        self.segs[off:need] = seg
        self.seg_off[idx] = off
        self.seg_len[idx] = len(seg)
        fp = self.footprint
        kernels.place_footprint(self.segs[off:need], fp.verts, fp.nv, fp.centroid,
                                self.pfw[off:need], self.pbox[off:need])
        box = self.pbox[off:need].reshape(-1, 4)
        self.ubox[idx] = (box[:, 0].min(), box[:, 1].min(), box[:, 2].max(), box[:, 3].max())

    def segment(self, idx: int) -> np.ndarray:
        """A copy of node row ``idx``'s checked poses."""
        off, ln = int(self.seg_off[idx]), int(self.seg_len[idx])
        return self.segs[off:off + ln].copy()


def _fill(store: NodeStore, idx: int, worlds: np.ndarray, pool: Any) -> tuple[int, int]:
    """Make row ``idx`` know its path result in each of ``worlds`` (unique): (checks, fills)."""
    state, parent = store.state, store.parent
    chain = []
    cur = idx
    m = worlds
    while cur >= 0:
        m = m[state[cur, m] == UNKNOWN]
        if m.size == 0:
            break
        chain.append((cur, m))
        cur = int(parent[cur])
    checks = fills = 0
    for cur, m in reversed(chain):
        par = int(parent[cur])
        if par >= 0:
            pres = state[par, m] == HIT
            state[cur, m[pres]] = HIT
            need = m[~pres]
        else:
            need = m
        if need.size:
            off, ln = store.seg_off[cur], store.seg_len[cur]
            hit = pool.collides(store.segs[off:off + ln], need)
            state[cur, need] = np.where(hit, HIT, FREE)
            checks += int(need.size)
        fills += int(m.size)
    return checks, fills


def python_test(store: NodeStore, idx: int, draws: np.ndarray, checkpoints: list[int],
                verdicts: list[np.ndarray], pool: Any) -> tuple[bool, int, int, int]:
    """One sequential test of row ``idx`` on ``draws``: (accepted, drawn, checks, fills)."""
    drawn = hits = checks = fills = 0
    row = store.state[idx]
    for cp, verdict in zip(checkpoints, verdicts, strict=True):
        w = draws[drawn:cp]
        drawn = cp
        c, f = _fill(store, idx, np.unique(w), pool)
        checks += c
        fills += f
        hits += int(np.count_nonzero(row[w] == HIT))
        v = verdict[hits]
        if v != 0:
            return bool(v > 0), drawn, checks, fills
    raise AssertionError("the last verdict row has no 0")  # pragma: no cover
