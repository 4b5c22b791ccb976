"""Poincaré sections: crossings of a hyperplane c . x = value, located to the integrator's order.

Between two bracketing samples the motion is the cubic Hermite interpolant built from the
samples and the right-hand side f there (error O(dt^4), like RK4 itself; SciPy's
CubicHermiteSpline); the crossing is the first root of the resulting cubic in the interval
(``solve``), and the section point is the interpolant evaluated there.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from .errors import ParameterError, StateError
from .runs import simulate
from .stiff import locate_crossings
from .system import System
from .trajectory import Trajectory


@dataclass
class Section:
    """Crossing times ``t`` (k,) and points ``points`` (k, states) of the plane
    ``coefficients . x = value`` in ``direction`` (+1 increasing, -1 decreasing, 0 both)."""

    t: np.ndarray
    points: np.ndarray
    names: list[str]
    coefficients: np.ndarray
    value: float
    direction: int
    meta: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.points[:, self.names.index(name)]
        except ValueError:
            raise StateError(f"unknown state {name!r}; allowed: {self.names}") from None

    def __len__(self) -> int:
        return len(self.t)

    def __repr__(self) -> str:
        plane = " + ".join(f"{c:g} {n}" for c, n in zip(self.coefficients, self.names) if c) or "0"
        way = {1: "increasing", -1: "decreasing", 0: "both ways"}[self.direction]
        span = f", tau in [{self.t[0]:g}, {self.t[-1]:g}]" if len(self.t) else ""
        return f"Section({len(self.t)} crossings of {plane} = {self.value:g} ({way}){span})"

    def _repr_html_(self) -> str:
        return f"<b>Section</b>: {self!r}".replace("Section(", "(", 1)

    def to_dict(self) -> dict:
        return {"t": self.t.tolist(), "points": self.points.tolist(), "names": self.names,
                "coefficients": self.coefficients.tolist(), "value": self.value, "direction": self.direction}


def local_maxima(t: np.ndarray, y: np.ndarray, amp_tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """Times and values of the strict local maxima of a sampled series, refined by a parabola
    through each maximum and its neighbours.  A (numerically) constant series -- a fixed
    point -- gives its one value at the last time."""
    y = np.asarray(y, float)
    if y.size < 3 or np.ptp(y) <= amp_tol * max(1.0, float(np.max(np.abs(y)))):
        return np.array([t[-1]]), np.array([y[-1] if y.size else np.nan])
    i = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
    if i.size == 0:
        return np.empty(0), np.empty(0)
    a, b, c = y[i - 1], y[i], y[i + 1]
    den = a - 2 * b + c
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(den != 0, 0.5 * (a - c) / den, 0.0)
    s = np.clip(s, -1, 1)
    dt = t[1] - t[0]
    return t[i] + s * dt, b - 0.25 * (a - c) * s


def linear_form(names, plane) -> np.ndarray:
    """Coefficient vector of a state name, a {name: coefficient} mapping or a vector."""
    names = list(names)
    c = np.zeros(len(names))
    if isinstance(plane, str):
        if plane not in names:
            raise StateError(f"unknown state {plane!r} for the section; allowed: {names}")
        c[names.index(plane)] = 1.0
    elif isinstance(plane, Mapping):
        for k, v in plane.items():
            if k not in names:
                raise StateError(f"unknown state {k!r} in the section's linear form; allowed: {names}")
            c[names.index(k)] = float(v)
    else:
        try:
            c = np.asarray(plane, dtype=float).ravel()
        except (TypeError, ValueError):
            raise StateError(f"section plane {plane!r} is invalid; allowed: a state name, "
                             f"a {{name: coefficient}} mapping or {len(names)} coefficients") from None
        if c.shape != (len(names),):
            raise StateError(f"section coefficients have shape {c.shape}; expected ({len(names)},) "
                             f"for states {names}")
    if not np.all(np.isfinite(c)) or not np.any(c):
        raise StateError(f"section coefficients {c.tolist()} are invalid; allowed: finite, not all zero")
    return c


def _resolve(source, system, params, sim_kwargs):
    """(trajectory, system, parameter vector) from the accepted kinds of source."""
    if isinstance(source, Trajectory):
        traj = source
        if system is None:
            packaged = System.load()
            if list(traj.names) != packaged.state_names:
                raise ParameterError("this trajectory is not of the packaged model; pass system=<System>")
            system = packaged
        if params is None:
            pd = traj.meta.get("parameters")
            if not pd:
                raise ParameterError("the trajectory carries no parameters; pass params=")
            try:
                params = [pd[n] for n in system.parameter_names]
            except KeyError as exc:
                raise ParameterError(f"the trajectory's parameters lack {exc}; pass params=") from None
        if list(traj.names) != system.state_names:
            raise StateError(f"trajectory states {traj.names} are not the system's {system.state_names}")
        return traj, system, system.check_parameters(params)
    if isinstance(source, tuple):
        if len(source) not in (2, 3):
            raise ParameterError("source tuple must be (system, params) or (system, params, simulate_kwargs)")
        system, params = source[0], source[1]
        if len(source) == 3:
            sim_kwargs = {**dict(source[2]), **sim_kwargs}
    elif isinstance(source, System):
        system = source
        if params is None:
            raise ParameterError("poincare_section(system, ...) needs params=")
    else:
        raise ParameterError(f"poincare_section source {type(source).__name__} is invalid; allowed: a "
                             f"Trajectory, (system, params[, simulate_kwargs]) or a System with params=")
    traj = simulate(system, params, **sim_kwargs)
    return traj, system, system.check_parameters(params)


def _rhs_many(system, X: np.ndarray, p: np.ndarray) -> np.ndarray:
    """f at each row of X (k, n) -> (k, n), with one mapped CasADi call."""
    if len(X) == 0:
        return np.zeros_like(X)
    f = system.function("rhs").map(len(X))
    return np.asarray(f(X.T, np.repeat(p[:, None], len(X), axis=1))).T.reshape(X.shape)


def _hermite_crossings(system, p, t, x, c, value, k) -> tuple[np.ndarray, np.ndarray]:
    """Crossing times (K,) and points (K, n) of ``c . x = value`` in the intervals [t[k], t[k + 1]]
    (each bracketing a sign change): the cubic Hermite interpolant of the samples and the
    right-hand side f there (:class:`scipy.interpolate.CubicHermiteSpline`, on the bracketing
    samples only), its first root at or after each t[k] (``solve``), evaluated there.  The same
    times to the last bit as the safeguarded Newton this replaced (DESIGN.md, issue 22)."""
    if len(k) == 0:
        return np.zeros(0), np.zeros((0, x.shape[1]))
    idx = np.unique(np.r_[k, k + 1])
    f = _rhs_many(system, x[idx], p)
    g, dg = x[idx] @ c - value, f @ c
    roots = np.sort(CubicHermiteSpline(t[idx], g, dg).solve(0.0, extrapolate=False))
    tc = roots[np.minimum(np.searchsorted(roots, t[k]), len(roots) - 1)] if len(roots) else np.full(len(k), np.nan)
    for j in np.flatnonzero(~((tc >= t[k]) & (tc <= t[k + 1]))):  # a root solve() rounded out of its bracket
        tc[j] = _root_in(t, idx, g, dg, int(k[j]))
    return tc, CubicHermiteSpline(t[idx], x[idx], f)(tc)


def _root_in(t: np.ndarray, idx: np.ndarray, g: np.ndarray, dg: np.ndarray, k: int) -> float:
    """The crossing in [t[k], t[k + 1]] from that interval's own cubic (g, dg at the samples
    ``idx``): a sample exactly on the plane, else the cubic's root inside the bracket, else the
    secant's (a root that rounding put just outside)."""
    a, b = np.searchsorted(idx, [k, k + 1])
    if g[b] == 0 or g[a] == 0:
        return float(t[k + 1] if g[b] == 0 else t[k])
    r = CubicHermiteSpline(t[[k, k + 1]], g[[a, b]], dg[[a, b]]).solve(0.0, extrapolate=False)
    r = r[(r >= t[k]) & (r <= t[k + 1])]
    return float(r[0]) if len(r) else float(t[k] - g[a] * (t[k + 1] - t[k]) / (g[b] - g[a]))


