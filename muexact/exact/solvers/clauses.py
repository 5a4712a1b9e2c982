"""The clause log every certifying solver keeps: what it relied on, in the certificate's format.

Variable ``k + 1`` means "the path hits scenario ``k``" (scenarios in map order). Three kinds of
clause, each checkable on its own by ``muexact.exact.certificate``:

- ``reach``: positive literals ``T``; every start-goal path hits a scenario of ``T``;
- ``risk``: negative literals ``M``; hitting all of ``M`` is too risky (``p_coll`` above ``p_max``,
  or, for a min-risk optimality proof, at least the answer's ``p_coll``);
- ``cost``: positive literals ``T``; every path cheaper than the answer hits a scenario of ``T``.
"""

from __future__ import annotations

from typing import Any

from muexact.exact.solvers.risk import Scenarios, bits
from muexact.names import CERTIFICATE_FORMAT
from muexact.rationals import fraction_to_str


class ClauseLog:
    """Clauses in the order a solver added them (duplicates dropped)."""

    def __init__(self, scen: Scenarios) -> None:
        self.scen = scen
        self.entries: list[dict[str, Any]] = []
        self.lits: list[list[int]] = []
        self._seen: set[tuple[str, int]] = set()
        self.counts = {"reach": 0, "risk": 0, "cost": 0}

    def _add(self, kind: str, mask: int, sign: int, extra: dict[str, Any]) -> list[int] | None:
        key = (kind, mask)
        if key in self._seen:
            return None
        self._seen.add(key)
        lits = [sign * (k + 1) for k in bits(mask)]
        entry: dict[str, Any] = {"kind": kind, "lits": lits}
        entry.update(extra)
        self.entries.append(entry)
        self.lits.append(lits)
        self.counts[kind] += 1
        return lits

    def reach(self, mask: int) -> list[int] | None:
        """Log "every path hits one of ``mask``"; the literals, or None if logged before."""
        return self._add("reach", mask, 1, {})

    def risk(self, mask: int) -> list[int] | None:
        """Log "not all of ``mask``", with the exact ``p_coll`` of hitting all of it."""
        return self._add("risk", mask, -1, {"p_coll": fraction_to_str(self.scen.p_coll(mask))})

    def cost(self, mask: int) -> list[int] | None:
        """Log "every path cheaper than the answer hits one of ``mask``"."""
        return self._add("cost", mask, 1, {})

    def certificate(self, claim: str, proof: list[str] | bytes, method: str) -> dict[str, Any]:
        """The certificate document (see ``docs/solvers.md``); a ``bytes`` proof is binary DRUP."""
        if isinstance(proof, bytes):
            import base64

            prf: dict[str, Any] = {"format": "drup-binary",
                                   "base64": base64.b64encode(proof).decode("ascii")}
        else:
            prf = {"format": "drup", "steps": proof}
        return {
            "format": CERTIFICATE_FORMAT,
            "claim": claim,
            "method": method,
            "variables": [list(k) for k in self.scen.keys],
            "clauses": self.entries,
            "proof": prf,
        }


def describe_proof(cert: dict[str, Any]) -> str:
    """A short description of a certificate's proof, e.g. ``"DRUP, 12 steps"``."""
    prf = cert.get("proof") or {}
    if prf.get("format") == "drup-binary":
        return f"binary DRUP, {len(prf.get('base64', '')) * 3 // 4} bytes"
    return f"DRUP, {len(prf.get('steps', []))} steps"
