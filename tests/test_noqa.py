"""Every code a ``# noqa`` comment names is a rule ruff's configuration enables: a ``noqa`` for a
rule that never runs silences nothing and reads as a claim nobody checks."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = ("muexact", "reductions", "tests", "benchmarks")
NOQA = re.compile(r"#\s*noqa:\s*([A-Z]+[0-9]+(?:\s*,\s*[A-Z]+[0-9]+)*)")


def enabled_selectors() -> list[str]:
    """``[tool.ruff.lint] select`` of pyproject.toml (linter prefixes like ``E``, or codes)."""
    text = (ROOT / "pyproject.toml").read_text()
    section = text.split("[tool.ruff.lint]", 1)[1].split("\n[", 1)[0]
    found = re.search(r"^select\s*=\s*\[([^\]]*)\]", section, re.M)
    assert found, "no select in [tool.ruff.lint]"
    return re.findall(r'"([A-Z]+[0-9]*)"', found.group(1))


def is_enabled(code: str, selectors: list[str]) -> bool:
    """A selector of letters picks its linter's codes (``B`` is bugbear, not ``BLE``); one with
    digits picks the codes it starts."""
    letters = re.match(r"[A-Z]+", code)
    assert letters
    return any(code.startswith(s) if any(c.isdigit() for c in s) else letters.group() == s
               for s in selectors)


def noqa_codes(text: str) -> list[tuple[int, str]]:
    return [(n, c.strip()) for n, line in enumerate(text.splitlines(), 1)
            for m in NOQA.finditer(line) for c in m.group(1).split(",")]


def test_the_readers() -> None:
    sel = ["E", "B", "UP", "N801"]
    assert [is_enabled(c, sel) for c in ("E501", "B018", "BLE001", "UP007", "N801", "N802",
                                         "ANN001")] == [True, True, False, True, True, False,
                                                        False]
    noqa = "# no" + "qa"  # spelt in two, so that this file holds no noqa comment itself
    assert noqa_codes(f"x = 1  {noqa}: F401, ANN001 - why\ny = 2  {noqa}\n") == \
        [(1, "F401"), (1, "ANN001")]
    assert "E" in enabled_selectors()


def test_every_noqa_code_names_an_enabled_rule() -> None:
    selectors = enabled_selectors()
    bad = [f"{p.relative_to(ROOT)}:{n}: {code}"
           for folder in FOLDERS for p in sorted((ROOT / folder).rglob("*.py"))
           for n, code in noqa_codes(p.read_text(encoding="utf-8"))
           if not is_enabled(code, selectors)]
    assert not bad, bad
