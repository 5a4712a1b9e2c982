"""The ``muexact`` command: a thin dispatcher over subcommand modules in ``muexact.commands``.

Each subcommand lives in its own module exposing ``HELP`` (one line), ``add_arguments(parser)``
and ``run(args) -> int``. Modules are imported only when listed here, and must import heavy
libraries inside ``run`` so that ``muexact --help`` stays fast.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import io
import os
import signal
import sys
from collections.abc import Sequence
from types import ModuleType
from typing import TYPE_CHECKING, NoReturn

if TYPE_CHECKING:
    from _typeshed import SupportsWrite

from muexact import __version__, interrupt
from muexact.errors import MuexactError

#: subcommand name -> module under muexact.commands (keep alphabetical within groups)
SUBCOMMANDS: dict[str, str] = {
    "demo": "demo",
    "check": "check",
    "solve": "solve",
    "reduce": "reduce",
    "decode": "decode",
    "witness": "witness",
    "render": "render",
    "explain": "explain",
    "oc": "oc",
    "plan": "plan",
    "certify": "certify",
    "bench": "bench",
    "suite": "suite",
    "oracle": "oracle",
    "warmup": "warmup",
}


class _Parser(argparse.ArgumentParser):
    """Argument parser whose usage errors are one line and exit code 2."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"muexact: error: {message}\n")
        raise SystemExit(2)

    def _print_message(self, message: str, file: SupportsWrite[str] | None = None) -> None:
        # argparse ignores a failed write of --help or --version; let main report it
        if message:
            (file or sys.stderr).write(message)


def _available(only: str | None = None) -> dict[str, ModuleType]:
    """The command modules (all, or just ``only`` when it names one): each is small, its heavy
    imports live in its ``run``."""
    names = [only] if only in SUBCOMMANDS else list(SUBCOMMANDS)
    mods: dict[str, ModuleType] = {}
    for name in names:
        modname = SUBCOMMANDS[name]
        try:
            mods[name] = importlib.import_module(f"muexact.commands.{modname}")
        except ModuleNotFoundError as exc:  # a subcommand not built yet is simply not offered
            if exc.name != f"muexact.commands.{modname}":
                raise
    return mods


