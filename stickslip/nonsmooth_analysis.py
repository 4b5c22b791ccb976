"""Lyapunov exponents and Poincare sections of the dry-friction flow eps = 0 (eqs. 34-38 without
regularisation), from the event-driven integration of :mod:`stickslip.nonsmooth`.

Lyapunov exponents: each mode's variational equations Q' = J(x) Q (J = df/dx of the mode field,
differentiated by CasADi from the generated SX functions) are integrated with the state; at
every event the tangent vectors are mapped by the saltation matrix
S = I + (f+ - f-) grad(g)^T / (grad(g)^T f-) (:meth:`DryFriction.saltation`; Mueller 1995,
"Calculation of Lyapunov exponents for dynamic systems with discontinuities", Chaos Solitons
Fractals 5(9), 1671-1681; Leine & Nijmeijer 2004, "Dynamics and Bifurcations of Non-Smooth
Mechanical Systems", Springer, ch. 7; di Bernardo et al. 2008, "Piecewise-smooth Dynamical
Systems", Springer), and re-orthonormalised by QR every ``renorm_every`` as in
:mod:`stickslip.lyapunov` (Benettin / Shimada-Nagashima), with block-average standard errors.

Sticking collapses a direction: at slip -> stick S removes the relative-velocity component of
every perturbation (rank N - 1), so an orbit that sticks has an exponent -inf in exact
arithmetic (two when both contacts stick at once, as on the synchronous manifold).  They are the
smallest of a full spectrum (n = N); each renormalisation interval with a stick event adds
log|R_ii| = log(2.2e-16) at most (the round-off floor ``FLOOR_LOG``), so their computed values
are bounds (below ~ -36 stick events per tau), flagged by ``collapsed``.

Exponents are per unit of dimensionless time tau (1/tau).
"""
from __future__ import annotations

import math
from contextlib import nullcontext
from dataclasses import dataclass, fields

import numpy as np

from .errors import ParameterError, SimulationError, StateError
from .lyapunov import LyapunovResult, finish_spectrum, qr_block
from .nonsmooth import DryFriction, Plane, Settings, integrate_modes
from .regimes import DEFAULT_TOL
from .sections import Section, linear_form
from .support import check_integer, check_number, progress
from .system import System

#: a renormalisation with log|R_ii| below this (|R_ii| < 1e-10) marks column i as collapsed by sticking
COLLAPSE_LOG = math.log(1e-10)
#: log|R_ii| of a collapsed column (exactly 0 when sticking projects it out) counts as this: the
#: round-off floor of double precision, so a collapsed exponent is a finite bound, not -inf
FLOOR_LOG = math.log(np.finfo(float).eps)


@dataclass(repr=False)
class DryLyapunovResult(LyapunovResult):
    """A LyapunovResult of the dry-friction flow, plus ``collapsed`` (how many of the smallest
    exponents are -inf in exact arithmetic: directions removed by sticking), ``events`` (how
    many events the averaged span crossed) and the static coefficient ``mu_s``."""

    collapsed: int = 0
    events: int = 0
    mu_s: list | None = None

    def __repr__(self) -> str:
        base = super().__repr__().replace("LyapunovResult(", "DryLyapunovResult(eps = 0, ", 1)
        return f"{base[:-1]}; {self.collapsed} collapsed by sticking (-inf), {self.events} events)"

    def to_dict(self) -> dict:
        return {**super().to_dict(), "collapsed": self.collapsed, "events": self.events, "mu_s": self.mu_s,
                "method": "variational equations with saltation matrices"}


