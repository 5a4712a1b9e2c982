"""The ``muexact`` command's entry point (``python -m muexact`` and the console script).

Ctrl-C is guarded from the first line: while the command line and its modules are imported,
SIGINT ends the process at once with one line on stderr and exit code 130 (nothing is written
before the command runs), instead of a ``KeyboardInterrupt`` traceback from inside an import.
:func:`muexact.cli.main` hands SIGINT back to Python's handler once its own ``try`` is in place.
This module imports only ``atexit``, ``os`` and ``signal``, which the interpreter has built in or
loaded already. After the command, the guard stands again for the interpreter's teardown (exit
130 with one line), and a Ctrl-C in its very last instants is ignored: the command has answered.
"""

import atexit
import os
import signal

#: what Ctrl-C during start-up writes, before exit code 130
MESSAGE = b"muexact: interrupted\n"


def _interrupted_at_start(signum: int, frame: object) -> None:
    os.write(2, MESSAGE)
    os._exit(130)


_interrupted_at_start.muexact_startup_guard = True  # type: ignore[attr-defined]


def _guard() -> None:
    """Put the guard in place, unless SIGINT is ignored (a background job: it stays ignored) or
    handled by anyone but Python's default."""
    try:  # only the main thread may set handlers
        if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            signal.signal(signal.SIGINT, _interrupted_at_start)
    except ValueError:  # pragma: no cover - off the main thread
        pass


def _ignore_in_the_last_teardown() -> None:
    """The last exit handler (registered first): after it Python restores the default SIGINT
    action, which would end a finished command by the signal; a Ctrl-C this late is ignored
    instead, and the command's own exit code stands."""
    try:
        if signal.getsignal(signal.SIGINT) in (_interrupted_at_start, signal.default_int_handler):
            signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # pragma: no cover - off the main thread
        pass


atexit.register(_ignore_in_the_last_teardown)
_guard()


def main() -> int:
    """Run the command line (:func:`muexact.cli.main`) on ``sys.argv``.

    The guard is put back once the command has ended (returned, or exited as ``--help`` does),
    for the interpreter's teardown: a Ctrl-C there is exit 130 with one line too, not death by
    SIGINT or a traceback from an exit handler.
    """
    from muexact.cli import main as run

    try:
        return run()
    finally:
        _guard()


if __name__ == "__main__":
    raise SystemExit(main())
