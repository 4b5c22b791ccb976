"""Fixed-step RK4 runs and batches in generated C (paper section 4: h = 0.001, zero start)."""
from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .errors import ParameterError, SimulationError, StateError
from .grid import MAX_RECORD_BYTES, plan
from .params import Parameters
from .stiff import DEFAULT_ATOL, DEFAULT_RTOL, simulate_cvodes
from .stiffness import step_adequacy
from .support import progress
from .system import System
from .trajectory import Trajectory, run_metadata

CHUNK_STEPS = 1_000_000  # steps per compiled call: progress updates, no Python per step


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


def _integrate(run: Callable, nsteps: int, first: int, every: int, quiet,
               on_fail: Callable[[int, int], Exception]) -> None:
    """Drive a compiled loop ``run(n, first, every, k, nk) -> status`` chunk by chunk (records k
    to k + nk of the run in this chunk, nk = 0: none)."""
    bar = progress(nsteps, quiet)
    try:
        for done, n, rel, k, nk in _chunks(nsteps, first, every):
            status = run(n, rel, every, k, nk)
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


def _meta(system: System, p: np.ndarray, h, t_end, t_transient, record_every, x0) -> dict:
    return run_metadata(system, p, x0, h=h, t_end=t_end, t_transient=t_transient, record_every=record_every,
                        method="rk4")


def _is_batch(params, x0) -> bool:
    """A list of Parameters or of vectors, or initial states of shape (B, n), is a batch;
    a list of numbers is one parameter vector."""
    if x0 is not None and np.ndim(x0) == 2:
        return True
    if isinstance(params, (list, tuple)):
        return not params or isinstance(params[0], (Parameters, dict)) or np.ndim(params[0]) > 0
    return False


def simulate(system: System, params=None, *, t_end: float = 12000.0, t_transient: float = 0.0,
             h: float = 1e-3, x0=None, record_every: int = 10, quiet: bool | None = None,
             method: str = "rk4", rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL) -> Trajectory | list[Trajectory]:
    """Integrate x' = f(x, p) (eq. 39 for the paper model) with fixed-step RK4 in compiled C.

    Parameters
    ----------
    system : System
        The model (``System.load()`` is the paper's).
    params : Parameters, dict, vector or a list of them
        Parameter values: a :class:`Parameters`, ``{"V0": 0.05, "k": 0.1}`` (names or group
        names over the system's defaults), a vector, or None for the defaults.  A list runs a batch.
    t_end : float
        End time of the run, tau (dimensionless; the paper's is 12,000).
    t_transient : float
        Samples are recorded for tau >= t_transient (the paper discards tau < 10,000).
    h : float
        RK4 step, tau (the paper's is 0.001); t_end must be a whole number of steps.
    x0 : vector, dict or array (B, n_states), optional
        Initial state (zeros, the paper's); ``{"X_II1": 1e-6}`` sets states by name.
    record_every : int
        Record every this many steps; it must divide the recorded steps, so the last record is
        the state at t_end.
    quiet : bool, optional
        No progress bar (default: a bar on a terminal for runs over ~2 s).
    method : {"rk4", "cvodes"}
        Fixed-step RK4 in compiled C, or CVODES (adaptive BDF with the exact Jacobian, one run:
        :func:`stickslip.stiff.simulate_cvodes`) on the same output grid.
    rtol, atol : float
        CVODES's local error test ``|e_i| <= rtol |x_i| + atol`` (``method="cvodes"`` only).

    Returns
    -------
    Trajectory or list of Trajectory
        Times ``t`` (tau) and states ``x`` (samples, n_states); a batch gives one per member.

    A non-finite state raises SimulationError naming the time and the states.  A batch runs
    ``system.lanes`` members per vector instruction (SIMD), blocks of lanes on all cores; batch
    members agree with single runs to round-off (vectorised tanh), not bit for bit.
    """
    batch = _is_batch(params, x0)
    if method != "rk4":
        if method != "cvodes" or batch:
            raise ParameterError(f"method={method!r} is invalid{' for a batch' if batch else ''}; allowed: "
                                 f"'rk4', or 'cvodes' for a single run")
        return simulate_cvodes(system, params, t_end=t_end, t_transient=t_transient, h=h, x0=x0,
                               record_every=record_every, quiet=quiet, rtol=rtol, atol=atol)
    if batch:
        return _simulate_batch(system, params, t_end, h, x0, t_transient, record_every, quiet)
    nsteps, first, nrec = plan(t_end, h, t_transient, record_every, system.n_states)
    p = system.check_parameters(params).copy()  # a copy: the run reads what it was given at the start
    x = system.check_state(x0, "x0").copy()
    start = x.copy()
    out = np.empty((nrec, system.n_states))
    _integrate(lambda n, rel, every, k, nk: system.run_steps(x, p, h, n, rel, every, out[k:k + nk] if nk else None),
               nsteps, first, record_every, quiet, lambda done, status: _diverged(system, x, done + status, h))
    t = (first + record_every * np.arange(nrec)) * h
    meta = _meta(system, p, h, t_end, t_transient, record_every, start)
    meta["stiffness"] = step_adequacy(system, p, out, h, t=t)  # max h|lambda| over the record
    return Trajectory(t, out, list(system.state_names), meta)


