"""Lyapunov spectra (Benettin / Shimada-Nagashima), transverse exponents of the I/II
synchronisation manifold, the Kaplan-Yorke dimension and a regime classification.

The state and the tangent matrix are advanced together by the compiled ``tangent_steps`` loop
(RK4 of x' = f, Q' = J Q, i.e. exactly the derivative of the RK4 map); every ``renorm_every``
time units Q is re-orthonormalised (Gram-Schmidt in the generated C, ``tangent_run_qr``;
NumPy's QR on the CasADi fallback) and log|R_ii| is accumulated.
The exponents are these sums divided by the averaged span ``t_end - t_transient``.

Time arguments follow :func:`stickslip.runs.simulate`: the run goes from tau = 0 to ``t_end``;
the state alone is integrated up to ``t_transient`` and the exponents are averaged over
[t_transient, t_end].  Exponents are per unit of dimensionless time tau (1/tau); divide by the
time scale of a :class:`~stickslip.params.PhysicalParameters` set for 1/s.
"""
from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import nullcontext
from dataclasses import dataclass, field

import numpy as np

from .errors import ParameterError, SimulationError, StateError
from .grid import check_tolerances, plan
from .regimes import DEFAULT_TOL, classify
from .runs import CHUNK_STEPS
from .stiff import DEFAULT_ATOL, DEFAULT_RTOL, simulate_cvodes, tangent_advance, tangent_flow
from .stiffness import step_adequacy
from .support import SavedResult, check_choice, check_integer, check_number, progress
from .symmetry import (check_groups, group_order, is_equivariant, orbit_average, orbit_deviation, swap_permutation,
                       symmetry_bases)
from .system import System
from .trajectory import Trajectory, run_metadata

MAX_RECORDS = 2000
SPREAD_MAX = 24.0  # e^24 ~ 3e10: the spread of |R_ii| in one chunk that still leaves ~6 digits
SPREAD_MIN = 8.0
RENORM_EVERY = 0.1  # the RK4 Benettin loop's longest re-orthonormalisation interval by default (tau)
MIN_PIECE = 1e-3  # shortest CVODES tangent interval (tau) an interval is split down to
#: a CVODES tangent column is resolved while it stays above this many times atol over an interval
SENSITIVITY_DIGITS = 1e4


@dataclass
class LyapunovResult(SavedResult):
    """``exponents`` sorted descending; ``times`` and ``running`` (len(times), n): running
    estimates; ``stderr``: standard error of each exponent from ``blocks`` equal block averages;
    ``kaplan_yorke`` dimension with ``kaplan_yorke_stderr`` (NaN unless the spectrum is full:
    a truncated one has no dimension); ``regime`` from :func:`classify`; ``subspace``: "full",
    "transverse" or "tangential" (in-manifold)."""

    exponents: np.ndarray
    times: np.ndarray
    running: np.ndarray
    stderr: np.ndarray
    kaplan_yorke: float
    regime: str
    subspace: str = "full"
    h: float = 1e-3
    t_transient: float = 0.0
    t_end: float = 0.0
    renorm_every: float = 0.0
    blocks: int = 0
    x_final: np.ndarray | None = None
    names: list[str] = field(default_factory=list)
    at_rest: bool = False
    kaplan_yorke_stderr: float = float("nan")
    Q_final: np.ndarray | None = None  # the tangent columns at t_end (largest_exponents_batch): Q0 to continue

    @property
    def sum(self) -> float:
        return float(np.sum(self.exponents))

    def to_dict(self) -> dict:
        return {"exponents": [float(v) for v in self.exponents], "stderr": [float(v) for v in self.stderr],
                "sum": self.sum, "kaplan_yorke": float(self.kaplan_yorke),
                "kaplan_yorke_stderr": float(self.kaplan_yorke_stderr), "regime": self.regime,
                "subspace": self.subspace, "h": self.h, "t_transient": self.t_transient, "t_end": self.t_end,
                "renorm_every": self.renorm_every, "at_rest": self.at_rest}

    def __repr__(self) -> str:
        n = len(self.exponents)
        shown = ", ".join(f"{v:+.4f}±{s:.4f}" for v, s in zip(self.exponents[:4], np.nan_to_num(self.stderr[:4])))
        return (f"LyapunovResult({self.subspace}, {n} exponent{'s' if n != 1 else ''} [1/tau]: {shown}"
                f"{', ...' if n > 4 else ''}; regime {self.regime!r}; averaged over tau in "
                f"[{self.t_transient:g}, {self.t_end:g}], h = {self.h:g}, {self.blocks} blocks)")

    def _repr_html_(self) -> str:
        rows = "".join(f"<tr><td>{i + 1}</td><td>{v:+.5f}</td><td>{s:.5f}</td></tr>"
                       for i, (v, s) in enumerate(zip(self.exponents, np.nan_to_num(self.stderr))))
        ky = "" if np.isnan(self.kaplan_yorke) else \
            f", Kaplan–Yorke {self.kaplan_yorke:.2f} ± {self.kaplan_yorke_stderr:.2f}"
        return (f"<b>LyapunovResult</b> ({self.subspace}): regime <b>{self.regime}</b>{ky}; tau in [{self.t_transient:g}, {self.t_end:g}], h = {self.h:g}"
                f"<table><tr><th>i</th><th>λ_i [1/τ]</th><th>std. error</th></tr>{rows}</table>")


# ---- classification --------------------------------------------------------------------------


def kaplan_yorke(exponents) -> float:
    """``D_KY = j + (l_1 + ... + l_j) / |l_(j+1)|``, j the largest index with a non-negative partial
    sum (0 when l_1 < 0; the number of exponents when every partial sum is >= 0)."""
    lam = np.sort(np.asarray(exponents, float))[::-1]
    if lam.size == 0 or lam[0] < 0:
        return 0.0
    c = np.cumsum(lam)
    j = int(np.flatnonzero(c >= 0)[-1]) + 1
    if j == lam.size:
        return float(j)
    return float(j + c[j - 1] / abs(lam[j]))



