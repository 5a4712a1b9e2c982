"""muexact.files: inputs must be regular files; outputs are atomic for regular files, follow
symbolic links, write into devices and FIFOs, and never replace a special file.

Devices are reached through symbolic links made in the test's own directory, so that a writer
that wrongly renamed over its target would replace the link, never the machine's /dev entries.
"""

from __future__ import annotations

import os
import socket
import stat
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from muexact import files, jsonio
from muexact.errors import FormatError, InputError

ROOT = Path(__file__).resolve().parent.parent
LIMIT = 1000


def within(seconds: float, fn: Callable[[], Any]) -> Any:
    """``fn()``'s result, or a test failure if it is still running after ``seconds`` (a hang)."""
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["value"] = fn()
        except BaseException as exc:  # handed to the test thread
            box["error"] = exc

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), f"still running after {seconds} s"
    if "error" in box:
        raise box["error"]
    return box["value"]


def no_temporaries(d: Path) -> None:
    assert [p.name for p in d.iterdir() if p.name.endswith(".tmp")] == []


# --- inputs -------------------------------------------------------------------------------------

def test_reads_regular_files_and_links_to_them(tmp_path: Path) -> None:
    f = tmp_path / "a.txt"
    f.write_bytes(b"one\r\ntwo\rthree\n")
    assert files.read_text(f, LIMIT) == "one\ntwo\nthree\n"  # newlines as Path.read_text reads
    (tmp_path / "link").symlink_to(f)
    assert files.read_text(tmp_path / "link", LIMIT) == "one\ntwo\nthree\n"
    assert files.read_bytes(f, LIMIT) == b"one\r\ntwo\rthree\n"


@pytest.mark.parametrize("make, words", [
    (lambda p: os.mkfifo(p), "is not a regular file (a FIFO)"),
    (lambda p: p.symlink_to("/dev/zero"), "is not a regular file (a character device)"),
    (lambda p: p.mkdir(), "is a directory, not a file"),
])
def test_special_inputs_are_refused_at_once(tmp_path: Path, make: Callable[[Path], None],
                                            words: str) -> None:
    p = tmp_path / "in"
    make(p)
    with pytest.raises(InputError, match=r"in: " + words.replace("(", r"\(").replace(")", r"\)")):
        within(10, lambda: files.read_text(p, LIMIT))


def test_socket_input_is_refused(tmp_path: Path) -> None:
    with socket.socket(socket.AF_UNIX) as s:
        s.bind(str(tmp_path / "s"))
        with pytest.raises(InputError, match="is not a regular file .a socket."):
            files.read_text(tmp_path / "s", LIMIT)


def test_missing_huge_and_binary_inputs(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="no such file"):
        files.read_text(tmp_path / "none", LIMIT)
    big = tmp_path / "big"
    big.write_bytes(b"x" * (LIMIT + 1))
    with pytest.raises(FormatError, match=f"file is {LIMIT + 1} bytes, above the limit"):
        files.read_text(big, LIMIT)
    (tmp_path / "bin").write_bytes(b"\xff\xfe")
    with pytest.raises(FormatError, match="is not UTF-8 text"):
        files.read_text(tmp_path / "bin", LIMIT)
    with pytest.raises(InputError, match="Not a directory"):
        files.read_text(big / "x", LIMIT)


# --- regular outputs ----------------------------------------------------------------------------

def test_regular_output_is_atomic_and_keeps_its_mode(tmp_path: Path) -> None:
    out = tmp_path / "out.json"
    files.write_text(out, "new ✓\n")
    assert out.read_text(encoding="utf-8") == "new ✓\n"
    out.chmod(0o640)
    ino = out.stat().st_ino
    files.write_text(out, "newer\n")
    assert out.read_text() == "newer\n"
    assert out.stat().st_ino != ino  # replaced by rename, not rewritten in place
    assert stat.S_IMODE(out.stat().st_mode) == 0o640
    no_temporaries(tmp_path)


@pytest.mark.parametrize("error", [ValueError("drawing failed"), KeyboardInterrupt()])
def test_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path: Path,
                                                                 error: BaseException) -> None:
    out = tmp_path / "out.svg"
    out.write_text("old")
    with pytest.raises(type(error)):
        with files.open_output(out) as f:
            f.write(b"half")
            raise error
    assert out.read_text() == "old"
    no_temporaries(tmp_path)


def test_symlink_output_writes_its_target_and_stays_a_link(tmp_path: Path) -> None:
    real = tmp_path / "real.json"
    real.write_text("old")
    real.chmod(0o600)
    link = tmp_path / "link.json"
    link.symlink_to("real.json")
    jsonio.write_text(link, "new\n")
    assert link.is_symlink() and os.readlink(link) == "real.json"
    assert real.read_text() == "new\n" and stat.S_IMODE(real.stat().st_mode) == 0o600
    dangling = tmp_path / "dangling.json"
    dangling.symlink_to("created.json")
    jsonio.write_text(dangling, "made\n")
    assert dangling.is_symlink() and (tmp_path / "created.json").read_text() == "made\n"
    no_temporaries(tmp_path)


