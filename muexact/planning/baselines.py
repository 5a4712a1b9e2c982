"""Baselines a user would compare against: planners that resolve the scenario layer naively.

Both replace the scene's maps by one certain scenario each and leave the Gaussian pose noise to
the same sequential test (the SPRT at the same ``p_max``), so they run through the same checker
and planners as the real thing; the returned path is then certified on the *original* scene.

- ``all-real``: every obstacle of every scenario exists (each map becomes one scenario of
  probability 1 holding all its obstacles). Safe, but blind to the scenario probabilities: a
  corridor that is blocked in any scenario is closed (BL has no path at all).
- ``most-likely``: each map's most probable scenario is taken as the truth and the others are
  ignored (the first one wins a tie), as a planner that trusts its perception would. Unsafe: it
  drives through obstacles of the less likely scenarios (BL's wall, MG-SU's 1 % scenario).

Example::

    from muexact.planning.sceneio import builtin_scene
    naive = baseline_scene(builtin_scene("BL"), "most-likely")
    len(naive.maps[0].scenarios)   # 1
"""

from __future__ import annotations

import dataclasses
from fractions import Fraction

from muexact.errors import ParameterError
from muexact.model import Map, Scenario
from muexact.planning.scene import Scene

#: baseline name -> one-line description
BASELINES = {
    "all-real": "every obstacle of every scenario exists (safe but blind)",
    "most-likely": "each map's most probable scenario is the truth, the others ignored (unsafe)",
}


def baseline_scene(scene: Scene, kind: str) -> Scene:
    """The scene a baseline plans in: each map collapsed to one certain scenario.

    >>> from muexact.planning.sceneio import builtin_scene
    >>> s = baseline_scene(builtin_scene("MG-HU"), "all-real")
    >>> [len(m.scenarios[0].obstacles) for m in s.maps]
    [1, 2]
    """
    if kind not in BASELINES:
        raise ParameterError("test", f"unknown baseline {kind!r}; choose one of "
                                     f"{', '.join(BASELINES)}")
    maps = []
    for m in scene.maps:
        if kind == "all-real":
            obstacles = tuple(o for s in m.scenarios for o in s.obstacles)
            name = "all scenarios"
        else:
            best = max(range(len(m.scenarios)), key=lambda j: (m.scenarios[j].p, -j))
            obstacles = m.scenarios[best].obstacles
            name = m.scenarios[best].name or f"scenario {best}"
        maps.append(Map((Scenario(Fraction(1), obstacles, name),), m.name))
    return dataclasses.replace(scene, maps=tuple(maps))
