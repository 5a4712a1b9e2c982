"""Every Python block and every command line in README.md and docs/*.md runs, so the docs cannot
go stale.

The pages are read with sybil. Per page, in page order and in one fresh temporary directory:

- a ```python block runs in a namespace shared by the page's blocks;
- a ```sh block runs in bash, each command on its own (``\\`` continuations joined), with
  ``muexact`` meaning ``python -m muexact`` and ``python`` this interpreter, both importing this
  checkout; a command must exit 0, or the code its trailing comment states (``# exit 1``);
- a ```console block does the same for its ``$ `` lines, and every other line of the block must
  appear in the command's output (the output the page shows is the output you get).

A block is not run only when the HTML comment right before it says why, with one of the reasons
in :data:`NOT_RUN` (``<!-- not-run: install -->``); such a block is not a skipped test (CI counts
skipped tests as failures), it is simply not an example. :func:`test_every_command_block_is_run`
makes sure no command hides in an unlabelled block.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path

import pytest
from sybil import Document, Example, Region, Sybil
from sybil.evaluators.skip import Skipper
from sybil.parsers.markdown import PythonCodeBlockParser
from sybil.parsers.markdown.codeblock import CodeBlockParser
from sybil.parsers.markdown.lexers import DirectiveInHTMLCommentLexer

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: the only reasons a block may be left out, each for something a test cannot or should not do
NOT_RUN = {
    "install": "creates a virtual environment or installs packages",
    "long benchmark": "a benchmark run of minutes",
    "synopsis": "a command's usage, with placeholders, not a command",
}
#: seconds one command may take (a plan with its picture takes about 3 s on a loaded machine)
COMMAND_TIMEOUT = 120
_EXIT = re.compile(r"#\s*exit (\d+)\b")


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env["MPLBACKEND"] = "Agg"
    return env


_PREAMBLE = 'set -eo pipefail\nmuexact() { "$PY" -m muexact "$@"; }\npython() { "$PY" "$@"; }\n'


def _commands(lines: Iterable[str]) -> Iterator[str]:
    """Join ``\\``-continued lines into whole commands; blank and comment-only lines are dropped."""
    buf = ""
    for line in lines:
        if line.rstrip().endswith("\\"):
            buf += line.rstrip()[:-1] + " "
            continue
        buf += line
        if buf.strip() and not buf.lstrip().startswith("#"):
            yield buf.strip()
        buf = ""
    if buf.strip():
        yield buf.strip()


def _run(command: str, cwd: Path, where: str) -> str:
    """Run one shell command in ``cwd``; check its exit code; return its stdout."""
    match = _EXIT.search(command)
    expected = int(match.group(1)) if match else 0
    done = subprocess.run(
        ["bash", "-c", _PREAMBLE + command], cwd=cwd, env={**_env(), "PY": sys.executable},
        capture_output=True, text=True, timeout=COMMAND_TIMEOUT,
    )
    assert done.returncode == expected, (
        f"{where}: `{command}` exited {done.returncode}, the page says {expected}\n"
        f"stdout:\n{done.stdout[-2000:]}\nstderr:\n{done.stderr[-2000:]}"
    )
    return done.stdout


def _tmp(example: Example) -> Path:
    return Path(example.namespace["__docs_tmp__"])


def _where(example: Example) -> str:
    return f"{Path(example.path).relative_to(ROOT)}, line {example.line}"


def evaluate_sh(example: Example) -> None:
    """Each command of a ```sh block, in the page's temporary directory."""
    for command in _commands(example.parsed.splitlines()):
        _run(command, _tmp(example), _where(example))


def evaluate_console(example: Example) -> None:
    """Each ``$`` command of a ```console block; the lines shown after it must be in its output."""
    steps: list[tuple[list[str], list[str]]] = []
    continued = False
    for line in example.parsed.splitlines():
        if continued or line.startswith("$ "):
            if continued:
                steps[-1][0].append(line)
            else:
                steps.append(([line[2:]], []))
            continued = line.rstrip().endswith("\\")
        elif line.strip():
            assert steps, f"{_where(example)}: output before the first `$` command"
            steps[-1][1].append(line.strip())
    for command_lines, shown in steps:
        (command,) = _commands(command_lines)
        out = {line.strip() for line in _run(command, _tmp(example), _where(example)).splitlines()}
        missing = [line for line in shown if line not in out]
        assert not missing, f"{_where(example)}: `{command}` no longer prints {missing}"


class NotRunParser:
    """``<!-- not-run: REASON -->`` before a block: that block is not an example (not a skip)."""

    def __init__(self) -> None:
        self.lexer = DirectiveInHTMLCommentLexer(directive="not-run", arguments="[^>]*?")
        self.skipper = Skipper("not-run")

    def __call__(self, document: Document) -> Iterable[Region]:
        for lexed in self.lexer(document):
            reason = lexed.lexemes["arguments"].strip()
            if reason not in NOT_RUN:
                raise ValueError(f"{document.path}: not-run reason {reason!r} is not one of "
                                 f"{sorted(NOT_RUN)}")
            # sybil's skip machinery without a reason: the next example is simply not evaluated
            yield Region(lexed.start, lexed.end, ("next", None), self.skipper)


SYBIL = Sybil(parsers=[
    NotRunParser(),
    PythonCodeBlockParser(),
    CodeBlockParser(language="sh", evaluator=evaluate_sh),
    CodeBlockParser(language="console", evaluator=evaluate_console),
], path=str(ROOT))


@pytest.mark.slow
@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_page_runs(page: Path) -> None:
    """Every example of the page, in order, in one fresh directory (files flow between blocks)."""
    document = SYBIL.parse(page)
    examples = list(document)
    old = Path.cwd()
    with tempfile.TemporaryDirectory(prefix="muexact-docs-") as tmp:
        # the pages' commands run from the repository root: pictures go under docs/ (an empty
        # folder here), scripts and data come from benchmarks/ (linked; they write only into
        # their --out folders, and the commands that would name the committed ones are not run)
        (Path(tmp) / "docs").mkdir()
        (Path(tmp) / "benchmarks").symlink_to(ROOT / "benchmarks")
        document.namespace["__docs_tmp__"] = tmp
        os.chdir(tmp)  # python blocks see the same files as the commands
        try:
            for example in examples:
                example.evaluate()
        finally:
            os.chdir(old)


_FENCE = re.compile(r"^```([^\n`]*)\n(.*?)^```", re.M | re.S)
_COMMAND = re.compile(r"^\s*(\$ )?(muexact|python3?|\.venv/bin/\S+|printf|pip)\b", re.M)
_MARK = re.compile(r"<!--\s*not-run:\s*([^>]*?)\s*-->\s*\Z")


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_every_command_block_is_run(page: Path) -> None:
    """A block holding a command or Python is labelled so that it runs, or marked not-run with a
    reason; and a not-run mark sits right before a block."""
    text = page.read_text(encoding="utf-8")
    for match in _FENCE.finditer(text):
        lang, body = match.group(1).strip(), match.group(2)
        line = text.count("\n", 0, match.start()) + 1
        marked = _MARK.search(text[: match.start()])
        if marked:
            assert lang in ("python", "sh", "console"), (
                f"{page.name}, line {line}: a not-run mark before a ```{lang} block, which is "
                "not an example anyway (the mark would swallow the next example)")
            continue
        if lang in ("python", "sh", "console"):
            continue
        assert not _COMMAND.search(body), (
            f"{page.name}, line {line}: a ```{lang} block with a command; label it ```sh, "
            "```console or ```python so that it runs, or mark it <!-- not-run: REASON -->")
    for mark in re.finditer(r"<!--\s*not-run:[^>]*-->", text):
        after = text[mark.end():].lstrip("\n ")
        assert after.startswith("```"), f"{page.name}: a not-run mark not followed by a block"


def test_pages_have_examples() -> None:
    """The collector finds the pages' blocks (a broken parser would make every page pass)."""
    counts = {p.name: len(list(SYBIL.parse(p))) for p in PAGES}
    assert counts["README.md"] >= 4 and counts["planning.md"] >= 4 and counts["sprt.md"] >= 3
    # and a command that fails is reported as failing
    with tempfile.TemporaryDirectory() as tmp, pytest.raises(AssertionError, match="exited 2"):
        _run("muexact check no-such-file.json no-such-file.json", Path(tmp), "self-test")
