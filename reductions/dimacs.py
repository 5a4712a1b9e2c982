"""CNF formulas and a DIMACS reader that accepts what real files contain.

Accepted: ``c`` comment lines (anywhere), a ``p cnf VARS CLAUSES`` header with any spacing,
clauses split across lines or several on one line, and the SATLIB ``%`` trailer (everything
from a line starting with ``%`` on is ignored). A clause count that differs from the header (more,
or fewer as in a truncated file) and a last clause without its terminating ``0`` are warnings
(kept in :attr:`CNF.warnings`); a literal beyond the declared variable count, a non-integer token,
a bad header or a header declaring more than :data:`MAX_VARIABLES` variables or
:data:`MAX_CLAUSES` clauses (checked before any clause is read) is an
:class:`~muexact.errors.InputError` naming the line.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from muexact import jsonio, rationals
from muexact.errors import InputError

#: Largest DIMACS file accepted, in bytes.
MAX_DIMACS_BYTES = 256 * 1024 * 1024

#: Most variables a formula may declare (the reductions' limit: docs/reduction.md, "Limits").
MAX_VARIABLES = 10_000

#: Most clauses a formula may declare or hold (the same).
MAX_CLAUSES = 20_000

Clause = tuple[int, ...]


@dataclass(frozen=True)
class CNF:
    """A CNF formula over variables ``1..num_vars``; a clause is a tuple of nonzero literals.

    ``warnings`` holds what the reader tolerated (e.g. a clause count differing from the header);
    it does not take part in equality.

    >>> CNF(3, ((1, -2, -3), (-1, -2, 3))).num_clauses
    2
    """

    num_vars: int
    clauses: tuple[Clause, ...]
    warnings: tuple[str, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        n = self.num_vars
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise InputError("num_vars", f"must be a non-negative integer, got {jsonio.show(n)}")
        clauses = tuple(tuple(c) for c in self.clauses)
        for k, c in enumerate(clauses):
            for lit in c:
                if isinstance(lit, bool) or not isinstance(lit, int) or lit == 0:
                    raise InputError(f"clauses/{k}",
                                     f"literal {jsonio.show(lit)} is not a nonzero integer")
                if abs(lit) > n:
                    raise InputError(
                        f"clauses/{k}", f"literal {jsonio.brief(lit)} is beyond the "
                        f"{jsonio.brief(n)} declared variables"
                    )
        object.__setattr__(self, "clauses", clauses)
        object.__setattr__(self, "warnings", tuple(self.warnings))

    @property
    def num_clauses(self) -> int:
        """Number of clauses (repeated clauses count each time)."""
        return len(self.clauses)

    @classmethod
    def from_clauses(cls, clauses: Iterable[Sequence[int]], num_vars: int | None = None) -> CNF:
        """A formula from literal lists; ``num_vars`` defaults to the largest variable used.

        >>> CNF.from_clauses([[1, -2], [2]]).num_vars
        2
        """
        cl = tuple(tuple(c) for c in clauses)
        if num_vars is None:
            num_vars = max((abs(x) for c in cl for x in c if isinstance(x, int)), default=0)
        return cls(num_vars, cl)

    def satisfied_by(self, values: Sequence[bool]) -> bool:
        """True when ``values[v - 1]`` (the value of variable ``v``) makes every clause true."""
        return self.first_falsified(values) is None

    def first_falsified(self, values: Sequence[bool]) -> int | None:
        """Index of the first clause that ``values`` leaves false, or None if it is a model."""
        for k, c in enumerate(self.clauses):
            if not any(values[abs(x) - 1] == (x > 0) for x in c):
                return k
        return None

    def to_dimacs(self) -> str:
        """The formula as DIMACS text (header plus one clause per line).

        >>> print(CNF(2, ((1, -2),)).to_dimacs(), end="")
        p cnf 2 1
        1 -2 0
        """
        lines = [f"p cnf {self.num_vars} {len(self.clauses)}"]
        lines.extend(" ".join(str(x) for x in c) + (" 0" if c else "0") for c in self.clauses)
        return "\n".join(lines) + "\n"


def _int_token(tok: str, where: str, what: str) -> int:
    try:
        return rationals.parse_integer(tok, max_digits=30)
    except ValueError:
        raise InputError(where, f"{what} {jsonio.brief(tok)} is not an integer") from None


def check_size(num_vars: int, num_clauses: int, where: str, *, declared: bool = False,
               max_variables: int = MAX_VARIABLES, max_clauses: int = MAX_CLAUSES) -> None:
    """Refuse a formula above the limits in one line, before any work is done on it."""
    says = "the header declares" if declared else "the formula has"
    if num_vars > max_variables:
        raise InputError(where, f"{says} {jsonio.brief(num_vars)} variables, above the limit "
                                f"of {max_variables} (docs/reduction.md)")
    if num_clauses > max_clauses:
        raise InputError(where, f"{says} {jsonio.brief(num_clauses)} clauses, above the limit "
                                f"of {max_clauses} (docs/reduction.md)")


def parse_dimacs(text: str, source: str = "") -> CNF:
    """Parse DIMACS CNF text; ``source`` (a file name) prefixes the ``where`` of errors.

    >>> f = parse_dimacs("c example\\np cnf 3  2 \\n1 -2\\n -3 0 -1 -2 3 0\\n%\\n0\\n")
    >>> f.clauses
    ((1, -2, -3), (-1, -2, 3))
    """
    prefix = f"{source}: " if source else ""
    header: tuple[int, int] | None = None
    header_line = 0
    clauses: list[Clause] = []
    current: list[int] = []
    warnings: list[str] = []
    current_line = 0
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line[0] == "c":
            continue
        if line[0] == "%":
            break
        where = f"{prefix}line {lineno}"
        if line[0] == "p":
            parts = line.split()
            if header is not None:
                raise InputError(where, f"a second header (the first is on line {header_line})")
            if len(parts) != 4 or parts[0] != "p" or parts[1] != "cnf":
                raise InputError(where, f"bad header {jsonio.brief(line)}: expected "
                                        "'p cnf VARIABLES CLAUSES'")
            nv = _int_token(parts[2], where, "header variable count")
            nc = _int_token(parts[3], where, "header clause count")
            if nv < 0 or nc < 0:
                raise InputError(where, f"bad header {jsonio.brief(line)}: counts must be "
                                        "non-negative")
            check_size(nv, nc, where, declared=True)  # before a single clause is read
            header = (nv, nc)
            header_line = lineno
            continue
        if header is None:
            raise InputError(where, "clause data before the 'p cnf VARIABLES CLAUSES' header")
        nv = header[0]
        for tok in line.split():
            lit = _int_token(tok, where, "token")
            if lit == 0:
                clauses.append(tuple(current))
                current = []
                if len(clauses) > MAX_CLAUSES:
                    check_size(nv, len(clauses), where)
                continue
            if abs(lit) > nv:
                raise InputError(where, f"literal {jsonio.brief(lit)} is beyond the "
                                        f"{jsonio.brief(nv)} declared variables")
            if not current:
                current_line = lineno
            current.append(lit)
    if header is None:
        raise InputError(f"{prefix}line 1" if prefix else "header",
                         "no 'p cnf VARIABLES CLAUSES' header")
    if current:
        warnings.append(f"{prefix}line {current_line}: the last clause is not terminated by 0 "
                        "(accepted as a clause)")
        clauses.append(tuple(current))
    if len(clauses) != header[1]:  # the contract: a warning, never an error
        hint = " (truncated?)" if len(clauses) < header[1] else ""
        warnings.append(f"{prefix}line {header_line}: the header declares "
                        f"{jsonio.brief(header[1])} clauses, "
                        f"the file holds {len(clauses)}{hint}")
    return CNF(header[0], tuple(clauses), tuple(warnings))


def load_dimacs(path: str | os.PathLike[str]) -> CNF:
    """Read a DIMACS CNF file; errors are one line naming the file and the line.

    >>> load_dimacs("no/such.cnf")
    Traceback (most recent call last):
    muexact.errors.InputError: no/such.cnf: no such file
    """
    text = jsonio.read_text(path, limit=MAX_DIMACS_BYTES)
    return parse_dimacs(text, source=str(path))
