"""A small forward RUP checker for DRUP refutations (the proofs cadical195 / glucose4 emit).

A DRUP proof is a list of steps: ``"l1 l2 ... 0"`` adds a lemma, ``"d l1 l2 ... 0"`` deletes a
clause. Each added lemma must be a *reverse unit propagation* consequence of the live clauses:
assigning the negation of its literals and unit-propagating must reach a conflict. The proof is a
refutation when the empty lemma is derived this way. Deletions only ever shrink the database, so
honouring them can never make a wrong proof pass. Propagation uses two watched literals per clause.
"""

from __future__ import annotations

import re
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import cast

#: A proof step: DRUP text (``"1 -2 0"``, ``"d 1 -2 0"``), a lemma as ints, or ``(deletion, lits)``.
Step = str | Sequence[int] | tuple[bool, Sequence[int]]


@dataclass(frozen=True)
class RupResult:
    """Outcome of a check: ``valid`` when the empty clause was derived by RUP steps only."""

    valid: bool
    lemmas_checked: int
    deletions: int
    reason: str = ""


class OutOfTime(Exception):
    """The deadline given to a check passed before it was decided (neither valid nor invalid)."""


#: Units of work (proof literals, watch visits, grid cells, ...) between two looks at the clock.
CLOCK_EVERY = 1 << 16


class Clock:
    """A work meter with a deadline: :meth:`spend` counts units of work and, once every
    :data:`CLOCK_EVERY` of them (never before the first slice), looks at ``time.monotonic()``
    and raises :class:`OutOfTime` past ``deadline`` (None: no limit).

    So a check stops within its deadline plus one slice of work (milliseconds), and with a
    deadline already past it still decides what fits in one slice (a small certificate).
    """

    def __init__(self, deadline: float | None = None) -> None:
        self.deadline = deadline
        self.left = CLOCK_EVERY

    def spend(self, units: int, what: str) -> None:
        """Count ``units`` of work on ``what`` (named in the OutOfTime message)."""
        if self.deadline is None:
            return
        self.left -= units
        if self.left <= 0:
            self.left = CLOCK_EVERY
            if time.monotonic() >= self.deadline:
                raise OutOfTime(what)


class _Beyond(ValueError):
    """A proof literal naming a variable above the bound the check was given."""


_LITERAL = re.compile(r"-?[0-9]+")


def _show_step(step: Step) -> str:
    text = repr(step) if not isinstance(step, str) or len(step) <= 60 else repr(step[:57]) + "..."
    return text if len(text) <= 80 else text[:77] + "..."


def _literal(token: str, step: Step, max_var: int | None) -> int:
    """One text literal, ASCII digits only; beyond ``max_var`` is _Beyond before any int()."""
    if not _LITERAL.fullmatch(token):
        raise ValueError(f"proof step {_show_step(step)} has a token that is not an integer")
    if max_var is not None and len(token.lstrip("-")) > len(str(max_var)):
        shown = token if len(token) <= 24 else f"{token[:20]}... ({len(token)} characters)"
        raise _Beyond(f"literal {shown} names a variable beyond the {max_var} variables")
    return int(token)


def _parse_step(step: Step, max_var: int | None = None) -> tuple[bool, list[int]]:
    """``(is_deletion, literals)`` of one proof step (text or a list of ints).

    With ``max_var``, a literal whose variable exceeds it raises _Beyond (a ValueError).
    """
    if isinstance(step, str):
        toks = step.split()
        dele = bool(toks) and toks[0] == "d"
        if dele:
            toks = toks[1:]
        if not toks or toks[-1] != "0":
            raise ValueError(f"proof step {_show_step(step)} does not end with 0")
        lits = [_literal(t, step, max_var) for t in toks[:-1]]
    elif isinstance(step, tuple) and len(step) == 2 and isinstance(step[0], bool):
        dele = step[0]
        lits = [_int_literal(t) for t in cast(Sequence[int], step[1])]
    else:
        dele = False
        lits = [_int_literal(t) for t in step]
    if any(v == 0 for v in lits):
        raise ValueError(f"proof step {_show_step(step)} has a 0 inside")
    if max_var is not None:
        for v in lits:
            if abs(v) > max_var:
                raise _Beyond(f"literal {_brief_int(v)} names a variable beyond the {max_var} "
                              "variables")
    return dele, lits