def _simulate_batch(system, params, t_end, h, x0, t_transient, record_every, quiet) -> list[Trajectory]:
    """A batch: blocks of ``system.lanes`` members in the SIMD kernel, blocks on all cores."""
    nsteps, first, nrec = plan(t_end, h, t_transient, record_every, system.n_states)
    plist = list(params) if isinstance(params, (list, tuple)) else None
    if x0 is not None and np.ndim(x0) == 2:
        xs = [system.check_state(r, f"x0[{i}]") for i, r in enumerate(np.asarray(x0, float))]
        plist = plist or [params] * len(xs)
    else:
        xs = [system.check_state(x0, "x0")] * len(plist)
    if len(xs) != len(plist):
        raise StateError(f"batch of {len(plist)} parameter sets but {len(xs)} initial states")
    if not plist:
        return []
    ps = [system.check_parameters(p).copy() for p in plist]
    if not system.batched:  # no compiler (or no lanes kernel): member by member, same results
        return [simulate(system, p, t_end=t_end, t_transient=t_transient, h=h, x0=x, record_every=record_every,
                         quiet=True) for p, x in zip(ps, xs)]
    W = system.lanes
    blocks_bytes = len(ps) * nrec * system.n_states * 8
    if blocks_bytes > MAX_RECORD_BYTES:
        raise ParameterError(f"a batch of {len(ps)} runs recording {nrec:,} samples each needs "
                             f"~{blocks_bytes / 2**30:.1f} GiB; allowed: at most {MAX_RECORD_BYTES / 2**30:.0f} GiB "
                             f"in all: fewer members, or record later or less often")
    blocks = [list(range(i, min(i + W, len(ps)))) for i in range(0, len(ps), W)]

    def run_block(members: list[int]) -> np.ndarray:
        lanes = members + [members[-1]] * (W - len(members))  # pad with copies of the last
        X = np.ascontiguousarray(np.stack([xs[m] for m in lanes], axis=1))
        P = np.ascontiguousarray(np.stack([ps[m] for m in lanes], axis=1))
        out = np.empty((len(members), nrec, system.n_states))  # each member's record contiguous
        status = np.zeros(W, dtype=np.int64)

        def fail(done: int, _worst: int) -> Exception:
            lane = int(np.flatnonzero(status)[0])
            exc = _diverged(system, X[:, lane], done + int(status[lane]), h, f" of batch member {lanes[lane]}")
            exc.member, exc.tau = lanes[lane], (done + int(status[lane])) * h  # which member, when (tau)
            return exc

        _integrate(lambda n, rel, every, k, nk: system.run_lanes(X, P, h, n, rel, every, out if nk else None, k,
                                                                 status), nsteps, first, record_every, True, fail)
        return out

    workers = min(len(blocks), os.cpu_count() or 1)
    with ThreadPoolExecutor(max_workers=workers) as pool:  # ctypes releases the GIL
        outs = list(pool.map(run_block, blocks))
    t = (first + record_every * np.arange(nrec)) * h
    trajs = []
    for members, out in zip(blocks, outs):
        for lane, m in enumerate(members):
            meta = _meta(system, ps[m], h, t_end, t_transient, record_every, xs[m])
            meta["stiffness"] = step_adequacy(system, ps[m], out[lane], h, t=t)
            trajs.append(Trajectory(t, out[lane], list(system.state_names), meta))  # a contiguous view: no copy
    return trajs
