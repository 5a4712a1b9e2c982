"""Exception types of muexact: every rejection of user input is one of these."""

from __future__ import annotations


class MuexactError(Exception):
    """Base class of all errors raised by muexact on purpose."""


class InputError(MuexactError, ValueError):
    """Unusable input: names the place (a JSON pointer or parameter name) and what is wrong."""

    def __init__(self, where: str, problem: str) -> None:
        self.where = where
        self.problem = problem
        super().__init__(f"{where}: {problem}" if where else problem)


class FormatError(InputError):
    """A file that is not valid JSON or carries the wrong format tag."""


class ParameterError(InputError):
    """A bad parameter of a library call (test settings, limits, options)."""


class PathError(MuexactError):
    """A path that is not legal on its problem (used where legality is required)."""
