"""Continuation of limit cycles by pseudo-arclength in (orbit, period, parameter).

The unknowns z = (x_0 .. x_{M-1}, T, lambda) satisfy the multiple-shooting equations and the
phase condition of :mod:`.shooting` (n M + 1 equations) plus the arclength condition
t . W (z - z_prev) = ds, with t the unit tangent of the branch at the previous point in the
weighted norm W (segment states 1/M each, period (0.1/T_0)^2, parameter 1).  The parameter column
of the Jacobian is a forward difference (one plain run per segment, once per step); the
corrector's chord iterations reuse the Jacobian of the previous point (plain runs only), and one
tangent run at the solution gives the monodromy.  Between
consecutive points a change in the multipliers outside the unit circle marks, per block
(in-phase / anti-phase for a synchronous orbit): a real multiplier through +1 (fold of cycles,
or a symmetry-breaking branch point in the anti-phase block), through -1 (period doubling), a
complex pair (Neimark-Sacker); a change of sign of d lambda / ds is a fold.  Every one is
located along the arclength (regula falsi, Illinois variant, inside a bisection
bracket).  Branches start from a computed orbit, from a Hopf point (critical
eigenvector) or from a period doubling (the doubled orbit).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import lu_factor, lu_solve

from ..equilibria import fixed_points
from ..errors import ConvergenceError, ParameterError
from ..params import Parameters
from ..support import html_pre
from ..symmetry import synchronise
from .seeds import critical_pair, first_lyapunov_coefficient, hopf_cycle_seed
from .shooting import PeriodicOrbit, Shooting, floquet, symmetric_split


def parameter_mask(params: Parameters, name: str) -> tuple[np.ndarray, float]:
    """Which entries of the parameter vector ``name`` (a parameter or group name) sets, and its
    current value (ParameterError for unknown names or a group whose members differ)."""
    sentinel = 1.234567e300
    probe = np.array(params.replace(**{name: sentinel}).values)  # ParameterError for unknown names
    mask = probe == sentinel
    values = set(np.array(params.values)[mask])
    if len(values) != 1:
        raise ParameterError(f"group {name!r} sets parameters whose values differ now ({sorted(values)})")
    return mask, float(values.pop())


@dataclass
class CycleBranch:
    """One branch of periodic orbits in ``param``.

    ``points``: one dict per orbit ({param, "period", "stable", "synchronisation_stable",
    "multipliers", "in_phase_multipliers", "anti_phase_multipliers", "trivial_multiplier_error",
    "residual", "min", "max" (per state over the orbit)}); ``bifurcations``: {"type": "fold" |
    "period_doubling" or "neimark_sacker" or "branch_point", param, "multiplier": [re, im],
    "subspace": "in_phase" or "anti_phase" or None, "transverse", "period", "min", "max",
    "converged"};
    ``stopped``: why the branch ended; ``orbits``: the PeriodicOrbit of every point, and
    ``special``: the PeriodicOrbit at every bifurcation (for branch switching)."""

    param: str
    points: list[dict]
    bifurcations: list[dict]
    stopped: str
    orbits: list[PeriodicOrbit] = field(default_factory=list, repr=False)
    special: list[PeriodicOrbit] = field(default_factory=list, repr=False)
    origin: str = ""
    start: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"kind": "cycle", "param": self.param, "origin": self.origin, "start": self.start, "points": self.points,
                "bifurcations": self.bifurcations, "stopped": self.stopped}

    def __repr__(self) -> str:
        if not self.points:
            return f"CycleBranch in {self.param}: no points ({self.stopped})"
        v = [q[self.param] for q in self.points]
        lines = [f"CycleBranch in {self.param} ({self.origin}): {len(self.points)} orbits, {self.param} "
                 f"{min(v):.6g} .. {max(v):.6g}, period {self.points[0]['period']:.6g} .. "
                 f"{self.points[-1]['period']:.6g}; stopped: {self.stopped}"]
        for b in self.bifurcations:
            lines.append(f"  {b['type']:16s} {self.param} = {b[self.param]:.8g}  multiplier "
                         f"{complex(*b['multiplier']):.4g} ({b['subspace']})")
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        return html_pre(repr(self))


def _blocks(orbit: PeriodicOrbit) -> dict:
    if orbit.synchronous:
        return {"in_phase": orbit.in_phase_multipliers, "anti_phase": orbit.anti_phase_multipliers}
    return {None: orbit.multipliers}


def _signature(orbit: PeriodicOrbit) -> dict:
    """Per block: multipliers outside the unit circle, counted as (real > 1, real < -1, complex);
    the trivial multiplier (nearest 1, in the block holding the flow direction) and any other
    multiplier of that block within 1e-3 of 1 (a fold, found from d lambda / ds instead) are
    left out."""
    out = {}
    for key, mu in _blocks(orbit).items():
        if key != "anti_phase":
            mu = np.delete(mu, int(np.argmin(np.abs(mu - 1))))
        near1 = np.abs(mu - 1) <= 1e-3 if key != "anti_phase" else np.zeros(len(mu), bool)
        mu = mu[(np.abs(mu) > 1) & ~near1]  # a second in-phase multiplier near 1: a fold, see d lambda / ds
        real = (np.abs(mu.imag) <= 1e-10 * np.abs(mu)) | ((np.abs(np.angle(mu)) < 1e-3) & (mu.real > 0))
        out[key] = (int(np.sum(real & (mu.real > 0))), int(np.sum(real & (mu.real < 0))), int(np.sum(~real)))
    return out


_TYPES = ("fold", "period_doubling", "neimark_sacker")


class _Continuer:
    """Shooting problem in (X, T, lambda) with the arclength condition; one corrector at a time."""

    def __init__(self, system, params: Parameters, param: str, n_segments: int, h: float, tol: float,
                 T0: float, split, groups=None) -> None:
        self.system, self.param, self.m, self.h, self.tol = system, param, n_segments, h, tol
        self.perm, self.groups = (None if split is None else split[0]), groups
        self.mask, _ = parameter_mask(params, param)
        self.p0 = params.vector()
        self.n = system.n_states
        self.w = np.concatenate([np.full(self.n * n_segments, 1.0 / n_segments), [(0.1 / T0) ** 2, 1.0]])

    def p(self, lam: float) -> np.ndarray:
        q = self.p0.copy()
        q[self.mask] = lam
        return self.system.check_parameters(q)

    def unpack(self, z):
        return z[:-2].reshape(self.m, self.n), float(z[-2]), float(z[-1])

    def evaluate(self, z, steps, ref, dcol):
        X, T, lam = self.unpack(z)
        shoot = Shooting(self.system, self.p(lam), self.m, steps)
        r, D, mono = shoot.evaluate(X, T)
        if dcol is None:  # forward difference from the tangent run's own segment ends
            d = 1e-7 * (1 + abs(lam))
            up = Shooting(self.system, self.p(lam + d), self.m, steps)
            ends = r + np.roll(X, -1, axis=0).ravel()
            dcol = np.append((np.concatenate([up.flow(x, T) for x in X]) - ends) / d, 0.0)
        x_ref, f_ref = ref
        G = np.concatenate([r, [f_ref @ (X[0] - x_ref)]])
        DG = np.zeros((len(G), len(z)))
        DG[:-1, :-1] = D
        DG[-1, :self.n] = f_ref
        DG[:, -1] = dcol
        return G, DG, mono, dcol, shoot

    def correct(self, z0, t, ds, ref, DG0=None, maxiter: int = 8):
        """Corrector from the predictor z0 + ds t: chord iterations with ``DG0`` (the Jacobian at
        z0; plain runs only), then Newton with tangent runs (at once when the chord stalls or
        DG0 is None) ending with one tangent run at the solution for its multipliers and
        Jacobian.  Returns (z, DG, orbit, shooting, profile (states along the orbit)) or None."""
        steps = max(1, math.ceil(z0[-2] / (self.m * self.h)))
        pred = self._symmetrise(z0 + ds * t)  # else a predictor already converged keeps t's asymmetric round-off
        z, prof = self._chord(pred, z0, t, ds, ref, DG0, steps, maxiter) if DG0 is not None else (None, None)
        sol = self._newton(pred if z is None else z, z0, t, ds, ref, steps, maxiter)
        if sol is None:
            return None
        if sol[2].iterations or prof is None:  # Newton moved the point: a new profile
            prof = sol[3].profile(sol[2].segments, sol[2].period)
        return (*sol, prof)

    def _symmetrise(self, z):
        if self.perm is not None:
            Xs = z[:-2].reshape(self.m, self.n)
            z[:-2] = synchronise(Xs, self.perm).ravel()
        return z

    def _chord(self, z, z0, t, ds, ref, DG0, steps, maxiter):
        A = np.vstack([DG0, t * self.w])
        A[-2, :] = 0.0
        A[-2, :self.n] = ref[1]  # this step's phase condition
        try:
            lu = lu_factor(A)
        except (ValueError, np.linalg.LinAlgError):
            return None, None
        prev = math.inf
        for _ in range(maxiter):
            X, T, lam = self.unpack(z)
            if T <= 0:
                return None, None
            r, prof = Shooting(self.system, self.p(lam), self.m, steps).residual(X, T, samples=200)
            res = float(np.max(np.abs(r))) if np.all(np.isfinite(r)) else math.inf
            if res <= self.tol * (1 + np.max(np.abs(X))):
                return z, prof
            if not res < 0.5 * prev:
                return None, None
            prev = res
            b = np.concatenate([r, [ref[1] @ (X[0] - ref[0]), (t * self.w) @ (z - z0) - ds]])
            z = self._symmetrise(z - lu_solve(lu, b))
        return None, None

    def _newton(self, z, z0, t, ds, ref, steps, maxiter):
        dcol, prev = None, math.inf
        for it in range(maxiter + 1):
            if z[-2] <= 0:
                return None
            G, DG, mono, dcol, shoot = self.evaluate(z, steps, ref, dcol)
            if not np.all(np.isfinite(G)) or not np.all(np.isfinite(DG)):
                return None
            X, T, lam = self.unpack(z)
            res = float(np.max(np.abs(G[:-1])))
            if it and res > 0.1 * prev:  # slow: the reused parameter column is stale
                G, DG, mono, dcol, shoot = self.evaluate(z, steps, ref, None)
            prev = res
            if res <= self.tol * (1 + np.max(np.abs(X))) and abs(G[-1]) <= 1e-8 * (1 + np.max(np.abs(X))):
                orbit = floquet(self.system, shoot.p, X, T, mono, res, steps, it, self.groups)
                return z, DG, orbit, shoot
            A = np.vstack([DG, t * self.w])
            b = -np.concatenate([G, [(t * self.w) @ (z - z0) - ds]])
            try:
                z = self._symmetrise(z + np.linalg.solve(A, b))
            except np.linalg.LinAlgError:
                return None
        return None

    def tangent(self, DG, t_prev):
        A = np.vstack([DG, t_prev * self.w])
        b = np.zeros(len(A)); b[-1] = 1.0
        t = np.linalg.lstsq(A, b, rcond=None)[0] if not np.all(np.isfinite(A)) else np.linalg.solve(A, b)
        t /= math.sqrt(t @ (self.w * t))
        return t if t @ (self.w * t_prev) > 0 else -t

    def ref(self, z):
        X, _, lam = self.unpack(z)
        return X[0].copy(), self.system.rhs(X[0], self.p(lam))


def _point(c: _Continuer, z, orbit: PeriodicOrbit, prof: np.ndarray) -> dict:
    names = c.system.state_names
    d = orbit.to_dict()
    keep = ("period", "stable", "synchronous", "synchronisation_stable", "multipliers", "in_phase_multipliers",
            "anti_phase_multipliers", "trivial_multiplier_error", "residual", "h")
    out = {c.param: float(z[-1]), **{k: d[k] for k in keep}}
    out["min"] = dict(zip(names, map(float, prof.min(axis=0))))
    out["max"] = dict(zip(names, map(float, prof.max(axis=0))))
    return out


def _changes(sa: dict, sb: dict) -> list[tuple]:
    """(block, kind index) of every count that differs between two signatures."""
    return [(key, k) for key in sa if key in sb for k in range(3) if sa[key][k] != sb[key][k]]


#: a located multiplier crossing has abs(mu) - 1 within this (besides its parameter tolerance)
VALUE_TOL = 1e-6
#: at most this many corrections locate one bifurcation (bisection alone: 1e-16 of the step in 53)
MAX_CORRECTIONS = 100


def _bisect(c: _Continuer, za, ta, DGa, ds, ref, same, lam_b: float, tol: tuple[float, float], value,
            ends: tuple[float, float]):
    """Locate the change between the point ``za`` and the one ``ds`` further along ``ta`` (whose
    parameter is ``lam_b``): ``same(z, DG, orbit)`` says whether a point is still on za's side.
    ``value(z, DG, orbit)``, a test function > 0 on za's side (``ends``: its values at both
    ends; NaN where undefined), places the next point by the Illinois variant of regula falsi
    inside the bracket that ``same`` keeps; a plain bisection step instead where the two
    disagree, and after any step that did not halve the bracket (so at most about twice as many
    corrections as bisection).  Stops when the bracket is within tol_s in arclength, or within
    tol_param (relative) in the parameter with the last test value within :data:`VALUE_TOL` of 0
    (on a branch nearly vertical in the parameter, that bracket is met while the orbit is still far
    from the bifurcation); returns the last solution and whether it got there."""
    tol_param, tol_s = tol
    lo, hi, last, f_last = 0.0, 1.0, None, math.inf  # no test value yet: the parameter alone does not stop it
    lam_lo, lam_hi = float(za[-1]), float(lam_b)
    f_lo, f_hi, kept, widths = ends[0], ends[1], 0, [1.0]  # bracket widths after each step

    def done():
        near = abs(lam_hi - lam_lo) <= tol_param * (1 + abs(lam_lo)) and not abs(f_last) > VALUE_TOL
        return near or (hi - lo) * abs(ds) <= tol_s

    while not done() and len(widths) <= MAX_CORRECTIONS:
        mid = 0.5 * (lo + hi)
        if f_lo > 0 > f_hi and (len(widths) < 2 or widths[-1] <= 0.5 * widths[-2]):  # consistent, last step halved
            t = lo + (hi - lo) * f_lo / (f_lo - f_hi)
            mid = min(max(t, lo + 1e-3 * (hi - lo)), hi - 1e-3 * (hi - lo)) if math.isfinite(t) else mid
        if not lo < mid < hi:  # the bracket is at round-off in the arclength
            break
        sol = c.correct(za, ta, mid * ds, ref, DGa)
        if sol is None:
            break
        last, f_mid = sol, value(*sol[:3])
        f_last = f_mid
        if same(*sol[:3]):
            lo, lam_lo, f_lo = mid, float(sol[0][-1]), f_mid
            kept = kept - 1 if kept < 0 else -1
            f_hi = f_hi / 2 if kept <= -2 else f_hi  # Illinois: the end kept twice counts half
        else:
            hi, lam_hi, f_hi = mid, float(sol[0][-1]), f_mid
            kept = kept + 1 if kept > 0 else 1
            f_lo = f_lo / 2 if kept >= 2 else f_lo
        widths.append(hi - lo)
    return last, done()


def _test_value(key, kind: int, sign: float):
    """The bisection test function of a multiplier crossing: sign (abs(mu) - 1) of the crossing
    multiplier of ``key``'s block, NaN when the orbit has no such block or multiplier."""
    def value(z, DG, o):
        return sign * (abs(_crossing(o, key, kind)) - 1) if key in _blocks(o) else math.nan
    return value


