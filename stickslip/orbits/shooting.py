"""Periodic orbits by (multiple) shooting, and their Floquet multipliers.

The orbit x(tau + T) = x(tau) is split into M segments of duration T/M, each integrated by the
compiled RK4 tangent loop (``System.tangent_steps``) with a fixed number N of steps, so the step
is exactly T/(M N) and the period is exact.  The unknowns are the segment starts x_0 .. x_{M-1}
and T; the equations are

    phi_{T/M}(x_i) - x_{i+1 mod M} = 0   (i = 0 .. M-1),     f(x_ref) . (x_0 - x_ref) = 0,

the last one a phase condition (the orbit crosses the hyperplane through a reference point
orthogonal to the flow there).  Newton's method uses the exact derivatives of the discrete map:
the segment monodromies M_i from the tangent run and the period column f(phi_{T/M}(x_i)) / M.
The monodromy matrix of the orbit is M_{M-1} ... M_0; its eigenvalues are the Floquet
multipliers.  One of them is 1 (the flow direction); its computed distance from 1 is the
accuracy check reported with every orbit.

For two identical subsystems (``system.groups``) a synchronous orbit (x_I = x_II all along)
has a monodromy that commutes with the I <-> II swap: it splits into the in-phase block (motion
within the synchronisation manifold) and the anti-phase (transverse) block, whose multipliers
decide whether synchronous periodic motion is stable.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import lu_factor, lu_solve

from ..errors import ConvergenceError, ParameterError, SimulationError, StateError
from ..support import SavedResult, check_integer, check_number, html_pre
from ..symmetry import group_order, is_equivariant, swap_permutation, symmetry_bases, synchronise


#: Largest shooting tolerance accepted (relative max-norm residual): a looser one returns seeds.
MAX_TOL = 1e-2
#: A solution's period must be at least this many of the largest RK4 steps ``h`` ...
MIN_PERIOD_STEPS = 10
#: ... and at least this fraction of the seed's period guess (else Newton slid towards T = 0).
MIN_PERIOD_FRACTION = 0.1
#: A solution whose states vary by less than this along it (relative to 1 + max|x|) is an equilibrium.
MIN_AMPLITUDE = 1e-8


def check_period(period) -> float:
    """A finite period > 0 (units of tau), else ParameterError naming it."""
    if not (isinstance(period, (int, float, np.floating)) and math.isfinite(period) and period > 0):
        raise ParameterError(f"period={period!r} is invalid; allowed: a finite number > 0 (units of tau)")
    return float(period)


class Shooting:
    """The discretised multiple-shooting problem at fixed parameters ``p``: ``n_segments``
    segments of ``steps`` RK4 steps each (the step is T / (n_segments * steps))."""

    def __init__(self, system, p: np.ndarray, n_segments: int, steps: int) -> None:
        self.system, self.p = system, p
        self.m, self.steps = check_integer("n_segments", n_segments, low=1), check_integer("steps", steps, low=1)
        self.n = system.n_states

    @classmethod
    def for_period(cls, system, p, n_segments: int, period: float, h: float) -> Shooting:
        """Steps per segment chosen so that the step is at most ``h`` for this period."""
        n_segments = check_integer("n_segments", n_segments, low=1)
        steps = max(1, math.ceil(period / (n_segments * system.check_step(h)) - 1e-9))
        return cls(system, p, n_segments, steps)

    def flow(self, x: np.ndarray, T: float, p: np.ndarray | None = None, samples: int = 0):
        """phi_{T/M}(x): one segment, plain RK4 (no tangent); with ``samples``, also about that
        many states along the segment (its ends included), as (end, records)."""
        y = np.array(x, float)
        h, p = T / (self.m * self.steps), self.p if p is None else p
        if samples:
            every = max(1, self.steps // samples)
            rec = np.empty((self.steps // every + 1, self.n))
            status = self.system.run_steps(y, p, h, self.steps, 0, every, rec)
        else:
            rec, status = None, self.system.run_steps(y, p, h, self.steps, self.steps + 1, 1, None)
        if status:
            y[:] = np.nan
        return (y, rec) if samples else y

    def tangent(self, x: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
        """phi_{T/M}(x) and its derivative (the segment's monodromy)."""
        y = np.array(x, float)
        Q = np.eye(self.n)
        if self.system.tangent_steps(y, Q, self.p, T / (self.m * self.steps), self.steps):
            y[:] = np.nan
        return y, Q

    def residual(self, X: np.ndarray, T: float, samples: int = 0):
        """phi(x_i) - x_{i+1}, flattened (M n,); with ``samples``, also about that many states
        along the whole orbit, as (residual, profile)."""
        if not samples:
            ends = np.array([self.flow(x, T) for x in X])
            return (ends - np.roll(X, -1, axis=0)).ravel()
        runs = [self.flow(x, T, samples=max(1, samples // self.m)) for x in X]
        ends = np.array([e for e, _ in runs])
        return (ends - np.roll(X, -1, axis=0)).ravel(), np.concatenate([rec for _, rec in runs])

    def evaluate(self, X: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
        """Residual (M n,), Jacobian (M n, M n + 1) in (x_0..x_{M-1}, T) and the segment monodromies."""
        m, n = self.m, self.n
        D = np.zeros((m * n, m * n + 1))
        r = np.empty(m * n)
        mono = []
        for i, x in enumerate(X):
            y, Q = self.tangent(x, T)
            rows = slice(i * n, (i + 1) * n)
            j = (i + 1) % m
            r[rows] = y - X[j]
            D[rows, i * n:(i + 1) * n] += Q
            D[rows, j * n:(j + 1) * n] -= np.eye(n)
            D[rows, -1] = self.system.rhs(y, self.p) / m if np.all(np.isfinite(y)) else np.nan
            mono.append(Q)
        return r, D, mono

    def profile(self, X: np.ndarray, T: float, samples: int = 200) -> np.ndarray:
        """About ``samples`` states along the orbit (one plain run per segment), shape (k, n)."""
        return self.residual(X, T, samples)[1]


# ---- Floquet analysis --------------------------------------------------------------------------


def _by_modulus(mu: np.ndarray) -> np.ndarray:
    return mu[np.lexsort((-np.imag(mu), -np.abs(mu)))].astype(complex)


def _pairs(mu) -> list[list[float]] | None:
    return None if mu is None else [[float(np.real(v)), float(np.imag(v))] for v in mu]


def symmetric_split(system, p: np.ndarray, x: np.ndarray, groups=None) -> tuple | None:
    """(perm, B_s, B_a) when the system has groups of subsystems, is equivariant at p (for more
    than two: the synchronous manifold and its transverse subspace invariant) and x is synchronous
    (x = P x to 1e-9 relative; P the swap, or the cyclic shift of more), else None.  The solvers
    keep their iterates synchronous with :func:`~stickslip.symmetry.synchronise` and split the
    monodromy in the bases (B_s, B_a), in which it is block-diagonal."""
    groups = system.groups if groups is None else groups
    if not groups or group_order(system.state_names, groups) < 2:
        return None
    perm = swap_permutation(system.state_names, groups)
    if np.max(np.abs(x - x[perm])) > 1e-9 * (1 + np.max(np.abs(x))) or not is_equivariant(system, p, groups):
        return None
    Bs, Ba = symmetry_bases(system.state_names, groups)
    return perm, Bs, Ba


@dataclass
class PeriodicOrbit(SavedResult):
    """A periodic orbit x(tau + T) = x(tau) of the discretised flow (RK4, step ``h`` = T / steps).

    ``x0``: state at the phase point; ``segments``: the M shooting segment starts (M, n);
    ``period`` T (tau); ``monodromy`` (n, n); ``multipliers``: its eigenvalues by decreasing
    modulus; ``trivial_multiplier_error``: ``|mu - 1|`` of the one nearest 1 (the accuracy check);
    ``stable``: every other multiplier inside the unit circle.  ``in_phase_multipliers`` /
    ``anti_phase_multipliers``: the blocks of a synchronous orbit (None otherwise);
    ``synchronisation_stable``: every anti-phase multiplier inside the unit circle (None when
    not synchronous).  ``residual``: max-norm of the shooting residual."""

    x0: np.ndarray
    period: float
    monodromy: np.ndarray
    multipliers: np.ndarray
    trivial_multiplier_error: float
    stable: bool
    residual: float
    segments: np.ndarray
    h: float
    steps: int
    iterations: int = 0  # Jacobians (tangent runs) evaluated before the confirming one
    in_phase_multipliers: np.ndarray | None = None
    anti_phase_multipliers: np.ndarray | None = None
    synchronisation_stable: bool | None = None
    params: np.ndarray | None = None
    segment_monodromies: list = field(default_factory=list, repr=False)
    names: list[str] = field(default_factory=list)

    @property
    def synchronous(self) -> bool:
        return self.in_phase_multipliers is not None

    @property
    def nontrivial_multipliers(self) -> np.ndarray:
        i = int(np.argmin(np.abs(self.multipliers - 1)))
        return np.delete(self.multipliers, i)

    def to_dict(self) -> dict:
        """JSON-ready; multipliers as [re, im] pairs."""
        return {"period": float(self.period), "x0": [float(v) for v in self.x0],
                "state": dict(zip(self.names, map(float, self.x0))),
                "multipliers": _pairs(self.multipliers),
                "in_phase_multipliers": _pairs(self.in_phase_multipliers),
                "anti_phase_multipliers": _pairs(self.anti_phase_multipliers),
                "stable": bool(self.stable), "synchronous": self.synchronous,
                "synchronisation_stable": self.synchronisation_stable,
                "trivial_multiplier_error": float(self.trivial_multiplier_error),
                "residual": float(self.residual), "h": float(self.h), "steps": int(self.steps),
                "segments": len(self.segments), "iterations": int(self.iterations)}

    def __repr__(self) -> str:
        lead = self.nontrivial_multipliers
        lines = [f"PeriodicOrbit: period {self.period:.10g} tau, {'stable' if self.stable else 'unstable'}"
                 + (f", synchronous ({'transversally stable' if self.synchronisation_stable else 'transversally unstable'})"
                    if self.synchronous else ""),
                 f"  residual {self.residual:.1e}, |trivial multiplier - 1| = {self.trivial_multiplier_error:.1e}, "
                 f"{len(self.segments)} segment(s), h = {self.h:.3g}, {self.iterations + 1} tangent run(s)"]
        for label, mu in (("in-phase", self.in_phase_multipliers), ("anti-phase", self.anti_phase_multipliers),
                          (None, None if self.synchronous else lead)):
            if mu is not None and len(mu):
                shown = ", ".join(f"{abs(v):.4g}{'∠%.3g' % np.angle(v) if abs(v.imag) > 1e-12 else ''}"
                                  for v in mu[:4])
                lines.append(f"  {label + ' ' if label else ''}|multipliers| (largest): {shown}")
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        return html_pre(repr(self))


def floquet(system, p: np.ndarray, X: np.ndarray, T: float, monodromies: list[np.ndarray], residual: float,
            steps: int, iterations: int = 0, groups=None) -> PeriodicOrbit:
    """The PeriodicOrbit of converged segment starts ``X`` and period ``T`` (multipliers,
    stability, in-phase / anti-phase split)."""
    Mo = np.eye(system.n_states)
    for Q in monodromies:
        Mo = Q @ Mo
    mu = _by_modulus(np.linalg.eigvals(Mo))
    i = int(np.argmin(np.abs(mu - 1)))
    err = float(abs(mu[i] - 1))
    rest = np.delete(mu, i)
    stable = bool(np.all(np.abs(rest) < 1))
    sym = anti = sync_stable = None
    split = symmetric_split(system, p, X[0], groups)
    if split is not None:
        _, Bs, Ba = split
        sym, anti = _by_modulus(np.linalg.eigvals(Bs.T @ Mo @ Bs)), _by_modulus(np.linalg.eigvals(Ba.T @ Mo @ Ba))
        sync_stable = bool(np.all(np.abs(anti) < 1))
    return PeriodicOrbit(X[0].copy(), float(T), Mo, mu, err, stable, float(residual), X.copy(), T / (steps * len(X)),
                         steps * len(X), iterations, sym, anti, sync_stable, p.copy(), monodromies,
                         list(system.state_names))


# ---- Newton ------------------------------------------------------------------------------------


def _scale(X: np.ndarray) -> float:
    return 1.0 + float(np.max(np.abs(X)))


def _line_search(shoot: Shooting, X, T, dz, nr, perm):
    """Backtracking along the Newton direction dz until the residual decreases; None if it never does."""
    lam = 1.0
    while dz[-1] * lam <= -0.5 * T:  # keep the period positive
        lam /= 2
    while lam > 1e-3:
        Xn = X + lam * dz[:-1].reshape(X.shape)
        if perm is not None:
            Xn = synchronise(Xn, perm)
        Tn = T + lam * dz[-1]
        rn = shoot.residual(Xn, Tn)
        if np.all(np.isfinite(rn)) and np.max(np.abs(rn)) < (1 - 1e-4 * lam) * nr:
            return Xn, Tn, rn
        lam /= 2
    return None


def newton(shoot: Shooting, X: np.ndarray, T: float, x_ref: np.ndarray, f_ref: np.ndarray, tol: float,
           maxiter: int, perm: np.ndarray | None = None):
    """Damped Newton on the shooting equations plus the phase condition f_ref . (x_0 - x_ref) = 0.

    Each Jacobian (one tangent run) is reused for chord steps (plain runs only) while they
    reduce the residual at least fourfold; the solution is confirmed by a tangent run, whose
    monodromies are returned.  Returns (X, T, residual, monodromies, Jacobians evaluated);
    ConvergenceError (with the smallest residual reached) when it does not converge.
    ``perm``: keep X synchronous (x = P x)."""
    n, best = shoot.n, math.inf
    for it in range(maxiter + 1):
        r, D, mono = shoot.evaluate(X, T)
        nr = float(np.max(np.abs(r))) if np.all(np.isfinite(r)) else math.inf
        best = min(best, nr)
        if not np.isfinite(nr):
            break
        if nr <= tol * _scale(X):
            return X, T, nr, mono, it
        A = np.vstack([D, np.concatenate([f_ref, np.zeros(D.shape[1] - n)])])
        try:
            lu = lu_factor(A)
        except (ValueError, np.linalg.LinAlgError):
            break
        for _ in range(maxiter):
            step = _line_search(shoot, X, T, lu_solve(lu, -np.concatenate([r, [f_ref @ (X[0] - x_ref)]])), nr, perm)
            if step is None:
                break
            X, T, rn = step
            nrn = float(np.max(np.abs(rn)))
            best = min(best, nrn)
            if nrn <= 1e-3 * tol * _scale(X) or nrn > 0.25 * nr:  # polished below tol, or slow
                break
            r, nr = rn, nrn
        if step is None:
            break
    raise ConvergenceError(f"the periodic-orbit Newton iteration did not converge: smallest residual "
                           f"{best:.3e} (tolerance {tol:g} x {_scale(X):.3g}) after {it} Jacobian(s); "
                           f"try a better seed (state, period) or more segments", best)


def _seed_segments(system, shoot: Shooting, x0, T: float) -> np.ndarray:
    x0 = np.asarray(x0, float)
    if x0.ndim == 2:
        if x0.shape != (shoot.m, system.n_states):
            raise StateError(f"x0 has shape {x0.shape}; expected ({system.n_states},) or "
                             f"({shoot.m}, {system.n_states}) segment starts")
        for i, row in enumerate(x0):
            system.check_state(row, f"x0[{i}]")
        return x0.copy()
    X = [system.check_state(x0, "x0")]
    for _ in range(shoot.m - 1):
        X.append(shoot.flow(X[-1], T))
        if not np.all(np.isfinite(X[-1])):
            raise SimulationError(f"the seed run from x0 diverged within one period T = {T:g}")
    return np.array(X)


def check_orbit(shoot: Shooting, X: np.ndarray, T: float, guess: float, h: float, residual: float) -> None:
    """Refuse (ConvergenceError, with the reason) a converged solution that is no periodic orbit:
    a period below ``MIN_PERIOD_STEPS`` steps of ``h`` or ``MIN_PERIOD_FRACTION`` of the guess
    (Newton slid towards T = 0), or states that vary by less than ``MIN_AMPLITUDE`` (relative) or
    ten residuals along it (an equilibrium)."""
    floor = max(MIN_PERIOD_STEPS * h, MIN_PERIOD_FRACTION * guess)
    if T < floor:
        raise ConvergenceError(f"Newton converged to a degenerate solution of period T = {T:.3g} tau, below the "
                               f"floor {floor:.3g} (max of {MIN_PERIOD_STEPS} steps of h = {h:g} and "
                               f"{MIN_PERIOD_FRACTION:g} x the period guess {guess:g}): not a periodic orbit; "
                               f"give a period guess nearer the orbit's return time", residual)
    amplitude = float(np.max(np.ptp(shoot.profile(X, T), axis=0)))
    floor = max(MIN_AMPLITUDE * _scale(X), 10 * residual)
    if amplitude < floor:
        raise ConvergenceError(f"Newton converged to an equilibrium, not a periodic orbit: the states vary by "
                               f"{amplitude:.3g} along it (at least {floor:.3g} needed); seed from a point on "
                               f"a cycle (or use orbit_from_hopf)", residual)


def periodic_orbit(system, params, x0, period: float, *, n_segments: int = 1, h: float = 1e-3,
                   tol: float = 1e-10, maxiter: int = 30, groups=None) -> PeriodicOrbit:
    """A periodic orbit near the seed (``x0``, ``period``) by Newton's method on the (multiple)
    shooting equations with an orthogonality phase condition.

    Parameters
    ----------
    system, params : the model and its Parameters (or parameter vector).
    x0 : a state on (near) the orbit, shape (n,), or the ``n_segments`` segment starts (M, n).
    period : the period guess T > 0 (tau).
    n_segments : M; more segments hold unstable orbits and long stick phases.
    h : the largest RK4 step (tau); the step used is T / (M N) with N steps per segment fixed
        from the seed, so the period is exact.
    tol : residual max-norm tolerance, relative to ``1 + max|x|``; in (0, ``MAX_TOL``].
    maxiter : Jacobians (tangent runs) allowed, >= 1.
    groups : synchronisation groups (default ``system.groups``): a synchronous seed is kept
        synchronous and its multipliers are split into in-phase and anti-phase blocks.

    Raises
    ------
    ConvergenceError
        (with ``.residual``) Newton does not converge, or converges to no periodic orbit
        (:func:`check_orbit`: the period slid towards 0, or an equilibrium).
    ParameterError, StateError
        A bad period, tolerance, parameters or seed.
    """
    p = system.check_parameters(params)
    T = guess = check_period(period)
    tol = check_number("tol", tol, low=0, low_open=True, high=MAX_TOL)
    maxiter = check_integer("maxiter", maxiter, low=1)
    shoot = Shooting.for_period(system, p, n_segments, T, h)
    X = _seed_segments(system, shoot, x0, T)
    split = symmetric_split(system, p, X[0], groups)
    perm = None
    if split is not None and np.max(np.abs(X - X[:, split[0]])) <= 1e-9 * _scale(X):
        perm = split[0]
        X = synchronise(X, perm)
    f_ref = system.rhs(X[0], p)
    if not np.any(f_ref):
        raise StateError("the seed x0 is an equilibrium (f(x0) = 0): no phase condition; seed a "
                         "periodic orbit from a point on it (or use orbit_from_hopf)")
    X, T, res, mono, it = newton(shoot, X, T, X[0].copy(), f_ref, tol, maxiter, perm)
    if T / (shoot.m * shoot.steps) > 1.001 * h:  # the period grew: redo with steps of at most h
        shoot = Shooting.for_period(system, p, n_segments, T, h)
        X, T, res, mono, more = newton(shoot, X, T, X[0].copy(), f_ref, tol, maxiter, perm)
        it += more
    check_orbit(shoot, X, T, guess, h, res)
    return floquet(system, p, X, T, mono, res, shoot.steps, it, groups)
