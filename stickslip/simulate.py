"""Fixed-step RK4 runs and batches in generated C (paper section 4: h = 0.001, zero start)."""
from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from . import __version__
from .errors import ParameterError, SimulationError, StateError
from .params import Parameters
from .stiff import DEFAULT_ATOL, DEFAULT_RTOL, simulate_cvodes
from .system import System
from .trajectory import Trajectory

CHUNK_STEPS = 1_000_000  # steps per compiled call: progress updates, no Python per step
MAX_RECORD_BYTES = 8 * 2**30  # a run's recorded samples stay well inside memory


def progress(total: int, quiet: bool | None, min_total: int = 10 * CHUNK_STEPS, unit: str = "step",
             desc: str | None = None):
    """tqdm on stderr for work of at least ``min_total`` units (default: steps, ~2 s); off when
    stderr is no terminal or ``quiet``."""
    if quiet or (quiet is None and not sys.stderr.isatty()) or total < max(min_total, 1):
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit=unit, unit_scale=unit == "step", file=sys.stderr, leave=False, desc=desc)


def _plan(t_end: float, h: float, record_from: float, record_every: int) -> tuple[int, int, int]:
    """(total steps, first recorded step, number of records), validating the arguments."""
    System.check_step(h)
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > 0):
        raise ParameterError(f"t_end={t_end!r} is invalid; allowed: a finite number > 0")
    if not (isinstance(record_from, (int, float)) and math.isfinite(record_from) and 0 <= record_from < t_end):
        raise ParameterError(f"record_from={record_from!r} is invalid; allowed: 0 <= record_from < t_end={t_end}")
    if not (isinstance(record_every, (int, np.integer)) and record_every >= 1):
        raise ParameterError(f"record_every={record_every!r} is invalid; allowed: an integer >= 1")
    nsteps = int(round(t_end / h))
    if nsteps < 1 or abs(nsteps * h - t_end) > 1e-6 * h:
        raise ParameterError(f"t_end={t_end:g} is not a whole number (>= 1) of steps h={h:g}; "
                             f"allowed: t_end = N h, e.g. {max(nsteps, 1) * h:g}")
    first = int(math.ceil(record_from / h - 1e-9))
    if first > nsteps:
        raise ParameterError(f"record_from={record_from:g} lies after the last step (t_end={t_end:g}); "
                             f"allowed: record_from <= t_end")
    nrec = (nsteps - first) // record_every + 1
    size = nrec * 16 * 8  # bytes per recorded trajectory (16 states)
    if size > MAX_RECORD_BYTES:
        raise ParameterError(f"recording {nrec:,} samples (t_end={t_end:g}, record_from={record_from:g}, "
                             f"record_every={record_every}) needs ~{size / 2**30:.1f} GiB; allowed: at most "
                             f"{MAX_RECORD_BYTES / 2**30:.0f} GiB: record later or less often")
    return nsteps, first, nrec


def _chunks(nsteps: int, first: int, every: int) -> Iterator[tuple[int, int, int, int, int]]:
    """(steps done, steps in chunk, first record step within it, record offset, records)."""
    done, k = 0, 0
    while done < nsteps:
        n = min(CHUNK_STEPS, nsteps - done)
        rel = first - done
        if rel < 0:
            rel = (-rel) % every and every - (-rel) % every
        if done > 0 and rel == 0:
            rel = every  # step 0 of this chunk was the last step of the previous one
        nk = 0 if rel > n else (n - rel) // every + 1
        yield done, n, rel, k, nk
        done += n
        k += nk


def _integrate(run: Callable, out: np.ndarray, nsteps: int, first: int, every: int, quiet,
               on_fail: Callable[[int, int], Exception]) -> None:
    """Drive a compiled loop ``run(n, first, every, out_slice) -> status`` chunk by chunk."""
    bar = progress(nsteps, quiet)
    try:
        for done, n, rel, k, nk in _chunks(nsteps, first, every):
            status = run(n, rel, every, out[k:k + nk] if nk else None)
            if status:
                raise on_fail(done, status)
            if bar is not None:
                bar.update(n)
    finally:
        if bar is not None:
            bar.close()


def _diverged(system: System, x: np.ndarray, step: int, h: float, member: str = "") -> SimulationError:
    bad = [system.state_names[i] for i in np.flatnonzero(~np.isfinite(x))]
    return SimulationError(f"the run{member} diverged at tau = {step * h:.6g} (step {step}): state(s) {bad} "
                           f"became non-finite; try a smaller step than h = {h}")


def _meta(system: System, p: np.ndarray, h, t_end, record_from, record_every, x0) -> dict:
    return {"parameters": dict(zip(system.parameter_names, map(float, p))), "h": h, "t_end": t_end,
            "record_from": record_from, "record_every": record_every, "x0": list(map(float, x0)),
            "version": __version__, "generated_hash": system.generated_hash}


