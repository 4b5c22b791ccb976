"""Fixed points, their Jacobians, eigenvalues and stability; continuation in one parameter.

The unknowns are those of the generated ``equilibrium_residual`` / ``equilibrium_jacobian``:
the positions q (velocities zero) for a mechanical model (``system.n_positions > 0``), else the
whole state.  Each guess is solved by a damped Newton iteration on these generated functions;
converged roots are deduplicated.  For two identical subsystems (``system.groups``) a symmetric
fixed point's Jacobian commutes with the I <-> II swap and splits into the in-phase
(x_I = x_II) and transverse (x_I = -x_II) blocks, whose eigenvalues are reported separately.
"""
from __future__ import annotations

import warnings

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq, linear_sum_assignment

from .errors import ParameterError, StateError
from .params import Parameters
from .support import SavedResult, check_integer, check_number, html_pre
from .symmetry import is_equivariant, normal_forces, swap_permutation, symmetry_bases


def _pairs(ev) -> list[list[float]] | None:
    return None if ev is None else [[float(np.real(v)), float(np.imag(v))] for v in ev]


def _sorted_eig(J: np.ndarray) -> np.ndarray:
    ev = np.linalg.eigvals(J) if J.size else np.zeros(0, complex)
    return ev[np.lexsort((-np.imag(ev), -np.real(ev)))].astype(complex)


@dataclass
class FixedPoint(SavedResult):
    """One equilibrium x* (full state) with f(x*) = 0.

    ``eigenvalues`` of the Jacobian, sorted by decreasing real part; ``stable``: all real parts
    < 0.  ``in_phase_eigenvalues`` / ``anti_phase_eigenvalues``: those of the in-phase and
    anti-phase (transverse) blocks (None unless the system has groups, identical subsystems and x* is
    symmetric).  ``normal_forces``: n_j per subsystem (paper model) or None."""

    x: np.ndarray
    jacobian: np.ndarray
    eigenvalues: np.ndarray
    stable: bool
    normal_forces: dict | None
    in_phase_eigenvalues: np.ndarray | None
    anti_phase_eigenvalues: np.ndarray | None
    residual: float = 0.0
    names: list[str] = field(default_factory=list)

    @property
    def state(self) -> dict[str, float]:
        return dict(zip(self.names, map(float, self.x)))

    def __repr__(self) -> str:
        lead = self.eigenvalues[0] if self.eigenvalues.size else complex("nan")
        lines = [f"FixedPoint: {'stable' if self.stable else 'unstable'}, leading eigenvalue "
                 f"{lead.real:.6g}{lead.imag:+.6g}i, residual {self.residual:.1e}"]
        for label, ev in (("in-phase", self.in_phase_eigenvalues), ("anti-phase", self.anti_phase_eigenvalues)):
            if ev is not None:
                lines.append(f"  {label} block: max Re = {np.max(ev.real):.6g} ({_unstable(ev)} unstable)")
        if self.normal_forces:
            lines.append("  normal forces: " + ", ".join(f"{k} = {v:.6g}" for k, v in self.normal_forces.items()))
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        return html_pre(repr(self))

    @property
    def symmetric_eigenvalues(self) -> np.ndarray | None:
        """Deprecated alias of :attr:`in_phase_eigenvalues`."""
        warnings.warn("FixedPoint.symmetric_eigenvalues is deprecated: use in_phase_eigenvalues", DeprecationWarning,
                      stacklevel=2)
        return self.in_phase_eigenvalues

    @property
    def antisymmetric_eigenvalues(self) -> np.ndarray | None:
        """Deprecated alias of :attr:`anti_phase_eigenvalues`."""
        warnings.warn("FixedPoint.antisymmetric_eigenvalues is deprecated: use anti_phase_eigenvalues",
                      DeprecationWarning, stacklevel=2)
        return self.anti_phase_eigenvalues

    def to_dict(self) -> dict:
        """JSON-ready; eigenvalues as [re, im] pairs."""
        return {"x": [float(v) for v in self.x], "state": self.state,
                "eigenvalues": _pairs(self.eigenvalues), "stable": bool(self.stable),
                "max_real_part": float(np.max(np.real(self.eigenvalues))) if self.eigenvalues.size else None,
                "normal_forces": self.normal_forces,
                "contact": (None if self.normal_forces is None
                            else {k: bool(v > 0) for k, v in self.normal_forces.items()}),
                "in_phase_eigenvalues": _pairs(self.in_phase_eigenvalues),
                "anti_phase_eigenvalues": _pairs(self.anti_phase_eigenvalues),
                "residual": float(self.residual)}