def _int_literal(value: object) -> int:
    """A literal given as a Python int (bools and other types are not literals)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"proof literal {value!r:.40} is not an integer")
    return int(value)


def _brief_int(v: int) -> str:
    if abs(v).bit_length() <= 200:
        return str(v)
    return f"of about {int(abs(v).bit_length() * 0.30103) + 1} digits"


#: Continuation bits of the longest accepted binary literal code (9 bytes, 63 bits).
_MAX_SHIFT = 56


def parse_binary_drup(data: bytes, clock: Clock | None = None) -> list[tuple[bool, list[int]]]:
    """Decode a binary DRUP/DRAT proof (``a``/``d``, varint literals ``2v + sign``, ``0`` ends).

    This is the format CaDiCaL writes; only a clause's terminator is a zero byte. A literal code
    longer than 9 bytes (a variable above 2^62) is refused: no solver writes one, and decoding
    ever longer runs of continuation bytes would cost time quadratic in their length.
    With a ``clock``, running past its deadline raises :class:`OutOfTime`.

    >>> parse_binary_drup(bytes([97, 2, 5, 0, 100, 2, 0]))
    [(False, [1, -2]), (True, [1])]
    """
    steps: list[tuple[bool, list[int]]] = []
    clock = clock or Clock()
    for chunk in data.split(b"\x00"):
        clock.spend(len(chunk) + 1, "decoding the binary proof")
        if not chunk:
            continue
        head = chunk[0]
        if head not in (97, 100):
            raise ValueError(f"binary proof step starts with byte {head}, not 'a' or 'd'")
        lits: list[int] = []
        value = shift = 0
        for byte in chunk[1:]:
            value |= (byte & 0x7F) << shift
            if byte & 0x80:
                shift += 7
                if shift > _MAX_SHIFT:
                    raise ValueError("binary proof literal code longer than 9 bytes")
                continue
            if value < 2:
                raise ValueError(f"binary proof literal code {value} is not a literal")
            lits.append(-(value >> 1) if value & 1 else value >> 1)
            value = shift = 0
        if shift:
            raise ValueError("binary proof ends inside a literal")
        steps.append((head == 100, lits))
    if data and not data.endswith(b"\x00"):
        raise ValueError("binary proof does not end with a 0 byte")
    return steps


class _Db:
    """Clause database with two watched literals and a persistent root-level assignment.

    Root-level units (from unit clauses and lemmas) stay assigned; each query assigns the
    negated lemma on top, propagates, and undoes back to the root. A deletion of a clause that is
    the reason of a root-level literal is ignored (as drat-trim does), which is always sound.

    Tables are indexed by the literal itself: ``true[lit]`` (a list of ``2 nv + 1`` entries, so
    ``true[-v]`` is the entry ``2 nv + 1 - v``, Python's negative index) says "``lit`` is true",
    so a literal is false when ``true[-lit]``; ``watch[lit]`` and ``reason[lit]`` alike. This
    spares the ``abs()`` and sign tests of a table by variable in the propagation loop.
    Binary clauses are not watched but listed: ``bins[a]`` holds ``(b, clause)`` for each live
    clause ``a b`` (``b`` is implied once ``a`` is false), visited before the long clauses.
    Watch lists hold the clause lists themselves; a deleted clause gets ``0`` (never a literal)
    as its first literal, and its watches are dropped when next visited.
    """

    def __init__(self, num_vars: int, clock: Clock | None = None) -> None:
        self.clock = clock or Clock()
        self.nv = num_vars
        size = 2 * num_vars + 1
        self.true = [False] * size
        self.reason: list[list[int] | None] = [None] * size  # root-level reason, by true literal
        self.watch: list[list[list[int]]] = [[] for _ in range(size)]
        self.bins: list[list[tuple[int, list[int]]]] = [[] for _ in range(size)]
        self.trail: list[int] = []
        self.by_key: dict[tuple[int, ...], list[list[int]]] = {}  # live copies, by literals
        self.root_conflict = False
        self.ignored_deletions = 0

    def _grow(self, lits: Iterable[int]) -> None:
        m = max((abs(v) for v in lits), default=0)
        if m <= self.nv:
            return
        old = self.nv
        true, reason, watch, bins = self.true, self.reason, self.watch, self.bins
        size = 2 * m + 1
        self.true = [False] * size
        self.reason = [None] * size
        self.watch = [[] for _ in range(size)]
        self.bins = [[] for _ in range(size)]
        for v in range(1, old + 1):
            for lit in (v, -v):
                self.true[lit], self.reason[lit] = true[lit], reason[lit]
                self.watch[lit], self.bins[lit] = watch[lit], bins[lit]
        self.nv = m

    def add(self, lits: list[int]) -> None:
        clause = list(dict.fromkeys(lits))  # drop repeated literals, keep order
        s = set(clause)
        if any(-v in s for v in clause):
            return  # a tautology is implied by anything and never propagates
        self._grow(clause)
        if self.root_conflict:
            return
        key = tuple(sorted(clause))
        same = self.by_key.get(key)
        if same:  # a live copy: the database is unchanged, count the copy (for its deletion)
            same.append(same[-1])
            return
        true = self.true
        clause.sort(key=lambda v: true[-v])  # non-false literals first
        self.by_key[key] = [clause]
        if len(clause) == 2:
            self.bins[clause[0]].append((clause[1], clause))
            self.bins[clause[1]].append((clause[0], clause))
        elif len(clause) > 2:
            self.watch[clause[0]].append(clause)
            self.watch[clause[1]].append(clause)
        if not clause or true[-clause[0]]:
            self.root_conflict = True
            return
        if not true[clause[0]] and (len(clause) == 1 or true[-clause[1]]):
            mark = len(self.trail)
            true[clause[0]] = True
            self.reason[clause[0]] = clause
            self.trail.append(clause[0])
            if self._propagate(mark, True):
                self.root_conflict = True

    def delete(self, lits: list[int]) -> bool:
        key = tuple(sorted(dict.fromkeys(lits)))
        copies = self.by_key.get(key)
        if not copies:
            return False
        c = copies[-1]
        if any(self.reason[v] is c and self.true[v] for v in c):
            self.ignored_deletions += 1
            return False
        copies.pop()
        if not copies:  # the last copy of this clause went
            del self.by_key[key]
            if len(c) == 2:
                self.bins[c[0]].remove((c[1], c))
                self.bins[c[1]].remove((c[0], c))
            elif c:
                c[0] = 0  # its watches go when next visited
        return True

    def refutes(self, assume: list[int]) -> bool:
        """True when assigning ``assume`` on top of the root and propagating gives a conflict."""
        if self.root_conflict:
            return True
        self._grow(assume)
        true = self.true
        trail = self.trail
        mark = len(trail)
        try:
            for lit in assume:
                if true[-lit]:
                    return True
                if not true[lit]:
                    true[lit] = True
                    trail.append(lit)
            return self._propagate(mark, False)
        finally:
            for lit in trail[mark:]:
                true[lit] = False
            del trail[mark:]

    def _propagate(self, head: int, root: bool) -> bool:
        true, watch, bins, reason = self.true, self.watch, self.bins, self.reason
        trail = self.trail
        clock = self.clock
        timed = clock.deadline is not None
        while head < len(trail):
            false_lit = -trail[head]
            head += 1
            bl = bins[false_lit]
            wl = watch[false_lit]
            n = len(wl)
            if timed:  # the watch visits are the propagation's work
                clock.spend(len(bl) + n, "propagating")
            for b, bc in bl:
                if true[b]:
                    continue
                if true[-b]:
                    return True
                true[b] = True
                if root:
                    reason[b] = bc
                trail.append(b)
            if not n:
                continue
            i = j = 0  # wl[:j]: the watches kept, compacted in place
            while i < n:
                c = wl[i]
                i += 1
                other = c[0]
                if other == 0:
                    continue  # drop the watch of a deleted clause
                if other == false_lit:
                    other = c[1]
                    c[0] = other
                    c[1] = false_lit
                if true[other]:
                    wl[j] = c  # satisfied by the other watch
                    j += 1
                    continue
                for k in range(2, len(c)):
                    lk = c[k]
                    if not true[-lk]:  # not false: watch it instead
                        c[1] = lk
                        c[k] = false_lit
                        watch[lk].append(c)
                        break
                else:
                    wl[j] = c
                    j += 1
                    if true[-other]:  # a conflict: keep the watches not visited
                        wl[j:j + n - i] = wl[i:n]
                        del wl[j + n - i:]
                        return True
                    true[other] = True  # the clause is unit
                    if root:
                        reason[other] = c
                    trail.append(other)
            del wl[j:]
        return False


def check_refutation(
    clauses: Sequence[Sequence[int]], proof: Iterable[Step], num_vars: int = 0,
    *, max_var: int | None = None, clock: Clock | None = None,
) -> RupResult:
    """Check that ``proof`` (DRUP steps) refutes ``clauses`` by reverse unit propagation.

    With ``max_var`` (a certificate's variable count), a clause or proof literal whose variable
    exceeds it makes the proof invalid at once, before anything is allocated for it; without
    it the variable table grows to the largest literal seen. With a ``clock`` (:class:`Clock`),
    running past its deadline raises :class:`OutOfTime`: the proof is neither accepted nor
    refused.

    >>> cnf = [[1, 2], [-1, 2], [1, -2], [-1, -2]]
    >>> check_refutation(cnf, ["1 0", "0"]).valid
    True
    >>> check_refutation([[1, 2], [-1, 2]], ["0"]).valid
    False
    >>> check_refutation(cnf, ["300000000 0", "0"], max_var=2).reason
    'step 0: literal 300000000 names a variable beyond the 2 variables'
    """
    if max_var is not None:
        if isinstance(max_var, bool) or not isinstance(max_var, int) or max_var < 0:
            raise ValueError(f"max_var must be a non-negative int, got {max_var!r:.40}")
        num_vars = max(num_vars, max_var)
    clock = clock or Clock()
    db = _Db(num_vars, clock)
    for k, c in enumerate(clauses):
        clock.spend(len(c) + 1, "reading the clauses")
        lits = [int(v) for v in c]
        if max_var is not None and any(abs(v) > max_var for v in lits):
            return RupResult(False, 0, 0, f"clause {k} names a variable beyond the {max_var} "
                                          "variables")
        db.add(lits)
    checked = 0
    deletions = 0
    for k, step in enumerate(proof):
        clock.spend(1 + (len(step) if isinstance(step, str) else 1), f"at proof step {k}")
        try:
            dele, lits = _parse_step(step, max_var)
        except ValueError as exc:
            return RupResult(False, checked, deletions, f"step {k}: {exc}")
        if dele:
            db.delete(lits)
            deletions += 1
            continue
        if not db.refutes([-v for v in lits]):
            return RupResult(False, checked, deletions,
                             f"step {k}: lemma {' '.join(map(str, lits))} 0 is not RUP")
        checked += 1
        if not lits:
            return RupResult(True, checked, deletions)
        db.add(lits)
    if db.root_conflict:
        return RupResult(True, checked, deletions)
    return RupResult(False, checked, deletions, "the proof never derives the empty clause")
