"""Reading input files and writing output files so that no command hangs, or loses a user's file.

Inputs must be regular files: a FIFO, a device such as ``/dev/zero`` or a socket would block or
never end, so they are refused with one line before anything is read from them.

Outputs are written according to what the path names (symbolic links followed):

* a regular file, or a name not taken yet: atomically, through a temporary file beside it that is
  renamed over it, so a failure leaves the old file whole and no temporary file behind; the old
  file's permission bits are kept;
* a symbolic link: the file it points to is written (atomically, beside that file; created if
  missing) and the link stays a link;
* ``/dev/stdout``, ``/dev/stderr``, ``/dev/fd/N``: written through that descriptor, so that the
  shell's ``> file``, ``>> file`` or ``| cmd`` holds, in order with what the command prints;
* a character device (``/dev/null``, ``/dev/stdout`` on a terminal or pipe, ``/dev/full``) or a FIFO
  with a reader: written into directly, never replaced; a FIFO without a reader is refused at once
  instead of waiting for one;
* a directory, a block device or a socket: refused.

Every refusal and every failed write is an :class:`~muexact.errors.InputError` naming the path.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import secrets
import stat
import sys
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import BinaryIO

from muexact.errors import FormatError, InputError, quote

PathLike = str | os.PathLike[str]

_O_NONBLOCK = getattr(os, "O_NONBLOCK", 0)
_O_CLOEXEC = getattr(os, "O_CLOEXEC", 0)

#: FIFOs opened by :func:`check_output` (device, inode) -> descriptor, kept open for the writer:
#: closing a FIFO's only writer would tell its reader that the data has ended.
_HELD_FIFOS: dict[tuple[int, int], int] = {}


def _kind(mode: int) -> str:
    """What a non-regular file is, for messages."""
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a file"


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


# --- inputs -------------------------------------------------------------------------------------

def read_bytes(path: PathLike, limit: int) -> bytes:
    """The bytes of the regular file ``path`` (at most ``limit``); one-line InputErrors otherwise.

    The file's type is checked with ``stat`` before it is opened, and again on the open descriptor
    (opened non-blocking, so a FIFO swapped in between cannot block either).
    """
    name = os.fspath(path)
    try:
        st = os.stat(name)
        _check_input(name, st, limit)
        fd = os.open(name, os.O_RDONLY | _O_NONBLOCK | _O_CLOEXEC)
        with os.fdopen(fd, "rb") as f:
            _check_input(name, os.fstat(f.fileno()), limit)
            data = f.read(limit + 1)
    except FileNotFoundError:
        raise InputError(name, "no such file") from None
    except IsADirectoryError:
        raise InputError(name, "is a directory, not a file") from None
    except OSError as exc:
        raise InputError(name, _reason(exc)) from None
    if len(data) > limit:  # the file grew after the size check
        raise FormatError(name, f"file is above the limit of {limit} bytes")
    return data


def _check_input(name: str, st: os.stat_result, limit: int) -> None:
    if stat.S_ISDIR(st.st_mode):
        raise InputError(name, "is a directory, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise InputError(name, f"is not a regular file ({_kind(st.st_mode)})")
    if st.st_size > limit:
        raise FormatError(name, f"file is {st.st_size} bytes, above the limit of {limit}")


def read_text(path: PathLike, limit: int) -> str:
    """The UTF-8 text of the regular file ``path``, ``\\r\\n`` and ``\\r`` read as ``\\n``.

    >>> read_text("/dev/zero", 100)
    Traceback (most recent call last):
    muexact.errors.InputError: /dev/zero: is not a regular file (a character device)
    """
    data = read_bytes(path, limit)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise FormatError(os.fspath(path), "is not UTF-8 text") from None
    return text.replace("\r\n", "\n").replace("\r", "\n") if "\r" in text else text


# --- outputs ------------------------------------------------------------------------------------

@dataclass(frozen=True)
class _Target:
    """Where an output goes: ``path`` to write and how (``"atomic"``: a regular file or a new name,
    through a renamed temporary file; ``"direct"``: a device or FIFO, opened and written into;
    ``"descriptor"``: ``/dev/stdout`` and the like, written through descriptor ``fd``); ``st`` of
    the existing file."""

    path: str
    how: str
    st: os.stat_result | None
    fd: int = -1


#: ``/dev/stdout``, ``/dev/fd/3``, ``/proc/self/fd/3``: names of this process's own descriptors
_DESCRIPTOR = re.compile(r"/(?:dev|proc/self)/fd/(\d+)")
_STD_NAMES = {"/dev/stdout": 1, "/dev/stderr": 2}


def _same_file(a: PathLike, b: PathLike) -> bool:
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):
        return False


def _descriptor(name: str) -> int | None:
    if name in _STD_NAMES:
        return _STD_NAMES[name]
    m = _DESCRIPTOR.fullmatch(name)
    return int(m.group(1)) if m else None


def _target(name: str) -> _Target:
    """Classify the output ``name``; InputError for what cannot or must not be written."""
    fd = _descriptor(name)
    if fd is not None:
        # write where the shell pointed the descriptor (``> file``, ``>> file``, ``| cmd``)
        # rather than reopening or replacing what it names
        try:
            st_fd = os.fstat(fd)
        except OSError as exc:
            raise InputError(name, _reason(exc)) from None
        if stat.S_ISDIR(st_fd.st_mode):
            raise InputError(name, "is a directory")
        return _Target(name, "descriptor", st_fd, fd)
    try:
        st: os.stat_result | None = os.stat(name)
    except (FileNotFoundError, NotADirectoryError):
        st = None
    except OSError as exc:  # a loop of symbolic links, no permission to look
        raise InputError(name, _reason(exc)) from None
    real = os.path.realpath(name) if os.path.islink(name) else name
    if st is None:  # a new file (or a dangling link: its target is created)
        parent = os.path.dirname(real) or "."
        if not os.path.isdir(parent):
            shown = os.path.dirname(name) if real == name else parent
            if os.path.exists(parent):
                raise InputError(name, f"{quote(shown)} is not a directory")
            raise InputError(name, f"directory {quote(shown)} does not exist")
        return _Target(real, "atomic", None)
    mode = st.st_mode
    if stat.S_ISREG(mode):
        if real != name and not _same_file(real, name):
            # a link that does not resolve to a path (a /proc link to a deleted file): write into it
            return _Target(name, "direct", st)
        return _Target(real, "atomic", st)
    if stat.S_ISDIR(mode):
        raise InputError(name, "is a directory")
    if stat.S_ISCHR(mode) or stat.S_ISFIFO(mode):
        return _Target(name, "direct", st)
    raise InputError(name, f"is {_kind(mode)}; refusing to write into it")


def _open_direct(name: str, st: os.stat_result) -> int:
    """A blocking write descriptor on a device or FIFO, opened without waiting for a reader."""
    fifo = stat.S_ISFIFO(st.st_mode)
    fd = _HELD_FIFOS.pop((st.st_dev, st.st_ino), None) if fifo else None
    if fd is None:
        flags = os.O_WRONLY | _O_NONBLOCK | _O_CLOEXEC
        if stat.S_ISREG(st.st_mode):
            flags |= os.O_TRUNC
        try:
            fd = os.open(name, flags)
        except OSError as exc:
            if exc.errno == errno.ENXIO and fifo:
                raise InputError(name, "is a FIFO with no reader") from None
            raise InputError(name, _reason(exc)) from None
    os.set_blocking(fd, True)
    return fd


def _checked(path: PathLike, protect: Iterable[PathLike]) -> _Target:
    name = os.fspath(path)
    real = os.path.realpath(name)
    for q in protect:
        if os.path.realpath(q) == real or _same_file(name, q):  # also a hard link to an input
            raise InputError(name, "refusing to overwrite an input file")
    return _target(name)


def check_output(path: PathLike, protect: Iterable[PathLike] = ()) -> None:
    """Raise InputError unless ``path`` can be written without touching a ``protect`` file.

    Catches before any work what the writer would refuse: an input file (also through a hard or
    symbolic link), a directory, a missing directory, a block device, a socket, a FIFO without a
    reader. A FIFO that has a reader is kept open for the writer, so the reader does not see the
    end of its data before the data.
    """
    t = _checked(path, protect)
    if t.how == "direct" and t.st is not None and stat.S_ISFIFO(t.st.st_mode):
        key = (t.st.st_dev, t.st.st_ino)
        if key not in _HELD_FIFOS:
            _HELD_FIFOS[key] = _open_direct(t.path, t.st)


def _create_temp(dest: str) -> tuple[int, str]:
    """A new temporary file beside ``dest`` (created exclusively, never through a link)."""
    folder, base = os.path.split(dest)
    for _ in range(100):
        tmp = os.path.join(folder, f".{base[:120]}.{os.getpid()}-{secrets.token_hex(4)}.tmp")
        try:
            return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _O_CLOEXEC, 0o666), tmp
        except FileExistsError:
            continue
    raise InputError(dest, "cannot create a temporary file beside it")


@contextlib.contextmanager
def open_output(path: PathLike, protect: Iterable[PathLike] = ()) -> Iterator[BinaryIO]:
    """A binary file to write ``path`` through, as the module docstring describes.

    A regular file is replaced only when the ``with`` block ends without an exception; on any
    exception (Ctrl-C included) the temporary file is removed and the old file stays. An OSError
    while writing becomes an InputError naming ``path``.
    """
    name = os.fspath(path)
    t = _checked(name, protect)
    if t.how != "atomic":
        assert t.st is not None
        if t.how == "descriptor":
            _flush_streams_on(t.fd)
            fd = os.dup(t.fd)
        else:
            fd = _open_direct(t.path, t.st)
        try:
            with os.fdopen(fd, "wb") as f:
                yield f
        except OSError as exc:
            raise InputError(name, _reason(exc)) from None
        return
    try:
        fd, tmp = _create_temp(t.path)
    except OSError as exc:
        raise InputError(name, _reason(exc)) from None
    try:
        with os.fdopen(fd, "wb") as f:
            if t.st is not None:
                os.fchmod(f.fileno(), stat.S_IMODE(t.st.st_mode))
            yield f
        os.replace(tmp, t.path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise InputError(name, _reason(exc)) from None
        raise


def _flush_streams_on(fd: int) -> None:
    """Flush Python's own stdout/stderr if they write to ``fd``, so that output stays in order."""
    for stream in (sys.stdout, sys.stderr):
        try:
            if stream is not None and stream.fileno() == fd:
                stream.flush()
        except (AttributeError, OSError, ValueError):  # a replaced stream without a descriptor
            pass


