"""Table I from a sweep's ``runs.csv``: aggregated as the paper did, beside the paper's cells.

Per cell (``p_max``, problem, planner, test, guarantee), with the spellings of the shipped
anchor file (``RRT``, ``HA*``, ``SPRT``, ``MC`` for the z-test, ``DESIGNED``): the share of the
instances solved within the iteration cap; memo misses ("checks" in the paper) and search time
as mean and standard deviation over all instances; ``p_coll`` (Monte Carlo over 10 000 fresh
worlds, the paper's reference) as mean and standard deviation over the solved ones. Beside it:
the certified upper bound's mean and standard deviation, the count of paths certified unsafe
(lower bound above ``p_max``), the median search time, the mean path cost, the paper's colour
of the cell by its rule, the same rule applied to the certified bound, two-sample z-scores
against the paper (solved share and mean ``p_coll``; both sides' sampling error) and the
speed-up over the paper's mean time. Standard deviations are population ones (``pstdev``).
"""

from __future__ import annotations

import csv
import io
import math
import os
import statistics
from collections.abc import Iterable, Sequence
from fractions import Fraction
from importlib import resources
from typing import Any

from muexact import jsonio
from muexact.experiments.table1.names import SWEEP_PLANNERS, SWEEP_TESTS
from muexact.experiments.table1.sweep import protocol
from muexact.names import BUILTIN_PROBLEMS, GUARANTEES
from muexact.planning.registry import BUILTIN_PLANNERS
from muexact.rationals import parse_rational

__all__ = ["ANCHOR_COLUMNS", "TABLE_COLUMNS", "PLANNER_SPELLING", "TEST_SPELLING",
           "anchors", "aggregate", "table_csv", "table_markdown", "colour", "Z_1PCT",
           "write_tables"]

PLANNER_SPELLING = {b.name: b.table1 for b in BUILTIN_PLANNERS if b.table1}
TEST_SPELLING = {"sprt": "SPRT", "ztest": "MC", "designed": "DESIGNED"}
ANCHOR_COLUMNS = ("p_max", "problem", "planner", "test", "solved_percent", "checks_1e6_mean",
                  "checks_1e6_std", "time_s_mean", "time_s_std", "p_coll_mean", "p_coll_std")
TABLE_COLUMNS = ANCHOR_COLUMNS[:4] + ("guarantee",) + ANCHOR_COLUMNS[4:] + (
    "instances", "solved", "certified_unsafe", "time_s_median", "cost_mean",
    "p_coll_upper_mean", "p_coll_upper_std", "colour", "colour_certified",
    "paper_solved_percent", "paper_p_coll_mean", "paper_p_coll_std", "paper_checks_1e6_mean",
    "paper_time_s_mean", "paper_colour", "solved_z", "p_coll_z", "agrees", "speedup",
    "paper_sprt_solved_percent", "vs_paper_sprt_z")
#: the two-sided 1 % point of the standard normal (|z| above it: outside sampling error)
Z_1PCT = 2.5758293035489


def anchors() -> list[dict[str, str]]:
    """Table I as published (the shipped copy of ``benchmarks/data/anchors/table1_paper.csv``)."""
    data = resources.files("muexact.experiments.table1").joinpath("data/table1_paper.csv")
    text = data.read_text(encoding="utf-8")
    return list(csv.DictReader(io.StringIO(text)))


def half_width(p_max: str) -> Fraction | None:
    """The paper's indifference half width at ``p_max`` (None where it set none)."""
    widths = protocol()["sprt"]["indifference_half_width"]
    for key, value in widths.items():
        if Fraction(key) == parse_rational(p_max):
            return Fraction(str(value))
    return None