def _start(system: System, params, x0, mu_s, rtol, atol, method, t_transient, t_end):
    """(model, settings, state and mode at t_transient, t_transient, t_end), checked, after the
    transient (state alone)."""
    t_end = check_number("t_end", t_end, low=0, low_open=True)
    t_transient = check_number("t_transient", t_transient, low=0)
    if not t_transient < t_end:
        raise ParameterError(f"t_transient={t_transient!r} is invalid; allowed: 0 <= t_transient < t_end={t_end}")
    s = Settings(method, rtol, atol)
    model = DryFriction(system, params, mu_s)
    x = system.check_state(x0, "x0").copy()
    mode = model.initial_mode(x)
    if t_transient > 0:
        x, mode, _, _ = integrate_modes(model, x, mode, 0.0, t_transient, s)
    return model, s, x, mode, t_transient, t_end


def _tangents(N: int, n, Q0) -> np.ndarray:
    """The N x n starting tangent vectors: ``Q0`` orthonormalised, or the first n unit vectors."""
    n = N if n is None else check_integer("n", n, low=1, high=N)
    if Q0 is None:
        return np.eye(N)[:, :n].copy()
    Q = np.array(Q0, float)
    if Q.shape != (N, n):
        raise StateError(f"Q0 has shape {Q.shape}; expected ({N}, {n})")
    qr_block(Q, slice(0, n))
    return Q


def _intervals(model: DryFriction, s: Settings, x: np.ndarray, mode: tuple, Q: np.ndarray, t0: float, dt: float,
               edges: np.ndarray, quiet):
    """State, mode and tangent vectors Q (in place) over edges[-1] intervals of dt from tau = t0,
    QR after each: (x, mode, summed logs, block sums (blocks between ``edges``), the lowest log
    per column, record times, running estimates, number of events)."""
    m, n = int(edges[-1]), Q.shape[1]
    logs, block_sums, lowest = np.zeros(n), np.zeros((len(edges) - 1, n)), np.zeros(n)
    rec_v, n_events = np.empty((m, n)), 0
    bar = progress(m, quiet, min_total=200, unit="interval", desc="dry Lyapunov")
    with bar if bar is not None else nullcontext():
        for k in range(m):
            x, mode, _, events = integrate_modes(model, x, mode, t0 + k * dt, t0 + (k + 1) * dt, s, tangent=Q)
            inc = qr_block(Q, slice(0, n))
            if not np.all(np.isfinite(Q)) or np.any(np.isnan(inc) | (inc == np.inf)):
                raise SimulationError(f"tangent vectors degenerated at tau = {t0 + (k + 1) * dt:.6g}; try a "
                                      f"shorter renorm_every than {dt:g}")
            inc = np.maximum(inc, FLOOR_LOG)
            logs += inc
            block_sums[np.searchsorted(edges, k, side="right") - 1] += inc
            lowest = np.minimum(lowest, inc)
            n_events += len(events)
            rec_v[k] = logs / ((k + 1) * dt)
            if bar is not None:
                bar.update(1)
    return x, mode, logs, block_sums, lowest, t0 + dt * np.arange(1, m + 1), rec_v, n_events


