"""Benchmark: the paper's Table I, a thin caller of ``muexact bench table1``.

Run: ``python benchmarks/bench_table1.py [flags of muexact bench table1]``; without ``--out`` the
files go to ``table1-out/`` in the current directory, so a quick check never touches the
committed results (``docs/benchmarks/table1/`` is written only when ``--out`` names it). The
full sweep of docs/table1.md is
``python benchmarks/bench_table1.py --preset paper --workers 2 --out docs/benchmarks/table1``.
The side tables (baselines, swept mode, profile) are ``benchmarks/bench_table1_extras.py``.
"""

from __future__ import annotations

import sys

from muexact.cli import main


def command(argv: list[str]) -> list[str]:
    """The ``muexact`` arguments this script runs (``--out table1-out`` unless given)."""
    given = any(a == "--out" or a.startswith("--out=") for a in argv)
    return ["bench", "table1", *([] if given else ["--out", "table1-out"]), *argv]


if __name__ == "__main__":
    args = command(sys.argv[1:])
    print("muexact " + " ".join(args), file=sys.stderr)
    raise SystemExit(main(args))