def _crossing(orbit: PeriodicOrbit, key, kind: int, near: complex | None = None,
              among: np.ndarray | None = None) -> complex:
    """The multiplier of ``key``'s block of kind 0 (real > 0), 1 (real < 0) or 2 (complex, upper
    half plane when ``near`` is given) nearest the unit circle, or nearest ``near`` (following one
    multiplier from a previous orbit); NaN when there is none of that kind.  ``among``: only
    these candidates of the block (one transverse mode of more than two subsystems)."""
    mu = _blocks(orbit)[key] if among is None else np.asarray(among)
    if key != "anti_phase":
        mu = np.delete(mu, int(np.argmin(np.abs(mu - 1))))
    real = np.abs(mu.imag) <= 1e-10 * np.abs(mu)
    mu = mu[real & (mu.real > 0)] if kind == 0 else mu[real & (mu.real < 0)] if kind == 1 else mu[~real]
    if near is not None:
        mu = mu[mu.imag > 0] if kind == 2 else mu
        return complex(mu[np.argmin(np.abs(mu - near))]) if mu.size else complex("nan")
    return complex(mu[np.argmin(np.abs(np.abs(mu) - 1))]) if mu.size else complex("nan")


def _locate(c, za, ta, DGa, ds, ref, oa, ob, tb, lam_b, tol) -> list[tuple[dict, PeriodicOrbit]]:
    """Bifurcations between two consecutive points (a, b)."""
    found = []
    if ta[-1] * tb[-1] < 0 and max(abs(ta[-1]), abs(tb[-1])) > 1e-6:  # d lambda / ds changed sign
        sol, ok = _bisect(c, za, ta, DGa, ds, ref, lambda z, DG, o: c.tangent(DG, ta)[-1] * ta[-1] > 0,
                          lam_b, (0.0, max(tol[1], 1e-5 * abs(ds))),  # lambda is quadratic in s there
                          lambda z, DG, o: c.tangent(DG, ta)[-1] * math.copysign(1.0, ta[-1]),
                          (abs(ta[-1]), tb[-1] * math.copysign(1.0, ta[-1])))
        if sol is not None and abs(sol[0][-1] - za[-1]) > 1e-9 * (1 + abs(za[-1])):  # not a vertical wiggle
            found.append(({"type": "fold", "subspace": None, "multiplier": [1.0, 0.0], "converged": ok}, sol))
    sa = _signature(oa)
    for key, kind in _changes(sa, _signature(ob)):
        if kind == 0 and key != "anti_phase":
            continue  # folds are found by d lambda / ds (a second multiplier near 1 is not one)
        value = _test_value(key, kind, math.copysign(1.0, abs(_crossing(oa, key, kind)) - 1))
        sol, ok = _bisect(c, za, ta, DGa, ds, ref,
                          lambda z, DG, o, key=key, kind=kind: key in _signature(o) and
                          _signature(o)[key][kind] == sa[key][kind], lam_b, tol, value,
                          (value(None, None, oa), value(None, None, ob)))
        if sol is None:
            continue
        typ = "branch_point" if (kind == 0 and key == "anti_phase") else _TYPES[kind]
        mu = _crossing(sol[2], key, kind)
        found.append(({"type": typ, "subspace": key, "multiplier": [mu.real, mu.imag], "converged": ok}, sol))
    out = []
    names = c.system.state_names
    for b, (z, _, orbit, _, prof) in found:
        b.update({c.param: float(z[-1]), "period": float(z[-2]), "transverse": b["subspace"] == "anti_phase",
                  "min": dict(zip(names, map(float, prof.min(axis=0)))),
                  "max": dict(zip(names, map(float, prof.max(axis=0))))})
        out.append((b, orbit))
    return out