# ---- Newton ----------------------------------------------------------------------------------


def _full_state(system, q: np.ndarray) -> np.ndarray:
    if system.n_positions:
        return np.concatenate([q, np.zeros(system.n_states - system.n_positions)])
    return q.copy()


def _newton(res, jac, q0: np.ndarray, p: np.ndarray, tol: float, maxiter: int) -> tuple[np.ndarray, float] | None:
    """Damped Newton (backtracking on |r|); None when it does not converge."""
    q = np.array(q0, float)
    r = np.asarray(res(q, p)).ravel()
    nr = np.linalg.norm(r)
    for _ in range(maxiter):
        if not np.isfinite(nr):
            return None
        if nr <= tol:
            return q, nr
        J = np.asarray(jac(q, p))
        try:
            dq = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            dq = np.linalg.lstsq(J, -r, rcond=None)[0]
        lam = 1.0
        while lam > 1e-6:
            qn = q + lam * dq
            rn = np.asarray(res(qn, p)).ravel()
            nrn = np.linalg.norm(rn)
            if np.isfinite(nrn) and nrn < (1 - 1e-4 * lam) * nr:
                break
            lam /= 2
        else:
            # no decrease: accept a full step if it is tiny (already at round-off level)
            if np.linalg.norm(dq) <= 1e-13 * (1 + np.linalg.norm(q)):
                return q, nr
            return None
        if np.linalg.norm(qn - q) <= 1e-15 * (1 + np.linalg.norm(q)) and nrn <= 1e3 * tol:
            return qn, nrn
        q, r, nr = qn, rn, nrn
    return (q, nr) if nr <= 1e3 * tol else None


def _analyse(system, x: np.ndarray, p: np.ndarray, residual: float, groups) -> FixedPoint:
    J = system.jacobian(x, p)
    ev = _sorted_eig(J)
    stable = bool(ev.size and np.max(np.real(ev)) < 0)
    pd = dict(zip(system.parameter_names, map(float, p)))
    nf = normal_forces(system.state_names, x, pd)
    sym = anti = None
    if groups:
        perm = swap_permutation(system.state_names, groups)
        scale = 1 + np.max(np.abs(x))
        if np.max(np.abs(x - x[perm])) <= 1e-9 * scale and is_equivariant(system, p, groups):
            Bs, Ba = symmetry_bases(system.state_names, groups)
            sym, anti = _sorted_eig(Bs.T @ J @ Bs), _sorted_eig(Ba.T @ J @ Ba)
    return FixedPoint(x, J, ev, stable, nf, sym, anti, residual, list(system.state_names))


def _default_guesses(system, n: int, box: float, count: int) -> list[np.ndarray]:
    box = check_number("box", box, low=0, low_open=True)
    count = check_integer("n_random", count, low=0, high=MAX_RANDOM)
    rng = np.random.default_rng(0)
    return [np.zeros(n)] + [rng.uniform(-box, box, n) for _ in range(count)]


def _unknowns(system, g) -> np.ndarray:
    g = np.asarray(g, float).ravel()
    nq = system.n_positions or system.n_states
    if g.shape == (system.n_states,) and system.n_positions:
        g = g[:nq]
    if g.shape != (nq,):
        what = "positions" if system.n_positions else "states"
        raise StateError(f"guess has shape {g.shape}; expected ({nq},) {what} or ({system.n_states},) states")
    if not np.all(np.isfinite(g)):
        raise StateError(f"guess has non-finite entries: {g}")
    return g


#: The most random Newton guesses of :func:`fixed_points` (each is a Newton solve).
MAX_RANDOM = 10_000


