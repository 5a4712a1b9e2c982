"""One door for every planner: a planner *spec* (text) -> the search it names.

A spec is one of (tried in this order):

- a built-in or registered name (``rrt``, ``hybrid-astar-labels``, one given to
  :func:`~muexact.planning.registry.register_planner`);
- ``ompl:NAME``: OMPL's geometric planner ``NAME`` through ``muexact.ompl.planner(NAME)``
  (imported on first use; without it, one line saying so);
- ``MODULE:FUNC`` or ``FILE.py:FUNC``: a function of the
  :class:`~muexact.planning.contract.Planner` shape, loaded by
  :func:`muexact.loader.load_function` (as ``python -m`` and pytest import);
- a name an installed distribution declares in the entry-point group ``muexact.planners``
  (``[project.entry-points."muexact.planners"] my-planner = "pkg.mod:search"``), whose object
  is a ``Planner`` function or a :class:`~muexact.planning.registry.RegisteredPlanner`.

Whatever the spec, :func:`muexact.planning.plan` runs the search behind the same checker and
certification gate, so the certified guarantee applies to it as to the built-ins. A function
may carry a ``warm_up`` attribute (called during set-up, outside the timed search) and an
``options`` tuple (the keywords it takes). Bad specs are :class:`ParameterError` naming the spec.
"""

from __future__ import annotations

import importlib
import importlib.metadata
from typing import Any

from muexact.errors import InputError, MuexactError, ParameterError
from muexact.loader import load_function
from muexact.planning.registry import RegisteredPlanner, get_planner, planner_names

__all__ = ["ENTRY_POINT_GROUP", "OMPL_PREFIX", "resolve_planner", "spec_kind",
           "entry_point_names"]

#: the entry-point group a distribution declares its planners in
ENTRY_POINT_GROUP = "muexact.planners"
#: the prefix of an OMPL planner's spec (``ompl:RRTConnect``)
OMPL_PREFIX = "ompl:"


def spec_kind(spec: str) -> str:
    """Which door ``spec`` takes: ``"name"``, ``"ompl"``, ``"function"`` or ``"entry-point"``.

    >>> [spec_kind(s) for s in ("rrt", "ompl:RRTConnect", "pkg.mod:search", "my-planner")]
    ['name', 'ompl', 'function', 'entry-point']
    """
    if spec in planner_names():
        return "name"
    if spec.startswith(OMPL_PREFIX):
        return "ompl"
    if ":" in spec:
        return "function"
    return "entry-point"


def entry_point_names() -> tuple[str, ...]:
    """The planner names installed distributions declare in :data:`ENTRY_POINT_GROUP`."""
    return tuple(sorted({ep.name for ep in importlib.metadata.entry_points(
        group=ENTRY_POINT_GROUP)}))


def _entry(spec: str, obj: Any, where: str) -> RegisteredPlanner:
    """A loaded object as a planner entry (ParameterError naming ``spec`` when it is none)."""
    if isinstance(obj, RegisteredPlanner):
        return RegisteredPlanner(spec, obj.search, obj.warm_up, obj.options)
    if not callable(obj) and callable(getattr(obj, "search", None)):
        obj, owner = obj.search, obj  # an object with a search method (muexact.ompl's)
        warm = getattr(owner, "warm_up", None)
        return RegisteredPlanner(spec, obj, warm if callable(warm) else None,
                                 _options(getattr(owner, "options", ())))
    if not callable(obj):
        raise ParameterError("planner", f"{spec!r}: {where} is not a planner (a function "
                                        "search(checker, rng, max_iterations) -> SearchResult)")
    warm = getattr(obj, "warm_up", None)
    return RegisteredPlanner(spec, obj, warm if callable(warm) else None,
                             _options(getattr(obj, "options", ())))


def _options(options: Any) -> tuple[str, ...]:
    """A planner's declared keyword options: a tuple of names, else none."""
    if isinstance(options, tuple) and all(isinstance(o, str) for o in options):
        return options
    return ()


def _ompl(spec: str) -> RegisteredPlanner:
    name = spec[len(OMPL_PREFIX):]
    if not name:
        raise ParameterError("planner", f"{spec!r}: name an OMPL planner, e.g. ompl:RRTConnect")
    try:
        ompl = importlib.import_module("muexact.ompl")
    except ModuleNotFoundError as exc:
        if exc.name not in ("muexact.ompl", "ompl"):
            raise
        raise ParameterError("planner", f"{spec!r}: OMPL planners need muexact.ompl and the "
                                        "ompl package (pip install 'muexact[ompl]')") from None
    if not ompl.available():
        raise ParameterError("planner", f"{spec!r}: the ompl package is not installed (pip "
                                        "install 'muexact[ompl]')")
    try:
        found = ompl.planner(name)
    except MuexactError as exc:
        raise ParameterError("planner", f"{spec!r}: {getattr(exc, 'problem', exc)}") from None
    return _entry(spec, found, f"muexact.ompl.planner({name!r})")


def _entry_point(spec: str) -> RegisteredPlanner:
    eps = [ep for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)
           if ep.name == spec]
    if not eps:
        installed = entry_point_names()
        more = f"; installed entry points: {', '.join(installed)}" if installed else ""
        raise ParameterError("planner", f"unknown planner {spec!r}: not a built-in "
                             f"({', '.join(planner_names())}), ompl:NAME, MODULE:FUNC, "
                             f"FILE.py:FUNC or a {ENTRY_POINT_GROUP} entry point{more}")
    try:
        obj = eps[0].load()
    except Exception as exc:  # the distribution's module failed: bad input
        raise ParameterError("planner", f"{spec!r}: entry point {eps[0].value} does not load: "
                                        f"{type(exc).__name__}: {exc}") from None
    return _entry(spec, obj, f"entry point {eps[0].value}")


def resolve_planner(spec: Any) -> RegisteredPlanner:
    """The planner ``spec`` names (see the module docstring); ParameterError naming the spec.

    >>> resolve_planner("rrt").name
    'rrt'
    >>> resolve_planner("no-such-planner")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    muexact.errors.ParameterError: planner: unknown planner 'no-such-planner': not a built-in ...
    """
    if not isinstance(spec, str) or not spec.strip():
        raise ParameterError("planner", f"a planner spec must be a non-empty string, got "
                                        f"{spec!r}")
    kind = spec_kind(spec)
    if kind == "name":
        return get_planner(spec)
    if kind == "ompl":
        return _ompl(spec)
    if kind == "entry-point":
        return _entry_point(spec)
    try:  # the loader imports a module or file once per process
        fn = load_function(spec, "planner")
    except InputError as exc:
        raise ParameterError("planner", f"{spec!r}: {exc.problem}") from None
    return _entry(spec, fn, spec)
