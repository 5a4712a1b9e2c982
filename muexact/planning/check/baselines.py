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

    from muexact.planning.scenes.sceneio import builtin_scene
    naive = baseline_scene(builtin_scene("BL"), "most-likely")
    len(naive.maps[0].scenarios)   # 1

The paper's two naive checks, as functions a user's own planner might use (docs/ompl.md shows
why they fail: no per-state rule bounds a whole path's risk):

- :func:`most_likely_world`: the one world a planner trusting its perception sees (each map's
  most probable scenario, every obstacle at its mean pose); :func:`free_in_most_likely_world`
  checks poses against it.
- :func:`per_state_risk` / :func:`per_state_rule`: each pose's own share of pool worlds hit, and
  the rule "every pose at most ``p_max``".
"""

from __future__ import annotations

import dataclasses
from fractions import Fraction
from typing import Any

import numpy as np

from muexact.errors import ParameterError
from muexact.model import Map, Obstacle, Scenario
from muexact.planning.scenes.scene import Scene

__all__ = ["BASELINES", "baseline_scene", "most_likely_world", "free_in_most_likely_world",
           "per_state_risk", "per_state_rule"]

#: baseline name -> one-line description
BASELINES = {
    "all-real": "every obstacle of every scenario exists (safe but blind)",
    "most-likely": "each map's most probable scenario is the truth, the others ignored (unsafe)",
}


def baseline_scene(scene: Scene, kind: str) -> Scene:
    """The scene a baseline plans in: each map collapsed to one certain scenario.

    >>> from muexact.planning.scenes.sceneio import builtin_scene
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


def most_likely_world(scene: Scene) -> Scene:
    """The most likely world: each map's most probable scenario, every obstacle fixed at its
    mean pose (zero covariance): one deterministic scene.

    Parameters
    ----------
    scene
        The uncertain scene to collapse.

    >>> from muexact.planning.scenes.sceneio import builtin_scene
    >>> w = most_likely_world(builtin_scene("MG-SU"))
    >>> [float(m.scenarios[0].obstacles[0].cov[0][0]) for m in w.maps]
    [0.0]
    """
    naive = baseline_scene(scene, "most-likely")
    zero = [0.0, 0.0, 0.0]
    maps = tuple(Map((Scenario(Fraction(1), tuple(Obstacle.with_diagonal(o.polygon, o.mean, zero)
                                                  for o in m.scenarios[0].obstacles),
                               m.scenarios[0].name),), m.name) for m in naive.maps)
    return dataclasses.replace(naive, maps=maps)


def free_in_most_likely_world(scene: Scene, poses: Any) -> bool:
    """Whether the footprint at every one of ``poses`` (checked poses, (n, 3)) stays legal and
    off every obstacle of :func:`most_likely_world` (the naive validity check).

    Parameters
    ----------
    scene
        The uncertain scene.
    poses
        The checked poses, ``(n, 3)``.
    """
    from muexact.planning.check.worlds import WorldPool
    from muexact.planning.scenes.geometry import footprint_in_region

    p = np.ascontiguousarray(np.asarray(poses, dtype=np.float64).reshape(-1, 3))
    if not bool(np.all(footprint_in_region(scene, p))):
        return False
    return not bool(WorldPool(most_likely_world(scene), 1, 0).collides_all(p)[0])


def per_state_risk(pool: Any, poses: Any) -> np.ndarray:
    """Per pose of ``poses`` (n, 3): the share of the pool's worlds its footprint collides in.

    Parameters
    ----------
    pool
        The :class:`~muexact.planning.check.worlds.WorldPool` of sampled worlds.
    poses
        The checked poses, ``(n, 3)``.
    """
    p = np.ascontiguousarray(np.asarray(poses, dtype=np.float64).reshape(-1, 3))
    return np.array([np.count_nonzero(pool.collides_all(p[k:k + 1])) / pool.size
                     for k in range(len(p))])


def per_state_rule(pool: Any, poses: Any, p_max: Any) -> bool:
    """The per-state rule: every pose's own risk (:func:`per_state_risk`) is at most ``p_max``.
    It says nothing of the path: the union of many poses' worlds can exceed ``p_max``.

    Parameters
    ----------
    pool
        The :class:`~muexact.planning.check.worlds.WorldPool` of sampled worlds.
    poses
        The checked poses, ``(n, 3)``.
    p_max
        The bound, exact (a Fraction, or text such as ``"1/10"``): counts are compared exactly.
    """
    from muexact.sequential.params import as_fraction

    bound = as_fraction(p_max, "p_max")
    p = np.ascontiguousarray(np.asarray(poses, dtype=np.float64).reshape(-1, 3))
    return all(Fraction(int(np.count_nonzero(pool.collides_all(p[k:k + 1]))), pool.size) <= bound
               for k in range(len(p)))