def fixed_points(system, params, guesses=None, tol: float = 1e-12, maxiter: int = 50,
                 box: float = 1.0, n_random: int = 8, groups=None) -> list[FixedPoint]:
    """Equilibria of ``system`` at ``params``, one Newton solve per guess, deduplicated.

    ``guesses``: a list of unknown vectors (positions, or full states whose velocities are
    ignored, for mechanical models); default the origin plus ``n_random`` seeded points uniform
    in [-box, box].  ``tol``: residual norm.  Sorted: stable first, then by ``|x|``.
    ``groups`` default ``system.groups`` (in-phase / anti-phase eigenvalue split)."""
    p = system.check_parameters(params)
    nq = system.n_positions or system.n_states
    if guesses is None:
        guesses = _default_guesses(system, nq, box, n_random)
    elif isinstance(guesses, np.ndarray) and guesses.ndim == 1:
        guesses = [guesses]
    guesses = [_unknowns(system, g) for g in guesses]
    res, jac = system.function("equilibrium_residual"), system.function("equilibrium_jacobian")
    groups = system.groups if groups is None else groups
    roots: list[tuple[np.ndarray, float]] = []
    for g in guesses:
        sol = _newton(res, jac, g, p, tol, maxiter)
        if sol is None:
            continue
        q, nr = sol
        if any(np.linalg.norm(q - r) <= 1e-7 * (1 + np.linalg.norm(r)) for r, _ in roots):
            continue
        roots.append((q, nr))
    out = [_analyse(system, _full_state(system, q), p, nr, groups) for q, nr in roots]
    out.sort(key=lambda f: (not f.stable, float(np.linalg.norm(f.x))))
    return out


# ---- continuation ----------------------------------------------------------------------------


@dataclass
class Continuation(SavedResult):
    """A branch of equilibria over ``values`` of ``param``, and the bifurcations on it.

    ``branch``: one dict per solved value (FixedPoint.to_dict() plus the parameter value);
    ``bifurcations``: ``{"type": "fold" or "hopf", param: value, "frequency" (cycles per unit tau
    of the critical pair, 0 for a fold), "omega" (its angular frequency), "subspace": "in-phase",
    "anti-phase" or None}``; ``stopped``: why the branch ended early, or None."""

    param: str
    values: np.ndarray
    branch: list[dict]
    bifurcations: list[dict]
    stopped: str | None = None

    def to_dict(self) -> dict:
        return {"param": self.param, "branch": self.branch, "bifurcations": self.bifurcations,
                "stopped": self.stopped}

    def __repr__(self) -> str:
        lines = [f"Continuation in {self.param}: {len(self.branch)} equilibria, {self.param} "
                 f"{self.values[0]:.6g} .. {self.values[-1]:.6g}" + (f"; stopped: {self.stopped}" if self.stopped else "")]
        for b in self.bifurcations:
            lines.append(f"  {b['type']:5s} {self.param} = {b[self.param]:.8g} ({b['subspace']}), "
                         f"omega {b['omega']:.6g}, {b.get('crossing', 1)} crossing")
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        return html_pre(repr(self))


def _param_value(params: Parameters, name: str) -> float:
    if name in params.names:
        return params[name]
    sentinel = 1.234567e300
    probe = params.replace(**{name: sentinel})  # raises ParameterError for unknown names
    targets = [n for n, b in zip(params.names, probe.values) if b == sentinel]
    values = {params[n] for n in targets}
    if len(values) != 1:
        raise ParameterError(f"group {name!r} sets {targets} which differ now ({sorted(values)}); "
                             f"pass start=<value>")
    return values.pop()


def _blocks(fp: FixedPoint) -> dict[str | None, np.ndarray]:
    if fp.in_phase_eigenvalues is not None:
        return {"in-phase": fp.in_phase_eigenvalues, "anti-phase": fp.anti_phase_eigenvalues}
    return {None: fp.eigenvalues}


def _unstable(ev: np.ndarray) -> int:
    return int(np.count_nonzero(np.real(ev) > 0))


#: at most this many parameter values on one branch (a guard against requests that cannot fit)
MAX_VALUES = 100_000


def _check_counts(n, tol) -> None:
    check_integer("n", n, low=2, high=MAX_VALUES)
    check_number("tol", tol, low=0, low_open=True)


