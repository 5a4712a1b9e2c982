"""Calling a planner under test: a Python function or any program, one run at a time.

A run ends in one of :data:`muexact.names.RUN_OUTCOMES`: ``path`` (a returned path, legal or
not), ``none`` (no path found), ``infeasible`` (a claim that no path exists) or ``failed`` (an
exception, a crash, a time-out, an unreadable solution; the reason is kept). A planner's fault is
never the oracle's crash.
"""

from __future__ import annotations

import numbers
import os
import re
import shlex
import signal
import subprocess
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from muexact.errors import MuexactError, ParameterError
from muexact.exact.grid import GridProblem
from muexact.exact.gridio import dump_grid
from muexact.exact.solution import Solution, load_solution
from muexact.loader import load_function
from muexact.names import RUN_OUTCOMES
from muexact.planning.scenes.posesio import PosesFile, parse_poses, read_poses
from muexact.planning.scenes.scene import Scene
from muexact.planning.scenes.sceneio import dump_scene
from muexact.rationals import fraction_to_str

#: the planner function's signature: ``plan(problem, p_max, seed) -> path or None`` (a
#: problem is a ``GridProblem``, or a ``Scene`` whose path is a list of ``[x, y, theta]``)
PlanFunction = Callable[[Any, Fraction, int], Any]
#: default seconds of one command run
DEFAULT_TIMEOUT = 60.0
#: the placeholders of a ``--command`` template
PLACEHOLDERS = ("instance", "p_max", "seed", "solution")


@dataclass(frozen=True)
class RunOutcome:
    """What one planner run returned: ``outcome``, the path (as given), a reason, seconds, and
    the path's motion model when its answer named one (a muexact-poses/1 ``"motion"``)."""

    outcome: str
    path: Any = None
    reason: str | None = None
    seconds: float = 0.0
    motion: str | None = None

    def __post_init__(self) -> None:
        if self.outcome not in RUN_OUTCOMES:
            raise ParameterError("outcome", f"must be one of {', '.join(RUN_OUTCOMES)}; got "
                                            f"{self.outcome!r}")


#: a classified answer: outcome, path, reason, motion model (None: the default, unicycle)
Answer = tuple[str, Any, str | None, str | None]


def _of_value(value: Any) -> Answer:
    """Classify a planner function's return value; a :class:`PosesFile` or a dict with
    ``"poses"`` (a muexact-poses/1 document, its ``"motion"`` kept) is read as a command's."""
    if value is None:
        return "none", None, None, None
    if isinstance(value, PosesFile):
        return _of_poses(value)
    if isinstance(value, dict) and "poses" in value:
        try:
            return _of_poses(parse_poses(value))
        except MuexactError as exc:
            return "failed", None, f"unreadable poses document: {exc}", None
    if isinstance(value, Solution):
        if value.status == "infeasible":
            return "infeasible", None, None, None
        if value.status == "feasible":
            if value.path is None:
                return "failed", None, "a feasible solution without a path", None
            return "path", [list(a) for a in value.path], None, None
        return "none", None, None, None
    return "path", _normalised(value), None, None


def _of_poses(doc: PosesFile) -> Answer:
    """Classify a ``muexact-poses/1`` answer: no poses (``"solved": false``) is no path."""
    if doc.solved is False or not doc.poses:
        if doc.poses:
            return "failed", None, '"solved": false with poses', None
        return "none", None, None, None
    return "path", [list(p) for p in doc.poses], None, doc.motion


def _normalised(path: Any) -> Any:
    """A path of integer-like cells (numpy integers, tuples, a numpy array) as lists of ints;
    anything else is passed on unchanged for the replay to reject with its reason."""
    try:
        cells = list(path)
        if all(len(a) == 2 and all(isinstance(v, numbers.Integral) and not isinstance(v, bool)
                                   for v in a) for a in cells):
            return [[int(a[0]), int(a[1])] for a in cells]
    except TypeError:
        pass
    return path


def call_function(plan: PlanFunction, problem: GridProblem | Scene, p_max: Fraction,
                  seed: int) -> RunOutcome:
    """Run ``plan(problem, p_max, seed)``; an exception is a failed run with its message."""
    t0 = time.perf_counter()
    try:
        value = plan(problem, p_max, seed)
    except Exception as exc:  # any fault of the planner is reported, not raised
        return RunOutcome("failed", None, f"raised {type(exc).__name__}: {exc}",
                          time.perf_counter() - t0)
    outcome, path, reason, motion = _of_value(value)
    return RunOutcome(outcome, path, reason, time.perf_counter() - t0, motion)


def load_planner(spec: str) -> PlanFunction:
    """``MODULE:FUNC`` or ``FILE.py:FUNC`` -> the function (InputError naming ``--planner``);
    imported as ``python -m`` and pytest do (see :func:`muexact.loader.load_function`)."""
    return load_function(spec, "--planner")