# --- folders ------------------------------------------------------------------------------------

def input_folder(path: PathLike) -> str:
    """``path`` if it names an existing folder, else a one-line InputError (a name too long for
    the file system, a loop of links, no permission: never an OSError)."""
    name = os.fspath(path)
    try:
        st = os.stat(name)
    except (FileNotFoundError, NotADirectoryError):
        raise InputError(name, "no such folder") from None
    except OSError as exc:
        raise InputError(name, _reason(exc)) from None
    if not stat.S_ISDIR(st.st_mode):
        raise InputError(name, "is not a folder")
    return name


def output_folder(path: PathLike, command: str, *, force: bool | None = False,
                  own: str | None = None) -> str:
    """Make ``path`` the output folder of ``command``, by the one rule of every output folder.

    The folder is used when it is missing (created, with its parents) or empty; with ``force``
    also when it holds files (the command's files of the same names are replaced, the others left
    alone); a resumable folder (one holding the file ``own``: a sweep's manifest, which its
    caller compares) is its caller's to judge. Anything else is refused in one line before any
    work: a non-empty folder, a file, a name the file system refuses (too long, a loop of links,
    no permission). ``force`` None: the command has no ``--force`` (the message does not offer it).
    """
    name = os.fspath(path)
    try:
        st: os.stat_result | None = os.stat(name)
    except (FileNotFoundError, NotADirectoryError):
        st = None
    except OSError as exc:
        raise InputError(name, _reason(exc)) from None
    if st is not None and not stat.S_ISDIR(st.st_mode):
        raise InputError(name, "exists and is not a directory")
    if st is not None:
        try:
            entries = [e for e in os.listdir(name) if e != FOLDER_LOCK]  # a lock is not content
        except OSError as exc:
            raise InputError(name, _reason(exc)) from None
        resumable = own is not None and own in entries
        if entries and not resumable and not force:
            hint = ("use another folder" if force is None
                    else "use --force to write its files into it, or another folder")
            raise InputError(name, f"the folder is not empty; muexact {command} refuses to write "
                                   f"into it ({hint})")
        return name
    try:
        os.makedirs(name)
    except FileExistsError:  # made meanwhile by someone else: judge it as it is now
        return output_folder(name, command, force=force, own=own)  # pragma: no cover
    except OSError as exc:
        raise InputError(name, f"cannot create the directory ({_reason(exc)})") from None
    return name


