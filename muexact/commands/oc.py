"""``muexact oc``: the exact operating characteristic of a sequential test at one true ``p``."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from muexact.rationals import int_arg

HELP = "exact OC of the SPRT, the z-test or the designed test: P(safe), expected samples"


def add_arguments(p: argparse.ArgumentParser) -> None:
    from muexact.names import SEQUENTIAL_TESTS

    p.add_argument("--test", choices=SEQUENTIAL_TESTS, default="sprt",
                   help="which test (default: sprt, Algorithm 1)")
    p.add_argument("--p-max", required=True, help="the chance constraint, e.g. 0.1 or 1/10")
    p.add_argument("--true-p", required=True,
                   help="the true collision probability; read exactly (\"11/100\", \"0.09\")")
    p.add_argument("--half-width", help="indifference half-width d (default: the paper's)")
    p.add_argument("--alpha", help="type-I error rate (default 0.05)")
    p.add_argument("--beta", help="type-II error rate of the SPRT (default 0.2)")
    p.add_argument("--max-samples", type=int_arg, help="N_max (default 300 or 250)")
    p.add_argument("--step", type=int_arg, help="samples between checks (default 10)")
    p.add_argument("--first-step", type=int_arg,
                   help="samples before the first check (SPRT, designed)")
    p.add_argument("--initial-samples", type=int_arg, help="size of the z-test's first batch")
    p.add_argument("--conservative", choices=("I", "II"),
                   help="SPRT: undecided -> unsafe (I, default) or safe (II)")
    p.add_argument("--region", choices=("around", "below"),
                   help="designed: indifference region around p_max or just below it")
    p.add_argument("--power-fraction",
                   help="designed: required share of the fixed-sample power ceiling (0.9)")
    p.add_argument("--pool", type=int_arg, default=None, metavar="N",
                   help="the test draws from a pool of N worlds (as a planner does): report the "
                        "effective OC, and design the designed test for that pool")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


_OPTIONS = {
    "sprt": ("half_width", "alpha", "beta", "max_samples", "step", "first_step", "conservative"),
    "ztest": ("alpha", "max_samples", "step", "initial_samples", "half_width", "beta"),
    "designed": ("half_width", "alpha", "max_samples", "step", "first_step", "region",
                 "power_fraction"),
}


def _options(args: argparse.Namespace) -> dict[str, Any]:
    from muexact.errors import ParameterError

    given = {k: getattr(args, k) for k in
             ("half_width", "alpha", "beta", "max_samples", "step", "first_step",
              "initial_samples", "conservative", "region", "power_fraction")
             if getattr(args, k) is not None}
    allowed = _OPTIONS[args.test]
    for key in given:
        if key not in allowed:
            flag = "--" + key.replace("_", "-")
            raise ParameterError(flag, f"is not an option of the {args.test} test")
    return given


#: parameter names of the library -> the flags a user of ``muexact oc`` typed
_FLAGS = {
    "p_max": "--p-max", "true_p": "--true-p", "half_width": "--half-width", "alpha": "--alpha",
    "beta": "--beta", "max_samples": "--max-samples", "step": "--step",
    "first_step": "--first-step", "initial_samples": "--initial-samples",
    "conservative": "--conservative", "region": "--region", "power_fraction": "--power-fraction",
    "p0 = p_max + half_width": "--half-width (p0 = p_max + half_width)",
    "p1 = p_max - half_width": "--half-width (p1 = p_max - half_width)",
    "p0": "--half-width (p0)", "p1": "--half-width (p1)", "pool": "--pool",
}


def run(args: argparse.Namespace) -> int:
    """Run ``muexact oc``; a bad parameter is reported under the flag that gave it."""
    from muexact.errors import ParameterError

    try:
        return _run(args)
    except ParameterError as exc:
        flag = _FLAGS.get(exc.where)
        if flag is None:
            raise
        raise ParameterError(flag, exc.problem) from None


def _run(args: argparse.Namespace) -> int:
    from muexact import jsonio
    from muexact.sequential.build import decision_table
    from muexact.sequential.oc import OperatingCharacteristic, operating_characteristic
    from muexact.sequential.params import as_fraction, check_exact_size
    from muexact.sequential.pool import PoolOC, check_pool, design_for_pool, pool_oc

    options = _options(args)
    true_p = check_exact_size(as_fraction(args.true_p, "true_p"), "true_p")  # before any work
    pool = None if args.pool is None else check_pool(args.pool, exact=True)
    extra: dict[str, Any] = {}
    if args.test == "designed":
        from muexact.sequential.designed import design, design_config

        if pool is None:
            designed = design(args.p_max, **options)
        else:
            made = design_for_pool(args.p_max, pool, **options)
            designed = made.test
            extra["pool_design"] = {
                "alpha": design_config(args.p_max, **options).alpha,
                "design_alpha": made.design_alpha,
                "effective_type_one_at_p0": made.effective_type_one,
                "smallest_pool": made.smallest_pool,
            }
        table = designed.table
        extra["design"] = {
            "type_one_at_p0": designed.type_one,
            "power_at_p1": designed.power,
            "power_ceiling": designed.ceiling.power,
            "accept": list(designed.accept),
            "reject": list(designed.reject),
            "method": designed.method,
        }
    else:
        table = decision_table(args.test, args.p_max, **options)
    nominal = operating_characteristic(table, true_p)
    oc: OperatingCharacteristic | PoolOC = nominal
    if pool is not None:
        oc = pool_oc(table, true_p, pool)
        extra["nominal"] = {"p_safe": float(nominal.p_safe), "p_safe_exact": nominal.p_safe,
                            "expected_samples": float(nominal.expected_samples),
                            "expected_samples_exact": nominal.expected_samples}
    cfg = table.config
    alpha = extra["pool_design"]["alpha"] if "pool_design" in extra else cfg.alpha
    settings: dict[str, Any] = {"p_max": cfg.p_max, "alpha": alpha,
                                "max_samples": cfg.max_samples, "step": cfg.step}
    if hasattr(cfg, "p0"):
        settings.update(p0=cfg.p0, p1=cfg.p1)
    for key in ("beta", "half_width", "first_step", "initial_samples", "conservative", "region"):
        if hasattr(cfg, key):
            settings[key] = getattr(cfg, key)
    result = {
        "test": args.test,
        "true_p": true_p,
        "pool": pool,
        "p_safe": float(oc.p_safe),
        "p_safe_exact": oc.p_safe,
        "p_unsafe": float(oc.p_unsafe),
        "expected_samples": float(oc.expected_samples),
        "expected_samples_exact": oc.expected_samples,
        "settings": settings,
        "checkpoints": list(table.checkpoints),
        "stopping": [
            {"samples": c, "probability": float(s)}
            for c, s in zip(table.checkpoints, oc.stop_probability, strict=True) if s
        ],
        **extra,
    }
    if args.json:
        sys.stdout.write(jsonio.dumps_pretty(result))
        return 0
    out = sys.stdout
    brief = jsonio.brief
    out.write(f"test {args.test}, p_max = {brief(cfg.p_max)}, true p = {brief(true_p)}\n")
    if hasattr(cfg, "p0"):
        out.write(f"  p0 = {brief(cfg.p0)}, p1 = {brief(cfg.p1)}, alpha = {brief(alpha)}, "
                  f"N_max = "
                  f"{cfg.max_samples}, step = {cfg.step}, check points {table.checkpoints[0]}"
                  f"..{table.checkpoints[-1]}\n")
    else:
        out.write(f"  alpha = {brief(cfg.alpha)}, z = {cfg.z}, N_max = {cfg.max_samples}, step = "
                  f"{cfg.step}, first batch {cfg.initial_samples}\n")
    if pool is not None:
        out.write(f"  on a pool of {pool} worlds (effective OC; nominal P(safe) = "
                  f"{float(nominal.p_safe):.6g}, E[samples] = "
                  f"{float(nominal.expected_samples):.6g})\n")
    out.write(f"P(safe)          = {float(oc.p_safe):.12g}\n")
    out.write(f"E[samples]       = {float(oc.expected_samples):.10g}\n")
    mode = max(zip(oc.stop_probability, table.checkpoints, strict=True))
    out.write(f"most likely stop = {mode[1]} samples (probability {float(mode[0]):.4g})\n")
    if "design" in extra:
        d = extra["design"]
        out.write(f"designed: type-I at p0 = {float(d['type_one_at_p0']):.6g}, power at p1 = "
                  f"{float(d['power_at_p1']):.6g} (ceiling {float(d['power_ceiling']):.6g})\n")
    if "pool_design" in extra:
        d = extra["pool_design"]
        out.write(f"designed for the pool: nominal alpha {float(d['design_alpha']):.6g}, "
                  f"effective type-I at p0 = {float(d['effective_type_one_at_p0']):.6g} "
                  f"(smallest pool that works: {d['smallest_pool']})\n")
    return 0