def dry_lyapunov_spectrum(system: System, params, n: int | None = None, *, t_transient: float = 1000.0,
                          t_end: float = 3000.0, h: float = 1e-3, x0=None, renorm_every: float = 1.0,
                          blocks: int = 10, tol: float = DEFAULT_TOL, Q0=None, conserved: int = 0,
                          mu_s=None, rtol: float = 1e-10, atol: float = 1e-12, method: str = "DOP853",
                          quiet: bool | None = None) -> DryLyapunovResult:
    """The ``n`` largest Lyapunov exponents (default all, 1/tau) of the dry-friction flow eps = 0
    from ``x0`` (zeros) at tau = 0, averaged over [t_transient, t_end] (see the module).

    The state alone is integrated to ``t_transient``; state and n tangent vectors (``Q0``,
    default the first n unit vectors) from there on, mode by mode (SciPy ``method``, ``rtol``,
    ``atol``), with saltation matrices at the events (located to 1e-12 tau) and QR every
    ``renorm_every`` tau.  ``mu_s``: static coefficient (default f_+(0+), mu0 for the paper,
    eqs. 35-36); ``tol``, ``conserved`` as in :func:`stickslip.regimes.classify`; ``h`` is
    recorded only (the steps are adaptive); ``quiet`` turns the progress bar off.  Cost: ~N + 1
    times a :func:`~stickslip.nonsmooth.simulate_dry` run of the same span."""
    h = System.check_step(h)
    renorm_every = check_number("renorm_every", renorm_every, low=0, low_open=True)
    check_integer("blocks", blocks, low=1)
    model, s, x, mode, t_transient, t_end = _start(system, params, x0, mu_s, rtol, atol, method, t_transient, t_end)
    N = system.n_states
    Q = _tangents(N, n, Q0)
    n = Q.shape[1]
    check_integer("conserved", conserved, low=0, high=n - 1)
    m = max(1, int(round((t_end - t_transient) / renorm_every)))
    dt = (t_end - t_transient) / m
    edges = np.linspace(0, m, max(1, min(blocks, m)) + 1).round().astype(int)
    x, mode, logs, block_sums, lowest, rec_t, rec_v, n_events = _intervals(model, s, x, mode, Q, t_transient, dt,
                                                                           edges, quiet)
    f = model.numeric(mode)[0](x)[0]
    meta = dict(h=h, t_transient=t_transient, t_end=t_end, renorm_every=dt, x_final=x.copy(),
                names=list(system.state_names))
    res = finish_spectrum(logs, rec_t, rec_v, block_sums, np.diff(edges) * dt, t_end - t_transient,
                  slice(0, n), tol, "full", meta, bool(np.linalg.norm(f) <= 1e-9 * (1 + np.linalg.norm(x))),
                  conserved)
    return DryLyapunovResult(**{fl.name: getattr(res, fl.name) for fl in fields(LyapunovResult)},
                             collapsed=int(np.count_nonzero(lowest < COLLAPSE_LOG)), events=n_events,
                             mu_s=model.mu_s.tolist())


def dry_poincare_section(system: System, params, plane, value: float = 0.0, direction: int = +1, *,
                         t_transient: float = 0.0, t_end: float = 1000.0, x0=None, mu_s=None,
                         rtol: float = 1e-10, atol: float = 1e-12, method: str = "DOP853",
                         quiet: bool | None = None) -> Section:
    """Crossings of ``plane . x = value`` by the dry-friction flow eps = 0 in [t_transient, t_end]
    (tau) from ``x0`` (zeros) at tau = 0.

    ``plane``: a state name, a {name: coefficient} mapping or a coefficient vector;
    ``direction``: +1 (c . x increasing), -1 (decreasing) or 0 (both).  Each crossing is found on
    the mode's dense output and polished like an event (Newton with re-integration, to 1e-12
    tau), so the points carry the modes' tolerances ``rtol``, ``atol``.  ``mu_s`` as in
    :func:`~stickslip.nonsmooth.simulate_dry`; ``quiet`` is accepted for the common signature."""
    if direction not in (-1, 0, 1):
        raise ParameterError(f"direction={direction!r} is invalid; allowed: +1, -1 or 0")
    value = check_number("value", value)
    c = linear_form(system.state_names, plane)
    model, s, x, mode, t_transient, t_end = _start(system, params, x0, mu_s, rtol, atol, method, t_transient, t_end)
    found = Plane(c, value, int(direction))
    _, _, _, events = integrate_modes(model, x, mode, t_transient, t_end, s, plane=found)
    pts = np.array(found.points) if found.points else np.zeros((0, system.n_states))
    return Section(np.array(found.t), pts, list(system.state_names), c, value, int(direction),
                   {"interpolation": "event-driven modes' dense output, polished by Newton (1e-12 tau)",
                    "eps": 0.0, "mu_s": model.mu_s.tolist(), "events": len(events), "rtol": s.rtol, "atol": s.atol})
