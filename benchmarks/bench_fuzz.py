"""The long fuzz campaign: seeded mutations of every file format and edge-case flag values, each
run through ``muexact.cli.main`` in a forked child, judged by the oracle of ``tests/fuzzing.py``
(exit code 0/1/2, no traceback, one stderr line for exit 2, inputs unchanged, no false claim
accepted by ``check``, an answer within the time bound).

Run: ``python benchmarks/bench_fuzz.py [--cases 10000] [--seed 0] [--kinds grid,...]
[--out fuzz-out/fuzz.json]``. Prints a summary and writes a JSON one: cases by kind and
command, outcomes by exit code, and each distinct failure (grouped by command, broken promise
and error line) with its count and the smallest reproducer seen. Figures: docs/reliability.md.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
import tempfile
import time
from collections import Counter, defaultdict
from datetime import date
from pathlib import Path
from typing import Any

from tqdm import tqdm

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import fuzzing  # noqa: E402

#: the mix of kinds in a campaign (file kinds first; flags last)
WEIGHTS = {"grid": 3, "solution": 3, "false-claim": 3, "scene": 2, "poses": 2, "dimacs": 3,
           "cli": 3, "json-type": 3, "names": 2, "sizes": 2, "concurrent": 1,
           "startup-interrupt": 1}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--kinds", default=",".join(WEIGHTS), help="comma-separated kinds")
    ap.add_argument("--timeout", type=float, default=fuzzing.CASE_TIMEOUT,
                    help="seconds per case before it counts as a hang")
    ap.add_argument("--out", type=Path, default=Path("fuzz-out") / "fuzz.json")
    args = ap.parse_args(argv)
    kinds = [k for k in args.kinds.split(",") if k]
    unknown = set(kinds) - set(WEIGHTS)
    if unknown:
        ap.error(f"unknown kinds {sorted(unknown)}; choose from {sorted(WEIGHTS)}")
    t0 = time.perf_counter()
    fuzzing.corpus()
    master = random.Random(args.seed)
    by_kind: Counter[str] = Counter()
    by_command: Counter[str] = Counter()
    by_exit: Counter[str] = Counter()
    by_kind_exit: dict[str, Counter[str]] = defaultdict(Counter)
    false_claims: dict[str, Counter[str]] = defaultdict(Counter)
    failures: dict[str, dict[str, Any]] = {}
    seconds: list[float] = []
    with tempfile.TemporaryDirectory(prefix="muexact-fuzz-") as tmp:
        for i in tqdm(range(args.cases), desc="fuzz", unit="case"):
            kind = master.choices(kinds, weights=[WEIGHTS[k] for k in kinds])[0]
            case_seed = master.getrandbits(64)
            case = fuzzing.make_case(kind, random.Random(case_seed))
            out = fuzzing.run_case(case, Path(tmp) / f"c{i}", timeout=args.timeout)
            seconds.append(out.seconds)
            by_kind[kind] += 1
            by_command[case.command] += 1
            code = ("traceback" if out.escaped else f"none ({out.died})") if out.code is None \
                else str(out.code)
            by_exit[code] += 1
            by_kind_exit[kind][code] += 1
            if case.false:
                false_claims[case.false][code] += 1
            problems = fuzzing.judge(case, out)
            if problems:
                key = fuzzing.signature(case, out, problems)
                size = sum(len(d) for d in case.files.values())
                entry = failures.setdefault(key, {"count": 0, "problems": problems,
                                                  "kind": kind, "size": None})
                entry["count"] += 1
                if entry["size"] is None or size < entry["size"]:
                    entry.update(size=size, case_seed=case_seed, problems=problems,
                                 reproducer=fuzzing.reproducer(case),
                                 stderr=out.stderr[-600:],
                                 traceback=(out.escaped or "")[-2500:])
            _rmtree(Path(tmp) / f"c{i}")
    wall = time.perf_counter() - t0
    failed_cases = sum(f["count"] for f in failures.values())
    summary = {
        "command": "python benchmarks/bench_fuzz.py " + " ".join(argv if argv is not None
                                                                  else sys.argv[1:]),
        "date": date.today().isoformat(), "cases": args.cases, "seed": args.seed,
        "wall_s": round(wall, 1), "median_case_s": round(statistics.median(seconds), 4),
        "max_case_s": round(max(seconds), 2),
        "by_kind": dict(by_kind), "by_command": dict(by_command), "by_exit": dict(by_exit),
        "by_kind_and_exit": {k: dict(v) for k, v in by_kind_exit.items()},
        "false_claims_by_exit": {k: dict(v) for k, v in sorted(false_claims.items())},
        "failed_cases": failed_cases, "distinct_failures": len(failures),
        "failures": dict(sorted(failures.items(), key=lambda kv: -kv[1]["count"])),
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(summary, indent=1, ensure_ascii=True) + "\n")
    print(f"{args.cases} cases in {wall:.0f} s (median {summary['median_case_s']} s per case)")
    print("by kind:", dict(by_kind))
    print("by command:", dict(by_command))
    print("by exit code:", dict(by_exit))
    print("false claims by exit code:", {k: dict(v) for k, v in sorted(false_claims.items())})
    print(f"{failed_cases} failing cases, {len(failures)} distinct failures:")
    for key, f in summary["failures"].items():
        print(f"  {f['count']:5d} x {key}")
    print(f"summary in {args.out}", file=sys.stderr)
    return 0


def _rmtree(path: Path) -> None:
    import shutil

    shutil.rmtree(path, ignore_errors=True)


if __name__ == "__main__":
    raise SystemExit(main())
