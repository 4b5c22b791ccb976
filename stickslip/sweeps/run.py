"""Running a sweep over an Executor (process pool, Dask): fresh batches or followed branches."""
from __future__ import annotations

import concurrent.futures as cf
import math
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..support import check_integer, process_pool, progress
from ..system import System
from .point import compute_batch, failed
from .spec import SweepSpec, grid, validate
from .store import SweepResult, finished, folder_lock, log_point, prepare_folder, result_of, write_point


def check_scheduler(scheduler: str) -> str:
    """A Dask scheduler address (``tcp://host:port``), or ParameterError naming it."""
    try:
        from distributed.comm.addressing import parse_address, parse_host_port
    except ImportError:
        raise ParameterError("--scheduler needs the optional dependency 'distributed' "
                             "(pip install 'stickslip[dask]')") from None
    try:
        scheme, where = parse_address(scheduler) if isinstance(scheduler, str) else ("", "")
        host = parse_host_port(where)[0] if scheme in ("tcp", "tls", "ws", "wss") else where
    except ValueError:
        host = ""
    if not host:
        raise ParameterError(f"scheduler={scheduler!r} is not a Dask scheduler address; allowed: "
                             f"tcp://host:port (or host:port)")
    return scheduler


def check_run_options(workers, scheduler, batch, limit) -> None:
    """The run options of :func:`run_sweep`, checked before any work (ParameterError naming the bad one)."""
    for name, value in (("workers", workers), ("batch", batch), ("limit", limit)):
        if value is not None:
            check_integer(name, value, low=1)
    if scheduler is not None:
        check_scheduler(scheduler)


