"""The checker's compiled face: its arrays and counters for a compiled planner loop, and the way
back (the optional contract :class:`~muexact.planning.contract.CompiledChecker`).

:class:`CheckerArraysMixin` is part of
:class:`~muexact.planning.check.checker.ChanceConstraintChecker`
(kept in its own file for length): it reads and writes the checker's own state, so nothing is
copied per call. A :class:`~muexact.planning.native.kernel_binding.KernelBinding` uses only these
public members.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from muexact.errors import ParameterError
from muexact.planning.native.kernel_arrays import COUNTERS, CheckerArrays, TableArrays

if TYPE_CHECKING:
    from muexact.planning.contract import Node

__all__ = ["CheckerArraysMixin"]


class CheckerArraysMixin:
    """The members of :class:`~muexact.planning.contract.CompiledChecker` but ``kernel_ready``
    (the checker's own, beside the calls it guards)."""

    def kernel_arrays(self) -> CheckerArrays:
        """The checker's live arrays as its kernels take them (nothing copied); a new group
        after :meth:`reserve_space` or :meth:`reserve_draws` replaced one of them."""
        st = self._store
        a = self._kernel_arrays
        if (a is None or a.memo.state is not st.state or a.memo.segs is not st.segs
                or a.memo.lv is not st.lv or a.table.draws is not self._draws):
            a = self._kernel_arrays = CheckerArrays(
                self._scene_arrays, st.arrays(),
                TableArrays(self._draws, self._cp_arr, self._verdict_arr), *self._pool_arrays)
        return a

    def kernel_counters(self) -> dict[str, int]:
        """The counters a compiled loop advances, by :data:`~muexact.planning.native.kernel_arrays
        .COUNTERS` name (all but ``log``): ``dpos`` the next unused draw, ``seg_end`` the end of
        the accepted nodes' poses, ``nodes`` how many nodes there are, and the statistics."""
        return {"dpos": self._dpos, "seg_end": self._store.seg_end, "nodes": len(self.nodes),
                "checks": self.checks, "memo_misses": self.memo_misses, "tests": self.tests,
                "samples": self.samples, "refused_static": self.refused_static,
                "refused_test": self.refused_test}

    def adopt_kernel_run(self, nodes: list[Node], answers: list[tuple[int, int, int]],
                         counters: dict[str, int]) -> None:
        """Take back what a compiled loop did on :meth:`kernel_arrays`: the ``nodes`` it
        accepted (the next indices, in order), its ``answers`` (``parent, primitive, child
        index or -1``, in the order :meth:`extend_many` records them) and its ``counters``
        (:meth:`kernel_counters`' names), so the checker ends as if the calls had been made."""
        if nodes and nodes[0].index != len(self.nodes):
            raise ParameterError("nodes", f"expected node {len(self.nodes)} first, got "
                                          f"{nodes[0].index}")
        self.nodes.extend(nodes)
        every, tested = self.nodes, self._tested
        for p, k, r in answers:
            tested[p, k] = every[r] if r >= 0 else None
        self._dpos = counters["dpos"]
        self._store.seg_end = counters["seg_end"]
        (self.checks, self.memo_misses, self.tests, self.samples, self.refused_static,
         self.refused_test) = (counters[n] for n in COUNTERS[3:9])

    def reserve_draws(self, tests: int, dpos: int) -> int:
        """With ``dpos`` the next unused draw, room for ``tests`` more tests in the block of
        draws (the condition and block :meth:`extend_many` uses, so the stream is the same);
        returns the new ``dpos``."""
        self._dpos = dpos
        self._reserve(tests)
        return self._dpos

    def reserve_space(self, rows: int, poses: int, depth: int, seg_end: int) -> None:
        """With ``seg_end`` the end of the accepted poses, room for ``rows`` node rows,
        ``poses`` more poses and a tree walk ``depth`` deep (as :meth:`extend_many` reserves)."""
        st = self._store
        st.seg_end = seg_end
        if (rows > st.state.shape[0] or st.seg_end + poses > st.segs.shape[0]
                or depth + 1 > st.lv.shape[0]):
            st.reserve(rows, poses, depth)

    def kernel_nodes(self) -> list[Node]:
        """The accepted nodes, by index (the checker's own list: read, do not change)."""
        return self.nodes

    def kernel_goal(self) -> tuple[tuple[float, float, float, float], bool]:
        """The goal box ``(x_min, x_max, y_min, y_max)``, half-open as ``in_goal`` reads it,
        and whether a goal candidate must go to ``goal_reached`` (a goal gate is set)."""
        return self._goal, self.goal_gate is not None

    def snapshot(self) -> dict[str, Any]:
        """Everything a search leaves in the checker that a later call can see, as plain values
        (for equivalence tests: two checkers built alike that end with equal snapshots answer
        every later call alike): the nodes, every answer given ``(parent, primitive) -> child
        index or None``, the counters, the next draw, the drawn block, the generator's state
        and the memo rows of the nodes."""
        n = len(self.nodes)
        return {
            "nodes": list(self.nodes),
            "answers": [(k, None if v is None else v.index) for k, v in self._tested.items()],
            "stats": self.stats(),
            "dpos": self._dpos,
            "draws": self._draws.tolist(),
            "rng": self._rng.bit_generator.state,
            "memo": self._store.state[:n].tobytes(),
        }
