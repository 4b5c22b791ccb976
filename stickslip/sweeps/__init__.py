"""Bifurcation diagrams and parameter maps over any ``concurrent.futures.Executor``.

A sweep is described by a :class:`SweepSpec` (what to vary, how to start each run, what to
measure) and written into one output folder:

``sweep.json``
    the spec (a rerun with a different spec into the same folder is refused);
``points/<id>.npz``
    one file per finished point, written atomically the moment its result arrives: the
    section points (or local maxima) of the observed state, the final state, the label decided by
    :func:`stickslip.motion.regime` from that state (with its exponents where they decided, span,
    CPU time and the whole ``decision``), the error of a failed point;
``log.jsonl``
    one line per point computed (its id, worker process, seconds), appended as results arrive.

An interrupted sweep rerun with the same spec skips the finished points and computes the rest;
a failing point is recorded with its error and does not stop the sweep.  Mode ``"fresh"`` starts
every point from the same initial state (points run in SIMD batches); ``"follow"`` seeds each
point with the previous point's final state and walks the parameter up and down (hysteresis).
Executors: a local process pool (``workers``; the workers die with their parent), a Dask cluster
(``scheduler``, needs the optional ``distributed``), or any Executor you pass.

Modules: :mod:`.spec` (the spec, grids, validation), :mod:`.point` (what a worker computes),
:mod:`.store` (the folder and :class:`SweepResult`), :mod:`.run` (scheduling).
"""
from .run import bifurcation, make_executor, regime_map, run_sweep, sweep
from .spec import SweepSpec, grid
from .store import SweepResult, load_sweep

__all__ = ["SweepSpec", "SweepResult", "bifurcation", "grid", "load_sweep", "make_executor", "regime_map",
           "run_sweep", "sweep"]
