"""The ``muexact`` command's entry point (``python -m muexact`` and the console script).

Ctrl-C is guarded from the first line: while the command line and its modules are imported,
SIGINT ends the process at once with one line on stderr and exit code 130 (nothing is written
before the command runs), instead of a ``KeyboardInterrupt`` traceback from inside an import.
:func:`muexact.cli.main` hands SIGINT back to Python's handler once its own ``try`` is in place.
This module imports only ``os`` and ``signal``, which the interpreter has loaded already.
"""

import os
import signal

#: what Ctrl-C during start-up writes, before exit code 130
MESSAGE = b"muexact: interrupted\n"


def _interrupted_at_start(signum: int, frame: object) -> None:
    os.write(2, MESSAGE)
    os._exit(130)


_interrupted_at_start.muexact_startup_guard = True  # type: ignore[attr-defined]

try:  # only the main thread may set handlers; SIGINT ignored (a background job) stays ignored
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _interrupted_at_start)
except ValueError:  # pragma: no cover - imported off the main thread
    pass


def main() -> int:
    """Run the command line (:func:`muexact.cli.main`) on ``sys.argv``.

    The guard is put back once the command has returned, for the interpreter's teardown: a
    Ctrl-C there is exit 130 with one line too, not death by SIGINT or a traceback from an
    exit handler (only the teardown's last instants, after Python restores the default
    handler, stay unguarded).
    """
    from muexact.cli import main as run

    code = run()
    try:  # as at the start: a SIGINT the process ignores (a background job) stays ignored
        if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            signal.signal(signal.SIGINT, _interrupted_at_start)
    except ValueError:  # pragma: no cover - called off the main thread
        pass
    return code


if __name__ == "__main__":
    raise SystemExit(main())