def colour(mean: float | None, std: float | None, p_max: str) -> str:
    """The paper's rule: green if mean + std <= p_max, orange if within the indifference region
    (<= p_max + half width), red beyond; compared exactly; ``-`` with nothing to colour."""
    if mean is None or std is None:
        return "-"
    top = Fraction(mean) + Fraction(std)
    pm = Fraction(p_max)
    if top <= pm:
        return "green"
    hw = half_width(p_max)
    if hw is None:
        return "red"
    return "orange" if top <= pm + hw else "red"


def _mean(xs: Sequence[float]) -> float | None:
    return statistics.fmean(xs) if xs else None


def _std(xs: Sequence[float]) -> float | None:
    return statistics.pstdev(xs) if xs else None


def _two_proportions(k1: int, n1: int, p2: float, n2: int) -> float | None:
    """z of the difference of two shares (pooled), ``None`` where it says nothing."""
    pooled = (k1 + p2 * n2) / (n1 + n2)
    var = pooled * (1 - pooled) * (1 / n1 + 1 / n2)
    if var <= 0:
        return 0.0 if abs(k1 / n1 - p2) < 1e-12 else None
    return (k1 / n1 - p2) / math.sqrt(var)


#: the paper scored every path of a problem against one pool of this many worlds (its
#: experiment.py; shared/scenarios/README.md), so each of its cell means carries one common error
PAPER_TRUTH_POOL = 10_000


def _two_means(m1: float, s1: float, n1: int, m2: float, s2: float, n2: int) -> float | None:
    """Welch's z of the difference of two means, ``None`` with fewer than two on a side.

    The second mean is the paper's: beside its spread over paths it counts the error of the
    one truth pool all its paths were scored on, ``m2 (1 - m2) / PAPER_TRUTH_POOL`` (a common
    offset of every path's estimate, which the spread over paths cannot show).
    """
    if n1 < 2 or n2 < 2:
        return None
    var = s1 * s1 / (n1 - 1) + s2 * s2 / (n2 - 1)  # population sds -> unbiased variances
    var += max(m2 * (1 - m2), 0.0) / PAPER_TRUTH_POOL
    if var <= 0:
        return 0.0 if m1 == m2 else None
    return (m1 - m2) / math.sqrt(var)


def _order(row: dict[str, str]) -> tuple[Any, ...]:
    def at(seq: Sequence[str], v: str) -> int:
        return seq.index(v) if v in seq else len(seq)

    return (Fraction(row["p_max"]), at(BUILTIN_PROBLEMS, row["problem"]),
            row["problem"], at(SWEEP_PLANNERS, row["planner"]), at(SWEEP_TESTS, row["test"]),
            at(GUARANTEES, row["guarantee"]))