def kaplan_yorke_error(exponents, stderr) -> float:
    """The standard error of :func:`kaplan_yorke` from the exponents' standard errors (first-order
    propagation, independent errors): ``dD/dl_i = 1/abs(l_(j+1))`` for i <= j and
    ``dD/dl_(j+1) = S_j / l_(j+1)^2``."""
    lam, se = np.asarray(exponents, float), np.nan_to_num(np.asarray(stderr, float), nan=np.inf)
    o = np.argsort(-lam)
    lam, se = lam[o], se[o]
    if lam.size == 0 or lam[0] < 0:
        return 0.0
    c = np.cumsum(lam)
    j = int(np.flatnonzero(c >= 0)[-1]) + 1
    if j == lam.size:
        return float("nan")
    d = abs(lam[j])
    return float(np.sqrt(np.sum(se[:j] ** 2) / d ** 2 + (c[j - 1] / d ** 2) ** 2 * se[j] ** 2))


# ---- the Benettin loop -----------------------------------------------------------------------


def _check_times(t_transient, t_end, h, renorm_every, blocks):
    """The transient and averaged steps and the renormalisation stride, every option checked
    (``blocks`` >= 1: one block gives no standard errors)."""
    check_integer("blocks", blocks, low=1)
    t_end = check_number("t_end", t_end, low=0, low_open=True)
    t_transient = check_number("t_transient", t_transient, low=0)
    renorm_every = check_number("renorm_every", renorm_every, low=0, low_open=True)
    if not t_transient < t_end:
        raise ParameterError(f"t_transient={t_transient!r} is invalid; allowed: 0 <= t_transient < t_end={t_end} "
                             f"(the exponents are averaged over [t_transient, t_end])")
    n_tr = int(round(t_transient / h))
    nsteps = int(round(t_end / h)) - n_tr
    m = max(1, int(round(renorm_every / h)))
    if nsteps < m:
        raise ParameterError(f"the averaged span t_end - t_transient = {t_end - t_transient:g} is shorter than "
                             f"renorm_every = {renorm_every:g} (or than one step h = {h:g}); allowed: a longer span")
    return n_tr, nsteps, m


def _transient(system, x, p, h, n_tr):
    done = 0
    while done < n_tr:
        k = min(CHUNK_STEPS, n_tr - done)
        status = system.run_steps(x, p, h, k, k + 1, 1, None)
        if status:
            raise SimulationError(f"the transient diverged at tau = {(done + status) * h:.6g}; "
                                  f"try a smaller step than h = {h}")
        done += k


def qr_block(Q: np.ndarray, cols: slice) -> np.ndarray:
    """Orthonormalise Q[:, cols] in place; return log|diag R|."""
    q, r = np.linalg.qr(Q[:, cols])
    d = np.diag(r)
    s = np.where(d < 0, -1.0, 1.0)
    Q[:, cols] = q * s
    with np.errstate(divide="ignore"):
        return np.log(np.abs(d))