#: the lock file of a folder held by :func:`held_folder`
FOLDER_LOCK = ".muexact-lock"

#: folders this process holds (real path -> depth), so that a nested hold does not wait for itself
_HELD: dict[str, int] = {}


@contextlib.contextmanager
def held_folder(path: PathLike, command: str) -> Iterator[None]:
    """Hold the existing folder ``path`` for ``command`` until the block ends, however it ends.

    A second process asking for the folder meanwhile is refused at once with one InputError
    instead of writing into it beside the first (the lock is ``filelock``'s on
    :data:`FOLDER_LOCK`; the operating system releases it when a process dies, even by
    ``kill -9``). Holding it again inside the block, in the same process, is allowed.
    """
    from filelock import FileLock, Timeout

    name = os.fspath(path)
    key = os.path.realpath(name)
    if key in _HELD:
        _HELD[key] += 1
        try:
            yield
        finally:
            _HELD[key] -= 1
        return
    lock = FileLock(os.path.join(name, FOLDER_LOCK), timeout=0, is_singleton=False)
    try:
        lock.acquire()
    except Timeout:
        raise InputError(name, f"is in use by another muexact {command} (it holds "
                               f"{FOLDER_LOCK}); wait for it to end, or use another folder"
                         ) from None
    except OSError as exc:
        raise InputError(name, f"cannot lock the folder ({_reason(exc)})") from None
    _HELD[key] = 1
    try:
        yield
    finally:
        del _HELD[key]
        lock.release()


def write_bytes(path: PathLike, data: bytes, protect: Iterable[PathLike] = ()) -> None:
    """Write ``data`` to ``path`` (see :func:`open_output`), refusing to touch ``protect`` files."""
    with open_output(path, protect) as f:
        f.write(data)


def write_text(path: PathLike, text: str, protect: Iterable[PathLike] = ()) -> None:
    """Write ``text`` as UTF-8 to ``path`` (see :func:`open_output`)."""
    write_bytes(path, text.encode("utf-8"), protect)
