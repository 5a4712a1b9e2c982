"""Designs kept on disk: a designed test is computed once per parameters, then read back.

Designing a test (:func:`muexact.sequential.design`, :func:`~muexact.sequential.pool.
design_for_pool`) costs seconds, and every ``muexact plan --test designed`` process needs one.
:func:`cached` keeps each result as a small JSON file under ``<cache>/designs/``, where
``<cache>`` is ``$MUEXACT_CACHE_DIR``, else ``$XDG_CACHE_HOME/muexact`` or ``~/.cache/muexact``
(the folder of the kernels' ahead-of-time build). A file is keyed by the parameters and by a
digest of the code that designs (:func:`code_digest`: this package's sources, Python's and
numpy's versions), and carries a checksum of its payload; a file that is missing, corrupt,
stale or for other parameters is recomputed silently. Files are written atomically (a complete
file renamed into place), and two processes missing the same design at once take turns under a
lock (``filelock``), so the second reads what the first wrote. An unwritable cache only costs
the recomputation. ``MUEXACT_DESIGN_CACHE=0`` turns the disk off (every design is computed).

The library is quiet; after :func:`enable` (the command line's ``plan``, ``oc`` and ``bench``)
a design computed here says so in one line on stderr, before the work.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, TextIO, TypeVar

from muexact.cachedir import CACHE_ENV, cache_dir

__all__ = ["cached", "cache_dir", "code_digest", "enable", "computed", "FORMAT", "ENV",
           "CACHE_ENV", "MESSAGE"]

T = TypeVar("T")

#: the cache files' format name
FORMAT = "muexact-design-cache/1"
#: ``MUEXACT_DESIGN_CACHE=0``: never read or write the disk
ENV = "MUEXACT_DESIGN_CACHE"
#: the one line a computed design writes after :func:`enable`
MESSAGE = ("muexact: designing the sequential test once for these parameters (seconds; later "
           "runs read it from the cache)...\n")

_enabled = False
_told = False
_digest: str | None = None
#: designs computed by :func:`cached` in this process, per kind (tests read it)
computed: dict[str, int] = {}


def enable(on: bool = True) -> None:
    """Let a design computed here write :data:`MESSAGE` on stderr (once per process)."""
    global _enabled, _told
    _enabled = on
    _told = False


def code_digest() -> str:
    """A digest of what a design depends on: the sources of this package and of
    ``muexact.names``, Python's version and numpy's (the search's float arithmetic)."""
    global _digest
    if _digest is None:
        import numpy

        h = hashlib.sha256()
        here = Path(__file__).resolve().parent
        for path in sorted(here.glob("*.py")) + [here.parent / "names.py"]:
            h.update(path.name.encode())
            try:
                h.update(path.read_bytes())
            except OSError:  # no sources beside the bytecode: the version must do
                h.update(b"?")
        for part in (sys.version, numpy.__version__):
            h.update(part.encode())
        _digest = h.hexdigest()[:24]
    return _digest


def _checksum(payload: Any) -> str:
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


def _path(kind: str, key: dict[str, Any]) -> Path:
    name = hashlib.sha256(json.dumps([kind, key, code_digest()], sort_keys=True).encode())
    return cache_dir() / "designs" / f"{kind}-{name.hexdigest()[:32]}.json"


def _load(path: Path, kind: str, key: dict[str, Any], decode: Callable[[Any], T]) -> T | None:
    """The decoded payload of ``path`` if it is a sound file for ``kind``, ``key`` and this code."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        if (doc.get("format") != FORMAT or doc.get("kind") != kind or doc.get("key") != key
                or doc.get("code") != code_digest()
                or doc.get("checksum") != _checksum(doc.get("payload"))):
            return None
        return decode(doc["payload"])
    except Exception:  # unreadable, corrupt or foreign: recompute, silently
        return None


def _write(path: Path, kind: str, key: dict[str, Any], payload: Any) -> None:
    doc = {"format": FORMAT, "kind": kind, "key": key, "code": code_digest(),
           "checksum": _checksum(payload), "payload": payload}
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".json")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(doc, f, sort_keys=True)
        os.replace(tmp, path)
        tmp = None
    except OSError:  # a read-only or full cache: the design is still returned
        pass
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


def _notice(stream: TextIO | None = None) -> None:
    global _told
    if _enabled and not _told:
        out = sys.stderr if stream is None else stream
        out.write(MESSAGE)
        out.flush()
        _told = True


def cached(kind: str, key: dict[str, Any], compute: Callable[[], T],
           encode: Callable[[T], Any], decode: Callable[[Any], T], *, notice: bool = True) -> T:
    """``compute()``, or its result read back from the disk cache (see the module's docstring).

    ``key`` (JSON: strings, numbers, lists) names the parameters completely; ``encode`` turns a
    result into JSON and ``decode`` back, so that ``decode(encode(r))`` equals ``r`` field for
    field. An exception of ``compute`` propagates and nothing is written. ``notice=False``: a
    computation that says nothing itself (its own costly parts are cached designs that do).
    """
    if os.environ.get(ENV, "1").strip() == "0":
        return _compute(kind, compute, notice)
    path = _path(kind, key)
    found = _load(path, kind, key, decode)
    if found is not None:
        return found
    lock = _lock(path)  # held, or None: compute without it
    try:
        if lock is not None:
            found = _load(path, kind, key, decode)  # written while this process waited
            if found is not None:
                return found
        return _store(path, kind, key, _compute(kind, compute, notice), encode)
    finally:
        if lock is not None:
            lock.release()


def _compute(kind: str, compute: Callable[[], T], notice: bool) -> T:
    if notice:
        _notice()
    computed[kind] = computed.get(kind, 0) + 1
    return compute()


def _store(path: Path, kind: str, key: dict[str, Any], result: T,
           encode: Callable[[T], Any]) -> T:
    _write(path, kind, key, encode(result))
    return result


def _lock(path: Path) -> Any:
    """The lock beside ``path``, acquired (None when the folder cannot hold one)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        from filelock import FileLock

        lock = FileLock(str(path) + ".lock", timeout=600)
        lock.acquire()
    except Exception:  # read-only folder, no locking, a long wait: only
        return None  # duplicated work
    return lock