def test_inputs_are_protected_through_links(tmp_path: Path) -> None:
    inp = tmp_path / "in.json"
    inp.write_text("keep")
    (tmp_path / "sym.json").symlink_to(inp)
    (tmp_path / "hard.json").hardlink_to(inp)
    for out in ("in.json", "sym.json", "hard.json"):
        with pytest.raises(InputError, match="refusing to overwrite an input file"):
            jsonio.write_text(tmp_path / out, "lost", protect=[inp])
        with pytest.raises(InputError, match="refusing to overwrite an input file"):
            jsonio.check_output(tmp_path / out, protect=[inp])
    assert inp.read_text() == "keep"


@pytest.mark.parametrize("name, words", [
    ("none/x.json", "directory .*none does not exist"),
    ("file/x.json", "file is not a directory"),
    ("dir", "is a directory"),
    ("loop", "Too many levels of symbolic links"),
    ("sock", "is a socket; refusing to write into it"),
    ("fifo", "is a FIFO with no reader"),
])
def test_outputs_refused_before_any_work(tmp_path: Path, name: str, words: str) -> None:
    (tmp_path / "file").write_text("keep")
    (tmp_path / "dir").mkdir()
    (tmp_path / "loop").symlink_to("loop")
    os.mkfifo(tmp_path / "fifo")
    with socket.socket(socket.AF_UNIX) as s:
        s.bind(str(tmp_path / "sock"))
        with pytest.raises(InputError, match=words):
            within(10, lambda: jsonio.check_output(tmp_path / name))
        with pytest.raises(InputError, match=words):
            within(10, lambda: jsonio.write_text(tmp_path / name, "x"))
        assert (tmp_path / "sock").is_socket()
    assert (tmp_path / "fifo").is_fifo() and (tmp_path / "loop").is_symlink()
    assert (tmp_path / "file").read_text() == "keep"
    no_temporaries(tmp_path)


# --- special outputs ----------------------------------------------------------------------------

@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/null and /dev/full")
def test_devices_are_written_into_not_replaced(tmp_path: Path) -> None:
    null, full = tmp_path / "null", tmp_path / "full"
    null.symlink_to("/dev/null")
    full.symlink_to("/dev/full")
    jsonio.check_output(null)
    jsonio.write_text(null, "gone\n")
    with files.open_output(null) as f:
        f.write(b"picture")
    with pytest.raises(InputError, match="full: No space left on device"):
        jsonio.write_text(full, "x" * 100_000)
    for link, dev in ((null, "/dev/null"), (full, "/dev/full")):
        assert link.is_symlink() and os.readlink(link) == dev
        assert stat.S_ISCHR(os.stat(dev).st_mode)
    no_temporaries(tmp_path)


def _read_fifo_when_ready(fifo: Path,
                          check: Callable[[], None]) -> tuple[threading.Thread, dict[str, bytes]]:
    """Start a reader of ``fifo``; call ``check`` (it opens the FIFO) until the reader is there."""
    got: dict[str, bytes] = {}

    def reader() -> None:
        with open(fifo, "rb") as f:
            got["data"] = f.read()

    t = threading.Thread(target=reader, daemon=True)
    t.start()
    deadline = time.monotonic() + 10
    while True:
        try:
            check()
            return t, got
        except InputError as exc:
            assert "no reader" in str(exc)
            assert time.monotonic() < deadline, "the reader never came"
            time.sleep(0.01)


def test_fifo_with_a_reader_gets_all_the_data(tmp_path: Path) -> None:
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    text = "".join(f"line {i}\n" for i in range(20_000))  # more than a pipe's buffer
    # check first (as commands do, before their work), write later: the reader must not see
    # the end of the data between the two
    t, got = _read_fifo_when_ready(fifo, lambda: jsonio.check_output(fifo))
    time.sleep(0.05)
    jsonio.write_text(fifo, text)
    t.join(10)
    assert not t.is_alive() and got["data"] == text.encode()
    assert fifo.is_fifo()
    t, got = _read_fifo_when_ready(fifo, lambda: jsonio.write_text(fifo, "direct\n"))
    t.join(10)
    assert got["data"] == b"direct\n" and fifo.is_fifo()


def test_dev_stdout_writes_where_the_shell_pointed_it(tmp_path: Path) -> None:
    code = ("import sys; from muexact import files; print('a'); "
            "files.write_text(sys.argv[1], 'b\\n'); print('c')")
    out = tmp_path / "log.txt"
    out.write_text("kept\n")
    for name in ("/dev/stdout", "/dev/fd/1", "/proc/self/fd/1"):
        if not os.path.exists(name):
            continue
        with open(out, "ab") as f:  # ``>> log.txt``: appended, in order, nothing lost
            r = subprocess.run([sys.executable, "-c", code, name], cwd=ROOT, stdout=f,
                               timeout=60)
        assert r.returncode == 0
        r = subprocess.run([sys.executable, "-c", code, name], cwd=ROOT, capture_output=True,
                           timeout=60)  # a pipe
        assert r.returncode == 0 and r.stdout == b"a\nb\nc\n", r.stderr
    assert out.read_text().startswith("kept\na\nb\nc\n")
