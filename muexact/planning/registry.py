"""The planners :func:`muexact.planning.plan` can run, by name; a new planner joins in one line.

Example::

    from muexact.planning import plan
    from muexact.planning.registry import register_planner

    register_planner("my-greedy", lambda checker, rng, n: greedy_best_first(checker, n))
    plan("MG-SU", planner="my-greedy", p_max="0.1", mode="endpoints")

The built-in planners are one record each (:data:`BUILTIN_PLANNERS`: name, search, options, kernels,
warm-up plans, Table I spelling), from which :data:`PLANNERS`, the kernel lists of
:mod:`~muexact.planning.native.jitcache`, the plans of :func:`muexact.planning.native.aot.warm_up`
and the Table I spellings are derived; they are loaded on first use, so the command line offers them
as ``--planner`` choices without importing numpy or numba.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass

from muexact.errors import ParameterError
from muexact.planning.contract import Planner

__all__ = ["PLANNERS", "BUILTIN_PLANNERS", "BUILTIN", "BuiltinPlanner", "RegisteredPlanner",
           "register_planner", "get_planner", "planner_names", "sweep_planners"]

@dataclass(frozen=True)
class BuiltinPlanner:
    """One built-in planner, everything the rest of the package needs to know of it.

    ``name`` its ``--planner`` name; ``module`` / ``search`` / ``warm_up`` where its search and
    its warm-up live (``warm_up`` "" for none); ``options`` the keyword options its search takes;
    ``kernels`` its own compiled kernels (``"module:function"``; the cold-cache notice and
    ``muexact warmup``, :mod:`~muexact.planning.native.jitcache`); ``warm_plans`` the
    ``planner_options`` of the small plans the ahead-of-time build runs to reach each of its
    kernels (:func:`muexact.planning.native.aot.warm_up`); ``table1`` its spelling in the Table I
    outputs, "" when it is not one of ``muexact bench table1``'s planners; ``sweep_options``
    ``(option, SweepSpec field)`` pairs the sweep hands on.
    """

    name: str
    module: str
    search: str
    warm_up: str = ""
    options: tuple[str, ...] = ()
    kernels: tuple[str, ...] = ()
    warm_plans: tuple[dict[str, str], ...] = ()
    table1: str = ""
    sweep_options: tuple[tuple[str, str], ...] = ()


#: where the built-in searches (planners/) and their compiled loops (native/) live
_S = "muexact.planning.planners."
_N = "muexact.planning.native."
_HASTAR_KERNELS = (_N + "hybrid_astar_loop:end_cells", _N + "hybrid_astar_loop:_search")

#: the built-in planners, in the order of the ``--planner`` choices; ``hybrid-astar-published``
#: is Hybrid A* under the published code's rules (``muexact.planning.planners.hybrid_astar``);
#: ``hybrid-astar-labels`` keeps labels by what the path hit
#: (``muexact.planning.planners.hybrid_astar_labels``)
BUILTIN_PLANNERS = (
    BuiltinPlanner("rrt", _S + "rrt", "rrt", "warm_up", ("expand", "loop"),
                   tuple(_N + "rrt_loop:" + k for k in ("nearest_kernel", "pick_primitive",
                                                        "closest_kernel", "_rrt_search")),
                   ({"expand": "one"}, {"expand": "all"}), "RRT", (("expand", "rrt_expand"),)),
    BuiltinPlanner("hybrid-astar", _S + "hybrid_astar", "search", "warm_up", ("rules", "loop"),
                   _HASTAR_KERNELS, ({"rules": "muexact"}, {"rules": "published"}), "HA*",
                   (("rules", "hastar_rules"),)),
    BuiltinPlanner("greedy", _S + "examples_greedy", "search"),
    BuiltinPlanner("hybrid-astar-published", _S + "hybrid_astar", "search_published", "warm_up",
                   ("loop",), _HASTAR_KERNELS),
    BuiltinPlanner("hybrid-astar-labels", _S + "hybrid_astar_labels", "search", "warm_up",
                   ("labels_per_cell", "max_labels", "heuristic", "xy_cell", "theta_cell",
                    "ties", "weight"),
                   (_N + "hybrid_astar_loop:end_cells", _N + "hit_rows:fill_rows"), ({},),
                   "HA*-labels"),
)
#: the built-in planners' names (the ``--planner`` choices of ``muexact plan``)
PLANNERS = tuple(b.name for b in BUILTIN_PLANNERS)
#: a built-in planner's record by name
BUILTIN = {b.name: b for b in BUILTIN_PLANNERS}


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

    Parameters
    ----------
    name
        The planner's name, as ``muexact.plan(planner=...)`` and ``muexact plan`` take it.
    search
        The search, ``search(checker, rng, max_iterations) -> SearchResult``.
    warm_up
        Called once before timed plans (to load compiled code), or ``None``.
    replace
        Whether to replace a planner already registered under ``name``.
    options
        The keyword arguments ``search`` also takes (``planner_options``).

    >>> from muexact.planning.planners.examples_greedy import greedy_best_first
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
    if not replace and (name in BUILTIN or name in _REGISTERED):
        raise ParameterError("planner", f"{name!r} is taken; pass replace=True to replace it")
    entry = RegisteredPlanner(name, search, warm_up, tuple(options))
    _REGISTERED[name] = entry
    return entry


def planner_names() -> tuple[str, ...]:
    """The built-in planners, then the registered ones in registration order."""
    return PLANNERS + tuple(n for n in _REGISTERED if n not in BUILTIN)


def get_planner(name: str) -> RegisteredPlanner:
    """The planner called ``name`` (a built-in is imported now), or :class:`ParameterError`."""
    entry = _REGISTERED.get(name) if isinstance(name, str) else None
    if entry is not None:
        return entry
    spec = BUILTIN.get(name) if isinstance(name, str) else None
    if spec is None:
        raise ParameterError("planner", f"unknown planner {name!r}; choose one of "
                                        f"{', '.join(planner_names())}")
    module = importlib.import_module(spec.module)
    entry = RegisteredPlanner(name, getattr(module, spec.search),
                              getattr(module, spec.warm_up) if spec.warm_up else None,
                              spec.options)
    _REGISTERED[name] = entry
    return entry


def sweep_planners() -> tuple[str, ...]:
    """The planners of ``muexact bench table1``, in record order (those with a Table I
    spelling; ``muexact.experiments.table1.names.SWEEP_PLANNERS`` is this tuple)."""
    return tuple(b.name for b in BUILTIN_PLANNERS if b.table1)
