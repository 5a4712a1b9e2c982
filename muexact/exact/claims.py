"""One claim of a solution and its verdict: the unit that ``check`` and ``certificate`` report in.

It lives apart from both so that ``check`` can use ``certificate`` without a cycle.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Claim:
    """One claim of a solution and whether it holds (``detail`` says why, when it does not)."""

    claim: str
    holds: bool
    detail: str = ""