def aggregate(runs: Iterable[dict[str, str]]) -> list[dict[str, Any]]:
    """One dict per cell (``TABLE_COLUMNS``; ``None`` where there is nothing to report)."""
    groups: dict[tuple[str, ...], list[dict[str, str]]] = {}
    for r in sorted(runs, key=_order):
        groups.setdefault((r["p_max"], r["problem"], r["planner"], r["test"], r["guarantee"],
                           r["mode"]), []).append(r)
    paper = {(a["p_max"], a["problem"], a["planner"], a["test"]): a for a in anchors()}
    paper_n = int(protocol()["instances_per_cell"])
    cells = []
    for (pm, problem, planner, test, guarantee, _mode), rows in groups.items():
        spelled = (PLANNER_SPELLING.get(planner, planner), TEST_SPELLING.get(test, test))
        solved = [r for r in rows if r["solved"] == "1"]
        misses = [int(r["memo_misses"]) / 1e6 for r in rows]
        times = [float(r["time_s"]) for r in rows]
        mc = [float(r["p_coll_mc"]) for r in solved if r["p_coll_mc"]]
        upper = [float(r["p_coll_upper"]) for r in solved if r["p_coll_upper"]]
        costs = [float(r["cost"]) for r in solved if r["cost"]]
        c: dict[str, Any] = {
            "p_max": pm, "problem": problem, "planner": spelled[0], "test": spelled[1],
            "guarantee": guarantee, "solved_percent": 100 * len(solved) / len(rows),
            "checks_1e6_mean": _mean(misses), "checks_1e6_std": _std(misses),
            "time_s_mean": _mean(times), "time_s_std": _std(times),
            "p_coll_mean": _mean(mc), "p_coll_std": _std(mc), "instances": len(rows),
            "solved": len(solved),
            "certified_unsafe": sum(r["certified_unsafe"] == "1" for r in solved),
            "time_s_median": statistics.median(times), "cost_mean": _mean(costs),
            "p_coll_upper_mean": _mean(upper), "p_coll_upper_std": _std(upper),
        }
        c["colour"] = colour(c["p_coll_mean"], c["p_coll_std"], pm)
        c["colour_certified"] = colour(c["p_coll_upper_mean"], c["p_coll_upper_std"], pm)
        a = paper.get((pm, problem, spelled[0], spelled[1]))
        sprt = paper.get((pm, problem, spelled[0], "SPRT"))  # the share the designed test beats
        c["paper_sprt_solved_percent"] = None if sprt is None else float(sprt["solved_percent"])
        c["vs_paper_sprt_z"] = None if sprt is None else _two_proportions(
            len(solved), len(rows), float(sprt["solved_percent"]) / 100, paper_n)
        for k in ("paper_solved_percent", "paper_p_coll_mean", "paper_p_coll_std",
                  "paper_checks_1e6_mean", "paper_time_s_mean", "solved_z", "p_coll_z",
                  "agrees", "speedup"):
            c[k] = None
        c["paper_colour"] = "-"
        if a is not None:
            share = float(a["solved_percent"]) / 100
            c["paper_solved_percent"] = float(a["solved_percent"])
            c["paper_p_coll_mean"] = float(a["p_coll_mean"])
            c["paper_p_coll_std"] = float(a["p_coll_std"])
            c["paper_checks_1e6_mean"] = float(a["checks_1e6_mean"])
            c["paper_time_s_mean"] = float(a["time_s_mean"])
            c["paper_colour"] = colour(float(a["p_coll_mean"]), float(a["p_coll_std"]), pm)
            c["solved_z"] = _two_proportions(len(solved), len(rows), share, paper_n)
            if mc:
                c["p_coll_z"] = _two_means(c["p_coll_mean"], c["p_coll_std"], len(mc),
                                           c["paper_p_coll_mean"], c["paper_p_coll_std"],
                                           round(share * paper_n))
            zs = [z for z in (c["solved_z"], c["p_coll_z"]) if z is not None]
            c["agrees"] = int(all(abs(z) <= Z_1PCT for z in zs))
            if c["time_s_mean"]:
                c["speedup"] = c["paper_time_s_mean"] / c["time_s_mean"]
        cells.append(c)
    return cells


