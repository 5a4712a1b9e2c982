"""The CNF -> continuous-scene reduction: 3-SAT as walls the paper's robot must drive through.

The scene is a long corridor (heading east) crossed by *strips*, one per variable and then one per
clause. A strip is a wall from the region's bottom to its top, static except its *doors*; a door
is a fixed (zero-covariance) obstacle of the scenario of its literal. Doors sit on *lanes*, rows
one lane-change manoeuvre of the robot apart. Every path from the start (left of every strip) to
the goal (right of all of them) crosses every strip through a door, so it hits at least one
literal's scenario per variable and per clause; ``p_max`` lies between the risk of hitting one
literal per variable and that of hitting both literals of a variable. See ``docs/reduction.md``.

Interface (stable)::

    reduce_cnf_to_scene(cnf, name=None) -> ReducedScene     # .scene, .record, .document()
    scene_probabilities(n) -> Probabilities                 # q, p_max, witness/nonwitness risk
    scene_witness(reduced, assignment) -> np.ndarray (k, 3) # primitive path, swept-safe
    scene_route(reduced, lanes) -> np.ndarray (k, 3)        # through door lanes[t] of strip t
    scene_reduction(doc) -> (ReducedScene, Scene)           # read back (re-checked) from JSON
    decode_scene_path(scene, record, poses) -> Decoding     # the model a safe path encodes
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from muexact import jsonio
from muexact.errors import InputError, ParameterError
from muexact.model import Map, Obstacle, Scenario
from muexact.planning.scenes.primitives import apply_primitives
from muexact.planning.scenes.scene import Scene
from muexact.planning.scenes.sceneio import builtin_scene, parse_scene, scene_to_json
from muexact.rationals import fraction_to_str
from reductions.dimacs import CNF, check_size
from reductions.sat_to_grid import Assignment, Decoding, as_assignment, distinct_literals

#: Most variables, clauses and distinct literals in a clause of a formula reduced to a scene
#: (docs/reduction.md, "Limits": a scene grows by a strip per variable and clause, a lane per
#: literal of the longest clause)
SCENE_MAX_VARIABLES = 1_000
SCENE_MAX_CLAUSES = 2_000
SCENE_MAX_CLAUSE_LENGTH = 20

#: The value of ``extra["reduction"]["kind"]`` of a reduced scene.
SCENE_KIND = "cnf-to-scene/1"
#: Manoeuvres (indices into the paper's nine primitives): left 90 deg/s twice, right twice, and
#: the mirror image; each shifts the robot by one lane at heading 0.
UP = (4, 4, 8, 8)
DOWN = (8, 8, 4, 4)
STRAIGHT = 0
#: Strip thickness (m), door height (m), clearance kept from strips while turning (m).
WALL = 0.3
DOOR = 0.9
CLEAR = 0.1
#: The pose y of lane 0 and the free margin above the top lane's footprint (m).
LANE0 = 0.4
TOP = 0.4
#: Start x of the robot's pose; the goal box's length along x.
START_X = 0.1
GOAL_LENGTH = 1.0


@dataclass(frozen=True)
class Probabilities:
    """The scenario probability ``q`` per literal and what it implies for a formula of ``n`` vars.

    Every map has scenarios ``x_v`` and ``-x_v`` of probability ``q = 1 / (4 max(n, 2))`` and an
    empty one. A path hitting one literal per variable has risk ``witness = 1 - (1 - q)^n``; one
    hitting both literals of some variable at least ``nonwitness = 1 - (1 - 2q)(1 - q)^(n-1)``.
    ``p_max`` is their midpoint rounded to the fewest decimals that keep it strictly between.
    """

    q: Fraction
    witness: Fraction
    nonwitness: Fraction
    p_max: Fraction

    @property
    def gap(self) -> Fraction:
        """How far above ``p_max`` every non-witness path lies."""
        return self.nonwitness - self.p_max

    @property
    def margin(self) -> Fraction:
        """How far below ``p_max`` every witness path lies."""
        return self.p_max - self.witness


def scene_probabilities(n: int) -> Probabilities:
    """The probabilities of the reduced scene of an ``n``-variable formula.

    >>> p = scene_probabilities(3); (p.q, p.p_max, float(p.witness) < 0.3)
    (Fraction(1, 12), Fraction(33, 125), True)
    """
    if n == 0:
        return Probabilities(Fraction(0), Fraction(0), Fraction(1), Fraction(0))
    q = Fraction(1, 4 * max(n, 2))
    witness = 1 - (1 - q) ** n
    nonwitness = 1 - (1 - 2 * q) * (1 - q) ** (n - 1)
    mid = (witness + nonwitness) / 2
    digits = 3
    while True:
        scale = 10**digits
        p_max = Fraction(math.floor(mid * scale), scale)
        if witness < p_max < nonwitness:
            return Probabilities(q, witness, nonwitness, p_max)
        digits += 1


@dataclass(frozen=True)
class Strip:
    """One wall across the corridor at ``x0 <= x <= x0 + WALL``; ``doors`` = ``(lane, literal)``.

    ``kind`` is ``"variable"`` (``index`` the variable, 1-based) or ``"clause"`` (0-based).
    """

    kind: str
    index: int
    x0: float
    doors: tuple[tuple[int, int], ...]

    def to_json(self) -> dict[str, Any]:
        """``{"kind", "variable"|"clause", "x": [x0, x1], "doors": [{"lane", "literal"}]}``."""
        key = "variable" if self.kind == "variable" else "clause"
        return {"kind": self.kind, key: self.index, "x": [self.x0, self.x0 + WALL],
                "doors": [{"lane": lane, "literal": lit} for lane, lit in self.doors]}


@dataclass(frozen=True)
class ReducedScene:
    """A reduced scene, its formula and layout (``strips``, ``lanes``) and its probabilities."""

    scene: Scene
    cnf: CNF
    strips: tuple[Strip, ...]
    lanes: tuple[float, ...]
    probabilities: Probabilities

    @property
    def record(self) -> dict[str, Any]:
        """The JSON object stored as ``extra["reduction"]``."""
        pr = self.probabilities
        return {
            "kind": SCENE_KIND, "variables": self.cnf.num_vars,
            "clauses": [list(c) for c in self.cnf.clauses],
            "maps": [{"variable": v, "scenarios": [v, -v, 0]}
                     for v in range(1, self.cnf.num_vars + 1)],
            "q": fraction_to_str(pr.q), "witness_risk": fraction_to_str(pr.witness),
            "nonwitness_risk": fraction_to_str(pr.nonwitness), "gap": fraction_to_str(pr.gap),
            "margin": fraction_to_str(pr.margin),  # of any size (str stops at 4 300 digits)
            "mode": "swept", "lanes": list(self.lanes),
            "manoeuvres": {"up": list(UP), "down": list(DOWN), "straight": STRAIGHT},
            "strips": [s.to_json() for s in self.strips],
        }

    def document(self) -> dict[str, Any]:
        """The ``muexact-scene/1`` document, with ``extra.reduction``."""
        doc = scene_to_json(self.scene)
        doc["extra"] = {"reduction": self.record}
        return doc


def _robot() -> Scene:
    return builtin_scene("BL")  # the paper's robot: footprint, speed, the nine primitives


def _drive(scene: Scene, pose: np.ndarray, seq: Iterable[int]) -> list[np.ndarray]:
    out = []
    for k in seq:
        pose = apply_primitives(pose, scene)[k]
        out.append(pose)
    return out


@dataclass(frozen=True)
class _Geometry:
    lane_step: float  # y shift of one UP manoeuvre
    advance: float  # x advance of one manoeuvre
    reach: float  # how far ahead of the pose x the footprint gets during one manoeuvre


def _geometry(robot: Scene) -> _Geometry:
    from muexact.planning.scenes.polygons import Footprint
    from muexact.planning.scenes.primitives import swept_poses

    pose = np.zeros(3)
    sweep = []
    for k in UP:
        part = swept_poses(pose, robot.angular_speeds[k], robot)
        sweep.append(part)
        pose = part[-1]
    pts = np.concatenate([q.reshape(-1, 2) for q in Footprint(robot.footprint).place(
        np.concatenate(sweep))])
    return _Geometry(float(pose[1]), float(pose[0]), float(pts[:, 0].max()))


def reduce_cnf_to_scene(cnf: CNF, name: str | None = None) -> ReducedScene:
    """The scene of ``cnf`` for the paper's robot: a safe path of primitives iff satisfiable.

    >>> from reductions import CNF
    >>> r = reduce_cnf_to_scene(CNF(3, ((1, -2, -3), (-1, -2, 3))))
    >>> len(r.strips), len(r.lanes), str(r.scene.p_max)
    (5, 3, '33/125')
    """
    if not isinstance(cnf, CNF):
        raise ParameterError("cnf", f"expected a reductions.CNF, got {type(cnf).__name__}")
    check_size(cnf.num_vars, cnf.num_clauses, "formula", max_variables=SCENE_MAX_VARIABLES,
               max_clauses=SCENE_MAX_CLAUSES)
    if any(len(distinct_literals(c)) > SCENE_MAX_CLAUSE_LENGTH for c in cnf.clauses):
        raise InputError("formula", f"a clause has more than {SCENE_MAX_CLAUSE_LENGTH} distinct "
                                    "literals, above the scene reduction's limit "
                                    "(docs/reduction.md)")
    robot = _robot()
    geo = _geometry(robot)
    k_lanes = max([2] + [len(distinct_literals(c)) for c in cnf.clauses])
    lanes = tuple(LANE0 + t * geo.lane_step for t in range(k_lanes))
    height = lanes[-1] + 0.3 + TOP  # the footprint is 0.3 m wide at heading 0
    # room before a strip: one straight step of slack, k - 1 manoeuvres, clearance both sides
    step = robot.forward_speed * robot.duration  # 0.48 m, one straight primitive
    run_up = CLEAR + step + (k_lanes - 2) * geo.advance + geo.reach + CLEAR + 0.05
    n = cnf.num_vars
    strips: list[Strip] = []
    x = START_X + (k_lanes - 2) * geo.advance + geo.reach + CLEAR + 0.05
    for v in range(1, n + 1):
        strips.append(Strip("variable", v, x, ((0, v), (1, -v))))
        x += WALL + run_up
    for c, clause in enumerate(cnf.clauses):
        strips.append(Strip("clause", c, x, tuple(enumerate(distinct_literals(clause)))))
        x += WALL + run_up
    goal_x0 = (strips[-1].x0 + WALL + CLEAR) if strips else START_X + 0.5
    x_max = goal_x0 + GOAL_LENGTH + 0.628 + 0.1
    static: list[tuple[tuple[float, float], ...]] = []
    doors: list[list[list[tuple[tuple[float, float], ...]]]] = [[[], []] for _ in range(n)]
    for s in strips:
        a, b = s.x0, s.x0 + WALL
        y = 0.0
        for lane, lit in sorted(s.doors):
            mid = lanes[lane] + 0.15
            lo, hi = mid - DOOR / 2, mid + DOOR / 2
            static.append(((a, y), (b, y), (b, lo), (a, lo)))
            doors[abs(lit) - 1][0 if lit > 0 else 1].append(((a, lo), (b, lo), (b, hi), (a, hi)))
            y = hi
        static.append(((a, y), (b, y), (b, height), (a, height)))
    pr = scene_probabilities(n)
    maps = tuple(
        Map((Scenario(pr.q, tuple(Obstacle(d, (0.0, 0.0, 0.0)) for d in doors[v - 1][0]),
                      f"x{v}"),
             Scenario(pr.q, tuple(Obstacle(d, (0.0, 0.0, 0.0)) for d in doors[v - 1][1]),
                      f"-x{v}"),
             Scenario(1 - 2 * pr.q, (), "neither")), f"x{v}")
        for v in range(1, n + 1))
    scene = Scene(
        region=(0.0, 0.0, x_max, height), footprint=robot.footprint,
        forward_speed=robot.forward_speed, angular_speeds=robot.angular_speeds,
        duration=robot.duration, step_cost=robot.step_cost, start=(START_X, LANE0, 0.0),
        goal_box=((goal_x0, goal_x0 + GOAL_LENGTH), (0.0, height)), maps=maps,
        p_max=pr.p_max, static=tuple(static),
        name=name or f"CNF -> scene ({n} variables, {cnf.num_clauses} clauses)",
        description="3-SAT reduced to a scene of the paper's robot: a path of primitives with "
                    "p_coll <= p_max (swept mode) exists iff the formula is satisfiable")
    return ReducedScene(scene, cnf, tuple(strips), lanes, pr)


def scene_route(reduced: ReducedScene, lanes: Sequence[int]) -> np.ndarray:
    """The path of primitives through door ``lanes[t]`` of strip ``t``, from start to goal.

    Between strips it changes lanes with the :data:`UP` / :data:`DOWN` manoeuvres, then drives
    straight through the door and on until it clears the strip. ParameterError if a lane holds
    no door of its strip.
    """
    if len(lanes) != len(reduced.strips):
        raise ParameterError("lanes", f"expected one lane per strip ({len(reduced.strips)})")
    scene = reduced.scene
    poses = [np.asarray(scene.start, dtype=np.float64)]
    lane = 0
    for t, (s, target) in enumerate(zip(reduced.strips, lanes, strict=True)):
        if target not in {d for d, _ in s.doors}:
            raise ParameterError(f"lanes/{t}", f"strip {t} has no door on lane {target}")
        seq = (UP if target > lane else DOWN) * abs(target - lane)
        poses += _drive(scene, poses[-1], seq)
        lane = target
        while poses[-1][0] <= s.x0 + WALL + CLEAR:
            poses += _drive(scene, poses[-1], (STRAIGHT,))
    while not scene.in_goal(float(poses[-1][0]), float(poses[-1][1])):
        poses += _drive(scene, poses[-1], (STRAIGHT,))
    return np.array(poses)


def scene_witness(reduced: ReducedScene,
                  assignment: Assignment | Sequence[bool] | Iterable[int]) -> np.ndarray:
    """The witness path of a model: poses of a chain of primitives from the start to the goal.

    Through each variable strip it takes the door of the true literal, through each clause strip
    the door of the clause's first true literal (:func:`scene_route`), so it hits exactly one
    literal scenario per map. ParameterError if the assignment falsifies a clause.
    """
    cnf = reduced.cnf
    a = as_assignment(assignment, cnf.num_vars)
    bad = cnf.first_falsified(a.values)
    if bad is not None:
        raise ParameterError("assignment", f"falsifies clause {bad + 1} {list(cnf.clauses[bad])}")
    return scene_route(reduced, [next(t for t, lit in s.doors if a.is_true(lit))
                                 for s in reduced.strips])


def _literal(value: Any, where: str, n: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or abs(value) > n:
        raise InputError(where, f"expected a literal of the {n} variables, got "
                                f"{jsonio.show(value)}")
    return value


def scene_reduction(doc: Any) -> tuple[ReducedScene, Scene]:
    """Read a reduced scene document: the rebuilt :class:`ReducedScene` and the file's scene.

    The formula comes from ``extra.reduction``; the scene rebuilt from it must equal the file's
    (else InputError): so the layout a witness drives through is the one the file holds.
    """
    scene = parse_scene(doc)
    extra = doc.get("extra") if isinstance(doc, Mapping) else None
    rec = extra.get("reduction") if isinstance(extra, Mapping) else None
    if not isinstance(rec, Mapping):
        raise InputError("/extra/reduction", "not a reduced scene (no reduction record); build "
                                             "one with muexact reduce --scene")
    if rec.get("kind") != SCENE_KIND:
        raise InputError("/extra/reduction/kind", f"expected {SCENE_KIND!r}, got "
                                                  f"{jsonio.show(rec.get('kind'))}")
    n = rec.get("variables")
    if isinstance(n, bool) or not isinstance(n, int) or not 0 <= n <= SCENE_MAX_VARIABLES:
        raise InputError("/extra/reduction/variables", "expected a number of variables (at "
                                                       f"most {SCENE_MAX_VARIABLES})")
    raw = rec.get("clauses")
    if not isinstance(raw, list) or len(raw) > SCENE_MAX_CLAUSES:
        raise InputError("/extra/reduction/clauses", "expected an array of clauses")
    clauses = []
    for k, c in enumerate(raw):
        if not isinstance(c, list):
            raise InputError(f"/extra/reduction/clauses/{k}", "expected an array of literals")
        clauses.append(tuple(_literal(x, f"/extra/reduction/clauses/{k}", n) for x in c))
    if len(scene.maps) != n or len(scene.static) < n + len(clauses):  # before rebuilding it
        raise InputError("/extra/reduction", f"the scene is not the reduction of its recorded "
                                             f"formula ({len(scene.maps)} maps for {n} variables, "
                                             f"{len(scene.static)} static pieces)")
    reduced = reduce_cnf_to_scene(CNF(n, tuple(clauses)), name=scene.name)
    mine = scene_to_json(reduced.scene)
    theirs = scene_to_json(scene)
    mine.pop("description", None)
    theirs.pop("description", None)
    if mine != theirs:
        raise InputError("/extra/reduction", "the scene is not the reduction of its recorded "
                                             "formula (edited?)")
    return reduced, scene


def scene_literals(scene: Scene) -> list[list[int]]:
    """The literal each scenario stands for (0 for a map's empty scenario), from the map names."""
    out = []
    for m in scene.maps:
        row = []
        for s in m.scenarios:
            name = s.name or ""
            if name.startswith("-x") and name[2:].isdigit():
                row.append(-int(name[2:]))
            elif name.startswith("x") and name[1:].isdigit():
                row.append(int(name[1:]))
            else:
                row.append(0)
        out.append(row)
    return out


def decode_scene_path(reduced: ReducedScene, poses: Any) -> Decoding:
    """The model a path encodes, if its exact risk (swept, band counted in) is at most ``p_max``.

    The path must start at the start pose and end in the goal box; its sweep must stay legal.
    Variable ``v`` is true when the path hits the scenario ``x_v`` (checked against every clause).
    """
    from muexact.planning.check.certify import checked_poses, fixed_hits
    from muexact.probability import p_coll_from_hits

    scene, cnf = reduced.scene, reduced.cnf
    p = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    if len(p) == 0:
        return Decoding(False, "the path is empty", None, None)
    if not np.allclose(p[0], scene.start, rtol=0, atol=1e-6):
        return Decoding(False, f"the path does not begin at the start pose {list(scene.start)}",
                        None, None)
    if not scene.in_goal(float(p[-1][0]), float(p[-1][1])):
        return Decoding(False, "the path does not end in the goal box", None, None)
    try:
        pts = checked_poses(scene, p, "swept")
    except InputError as exc:
        return Decoding(False, f"the path is illegal: {exc.where}: {exc.problem}", None, None)
    hits = fixed_hits(scene, pts)
    upper = {(i, j) for (i, j, _k), (_lo, hi) in hits.items() if hi}
    probs = [[s.p for s in m.scenarios] for m in scene.maps]
    risk = p_coll_from_hits(probs, upper)
    assert scene.p_max is not None
    if risk > scene.p_max:
        return Decoding(False, f"exact p_coll (swept, touching band counted in) {risk} > p_max "
                               f"{scene.p_max}", None, risk)
    lits = scene_literals(scene)
    values = [False] * cnf.num_vars
    for i, j in upper:
        lit = lits[i][j]
        if lit > 0:
            values[lit - 1] = True
    a = Assignment(tuple(values))
    bad = cnf.first_falsified(a.values)
    if bad is not None:
        return Decoding(False, f"the assignment {a.dimacs()} falsifies clause {bad + 1} "
                               f"{list(cnf.clauses[bad])}", a, risk, bad)
    return Decoding(True, None, a, risk)
