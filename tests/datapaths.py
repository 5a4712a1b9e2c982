"""Where the tests find the reference data kept in the repository (``benchmarks/data/``)."""

from __future__ import annotations

from pathlib import Path

DATA = Path(__file__).resolve().parents[1] / "benchmarks" / "data"
SATLIB = DATA / "satlib"
ANCHORS = DATA / "anchors"
PAPER_SCENARIOS = DATA / "paper_scenarios.json"
