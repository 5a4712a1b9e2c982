"""muexact.exact is typed strictly: ``mypy --strict`` passes on it (issue 25)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_mypy_strict_passes_on_muexact_exact(tmp_path: Path) -> None:
    """Errors of the modules it imports from outside muexact.exact are not its own (silent)."""
    r = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--follow-imports=silent",
         "--cache-dir", str(tmp_path / "cache"), "muexact/exact/"],
        cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-1000:]