def _follow(c: _Continuer, z0, t0, ds0, *, lo: float, hi: float, ds_max: float, ds_min: float, dlam_max: float,
            max_points: int, max_period: float, tol_param: float, tol_s: float, origin: str) -> CycleBranch:
    """The continuation loop: first corrector from z0 + ds0 t0, then predictor-corrector steps."""
    sol = c.correct(z0, t0, ds0, c.ref(z0 + ds0 * t0))
    if sol is None:
        raise ConvergenceError(f"the first orbit of the branch ({origin}) did not converge from its seed")
    z, DG, orbit, _, prof = sol
    t = c.tangent(DG, t0)
    points, orbits, bifs, special = [_point(c, z, orbit, prof)], [orbit], [], []
    ds, stopped = min(abs(ds0) * 4, ds_max), None
    while stopped is None:
        if len(points) >= max_points:
            stopped = f"max_points = {max_points} reached"
            break
        ref = c.ref(z)
        step = min(ds, dlam_max / max(abs(t[-1]), 1e-300))
        sol = c.correct(z, t, step, ref, DG)
        if sol is None:
            ds = step / 2
            if ds < ds_min:
                stopped = (f"the corrector did not converge with ds = {step:.2g} at {c.param} = {z[-1]:.8g} "
                           f"(period {z[-2]:.6g})")
            continue
        zn, DGn, on, _, prof = sol
        tn = c.tangent(DGn, t)
        for b, o in _locate(c, z, t, DG, step, ref, orbit, on, tn, zn[-1], (tol_param, tol_s)):
            if lo <= b[c.param] <= hi:
                bifs.append(b); special.append(o)
        z, t, orbit, DG = zn, tn, on, DGn
        points.append(_point(c, z, orbit, prof)); orbits.append(orbit)
        amp = max(points[-1]["max"][k] - points[-1]["min"][k] for k in points[-1]["max"])
        if not lo <= z[-1] <= hi:
            stopped = f"left the range {c.param} in [{lo:g}, {hi:g}]"
        elif z[-2] > max_period:
            stopped = (f"the period {z[-2]:.6g} exceeds max_period = {max_period:.6g} at {c.param} = {z[-1]:.8g} "
                       f"(approaching a homoclinic orbit or an ever longer stick phase)")
        elif amp <= 1e-7 * (1 + np.max(np.abs(z[:-2]))):
            stopped = f"the cycle shrank onto an equilibrium at {c.param} = {z[-1]:.8g} (a Hopf point)"
        ds = min(ds * 1.5, ds_max) if orbit.iterations <= 3 else ds
    return CycleBranch(c.param, points, bifs, stopped, orbits, special, origin)


