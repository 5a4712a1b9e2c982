"""The explorer's numbers for the continuous reduction (``muexact explain --scene``).

A state's path is :func:`reductions.sat_to_scene.scene_route` through the door the page chooses in
each wall (a model's is exactly its ``scene_witness``). The exact risk is that of the path's swept
poses with the touching band counted in (``certify.checked_poses`` and ``fixed_hits``, as
``decode_scene_path`` computes it), from the scenarios it hits, by Eqs. (1)-(2). The route is cut
at every wall into segments; equal segments are drawn and checked once and shared by the states.
A path within ``p_max`` is decoded by ``decode_scene_path`` on its whole pose list; a path above
``p_max`` does not decode (the decoder's first test), and the page says so with its risk.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from muexact.errors import InputError
from muexact.planning.scenes.scene import Scene
from reductions.dimacs import CNF
from reductions.explorer import (
    MAX_STRIPS,
    Explorer,
    ExplorerState,
    Segment,
    carried_assignments,
    clause_truth,
    door_choice,
    eq2_terms,
    key_of,
    literal_name,
    risk_of,
)
from reductions.sat_to_scene import CLEAR, WALL, ReducedScene, reduce_cnf_to_scene, scene_route

#: Decimals of the drawn poses (metres) and of the key that identifies equal segments.
DRAW_DECIMALS = 3


def _pieces(reduced: ReducedScene, poses: np.ndarray) -> list[np.ndarray]:
    """``poses`` cut after each wall: piece ``t`` ends at the first pose past wall ``t`` (as
    ``scene_route`` drives on until it clears the wall), the last piece at the goal; consecutive
    pieces share their boundary pose."""
    cuts = [0]
    k = 0
    for s in reduced.strips:
        while k < len(poses) - 1 and poses[k][0] <= s.x0 + WALL + CLEAR:
            k += 1
        cuts.append(k)
    cuts.append(len(poses) - 1)
    return [poses[a:b + 1] for a, b in zip(cuts, cuts[1:], strict=False) if b > a] or [poses]


def _hits(scene: Scene, pts: np.ndarray, near: float,
          prepared: dict[tuple[int, int, int], Any]) -> frozenset[tuple[int, int]]:
    """The scenarios ``(map, scenario)`` the checked poses ``pts`` hit, touching band counted in
    (``certify.fixed_hit_band``, its upper bound). Only obstacles whose x-range comes within
    ``near`` (the footprint's reach from its pose, plus a margin) of some pose are tested: a
    farther one cannot meet the footprint."""
    from muexact.planning.check.certify import fixed_hit_band
    from muexact.planning.check.worlds import PreparedObstacle

    lo, hi = float(pts[:, 0].min()) - near, float(pts[:, 0].max()) + near
    out = set()
    for i, j, k, o in scene.obstacles():
        xs = [x + o.mean[0] for x, _ in o.polygon]
        if (i, j) in out or (o.mean[2] == 0 and (max(xs) < lo or min(xs) > hi)):
            continue
        ob = prepared.get((i, j, k))
        if ob is None:
            ob = prepared[(i, j, k)] = PreparedObstacle.of(o)
        assert not ob.random  # a reduced scene's doors are fixed
        if fixed_hit_band(scene, pts, ob)[1]:
            out.add((i, j))
    return frozenset(out)


def _scenario_name(name: str) -> str:
    """A reduced scene's scenario (``x3``, ``nx3``, ``neither``) as the page names it."""
    if name == "neither":
        return "none"
    return literal_name(int(name[1:]) if name.startswith("x") else -int(name[2:]))


def scene_explorer(cnf: CNF, progress: Callable[[int], None] | None = None
                   ) -> tuple[Explorer, ReducedScene, tuple[np.ndarray, ...]]:
    """The explorer data of ``reduce_cnf_to_scene(cnf)``, the reduced scene, and each segment's
    poses ``(k, 3)`` (the page draws footprints along them)."""
    from muexact.planning.check.certify import checked_poses
    from reductions.sat_to_scene import decode_scene_path

    walls = cnf.num_vars + cnf.num_clauses  # one per variable and per clause
    if walls > MAX_STRIPS:
        raise InputError("formula", f"its scene has {walls} walls; the explorer page draws at "
                                    f"most {MAX_STRIPS}")
    reduced = reduce_cnf_to_scene(cnf)
    assert len(reduced.strips) == walls
    scene = reduced.scene
    names = tuple(tuple(_scenario_name(s.name or "") for s in m.scenarios) for m in scene.maps)
    probs = tuple(tuple(s.p for s in m.scenarios) for m in scene.maps)
    terms = eq2_terms(names, probs)
    assert scene.p_max is not None
    near = max(math.hypot(x, y) for x, y in scene.footprint) + 0.05
    prepared: dict[tuple[int, int, int], Any] = {}
    seg_index: dict[bytes, int] = {}
    seg_poses: list[np.ndarray] = []
    seg_hits: list[frozenset[tuple[int, int]]] = []
    empty = next((k for k, c in enumerate(cnf.clauses) if not c), None)
    no_path = (None if empty is None else
               f"clause c{empty + 1} is empty: its wall has no door, so no path reaches the goal "
               f"under any assignment")
    carried, complete, text = carried_assignments(cnf)
    states = []
    for k, values in enumerate(carried):
        if progress is not None:
            progress(k)
        truth = clause_truth(cnf, values)
        if no_path is not None:
            states.append(ExplorerState(key_of(values), (), (), (0,) * cnf.num_vars, None, None,
                                        False, truth, "none: no path reaches the goal"))
            continue
        choice = [door_choice([lit for _, lit in s.doors], values) for s in reduced.strips]
        lanes = [s.doors[t][0] for s, t in zip(reduced.strips, choice, strict=True)]
        poses = scene_route(reduced, lanes)
        ids = []
        for piece in _pieces(reduced, poses):
            key = np.round(piece, 9).tobytes()
            if key not in seg_index:
                seg_index[key] = len(seg_poses)
                seg_poses.append(piece)
                seg_hits.append(_hits(scene, checked_poses(scene, piece, "swept"), near,
                                      prepared))
            ids.append(seg_index[key])
        hit = frozenset().union(*(seg_hits[s] for s in ids))
        masks = tuple(sum(1 << j for (i2, j) in hit if i2 == i) for i in range(len(scene.maps)))
        p_safe, p = risk_of(masks, terms)
        safe = p <= scene.p_max
        if safe:
            d = decode_scene_path(reduced, poses)
            assert d.p_coll == p, (d.p_coll, p)  # the decoder's own risk of the whole path
            decoded = d.assignment.dimacs() if d.ok and d.assignment else f"none: {d.reason}"
        else:
            decoded = f"none: exact p_coll {p} > p_max {scene.p_max}"
        doors = tuple(s.doors[t][1] for s, t in zip(reduced.strips, choice, strict=True))
        states.append(ExplorerState(key_of(values), tuple(ids), doors, masks, p_safe, p, safe,
                                    truth, decoded))
    segments: tuple[Segment, ...] = tuple(
        tuple((round(float(x), DRAW_DECIMALS), round(float(y), DRAW_DECIMALS))
              for x, y, _ in piece) for piece in seg_poses)
    explorer = Explorer("scene", cnf, scene.p_max, tuple(m.name or f"map {i}" for i, m in
                                                         enumerate(scene.maps)),
                        names, probs, terms, segments, tuple(states), complete, text, no_path)
    return explorer, reduced, tuple(seg_poses)
