"""Continuous-space planning under mixed uncertainty: scenes, geometry, primitives, world pool.

Module map (each imports numpy/shapely/numba only when it is itself imported):

- ``scene``: the frozen :class:`Scene` (region, footprint, kinematics, start, goal box, maps).
- ``sceneio``: the ``muexact-scene/1`` format and the paper's four problems by name.
- ``posesio``: the ``muexact-poses/1`` format (a path, as ``muexact plan -o`` writes it).
- ``geometry``: convex separating-axis tests (numba) for footprints against obstacles.
- ``primitives``: differential-drive (unicycle) motion primitives in closed form.
- ``worlds``: :class:`WorldPool`, pre-drawn world samples and the planners' collision hot path.
- ``certify``: the certified collision probability of a path.
- ``plot_scene``: matplotlib pictures of a scene, its obstacle samples and a path.
- ``contract``: the planner contract: :class:`PlannerChecker` (what a planner may use of the
  checker), :class:`Node`, :class:`SearchResult`, the :class:`Planner` shape.
- ``registry``: planners by name; :func:`register_planner` adds one in a line.
- ``checker``: the chance-constraint checker; ``rrt``, ``hybrid_astar``, ``examples_greedy``:
  the planners.
- ``planner_api``: :func:`plan` (scene, pool, test, checker, a registered planner, certification).
"""

from __future__ import annotations

from muexact._lazy import lazy_exports

#: public name -> "module:attribute", imported on first use
_EXPORTS: dict[str, str] = {
    "Scene": "muexact.planning.scene:Scene",
    "load_scene": "muexact.planning.sceneio:load_scene",
    "parse_scene": "muexact.planning.sceneio:parse_scene",
    "scene_to_json": "muexact.planning.sceneio:scene_to_json",
    "dump_scene": "muexact.planning.sceneio:dump_scene",
    "read_poses": "muexact.planning.posesio:read_poses",
    "parse_poses": "muexact.planning.posesio:parse_poses",
    "builtin_scene": "muexact.planning.sceneio:builtin_scene",
    "BUILTIN": "muexact.planning.sceneio:BUILTIN",
    "apply_primitives": "muexact.planning.primitives:apply_primitives",
    "swept_poses": "muexact.planning.primitives:swept_poses",
    "footprint_in_region": "muexact.planning.geometry:footprint_in_region",
    "WorldPool": "muexact.planning.worlds:WorldPool",
    "certify_path": "muexact.planning.certify:certify_path",
    "CertifiedPCollision": "muexact.planning.certify:CertifiedPCollision",
    "plot_scene": "muexact.planning.scene_plot:plot_scene",
    "plan": "muexact.planning.planner_api:plan",
    "register_planner": "muexact.planning.registry:register_planner",
    "planner_names": "muexact.planning.registry:planner_names",
    "PlannerChecker": "muexact.planning.contract:PlannerChecker",
    "Planner": "muexact.planning.contract:Planner",
    "Node": "muexact.planning.contract:Node",
    "SearchResult": "muexact.planning.contract:SearchResult",
    "most_likely_world": "muexact.planning.baselines:most_likely_world",
    "free_in_most_likely_world": "muexact.planning.baselines:free_in_most_likely_world",
    "per_state_risk": "muexact.planning.baselines:per_state_risk",
    "per_state_rule": "muexact.planning.baselines:per_state_rule",
    "motion_poses": "muexact.planning.motions:motion_poses",
    "resample": "muexact.planning.motions:resample",
    "path_test": "muexact.planning.motions:path_test",
}

__all__ = list(_EXPORTS)


__getattr__, __dir__ = lazy_exports("muexact.planning", _EXPORTS, globals())
