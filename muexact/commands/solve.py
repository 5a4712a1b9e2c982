"""``muexact solve INSTANCE``: an exact answer with a checkable certificate (docs/solvers.md)."""

from __future__ import annotations

import argparse
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import IO, Any

from muexact.names import METHODS, OBJECTIVES, SAT_SOLVERS
from muexact.rationals import float_arg

HELP = ("solve a grid instance exactly (exit 0 feasible/infeasible, 1 unknown, 2 bad input, "
        "130 interrupted)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("instance", help="a muexact-grid/1 file")
    p.add_argument("--objective", default="feasible", choices=OBJECTIVES,
                   help="feasible (MUFPP-S), min-cost (MUMCPP-S) or min-risk (default: feasible)")
    p.add_argument("--method", default="auto", choices=METHODS,
                   help="solver (default: auto)")
    p.add_argument("--time-limit", type=float_arg, default=None, metavar="S",
                   help="stop after S seconds with status unknown and the best path so far")
    p.add_argument("--sat-solver", default="auto", choices=SAT_SOLVERS,
                   help="the python-sat solver of the sat method (default: auto = cadical195)")
    p.add_argument("--json", action="store_true", help="print the solution document as JSON")
    p.add_argument("-o", "--output", metavar="SOLUTION.json",
                   help="write the solution document (certificate included) to this file")


#: seconds between two "still solving" lines on a terminal
PROGRESS_EVERY = 10.0


@contextmanager
def progress_ticker(stream: IO[str], what: str, every: float = PROGRESS_EVERY,
                    written: threading.Event | None = None) -> Iterator[None]:
    """While the block runs, write ``muexact solve: still solving WHAT (N s)`` to ``stream``
    every ``every`` seconds, only when ``stream`` is a terminal (a log or a pipe gets nothing);
    ``written`` is set after each line (for tests)."""
    isatty = getattr(stream, "isatty", None)
    if not (callable(isatty) and isatty()):
        yield
        return
    stop = threading.Event()
    t0 = time.monotonic()

    def tick() -> None:
        while not stop.wait(every):
            try:
                stream.write(f"muexact solve: still solving {what} "
                             f"({time.monotonic() - t0:.0f} s; Ctrl-C stops with the best "
                             "answer so far)\n")
                stream.flush()
            except (OSError, ValueError):  # the terminal went away: stop quietly
                return
            if written is not None:
                written.set()

    thread = threading.Thread(target=tick, name="muexact-solve-progress", daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()


def solution_document(sol: Any) -> dict[str, Any]:
    """``sol.to_json()`` with ``p_coll`` kept a Fraction, so that the JSON writer spells it at any
    length (``str`` of a Fraction stops at 4 300 digits; a 9 100-map corridor has more)."""
    import dataclasses

    doc: dict[str, Any] = dataclasses.replace(sol, p_coll=None).to_json()
    doc["p_coll"] = sol.p_coll
    return doc


def run(args: argparse.Namespace) -> int:
    from muexact import interrupt, jsonio
    from muexact.errors import ParameterError
    from muexact.exact.gridio import load_grid
    from muexact.exact.solvers import solve
    from muexact.exact.solvers.clauses import describe_proof
    from muexact.rationals import fraction_to_str

    if args.time_limit is not None and not args.time_limit > 0:
        raise ParameterError("--time-limit", f"must be positive seconds, got {args.time_limit}")
    if args.output:
        jsonio.check_output(args.output, protect=[args.instance])
    interrupt.clear()
    # Ctrl-C from here on is a request: the solver stops at its next look, its best answer is
    # written whole (jsonio.write_text renames a complete file into place) and we exit 130.
    with interrupt.deferred():
        problem = load_grid(args.instance)
        with progress_ticker(sys.stderr, f"{args.objective} (method {args.method})"):
            sol = solve(problem, objective=args.objective, method=args.method,
                        time_limit=args.time_limit, sat_solver=args.sat_solver)
        text = jsonio.dumps(solution_document(sol))
        if args.output:
            jsonio.write_text(args.output, text, protect=[args.instance])
        if args.json:
            sys.stdout.write(text)
        else:
            sys.stdout.write(f"status: {sol.status} ({sol.objective}, method {sol.method})\n")
            if sol.path is not None:
                p_text = "None" if sol.p_coll is None else fraction_to_str(sol.p_coll)
                sys.stdout.write(f"path: {sol.cost} moves, p_coll = {p_text}"
                                 f"{' (optimal)' if sol.optimal else ''}\n")
            if sol.certificate is not None:
                cert = sol.certificate
                sys.stdout.write(f"certificate: {cert['claim']}, {len(cert['clauses'])} clauses, "
                                 f"{describe_proof(cert)} (verify with muexact check)\n")
            elif sol.optimal or sol.status == "infeasible":
                sys.stdout.write("certificate: none (this answer is not certified)\n")
            if sol.status == "unknown":
                sys.stdout.write(f"stopped: {sol.stats.get('stopped')}; bounds "
                                 f"{sol.stats.get('bounds')}\n")
            if args.output:
                sys.stdout.write(f"wrote {args.output}\n")
        sys.stdout.flush()
    if sol.stats.get("stopped") == "interrupted" or interrupt.requested():
        sys.stderr.write("muexact solve: interrupted; best answer so far reported\n")
        return 130
    return 0 if sol.status in ("feasible", "infeasible") else 1
