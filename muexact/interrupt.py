"""Ctrl-C as a request, not an exception: long work stops cleanly where it chooses to look.

A ``KeyboardInterrupt`` raised at an arbitrary bytecode can land inside a compiled kernel's call
(numba's dispatcher then reports ``SystemError``), inside an import, or while a C extension owns
the process (pysat's solvers); the result is a traceback and a half-written file. Inside
:func:`deferred`, SIGINT only records a request and calls the registered stop callbacks (a SAT
solver's ``interrupt``); the work polls :func:`requested` at safe points, returns its best answer
so far marked as interrupted, and the command line writes it and exits 130.

Outside :func:`deferred` Ctrl-C behaves as usual (``KeyboardInterrupt``). Only the main thread
can own signal handlers; elsewhere :func:`deferred` is a no-op and :func:`requested` stays False.

>>> with deferred():
...     requested()
False
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["deferred", "requested", "on_request", "request", "clear"]

_requested = False
_depth = 0
_callbacks: list[Callable[[], Any]] = []


def requested() -> bool:
    """True once Ctrl-C was pressed inside the current :func:`deferred` region."""
    return _requested


def request() -> None:
    """Record a stop request as SIGINT would (for tests and for a caller's own stop button)."""
    global _requested
    _requested = True
    for cb in list(_callbacks):
        try:
            cb()
        except Exception:  # a stop callback must never turn a request into a crash
            pass


def clear() -> None:
    """Forget a recorded request (the command line does this before each run)."""
    global _requested
    _requested = False


def _handler(signum: int, frame: Any) -> None:
    request()


@contextmanager
def on_request(callback: Callable[[], Any]) -> Iterator[None]:
    """Call ``callback`` (from the main thread's signal handler) when a stop is requested."""
    _callbacks.append(callback)
    try:
        if _requested:
            callback()
        yield
    finally:
        _callbacks.remove(callback)


@contextmanager
def deferred() -> Iterator[None]:
    """A region in which SIGINT sets :func:`requested` instead of raising ``KeyboardInterrupt``.

    Nested regions share one handler. Entering the outermost region forgets any earlier request;
    on leaving it the previous handler is restored, and a request made inside stays recorded (the
    caller decides what it means) until :func:`clear` or the next region.
    """
    global _depth
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGINT) if _depth == 0 else None
    if _depth == 0:
        clear()  # a request from an earlier region must not stop this one at once
        signal.signal(signal.SIGINT, _handler)
    _depth += 1
    try:
        yield
    finally:
        _depth -= 1
        if _depth == 0:
            signal.signal(signal.SIGINT, previous if previous is not None else
                          signal.default_int_handler)
