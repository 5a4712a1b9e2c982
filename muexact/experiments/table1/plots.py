"""The picture of a Table I sweep: solved share and ``p_coll`` per cell against the paper's, and
the search time per plan, so a glance shows where we agree with the paper and by how much we
are faster. The designed test has no paper cell: its solved share is drawn against the paper's
SPRT in the same cell (the comparison the issue asks for)."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

from muexact import files
from muexact.experiments.table1.tables import Z_1PCT, anchors

__all__ = ["write_table1_plot"]

_MARK = {"SPRT": ("o", "tab:blue"), "MC": ("s", "tab:orange"), "DESIGNED": ("^", "tab:green")}


def _paper_sprt_share(c: dict[str, Any]) -> float | None:
    for a in anchors():
        if (a["p_max"], a["problem"], a["planner"], a["test"]) == (
                c["p_max"], c["problem"], c["planner"], "SPRT"):
            return float(a["solved_percent"])
    return None


def write_table1_plot(path: str | os.PathLike[str], cells: Sequence[dict[str, Any]]) -> None:
    """Three panels into ``path`` (PNG): solved %, ``p_coll`` mean, search time per cell."""
    from matplotlib.figure import Figure  # no pyplot, no backend switch: a user's stays theirs

    fig = Figure(figsize=(15, 5.2))
    ax1, ax2, ax3 = fig.subplots(1, 3)
    for test, (marker, col) in _MARK.items():
        mine = [c for c in cells if c["test"] == test]
        xs, ys, err = [], [], []
        for c in mine:
            paper = c["paper_solved_percent"] if test != "DESIGNED" else _paper_sprt_share(c)
            if paper is None:
                continue
            share = c["solved_percent"] / 100
            xs.append(paper)
            ys.append(c["solved_percent"])
            err.append(100 * Z_1PCT * math.sqrt(max(share * (1 - share), 0.25 / c["instances"])
                                                / c["instances"]))
        label = "DESIGNED (against the paper's SPRT)" if test == "DESIGNED" else test
        if xs:
            below = [min(e, y) for e, y in zip(err, ys, strict=True)]  # clipped to [0, 100]
            above = [min(e, 100 - y) for e, y in zip(err, ys, strict=True)]
            ax1.errorbar(xs, ys, yerr=[below, above], fmt=marker, color=col, label=label, ms=5,
                         capsize=2, alpha=0.8)
        pts = [(c["paper_p_coll_mean"], c["p_coll_mean"], c["p_coll_std"]) for c in mine
               if c["paper_p_coll_mean"] is not None and c["p_coll_mean"] is not None]
        if pts:
            ax2.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts],
                         fmt=marker, color=col, label=test, ms=5, capsize=2, alpha=0.8)
    ax1.plot([0, 100], [0, 100], color="grey", lw=0.8)
    ax1.set(xlabel="paper: solved %", ylabel="ours: solved % (1 % sampling error)",
            title="Solved share per cell")
    ax1.legend(fontsize=8)
    ax2.plot([0, 0.3], [0, 0.3], color="grey", lw=0.8)
    ax2.set(xlabel="paper: p_coll mean", ylabel="ours: p_coll mean ± std (MC, fresh worlds)",
            title="p_coll per cell")
    ax2.legend(fontsize=8)
    names = [f"{c['p_max']} {c['problem']} {c['planner']} {c['test']}" for c in cells]
    ys3 = range(len(cells))
    ax3.barh(list(ys3), [c["time_s_mean"] for c in cells], color="tab:blue", label="ours, mean")
    paper = [(i, c["paper_time_s_mean"]) for i, c in enumerate(cells)
             if c["paper_time_s_mean"] is not None]
    if paper:
        ax3.plot([p[1] for p in paper], [p[0] for p in paper], "k|", ms=6, label="paper, mean")
    ax3.set_xscale("log")
    ax3.set_yticks(list(ys3), names, fontsize=5 if len(cells) > 30 else 7)
    ax3.invert_yaxis()
    ax3.set(xlabel="search time per plan (s, log)", title="Time per plan")
    ax3.legend(fontsize=8)
    fig.tight_layout()
    p = os.fspath(path)
    files.check_output(p)
    with files.open_output(p) as f:
        fig.savefig(f, format="png", dpi=110)