_DEFAULTS = dict(ds_max=None, ds_min=None, dlam_max=None, max_points=200, max_period=None, tol_param=1e-7,
                 tol_s=1e-9)


def _options(lam0: float, bounds: tuple[float, float], T0: float, ds: float, options: dict) -> dict:
    unknown = set(options) - set(_DEFAULTS)
    if unknown:
        raise ParameterError(f"unknown continuation option(s) {sorted(unknown)}; allowed: {sorted(_DEFAULTS)}")
    o = {**_DEFAULTS, **options}
    lo, hi = sorted(float(b) for b in bounds)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ParameterError(f"continuation bounds {bounds!r} are invalid; allowed: finite numbers")
    if not (isinstance(ds, (int, float, np.floating)) and ds > 0):
        raise ParameterError(f"ds={ds!r} is invalid; allowed: a number > 0")
    span = (hi - lo) or 1.0
    return dict(lo=lo - 1e-12 * span, hi=hi + 1e-12 * span,
                ds_max=o["ds_max"] or 10 * ds, ds_min=o["ds_min"] or 1e-4 * ds,
                dlam_max=o["dlam_max"] or span / 20, max_points=o["max_points"],
                max_period=o["max_period"] or 20 * T0, tol_param=o["tol_param"], tol_s=o["tol_s"])