def make_executor(workers: int | None = None, scheduler: str | None = None):
    """(executor, closer): a local process pool, or a Dask cluster's executor; ``closer(interrupted)``
    shuts it down (and ends a local pool's workers when ``interrupted``)."""
    if scheduler:
        from distributed import Client

        try:
            client = Client(check_scheduler(scheduler), timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise ParameterError(f"cannot reach the Dask scheduler {scheduler!r}: {exc}") from None
        ex = client.get_executor()

        def close(interrupted: bool = False) -> None:
            ex.shutdown(wait=False)
            client.close()
        return ex, close
    n = (os.cpu_count() or 1) if workers is None else check_integer("workers", workers, low=1)
    pool = process_pool(n)

    def close_pool(interrupted: bool = False) -> None:
        """Shut the pool down; when interrupted (Ctrl-C, an error), also end its workers: a running
        point's decision can take minutes, and the finished points are already written."""
        running = list((getattr(pool, "_processes", None) or {}).values()) if interrupted else []
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in running:
            proc.terminate()
    return pool, close_pool


def run_sweep(spec: SweepSpec, out: str | Path, executor: cf.Executor | None = None,
              workers: int | None = None, scheduler: str | None = None, batch: int | None = None,
              quiet: bool | None = None, limit: int | None = None,
              callback: Callable[[dict], bool | None] | None = None,
              retry_failed: bool = False) -> SweepResult:
    """Run (or resume) ``spec`` into folder ``out``; returns the :class:`SweepResult`.

    Finished points in ``out`` are skipped (failed ones too, unless ``retry_failed``).  Each
    result is written the moment it arrives.  ``limit`` stops after that many new points, and a
    ``callback(result)`` returning False stops too (both leave a resumable folder).  ``batch``
    points share one task and one batched ``simulate`` (fresh mode; default: one SIMD block of
    the batched kernel, ``system.lanes`` members, or fewer to give every worker work).
    """
    folder = Path(out)
    spec = validate(spec)
    check_run_options(workers, scheduler, batch, limit)
    with folder_lock(folder):
        prepare_folder(folder, spec)
        done = finished(folder, spec.key())
        if retry_failed:
            done = {k: v for k, v in done.items() if not v.get("error")}
        t0 = time.perf_counter()
        computed = _execute(spec, folder, done, executor, workers, scheduler, batch, quiet, limit, callback)
        res = result_of(folder, spec, finished(folder, spec.key()))
    res.computed, res.seconds = computed, time.perf_counter() - t0
    return res


def _execute(spec, folder, done, executor, workers, scheduler, batch, quiet, limit, callback) -> int:
    """Compute the points not ``done``, writing each as it arrives; returns how many were computed."""
    own = executor is None
    closer = None
    if own:
        executor, closer = make_executor(workers, scheduler)
    n_workers = workers or getattr(executor, "_max_workers", None) or os.cpu_count() or 1
    todo = [p for p in spec.point_list() if p["id"] not in done]
    bar = progress(len(todo), quiet, 1, "pt", "sweep")
    state = {"computed": 0, "stop": False}

    def accept(res: dict) -> None:
        write_point(folder, res, spec.key())
        log_point(folder, res)
        done[res["id"]] = res
        state["computed"] += 1
        if bar is not None:
            bar.update(1)
        if (callback is not None and callback(res) is False) or (limit is not None and state["computed"] >= limit):
            state["stop"] = True

    interrupted = True
    try:
        if spec.mode == "fresh":
            _run_fresh(spec, executor, todo, batch, n_workers, accept, state)
        else:
            _run_follow(spec, executor, done, accept, state)
        interrupted = False
    finally:
        if bar is not None:
            bar.close()
        if closer is not None:
            closer(interrupted)
    return state["computed"]


def _fail_all(points: list[dict], exc: BaseException) -> list[dict]:
    t = time.perf_counter()
    return [failed(p, exc, t) for p in points]


def _lanes(spec) -> int:
    """Members per SIMD block of the batched kernel (8 when the model has none)."""
    return int(System.load(spec.model).lanes or 8)


def _run_fresh(spec, executor, todo, batch, n_workers, accept, state) -> None:
    if not todo:
        return
    if batch is None:  # whole SIMD blocks of the batched kernel, spread over the workers
        batch = max(1, min(_lanes(spec), math.ceil(len(todo) / n_workers)))
    chunks = [todo[i:i + batch] for i in range(0, len(todo), batch)]
    spec_dict = spec.to_dict()
    futures = {executor.submit(compute_batch, spec_dict, c): c for c in chunks}
    try:
        pending = set(futures)
        while pending:
            ready, pending = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
            for fut in ready:
                if fut.cancelled():
                    continue
                try:
                    results = fut.result()
                except Exception as exc:  # the task itself died (worker lost, pickling, ...)
                    results = _fail_all(futures[fut], exc)
                for r in results:  # a returned task is finished work: keep all of it
                    accept(r)
            if state["stop"]:
                # no new work; tasks already running are finished and kept, not thrown away
                pending = {f for f in pending if not f.cancel()}
    finally:
        for f in futures:
            f.cancel()


def _run_follow(spec, executor, done, accept, state) -> None:
    """Two chains (up, down); each next point is seeded with the previous final state."""
    order = spec.point_list()
    chains = {b: [p for p in order if p["branch"] == b] for b in ("up", "down")}
    spec_dict = spec.to_dict()
    running: dict = {}

    def next_of(branch: str):
        chain = chains[branch]
        seed = None
        for p in chain:
            if p["id"] in done:
                r = done[p["id"]]
                if r.get("x_end") is not None and not r.get("error"):
                    seed = np.asarray(r["x_end"], float).tolist()
                continue
            return p, seed
        return None, None

    def submit(branch: str) -> None:
        p, seed = next_of(branch)
        if p is not None and not state["stop"]:
            running[executor.submit(compute_batch, spec_dict, [p], [seed])] = (branch, p)

    for b in chains:
        submit(b)
    try:
        while running:
            ready, _ = cf.wait(list(running), return_when=cf.FIRST_COMPLETED)
            for fut in ready:
                branch, p = running.pop(fut)
                try:
                    results = fut.result()
                except Exception as exc:
                    results = _fail_all([p], exc)
                for r in results:
                    accept(r)
                submit(branch)
    finally:
        for f in running:
            f.cancel()


_RUN_OPTIONS = ("executor", "workers", "scheduler", "batch", "quiet", "limit", "callback", "retry_failed")


def sweep(param: str = "V0", values: Sequence[float] = (), out: str | Path = "sweep", **options) -> SweepResult:
    """Run (or resume) a sweep of ``param`` over ``values`` into folder ``out``.

    ``options``: any :class:`SweepSpec` field (``t_transient``, ``t_end``, ``h``, ``mode``,
    ``lyapunov``, ``base={"k": 0.1}``, ...) and any :func:`run_sweep` option (``workers``,
    ``executor``, ``quiet``, ...).  Returns the :class:`SweepResult` (``.to_dataframe()``).
    """
    run = {k: options.pop(k) for k in list(options) if k in _RUN_OPTIONS}
    return run_sweep(SweepSpec(param=param, values=tuple(values), **options), out, **run)


def bifurcation(param: str = "V0", start: float = 0.001, stop: float = 0.08, n: int = 200,
                out: str | Path = "bif", **options) -> SweepResult:
    """A bifurcation diagram over ``n`` evenly spaced values in [start, stop] (see :func:`sweep`)."""
    return sweep(param, grid(start, stop, n), out, **options)


def regime_map(values: Sequence[float], values2: Sequence[float], out: str | Path = "map",
               param: str = "V0", param2: str = "k", **options) -> SweepResult:
    """A 2-D map of the decided regime and the largest Lyapunov exponent (where exponents decided)
    over (param, param2)."""
    return sweep(param, values, out, kind="map", param2=param2, values2=tuple(values2), **options)