def _run_steps(system, p: np.ndarray, y0: np.ndarray, M: int, h: float) -> np.ndarray:
    """(K, M + 1, n): each row of y0 and its next M RK4 steps of length h, in lanes blocks of
    ``system.lanes`` rows (else the scalar loop); NaN past a step that turned non-finite (a lanes
    block stops there: its other rows too).  The same bits as the run where single runs and lanes
    agree bit for bit (AVX2, ``tests/test_lanes_flags.py``), else to round-off."""
    K, n = y0.shape
    out = np.full((K, M + 1, n), np.nan)
    status = np.zeros(system.lanes if system.batched else 1, dtype=np.int64)
    if not system.batched:
        for i in range(K):
            system.run_steps(y0[i].copy(), p, h, M, 0, 1, out[i])
        return out
    W = system.lanes
    P = np.ascontiguousarray(np.repeat(p[:, None], W, axis=1))
    for i in range(0, K, W):
        rows = list(range(i, min(i + W, K)))
        X = np.ascontiguousarray(y0[rows + [rows[-1]] * (W - len(rows))].T)
        system.run_lanes(X, P, h, M, 0, 1, out[i:i + len(rows)], 0, status)
    return out


def _last_step(system, p, X, s, c, value, h, iterations: int = 6):
    """Newton on s in [0, h] for c . RK4_s(X) = value (one mapped CasADi call per step and f)."""
    K = len(X)
    step, f = system.function("rk4_step").map(K), system.function("rhs").map(K)
    P, X0 = np.repeat(p[:, None], K, axis=1), X.T.copy()
    for _ in range(iterations):
        Y = np.asarray(step(X0, P, s[None, :]))
        d = c @ np.asarray(f(Y, P))
        with np.errstate(divide="ignore", invalid="ignore"):
            ds = np.where(d != 0, (c @ Y - value) / d, 0.0)
        s = np.clip(s - ds, 0.0, h)
        if np.all(np.abs(ds) <= 1e-15 * (1 + s)):
            break
    return s, np.asarray(step(X0, P, s[None, :])).T.reshape(X.shape)