def continuation(system, params, param: str = "V0", start: float | None = None, stop: float | None = None,
                 n: int = 51, guess=None, tol: float = 1e-6, groups=None) -> Continuation:
    """Natural-parameter continuation of one equilibrium branch in ``param`` (a parameter or
    group name such as ``V0``) over ``n`` equally spaced values from ``start`` (default: the
    current value) to ``stop``; each step is seeded from the previous solution (the first from
    ``guess`` or the origin).  A change in the number of eigenvalues with positive real part
    (per in-phase / anti-phase block when the system splits) marks a bifurcation, located
    by bisection to ``tol`` in the parameter; the critical eigenvalue decides fold (real) or
    Hopf (complex pair).

    Where Newton fails (a fold: the branch turns back in ``param``) the branch is continued by
    pseudo-arclength in (unknowns, ``param``) from the last two points, for up to ``n`` more
    points or until it leaves the range; the fold is located by bisection on the sign of
    d param / ds (``"method": "pseudo-arclength"``), and ``values`` then turn back too."""
    if not isinstance(params, Parameters):
        raise ParameterError("continuation needs Parameters (to change a parameter by name)")
    if stop is None:
        raise ParameterError("continuation needs stop=<value> (the end of the parameter range)")
    start = _param_value(params, param) if start is None else start
    for nm, v in (("start", start), ("stop", stop)):
        if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v)):
            raise ParameterError(f"{nm}={v!r} is invalid; allowed: a finite number")
    _check_counts(n, tol)
    params.replace(**{param: start})  # validates the name
    values = np.linspace(float(start), float(stop), int(n))
    groups = system.groups if groups is None else groups

    def solve(v, seed):
        fps = fixed_points(system, params.replace(**{param: float(v)}), guesses=[seed], groups=groups)
        return fps[0] if fps else None

    seed = _unknowns(system, guess) if guess is not None else np.zeros(system.n_positions or system.n_states)
    branch, points, stopped = [], [], None
    for v in values:
        fp = solve(v, seed)
        if fp is None:
            stopped = f"Newton did not converge at {param} = {v:.6g} (a fold or the end of the branch)"
            break
        seed = fp.x
        points.append((float(v), fp))
        d = fp.to_dict()
        d[param] = float(v)
        branch.append(d)
    more, folds = [], []
    if stopped is not None and len(points) >= 2:
        more, folds, stopped = _past_fold(system, params, param, points[-2:], min(values[0], values[-1]),
                                          max(values[0], values[-1]), int(n), groups)
        branch += [{**fp.to_dict(), param: float(v)} for v, fp in more]
    bifs = []
    for (va, fa), (vb, fb) in zip(points, points[1:]):
        ba, bb = _blocks(fa), _blocks(fb)
        for key in ba:
            if key not in bb or _unstable(ba[key]) == _unstable(bb[key]):
                continue
            bifs.append(_refine(solve, param, key, va, fa, vb, fb, tol))
    bifs += folds + _arclength_changes(points[-1:] + more, param)
    vals = np.array([v for v, _ in points + more])
    return Continuation(param, vals, branch, bifs, stopped)


# ---- pseudo-arclength past folds -------------------------------------------------------------


class _Arclength:
    """Equilibria as a curve in (q, lambda): residual, Jacobian with the parameter column
    (central difference), tangent and corrector."""

    def __init__(self, system, params: Parameters, param: str) -> None:
        self.system, self.params, self.param = system, params, param
        self.res, self.jac = system.function("equilibrium_residual"), system.function("equilibrium_jacobian")

    def p(self, lam: float) -> np.ndarray:
        return self.params.replace(**{self.param: float(lam)}).vector()

    def jacobian(self, y: np.ndarray) -> np.ndarray:
        q, lam = y[:-1], y[-1]
        d = 1e-7 * (1 + abs(lam))
        col = (np.asarray(self.res(q, self.p(lam + d))).ravel() - np.asarray(self.res(q, self.p(lam - d))).ravel()) / (2 * d)
        return np.column_stack([np.asarray(self.jac(q, self.p(lam))), col])

    def tangent(self, y, t_prev):
        A = np.vstack([self.jacobian(y), t_prev])
        t = np.linalg.solve(A, np.eye(len(y))[-1])
        t /= np.linalg.norm(t)
        return t if t @ t_prev > 0 else -t

    def correct(self, y0, t, ds, tol: float = 1e-12, maxiter: int = 12):
        y = y0 + ds * t
        for _ in range(maxiter):
            r = np.asarray(self.res(y[:-1], self.p(y[-1]))).ravel()
            if not np.all(np.isfinite(r)):
                return None
            if np.linalg.norm(r) <= tol * (1 + np.linalg.norm(y)):
                return y
            A = np.vstack([self.jacobian(y), t])
            try:
                y = y - np.linalg.solve(A, np.concatenate([r, [t @ (y - y0) - ds]]))
            except np.linalg.LinAlgError:
                return None
        return None