@dataclass(frozen=True)
class CommandPlanner:
    """A planner that is a program: ``template`` is a shell command line with ``{instance}``,
    ``{p_max}``, ``{seed}`` and ``{solution}`` replaced (shell-quoted) per run; other braces are
    left alone, an unknown ``{name}`` is refused. On a grid the instance is a muexact-grid/1
    file answered by a solution document; on a scene a muexact-scene/1 file answered by a
    muexact-poses/1 file (``"solved": false`` and no poses when no path was found; its
    ``"motion"``, kept in the outcome, says how the poses are joined)."""

    template: str
    timeout: float = DEFAULT_TIMEOUT

    def __post_init__(self) -> None:
        if not isinstance(self.template, str) or not self.template.strip():
            raise ParameterError("--command", "the command line is empty")
        for name in re.findall(r"\{([A-Za-z_]\w*)\}", self.template):
            if name not in PLACEHOLDERS:
                raise ParameterError("--command", f"unknown placeholder {{{name}}}; use "
                                     + ", ".join("{" + k + "}" for k in PLACEHOLDERS))
        if not self.timeout > 0:
            raise ParameterError("--timeout", f"must be positive seconds, got {self.timeout}")

    def run(self, problem: GridProblem | Scene, p_max: Fraction, seed: int) -> RunOutcome:
        """One run in the caller's working directory, so relative paths in the command line
        work; the instance and solution files (absolute paths) live in a fresh temporary folder
        (removed afterwards)."""
        with tempfile.TemporaryDirectory(prefix="muexact-oracle-") as tmp:
            inst = Path(tmp).resolve() / "instance.json"
            sol = Path(tmp).resolve() / "solution.json"
            scene = isinstance(problem, Scene)
            if isinstance(problem, Scene):  # continuous: muexact-scene/1, answered by poses
                dump_scene(problem, inst)
            else:
                dump_grid(problem, inst)
            values = {"instance": shlex.quote(str(inst)),
                      "p_max": shlex.quote(fraction_to_str(p_max)),
                      "seed": str(int(seed)), "solution": shlex.quote(str(sol))}
            cmd = re.sub(r"\{(instance|p_max|seed|solution)\}",
                         lambda m: values[m.group(1)], self.template)
            t0 = time.perf_counter()
            proc = subprocess.Popen(cmd, shell=True, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.PIPE, start_new_session=True)
            try:
                _, err = proc.communicate(timeout=self.timeout)
            except subprocess.TimeoutExpired:
                tail = stderr_tail(_kill(proc))
                why = f"; stderr: {tail}" if tail else ""
                return RunOutcome("failed", None, f"timed out after {self.timeout:g} s{why}",
                                  time.perf_counter() - t0)
            seconds = time.perf_counter() - t0
            tail = stderr_tail(err)
            why = f"; stderr: {tail}" if tail else ""
            if proc.returncode != 0:
                return RunOutcome("failed", None, f"exit code {proc.returncode}{why}", seconds)
            try:
                if scene:
                    outcome, path, reason, motion = _of_poses(read_poses(sol))
                else:
                    outcome, path, reason, motion = _of_value(load_solution(sol))
            except (MuexactError, OSError) as exc:
                return RunOutcome("failed", None, f"unreadable solution: {exc}{why}", seconds)
            return RunOutcome(outcome, path, reason, seconds, motion)


#: lines of a failed command's standard error kept in its reason, and characters per line
STDERR_LINES = 5
STDERR_WIDTH = 200


def stderr_tail(err: bytes) -> str:
    """The last :data:`STDERR_LINES` non-blank lines of ``err``, each cut at
    :data:`STDERR_WIDTH` characters, joined by `` | `` (one line, for the report)."""
    lines = [x.strip() for x in err.decode("utf-8", "replace").splitlines() if x.strip()]
    return " | ".join(x[:STDERR_WIDTH] for x in lines[-STDERR_LINES:])


def _kill(proc: subprocess.Popen[bytes]) -> bytes:
    """Stop a timed-out run and everything it started (its own session); its stderr so far."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    return proc.communicate()[1] or b""


def invoke(plan: Any, problem: GridProblem | Scene, p_max: Fraction, seed: int) -> RunOutcome:
    """One run of a function or a :class:`CommandPlanner`."""
    if isinstance(plan, CommandPlanner):
        return plan.run(problem, p_max, seed)
    return call_function(plan, problem, p_max, seed)


__all__ = ["CommandPlanner", "DEFAULT_TIMEOUT", "RunOutcome", "STDERR_LINES", "STDERR_WIDTH",
           "call_function", "invoke", "load_planner", "stderr_tail"]
