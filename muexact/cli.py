"""The ``muexact`` command: a thin dispatcher over subcommand modules in ``muexact.commands``.

Each subcommand lives in its own module exposing ``HELP`` (one line), ``add_arguments(parser)``
and ``run(args) -> int``. Modules are imported only when listed here, and must import heavy
libraries inside ``run`` so that ``muexact --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from muexact import __version__
from muexact.errors import MuexactError

#: subcommand name -> module under muexact.commands (keep alphabetical within groups)
SUBCOMMANDS: dict[str, str] = {
    "demo": "demo",
    "check": "check",
    "solve": "solve",
    "reduce": "reduce",
    "decode": "decode",
    "render": "render",
    "oc": "oc",
    "plan": "plan",
    "certify": "certify",
}


class _Parser(argparse.ArgumentParser):
    """Argument parser whose usage errors are one line and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"muexact: error: {message}\n")
        raise SystemExit(2)


def _available() -> dict[str, object]:
    mods = {}
    for name, modname in SUBCOMMANDS.items():
        try:
            mods[name] = importlib.import_module(f"muexact.commands.{modname}")
        except ModuleNotFoundError as exc:  # a subcommand not built yet is simply not offered
            if exc.name != f"muexact.commands.{modname}":
                raise
    return mods


def build_parser() -> argparse.ArgumentParser:
    """Build the full argument parser (one subparser per available subcommand)."""
    parser = _Parser(
        prog="muexact",
        description="Exact and sampling-based path planning under mixed obstacle uncertainty.",
    )
    parser.add_argument("--version", action="version", version=f"muexact {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, mod in _available().items():
        p = sub.add_parser(name, help=mod.HELP, description=mod.HELP)  # type: ignore[attr-defined]
        mod.add_arguments(p)  # type: ignore[attr-defined]
        p.set_defaults(_run=mod.run)  # type: ignore[attr-defined]
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: parse, dispatch, and turn our errors into one line and exit code 2."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    try:
        return int(args._run(args))
    except MuexactError as exc:
        sys.stderr.write(f"muexact {args.command}: error: {exc}\n")
        return 2
    except MemoryError:  # an input too large for this machine is still bad input, not a crash
        sys.stderr.write(f"muexact {args.command}: error: out of memory (input or option too "
                         "large)\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("muexact: interrupted\n")
        return 130
    except BrokenPipeError:
        return 1


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
