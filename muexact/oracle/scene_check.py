"""Judging a continuous planner's paths on scene instances (the continuous oracle, docs/oracle.md).

A returned path (poses ``[x, y, theta]``) is judged by the rules ``muexact certify`` applies:

1. *legal motions* under the path's motion model (:data:`~muexact.planning.scenes.motions.MOTIONS`,
   a poses file's ``"motion"``; default ``unicycle``): for ``unicycle`` every step is one of the
   scene's motion primitives (within :data:`~muexact.planning.scenes.primitives.STEP_TOLERANCE`);
   for ``poses`` no step moves the footprint more than 0.05 m (+1e-6); ``se2`` and ``dubins``
   steps are joined by straight SE2 segments or Dubins curves; and the whole sweep keeps the
   footprint in the region and off the static polygons
   (:func:`~muexact.planning.check.certify.checked_poses`);
2. it starts at the scene's start pose and ends in its goal box;
3. its collision probability, certified in the swept mode by
   :func:`~muexact.planning.check.certify.certify_path` on fresh samples: exactly on a deterministic
   scene (the touching band counted in the upper bound), by Clopper-Pearson bounds at the
   oracle's confidence otherwise. ``safe``: upper bound ``<= p_max``; ``unsafe`` (a violation):
   lower bound ``> p_max``; ``undecided``: the interval holds ``p_max`` (reported, not a
   violation; it counts as a success, as an uncertified path would in the grid oracle).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from muexact.errors import InputError, MuexactError
from muexact.oracle.runner import RunOutcome
from muexact.oracle.scene_suite import SceneInstance
from muexact.planning.scenes.scene import Scene
from muexact.rationals import fraction_to_str

__all__ = ["PathJudgement", "SpecPlanner", "judge_path", "scene_row_fields",
           "CERTIFY_SAMPLES", "CERTIFY_MC"]

#: pose samples per uncertain obstacle, and Monte Carlo worlds, of the oracle's certification
CERTIFY_SAMPLES = 20000
CERTIFY_MC = 1000


@dataclass(frozen=True)
class PathJudgement:
    """One path's judgement: ``legal`` (with the ``reason`` when not), the certified
    ``[lower, upper]`` of ``p_coll``, whether it is ``exact`` (a deterministic scene), and
    ``status`` (``safe`` / ``unsafe`` / ``undecided``; ``illegal`` for an illegal path), and
    the ``motion`` model the path was judged by."""

    legal: bool
    reason: str | None = None
    lower: Fraction | None = None
    upper: Fraction | None = None
    exact: bool = False
    status: str = "illegal"
    motion: str = "unicycle"


def _poses(path: Any) -> np.ndarray:
    try:
        p = np.asarray(path, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError("poses", "not a list of [x, y, theta] poses") from None
    if p.ndim != 2 or p.shape[1] != 3 or len(p) == 0:
        raise InputError("poses", "not a non-empty list of [x, y, theta] poses")
    if not np.all(np.isfinite(p)):
        raise InputError("poses", "a pose has a NaN or infinite number")
    return p


def _path_and_motion(path: Any, motion: str | None) -> tuple[Any, str]:
    """The poses and the motion model of ``path``: a :class:`PosesFile` or a poses document
    (a dict with ``"poses"``) brings its ``"motion"``; ``motion`` (if given) must agree with it;
    default ``unicycle``. InputError (``motion``/``poses``) otherwise."""
    from muexact.planning.scenes.motions import MOTIONS
    from muexact.planning.scenes.posesio import PosesFile, parse_poses

    recorded = None
    if isinstance(path, dict) and "poses" in path:
        path = parse_poses(path)
    if isinstance(path, PosesFile):
        path, recorded = list(path.poses), path.motion
    if motion is not None and recorded is not None and motion != recorded:
        raise InputError("motion", f"{motion!r} contradicts the path's own motion {recorded!r}")
    chosen = motion or recorded or "unicycle"
    if chosen not in MOTIONS:
        raise InputError("motion", f"unknown motion model {chosen!r}; choose one of "
                                   f"{', '.join(MOTIONS)}")
    return path, chosen


def judge_path(scene: Scene, path: Any, *, motion: str | None = None, confidence: float = 0.99,
               rng: Any = 0, samples: int = CERTIFY_SAMPLES,
               mc_samples: int = CERTIFY_MC) -> PathJudgement:
    """Judge ``path`` on ``scene`` at ``scene.p_max`` (see the module docstring).

    ``path`` is a list of poses, a :class:`~muexact.planning.scenes.posesio.PosesFile` or a poses
    document (a dict), whose ``"motion"`` says how its poses are joined; ``motion`` names it
    for bare poses (default ``unicycle``, the robot's primitives), as ``muexact certify``
    reads a poses file. An unknown or contradicting model is an illegal path (one line).
    """
    from muexact.planning.check.certify import certify_path
    from muexact.planning.scenes.primitives import STEP_TOLERANCE, primitive_steps

    assert scene.p_max is not None
    try:
        raw, model = _path_and_motion(path, motion)
        p = _poses(raw)
    except InputError as exc:
        return PathJudgement(False, str(exc))
    if model == "unicycle" and len(p) > 1:
        bad = np.flatnonzero(primitive_steps(scene, p) < 0)
        if bad.size:
            k = int(bad[0]) + 1
            jump = math.hypot(*(p[k, :2] - p[k - 1, :2]))
            return PathJudgement(False, f"poses/{k}: the robot cannot drive this step of "
                                        f"{jump:.3g} m (no motion primitive ends within "
                                        f"{STEP_TOLERANCE:g} of it)", motion=model)
    d = np.abs(p[0] - np.asarray(scene.start, dtype=np.float64))
    d[2] = abs((d[2] + math.pi) % (2 * math.pi) - math.pi)
    if float(d.max()) > STEP_TOLERANCE:
        return PathJudgement(False, f"does not start at the start pose {tuple(scene.start)}",
                             motion=model)
    if not scene.in_goal(float(p[-1, 0]), float(p[-1, 1])):
        return PathJudgement(False, f"does not end in the goal box {scene.goal_box}",
                             motion=model)
    try:  # other models' steps are checked here: a poses step above the spacing is refused
        c = certify_path(scene, p, mode="swept", confidence=confidence, rng=rng,
                         samples=samples, mc_samples=mc_samples, motion=model)
    except MuexactError as exc:  # the sweep leaves the region or hits a static polygon
        return PathJudgement(False, str(exc), motion=model)
    if c.exact_lower is not None and c.exact_upper is not None:
        lo, hi, exact = c.exact_lower, c.exact_upper, True
    else:
        lo, hi, exact = Fraction(c.lower), Fraction(c.upper), False
    pm = scene.p_max
    status = "safe" if hi <= pm else "unsafe" if lo > pm else "undecided"
    return PathJudgement(True, None, lo, hi, exact, status, model)


def _show(j: PathJudgement) -> str:
    assert j.lower is not None and j.upper is not None
    if j.lower == j.upper:
        return f"exactly {fraction_to_str(j.lower)}"
    return f"in [{float(j.lower):.4g}, {float(j.upper):.4g}]"


def scene_row_fields(inst: SceneInstance, outcomes: Sequence[RunOutcome],
                     seeds: Sequence[int], confidence: Fraction) -> dict[str, Any]:
    """The fields of the instance's :class:`~muexact.oracle.check.InstanceRow`, plus
    ``undecided`` (legal paths whose certified interval holds ``p_max``)."""
    pm = inst.p_max
    paths = violations = illegal = misses = failed = undecided = 0
    risks: list[Fraction] = []
    reasons: list[str] = []
    for r, (o, s) in enumerate(zip(outcomes, seeds, strict=True)):
        if o.outcome == "path":
            paths += 1
            j = judge_path(inst.scene, o.path, motion=o.motion, confidence=float(confidence),
                           rng=np.random.SeedSequence([s, 1]))
            if not j.legal:
                illegal += 1
                reasons.append(f"run {r}: illegal path: {j.reason}")
                continue
            assert j.upper is not None and j.lower is not None
            risks.append(j.upper)
            if j.status == "unsafe":
                violations += 1
                reasons.append(f"run {r}: p_coll {_show(j)} > p_max {fraction_to_str(pm)}")
            elif j.status == "undecided":
                undecided += 1
            if j.status == "safe" and inst.feasible is False:
                reasons.append(f"run {r}: a path with p_coll {_show(j)} <= p_max contradicts "
                               "the exact answers (the formula is unsatisfiable)")
            if inst.min_risk is not None and j.exact and j.upper < inst.min_risk:
                reasons.append(f"run {r}: a path with p_coll {_show(j)} below min_risk "
                               f"{fraction_to_str(inst.min_risk)} contradicts the exact answers")
        elif o.outcome == "failed":
            failed += 1
            reasons.append(f"run {r}: failed: {o.reason}")
            misses += inst.feasible is True
        elif o.outcome == "infeasible":
            reasons.append(f"run {r}: claims infeasible (not judged on a scene)")
            misses += inst.feasible is True
        elif inst.feasible is True:
            misses += 1
    return {"name": inst.name, "p_max": pm, "feasible": inst.feasible is True,
            "min_cost": None, "min_risk": inst.min_risk, "runs": len(outcomes), "paths": paths,
            "violations": violations, "illegal": illegal, "misses": misses,
            "false_infeasible": 0, "failed": failed, "risks": tuple(risks), "cost_ratios": (),
            "reasons": tuple(reasons), "seconds": sum(o.seconds for o in outcomes),
            "undecided": undecided, "known": inst.feasible is not None}


@dataclass(frozen=True)
class SpecPlanner:
    """A planner spec (:mod:`muexact.planning.planner_spec`) as an oracle planner function:
    ``plan(scene, p_max, seed) -> poses or None`` through :func:`muexact.planning.plan`, with
    its certified guarantee (picklable, so ``workers > 1`` can send it)."""

    spec: str
    pool: int = 2000
    max_iterations: int = 200_000
    max_samples: int | None = 2000
    guarantee: str = "certified"

    def __call__(self, scene: Scene, p_max: Fraction, seed: int) -> Any:
        """Plan on ``scene`` at ``p_max`` (swept mode); the path's poses (its poses document,
        with its ``"motion"``, when that is not the robot's primitives), or None."""
        from muexact.planning import plan
        from muexact.planning.scenes.posesio import poses_document

        options = {} if self.max_samples is None else {"max_samples": self.max_samples}
        r = plan(scene, planner=self.spec, p_max=p_max, seed=int(seed) % (2**31),
                 pool=self.pool, max_iterations=self.max_iterations, mode="swept",
                 guarantee=self.guarantee, certify=False, **options)
        if not r.solved:
            return None
        # a path not of the robot's primitives (OMPL's, resampled) is judged by its motion
        doc = poses_document(r, scene.name or "scene")
        return doc if "motion" in doc else [list(p) for p in r.poses]