def _past_fold(system, params, param, last2, lo, hi, n, groups):
    """Continue by pseudo-arclength from the last two natural-parameter points (where Newton
    failed: a fold) until the branch leaves [lo, hi] or n more points.  Returns the new points
    [(value, FixedPoint)], the folds found (roots of d lambda / ds, :func:`_fold`), stop reason."""
    nq = system.n_positions or system.n_states
    arc = _Arclength(system, params, param)
    (va, fa), (vb, fb) = last2
    ya, y = np.append(fa.x[:nq], va), np.append(fb.x[:nq], vb)
    t = arc.tangent(y, (y - ya) / np.linalg.norm(y - ya))
    ds = np.linalg.norm(y - ya)
    pts, folds = [], []
    while len(pts) < n:
        yn = arc.correct(y, t, ds)
        if yn is None:
            ds /= 2
            if ds < 1e-10:
                return pts, folds, f"pseudo-arclength stopped at {param} = {y[-1]:.6g} (corrector failed)"
            continue
        tn = arc.tangent(yn, t)
        if t[-1] * tn[-1] < 0:
            folds.append(_fold(system, arc, y, t, ds, param, groups))
        y, t = yn, tn
        if not lo - 1e-12 <= y[-1] <= hi + 1e-12:
            return pts, folds, None
        pts.append((float(y[-1]), _analyse(system, _full_state(system, y[:-1]), arc.p(y[-1]), 0.0, groups)))
        ds = min(ds * 1.5, (hi - lo) / 10)
    return pts, folds, f"{n} pseudo-arclength points reached at {param} = {y[-1]:.6g}"


class _Undefined(Exception):
    """A test function along a step could not be evaluated (ends :func:`arclength_root`)."""


def arclength_root(point, value, length: float, xtol: float) -> tuple[np.ndarray | None, bool]:
    """Where a continuous test function changes sign along one continuation step, by
    :func:`scipy.optimize.brentq` (the search of :func:`continuation`'s folds and of the codim-2
    points of :mod:`stickslip.codim2`).

    Parameters
    ----------
    point : callable
        ``s -> y(s)``, the corrected point at arclength ``s`` along the step, or None where the
        corrector fails.
    value : callable
        ``y -> float``, the test function, of opposite signs at s = 0 and s = ``length``.
    length : float
        The step's arclength.
    xtol : float
        Absolute tolerance in arclength.

    Returns
    -------
    (y, converged)
        The point at the root (one that brentq evaluated) and True; or, when the corrector fails,
        the test function is not finite or has no sign change, the last point found (None if
        none) and False.
    """
    seen = {}

    def f(s: float) -> float:
        y = point(s)
        v = math.nan if y is None else float(value(y))
        if not math.isfinite(v):
            raise _Undefined
        seen[s] = y
        return v

    try:
        s, info = brentq(f, 0.0, length, xtol=xtol, rtol=4 * np.finfo(float).eps, full_output=True, disp=False)
    except (_Undefined, ValueError):  # ValueError: the ends have the same sign
        return (list(seen.values())[-1] if seen else None), False
    return seen[s], bool(info.converged)


def _fold(system, arc: _Arclength, y, t, ds, param, groups, tol: float = 1e-10) -> dict:
    """The fold between y and the point ds further along t: the root of d lambda / ds
    (:func:`arclength_root`, to ``tol`` in arclength; on x' = mu - x^2: 5 corrections where
    bisection took 33, the fold's mu exact to round-off either way; DESIGN.md, issue 22)."""
    yf, converged = arclength_root(lambda s: arc.correct(y, t, s), lambda z: arc.tangent(z, t)[-1] * t[-1], ds, tol)
    yf = y if yf is None else yf
    fp = _analyse(system, _full_state(system, yf[:-1]), arc.p(yf[-1]), 0.0, groups)
    key = None if fp.in_phase_eigenvalues is None else (
        "in-phase" if np.min(np.abs(fp.in_phase_eigenvalues)) < np.min(np.abs(fp.anti_phase_eigenvalues))
        else "anti-phase")
    return {"type": "fold", param: float(yf[-1]), "frequency": 0.0, "omega": 0.0, "subspace": key,
            "interval": [float(yf[-1]), float(yf[-1])], "crossing": 1, "frequencies": [0.0],
            "converged": bool(converged), "method": "pseudo-arclength"}


