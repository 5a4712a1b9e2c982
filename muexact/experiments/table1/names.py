"""The names a user types to ``muexact bench table1``, in one place (plain tuples, as
:mod:`muexact.names` for the library's)."""

from __future__ import annotations

from muexact.names import SEQUENTIAL_TESTS
from muexact.planning.registry import sweep_planners

__all__ = ["SWEEP_PLANNERS", "SWEEP_TESTS", "SWEEP_PRESETS", "EXECUTORS"]

#: the paper's planners and muexact's (``hybrid-astar-labels``: not in the paper's table; default
#: sweeps leave it out): the built-in planner records with a Table I spelling
SWEEP_PLANNERS = sweep_planners()
#: the tests a sweep runs: every sequential test
SWEEP_TESTS = SEQUENTIAL_TESTS
#: the cell presets (``paper``: the paper's 40 cells and the designed test's 20)
SWEEP_PRESETS = ("none", "paper")
#: where the plans run: local processes or a ``dask.distributed`` cluster
EXECUTORS = ("local", "dask")
