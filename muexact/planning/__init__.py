"""Continuous-space planning under mixed uncertainty: scenes, geometry, primitives, world pool.

Module map: the public surface here, the rest in sub-packages (each ``__init__`` maps its modules).
The public names are exported lazily (``_EXPORTS``): ``muexact.planning.plan`` and the rest work.

- ``contract``: The planner contract: what a planner may use of the checker, and what it hands
  back.
- ``registry``: The planners :func:`muexact.planning.plan` can run, by name; a new planner joins in
  one line.
- ``planner_spec``: One door for every planner: a planner *spec* (text) -> the search it names.
- ``planner_api``: ``plan()``: one planning run end to end (scene, pool, test, checker, planner,
  certified p_coll).
- ``scenes/``: the scene model, its files, geometry, motion primitives and pictures.
- ``check/``: the chance constraint: world pools, the checker and its memo, the gate, certified
  collision probabilities, the baselines' scenes.
- ``planners/``: the built-in searches (written against the planner contract) and the demo.
- ``native/``: the compiled side: kernels, compiled loops, the checker's arrays for them, and where
  their machine code comes from (JIT or ahead-of-time build).
"""

from __future__ import annotations

from muexact._lazy import lazy_exports

#: public name -> "module:attribute", imported on first use
_EXPORTS: dict[str, str] = {
    "Scene": "muexact.planning.scenes.scene:Scene",
    "load_scene": "muexact.planning.scenes.sceneio:load_scene",
    "parse_scene": "muexact.planning.scenes.sceneio:parse_scene",
    "scene_to_json": "muexact.planning.scenes.sceneio:scene_to_json",
    "dump_scene": "muexact.planning.scenes.sceneio:dump_scene",
    "read_poses": "muexact.planning.scenes.posesio:read_poses",
    "parse_poses": "muexact.planning.scenes.posesio:parse_poses",
    "builtin_scene": "muexact.planning.scenes.sceneio:builtin_scene",
    "BUILTIN": "muexact.planning.scenes.sceneio:BUILTIN",
    "apply_primitives": "muexact.planning.scenes.primitives:apply_primitives",
    "swept_poses": "muexact.planning.scenes.primitives:swept_poses",
    "footprint_in_region": "muexact.planning.scenes.geometry:footprint_in_region",
    "WorldPool": "muexact.planning.check.worlds:WorldPool",
    "certify_path": "muexact.planning.check.certify:certify_path",
    "CertifiedPCollision": "muexact.planning.check.certify:CertifiedPCollision",
    "plot_scene": "muexact.planning.scenes.scene_plot:plot_scene",
    "plan": "muexact.planning.planner_api:plan",
    "register_planner": "muexact.planning.registry:register_planner",
    "planner_names": "muexact.planning.registry:planner_names",
    "PlannerChecker": "muexact.planning.contract:PlannerChecker",
    "Planner": "muexact.planning.contract:Planner",
    "Node": "muexact.planning.contract:Node",
    "SearchResult": "muexact.planning.contract:SearchResult",
    "most_likely_world": "muexact.planning.check.baselines:most_likely_world",
    "free_in_most_likely_world": "muexact.planning.check.baselines:free_in_most_likely_world",
    "per_state_risk": "muexact.planning.check.baselines:per_state_risk",
    "per_state_rule": "muexact.planning.check.baselines:per_state_rule",
    "motion_poses": "muexact.planning.scenes.motions:motion_poses",
    "resample": "muexact.planning.scenes.motions:resample",
    "path_test": "muexact.planning.scenes.motions:path_test",
}

__all__ = list(_EXPORTS)


__getattr__, __dir__ = lazy_exports("muexact.planning", _EXPORTS, globals())