def _arclength_changes(points, param) -> list[dict]:
    """Hopf points between consecutive pseudo-arclength points (changes in the count of unstable
    complex eigenvalues), located to the interval between the two points."""
    out = []
    for (va, fa), (vb, fb) in zip(points, points[1:]):
        ba, bb = _blocks(fa), _blocks(fb)
        for key in ba:
            ca = int(np.count_nonzero((ba[key].real > 0) & (np.abs(ba[key].imag) > 1e-8)))
            cb = int(np.count_nonzero((bb[key].real > 0) & (np.abs(bb[key].imag) > 1e-8)))
            if ca != cb:
                crit = bb[key][np.argmin(np.abs(bb[key].real) + 1e9 * (np.abs(bb[key].imag) <= 1e-8))]
                out.append({"type": "hopf", param: 0.5 * (va + vb), "frequency": abs(crit.imag) / (2 * np.pi),
                            "omega": abs(float(crit.imag)), "subspace": key, "interval": sorted([va, vb]),
                            "unstable_before": _unstable(ba[key]), "unstable_after": _unstable(bb[key]),
                            "crossing": abs(ca - cb), "frequencies": [abs(crit.imag) / (2 * np.pi)],
                            "converged": False, "method": "pseudo-arclength"})
    return out


def _refine(solve, param, key, va, fa, vb, fb, tol) -> dict:
    """Bisection on the count of unstable eigenvalues of block ``key`` between va and vb."""
    count_a = _unstable(_blocks(fa)[key])
    lo, hi, flo, fhi = va, vb, fa, fb
    while abs(hi - lo) > tol:
        mid = 0.5 * (lo + hi)
        fm = solve(mid, flo.x)
        if fm is None or key not in _blocks(fm):
            break
        if _unstable(_blocks(fm)[key]) == count_a:
            lo, flo = mid, fm
        else:
            hi, fhi = mid, fm
    v = 0.5 * (lo + hi)
    # pair the eigenvalues across the final interval; the crossing ones change the sign of Re
    ea, eb = _blocks(flo)[key], _blocks(fhi)[key]
    ia, ib = linear_sum_assignment(np.abs(ea[:, None] - eb[None, :]))
    crossing = [eb[j] for i, j in zip(ia, ib) if (ea[i].real > 0) != (eb[j].real > 0)]
    if not crossing:  # pairing ambiguous: fall back to the eigenvalues nearest the axis
        crossing = list(eb[np.argsort(np.abs(eb.real))][:max(1, abs(_unstable(ea) - _unstable(eb)))])
    crit = min(crossing, key=lambda e: abs(e.real))
    omega = abs(float(np.imag(crit)))
    kind = "hopf" if omega > 1e-8 else "fold"
    ncross = len(crossing)
    omegas = sorted({round(abs(float(np.imag(e))), 12) for e in crossing})
    return {"type": kind, param: float(v), "frequency": omega / (2 * np.pi), "omega": omega,
            "subspace": key, "interval": [float(min(lo, hi)), float(max(lo, hi))],
            "unstable_before": count_a, "unstable_after": _unstable(_blocks(fb)[key]),
            "crossing": ncross, "frequencies": [w / (2 * np.pi) for w in omegas],
            "converged": bool(abs(hi - lo) <= tol)}


def equilibrium_summary(fp: FixedPoint) -> str:
    """One line: stability and the leading eigenvalue."""
    lead = fp.eigenvalues[0] if fp.eigenvalues.size else complex("nan")
    return (f"{'stable' if fp.stable else 'unstable'}; leading eigenvalue "
            f"{lead.real:.6g}{lead.imag:+.6g}i; residual {fp.residual:.2e}")


__all__ = ["FixedPoint", "Continuation", "fixed_points", "continuation"]
