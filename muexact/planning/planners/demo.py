"""The planning section of ``muexact demo``: one built-in problem planned, certified, drawn."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

#: the demo's run: Hybrid A* on MG-SU at p_max = 0.1, swept footprints (the default mode)
PROBLEM = "MG-SU"
PLANNER = "hybrid-astar"
P_MAX = "0.1"
SEED = 1


def section(out_dir: Path, write: Callable[[str], None]) -> int:
    """Plan MG-SU, print the certified p_coll, write the picture; 0 if solved and certified safe.

    With the per-path guarantee (the default) "safe" is what it promises: the path's certified
    upper bound, from samples the search never saw, is at most ``p_max``.

    Example::

        section(Path("demo-out"), print)
    """
    from fractions import Fraction

    from muexact.planning.planner_api import plan
    from muexact.planning.scenes.plot_plan import write_plan_plot

    write(f"== continuous planning: {PROBLEM}, {PLANNER} with the SPRT, p_max = {P_MAX} "
          f"(swept footprints, seed {SEED})\n")
    r = plan(PROBLEM, planner=PLANNER, test="sprt", p_max=P_MAX, seed=SEED, mode="swept")
    if not r.solved:
        write(f"   FAIL: not solved in {r.iterations} iterations\n")
        return 1
    pc = r.p_coll
    if pc is None:  # solved but not certified: only when interrupted
        write("   FAIL: the path was not certified\n")
        return 1
    write(f"   solved: {len(r.poses)} poses, cost {r.cost:.2f} m, {r.iterations} iterations, "
          f"{r.tests} tests, {r.checks} collision checks, search {r.time_s:.3f} s "
          f"(set-up {r.setup_s:.3f} s)\n")
    write(f"   certified p_coll in [{pc.lower:.4f}, {pc.upper:.4f}] at confidence "
          f"{pc.confidence:g} (estimate {pc.estimate:.4f}; Monte Carlo over {pc.mc_samples} "
          f"fresh worlds {pc.mc:.4f})\n")
    picture = out_dir / "demo-plan.png"
    write_plan_plot(picture, r)
    write(f"   wrote {picture}\n")
    ok = r.certified_safe and Fraction(pc.upper) <= Fraction(P_MAX)
    write(f"   {'ok  ' if ok else 'FAIL'} certified upper bound {pc.upper:.4f} <= p_max = "
          f"{P_MAX} (the per-path guarantee, --guarantee certified)\n")
    return 0 if ok else 1
