"""Plots of the exact OC of the paper's three configurations (the figures of docs/sprt.md).

Run ``python -m muexact.sequential.plots OUT_DIR`` to (re)write ``sprt_oc.png``,
``sprt_samples.png``, ``sprt_boundaries.png`` and ``sprt_pool_oc.png`` there. matplotlib is
imported inside functions.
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


def write_pool_plot(out_dir: str | Path, pool: int = 1000, points: int = 121) -> Path:
    """``sprt_pool_oc.png``: nominal against effective OC on a pool of ``pool`` worlds.

    For each of the paper's ``p_max``: each test's nominal P(safe) (solid) and its effective
    P(safe) when it draws from ``pool`` worlds (dashed), and the designed test made for the pool
    (:func:`muexact.sequential.pool.design_for_pool`, dotted).
    """
    from matplotlib.figure import Figure

    from muexact.sequential.pool import design_for_pool, pool_oc

    fig = Figure(figsize=(13, 3.8))
    axes = fig.subplots(1, 3)
    for ax, p_max in zip(axes, PAPER, strict=True):
        pm = float(Fraction(p_max))
        ps = np.linspace(0.0, 2.0 * pm, points)
        cfg = decision_table("sprt", p_max).config
        for i, (test, label) in enumerate(TESTS):
            table = decision_table(test, p_max)
            nominal, _ = oc_curve(table, ps)
            effective = [pool_oc(table, float(p), pool).p_safe for p in ps]
            ax.plot(ps, nominal, color=f"C{i}", label=f"{label}, nominal")
            ax.plot(ps, effective, color=f"C{i}", ls="--", label=f"{label}, pool of {pool}")
        made = design_for_pool(p_max, pool).test.table
        ax.plot(ps, [pool_oc(made, float(p), pool).p_safe for p in ps], color="C3", ls=":",
                lw=2, label=f"designed for the pool, pool of {pool}")
        ax.axvline(float(cfg.p0), color="grey", ls="--", lw=0.8, label="p0")
        ax.axhline(float(cfg.alpha), color="red", lw=0.6, ls="--", label="alpha = 0.05")
        ax.set_xlim(float(cfg.p_max) * 0.8, 2.0 * pm)
        ax.set_ylim(-0.005, 0.2)
        ax.set_xlabel("true collision probability p")
        ax.set_ylabel("P(declare safe)")
        ax.set_title(f"p_max = {p_max}: type-I region")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    path = Path(out_dir) / "sprt_pool_oc.png"
    with files.open_output(path) as f:
        fig.savefig(f, format="png", dpi=110)
    return path


if __name__ == "__main__":  # pragma: no cover
    out = sys.argv[1] if len(sys.argv) > 1 else "docs"
    for p in [*write_plots(out), write_pool_plot(out)]:
        print(p)