def _check_orbit_parameters(system, params: Parameters, orbit: PeriodicOrbit) -> None:
    """Refuse an orbit of another system or computed at other parameters than ``params``."""
    if not isinstance(orbit, PeriodicOrbit) or list(orbit.names) != list(system.state_names):
        raise ParameterError(f"orbit must be a PeriodicOrbit of this system (states {system.state_names}), "
                             f"got {type(orbit).__name__}")
    p = system.check_parameters(params)
    if orbit.params is None or orbit.params.shape != p.shape:
        raise ParameterError("the orbit records no parameters of this system: compute it with periodic_orbit")
    differ = [f"{n}={a:.10g} (asked {b:.10g})" for n, a, b in zip(system.parameter_names, orbit.params, p)
              if not math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-300)]
    if differ:
        raise ParameterError(f"the orbit was computed at other parameters: {', '.join(differ[:4])}; "
                             f"continue it from the parameters it was computed at")


def continue_orbit(system, params: Parameters, orbit: PeriodicOrbit, param: str = "V0", *, stop: float,
                   bounds: tuple[float, float] | None = None, ds: float = 0.01, h: float | None = None,
                   tol: float = 1e-9, groups=None, **options) -> CycleBranch:
    """Follow the branch of ``orbit`` (a PeriodicOrbit at ``params``) in ``param`` (a parameter or
    group name, e.g. ``V0``), starting towards ``stop``, by pseudo-arclength.

    ``ds``: first arclength step (weighted norm, see the module); it grows to ``ds_max`` (10 ds)
    while Newton converges in <= 3 iterations and halves on failure down to ``ds_min``
    (1e-4 ds); the parameter moves at most ``dlam_max`` (range / 20) per step.  ``h``: largest
    RK4 step (tau; default the orbit's).  The branch ends when the parameter leaves ``bounds``
    (default between the start and ``stop``), after ``max_points`` (200), when the period
    exceeds ``max_period`` (20 T) or the cycle shrinks onto an equilibrium (``stopped`` says
    which).  Bifurcations are located to ``tol_param`` (1e-7, relative) in the parameter (folds,
    where the parameter is stationary, to ``tol_s`` (1e-9) in arclength)."""
    if not isinstance(params, Parameters):
        raise ParameterError("continuation needs Parameters (to change a parameter by name)")
    _check_orbit_parameters(system, params, orbit)
    _, lam0 = parameter_mask(params, param)
    if not (isinstance(stop, (int, float, np.floating)) and math.isfinite(stop)):
        raise ParameterError(f"stop={stop!r} is invalid; allowed: a finite number")
    split = symmetric_split(system, params.vector(), orbit.x0, groups)
    c = _Continuer(system, params, param, len(orbit.segments), h or orbit.h, tol, orbit.period, split, groups)
    z0 = np.concatenate([orbit.segments.ravel(), [orbit.period, lam0]])
    steps = max(1, math.ceil(orbit.period / (c.m * c.h)))
    _, DG, _, _, _ = c.evaluate(z0, steps, c.ref(z0), None)
    guess = np.zeros(len(z0)); guess[-1] = 1.0 if stop >= lam0 else -1.0
    opts = _options(lam0, bounds or (lam0, stop), orbit.period, ds, options)
    return _follow(c, z0, c.tangent(DG, guess), ds, origin=f"orbit at {param} = {lam0:.8g}", **opts)


