"""The attractor atlas over a (V0, k) grid (issue 23): one attractor continuation along the first
parameter per value of the second, as independent tasks on a process pool or a Dask cluster
(:func:`stickslip.sweeps.run.make_executor`), each in its own resumable subfolder of ``out``."""
from __future__ import annotations

from pathlib import Path


from ..attractor_continuation import AttractorContinuation, check_values, continue_attractors
from ..errors import ParameterError
from ..params import Parameters
from ..support import make_folder
from ..system import System
from .run import check_run_options, make_executor


def _row(model: str | None, params: dict, name: str, values: list, name2: str, value2: float, folder: str,
         options: dict) -> AttractorContinuation:
    """One continuation along ``name`` at ``name2 = value2`` (what a worker computes)."""
    system = System.load(model)
    return continue_attractors(system, Parameters.of(system, params).replace(**{name2: value2}), name, values,
                               folder=folder, **options)


def attractor_atlas(system: System, params, name: str, values, name2: str, values2, out: str | Path, *,
                    workers: int | None = None, scheduler: str | None = None,
                    **options) -> list[AttractorContinuation]:
    """Attractor continuations along ``name`` (``values``), one per value of ``name2``
    (``values2``), computed in parallel and kept in ``out/<name2>_<i>/`` (a rerun resumes).

    ``workers``: local processes (default 1: each row's lanes batches already use every core; more
    workers pay when rows are many and starts few; they die with the caller);
    ``scheduler``: a Dask scheduler address instead, checked (and reached) before any work;
    ``options``: those of :func:`stickslip.attractor_continuation.continue_attractors`.
    Returns the continuations in the order of ``values2``.
    """
    check_run_options(workers, scheduler, None, None)
    base = Parameters.of(system, params)
    if set(base.targets(name)) & set(base.targets(name2)):
        raise ParameterError(f"the two parameters {name!r} and {name2!r} overlap; give two different ones")
    vals, vals2 = check_values(system, base, name, values), check_values(system, base, name2, values2)
    root = make_folder(out)
    executor, close = make_executor(1 if workers is None and scheduler is None else workers, scheduler)
    futures: list = []
    interrupted = True
    try:
        futures = [executor.submit(_row, str(system.folder), base.to_dict(), name, vals, name2, v,
                                   str(root / f"{name2}_{i:03d}"), options) for i, v in enumerate(vals2)]
        out_rows = [f.result() for f in futures]
        interrupted = False
        return out_rows
    finally:
        for f in futures:
            f.cancel()
        close(interrupted)  # Ctrl-C or a failed row: the running rows' workers end too