def _is_batch(params, x0) -> bool:
    """A list of Parameters or of vectors, or initial states of shape (B, n), is a batch;
    a list of numbers is one parameter vector."""
    if x0 is not None and np.ndim(x0) == 2:
        return True
    if isinstance(params, (list, tuple)):
        return not params or isinstance(params[0], Parameters) or np.ndim(params[0]) > 0
    return False


def simulate(system: System, params: Parameters | Sequence[Parameters] | np.ndarray, t_end: float = 12000.0,
             h: float = 1e-3, x0=None, record_from: float = 0.0, record_every: int = 10,
             quiet: bool | None = None, method: str = "rk4", rtol: float = DEFAULT_RTOL,
             atol: float = DEFAULT_ATOL) -> Trajectory | list[Trajectory]:
    """Integrate x' = f(x, p) with RK4 from ``x0`` (zeros) and record every ``record_every`` steps
    for tau >= ``record_from``.  The loop runs in compiled C in chunks; memory is what is
    recorded.  A non-finite state raises SimulationError naming the time and the states.

    A list of Parameters (or an x0 of shape (B, n)) runs a batch and returns one Trajectory per
    member: the batched kernel advances ``system.lanes`` members per vector instruction
    (SIMD, its own compiled library), blocks of lanes run on all cores.  Batch members agree
    with single runs to round-off (vectorised tanh), not bit for bit.

    ``method="cvodes"``: adaptive BDF under ``rtol``/``atol`` on the same output grid, one run
    (:func:`stickslip.stiff.simulate_cvodes`).
    """
    batch = _is_batch(params, x0)
    if method != "rk4":
        if method != "cvodes" or batch:
            raise ParameterError(f"method={method!r} is invalid{' for a batch' if batch else ''}; allowed: "
                                 f"'rk4', or 'cvodes' for a single run")
        return simulate_cvodes(system, params, t_end=t_end, t_transient=record_from, h=h, x0=x0,
                               record_every=record_every, quiet=quiet, rtol=rtol, atol=atol)
    if batch:
        return _simulate_batch(system, params, t_end, h, x0, record_from, record_every, quiet)
    nsteps, first, nrec = _plan(t_end, h, record_from, record_every)
    p = system.check_parameters(params)
    x = system.check_state(np.zeros(system.n_states) if x0 is None else x0, "x0").copy()
    start = x.copy()
    out = np.empty((nrec, system.n_states))
    _integrate(lambda n, rel, every, o: system.run_steps(x, p, h, n, rel, every, o), out, nsteps, first,
               record_every, quiet, lambda done, status: _diverged(system, x, done + status, h))
    t = (first + record_every * np.arange(nrec)) * h
    return Trajectory(t, out, list(system.state_names), _meta(system, p, h, t_end, record_from, record_every, start))


def _simulate_batch(system, params, t_end, h, x0, record_from, record_every, quiet) -> list[Trajectory]:
    nsteps, first, nrec = _plan(t_end, h, record_from, record_every)
    plist = list(params) if isinstance(params, (list, tuple)) else None
    if x0 is not None and np.ndim(x0) == 2:
        xs = [system.check_state(r, f"x0[{i}]") for i, r in enumerate(np.asarray(x0, float))]
        plist = plist or [params] * len(xs)
    else:
        xs = [system.check_state(np.zeros(system.n_states) if x0 is None else x0, "x0")] * len(plist)
    if len(xs) != len(plist):
        raise StateError(f"batch of {len(plist)} parameter sets but {len(xs)} initial states")
    if not plist:
        return []
    ps = [system.check_parameters(p) for p in plist]
    W = system.lanes
    blocks = [list(range(i, min(i + W, len(ps)))) for i in range(0, len(ps), W)]

    def run_block(members: list[int]) -> np.ndarray:
        lanes = members + [members[-1]] * (W - len(members))  # pad with copies of the last
        X = np.ascontiguousarray(np.stack([xs[m] for m in lanes], axis=1))
        P = np.ascontiguousarray(np.stack([ps[m] for m in lanes], axis=1))
        out = np.empty((nrec, system.n_states, W))
        status = np.zeros(W, dtype=np.int64)

        def fail(done: int, _worst: int) -> Exception:
            lane = int(np.flatnonzero(status)[0])
            return _diverged(system, X[:, lane], done + int(status[lane]), h, f" of batch member {lanes[lane]}")

        _integrate(lambda n, rel, every, o: system.run_lanes(X, P, h, n, rel, every, o, status), out,
                   nsteps, first, record_every, True, fail)
        return out

    workers = min(len(blocks), os.cpu_count() or 1)
    with ThreadPoolExecutor(max_workers=workers) as pool:  # ctypes releases the GIL
        outs = list(pool.map(run_block, blocks))
    t = (first + record_every * np.arange(nrec)) * h
    trajs = []
    for members, out in zip(blocks, outs):
        for lane, m in enumerate(members):
            trajs.append(Trajectory(t, out[:, :, lane], list(system.state_names),  # a view: no copy
                                    _meta(system, ps[m], h, t_end, record_from, record_every, xs[m])))
    return trajs