def _equilibrium_at(system, params: Parameters, x_eq):
    fps = fixed_points(system, params, guesses=None if x_eq is None else [np.asarray(x_eq, float)])
    if not fps:
        raise ConvergenceError("no equilibrium found at the Hopf point")
    return fps[0].x


def _hopf_check(system, p_h: Parameters, param: str, value: float, x: np.ndarray, branch: CycleBranch,
                omega: float | None) -> dict:
    """l1, the transversality d Re(lambda) / d param, the side the theory predicts for the cycles
    (-sign(l1 dRe)) and the side the branch actually grew on."""
    info = {"value": float(value), **first_lyapunov_coefficient(system, p_h, x, omega)}
    d = 1e-6 * (1 + abs(value))
    re = []
    for v in (value - d, value + d):
        pv = p_h.replace(**{param: v})
        fp = fixed_points(system, pv, guesses=[x])[0]
        lam = critical_pair(fp.jacobian, omega)[0]
        re.append(lam.real)
    info["transversality"] = (re[1] - re[0]) / (2 * d)
    info["predicted_side"] = int(-np.sign(info["l1"] * info["transversality"]))
    grown = max((q[param] - value for q in branch.points[:5]), key=abs, default=0.0)
    info["branch_side"] = int(np.sign(grown))
    info["consistent"] = info["branch_side"] == info["predicted_side"] if info["criticality"] != "degenerate" else None
    return info