def command_named(argv: Sequence[str]) -> str | None:
    """The subcommand ``argv`` runs: its first word that is not an option (the top level has
    only ``--help`` and ``--version``, which take no value), or None.

    >>> command_named(["--version"]), command_named(["check", "g.json", "s.json"])
    (None, 'check')
    """
    for word in argv:
        if word == "--":
            continue
        if not word.startswith("-"):
            return word
    return None


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """Build the argument parser: one subparser per available subcommand, with its arguments.

    With ``command`` (the subcommand about to run, :func:`command_named`), only that command's
    module is imported and only its arguments are registered; the other names stay choices
    without help, so an unknown name is still refused with the list. ``muexact --help`` (no
    command) imports every command module, which is cheap: their heavy imports are in ``run``.
    """
    parser = _Parser(
        prog="muexact",
        description="Exact and sampling-based path planning under mixed obstacle uncertainty.",
    )
    parser.add_argument("--version", action="version", version=f"muexact {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    only = command if command in SUBCOMMANDS else None
    mods = _available(only)
    for name in SUBCOMMANDS:
        mod = mods.get(name)
        if mod is None:
            if only is not None:  # another command: a name argparse knows, nothing more
                sub.add_parser(name)
            continue
        p = sub.add_parser(name, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


#: commands whose process ends without the interpreter's teardown (see :func:`main`)
FAST_EXIT = frozenset({"plan", "certify", "warmup"})


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: parse, dispatch, and turn our errors into one line and exit code 2.

    Standard output is flushed before returning, so a failed write to it (``> /dev/full``: exit 2
    with one line; a closed pipe: exit 1, silently) is reported here and not as a traceback at
    interpreter exit. Run as the process (``argv`` None, the real streams), a command of
    :data:`FAST_EXIT` ends it here with ``os._exit`` once both streams are flushed: its outputs
    are written and closed by then, and the interpreter's teardown of numba and LLVM is skipped
    (what it cost is measured in docs/planning.md, "Speed"). Run as the process, a command that
    loaded the kernels with numba's JIT starts their ahead-of-time build in the background,
    once (:func:`muexact.planning.native.aot.make_build_later`).
    """
    command = ["muexact"]
    code = _main(argv, command)
    if (argv is None and "muexact.planning.native.kernels" in sys.modules
            and command[0] != "muexact warmup"):
        # a run that used numba's JIT: build ahead of time, once
        from muexact.planning.native import aot

        aot.make_build_later()
    if (argv is None and command[0].removeprefix("muexact ") in FAST_EXIT
            and sys.stdout is sys.__stdout__ and sys.stderr is sys.__stderr__
            and sys.stdout is not None and sys.stderr is not None):
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        except (OSError, ValueError):  # let the normal exit report or ignore it
            return code
        os._exit(code)
    return code


def _main(argv: Sequence[str] | None, command: list[str]) -> int:
    _tolerant_stdout()
    try:
        try:
            _end_startup_guard()
            return _dispatch(argv, command)
        except KeyboardInterrupt:  # while the command modules were imported or arguments parsed
            sys.stderr.write("muexact: interrupted\n")
            return 130
        finally:
            sys.stdout.flush()
    except BrokenPipeError:  # the reader left (``| head``): exit 1, silently, as before
        _discard_stdout()
        return 1
    except OSError as exc:
        if not _stdout_failed(exc):
            raise
        _discard_stdout()
        sys.stderr.write(f"{command[0]}: error: cannot write to standard output "
                         f"({exc.strerror or exc})\n")
        return 2


def _end_startup_guard() -> None:
    """Give SIGINT back to Python's handler (``KeyboardInterrupt``, caught in :func:`_main`) when
    the entry point's start-up guard (:mod:`muexact.__main__`) still holds it."""
    try:
        if getattr(signal.getsignal(signal.SIGINT), "muexact_startup_guard", False):
            signal.signal(signal.SIGINT, signal.default_int_handler)
    except ValueError:  # pragma: no cover - not the main thread
        pass


def _dispatch(argv: Sequence[str] | None, command: list[str]) -> int:
    words = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(command_named(words))
    args = parser.parse_args(words)
    if not getattr(args, "_run", None):
        names = ", ".join(SUBCOMMANDS)
        sys.stderr.write(f"muexact: error: a command is required (one of {names}; "
                         "muexact --help tells more)\n")
        return 2
    command[0] = f"muexact {args.command}"
    interrupt.clear()  # a request left by an earlier in-process run must not stop this one
    try:
        return int(args._run(args))
    except MuexactError as exc:
        sys.stderr.write(f"{command[0]}: error: {exc}\n")
        return 2
    except MemoryError:  # an input too large for this machine is still bad input, not a crash
        sys.stderr.write(f"{command[0]}: error: out of memory (input or option too large)\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("muexact: interrupted\n")
        return 130


def _tolerant_stdout() -> None:
    """Let the real stdout show what it cannot encode (a file name with a byte that is not
    UTF-8) as an escape, as stderr does, instead of failing the command after its work."""
    if sys.stdout is None:  # started with descriptor 1 closed: the output is not wanted
        sys.stdout = open(os.devnull, "w")  # lives as long as the process
    out = sys.stdout
    if out is sys.__stdout__ and isinstance(out, io.TextIOWrapper) and out.errors == "strict":
        out.reconfigure(errors="backslashreplace")


#: what a failed write to a full, closed or broken stream raises (file errors of the commands
#: themselves are InputErrors that name the file)
_WRITE_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EIO, errno.EBADF, errno.EPIPE}


def _stdout_failed(exc: OSError) -> bool:
    """Whether ``exc`` was a failed write to standard output rather than a fault of ours."""
    if exc.filename is None and exc.errno in _WRITE_ERRNOS:
        return True
    try:  # what could not be written is still buffered: it fails again
        sys.stdout.flush()
    except OSError:
        return True
    return False


def _discard_stdout() -> None:
    """Point the real stdout at the null device, so the flush at interpreter exit succeeds
    instead of printing "Exception ignored" and changing the exit code."""
    if sys.stdout is not sys.__stdout__ or sys.stdout is None:  # a replaced stream (tests), or
        return  # none at all (pythonw): leave descriptors alone
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
