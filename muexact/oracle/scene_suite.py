"""Continuous instances with their answers: reduced 3-SAT scenes and the paper's four problems.

Kinds (``muexact suite --kinds scene-reduced,scene-paper``):

- ``scene-reduced``: the scene reduction (``reductions.sat_to_scene``) of a random 3-SAT formula
  of :data:`VARIABLES` variables at the phase-transition ratio, at the reduction's own ``p_max``.
  Satisfiable (two instances in three): a safe path exists; the answers hold a witness (a chain
  of primitives) and ``min_risk``, the witness's exact risk ``1 - (1 - q)^n``, which no path
  beats (every path crosses every variable wall through a door). Unsatisfiable: no path of
  primitives has ``p_coll <= p_max``. Satisfiability is decided by trying all ``2^n``
  assignments, independently of any solver.
- ``scene-paper``: the paper's problems at their budgets (:data:`PAPER_CELLS`, MG-HU, MG-SU,
  HG-HU at 0.01, 0.1, 0.25 and BL at 0.25); feasibility is not known exactly (``null``), so
  misses there are not judged, only the paths returned.

Every obstacle of a reduced scene is fixed, so a path's risk there is exact
(:func:`muexact.planning.check.certify.certify_path`'s ``exact_lower`` / ``exact_upper``).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from muexact import jsonio
from muexact.errors import InputError, ParameterError
from muexact.names import SCENE_KINDS
from muexact.oracle.instances import random_cnf
from muexact.planning.scenes.posesio import FORMAT as POSES_FORMAT
from muexact.planning.scenes.posesio import read_poses
from muexact.planning.scenes.scene import Scene
from muexact.planning.scenes.sceneio import builtin_scene, dump_scene, load_scene
from muexact.rationals import fraction_to_str
from reductions import CNF
from reductions.sat_to_scene import reduce_cnf_to_scene, scene_witness

__all__ = ["PAPER_CELLS", "VARIABLES", "SceneInstance", "make_scene_instance", "satisfying",
           "scene_entry", "write_scene_instance", "load_scene_entry"]

#: variables of a reduced instance's formula (3: 13 clauses, a 16-wall scene of about 23 m)
VARIABLES = 3
#: the paper's problems at their budgets: (problem, p_max)
PAPER_CELLS = tuple((p, Fraction(b)) for p in ("MG-HU", "MG-SU", "HG-HU")
                    for b in ("0.01", "0.1", "0.25")) + (("BL", Fraction("0.25")),)
#: draws of one reduced instance before giving up on its target (never reached in practice)
MAX_ATTEMPTS = 200


@dataclass(frozen=True)
class SceneInstance:
    """A continuous instance: its scene (``scene.p_max`` the budget) and what is known of it.

    ``feasible`` is True / False when known exactly (a reduced scene), None otherwise (the
    paper's problems); ``min_risk`` the least risk of any path when known; ``witness`` a safe
    path of primitives, an ``(n, 3)`` array, when one is known; ``cnf`` a reduced instance's
    formula.
    """

    name: str
    kind: str
    scene: Scene
    feasible: bool | None
    min_risk: Fraction | None = None
    witness: np.ndarray | None = field(default=None, compare=False, repr=False)
    cnf: CNF | None = field(default=None, compare=False, repr=False)

    @property
    def problem(self) -> Scene:
        """The scene (the name the grid instances use, so one runner serves both)."""
        return self.scene

    @property
    def p_max(self) -> Fraction:
        """The instance's budget (the scene's own ``p_max``)."""
        assert self.scene.p_max is not None
        return self.scene.p_max


def satisfying(cnf: CNF) -> list[int] | None:
    """A model of ``cnf`` as DIMACS literals, trying all assignments (None: unsatisfiable)."""
    for values in itertools.product((False, True), repeat=cnf.num_vars):
        if all(any(values[abs(lit) - 1] == (lit > 0) for lit in c) for c in cnf.clauses):
            return [v + 1 if t else -(v + 1) for v, t in enumerate(values)]
    return None


def make_scene_instance(index: int, kind: str, *, seed: int = 0) -> SceneInstance:
    """Instance ``index`` of kind ``kind`` (a pure function of its arguments).

    A reduced instance is satisfiable unless ``index % 3 == 0`` (the grid suites' "infeasible"
    target); its formula is redrawn from sub-seeds ``(seed, index, attempt)`` until it is.
    A paper instance is ``PAPER_CELLS[index % 10]``.
    """
    if kind not in SCENE_KINDS:
        raise ParameterError("kinds", f"unknown scene kind {kind!r}; choose from "
                                      f"{', '.join(SCENE_KINDS)}")
    name = f"{index:04d}-{kind}"
    if kind == "scene-paper":
        problem, budget = PAPER_CELLS[index % len(PAPER_CELLS)]
        scene = builtin_scene(problem, budget)
        return SceneInstance(name, kind, scene, None)
    want = index % 3 != 0
    for attempt in range(MAX_ATTEMPTS):
        rng = np.random.default_rng(np.random.SeedSequence([seed, index, attempt]))
        cnf = random_cnf(rng, VARIABLES)
        model = satisfying(cnf)
        if (model is not None) != want:
            continue
        reduced = reduce_cnf_to_scene(cnf, name=name)
        if model is None:
            return SceneInstance(name, kind, reduced.scene, False, cnf=cnf)
        return SceneInstance(name, kind, reduced.scene, True, reduced.probabilities.witness,
                             scene_witness(reduced, model), cnf)
    raise AssertionError(f"instance {index} ({kind}): no draw met its target")  # pragma: no cover


def _frac(x: Fraction | None) -> str | None:
    return None if x is None else fraction_to_str(x)


def scene_entry(inst: SceneInstance) -> dict[str, Any]:
    """The ``answers.json`` entry of a scene instance (docs/oracle.md)."""
    doc: dict[str, Any] = {
        "name": inst.name, "file": f"{inst.name}.json", "kind": inst.kind,
        "p_max": fraction_to_str(inst.p_max), "feasible": inst.feasible, "min_cost": None,
        "min_risk": _frac(inst.min_risk), "solutions": {}}
    if inst.witness is not None:
        doc["witness"] = f"{inst.name}.witness.json"
    return doc


def write_scene_instance(folder: Path, inst: SceneInstance) -> None:
    """Write the scene file (``muexact-scene/1``) and the witness (``muexact-poses/1``)."""
    if inst.cnf is not None:  # with its reduction record (muexact decode / witness read it)
        doc = reduce_cnf_to_scene(inst.cnf, name=inst.scene.name).document()
        jsonio.write_text(folder / f"{inst.name}.json", jsonio.dumps_pretty(doc))
    else:
        dump_scene(inst.scene, folder / f"{inst.name}.json")
    if inst.witness is not None:
        doc = {"format": POSES_FORMAT, "scene": f"{inst.name}.json",
               "poses": [list(map(float, p)) for p in inst.witness], "solved": True,
               "planner": "witness", "p_max": fraction_to_str(inst.p_max), "mode": "swept"}
        jsonio.write_text(folder / f"{inst.name}.witness.json", jsonio.dumps_pretty(doc))


def load_scene_entry(root: Path, entry: dict[str, Any], at: str) -> SceneInstance:
    """A scene instance from its ``answers.json`` entry (already checked to have ``file``)."""
    scene = load_scene(root / entry["file"])
    feasible = entry.get("feasible")
    if feasible is not None:
        jsonio.boolean(feasible, f"{at}/feasible")
    mr = entry.get("min_risk")
    min_risk = None if mr is None else jsonio.probability(mr, f"{at}/min_risk")
    if scene.p_max is None:
        raise InputError(f"{at}/file", "the scene has no p_max (the instance's budget)")
    witness = None
    wfile = entry.get("witness")
    if wfile is not None:
        if not isinstance(wfile, str) or Path(wfile).is_absolute() or ".." in Path(wfile).parts:
            raise InputError(f"{at}/witness", "must be a path inside the suite folder")
        witness = np.asarray(read_poses(root / wfile).poses, dtype=np.float64)
    given = entry.get("name")
    name = given if isinstance(given, str) else Path(entry["file"]).stem
    return SceneInstance(name, str(entry["kind"]), scene, feasible, min_risk, witness)
