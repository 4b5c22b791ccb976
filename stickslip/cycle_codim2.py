"""Two-parameter continuation of cycle bifurcations: fold, period doubling, Neimark-Sacker, transverse loss.

A codim-1 bifurcation of a periodic orbit located on a :class:`~stickslip.orbits.CycleBranch` is
followed as a curve in two parameters (a, b).  Each point of the curve is found by re-locating
the bifurcation on the cycle branch at one fixed parameter (Kuznetsov, *Elements of Applied
Bifurcation Theory*, 3rd ed., sec. 10.3: the test-function approach, here with the test
functions of :mod:`stickslip.orbits.branches`):

* predictor: the secant through the last two points in the (a, b) plane, each parameter in units
  of its range (``bounds``; log for ``log`` parameters), a step ``ds`` that grows by 1.5 after an
  easy corrector and halves on a failure (the first step moves b alone);
* corrector: the parameter that moves more along the secant is held at its predicted value (b,
  unless the curve turns towards the a direction); the cycle of the previous point, with the other
  parameter at its predicted value, is put back on the cycle branch in the hyperplane orthogonal
  to that branch's tangent (multiple shooting, :mod:`stickslip.orbits.shooting`), and the test
  function is solved = 0 along the branch's arclength s by Brent's method (bracketed by secant
  steps from s = 0).  Away from a fold of the branch s is the free parameter up to a scale.

Test functions: a fold of cycles, the free parameter's component of the branch tangent (it
vanishes where the non-trivial multiplier is +1); a period doubling, ``|mu| - 1`` of the real
negative multiplier; a Neimark-Sacker point, ``|mu| - 1`` of the complex multiplier; the transverse
loss of a synchronous cycle, the same of the anti-phase block's multiplier (+1: a symmetry-breaking
branch point, -1, or a pair) -- each time the multiplier of that kind nearest the previous point's
critical one (the first: nearest the unit circle).  The curve ends at the box, back at its start
(a closed curve), after ``max_points``, when the corrector fails with the smallest step
(``stopped`` says where and why), or when the critical multiplier is no longer of its kind (a
complex pair meeting the real axis: a 1:1 or 1:2 resonance, a codim-2 point) or the cycle is gone
(the end of the branch).

Codim-2 points on the way are located between two points of the curve and refined on it
(``CycleCurve.special``): the strong resonances 1:3 and 1:4 of a Neimark-Sacker curve (the
critical pair's angle at 2 pi / 3, pi / 2), 1:1 and 1:2 where a curve ends so, and every point
where a second multiplier crosses the unit circle (fold-flip, fold-Neimark-Sacker,
flip-Neimark-Sacker, double Neimark-Sacker, branch point-Neimark-Sacker where a transverse +1
crosses, in the block where it crosses).  For more than two subsystems the synchronous cycle's
transverse multipliers come one set per mode of the chain; a transverse curve follows one mode
(``CycleCurve.mode``, its pattern across the subsystems), so two modes crossing +1 near each other
are never confused (a repeated multiplier, whose modes have no one pattern, is refused).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from .codim2 import CurveOptions, _check_names
from .errors import ParameterError
from .orbits import CycleBranch, PeriodicOrbit, parameter_mask
from .orbits.branches import _blocks, _Continuer, _crossing
from .orbits.shooting import symmetric_split
from .params import Parameters
from .support import check_integer, html_pre
from .symmetry import group_order, mode_pattern, symmetry_bases

#: CycleBranch bifurcation type -> which multiplier crosses (as in orbits.branches: 0 at +1, 1 at -1, 2 a pair)
_CROSSING = {"branch_point": 0, "period_doubling": 1, "neimark_sacker": 2}
#: the test function's root along the arclength, to this times (1 + |free parameter|)
XTOL = 1e-10
#: largest |test function| accepted at a root (else it jumped there)
MAX_TEST = 1e-6
#: secant steps allowed to bracket the root before the corrector gives up
MAX_BRACKET = 12
#: the strong resonances inside a Neimark-Sacker curve: the critical pair's angle there (Kuznetsov,
#: 3rd ed., sec. 9.5.4); 1:1 and 1:2 are where the pair meets the real axis and the curve ends
RESONANCES = {"1:3 resonance": 2 * math.pi / 3, "1:4 resonance": math.pi / 2}
#: where the curve ends because its pair turned real: the angle it had last, within this of 0 or pi
RESONANT_END = math.pi / 6
#: the name of a curve's codim-1 bifurcation in the name of a codim-2 point on it
_CURVE_NAME = {"fold": "fold", "branch_point": "branch point", "period_doubling": "flip",
               "neimark_sacker": "Neimark-Sacker"}
#: the order of the two names in a codim-2 point's ("fold-flip", "branch point-Neimark-Sacker", ...)
_NAME_ORDER = ("fold", "branch point", "flip", "Neimark-Sacker")
#: a multiplier is real when its imaginary part is at most this times its modulus (as orbits.branches)
REAL = 1e-10
#: a multiplier counts as outside the unit circle beyond this log-modulus (the curve's own sits at 0)
OUTSIDE = 1e-6
#: a transverse multiplier belongs to the followed mode when its pattern overlaps the mode's this much
MODE_MATCH = 0.9
#: transverse multipliers this close (relative) are one repeated multiplier: its modes are not one pattern
REPEATED = 1e-6
#: a flip curve that ends as its -1 leaves its kind ends at 1:2 when a second real negative multiplier
#: of its block (and mode) is within this distance of it
SECOND_NEAR = 0.1
#: a codim-2 point is refined on the curve until its test (an angle, a log-modulus) is this small
REFINE_TOL = 1e-9
#: regula falsi steps allowed for that
REFINE_ITER = 12


@dataclass
class CycleCurve:
    """A curve of cycle bifurcations in two parameters.

    ``kind``: "fold", "period_doubling", "neimark_sacker" or "branch_point"; ``subspace``: the
    block of the critical multiplier ("in_phase", "anti_phase" or None; ``transverse`` when
    "anti_phase"); ``values`` (N, 2): the two parameters; ``period`` (N,) (tau); ``multiplier``
    (N,) complex: the critical multiplier (for a fold, the non-trivial one nearest +1, which sits
    at 1 only to the square root of the residual, a double multiplier); ``test`` (N,): the test
    function at each point (0 to the root's tolerance); ``fixed`` (N,): which parameter the
    corrector held (0 or 1); ``stopped``: why each end stopped; ``seconds``: wall time;
    ``orbits``: the critical cycle at each point; ``special``: the codim-2 points located between
    two of its points and refined on the curve (:func:`_special_points`); ``mode``: for more than
    two subsystems, the transverse mode followed, as its pattern across the subsystems (the
    critical multiplier is taken among those of that mode only: one mode at a time)."""

    kind: str
    subspace: str | None
    names: tuple[str, str]
    values: np.ndarray
    period: np.ndarray
    multiplier: np.ndarray
    test: np.ndarray
    fixed: np.ndarray
    stopped: list[str]
    seconds: float
    orbits: list[PeriodicOrbit] = field(default_factory=list, repr=False)
    special: list[dict] = field(default_factory=list)
    mode: np.ndarray | None = None

    @property
    def transverse(self) -> bool:
        return self.subspace == "anti_phase"

    def __repr__(self) -> str:
        a, b = self.names
        block = {"in_phase": "in-phase", "anti_phase": "anti-phase (transverse)"}.get(self.subspace, "whole system")
        if self.mode is not None:
            block += ", mode (" + ", ".join(f"{v:.3g}" for v in self.mode) + ")"
        lines = [f"CycleCurve: {self.kind} of cycles in ({a}, {b}), {block}, {len(self.values)} points, "
                 f"{a} {self.values[:, 0].min():.6g} .. {self.values[:, 0].max():.6g}, {b} "
                 f"{self.values[:, 1].min():.6g} .. {self.values[:, 1].max():.6g}, period "
                 f"{self.period.min():.6g} .. {self.period.max():.6g}, {self.seconds:.1f} s"]
        for i in sorted({0, len(self.values) - 1}):
            mu = self.multiplier[i]
            lines.append(f"  {a} = {self.values[i, 0]:.8g}, {b} = {self.values[i, 1]:.8g}, period "
                         f"{self.period[i]:.6g}, multiplier {mu.real:.5f}{mu.imag:+.5f}j")
        lines += [f"  {p['type']} at {a} = {p[a]:.8g}, {b} = {p[b]:.8g} ({p['how']})" for p in self.special]
        lines += [f"  end: {s}" for s in self.stopped]
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        return html_pre(repr(self))

    def to_dict(self) -> dict:
        """JSON-ready: both parameters, periods, multipliers as [re, im], the stop reasons."""
        a, b = self.names
        return {"kind": self.kind, "subspace": self.subspace, "transverse": self.transverse,
                "names": list(self.names), a: self.values[:, 0].tolist(), b: self.values[:, 1].tolist(),
                "period": self.period.tolist(), "multiplier": [[float(m.real), float(m.imag)] for m in self.multiplier],
                "test": self.test.tolist(), "fixed": [self.names[int(i)] for i in self.fixed],
                "special": self.special, "mode": None if self.mode is None else self.mode.tolist(),
                "stopped": self.stopped, "seconds": self.seconds}


@dataclass
class _Point:
    """One solved point: the shooting unknowns z = (X, T, free), which parameter was free, both values."""

    z: np.ndarray
    free: int
    ab: np.ndarray
    orbit: PeriodicOrbit
    test: float
    DG: np.ndarray | None  # the shooting Jacobian in (X, T, free) at z (None: not computed)
    multiplier: complex = complex("nan")  # the critical one (NaN: not yet known)


class _Lost(Exception):
    """The cycle or its critical multiplier was lost while evaluating the test function (message: why)."""


class _Problem:
    """The two parameters, the test function and one corrector at a time."""

    def __init__(self, system, params: Parameters, names, kind: str, key, orbit: PeriodicOrbit, opts: CurveOptions,
                 groups) -> None:
        self.system, self.params, self.names, self.kind, self.key = system, params, names, kind, key
        self.opts, self.groups = opts, groups
        self.m, self.h, self.n = len(orbit.segments), orbit.h, system.n_states
        self.mode = None  # the transverse mode followed (more than two subsystems): its pattern
        if key == "anti_phase" and group_order(system.state_names, groups) > 2:
            mu, pats = self.modes(orbit)
            c = self.multiplier(orbit)
            if not np.isfinite(c):
                raise ParameterError(f"the {kind} point's transverse multiplier is not there on its cycle "
                                     f"(no {kind} multiplier in the anti-phase block)")
            j = int(np.argmin(np.abs(mu - c)))
            if np.sum(np.abs(mu - mu[j]) <= REPEATED * abs(mu[j])) > 1:
                raise ParameterError(f"the transverse multiplier {mu[j]:.6g} is repeated (degenerate modes, as of a "
                                     f"ring of three): its modes have no one pattern to follow; allowed: a simple "
                                     f"(non-repeated) transverse multiplier, as every one of a chain is")
            self.mode = pats[j]
        self.log = tuple(n in opts.log for n in names)
        self.scale = []
        for i, name in enumerate(names):
            value = parameter_mask(params, name)[1]
            if name in opts.bounds:
                lo, hi = opts.bounds[name]
                self.scale.append(math.log(hi / lo) if self.log[i] else hi - lo)
            else:
                self.scale.append(1.0 if self.log[i] else max(abs(value), 1e-3))

    # -- coordinates of the (a, b) plane: each parameter in units of its range, log ones in log --
    def to_u(self, ab) -> np.ndarray:
        return np.array([(math.log(v) if lg else v) / s for v, lg, s in zip(ab, self.log, self.scale)])

    def from_u(self, u) -> np.ndarray:
        return np.array([math.exp(w * s) if lg else w * s for w, lg, s in zip(u, self.log, self.scale)])

    def inside(self, ab) -> bool:
        return all(self.opts.bounds[n][0] <= v <= self.opts.bounds[n][1]
                   for n, v in zip(self.names, ab) if n in self.opts.bounds)

    def where(self, ab) -> str:
        return ", ".join(f"{n} = {v:.8g}" for n, v in zip(self.names, ab))

    # -- the branch at one fixed parameter --
    def continuer(self, fixed: int, ab, z) -> _Continuer:
        """The cycle branch in the free parameter with names[fixed] = ab[fixed] (the other at ab too)."""
        at = self.params.replace(**{self.names[0]: float(ab[0]), self.names[1]: float(ab[1])})
        X, T = z[:-2].reshape(self.m, self.n), float(z[-2])
        split = symmetric_split(self.system, at.vector(), X[0], self.groups)
        return _Continuer(self.system, at, self.names[1 - fixed], self.m, self.h, self.opts.tol, T, split,
                          self.groups)

    def test(self, c: _Continuer, DG, orbit: PeriodicOrbit, t_ref, near: complex) -> float:
        """The test function: the tangent's parameter component (fold) or |mu| - 1 of the crossing
        multiplier nearest ``near`` (the previous point's)."""
        if self.kind == "fold":
            return float(c.tangent(DG, t_ref)[-1])
        return abs(self.multiplier(orbit, near)) - 1

    def multiplier(self, orbit: PeriodicOrbit, near: complex | None = None) -> complex:
        """The critical multiplier, the one nearest ``near`` (default: nearest the unit circle) of
        its kind (fold: the non-trivial one of its block nearest +1); NaN when there is none."""
        if self.kind != "fold":
            if self.key not in _blocks(orbit):
                return complex("nan")
            among = None if self.mode is None else self.mode_multipliers(orbit)
            return _crossing(orbit, self.key, _CROSSING[self.kind], near, among)
        mu = _blocks(orbit)["in_phase" if orbit.synchronous else None]
        mu = np.delete(mu, int(np.argmin(np.abs(mu - 1))))
        return complex(mu[int(np.argmin(np.abs(mu - 1)))])

    def mode_multipliers(self, orbit: PeriodicOrbit) -> np.ndarray:
        """The transverse multipliers of the followed mode (pattern overlap >= MODE_MATCH)."""
        mu, pats = self.modes(orbit)
        return mu[np.abs(pats @ self.mode) >= MODE_MATCH]

    def modes(self, orbit: PeriodicOrbit) -> tuple[np.ndarray, np.ndarray]:
        """The transverse multipliers of a synchronous cycle and the pattern of each across the
        subsystems (:func:`~stickslip.symmetry.mode_pattern` of its eigenvector, rows)."""
        Ba = symmetry_bases(self.system.state_names, self.groups)[1]
        mu, V = np.linalg.eig(Ba.T @ orbit.monodromy @ Ba)
        return mu, np.array([mode_pattern(self.system.state_names, self.groups, Ba @ V[:, j])
                             for j in range(len(mu))])

    def solve(self, prev: _Point, ab, fixed: int) -> _Point:
        """The bifurcation at names[fixed] = ab[fixed], from the previous point's cycle with the free
        parameter at ab[free]: projection onto the branch, then Brent's method along it (_Lost: why not)."""
        free = 1 - fixed
        z_prev = prev.z.copy()
        z_prev[-1] = prev.ab[free]
        DG = prev.DG
        if prev.DG is None or prev.free != free:  # the Jacobian in the other parameter: one more tangent run
            cp = self.continuer(fixed, prev.ab, z_prev)
            steps = max(1, math.ceil(z_prev[-2] / (self.m * self.h)))
            DG = cp.evaluate(z_prev, steps, cp.ref(z_prev), None)[1]
        c = self.continuer(fixed, ab, z_prev)
        t = np.linalg.svd(DG)[2][-1]
        t /= math.sqrt(t @ (c.w * t))
        z0 = z_prev.copy()
        z0[-1] = ab[free]
        sol = c.correct(z0, t, 0.0, c.ref(z0), None, maxiter=self.opts.max_iter)
        if sol is None:
            raise _Lost(f"no cycle converged near {self.where(ab)}")
        zp, DGp, orbit = sol[:3]
        tp = c.tangent(DGp, t)
        ref = c.ref(zp)
        got = {0.0: (zp, DGp, orbit)}
        near = prev.multiplier if math.isfinite(abs(prev.multiplier)) else self.multiplier(prev.orbit)

        def g(s: float) -> float:
            if s not in got:
                sol = c.correct(zp, tp, s, ref, DGp, maxiter=self.opts.max_iter)
                if sol is None:
                    raise _Lost(f"the cycle was lost along the branch at {self.names[free]} "
                                f"~ {zp[-1] + s * tp[-1]:.8g}, {self.where(ab)}")
                got[s] = sol[:3]
            value = self.test(c, got[s][1], got[s][2], tp, near)
            if not math.isfinite(value):
                raise _Lost(f"the {self.kind} multiplier is no longer there at {self.where(ab)}")
            return value

        lo, hi = _bracket(g, max(1e-3 * self.scale[free], 1e-9))
        s = brentq(g, lo, hi, xtol=XTOL * (1 + abs(zp[-1])), maxiter=60) if lo < hi else lo
        if abs(g(s)) > MAX_TEST:
            raise _Lost(f"the test function jumps ({g(s):.3g} at its sign change) near {self.where(ab)}: "
                        f"the critical multiplier was not followed continuously")
        z, DGs, orbit = got[s]
        if self.log[free] and not z[-1] > 0:
            raise _Lost(f"the root is at {self.names[free]} = {z[-1]:.6g}, outside its log axis (> 0)")
        ab_new = np.array(ab, float)
        ab_new[free] = z[-1]
        return _Point(z, free, ab_new, orbit, g(s), DGs, self.multiplier(orbit, near))


def _bracket(g, d: float) -> tuple[float, float]:
    """An interval of s around 0 where g changes sign, by secant steps from (0, d) (overshooting by
    1.2, each at most 8 times the previous); (0, 0) when g(0) = 0; _Lost when none is found in
    MAX_BRACKET steps."""
    s0, g0, s1 = 0.0, g(0.0), d
    if g0 == 0:
        return 0.0, 0.0
    g1 = g(s1)
    for _ in range(MAX_BRACKET):
        if g0 * g1 <= 0:
            return min(s0, s1), max(s0, s1)
        step = -1.2 * g1 * (s1 - s0) / (g1 - g0) if g1 != g0 else 8 * (s1 - s0)
        step = math.copysign(min(abs(step), 8 * abs(s1 - s0)), step)
        s0, g0, s1 = s1, g1, s1 + step
        g1 = g(s1)
    raise _Lost(f"the test function has no root near the prediction (last value {g1:.3g})")


def _walk(prob: _Problem, start: _Point, direction: float) -> tuple[list[_Point], str]:
    """One side of the curve: secant predictor in the scaled (a, b) plane, corrector at fixed parameter."""
    opts = prob.opts
    pts, ds, why = [start], opts.ds, ""
    d = np.array([0.0, direction])
    while len(pts) <= opts.max_points:
        u = prob.to_u(pts[-1].ab)
        if len(pts) > 1:
            d = u - prob.to_u(pts[-2].ab)
            d /= np.linalg.norm(d)
        fixed = int(np.argmax(np.abs(d)))
        pred = u + ds * d
        try:
            p = prob.solve(pts[-1], prob.from_u(pred), fixed)
        except _Lost as exc:
            p, why = None, str(exc)
        if p is not None and len(pts) > 1 and np.linalg.norm(prob.to_u(p.ab) - pred) > ds:  # > 60 deg off the secant
            p, why = None, f"the corrector moved farther than the step from {prob.where(prob.from_u(pred))}"
        if p is None:
            ds /= 2
            if ds < opts.ds_min:
                return pts, f"stopped at {prob.where(pts[-1].ab)} (step below ds_min): {why}"
            continue
        pts.append(p)
        if not prob.inside(p.ab):
            return pts, f"left the box at {prob.where(p.ab)}"
        if len(pts) > 5 and np.linalg.norm(prob.to_u(p.ab) - prob.to_u(start.ab)) < 0.5 * ds:
            return pts, f"closed curve (back at the start, {prob.where(start.ab)})"
        ds = min(1.5 * ds, opts.ds_max)
    return pts, f"max_points={opts.max_points} reached at {prob.where(pts[-1].ab)}"


def _special_points(prob: "_Problem", pts: list[_Point], stopped: list[str]) -> list[dict]:
    """The codim-2 points of a cycle-bifurcation curve, each refined between two of its points.

    On a Neimark-Sacker curve: the strong resonances 1:3 and 1:4, where the critical pair's angle
    passes 2 pi / 3 or pi / 2 (mu^3 = 1, mu^4 = 1), and 1:1 or 1:2 where the curve ends because the
    pair turned real near angle 0 or pi (a period-doubling curve: 1:2 when a second real negative
    multiplier is near its -1, :func:`_resonant_end`).  On every curve: a second multiplier crossing
    the unit circle (the count outside it changes, in any block), named by the two crossing
    multipliers (:func:`_meeting`: fold-flip, fold-Neimark-Sacker, ...; in the anti-phase block a
    transverse one, a +1 there a branch point), inside the box.  Each is a dict: ``type``, both
    parameters, ``between`` (the two point indices), ``block``, ``multiplier`` [re, im] and ``how``."""
    out = []
    theta = np.array([abs(np.angle(p.multiplier)) for p in pts])
    if prob.kind == "neimark_sacker":
        for name, at in RESONANCES.items():
            for i in np.flatnonzero((theta[:-1] - at) * (theta[1:] - at) < 0):
                p, how = _refine(prob, pts, int(i), lambda q, at=at: abs(np.angle(q.multiplier)) - at)
                if prob.inside(p.ab):
                    out.append(_special(name, prob.names, p, int(i), prob.key, p.multiplier,
                                        f"the critical pair's angle passes {at:.4f}{how}"))
    ends: dict[int, str] = {}
    for i, why in ([(0, stopped[0])] if len(stopped) == 2 else []) + [(len(pts) - 1, stopped[-1])]:
        ends[i] = ends.get(i, "") + why  # a one-point curve: both ends at 0
    for i, why in ends.items():
        if "no longer there" in why and prob.kind in ("neimark_sacker", "period_doubling"):
            near = _resonant_end(prob, pts[i], theta[i])
            if near:
                out.append(_special(near, prob.names, pts[i], i, prob.key, pts[i].multiplier,
                                    f"the curve ends where its critical multiplier leaves its kind, last seen at "
                                    f"angle {theta[i]:.3f}"))
    for i in range(len(pts) - 1):
        out += _crossings(prob, pts, i)
    return out


def _resonant_end(prob: "_Problem", p: _Point, theta: float) -> str | None:
    """The strong resonance where a curve ends as its multiplier leaves its kind: a Neimark-Sacker
    pair that turned real near angle 0 (1:1) or pi (1:2); a multiplier -1 of a flip curve that met
    a second real negative one there (1:2, when that one is within RESONANT_END of it); else None."""
    if prob.kind == "neimark_sacker":
        return "1:1 resonance" if theta < RESONANT_END else "1:2 resonance" if theta > math.pi - RESONANT_END else None
    if prob.mode is not None:  # the followed mode's multipliers only, the critical one left out
        mu = prob.mode_multipliers(p.orbit)
        mu = np.delete(mu, int(np.argmin(np.abs(mu - p.multiplier)))) if mu.size else mu
    else:
        others = _others(prob, p)
        mu = others.get(prob.key or "in_phase", others.get(None, np.empty(0)))
    second = mu[(np.abs(mu.imag) <= REAL * np.abs(mu)) & (mu.real < 0)]
    return "1:2 resonance" if second.size and np.min(np.abs(second - p.multiplier)) < SECOND_NEAR else None


def _others(prob: "_Problem", p: _Point) -> dict:
    """Per block, the multipliers of ``p``'s cycle but the trivial one and the curve's critical one
    (and its conjugate)."""
    out, c = {}, p.multiplier
    for block, mu in _blocks(p.orbit).items():
        if block != "anti_phase":
            mu = np.delete(mu, int(np.argmin(np.abs(mu - 1))))
        if block == prob.key or (prob.key is None and block == "in_phase"):
            for m in ([c, c.conjugate()] if abs(c.imag) > REAL * abs(c) else [c]):
                if mu.size and math.isfinite(abs(m)):
                    mu = np.delete(mu, int(np.argmin(np.abs(mu - m))))
        out[block] = mu
    return out


def _log_modulus(mu: np.ndarray) -> np.ndarray:
    """log |mu| (a multiplier 0 of a non-smooth or degenerate cycle: -inf, without a warning)."""
    with np.errstate(divide="ignore"):
        return np.log(np.abs(mu))


def _crossings(prob: "_Problem", pts: list[_Point], i: int) -> list[dict]:
    """Second multipliers crossing the unit circle between points i and i + 1 (inside the box)."""
    out = []
    a, b = _others(prob, pts[i]), _others(prob, pts[i + 1])
    for block in [blk for blk in a if blk in b and np.all(np.isfinite(a[blk])) and np.all(np.isfinite(b[blk]))]:
        la, lb = _log_modulus(a[block]), _log_modulus(b[block])
        if int(np.sum(la > OUTSIDE)) == int(np.sum(lb > OUTSIDE)):
            continue
        mu, lm = (a[block], la) if np.sum(la > OUTSIDE) > np.sum(lb > OUTSIDE) else (b[block], lb)
        cross = complex(mu[lm > OUTSIDE][np.argmin(lm[lm > OUTSIDE])])  # outside and nearest the circle

        def f(q: _Point, block=block) -> float:
            m = _others(prob, q).get(block)
            return float(_log_modulus(m[np.argmin(np.abs(m - cross))])) if m is not None and m.size else math.nan

        p, how = _refine(prob, pts, i, f)
        if not prob.inside(p.ab):
            continue
        m = _others(prob, p)[block]
        mu_p = complex(m[np.argmin(np.abs(m - cross))])
        what = "pair" if abs(cross.imag) > REAL * abs(cross) else "+1" if cross.real > 0 else "-1"
        side = {"anti_phase": " (anti-phase: transverse)", "in_phase": " (in-phase)"}.get(block, "")
        out.append(_special(_meeting(prob.kind, what, block), prob.names, p, i, block, mu_p,
                            f"a second multiplier{side} crosses the unit circle "
                            f"{'as a pair' if what == 'pair' else 'at ' + what}{how}"))
    return out


def _meeting(kind: str, what: str, block) -> str:
    """The name of a codim-2 point where a curve of ``kind`` meets a multiplier ``what`` ("+1", "-1",
    "pair") of ``block`` on the unit circle: fold-flip, fold-Neimark-Sacker, branch point-Neimark-Sacker
    (a transverse +1), double Neimark-Sacker, ..."""
    second = {"+1": "branch point" if block == "anti_phase" else "fold", "-1": "flip", "pair": "Neimark-Sacker"}[what]
    first = _CURVE_NAME[kind]
    if first == second:
        return f"double {first}"
    return "-".join(sorted((first, second), key=_NAME_ORDER.index))


def _refine(prob: "_Problem", pts: list[_Point], i: int, f) -> tuple[_Point, str]:
    """The point of the curve between pts[i] and pts[i + 1] where ``f`` (of a point) is 0, by the
    Illinois variant of regula falsi, each trial solved on the curve at the parameter that moves
    more between the two; with what is known of its place (a failed solve: the nearer end point)."""
    lo, hi = (pts[i], f(pts[i])), (pts[i + 1], f(pts[i + 1]))
    if not (math.isfinite(lo[1]) and math.isfinite(hi[1])) or lo[1] * hi[1] > 0:
        near = lo if abs(lo[1]) <= abs(hi[1]) else hi
        return near[0], " (to one step of the curve)"
    fixed = int(np.argmax(np.abs(prob.to_u(hi[0].ab) - prob.to_u(lo[0].ab))))
    side = 0
    for _ in range(REFINE_ITER):
        w = lo[1] / (lo[1] - hi[1])
        try:
            ua, ub = prob.to_u(lo[0].ab), prob.to_u(hi[0].ab)
            p = prob.solve(lo[0], prob.from_u(ua + w * (ub - ua)), fixed)
        except _Lost:
            break
        fp = f(p)
        if not math.isfinite(fp):
            break
        if abs(fp) <= REFINE_TOL:
            return p, ""
        if fp * lo[1] > 0:
            lo, hi = (p, fp), (hi[0], hi[1] / 2 if side == -1 else hi[1])
            side = -1
        else:
            lo, hi = (lo[0], lo[1] / 2 if side == 1 else lo[1]), (p, fp)
            side = 1
    near = lo if abs(lo[1]) <= abs(hi[1]) else hi
    return near[0], f" (refined to |test| = {abs(near[1]):.1e})"


def _special(name: str, names, p: _Point, i: int, block, mu: complex, how: str) -> dict:
    return {"type": name, names[0]: float(p.ab[0]), names[1]: float(p.ab[1]), "between": [int(i), int(i) + 1],
            "block": block, "multiplier": [float(mu.real), float(mu.imag)], "how": how}


def _start(system, params: Parameters, branch_point, names, kind):
    """(record type, block key, orbit, params at the orbit) of ``branch_point = (branch, index)``."""
    if not (isinstance(branch_point, tuple) and len(branch_point) == 2 and isinstance(branch_point[0], CycleBranch)):
        raise ParameterError(f"branch_point={branch_point!r} is invalid; allowed: (CycleBranch, index of one of "
                             f"its bifurcations)")
    branch, index = branch_point
    index = check_integer("index", index, low=0, high=len(branch.bifurcations) - 1)
    rec, orbit = branch.bifurcations[index], branch.special[index]
    if rec["type"] not in ("fold", *_CROSSING):
        raise ParameterError(f"bifurcation {index} is a {rec['type']!r}; allowed: fold, {', '.join(_CROSSING)}")
    if kind is not None and kind != rec["type"]:
        raise ParameterError(f"kind={kind!r} but bifurcation {index} of the branch is a {rec['type']!r}")
    if branch.param not in names:
        raise ParameterError(f"the branch is in {branch.param!r}, not one of names={list(names)}")
    at = params.replace(**{n: float(np.asarray(orbit.params)[parameter_mask(params, n)[0]][0]) for n in names})
    differ = [n for n, u, v in zip(system.parameter_names, at.vector(), orbit.params) if not math.isclose(u, v)]
    if differ:
        raise ParameterError(f"params differ from the branch's at {differ}: give the parameters it was computed at")
    return rec["type"], rec["subspace"], orbit, at


def continue_cycle_bifurcation(system, params, branch_point: tuple[CycleBranch, int],
                               names: tuple[str, str] = ("V0", "k"), *, kind: str | None = None,
                               options: CurveOptions | None = None, groups=None) -> CycleCurve:
    """Continue a fold, period doubling, Neimark-Sacker point or transverse-stability loss of a
    cycle branch in two parameters.

    Parameters
    ----------
    system : System
    params : Parameters or dict
        The parameters of the branch (the two continued ones are read off its cycle).
    branch_point : (CycleBranch, int)
        A branch of :func:`~stickslip.orbits.continue_orbit` or
        :func:`~stickslip.orbits.cycles_from_hopf` and the index of one of its ``bifurcations``
        ("fold", "period_doubling", "neimark_sacker" or the anti-phase "branch_point"; its
        ``subspace`` says the block).
    names : (str, str)
        The two parameters or group names (the branch's parameter is one of them); the first step
        moves the second, both ways when ``options.both_sides``.
    kind : str, optional
        The bifurcation type expected at that index (a ParameterError when it is another).
    options : CurveOptions
        ``ds``, ``ds_min``, ``ds_max`` (steps in the (a, b) plane, each parameter in units of its
        ``bounds`` range, or of its value when unbounded), ``max_points`` per side, ``tol`` (the
        shooting residual, relative to 1 + max|x|), ``max_iter`` (Newton iterations of one
        corrector), ``bounds`` (the box), ``log`` (parameters stepped in log), ``both_sides``;
        ``theta`` is not used.
    groups : list or False, optional
        Synchronisation groups (default ``system.groups``).

    Returns
    -------
    CycleCurve
        The points (both parameters, period, critical multiplier), and why each end stopped.
    """
    t0 = time.perf_counter()
    params = Parameters.of(system, params)
    names = _check_names(params, names)
    opts = (options or CurveOptions()).checked(names)
    typ, key, orbit, at = _start(system, params, branch_point, names, kind)
    if groups is False and key is not None:
        raise ParameterError(f"groups=False, but bifurcation {branch_point[1]} lies in the {key} block of a "
                             f"synchronous cycle (the branch was split by the groups); allowed: groups=None (the "
                             f"system's, {system.groups}) or the groups the branch was computed with")
    groups = system.groups if groups is None else (groups or None)
    prob = _Problem(system, at, names, typ, key, orbit, opts, groups)
    ab = np.array([parameter_mask(at, n)[1] for n in names])
    free = names.index(branch_point[0].param)
    seed = _Point(np.concatenate([orbit.segments.ravel(), [orbit.period, ab[free]]]), free, ab, orbit, math.nan, None)
    try:
        first = prob.solve(seed, ab, 1 - free)
    except _Lost as exc:
        raise ParameterError(f"the {typ} point could not be re-located at {prob.where(ab)}: {exc}") from None
    fwd, why_f = _walk(prob, first, 1.0)
    pts, stopped = fwd, [why_f]
    if opts.both_sides and not why_f.startswith("closed"):
        back, why_b = _walk(prob, first, -1.0)
        pts, stopped = back[::-1] + fwd[1:], [why_b, why_f]
    special = _special_points(prob, pts, stopped)
    return CycleCurve(typ, key, names, np.array([p.ab for p in pts]), np.array([p.z[-2] for p in pts]),
                      np.array([p.multiplier for p in pts]), np.array([p.test for p in pts]),
                      np.array([1 - p.free for p in pts]),
                      stopped, time.perf_counter() - t0, [p.orbit for p in pts], special, prob.mode)


__all__ = ["CycleCurve", "continue_cycle_bifurcation"]
