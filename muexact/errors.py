"""Exception types of muexact: every rejection of user input is one of these."""

from __future__ import annotations

#: characters that make a name ambiguous in a message although they are printable
_QUOTED = frozenset("'\"\\")


def quote(name: object) -> str:
    """A file name (or any user text) for a one-line message: as it is when plain, else quoted
    with Python's escapes, so a newline, a tab, a quote or a byte that is not UTF-8 (read as a
    lone surrogate) can neither split the message nor hide.

    >>> print(quote("runs.csv"), quote("a\\nb.json"), quote("it's"), quote("x\\udcff"))
    runs.csv 'a\\nb.json' "it's" 'x\\udcff'
    """
    text = str(name)
    if text and text.isprintable() and not _QUOTED.intersection(text):
        return text
    return repr(text)


def one_line(text: str) -> str:
    """``text`` with every character that is not printable (newline, tab, other control
    characters, lone surrogates, line separators) written as its escape: one line, always."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class MuexactError(Exception):
    """Base class of all errors raised by muexact on purpose."""


class InputError(MuexactError, ValueError):
    """Unusable input: names the place (a JSON pointer, parameter or file name) and what is
    wrong, in one line: the place as :func:`quote` shows it, the rest through :func:`one_line`."""

    def __init__(self, where: str, problem: str) -> None:
        self.where = where
        self.problem = problem
        super().__init__(one_line(f"{quote(where)}: {problem}" if where else problem))


class FormatError(InputError):
    """A file that is not valid JSON or carries the wrong format tag."""


class ParameterError(InputError):
    """A bad parameter of a library call (test settings, limits, options)."""


class PathError(MuexactError):
    """A path that is not legal on its problem (used where legality is required)."""
