"""The planners :func:`muexact.planning.plan` can run, by name; a new planner joins in one line.

Example::

    from muexact.planning import plan
    from muexact.planning.registry import register_planner

    register_planner("my-greedy", lambda checker, rng, n: greedy_best_first(checker, n))
    plan("MG-SU", planner="my-greedy", p_max="0.1", mode="endpoints")

The built-in planners are listed in :data:`PLANNERS` as plain strings and loaded on first use,
so the command line offers them as ``--planner`` choices without importing numpy or numba.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass

from muexact.errors import ParameterError
from muexact.planning.contract import Planner

__all__ = ["PLANNERS", "RegisteredPlanner", "register_planner", "get_planner", "planner_names"]

#: the built-in planners (the ``--planner`` choices of ``muexact plan``); ``hybrid-astar-published``
#: is Hybrid A* under the published code's rules (``muexact.planning.hybrid_astar``);
#: ``hybrid-astar-labels`` keeps labels by what the path hit
#: (``muexact.planning.hybrid_astar_labels``)
PLANNERS = ("rrt", "hybrid-astar", "greedy", "hybrid-astar-published",
            "hybrid-astar-labels")

#: built-in name -> (module, search function, warm-up function or "", keyword options)
_BUILTIN: dict[str, tuple[str, str, str, tuple[str, ...]]] = {
    "rrt": ("muexact.planning.rrt", "rrt", "warm_up", ("expand", "loop")),
    "hybrid-astar": ("muexact.planning.hybrid_astar", "search", "warm_up", ("rules", "loop")),
    "greedy": ("muexact.planning.examples_greedy", "search", "", ()),
    "hybrid-astar-published": ("muexact.planning.hybrid_astar", "search_published", "warm_up",
                               ("loop",)),
    "hybrid-astar-labels": ("muexact.planning.hybrid_astar_labels", "search", "warm_up",
                            ("labels_per_cell", "max_labels", "heuristic", "xy_cell",
                             "theta_cell", "ties", "weight")),
}


@dataclass(frozen=True)
class RegisteredPlanner:
    """A planner by name: its search and, optionally, what loads its compiled parts.

    ``plan()`` calls ``warm_up()`` during set-up, so the timed search does not pay for a
    compilation. ``options``: the keyword arguments the search accepts after the three
    positional ones (``plan(..., planner_options={...})`` hands them on; others are refused).
    """

    name: str
    search: Planner
    warm_up: Callable[[], None] | None = None
    options: tuple[str, ...] = ()


_REGISTERED: dict[str, RegisteredPlanner] = {}


def register_planner(name: str, search: Planner, *, warm_up: Callable[[], None] | None = None,
                     replace: bool = False, options: tuple[str, ...] = ()) -> RegisteredPlanner:
    """Make ``search`` (``search(checker, rng, max_iterations) -> SearchResult``) a planner.

    ``options`` names the keyword arguments ``search`` also takes (see :class:`RegisteredPlanner`).

    Refuses a name already taken (a built-in or an earlier registration) unless ``replace``.

    >>> from muexact.planning.examples_greedy import greedy_best_first
    >>> e = register_planner("doc-greedy", lambda c, rng, n: greedy_best_first(c, n))
    >>> "doc-greedy" in planner_names()
    True
    >>> register_planner("rrt", e.search)
    Traceback (most recent call last):
    muexact.errors.ParameterError: planner: 'rrt' is taken; pass replace=True to replace it
    """
    if not isinstance(name, str) or not name:
        raise ParameterError("planner", f"a planner's name must be a non-empty string, got "
                                        f"{name!r}")
    if not callable(search):
        raise ParameterError("planner", f"{name!r}: the search must be callable")
    if not replace and (name in _BUILTIN or name in _REGISTERED):
        raise ParameterError("planner", f"{name!r} is taken; pass replace=True to replace it")
    entry = RegisteredPlanner(name, search, warm_up, tuple(options))
    _REGISTERED[name] = entry
    return entry


def planner_names() -> tuple[str, ...]:
    """The built-in planners, then the registered ones in registration order."""
    return PLANNERS + tuple(n for n in _REGISTERED if n not in _BUILTIN)


def get_planner(name: str) -> RegisteredPlanner:
    """The planner called ``name`` (a built-in is imported now), or :class:`ParameterError`."""
    entry = _REGISTERED.get(name) if isinstance(name, str) else None
    if entry is not None:
        return entry
    spec = _BUILTIN.get(name) if isinstance(name, str) else None
    if spec is None:
        raise ParameterError("planner", f"unknown planner {name!r}; choose one of "
                                        f"{', '.join(planner_names())}")
    module = importlib.import_module(spec[0])
    entry = RegisteredPlanner(name, getattr(module, spec[1]),
                              getattr(module, spec[2]) if spec[2] else None, spec[3])
    _REGISTERED[name] = entry
    return entry
