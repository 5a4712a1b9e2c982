"""How long ``muexact explain`` takes to build a page, and how big the page is (docs/explorer.md).

Random 3-SAT formulas (uniform, 3 distinct variables per clause, ``round(ratio * n)`` clauses),
grid and scene pages built in this process (imports and the kernels' JIT warmed up first);
medians of ``--repeats`` builds, wall-clock and this process's CPU time (on a shared machine
the wall clock also counts the other processes' turns). With ``--screenshot FILE.png`` it also
photographs the page of the paper's example in Debian's chromium (headless, playwright; the
browser extra), with ``x1 = 1, x3 = 1`` set by clicking, for the docs.

    python benchmarks/bench_explorer.py --vars 3 5 8 10 --repeats 3 --seed 0
"""

from __future__ import annotations

import argparse
import random
import statistics
import time

from reductions import CNF
from reductions.explorer_page import explain_page, write_explain_page


def random_3sat(n: int, m: int, rng: random.Random) -> CNF:
    """``m`` clauses of 3 distinct variables of ``n``, each negated with probability 1/2."""
    return CNF(n, tuple(tuple(v if rng.random() < 0.5 else -v
                              for v in rng.sample(range(1, n + 1), 3)) for _ in range(m)))


def screenshot(path: str) -> None:
    """The docs' picture: the paper's example with x1 and x3 clicked true."""
    import tempfile
    from pathlib import Path

    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as d:
        page_file = Path(d) / "example.html"
        write_explain_page(CNF(3, ((1, -2, -3), (-1, -2, 3))), page_file,
                           title="c1 = x1 ∨ ¬x2 ∨ ¬x3, c2 = ¬x1 ∨ ¬x2 ∨ x3, explained")
        with sync_playwright() as p:
            b = p.chromium.launch(executable_path="/usr/bin/chromium", args=[
                "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update",
                "--disable-sync"])
            page = b.new_page(viewport={"width": 1400, "height": 900})
            page.goto(page_file.as_uri())
            page.click('[data-var="1"]')
            page.click('[data-var="3"]')
            page.screenshot(path=path, full_page=True)
            b.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vars", type=int, nargs="+", default=[3, 5, 8, 10])
    ap.add_argument("--ratio", type=float, default=4.26)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--scene-repeats", type=int, default=1)
    ap.add_argument("--screenshot", metavar="FILE.png")
    args = ap.parse_args()
    rng = random.Random(args.seed)
    explain_page(CNF(2, ((1, 2),)), scene=True)  # imports and the kernels' JIT, once
    print("| variables | clauses | page | states | median build, wall (s) | CPU (s) | page bytes |")
    print("| ---: | ---: | --- | ---: | ---: | ---: | ---: |")
    for n in args.vars:
        cnf = random_3sat(n, round(args.ratio * n), rng)
        for scene, repeats in ((False, args.repeats), (True, args.scene_repeats)):
            times, cpu = [], []
            for _ in range(repeats):
                t, c = time.perf_counter(), time.process_time()
                text = explain_page(cnf, scene=scene)
                times.append(time.perf_counter() - t)
                cpu.append(time.process_time() - c)
            print(f"| {n} | {cnf.num_clauses} | {'scene' if scene else 'grid'} | {2 ** n} | "
                  f"{statistics.median(times):.2f} | {statistics.median(cpu):.2f} | "
                  f"{len(text.encode())} |", flush=True)
    if args.screenshot:
        screenshot(args.screenshot)
        print(f"wrote {args.screenshot}")


if __name__ == "__main__":
    main()