def _csv_value(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def table_csv(cells: Sequence[dict[str, Any]]) -> str:
    """``table1.csv``: ``TABLE_COLUMNS``, empty fields where a cell has nothing to report."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(TABLE_COLUMNS)
    for c in cells:
        w.writerow([_csv_value(c[k]) for k in TABLE_COLUMNS])
    return buf.getvalue()


def _pm(mean: float | None, std: float | None, digits: int = 3) -> str:
    if mean is None or std is None:
        return "-"
    return f"{mean:.{digits}f} ± {std:.{digits}f}"


def _num(v: float | None, fmt: str) -> str:
    return "-" if v is None else format(v, fmt)


RULE = ("Colours, the paper's rule: **green** when `p_coll` mean + std <= `p_max`; **orange** "
        "when it lies within the indifference region (<= `p_max` + the half width: 0.005 at "
        "0.01, 0.01 at 0.1 and 0.25); **red** beyond. `colour` applies it to our Monte Carlo "
        "`p_coll` (the paper's reference), `certified` to the certified upper bound (what the "
        "designed test with the guarantee promises). `-`: no solved plan in the cell. `z`: "
        "two-sample z-scores against the paper's 200 instances (solved share; mean `p_coll`), "
        f"|z| <= {Z_1PCT:.3f} is within sampling error at the 1 % level (`ok`). The designed "
        "test, which the paper has not, is set beside the paper's SPRT share in the same cell "
        "(`SPRT 61, z +1.2`). Speed-up: the paper's mean search time / ours.")


def table_markdown(cells: Sequence[dict[str, Any]], title: str = "Table I") -> str:
    """``table1.md``: our cells beside the paper's, the colour rule in words, ``-`` for none."""
    head = ("| p_max | problem | planner | test | guarantee | n | solved % (paper) | "
            "p_coll MC mean ± std (paper) | colour (paper) | certified upper mean ± std | "
            "certified | certified unsafe | z solved / p_coll | checks 1e6 (paper) | "
            "time s mean / median (paper) | speed-up |")
    lines = [f"# {title}", "", RULE, "", head, "|" + "---|" * 16]
    for c in cells:
        paper_pc = _pm(c["paper_p_coll_mean"], c["paper_p_coll_std"])
        z = "-" if c["agrees"] is None else (
            f"{_num(c['solved_z'], '+.1f')} / {_num(c['p_coll_z'], '+.1f')} "
            + ("ok" if c["agrees"] else "**outside**"))
        paper_time = _num(c["paper_time_s_mean"], ".1f")
        lines.append(
            f"| {c['p_max']} | {c['problem']} | {c['planner']} | {c['test']} | "
            f"{c['guarantee']} | {c['instances']} | {c['solved_percent']:.0f} "
            f"({_paper_share(c)}) | "
            f"{_pm(c['p_coll_mean'], c['p_coll_std'])} ({paper_pc}) | "
            f"{c['colour']} ({c['paper_colour']}) | "
            f"{_pm(c['p_coll_upper_mean'], c['p_coll_upper_std'])} | {c['colour_certified']} | "
            f"{c['certified_unsafe']} / {c['solved']} | {z} | "
            f"{_num(c['checks_1e6_mean'], '.2f')} ({_num(c['paper_checks_1e6_mean'], '.2f')}) | "
            f"{c['time_s_mean']:.3f} / {c['time_s_median']:.3f} ({paper_time}) | "
            f"{_num(c['speedup'], '.0f')}{'' if c['speedup'] is None else 'x'} |")
    outside = [c for c in cells if c["agrees"] == 0]
    lines += ["", f"{len(cells)} cells, {sum(c['instances'] for c in cells)} plans; cells "
                  f"outside the paper's sampling error: {len(outside)}"
              + (" (" + ", ".join(f"{c['problem']} {c['planner']} {c['test']} {c['p_max']}"
                                  for c in outside) + ")" if outside else "") + "."]
    return "\n".join(lines) + "\n"


def _paper_share(c: dict[str, Any]) -> str:
    """The paper's solved % of the cell; for the designed test, the paper's SPRT's."""
    if c["paper_solved_percent"] is not None:
        return f"{c['paper_solved_percent']:.0f}"
    if c["paper_sprt_solved_percent"] is not None:
        return f"SPRT {c['paper_sprt_solved_percent']:.0f}, z {c['vs_paper_sprt_z']:+.1f}"
    return "-"


def write_tables(out: str | os.PathLike[str],
                 runs: Iterable[dict[str, str]]) -> list[dict[str, Any]]:
    """Write ``table1.csv`` and ``table1.md`` into the folder ``out``; the cells."""
    cells = aggregate(runs)
    folder = os.fspath(out)
    jsonio.write_text(os.path.join(folder, "table1.csv"), table_csv(cells))
    jsonio.write_text(os.path.join(folder, "table1.md"), table_markdown(cells))
    return cells