def refine_hopf(system, params: Parameters, param: str, value: float, x_eq=None, tol: float = 1e-13,
                maxiter: int = 20, omega: float | None = None) -> tuple[float, np.ndarray]:
    """The Hopf point near ``param = value`` to ``tol``: secant iteration on the real part of the
    critical eigenvalue (the complex one nearest the imaginary axis) along the equilibrium
    branch (``omega``: follow the pair of that frequency instead).  Returns (value, equilibrium)."""
    def g(v, guess):
        x = _equilibrium_at(system, params.replace(**{param: v}), guess)
        return critical_pair(system.jacobian(x, params.replace(**{param: v}).vector()), omega)[0].real, x

    d = 1e-6 * (1 + abs(value))
    (ga, _), (gb, xb) = g(value - d, x_eq), g(value + d, x_eq)
    a, b = value - d, value + d
    for _ in range(maxiter):
        if gb == ga or abs(b - a) <= tol * (1 + abs(b)):
            break
        a, b, ga = b, b - gb * (b - a) / (gb - ga), gb
        gb, xb = g(b, xb)
    return float(b), xb


def cycles_from_hopf(system, params: Parameters, param: str, value: float, *, bounds: tuple[float, float],
                     x_eq=None, amplitude: float | None = None, n_segments: int = 4, h: float = 1e-3,
                     ds: float | None = None, tol: float = 1e-9, groups=None, omega: float | None = None,
                     **options) -> CycleBranch:
    """The cycle branch born at the Hopf point ``param = value`` (from an equilibrium
    continuation; refined first by :func:`refine_hopf`), followed within ``bounds`` = (lo, hi).
    Branch switching: the first orbit is
    corrected on the hyperplane ``amplitude`` away from the equilibrium along the critical
    eigenvector (default ``a = 1e-3 (1 + max|x_eq|)``), so it grows on whichever side the cycles
    exist; the arclength step starts at ``ds`` (a) and may grow to ``ds_max`` (100 a).
    ``branch.start`` holds the first Lyapunov coefficient, the side it predicts and the side the
    branch grew on (the cross-check).  ``omega``: start from the pair of that angular frequency
    (1/tau) instead of the one nearest the axis (a degenerate Hopf point where several cross).
    Other options as :func:`continue_orbit`."""
    value, x = refine_hopf(system, params, param, value, x_eq, omega=omega)
    p_h = params.replace(**{param: value})
    a = amplitude if amplitude is not None else 1e-3 * (1 + float(np.max(np.abs(x))))
    X, T, U = hopf_cycle_seed(system, p_h, x, a, n_segments, omega)
    split = symmetric_split(system, p_h.vector(), x, groups)
    c = _Continuer(system, p_h, param, n_segments, h, tol, T, split, groups)
    z0 = np.concatenate([np.repeat(x[None, :], n_segments, axis=0).ravel(), [T, float(value)]])
    t0 = np.concatenate([U.ravel(), [0.0, 0.0]])
    opts = _options(float(value), bounds, T, ds or a, {"ds_max": 100 * a, **options})
    pair = "" if omega is None else f", pair omega = {omega:.6g}"
    branch = _follow(c, z0, t0, a, origin=f"Hopf point at {param} = {value:.8g}{pair}", **opts)
    branch.start = _hopf_check(system, p_h, param, value, x, branch, omega)
    return branch


