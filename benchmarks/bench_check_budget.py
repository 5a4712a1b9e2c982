"""``muexact check --budget S`` on a huge DRUP proof: does the answer come within the budget?

Run: ``python benchmarks/bench_check_budget.py [--steps 2500000] [--budgets 1,3] [--repeat 3]
[--full] [--out check-budget-out]``.

It solves the grid reduction of a minimally unsatisfiable 2-variable formula with the SAT method
(an ``infeasible`` answer with a DRUP certificate), then writes two inflated copies of its
certificate, each with ``--steps`` redundant lemmas in front of the real proof (binary DRUP, about
4 bytes a step: 2.5 M steps are a 10 MB proof, as in issue 21):

- ``dup``: copies of the certificate's own clauses (each trivially RUP);
- ``weak``: distinct weakenings of them (a clause plus one more literal), so no copy is shared.

For each proof and budget it runs ``muexact check INSTANCE SOLUTION --budget S --json`` in a fresh
process ``--repeat`` times and reports the median whole-process seconds and the status. With
``--full`` it also times one run with a budget of an hour (the whole check, capped at 300 s).
"""

from __future__ import annotations

import argparse
import base64
import copy
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from muexact.exact.gridio import dump_grid
from muexact.exact.solvers import solve
from reductions import CNF, reduce_cnf


def _varint(n: int) -> bytes:
    out = bytearray()
    while True:
        low, n = n & 0x7F, n >> 7
        out.append(low | (0x80 if n else 0))
        if not n:
            return bytes(out)


def _code(lit: int) -> bytes:
    return _varint(2 * abs(lit) + (lit < 0))


def inflated(cert: dict[str, Any], steps: int, kind: str) -> dict[str, Any]:
    """``cert`` with ``steps`` redundant lemmas (``dup`` or ``weak``) before its own proof."""
    clauses = [c["lits"] for c in cert["clauses"]]
    nv = len(cert["variables"])
    extra = bytearray()
    k = 0
    for s in range(steps):
        c = clauses[s % len(clauses)]
        lits = list(c)
        if kind == "weak":  # one more literal, on a variable the clause does not name
            k += 1
            v = k % nv + 1
            while any(abs(x) == v for x in lits):
                k += 1
                v = k % nv + 1
            lits.append(v if (k // nv) % 2 == 0 else -v)
        extra += b"a" + b"".join(_code(x) for x in lits) + b"\x00"
    out = copy.deepcopy(cert)
    raw = base64.b64decode(cert["proof"]["base64"])
    out["proof"] = {"format": "drup-binary",
                    "base64": base64.b64encode(bytes(extra) + raw).decode()}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2_500_000)
    ap.add_argument("--budgets", default="1,3")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--full", action="store_true")
    ap.add_argument("--out", default="check-budget-out")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    prob = reduce_cnf(CNF(2, ((1, 2), (1, -2), (-1, 2), (-1, -2))))
    sol = solve(prob, "feasible", "sat")
    assert sol.status == "infeasible" and sol.certificate is not None
    inst = out / "grid.json"
    dump_grid(prob, inst)
    print(f"certificate: {len(sol.certificate['clauses'])} clauses over "
          f"{len(sol.certificate['variables'])} variables; {args.steps} redundant steps added")
    for kind in ("dup", "weak"):
        doc = sol.to_json()
        doc["certificate"] = inflated(sol.certificate, args.steps, kind)
        path = out / f"solution-{kind}.json"
        path.write_text(json.dumps(doc))
        size = len(base64.b64decode(doc["certificate"]["proof"]["base64"]))
        print(f"{kind}: proof {size / 1e6:.1f} MB binary, file {path.stat().st_size / 1e6:.1f} MB")
        runs = [float(b) for b in args.budgets.split(",")] + ([3600.0] if args.full else [])
        for budget in runs:
            times, statuses = [], set()
            for _ in range(1 if budget == 3600.0 else args.repeat):
                t0 = time.perf_counter()
                try:
                    r = subprocess.run([sys.executable, "-m", "muexact", "check", str(inst),
                                        str(path), "--budget", str(budget), "--json"],
                                       capture_output=True, text=True, timeout=300)
                except subprocess.TimeoutExpired:
                    times.append(300.0)
                    statuses.add("no answer in 300 s")
                    continue
                times.append(time.perf_counter() - t0)
                statuses.add(json.loads(r.stdout)["status"] if r.stdout else r.stderr.strip())
            print(f"  --budget {budget:g}: median {statistics.median(times):.2f} s "
                  f"(runs {', '.join(f'{t:.2f}' for t in times)}), status {sorted(statuses)}")


if __name__ == "__main__":
    main()