def _advance_python(system, p, x, Q, h, nsteps, m, mk, split, ncol, perm, logs, order: int = 2) -> int:
    """What the compiled ``tangent_run_qr`` does (see :meth:`System.tangent_qr_steps`), for
    systems without a compiler or for more than two subsystems (``order`` > 2: the projection is
    the average over the orbit of the cyclic shift ``perm``): tangent steps in chunks of ``mk[0]``,
    QR re-orthonormalisation."""
    done = 0
    while done < nsteps:
        k = min(int(mk[0]), nsteps - done)
        status = system.tangent_steps(x, Q, p, h, k)
        if status:
            return done + status
        done += k
        if perm is not None:
            x[:] = orbit_average(x, perm, order)
            Q[:, :split] = orbit_deviation(Q[:, :split], perm, order)
            Q[:, split:ncol] = orbit_average(Q[:, split:ncol], perm, order)
        inc = np.concatenate([qr_block(Q, cs) for cs in (slice(0, split), slice(split, ncol)) if cs.stop > cs.start])
        if not np.all(np.isfinite(inc)):
            return -done
        logs += inc
        spread = inc.max() - inc.min()
        if spread > SPREAD_MAX and mk[0] > 1:
            mk[0] = max(1, mk[0] // 2)
        elif spread < SPREAD_MIN and mk[0] < m:
            mk[0] = min(m, 2 * mk[0])
    return 0


def _benettin_loop(advance, logs: np.ndarray, h: float, nsteps: int, m: int, blocks: int, t0: float, bar):
    """Drive ``advance(done, k)`` (k tangent steps from step ``done``, log|R_cc| added to ``logs``
    in place; raises on failure) record by record (at most MAX_RECORDS) and block by block.
    Returns record times (tau), running estimates (records, *logs.shape), block sums
    (blocks, *logs.shape) and block widths (tau)."""
    rec_steps = max(m, -(-nsteps // MAX_RECORDS))
    rec_t, rec_v = [], []
    blocks = max(1, min(blocks, nsteps // m))
    edges = np.linspace(0, nsteps, blocks + 1).round().astype(int)
    block_sums = np.zeros((blocks,) + logs.shape)
    done, b, next_rec = 0, 0, rec_steps
    while done < nsteps:
        k = min(next_rec, edges[b + 1]) - done
        before = logs.copy()
        advance(done, k)
        if bar is not None:
            bar.update(k)
        block_sums[b] += logs - before
        done += k
        if done == edges[b + 1] and b < blocks - 1:
            b += 1
        if done == next_rec or done == nsteps:
            rec_t.append(t0 + done * h)
            rec_v.append(logs / (done * h))
        if done == next_rec:
            next_rec = min(next_rec + rec_steps, nsteps)
    return np.array(rec_t), np.array(rec_v), block_sums, np.diff(edges) * h


def _tangent_failure(status: int, tau: float, h: float, member: str = "") -> SimulationError:
    """The error of a failed tangent run: ``status`` > 0 diverged, < 0 degenerate, at ``tau``."""
    if status > 0:
        return SimulationError(f"the tangent run{member} diverged at tau = {tau:.6g}; try a smaller step than h = {h}")
    return SimulationError(f"tangent vectors{member} degenerated at tau = {tau:.6g} (log|R_ii| not finite); "
                           f"try a smaller renorm_every")


def _benettin(system, p, x, Q, h, nsteps, m, split, ncol, perm=None, blocks=10, t0=0.0, quiet=None, order=2):
    """Advance x, Q (C-ordered) for nsteps, re-orthonormalising the columns [0, split) and
    [split, ncol) separately at most every m steps (after projecting on the synchronisation
    manifold when ``perm`` is given: the average over the orbit of the permutation of ``order``
    subsystems), in the compiled loop when there is one (it projects with a swap: two subsystems;
    more run the Python loop, whose tangent steps are compiled too).

    The re-orthonormalisation interval shrinks (halves, down to one step) while the spread of
    log|R_ii| of one re-orthonormalisation exceeds SPREAD_MAX, so strongly contracted directions
    (a stuck mass, eps = 1e-4) stay resolved in double precision, and grows back to m when it
    falls below SPREAD_MIN.  Python is called once per record (at most MAX_RECORDS) and block.
    Returns the summed logs per column, running estimates, record times and block sums."""
    logs = np.zeros(ncol)
    mk = np.array([m], dtype=np.int64)
    perm = None if perm is None else np.ascontiguousarray(perm, dtype=np.int64)

    def advance(done: int, k: int) -> None:
        status = None if perm is not None and order > 2 else \
            system.tangent_qr_steps(x, Q, p, h, k, m, mk, split, ncol, perm, (SPREAD_MAX, SPREAD_MIN), logs)
        if status is None:
            status = _advance_python(system, p, x, Q, h, k, m, mk, split, ncol, perm, logs, order)
        if status:
            raise _tangent_failure(status, t0 + (done + abs(status)) * h, h)

    bar = progress(nsteps, quiet, min_total=1_000_000)  # ~2 s of tangent steps
    with bar if bar is not None else nullcontext():  # closed on errors too
        rec_t, rec_v, block_sums, widths = _benettin_loop(advance, logs, h, nsteps, m, blocks, t0, bar)
    return logs, rec_t, rec_v, block_sums, widths


def _cvodes_benettin(system, p, x, Q, span: float, renorm: float, blocks: int, t0: float, rtol: float,
                     atol: float, record_dt: float | None = None) -> tuple:
    """CVODES's Benettin run of x and the tangent columns Q (n_states x k, orthonormal) over ``span``
    (tau) from tau = t0: one CVODES run with forward sensitivities per interval of at most ``renorm``
    tau (a whole number of record steps ``record_dt``; at least ``blocks`` intervals), then QR; an
    interval is done again in halves, down to :data:`MIN_PIECE` tau, while a column shrinks below
    :data:`SENSITIVITY_DIGITS` times ``atol`` (its rate would be the tolerance's: CVODES controls
    a sensitivity only to atol) or the log|R_ii| spread exceeds SPREAD_MAX; later intervals start at the
    last length that held, and double while twice it would hold.  Returns finish_spectrum's
    parts, the end state and columns, the states at every record step (or only the interval ends),
    the span and the interval used (tau)."""
    dt = record_dt or span / max(blocks, math.ceil(span / renorm - 1e-9))
    N = max(1, int(round(span / dt)))
    per = 1 if record_dt is None else max(1, min(int(renorm / dt + 1e-9), N // blocks or 1))
    logs, recs = np.zeros(Q.shape[1]), []
    state = {"x": np.array(x, float), "Q": np.array(Q, float), "limit": per * dt}  # limit: the longest piece (tau)
    floor = math.log(SENSITIVITY_DIGITS * atol)  # a column shrunk below this is atol's, not the flow's

    def split(c: int, step: float, tau: float) -> np.ndarray:
        return np.vstack([piece(c // 2, step, tau), piece(c - c // 2, step, tau + c // 2 * step)]) if c > 1 \
            else piece(2, step / 2, tau)[-1:]

    def piece(c: int, step: float, tau: float) -> np.ndarray:
        if c * step > state["limit"] * (1 + 1e-9) and c * step > MIN_PIECE:  # longer than the last one that held
            return split(c, step, tau)
        X, QT = tangent_advance(tangent_flow(system, c, step, Q.shape[1], rtol, atol), state["x"], p, state["Q"], tau)
        lr = qr_block(QT, slice(None))  # QT orthonormalised in place
        if (not np.all(np.isfinite(lr)) or np.ptp(lr) > SPREAD_MAX or np.min(lr) < floor) and c * step > MIN_PIECE:
            state["limit"] = c * step / 2  # again, in halves
            return split(c, step, tau)
        if not np.all(np.isfinite(lr)):
            raise _tangent_failure(-1, tau + c * step, step)
        if 2 * np.min(lr) > floor and 2 * np.ptp(lr) < SPREAD_MAX:  # twice as long would still hold
            state["limit"] = min(per * dt, 2 * c * step)
        state["x"], state["Q"] = X[-1].copy(), QT
        logs[:] += lr
        return X

    def advance(done: int, k: int) -> None:
        for j in range(k):
            recs.append(piece(per, dt, t0 + (done + j) * per * dt))

    rec_t, rec_v, block_sums, widths = _benettin_loop(advance, logs, per * dt, N // per, 1, blocks, t0, None)
    if N % per:  # the last, shorter interval, in the last block
        before = logs.copy()
        recs.append(piece(N % per, dt, t0 + (N - N % per) * dt))
        block_sums[-1] += logs - before
        widths[-1] += N % per * dt
        rec_t, rec_v = np.append(rec_t, t0 + N * dt), np.vstack([rec_v, logs / (N * dt)])
    return (logs, rec_t, rec_v, block_sums, widths), state["x"], state["Q"], np.concatenate(recs), N * dt, per * dt


def _columns(Q0, N: int, n: int) -> np.ndarray:
    """The starting tangent columns: unit vectors, or ``Q0`` (N x n, finite, of full rank) orthonormalised."""
    if Q0 is None:
        return np.eye(N)[:, :n]
    try:
        Q = np.asarray(Q0, float)
    except (TypeError, ValueError):
        raise StateError(f"Q0={Q0!r} is invalid; allowed: an array of numbers, shape ({N}, {n})") from None
    if Q.shape != (N, n):
        raise StateError(f"Q0 has shape {Q.shape}; expected ({N}, {n})")
    if not np.all(np.isfinite(Q)):
        raise StateError("Q0 has non-finite entries; allowed: finite tangent columns")
    q, r = np.linalg.qr(Q)
    if np.min(np.abs(np.diag(r))) <= 1e-12 * max(1.0, float(np.max(np.abs(Q)))):
        raise StateError(f"Q0's {n} columns are not independent (rank < {n}); allowed: columns of full rank")
    return q


def cvodes_exponents(system: System, params, n: int = 3, *, t_transient: float = 0.0, t_end: float = 11000.0,
                     x0=None, Q0=None, renorm_every: float = 2.0, blocks: int = 10, tol: float = DEFAULT_TOL,
                     rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL, h: float = 1e-3,
                     record_every: int | None = None, conserved: int = 0) -> LyapunovResult:
    """The ``n`` largest Lyapunov exponents (1/tau) by CVODES (adaptive BDF) and its forward
    sensitivities: the second integrator of :func:`lyapunov_spectrum`, for runs whose states
    leave RK4's stability region (stick phases at small eps).

    Times as :func:`lyapunov_spectrum` (the state alone by CVODES to ``t_transient``); the columns
    ``Q0`` (n_states x n; default unit vectors) are carried by CVODES's error-controlled sensitivity
    equations and re-orthonormalised every ``renorm_every`` tau at most (at least ``blocks`` times; an
    interval whose columns spread beyond double precision, as strongly contracted ones do, is done
    again in halves).  ``record_every`` (steps of ``h``,
    which only sets this grid) also returns ``result.trajectory``, the states on the RK4 grid;
    ``conserved`` as in :func:`stickslip.regimes.classify`."""
    N = system.n_states
    if not (isinstance(n, (int, np.integer)) and 1 <= n <= N):
        raise ParameterError(f"n={n!r} exponents requested; allowed: 1 <= n <= {N} (the state dimension)")
    rtol, atol = check_tolerances(rtol, atol)
    p, h, x = _start(system, params, x0, h)
    n_tr, nsteps, _ = _check_times(t_transient, t_end, h, renorm_every, blocks)
    every = None if record_every is None else check_integer("record_every", record_every, low=1)
    if every is not None:  # the RK4 grid: every a divisor of the recorded steps, the record within its limit
        plan((n_tr + nsteps) * h, h, n_tr * h, every, N)
    Q = _columns(Q0, N, n)
    if n_tr:
        x = simulate_cvodes(system, p, t_end=n_tr * h, h=h, record_every=n_tr, x0=x, rtol=rtol, atol=atol).x[-1]
    start = x.copy()
    parts, x, Q, rec, span, used = _cvodes_benettin(system, p, x, Q, nsteps * h, renorm_every, blocks, n_tr * h,
                                                    rtol, atol, None if every is None else every * h)
    meta = dict(h=h, t_transient=n_tr * h, t_end=n_tr * h + span, renorm_every=used, x_final=x.copy(),
                names=list(system.state_names))
    out = finish_spectrum(*parts, span, slice(0, n), tol, "full", meta, _at_rest(system, x, p), conserved)
    out.Q_final = Q
    if every is not None:
        t = n_tr * h + every * h * np.arange(len(rec) + 1)  # the grid of simulate(method="cvodes")
        out.trajectory = Trajectory(t, np.vstack([start, rec]), list(system.state_names), run_metadata(
            system, p, start, h=h, t_end=float(t[-1]), t_transient=n_tr * h, record_every=every, method="cvodes",
            rtol=rtol, atol=atol))
    return out


def _at_rest(system, x, p) -> bool:
    """The orbit has stopped: |f(x)| negligible against |x|."""
    return bool(np.linalg.norm(system.rhs(x, p)) <= 1e-9 * (1 + np.linalg.norm(x)))


def finish_spectrum(logs, rec_t, rec_v, block_sums, widths, span, sel, tol, subspace, meta,
                    at_rest: bool = False, conserved: int = 0) -> LyapunovResult:
    """The LyapunovResult of summed log-norms ``logs`` over ``span`` (tau): columns ``sel`` sorted,
    running estimates, block-average standard errors (``block_sums`` over ``widths``), regime."""
    order = np.argsort(-logs[sel])
    idx = np.asarray(sel)[order] if not isinstance(sel, slice) else np.arange(len(logs))[sel][order]
    lam = logs[idx] / span
    running = rec_v[:, idx] if len(rec_v) else np.zeros((0, len(idx)))
    nb = block_sums.shape[0]
    if nb >= 2:
        bm = block_sums[:, idx] / widths[:, None]
        stderr = bm.std(axis=0, ddof=1) / np.sqrt(nb)
    else:
        stderr = np.full(len(idx), np.nan)
    regime = classify(lam, tol, None if nb < 2 else stderr, at_rest=at_rest, conserved=conserved)
    full = subspace == "full" and len(idx) == len(meta.get("names") or ())  # Kaplan-Yorke needs every exponent
    return LyapunovResult(lam, rec_t, running, stderr, kaplan_yorke(lam) if full else float("nan"), regime, subspace,
                          blocks=nb, at_rest=at_rest, kaplan_yorke_stderr=kaplan_yorke_error(lam, stderr) if full
                          else float("nan"), **meta)


def _start(system, params, x0, h):
    p = system.check_parameters(params)
    h = system.check_step(h)
    x = system.check_state(np.zeros(system.n_states) if x0 is None else x0, "x0").copy()
    return p, h, x


def lyapunov_spectrum(system, params, n: int | None = None, *, t_transient: float = 1000.0,
                      t_end: float = 11000.0, h: float = 1e-3, x0=None, renorm_every: float | None = None,
                      blocks: int = 10, tol: float = DEFAULT_TOL, Q0=None, conserved: int = 0,
                      method: str = "rk4", rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL,
                      quiet: bool | None = None) -> LyapunovResult:
    """The ``n`` largest Lyapunov exponents (default all) of x' = f(x, p) from ``x0`` (zeros);
    ``conserved`` as in :func:`stickslip.regimes.classify`; ``quiet`` turns the progress bar off.

    The state is integrated alone to ``t_transient``; state and n tangent vectors (``Q0``:
    n_states x n, default the first n unit vectors) from there to ``t_end``, with QR
    re-orthonormalisation every ``renorm_every`` (default :data:`RENORM_EVERY`; keep (l_1 - l_n) * renorm_every
    well below ~30 so the smallest exponents stay resolved in double precision).
    ``method="cvodes"``: the same by CVODES and its sensitivities (:func:`cvodes_exponents`, with
    ``rtol``, ``atol``; default renorm_every 2 tau; ``h`` only sets the grid of the times)."""
    N = system.n_states
    if n is None:
        n = N
    if not (isinstance(n, (int, np.integer)) and 1 <= n <= N):
        raise ParameterError(f"n={n!r} exponents requested; allowed: 1 <= n <= {N} (the state dimension)")
    if not (isinstance(conserved, (int, np.integer)) and 0 <= conserved < n):
        raise ParameterError(f"conserved={conserved!r} is invalid; allowed: an integer 0 <= conserved < n={n}")
    if check_choice("method", method, ("rk4", "cvodes")) == "cvodes":
        given = {} if renorm_every is None else {"renorm_every": renorm_every}  # else cvodes_exponents' own
        return cvodes_exponents(system, params, n, t_transient=t_transient, t_end=t_end, x0=x0, Q0=Q0, blocks=blocks,
                                tol=tol, rtol=rtol, atol=atol, h=h, conserved=conserved, **given)
    renorm_every = RENORM_EVERY if renorm_every is None else renorm_every
    p, h, x = _start(system, params, x0, h)
    n_tr, nsteps, m = _check_times(t_transient, t_end, h, renorm_every, blocks)
    _transient(system, x, p, h, n_tr)
    Q = np.zeros((N, N))
    if Q0 is None:
        Q[:n, :n] = np.eye(n)
    else:
        Q0 = np.asarray(Q0, float)
        if Q0.shape != (N, n):
            raise StateError(f"Q0 has shape {Q0.shape}; expected ({N}, {n})")
        Q[:, :n] = Q0
    qr_block(Q, slice(0, n))
    parts = _benettin(system, p, x, Q, h, nsteps, m, n, n, blocks=blocks, t0=n_tr * h, quiet=quiet)
    return finish_spectrum(*parts, nsteps * h, slice(0, n), tol, "full", _meta(system, h, n_tr, nsteps, m, x),
                           _at_rest(system, x, p), conserved)


@dataclass(repr=False)  # LyapunovResult's one-line repr
class TransverseResult(LyapunovResult):
    """Transverse exponents (``exponents``) plus ``tangential``: the in-manifold exponents of the
    synchronised motion itself (a LyapunovResult), from the same run."""

    tangential: LyapunovResult | None = None

    def to_dict(self) -> dict:
        d = super().to_dict()
        d["tangential"] = self.tangential.to_dict() if self.tangential is not None else None
        return d


def transverse_exponents(system, params, groups=None, *, t_transient: float = 1000.0, t_end: float = 11000.0,
                         h: float = 1e-3, x0=None, renorm_every: float = 0.1, blocks: int = 10,
                         tol: float = DEFAULT_TOL, n: int | None = None, quiet: bool | None = None) -> TransverseResult:
    """Lyapunov exponents transverse to the synchronisation manifold x_I = x_II (= x_III ...).

    As jitcode's ``jitcode_transversal_lyap`` (groups of equivalent states): the motion is kept
    exactly on the manifold (x0 and, after every block, x are projected onto it, x <- (x + Px)/2,
    for n subsystems the average over the orbit of the cyclic shift P) and the tangent vectors
    are restricted to the transverse subspace (P v = -v for two; the members' deviations from
    their mean for n, :func:`stickslip.symmetry.orbit_deviation`), re-projected every block.  The
    in-manifold subspace is carried along in the remaining columns, giving the tangential
    exponents (``.tangential``) of the synchronised orbit from the same run.  Needs identical
    subsystems (:func:`stickslip.symmetry.is_equivariant`), else ParameterError.  ``n``: how many
    transverse exponents (default all: (subsystems - 1) per group)."""
    groups = system.groups if groups is None else groups
    names = system.state_names
    pairs = check_groups(names, groups)
    if not pairs:
        raise StateError("transverse_exponents needs at least one group")
    p, h, x = _start(system, params, x0, h)
    if not is_equivariant(system, p, groups):
        raise ParameterError("the subsystems are not identical at these parameters (f(Px) != P f(x)); "
                             "the synchronisation manifold is not invariant: set the I and II "
                             "parameters equal (e.g. V0=..., k=...)")
    n_tr, nsteps, m = _check_times(t_transient, t_end, h, renorm_every, blocks)
    perm, order = swap_permutation(names, groups), group_order(names, groups)
    Bs, Ba = symmetry_bases(names, groups)
    na, ns = Ba.shape[1], Bs.shape[1]
    if n is None:
        n = na
    if not (isinstance(n, (int, np.integer)) and 1 <= n <= na):
        raise ParameterError(f"n={n!r} transverse exponents requested; allowed: 1 <= n <= {na}")
    x[:] = orbit_average(x, perm, order)
    _transient(system, x, p, h, n_tr)
    x[:] = orbit_average(x, perm, order)
    Q = np.zeros((len(names), len(names)))
    Q[:, :na], Q[:, na:] = Ba, Bs
    parts = _benettin(system, p, x, Q, h, nsteps, m, na, na + ns, perm=perm, blocks=blocks, t0=n_tr * h, quiet=quiet,
                      order=order)
    return _transverse_result(parts, nsteps * h, na, na + ns, n, tol, _meta(system, h, n_tr, nsteps, m, x),
                              _at_rest(system, x, p))


def _meta(system, h: float, n_tr: int, nsteps: int, m: int, x: np.ndarray) -> dict:
    """The run's description in a result: step, times (tau), interval, final state, names."""
    return dict(h=h, t_transient=n_tr * h, t_end=(n_tr + nsteps) * h, renorm_every=m * h, x_final=x.copy(),
                names=list(system.state_names))


def _transverse_result(parts, span: float, split: int, ncol: int, keep: int, tol: float, meta: dict,
                       rest: bool) -> TransverseResult:
    """The TransverseResult of a run whose columns [0, split) were transverse and [split, ncol)
    in-manifold (``parts`` as :func:`_benettin` returns them): the ``keep`` largest transverse
    exponents, all the tangential ones."""
    trans = finish_spectrum(*parts, span, np.arange(split), tol, "transverse", meta, rest)
    tang = finish_spectrum(*parts, span, np.arange(split, ncol), tol, "tangential", meta, rest)
    fields = {k: getattr(trans, k) for k in trans.__dataclass_fields__}
    fields.update(exponents=trans.exponents[:keep], running=trans.running[:, :keep], stderr=trans.stderr[:keep])
    fields["kaplan_yorke"] = fields["kaplan_yorke_stderr"] = float("nan")  # not a full spectrum
    fields["regime"] = classify(fields["exponents"], tol, None if trans.blocks < 2 else fields["stderr"],
                                at_rest=rest)
    return TransverseResult(**fields, tangential=tang)


# ---- batches: the Benettin loop in SIMD lanes ---------------------------------------------------


@dataclass
class _Member:
    """A batch member: parameters, state (after the transient), its own tangent columns ``Q0``
    (n_states, k + n): k transverse ones (k = 0: the full spectrum) then n."""

    p: np.ndarray
    x: np.ndarray
    Q0: np.ndarray
    n: int
    k: int

    @property
    def split(self) -> int:
        """The boundary of the two column groups (:func:`_benettin`'s ``split``)."""
        return self.k if self.k else self.n


def _per_member(name: str, value, size: int, low: int, high: int) -> list[int]:
    """One integer per member, from one integer or a sequence of them."""
    values = [value] * size if np.ndim(value) == 0 else list(value)
    if len(values) != size:
        raise ParameterError(f"{name} has {len(values)} entries for {size} members; allowed: one integer "
                             f"or one per member")
    return [check_integer(f"{name}[{i}]", v, low=low, high=high) for i, v in enumerate(values)]


def _members(system, params_list, n, transverse, groups, x0, Q0=None) -> tuple[list[_Member], np.ndarray | None, int]:
    """The checked members of a batch, the swap permutation (None without transverse members) and
    its order (the number of subsystems); ``Q0``: None or one (n_states, k + n) array of tangent
    columns per member."""
    size, names = len(params_list), system.state_names
    ks = _per_member("transverse", transverse, size, 0, system.n_states)
    perm = Bs = Ba = None
    order = 2
    if any(ks):
        if not check_groups(names, groups):
            raise StateError("transverse exponents need at least one group")
        perm = np.ascontiguousarray(swap_permutation(names, groups), dtype=np.int64)
        order = group_order(names, groups)
        Bs, Ba = symmetry_bases(names, groups)
    ns = _per_member("n", n, size, 1, system.n_states)
    many = np.ndim(x0) == 2 or (isinstance(x0, (list, tuple)) and len(x0) > 0
                                and (isinstance(x0[0], Mapping) or np.ndim(x0[0]) == 1))
    x0s = list(x0) if many else [x0] * size
    if len(x0s) != size:
        raise StateError(f"x0 has {len(x0s)} states for {size} members; allowed: one state or one per member")
    if Q0 is not None and len(Q0) != size:
        raise StateError(f"Q0 has {len(Q0)} entries for {size} members; allowed: one (n_states, k + n) array each")
    members = []
    for i, (params, k, nn, x) in enumerate(zip(params_list, ks, ns, x0s)):
        p = system.check_parameters(params)
        x = system.check_state(x, f"x0[{i}]").copy()
        if k:
            if k > Ba.shape[1] or nn > Bs.shape[1]:
                raise ParameterError(f"member {i}: transverse={k}, n={nn} requested; allowed: transverse <= "
                                     f"{Ba.shape[1]} and n <= {Bs.shape[1]} (the subspace dimensions)")
            if not is_equivariant(system, p, groups):
                raise ParameterError(f"member {i}: the subsystems are not identical at these parameters "
                                     f"(f(Px) != P f(x)); transverse exponents need equal I and II parameters")
            x[:] = orbit_average(x, perm, order)
            q = np.hstack([Ba[:, :k], Bs[:, :nn]])
        else:
            q = np.eye(system.n_states)[:, :nn]
        if Q0 is not None and Q0[i] is not None:
            given = np.asarray(Q0[i], float)
            if given.shape != q.shape or not np.all(np.isfinite(given)):
                raise StateError(f"Q0[{i}] has shape {given.shape}; allowed: finite, ({q.shape[0]}, {q.shape[1]}) "
                                 f"(transverse then in-manifold columns, as a result's Q_final)")
            q = given.copy()
        members.append(_Member(p, x, q, nn, k))
    return members, perm, order


def _transients(system, members: list[_Member], h: float, n_tr: int, perm, order: int = 2) -> None:
    """The state alone to step n_tr (in lanes when the system has them), then transverse
    members projected on the manifold again."""
    if n_tr and system.batched:
        W = system.lanes
        for start in range(0, len(members), W):
            block = members[start:start + W]
            lanes = block + [block[-1]] * (W - len(block))
            X = np.ascontiguousarray(np.stack([mem.x for mem in lanes], axis=1))
            P = np.ascontiguousarray(np.stack([mem.p for mem in lanes], axis=1))
            status, done = np.zeros(W, dtype=np.int64), 0
            while done < n_tr:
                k = min(CHUNK_STEPS, n_tr - done)
                if system.run_lanes(X, P, h, k, k + 1, 1, None, 0, status):
                    lane = int(np.flatnonzero(status)[0])
                    raise SimulationError(f"the transient of batch member {start + lane} diverged at tau = "
                                          f"{(done + status[lane]) * h:.6g}; try a smaller step than h = {h}")
                done += k
            for b, mem in enumerate(block):
                mem.x[:] = X[:, b]
    elif n_tr:
        for mem in members:
            _transient(system, mem.x, mem.p, h, n_tr)
    for mem in members:
        if mem.k:
            mem.x[:] = orbit_average(mem.x, perm, order)


def _lanes_block(system, members: list[_Member], idx: list[int], h: float, nsteps: int, m: int, blocks: int,
                 t0: float, perm, bar, every: int | None = None) -> dict[int, tuple]:
    """Members ``idx`` (at most ``system.lanes``; padded with copies of the last) through the
    compiled lanes loop (:meth:`System.tangent_qr_lanes`).  Returns per member the
    :func:`_benettin` parts, the final state, the final columns and (``every`` steps given) the
    record of its states at steps 0, every, 2 every, ... (records, n_states)."""
    W, N = system.lanes, system.n_states
    lanes = [members[i] for i in idx + [idx[-1]] * (W - len(idx))]
    ncol = max(mem.Q0.shape[1] for mem in lanes)
    X = np.ascontiguousarray(np.stack([mem.x for mem in lanes], axis=1))
    P = np.ascontiguousarray(np.stack([mem.p for mem in lanes], axis=1))
    Q, used = np.zeros((ncol, N, W)), np.zeros((ncol, W), dtype=np.int64)
    for b, mem in enumerate(lanes):  # extra columns stay zero and unused: they change nothing
        Q[:mem.Q0.shape[1], :, b] = mem.Q0.T
        used[:mem.Q0.shape[1], b] = 1
    split = np.array([mem.split for mem in lanes], dtype=np.int64)
    project = np.array([mem.k > 0 for mem in lanes], dtype=np.int64)
    mk, logs, status = np.full(W, m, dtype=np.int64), np.zeros((ncol, W)), np.zeros(W, dtype=np.int64)
    out = np.empty((len(idx), nsteps // every + 1, N)) if every else None

    def advance(done: int, k: int) -> None:
        record = None if out is None else \
            (every - done % every, every, out, done // every + 1) if done else (0, every, out, 0)
        if system.tangent_qr_lanes(X, Q, P, h, k, m, mk, split, used, perm if project.any() else None, project,
                                   (SPREAD_MAX, SPREAD_MIN), logs, status, record):
            b = int(np.flatnonzero(status)[0])
            raise _tangent_failure(int(status[b]), t0 + (done + abs(int(status[b]))) * h, h,
                                   f" of batch member {idx[min(b, len(idx) - 1)]}")

    rec_t, rec_v, sums, widths = _benettin_loop(advance, logs, h, nsteps, m, blocks, t0, bar)
    return {i: ((logs[:, b].copy(), rec_t, rec_v[:, :, b], sums[:, :, b], widths), X[:, b].copy(),
                Q[:members[i].Q0.shape[1], :, b].T.copy(), None if out is None else out[b]) for b, i in enumerate(idx)}


def _scalar_member(system, mem: _Member, h: float, nsteps: int, m: int, blocks: int, t0: float, perm,
                   order: int = 2) -> tuple:
    """One member through :func:`_benettin` (the compiled scalar loop, or Python on CasADi's VM)."""
    N, ncol = system.n_states, mem.Q0.shape[1]
    Q = np.zeros((N, N))
    Q[:, :ncol] = mem.Q0
    x = mem.x.copy()
    parts = _benettin(system, mem.p, x, Q, h, nsteps, m, mem.split, ncol, perm=perm if mem.k else None,
                      blocks=blocks, t0=t0, quiet=True, order=order)
    return parts, x, Q[:, :ncol].copy(), None


def _run_members(system, members: list[_Member], h: float, nsteps: int, m: int, blocks: int, t0: float, perm,
                 quiet, order: int = 2, every: int | None = None) -> dict[int, tuple]:
    """Every member's :func:`_benettin` parts, final state and columns and (``every`` given) state
    record: blocks of ``system.lanes`` members in the lanes loop on all cores, or member by member
    without it (or with transverse members of more than two subsystems, ``order`` > 2: the lanes
    project with a swap).  A block of one member runs the scalar compiled loop instead (a padded
    block costs ~1.7x that for one member), unless it records (only the lanes loop does)."""
    lanes = system.batched and not (perm is not None and order > 2)
    if every and not lanes:
        raise ParameterError(f"record_every={every!r} needs the compiled lanes kernel (system.batched) and at most "
                             f"two subsystems; allowed here: record_every=None")
    if not lanes:
        return {i: _scalar_member(system, mem, h, nsteps, m, blocks, t0, perm, order) for i, mem in enumerate(members)}
    W = system.lanes
    chunks = [list(range(i, min(i + W, len(members)))) for i in range(0, len(members), W)]

    def run(c: list[int]) -> dict[int, tuple]:
        if len(c) == 1 and not every:
            part = {c[0]: _scalar_member(system, members[c[0]], h, nsteps, m, blocks, t0, perm)}
            if bar is not None:
                bar.update(nsteps)  # the scalar loop runs without a bar of its own
            return part
        return _lanes_block(system, members, c, h, nsteps, m, blocks, t0, perm, bar, every)

    bar = progress(nsteps * len(chunks), quiet, min_total=1_000_000)
    done: dict[int, tuple] = {}
    with bar if bar is not None else nullcontext(), \
            ThreadPoolExecutor(max_workers=min(len(chunks), os.cpu_count() or 1)) as pool:  # ctypes frees the GIL
        for part in pool.map(run, chunks):
            done.update(part)
    return done


def _member_list(params_list) -> list:
    """``params_list`` as a list, or ParameterError when it is no list of parameter sets."""
    if not isinstance(params_list, (list, tuple, np.ndarray)):
        raise ParameterError(f"params_list={params_list!r:.60} is invalid; allowed: a list of parameter sets "
                             f"(Parameters, dicts such as {{'V0': 0.05}}, vectors or None), one per member")
    return list(params_list)


def largest_exponents_batch(system: System, params_list: Sequence, *, n: int | Sequence[int] = 2,
                            transverse: int | Sequence[int] = 0, groups: Sequence | None = None,
                            t_transient: float = 1000.0, t_end: float = 11000.0, h: float = 1e-3, x0=None,
                            renorm_every: float = 0.1, blocks: int = 10, tol: float = DEFAULT_TOL,
                            Q0: Sequence | None = None, quiet: bool | None = None,
                            record_every: int | None = None) -> list[LyapunovResult | TransverseResult]:
    """The largest Lyapunov exponents of many parameter sets at once: ``system.lanes`` members per
    SIMD block of the compiled Benettin loop, blocks on all cores.

    Parameters
    ----------
    system : System
        The model.
    params_list : sequence of Parameters, dict or vector
        One parameter set per member.
    n : int or sequence of int
        Exponents per member: the ``n`` largest of the full spectrum, or (transverse members) the
        ``n`` largest in-manifold ones (``.tangential``).
    transverse : int or sequence of int
        0: the member gets :func:`lyapunov_spectrum`'s result (``n`` tangent columns); k > 0: it
        gets :func:`transverse_exponents`'s, the k largest transverse exponents, with ``n``
        in-manifold columns carried along (needs identical subsystems; x0 is projected on the manifold).
    groups : list of state-name pairs, optional
        Synchronisation groups (default ``system.groups``).
    t_transient, t_end : float
        The state alone to ``t_transient``, exponents averaged over [t_transient, t_end] (tau).
    h : float
        RK4 step (tau).
    x0 : vector, dict or sequence of them, optional
        Initial state of every member, or one per member (zeros).
    renorm_every : float
        Longest re-orthonormalisation interval (tau); it shrinks per member as in :func:`lyapunov_spectrum`.
    blocks, tol, quiet
        Block averages for the standard errors; the regime tolerance (1/tau); no progress bar.
    Q0 : sequence of arrays, optional
        Per member its tangent columns at t_transient (n_states, k + n), e.g. an earlier result's
        ``Q_final`` with its ``x_final`` as x0: the Benettin run goes on where it stopped (no
        re-alignment transient).  Default: unit vectors (or the manifold's bases).
    record_every : int, optional
        Also record each member's state every that many steps over [t_transient, t_end] as
        ``result.trajectory`` (a :class:`~stickslip.trajectory.Trajectory` with the stiffness
        monitor, as :func:`~stickslip.runs.simulate` records: one run gives both).  Needs the lanes kernel.

    Returns
    -------
    list of LyapunovResult or TransverseResult
        One per member, in order, as the unbatched functions return them (exponents in 1/tau).

    Each lane runs exactly the loop :func:`_benettin` runs for that member alone (its own interval,
    its own columns; other lanes and padding change nothing: bit-identical in any block), so members
    agree with unbatched runs of the same columns to round-off (vectorised tanh).  A block of one
    member, and every member without a compiler, runs alone (:func:`_benettin`).  A failing member
    raises SimulationError naming it."""
    h = system.check_step(h)
    params_list = _member_list(params_list)
    if not params_list:
        return []
    n_tr, nsteps, m = _check_times(t_transient, t_end, h, renorm_every, blocks)
    if record_every is not None:  # the grid every run records on (the last sample the end state)
        plan((n_tr + nsteps) * h, h, n_tr * h, record_every, system.n_states * len(params_list))
    every = record_every
    groups = system.groups if groups is None else groups
    members, perm, order = _members(system, params_list, n, transverse, groups, x0, Q0)
    _transients(system, members, h, n_tr, perm, order)
    done = _run_members(system, members, h, nsteps, m, blocks, n_tr * h, perm, quiet, order, every)
    out = []
    for i, mem in enumerate(members):
        parts, x, q, rec = done[i]
        meta, rest = _meta(system, h, n_tr, nsteps, m, x), _at_rest(system, x, mem.p)
        out.append(_transverse_result(parts, nsteps * h, mem.k, mem.k + mem.n, mem.k, tol, meta, rest) if mem.k
                   else finish_spectrum(*parts, nsteps * h, slice(0, mem.n), tol, "full", meta, rest))
        out[-1].Q_final = q
        if every:
            out[-1].trajectory = _recorded(system, mem, rec, h, n_tr, nsteps, every)
    return out


def _recorded(system, mem: _Member, rec: np.ndarray, h: float, n_tr: int, nsteps: int, every: int) -> Trajectory:
    """A member's state record of the Benettin run (from step n_tr) as a Trajectory with the
    metadata and stiffness monitor of :func:`stickslip.runs.simulate`."""
    t = (n_tr + every * np.arange(len(rec))) * h
    meta = run_metadata(system, mem.p, mem.x, h=h, t_end=(n_tr + nsteps) * h, t_transient=n_tr * h,
                        record_every=every, method="rk4")
    meta["stiffness"] = step_adequacy(system, mem.p, rec, h, t=t)
    return Trajectory(t, rec, list(system.state_names), meta)