def cycles_from_period_doubling(system, params: Parameters, branch: CycleBranch, index: int, *,
                                bounds: tuple[float, float], amplitude: float | None = None, h: float | None = None,
                                ds: float | None = None, tol: float = 1e-9, groups=None, **options) -> CycleBranch:
    """The branch of period-2T orbits born at ``branch.bifurcations[index]`` (a period doubling).
    Branch switching: the orbit traversed twice, displaced by ``amplitude`` (default
    ``1e-3 (1 + max|x|)``) along the eigenvector v of the multiplier -1, carried through the segments
    (v_{i+1} = M_i v_i, and -v on the second lap)."""
    bif = branch.bifurcations[index]
    if bif["type"] != "period_doubling":
        raise ParameterError(f"bifurcation {index} is a {bif['type']}, not a period doubling")
    orbit = branch.special[index]
    mu, V = np.linalg.eig(orbit.monodromy)
    v = np.real(V[:, int(np.argmin(np.abs(mu + 1)))])
    vs = [v]
    for Q in orbit.segment_monodromies[:-1]:
        vs.append(Q @ vs[-1])
    U = np.concatenate([np.array(vs), -np.array(vs)])
    U /= math.sqrt(np.sum(U * U) / len(U))
    X2 = np.concatenate([orbit.segments, orbit.segments])
    a = amplitude if amplitude is not None else 1e-3 * (1 + float(np.max(np.abs(X2))))
    p_d = params.replace(**{branch.param: bif[branch.param]})
    split = symmetric_split(system, p_d.vector(), orbit.x0 + a * v, groups)
    c = _Continuer(system, p_d, branch.param, len(X2), h or orbit.h, tol, 2 * orbit.period, split, groups)
    z0 = np.concatenate([X2.ravel(), [2 * orbit.period, bif[branch.param]]])
    t0 = np.concatenate([U.ravel(), [0.0, 0.0]])
    opts = _options(bif[branch.param], bounds, 2 * orbit.period, ds or a, options)
    return _follow(c, z0, t0, a, origin=f"period doubling at {branch.param} = {bif[branch.param]:.8g}", **opts)
