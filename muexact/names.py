"""The names users type, in one place: the library validates against them and the command line
offers them as choices, so the two cannot drift apart.

Only plain tuples of strings live here (no imports), so any module may import it.
"""

from __future__ import annotations

__all__ = [
    "OBJECTIVES", "STATUSES", "METHODS", "BNB_SHAPES", "SAT_SOLVERS", "CERTIFICATE_CLAIMS",
    "SEQUENTIAL_TESTS", "BASELINE_TESTS", "PLAN_TESTS", "MODES", "ENGINES", "BUILTIN_PROBLEMS",
    "SPRT_OPTIONS", "ZTEST_OPTIONS", "DESIGNED_OPTIONS", "CONSERVATIVE", "REGIONS",
    "CERTIFICATE_FORMAT", "GUARANTEES", "RRT_EXPANSIONS",
    "SUITE_KINDS", "SCENE_KINDS", "RUN_OUTCOMES", "VERDICTS",
]

#: what an exact grid solve asks for
OBJECTIVES = ("feasible", "min-cost", "min-risk")
#: the verdict of a solution document
STATUSES = ("feasible", "infeasible", "unknown")
#: exact solver methods (``auto`` picks one)
METHODS = ("auto", "sat", "bnb", "brute")
#: the two shapes of branch-and-bound
BNB_SHAPES = ("auto", "dfs", "labels")
#: python-sat back ends of the sat method (``auto`` picks one)
SAT_SOLVERS = ("auto", "cadical195", "glucose4")
#: the claims a certificate can prove
CERTIFICATE_CLAIMS = ("infeasible", "min-risk", "min-cost")
#: the format string a solver writes into a certificate and the checker expects
CERTIFICATE_FORMAT = "muexact-certificate/1"

#: sequential tests that compile to a decision table
SEQUENTIAL_TESTS = ("sprt", "ztest", "designed")
#: the paper's two baselines (the SPRT on a collapsed scene)
BASELINE_TESTS = ("all-real", "most-likely")
#: every ``--test`` of ``muexact plan``
PLAN_TESTS = SEQUENTIAL_TESTS + BASELINE_TESTS
#: how a path is checked: every primitive swept, or its end poses only
MODES = ("swept", "endpoints")
#: the checker's engines (compiled kernels, or the plain-Python reference)
ENGINES = ("compiled", "python")
#: the paper's four problems, shipped with the package
BUILTIN_PROBLEMS = ("MG-HU", "MG-SU", "HG-HU", "BL")

#: options of each sequential test (keyword arguments of ``decision_table``)
SPRT_OPTIONS = ("half_width", "alpha", "beta", "max_samples", "step", "first_step",
                "conservative")
ZTEST_OPTIONS = ("alpha", "max_samples", "step", "initial_samples", "half_width", "beta", "z")
DESIGNED_OPTIONS = ("half_width", "alpha", "max_samples", "step", "first_step", "region",
                    "power_fraction")
#: the SPRT's conservative variants, the designed test's indifference-region placements
CONSERVATIVE = ("I", "II")
REGIONS = ("around", "below")

#: what a returned path promises: ``certified`` (its p_coll certified <= p_max on fresh samples,
#: at the stated confidence, repeated certification counted) or ``none`` (the paper's protocol)
GUARANTEES = ("certified", "none")
#: how the built-in RRT grows its tree per iteration: ``one`` primitive of the nearest node (the
#: default), or ``all`` of them tested at once, the passing child nearest the target joining the
#: tree (the paper's published code)
RRT_EXPANSIONS = ("one", "all", "published")
#: the instance kinds of ``muexact suite`` (random grids, reduced random 3-SAT formulas)
SUITE_KINDS = ("random", "reduced")
#: the continuous instance kinds of ``muexact suite`` (reduced 3-SAT scenes, the paper's problems)
SCENE_KINDS = ("scene-reduced", "scene-paper")
#: what one planner run of ``muexact oracle`` ends in
RUN_OUTCOMES = ("path", "none", "infeasible", "failed")
#: the oracle's verdicts
VERDICTS = ("pass", "fail")

#: Hybrid A*'s rule sets: ``muexact`` (the built-in default) or ``published`` (the rules of the
#: paper's published code: cells by ceil, replacement on a smaller g + h, ties on the cell, every
#: child tested; docs/hybrid_astar_vs_paper.md)
HASTAR_RULES = ("muexact", "published")
