"""Four continuous planners to show the scene oracle's verdicts (docs/oracle.md, the benchmark).

Each has the oracle's shape ``plan(scene, p_max, seed) -> poses or None``:

- :class:`WitnessPlanner`: correct; drives a reduced instance's witness (a safe chain of
  primitives), finds nothing on an unsatisfiable one;
- :func:`teleporting_planner`: illegal; jumps from the start straight to the goal box centre;
- :class:`RiskBlindPlanner`: ignores risk; drives a reduced scene's first door of every wall (a
  legal chain of primitives, whatever scenarios it hits);
- :func:`never_planner`: never finds a path (a miss on every feasible instance).

The planners holding per-instance routes are built from the instances
(:meth:`WitnessPlanner.of`, :meth:`RiskBlindPlanner.of`) and look a scene up by its name.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from fractions import Fraction

from muexact.oracle.scene_suite import SceneInstance
from muexact.planning.scenes.scene import Scene
from reductions.sat_to_scene import reduce_cnf_to_scene, scene_route

__all__ = ["WitnessPlanner", "RiskBlindPlanner", "teleporting_planner", "never_planner"]

Poses = list[list[float]]


@dataclass(frozen=True)
class WitnessPlanner:
    """The known witness of each instance (by scene name), or None where none is known."""

    routes: dict[str, Poses] = field(default_factory=dict)

    @classmethod
    def of(cls, instances: Iterable[SceneInstance]) -> WitnessPlanner:
        """The witnesses of ``instances``."""
        return cls({i.scene.name or i.name: [list(map(float, p)) for p in i.witness]
                    for i in instances if i.witness is not None})

    def __call__(self, scene: Scene, p_max: Fraction, seed: int) -> Poses | None:
        """The witness of ``scene`` (None: no known safe path)."""
        return self.routes.get(scene.name or "")


@dataclass(frozen=True)
class RiskBlindPlanner:
    """Through the first door of every wall of a reduced scene (by scene name): risk ignored."""

    routes: dict[str, Poses] = field(default_factory=dict)

    @classmethod
    def of(cls, instances: Iterable[SceneInstance]) -> RiskBlindPlanner:
        """The first-door routes of the reduced ``instances``."""
        out = {}
        for i in instances:
            if i.cnf is not None:
                reduced = reduce_cnf_to_scene(i.cnf, name=i.scene.name)
                lanes = [s.doors[0][0] for s in reduced.strips]
                out[i.scene.name or i.name] = [list(map(float, p))
                                               for p in scene_route(reduced, lanes)]
        return cls(out)

    def __call__(self, scene: Scene, p_max: Fraction, seed: int) -> Poses | None:
        """The first-door route of ``scene`` (None on a scene that is not a reduced one)."""
        return self.routes.get(scene.name or "")


def teleporting_planner(scene: Scene, p_max: Fraction, seed: int) -> Poses:
    """Illegal on purpose: the start, then the goal box centre (no primitive drives that)."""
    (x0, x1), (y0, y1) = scene.goal_box[0], scene.goal_box[1]
    return [list(scene.start), [(x0 + x1) / 2, (y0 + y1) / 2, float(scene.start[2])]]


def never_planner(scene: Scene, p_max: Fraction, seed: int) -> None:
    """Finds nothing, ever."""
    del scene, p_max, seed
    return None
