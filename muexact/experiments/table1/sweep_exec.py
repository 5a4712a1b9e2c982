"""Running a sweep's plans: in this process, on local worker processes, or on a Dask cluster.

:func:`run_sweep` keeps a small window of plans in flight, appends each finished plan's row to
``runs.csv`` at once (one writer: this process) and shows plans done, plans per second and the
time left. Ctrl-C (inside :func:`muexact.interrupt.deferred`, as the command runs it) stops
submitting, lets the plans in flight finish or drops them, and returns with ``interrupted`` set;
the files hold whole rows only. Workers ignore SIGINT (the parent decides) and load the compiled
kernels once each before their first plan (:func:`~muexact.experiments.table1.sweep.warm_up`).
"""

from __future__ import annotations

import contextlib
import os
import signal
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from muexact import errors, files, interrupt
from muexact.errors import InputError, ParameterError
from muexact.experiments.table1.sweep import (
    PlanSpec,
    SweepSpec,
    prepare,
    prepare_folder,
    run_plan,
    warm_up,
)

__all__ = ["SweepOutcome", "run_sweep", "runs_path"]


@dataclass(frozen=True)
class SweepOutcome:
    """What a call of :func:`run_sweep` did: plans there before, run now, still missing."""

    before: int
    ran: int
    missing: int
    wall_s: float
    interrupted: bool


def _worker_init(planners: tuple[str, ...], mode: str) -> None:
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    except ValueError:  # not the main thread (a Dask worker running it on another thread)
        pass
    warm_up(planners, mode)


def _task(spec: PlanSpec) -> dict[str, str] | None:
    """:func:`run_plan` in a worker: our errors travel back as plain fields (their two-argument
    constructors do not survive pickling) and are raised again by :func:`_row`."""
    try:
        return run_plan(spec)
    except InputError as exc:
        return {"__error__": type(exc).__name__, "where": exc.where, "problem": exc.problem}


def _row(result: dict[str, str] | None) -> dict[str, str] | None:
    if result is not None and "__error__" in result:
        cls = getattr(errors, result["__error__"], InputError)
        raise cls(result["where"], result["problem"])
    return result


def _outcome(future: Any) -> dict[str, str] | None:
    """A finished future's row; ``None`` when Ctrl-C broke it (a worker hit while starting)."""
    try:
        return _row(future.result())
    except InputError:
        raise
    except Exception:
        if interrupt.requested():
            return None
        raise


def _in_process(plans: list[PlanSpec], workers: int, spec: SweepSpec,
                session: Any) -> Iterator[dict[str, str]]:
    warm_up(spec.planners, spec.mode)
    for p in plans:
        if interrupt.requested():
            return
        row = run_plan(p)
        if row is None:  # stopped by Ctrl-C inside the plan: not a finished plan
            return
        yield row


def _local(plans: list[PlanSpec], workers: int, spec: SweepSpec,
           session: Any) -> Iterator[dict[str, str]]:
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait

    ctx = multiprocessing.get_context("spawn")  # no inherited threads or signal state
    ex = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_worker_init,
                             initargs=(spec.planners, spec.mode))
    todo = iter(plans)
    running: set[Future[dict[str, str] | None]] = set()
    try:
        while True:
            while not interrupt.requested() and len(running) < 2 * workers:
                nxt = next(todo, None)
                if nxt is None:
                    break
                running.add(ex.submit(_task, nxt))
            if not running:
                return
            finished, running = wait(running, timeout=0.2, return_when=FIRST_COMPLETED)
            for f in finished:
                row = _outcome(f)
                if row is not None:
                    yield row
            if interrupt.requested():
                for f in running:
                    f.cancel()
                for f in running:  # let the plans already started finish: nothing lost
                    if not f.cancelled():
                        row = _outcome(f)
                        if row is not None:
                            yield row
                return
    finally:
        ex.shutdown(wait=True, cancel_futures=True)


def _connect(workers: int, scheduler: str | None) -> tuple[Any, Any]:
    """A Dask client on ``scheduler`` (or on a new LocalCluster) and the cluster it owns."""
    try:
        import logging

        from distributed import Client, LocalCluster
    except ImportError:
        raise ParameterError("--executor", "dask needs dask.distributed (pip install "
                                           "'muexact[sweep]')") from None
    cluster = None
    try:
        if scheduler is None:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=logging.ERROR)
            return Client(cluster), cluster
        return Client(scheduler, timeout="10s"), None
    except (OSError, TimeoutError) as exc:
        if cluster is not None:
            cluster.close()
        raise ParameterError("--scheduler", f"cannot reach {scheduler or 'a LocalCluster'}: "
                                            f"{exc}") from None


