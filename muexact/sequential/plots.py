"""Plots of the exact OC of the paper's three configurations (the figures of docs/sprt.md).

Run ``python -m muexact.sequential.plots OUT_DIR`` to (re)write ``sprt_oc.png``,
``sprt_samples.png`` and ``sprt_boundaries.png`` there. matplotlib is imported inside functions.
"""

from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path

import numpy as np

from muexact import files
from muexact.sequential.build import decision_table
from muexact.sequential.oc import oc_curve

PAPER = ("0.01", "0.1", "0.25")
TESTS = (("sprt", "paper SPRT (Alg. 1)"), ("ztest", "naive MC z-test"),
         ("designed", "designed test"))


def _curves(p_max: str, points: int = 161) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    pm = float(Fraction(p_max))
    ps = np.linspace(0.0, 2.0 * pm, points)
    out = {}
    for test, _ in TESTS:
        safe, samples = oc_curve(decision_table(test, p_max), ps)
        out[test] = (ps, safe, samples)
    return out


def write_plots(out_dir: str | Path) -> list[Path]:
    """Write the three figures into ``out_dir`` and return their paths.

    >>> import tempfile; from pathlib import Path
    >>> with tempfile.TemporaryDirectory() as d:
    ...     sorted(p.name for p in write_plots(d))
    ['sprt_boundaries.png', 'sprt_oc.png', 'sprt_samples.png']
    """
    from matplotlib.figure import Figure  # no pyplot: the library never picks a backend

    out = Path(out_dir)
    curves = {p: _curves(p) for p in PAPER}
    paths = []
    for kind, ylabel, fname in (("safe", "P(declare safe)", "sprt_oc.png"),
                                ("samples", "expected samples", "sprt_samples.png")):
        fig = Figure(figsize=(13, 3.8))
        axes = fig.subplots(1, 3)
        for ax, p_max in zip(axes, PAPER, strict=True):
            table = decision_table("sprt", p_max)
            cfg = table.config
            for test, label in TESTS:
                ps, safe, samples = curves[p_max][test]
                ax.plot(ps, safe if kind == "safe" else samples, label=label)
            ax.axvspan(float(cfg.p1), float(cfg.p0), color="grey", alpha=0.2,
                       label="indifference region (p1, p0)")
            ax.axvline(float(cfg.p_max), color="grey", ls="--", lw=0.8, label="p_max")
            if kind == "safe":
                ax.axhline(float(cfg.alpha), color="red", lw=0.6, ls="--", label="alpha = 0.05")
                ax.set_ylim(-0.02, 1.02)
            else:
                ax.set_ylim(0, cfg.max_samples * 1.05)
            ax.set_xlabel("true collision probability p")
            ax.set_title(f"p_max = {p_max}, N_max = {cfg.max_samples}")
            ax.set_ylabel(ylabel)
        axes[0].legend(fontsize=8)
        fig.tight_layout()
        path = out / fname
        with files.open_output(path) as f:  # atomic; special files respected
            fig.savefig(f, format="png", dpi=110)
        paths.append(path)
    # boundaries of the SPRT and the designed test for p_max = 0.1
    fig = Figure(figsize=(6.5, 4.2))
    ax = fig.subplots()
    for test, color in (("sprt", "C0"), ("designed", "C2")):
        t = decision_table(test, "0.1")
        acc, rej = t.boundaries()
        cps = np.array(t.checkpoints)
        ax.step(cps, acc, where="post", color=color, label=f"{test}: safe if k <= s")
        ax.step(cps, rej, where="post", color=color, ls="--", label=f"{test}: unsafe if k >= u")
    ax.set_xlabel("samples drawn n")
    ax.set_ylabel("collisions k")
    ax.set_title("decision boundaries, p_max = 0.1 (N_max = 250)")
    ax.set_ylim(-1.5, 30)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = out / "sprt_boundaries.png"
    with files.open_output(path) as f:
        fig.savefig(f, format="png", dpi=110)
    paths.append(path)
    return paths


if __name__ == "__main__":  # pragma: no cover
    for p in write_plots(sys.argv[1] if len(sys.argv) > 1 else "docs"):
        print(p)