def _refine_steps(system, p, y0, sigma, c, value, h, M: int, direction: int, max_bytes: int = 2**26):
    """The crossings after the samples y0 as the run itself made them: its own M RK4 steps of
    length h from each (:func:`_run_steps`, at most ``max_bytes`` of steps at a time), the first
    step over the plane in ``direction``, and Newton on the length of that last step
    (:func:`_last_step`); rows whose steps show no crossing (a run not made by this kernel, or
    steps that turned non-finite) get :func:`_refine`'s sub-steps."""
    sigma, pts, X, j = sigma.copy(), np.zeros_like(y0), np.zeros_like(y0), np.full(len(y0), -1)
    s0 = np.zeros(len(y0))
    chunk = max(1, max_bytes // ((M + 1) * y0.shape[1] * 8))
    for i in range(0, len(y0), chunk):
        run = _run_steps(system, p, y0[i:i + chunk], M, h)
        g = run @ c - value
        a, b = g[:, :-1], g[:, 1:]
        up, down = (a < 0) & (b >= 0), (a > 0) & (b <= 0)
        hit = up if direction == 1 else down if direction == -1 else up | down
        rows = np.flatnonzero(hit.any(axis=1))
        jr = np.argmax(hit[rows], axis=1)
        ga, gb = a[rows, jr], b[rows, jr]
        X[i + rows], j[i + rows], s0[i + rows] = run[rows, jr], jr, h * ga / (ga - gb)
    found = j >= 0
    if found.any():
        s, pts[found] = _last_step(system, p, X[found], s0[found], c, value, h)
        sigma[found] = j[found] * h + s
    if not found.all():
        sigma[~found], pts[~found] = _refine(system, p, y0[~found], sigma[~found], c, value, h)
    return sigma, pts


def _refine(system, p, y0, sigma, c, value, h, iterations: int = 4):
    """Newton on sigma in c . Phi_sigma(y0) = value, Phi by M equal RK4 sub-steps <= h
    (one mapped CasADi call per sub-step for all crossings at once)."""
    K = len(y0)
    M = max(1, int(np.ceil(np.max(sigma) / h - 1e-9)) if np.max(sigma) > 0 else 1)
    step = system.function("rk4_step").map(K)
    f = system.function("rhs").map(K)
    P = np.repeat(p[:, None], K, axis=1)
    X0 = y0.T.copy()
    sigma = sigma.copy()
    X = X0
    for _ in range(iterations):
        X = X0
        hs = (sigma / M)[None, :]
        for _m in range(M):
            X = step(X, P, hs)
        X = np.asarray(X)
        g = c @ X - value
        d = c @ np.asarray(f(X, P))
        with np.errstate(divide="ignore", invalid="ignore"):
            ds = np.where(d != 0, g / d, 0.0)
        sigma = sigma - ds
        if np.all(np.abs(ds) <= 1e-15 * (1 + np.abs(sigma))):
            break
    X = X0
    hs = (sigma / M)[None, :]
    for _m in range(M):
        X = step(X, P, hs)
    return sigma, np.asarray(X).T.reshape(y0.shape)


def poincare_section(source, plane, value: float = 0.0, direction: int = +1, system=None, params=None,
                     t_from: float | None = None, refine: bool = True, **simulate_kwargs) -> Section:
    """Crossings of ``plane . x = value`` by a trajectory.

    ``source``: a Trajectory (``system`` default: the packaged model when the state names
    match; ``params`` default: the trajectory's metadata), or ``(system, params)`` /
    ``(system, params, simulate_kwargs)``, or a System with ``params=`` — these are run with
    :func:`stickslip.runs.simulate` (``simulate_kwargs``: t_end, h, x0, t_transient,
    record_every).  ``plane``: a state name, a {name: coefficient} mapping or a coefficient
    vector.  ``direction``: +1 (c.x increasing through ``value``), -1 (decreasing) or 0 (both).
    ``t_from``: ignore crossings before this time.

    ``refine`` (default): after the Hermite estimate, polish each crossing so that the points carry
    the integrator's own accuracy: for an RK4 run, its own steps from the left sample (the same bits)
    and Newton on the length of the last one; for a ``method="cvodes"`` run, CVODES at the run's
    tolerances, to 1e-12 tau; otherwise RK4 sub-steps no longer than h and Newton on the time.  Linear
    event functions work the same way: stick/slip transitions of contact j are the crossings of
    ``dX_j2 = V_j0`` (``plane="dX_I2", value=V0``)
    (``refine=False``: the Hermite estimate alone, error O(dt^4) in the sample spacing dt)."""
    if direction not in (-1, 0, 1):
        raise ParameterError(f"direction={direction!r} is invalid; allowed: +1, -1 or 0")
    if not (isinstance(value, (int, float, np.floating)) and np.isfinite(value)):
        raise ParameterError(f"value={value!r} is invalid; allowed: a finite number")
    names = source.names if isinstance(source, Trajectory) else (
        source[0].state_names if isinstance(source, tuple) else getattr(source, "state_names", None))
    if names is None:
        raise ParameterError(f"poincare_section source {type(source).__name__} is invalid; allowed: a "
                             f"Trajectory, (system, params[, simulate_kwargs]) or a System with params=")
    c = linear_form(names, plane)  # validate before any simulation
    traj, system, p = _resolve(source, system, params, simulate_kwargs)
    t, x = traj.t, traj.x
    g = x @ c - value
    a, b = g[:-1], g[1:]
    if direction == 1:
        hit = (a < 0) & (b >= 0)
    elif direction == -1:
        hit = (a > 0) & (b <= 0)
    else:
        hit = ((a < 0) & (b >= 0)) | ((a > 0) & (b <= 0))
    k = np.flatnonzero(hit)
    if t_from is not None:
        k = k[t[k + 1] >= t_from]
    tc, pts = _hermite_crossings(system, p, t, x, c, value, k)
    if refine and len(k):
        y0, sig = x[k], tc - t[k]
        if traj.meta.get("method") == "cvodes":  # located by the integrator that made the run
            sig, pts = locate_crossings(system, p, y0, sig, c, value, traj.meta["rtol"], traj.meta["atol"],
                                        upper=t[k + 1] - t[k], guess=pts)
        else:
            h, every = traj.meta.get("h"), traj.meta.get("record_every")
            own_steps = h and every and np.allclose(t[k + 1] - t[k], every * h, rtol=1e-6, atol=0)
            if traj.meta.get("method") == "rk4" and own_steps:
                sig, pts = _refine_steps(system, p, y0, sig, c, value, float(h), int(every), direction)
            else:
                sig, pts = _refine(system, p, y0, sig, c, value, float(h or np.median(t[k + 1] - t[k]) / 10))
        tc = t[k] + sig
    if t_from is not None:
        keep = tc >= t_from
        tc, pts = tc[keep], pts[keep]
    return Section(tc, pts, list(traj.names), c, float(value), int(direction),
                   {"samples": len(t), "interpolation": "cubic Hermite with f at the bracketing samples"})
