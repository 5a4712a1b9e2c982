"""muexact: exact ground truth and fast sampling planners for mixed-uncertainty path planning.

The public API is re-exported here lazily, so that ``import muexact`` stays cheap and heavy
dependencies (numpy, python-sat, matplotlib) load only when the part that needs them
is used.
"""

from __future__ import annotations

from muexact._lazy import lazy_exports

__version__ = "0.1.0"

#: public name -> "module:attribute"
_EXPORTS: dict[str, str] = {
    # errors
    "MuexactError": "muexact.errors:MuexactError",
    "InputError": "muexact.errors:InputError",
    # exact probability (Eqs. (1)-(2))
    "collision_probability": "muexact.probability:collision_probability",
    "p_coll_from_hits": "muexact.probability:p_coll_from_hits",
    "Interval": "muexact.interval:Interval",
    # data model
    "Obstacle": "muexact.model:Obstacle",
    "Scenario": "muexact.model:Scenario",
    "Map": "muexact.model:Map",
    "GridObstacle": "muexact.exact.grid:GridObstacle",
    "GridProblem": "muexact.exact.grid:GridProblem",
    "PathEvaluation": "muexact.exact.grid:PathEvaluation",
    "evaluate_path": "muexact.exact.grid:evaluate_path",
    "p_coll": "muexact.exact.grid:p_coll",
    # files
    "load_grid": "muexact.exact.gridio:load_grid",
    "parse_grid": "muexact.exact.gridio:parse_grid",
    "dump_grid": "muexact.exact.gridio:dump_grid",
    "grid_to_json": "muexact.exact.gridio:grid_to_json",
    "Solution": "muexact.exact.solution:Solution",
    "load_solution": "muexact.exact.solution:load_solution",
    # checking
    "check_solution": "muexact.exact.check:check_solution",
    "CheckReport": "muexact.exact.check:CheckReport",
    # hypothesis strategies live in muexact.strategies (import it explicitly)
    # later layers
    "solve": "muexact.exact.solvers:solve",
    "plan": "muexact.planning:plan",
}

__all__ = ["__version__", *_EXPORTS]


__getattr__, __dir__ = lazy_exports("muexact", _EXPORTS, globals())