def _dask(plans: list[PlanSpec], workers: int, spec: SweepSpec,
          session: Any) -> Iterator[dict[str, str]]:
    from distributed import as_completed

    client = session[0]
    client.run(_worker_init, spec.planners, spec.mode)
    window = 2 * max(1, len(client.scheduler_info()["workers"]))
    todo = iter(plans)
    first = [client.submit(_task, p, pure=False) for p in _take(todo, window)]
    pending = as_completed(first)
    for f in pending:
        row = _outcome(f)  # None also when Ctrl-C reached the workers and they went away
        if row is not None:
            yield row
        if interrupt.requested():
            for g in first:
                g.cancel()
            return
        nxt = next(todo, None)
        if nxt is not None:
            g = client.submit(_task, nxt, pure=False)
            first.append(g)
            pending.add(g)
        first = [g for g in first if not g.done()]


def _take(it: Iterator[PlanSpec], n: int) -> list[PlanSpec]:
    out = []
    for _ in range(n):
        nxt = next(it, None)
        if nxt is None:
            break
        out.append(nxt)
    return out


Runner = Callable[[list[PlanSpec], int, SweepSpec, Any], Iterable[dict[str, str]]]
_EXECUTORS: dict[str, Runner] = {"local": _local, "dask": _dask}


#: most worker processes of a sweep (more would exhaust the system's semaphores and processes)
MAX_WORKERS = 1024


def run_sweep(spec: SweepSpec, out: str | os.PathLike[str], *, workers: int = 1,
              executor: str = "local", scheduler: str | None = None,
              progress: bool = True,
              hold: contextlib.ExitStack | None = None) -> SweepOutcome:
    """Run what is missing of ``spec`` in folder ``out`` (see the module's docstring).

    The folder is held (:func:`muexact.files.held_folder`) for the run, so a second sweep into
    it is refused in one line; given ``hold``, the caller's stack keeps it held after the return
    (``bench table1`` writes its tables under it).

    ``workers`` 1 with the local executor runs the plans in this process; more starts that many
    worker processes. With ``executor="dask"`` the plans go to the cluster at ``scheduler`` (a
    ``LocalCluster`` of ``workers`` processes when ``None``).
    """
    if executor not in _EXECUTORS:
        raise ParameterError("--executor", f"unknown executor {executor!r}; choose from "
                                           f"{', '.join(_EXECUTORS)}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError("--workers", f"must be a positive integer, got {workers!r}")
    if workers > MAX_WORKERS:
        raise ParameterError("--workers", f"{workers} is above the limit of {MAX_WORKERS}")
    if scheduler is not None and executor != "dask":
        raise ParameterError("--scheduler", "needs --executor dask")
    # a scheduler named by the user is reached before anything is written (a bad address is
    # bad input); a LocalCluster is started only when there is something to run
    if executor == "dask":
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise ParameterError("--executor", "dask needs dask.distributed (pip install "
                                               "'muexact[sweep]')") from None
    session = _connect(workers, scheduler) if executor == "dask" and scheduler else None
    t0 = time.perf_counter()
    ran = 0
    bar = None
    runs = None
    mine = contextlib.ExitStack()
    try:
        # the folder is held for the run: a second sweep into it is refused, not interleaved
        prepare_folder(spec, out)
        (mine if hold is None else hold).enter_context(files.held_folder(out, "bench table1"))
        runs, todo = prepare(spec, out)
        before = len(runs.rows)
        if executor == "dask" and session is None and todo:
            session = _connect(workers, None)
        runner = _in_process if executor == "local" and workers == 1 else _EXECUTORS[executor]
        bar = _bar(len(todo), before, progress)
        if todo:
            for row in runner(todo, workers, spec, session):
                runs.append(row)
                ran += 1
                bar.update(1)
    finally:
        if runs is not None:
            runs.close()
        if bar is not None:
            bar.close()
        if session is not None:
            session[0].close()
            if session[1] is not None:
                session[1].close()
        mine.close()
    return SweepOutcome(before=before, ran=ran, missing=len(todo) - ran,
                        wall_s=time.perf_counter() - t0,
                        interrupted=interrupt.requested() and ran < len(todo))


def _bar(total: int, before: int, show: bool) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, desc=f"Table I ({before} done before)" if before else "Table I",
                unit="plan", disable=not show, smoothing=0.05)


def runs_path(out: str | os.PathLike[str]) -> Path:
    """Where a sweep folder keeps its per-plan rows."""
    return Path(out) / "runs.csv"
