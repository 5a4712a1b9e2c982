"""``muexact suite --out DIR``: a folder of seeded grid instances with certified exact answers."""

from __future__ import annotations

import argparse
import sys
from fractions import Fraction

from muexact.rationals import int_arg

HELP = ("write a certified instance suite: grids (or scenes), their exact answers (answers.json) "
        "and the solutions that prove them (exit 0 written, 2 bad input)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, metavar="DIR",
                   help="the suite folder (created; an existing non-empty one needs --force)")
    p.add_argument("--count", type=int_arg, default=20, metavar="N", help="instances (default 20)")
    p.add_argument("--seed", type=int_arg, default=0, metavar="S", help="seed (default 0)")
    p.add_argument("--kinds", default="random,reduced", metavar="K,...",
                   help="comma-separated kinds, used in turn: random, reduced (default both); "
                        "or the continuous scene-reduced, scene-paper (muexact-scene/1 files)")
    p.add_argument("--max-side", type=int_arg, default=8, metavar="W",
                   help="largest width and height of a random grid (default 8; a reduced "
                        "instance is as wide as its formula needs)")
    p.add_argument("--max-scenarios", type=int_arg, default=12, metavar="K",
                   help="most scenarios of an instance (default 12)")
    p.add_argument("--p-max", default=None, metavar="P",
                   help="one budget for every instance (default: per instance, see docs/oracle.md)")
    p.add_argument("--force", action="store_true", help="write into a non-empty folder")


def parse_budget(text: str | None, flag: str = "--p-max") -> Fraction | None:
    """The exact budget of a ``--p-max`` option (None when not given)."""
    from muexact.errors import ParameterError
    from muexact.rationals import parse_rational

    if text is None:
        return None
    try:
        value = parse_rational(text)
    except (ValueError, ZeroDivisionError) as exc:
        raise ParameterError(flag, f"{text!r} is not a number ({exc})") from None
    if not 0 <= value <= 1:
        raise ParameterError(flag, f"must lie in [0, 1], got {text}")
    return value


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from muexact import jsonio
    from muexact.oracle import suite

    p_max = parse_budget(args.p_max)
    kinds = [k.strip() for k in args.kinds.split(",") if k.strip()]
    suite.check_settings(args.count, args.seed, kinds, args.max_side, args.max_scenarios, p_max)
    folder = suite.prepare_folder(args.out, args.force)
    instances = []
    with tqdm(total=args.count, desc="suite", unit="instance", disable=None) as bar:
        for k in range(args.count):
            inst = suite.make_instance(k, suite.kind_of(k, kinds), seed=args.seed,
                                       max_side=args.max_side, max_scenarios=args.max_scenarios,
                                       p_max=p_max, certify=True, check=True)
            suite.write_instance(folder, inst)
            instances.append(inst)
            bar.update()
    generator = {"seed": args.seed, "count": args.count, "kinds": kinds,
                 "max_side": args.max_side, "max_scenarios": args.max_scenarios,
                 "p_max": args.p_max}
    jsonio.write_text(folder / suite.ANSWERS,
                      jsonio.dumps_pretty(suite.answers_document(instances, generator)))
    known = [i.answers.feasible if isinstance(i, suite.SuiteInstance) else i.feasible
             for i in instances]
    feasible, infeasible = known.count(True), known.count(False)
    unknown = f", {len(known) - feasible - infeasible} unknown" if None in known else ""
    sys.stdout.write(f"wrote {len(instances)} instances to {folder} ({feasible} feasible, "
                     f"{infeasible} infeasible{unknown})\n")
    return 0
