"""Two-parameter continuation of equilibrium bifurcations: Hopf and fold curves, codim-2 points.

A Hopf curve is continued on the standard extended system (Kuznetsov, *Elements of Applied
Bifurcation Theory*, 3rd ed., sec. 10.2.2, the real form)

    f(x, a, b) = 0,   (J_B^2 + kappa I) v = 0,   c1 . v = 1,   c2 . v = 0,

unknowns y = (x, a, b, v, kappa), with J_B = B^T J B the Jacobian restricted to the block B (the
in-phase or the anti-phase basis of :func:`stickslip.symmetry.symmetry_bases` where the critical
eigenvector lies, the identity for a plain system) and kappa = omega^2; the fold curve on
f = 0, J_B v = 0, c1 . v = 1.  c1 = v_prev / |v_prev|^2 and c2 (the direction orthogonal to v_prev
in the two-dimensional null space of J_B^2 + kappa I) are re-chosen after every step, so the
current point stays a solution.  The system and its Jacobian are one CasADi expression graph
built from the generated ``rhs`` (second derivatives of f exactly: CasADi's jacobian of the
jacobian).  kappa passes through 0 at a Bogdanov-Takens point and is negative beyond it (a neutral
saddle, eigenvalues +-sqrt(-kappa)), so the curve goes on through.

Pseudo-arclength (Keller) in the weighted norm: each parameter in units of its range (the
``bounds``; a ``log`` parameter is continued in log), the other unknowns with weight ``theta``.
Test functions between consecutive points, each located by bisection along the arclength:
Bogdanov-Takens (kappa = 0), Bautin / generalized Hopf (the first Lyapunov coefficient l1 = 0,
Kuznetsov's formula with CasADi derivatives: :func:`stickslip.orbits.first_lyapunov_coefficient`),
zero-Hopf (another real eigenvalue through 0) and double Hopf (another complex pair through the
axis), the last two in either block (``other_block`` says which).  On a fold curve: a second
real eigenvalue through 0 in the same block is Bogdanov-Takens, a pair is zero-Hopf, a real one
in the other block a double zero.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .equilibria import FixedPoint, arclength_root, fixed_points
from .errors import ConvergenceError, ParameterError
from .orbits import first_lyapunov_coefficient, parameter_mask
from .params import Parameters
from .support import check_integer, check_number, html_pre
from .symmetry import is_equivariant, swap_permutation, symmetry_bases

BLOCKS = ("in-phase", "anti-phase")
#: l1 is followed only where its terms exceed this times ||J|| (|q| = 1): below, f is linear along the
#: critical mode to that accuracy and the sign of l1 is round-off (the paper model's simple Hopf
#: curves: terms of 1e-9 .. 1e-14, with ||J|| ~ 4)
L1_RESOLVED = 1e-6


@dataclass(frozen=True)
class CurveOptions:
    """Options of a two-parameter continuation (BifurcationKit's ContinuationPar, in spirit).

    ds, ds_min, ds_max : float
        First, smallest and largest pseudo-arclength step (parameters in units of their range).
    max_points : int
        Points per direction.
    tol : float
        Max-norm of the extended system's residual at a solution.
    max_iter : int
        Newton iterations of one corrector (fewer than half of them: the step grows by 1.5).
    theta : float
        Weight of the state, eigenvector and kappa in the arclength (parameters: 1).
    bounds : dict
        ``{name: (lo, hi)}``: the curve stops where it leaves this box (also the parameter scale).
    log : tuple of str
        Parameters continued in log (positive ones, e.g. a coupling over decades).
    both_sides : bool
        Continue in both directions from the start point (else the second parameter increasing).
    """

    ds: float = 0.01
    ds_min: float = 1e-7
    ds_max: float = 0.05
    max_points: int = 400
    tol: float = 1e-10
    max_iter: int = 8
    theta: float = 0.1
    bounds: dict = field(default_factory=dict)
    log: tuple = ()
    both_sides: bool = True

    def checked(self, names: tuple[str, str]) -> CurveOptions:
        """These options with every value checked (ParameterError naming a bad one)."""
        check_number("ds_min", self.ds_min, low=0, low_open=True)
        check_number("ds_max", self.ds_max, low=self.ds_min)
        check_number("ds", self.ds, low=self.ds_min, high=self.ds_max)
        check_integer("max_points", self.max_points, low=1, high=100_000)
        check_number("tol", self.tol, low=0, low_open=True)
        check_integer("max_iter", self.max_iter, low=1, high=100)
        check_number("theta", self.theta, low=0, low_open=True)
        for name, box in self.bounds.items():
            if name not in names or len(tuple(box)) != 2:
                raise ParameterError(f"bounds {name!r}: {box!r} is invalid; allowed: {{name: (lo, hi)}} for "
                                     f"the continued parameters {list(names)}")
            lo, hi = (check_number(f"bounds {name}", v) for v in box)
            if not lo < hi or (name in self.log and lo <= 0):
                raise ParameterError(f"bounds {name}={box!r} are invalid; allowed: lo < hi (lo > 0 for a log parameter)")
        for name in self.log:
            if name not in names:
                raise ParameterError(f"log={self.log!r} names {name!r}; allowed: the continued parameters {list(names)}")
        return self


@dataclass
class Codim2Curve:
    """A Hopf or fold curve in two parameters and the codim-2 points on it.

    ``values`` (N, 2): the two parameters along the curve; ``x`` (N, n_states): the equilibrium;
    ``omega`` (N,): angular frequency of the critical pair (1/tau; NaN beyond a Bogdanov-Takens
    point, where kappa < 0; 0 on a fold curve); ``kappa`` (N,) = omega^2; ``l1`` (N,): first
    Lyapunov coefficient (Hopf curves; NaN where kappa <= 0 or where it is unresolved, i.e. its
    terms are below :data:`L1_RESOLVED` ||J|| or cancel to round-off, so its sign means nothing); ``on_axis``:
    how many eigenvalues (a pair counts once, a real one once) of the whole Jacobian lie within
    1e-6 max|lambda| of the imaginary axis at the start: more than 1 means the start is degenerate
    (several at once) and the codim-2 labels of that curve are formal; ``block``: "in-phase",
    "anti-phase" or None (no symmetry); ``special``: one dict per codim-2 point ({"type",
    name: value for both names, "omega", "other_block", "converged"}); ``stopped``: why each
    end stopped; ``seconds``: wall time."""

    kind: str
    names: tuple[str, str]
    block: str | None
    values: np.ndarray
    x: np.ndarray
    omega: np.ndarray
    kappa: np.ndarray
    l1: np.ndarray
    special: list[dict]
    stopped: list[str]
    seconds: float
    on_axis: int = 1

    def __repr__(self) -> str:
        a, b = self.names
        lines = [f"Codim2Curve: {self.kind} curve in ({a}, {b}), {self.block or 'whole system'}, {len(self.values)} "
                 f"points, {a} {self.values[:, 0].min():.6g} .. {self.values[:, 0].max():.6g}, {b} "
                 f"{self.values[:, 1].min():.6g} .. {self.values[:, 1].max():.6g}, {self.seconds:.2f} s"]
        if self.on_axis > 1:
            lines.append(f"  degenerate start: {self.on_axis} eigenvalues or pairs on the imaginary axis at once")
        for s in self.special:
            other = f", other pair in the {s['other_block']} block" if s.get("other_block") else ""
            lines.append(f"  {s['type']:17s} {a} = {s[a]:.8g}, {b} = {s[b]:.8g}, omega {s['omega']:.6g}{other}")
        lines += [f"  end: {s}" for s in self.stopped]
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        return html_pre(repr(self))

    def to_dict(self) -> dict:
        """JSON-ready (NaN becomes null through :func:`stickslip.support.to_jsonable`)."""
        a, b = self.names
        return {"kind": self.kind, "names": list(self.names), "block": self.block,
                a: self.values[:, 0].tolist(), b: self.values[:, 1].tolist(), "omega": self.omega.tolist(),
                "kappa": self.kappa.tolist(), "l1": self.l1.tolist(), "special": self.special,
                "stopped": self.stopped, "seconds": self.seconds, "on_axis": self.on_axis}


# ---- the extended systems --------------------------------------------------------------------


class _Problem:
    """The extended system G(y, c) = 0 of one curve as a CasADi Function, and what to read off a point.

    y = (x, a, b, v[, kappa]); a and b are log(value) for ``log`` parameters."""

    def __init__(self, system, params: Parameters, names, kind: str, block: str | None, basis: np.ndarray,
                 log) -> None:
        self.system, self.kind, self.names, self.block, self.basis = system, kind, tuple(names), block, basis
        self.log = tuple(n in log for n in names)
        n, m = system.n_states, basis.shape[1]
        self.n, self.m = n, m
        masks = [parameter_mask(params, nm)[0].astype(float) for nm in names]
        p0 = np.asarray(params.vector(), float) * (1 - masks[0] - masks[1])
        self.p0, self.masks = p0, masks
        x, v = ca.SX.sym("x", n), ca.SX.sym("v", m)
        ab = ca.SX.sym("ab", 2)
        c = ca.SX.sym("c", 2 * m)
        vals = [ca.exp(ab[i]) if self.log[i] else ab[i] for i in range(2)]
        p = ca.DM(p0) + vals[0] * ca.DM(masks[0]) + vals[1] * ca.DM(masks[1])
        f = ca.Function.load(str(system.folder / "rhs.casadi"))(x, p)
        B = ca.DM(basis)
        JB = B.T @ ca.jacobian(f, x) @ B
        if kind == "hopf":
            kappa = ca.SX.sym("kappa")
            y = ca.vertcat(x, ab, v, kappa)
            G = ca.vertcat(f, JB @ (JB @ v) + kappa * v, ca.dot(c[:m], v) - 1, ca.dot(c[m:], v))
        else:
            y = ca.vertcat(x, ab, v)
            G = ca.vertcat(f, JB @ v, ca.dot(c[:m], v) - 1)
        self.fun = ca.Function(f"{kind}_extended", [y, c], [G, ca.jacobian(G, y)])
        self.size = int(y.numel())

    def value(self, y: np.ndarray) -> np.ndarray:
        """The two parameters' values at y."""
        ab = y[self.n:self.n + 2]
        return np.array([math.exp(v) if lg else v for v, lg in zip(ab, self.log)])

    def params(self, y: np.ndarray) -> np.ndarray:
        a, b = self.value(y)
        return self.p0 + a * self.masks[0] + b * self.masks[1]

    def eval(self, y, c) -> tuple[np.ndarray, np.ndarray]:
        G, D = self.fun(y, c)
        return np.asarray(G).ravel(), np.asarray(D)

    def kappa(self, y) -> float:
        return float(y[-1]) if self.kind == "hopf" else 0.0

    def normalisation(self, y) -> np.ndarray:
        """c = (c1, c2) for the point y: c1 = v/|v|^2, c2 orthogonal to v in the null space of
        J_B^2 + kappa I (zeros on a fold curve)."""
        v = y[self.n + 2:self.n + 2 + self.m]
        c1 = v / (v @ v)
        if self.kind != "hopf":
            return np.concatenate([c1, np.zeros(self.m)])
        JB = self.basis.T @ self.system.jacobian(y[:self.n], self.params(y)) @ self.basis
        _, _, Vt = np.linalg.svd(JB @ JB + y[-1] * np.eye(self.m))
        plane = Vt[-2:].T
        w = plane @ np.linalg.lstsq(plane, v, rcond=None)[0]
        r = plane[:, 0] - w * (w @ plane[:, 0]) / (w @ w)
        if np.linalg.norm(r) < 1e-3:
            r = plane[:, 1] - w * (w @ plane[:, 1]) / (w @ w)
        return np.concatenate([c1, r / np.linalg.norm(r)])


# ---- pseudo-arclength ------------------------------------------------------------------------


def _correct(prob: _Problem, y_pred, t, W, c, opts: CurveOptions):
    """Keller's corrector from the predictor y_pred, orthogonal to t in the W inner product:
    (y, iterations) or None."""
    y = np.array(y_pred, float)
    wt = W * t
    for it in range(opts.max_iter + 1):
        G, D = prob.eval(y, c)
        if not np.all(np.isfinite(G)):
            return None
        if np.max(np.abs(G)) <= opts.tol and it:
            return y, it
        if it == opts.max_iter:
            return None
        try:
            dy = np.linalg.solve(np.vstack([D, wt]), -np.append(G, wt @ (y - y_pred)))
        except np.linalg.LinAlgError:
            return None
        y = y + dy
    return None


def _tangent(prob: _Problem, y, c, W, t_prev) -> np.ndarray:
    """Unit tangent (W norm) at y, oriented along t_prev."""
    _, D = prob.eval(y, c)
    try:
        t = np.linalg.solve(np.vstack([D, W * t_prev]), np.eye(len(y))[-1])
    except np.linalg.LinAlgError:
        t = np.linalg.svd(D)[2][-1]
    t /= math.sqrt(t @ (W * t))
    return t if t @ (W * t_prev) > 0 else -t


class _Curve:
    """One side of a curve: its points and the codim-2 points between them."""

    def __init__(self, prob: _Problem, groups, opts: CurveOptions, W: np.ndarray) -> None:
        self.prob, self.opts, self.W = prob, opts, W
        self.bases = symmetry_bases(prob.system.state_names, groups) if groups else None
        self.own = prob.block

    # -- what is read off a point --
    def others(self, y) -> dict:
        """Per block, its eigenvalues without the curve's critical ones."""
        J = self.prob.system.jacobian(y[:self.prob.n], self.prob.params(y))
        blocks = ({None: np.linalg.eigvals(J)} if self.bases is None else
                  {k: np.linalg.eigvals(B.T @ J @ B) for k, B in zip(BLOCKS, self.bases)})
        ev = blocks[self.own]
        kap = self.prob.kappa(y)
        crit = ([1j * math.sqrt(kap), -1j * math.sqrt(kap)] if kap >= 0 else [math.sqrt(-kap), -math.sqrt(-kap)]) \
            if self.prob.kind == "hopf" else [0.0]
        keep = np.ones(len(ev), bool)
        for z in crit:
            d = np.where(keep, np.abs(ev - z), np.inf)
            keep[int(np.argmin(d))] = False
        blocks[self.own] = ev[keep]
        return blocks

    def counts(self, y) -> dict:
        """Per block, its non-critical eigenvalues with real part > 1e-10 (1 + max|lambda|)."""
        others = self.others(y)
        scale = 1e-10 * (1 + max(np.max(np.abs(e)) if e.size else 0 for e in others.values()))
        return {k: int(np.count_nonzero(e.real > scale)) for k, e in others.items()}

    def l1(self, y, gated: bool = True) -> float:
        """l1 at y; NaN where kappa <= 0, or (``gated``) where it is unresolved (its terms below
        L1_RESOLVED ||J||: the sign test between points needs both resolved, the bisection then
        follows the raw value, which goes to 0 with the cubic terms at a Bautin point)."""
        kap = self.prob.kappa(y)
        if self.prob.kind != "hopf" or kap <= 0:
            return math.nan
        x, p = y[:self.prob.n], self.prob.params(y)
        r = first_lyapunov_coefficient(self.prob.system, p, x, math.sqrt(kap))
        resolved = r["nonlinear_size"] >= L1_RESOLVED * np.linalg.norm(self.prob.system.jacobian(x, p))
        return r["l1"] if not gated or (resolved and r["criticality"] != "degenerate") else math.nan

    # -- the walk --
    def walk(self, y, c, t) -> tuple[list[np.ndarray], list[dict], str]:
        opts, prob, W = self.opts, self.prob, self.W
        pts, special = [y], []
        ds, start = opts.ds, y
        state = self.observe(y)
        while len(pts) <= opts.max_points:
            got = _correct(prob, y + ds * t, t, W, c, opts)
            if got is None:
                ds /= 2
                if ds < opts.ds_min:
                    return pts, special, f"corrector failed at {self.where(y)} (step below ds_min)"
                continue
            yn, its = got
            cn = prob.normalisation(yn)
            tn = _tangent(prob, yn, cn, W, t)
            new = self.observe(yn)
            special += self.events(y, t, c, ds, state, new)
            y, c, t, state = yn, cn, tn, new
            pts.append(y)
            if not self.inside(y):
                return pts, special, f"left the box at {self.where(y)}"
            if len(pts) > 5 and math.sqrt((y - start) @ (W * (y - start))) < 0.5 * ds:
                return pts, special, "closed curve (back at the start)"
            if its <= opts.max_iter // 2:
                ds = min(1.5 * ds, opts.ds_max)
        return pts, special, f"max_points={opts.max_points} reached at {self.where(y)}"

    def where(self, y) -> str:
        return ", ".join(f"{n} = {v:.8g}" for n, v in zip(self.prob.names, self.prob.value(y)))

    def inside(self, y) -> bool:
        return all(self.opts.bounds[n][0] <= v <= self.opts.bounds[n][1]
                   for n, v in zip(self.prob.names, self.prob.value(y)) if n in self.opts.bounds)

    def observe(self, y) -> dict:
        return {"kappa": self.prob.kappa(y), "l1": self.l1(y), "counts": self.counts(y)}

    def events(self, y, t, c, ds, before: dict, after: dict) -> list[dict]:
        """Codim-2 points between y and the next point (ds along t): BT and Bautin as roots of the
        continuous kappa and l1 (:func:`~stickslip.equilibria.arclength_root`), count changes by
        bisection."""
        out = []
        if self.prob.kind == "hopf":
            for key, kind in (("kappa", "bogdanov_takens"), ("l1", "bautin")):
                if before[key] * after[key] < 0:
                    yc, ok = arclength_root(lambda s: self.corrected(y + s * t, t, c),
                                            lambda z, k=key: self.observe_one(z, k), ds, 1e-12 * max(ds, 1.0))
                    out.append(self.special(y if yc is None else yc, kind, None, ok))
        for blk, n0 in before["counts"].items():
            if after["counts"][blk] != n0:
                out.append(self.locate(y, t, c, ds, lambda z, b=blk, n=n0: self.counts(z)[b] == n, blk))
        return out

    def corrected(self, y0, t, c):
        """The corrected point from the predictor y0, or None where the corrector fails."""
        got = _correct(self.prob, y0, t, self.W, c, self.opts)
        return None if got is None else got[0]

    def observe_one(self, y, key):
        return self.prob.kappa(y) if key == "kappa" else self.l1(y, gated=False)

    def locate(self, y, t, c, ds, same, blk) -> dict:
        """Bisection along the arclength on the count indicator ``same`` (True on y's side)."""
        lo, hi, ym = 0.0, ds, y
        yh = None
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            got = self.corrected(y + mid * t, t, c)
            if got is None:
                break
            ym = got
            if same(ym):
                lo = mid
            else:
                hi, yh = mid, ym
            if hi - lo <= 1e-12 * max(ds, 1.0):
                break
        yc = yh if yh is not None else ym
        return self.special(yc, self.count_kind(yc, blk), blk, hi - lo <= 1e-9 * max(ds, 1.0))

    def special(self, yc, kind, blk, converged) -> dict:
        """The record of a codim-2 point at yc."""
        a, b = self.prob.names
        va, vb = self.prob.value(yc)
        kap = self.prob.kappa(yc)
        return {"type": kind, a: float(va), b: float(vb),
                "omega": math.sqrt(kap) if kap > 0 else 0.0, "kappa": kap,
                "l1": self.l1(yc), "other_block": blk, "converged": bool(converged)}

    def count_kind(self, y, blk) -> str:
        """The type of a count change in block ``blk``: from the other eigenvalue nearest the axis."""
        ev = self.others(y)[blk]
        z = ev[int(np.argmin(np.abs(ev.real)))]
        real = abs(z.imag) <= 1e-6 * (1 + abs(z))
        if self.prob.kind == "hopf":
            return "zero_hopf" if real else "double_hopf"
        if not real:
            return "zero_hopf"
        return "bogdanov_takens" if blk == self.own else "double_zero"


# ---- start and the public functions ----------------------------------------------------------


def _check_names(params: Parameters, names) -> tuple[str, str]:
    if not (isinstance(names, (tuple, list)) and len(names) == 2 and all(isinstance(n, str) for n in names)
            and names[0] != names[1]):
        raise ParameterError(f"names={names!r} is invalid; allowed: two different parameter or group names, "
                             f"e.g. ('V0', 'k')")
    masks = [parameter_mask(params, n)[0] for n in names]  # ParameterError: unknown name, unequal group
    if np.any(masks[0] & masks[1]):
        raise ParameterError(f"names={names!r} overlap (both set {np.array(params.names)[masks[0] & masks[1]].tolist()}); "
                             f"allowed: two parameters or groups that set different entries")
    return tuple(names)


def _start_point(system, params: Parameters, point, names, guess):
    """(Parameters at the point, FixedPoint, omega or None, subspace or None, the fixed parameter)."""
    if isinstance(point, FixedPoint):
        return params, point, None, None, names[1]
    if not isinstance(point, dict) or not any(n in point for n in names):
        raise ParameterError(f"point={point!r} is invalid; allowed: a FixedPoint at params, or a bifurcation "
                             f"dict from continuation(...).bifurcations with a value for one of {list(names)}")
    free = next(n for n in names if n in point)
    fixed = names[1] if free == names[0] else names[0]
    value = check_number(f"point[{free!r}]", point[free])
    at = params.replace(**{free: value})
    seed = np.zeros(system.n_states) if guess is None else system.check_state(guess, "guess")
    # at a fold Newton on f alone converges slowly: a looser residual, else the guess itself
    # (the extended system, regular there, then corrects it)
    fps = fixed_points(system, at, guesses=[seed], groups=False) or \
        fixed_points(system, at, guesses=[seed], groups=False, tol=1e-7, maxiter=200)
    fp = fps[0] if fps else FixedPoint(seed, np.zeros((0, 0)), np.zeros(0, complex), False, None, None, None)
    omega = point.get("omega")
    return at, fp, (float(omega) if omega else None), point.get("subspace"), fixed


def _choose_block(system, x, p, groups, kind, omega, subspace):
    """(block name or None, basis, the critical eigenvalue and eigenvector in it)."""
    J = system.jacobian(x, p)
    blocks = {None: np.eye(system.n_states)}
    if groups:
        perm = swap_permutation(system.state_names, groups)
        if np.max(np.abs(x - x[perm])) <= 1e-9 * (1 + np.max(np.abs(x))) and is_equivariant(system, p, groups):
            blocks = dict(zip(BLOCKS, symmetry_bases(system.state_names, groups)))
    if subspace is not None and subspace not in blocks:
        raise ParameterError(f"subspace {subspace!r} is invalid here; allowed: {[b for b in blocks if b]} "
                             f"(a symmetric equilibrium of a system with groups) or None")
    best = None
    for name, B in blocks.items():
        if subspace is not None and name != subspace:
            continue
        ev, V = np.linalg.eig(B.T @ J @ B)
        if kind == "hopf":
            score = np.where(ev.imag > 1e-12, np.abs(ev.real) + (np.abs(ev.imag - omega) if omega else 0), np.inf)
        else:
            score = np.abs(ev)
        i = int(np.argmin(score))
        if np.isfinite(score[i]) and (best is None or score[i] < best[0]):
            best = (score[i], name, B, ev[i], V[:, i])
    if best is None:
        raise ParameterError("no complex eigenvalue pair at this equilibrium: not a Hopf point")
    return best[1:]


def _continue(kind: str, system, params, point, names, options, groups, guess) -> Codim2Curve:
    t0 = time.perf_counter()
    params = Parameters.of(system, params)  # Parameters, a dict of names or None (else a clear error)
    names = _check_names(params, names)
    opts = (options or CurveOptions()).checked(names)
    groups = system.groups if groups is None else (groups or None)
    if isinstance(point, dict) and point.get("type", kind) != kind:
        raise ParameterError(f"point is a {point['type']!r} record; continue_{kind} needs a {kind!r} one")
    at, fp, omega, subspace, fixed = _start_point(system, params, point, names, guess)
    p = at.vector()
    block, B, lam, q = _choose_block(system, fp.x, p, groups, kind, omega, subspace)
    prob = _Problem(system, at, names, kind, block, B, opts.log)
    ab = [parameter_mask(at, n)[1] for n in names]
    ab = [math.log(v) if lg else v for v, lg in zip(ab, prob.log)]
    v = np.real(q) / np.linalg.norm(np.real(q)) if kind == "fold" else np.real(q / q[np.argmax(np.abs(q))])
    y = np.concatenate([fp.x, ab, v] + ([[lam.imag ** 2]] if kind == "hopf" else []))
    c = prob.normalisation(y)
    W = _weights(prob, at, opts)
    e = np.zeros(prob.size)
    e[prob.n + names.index(fixed)] = 1.0
    got = _correct(prob, y, e, np.ones(prob.size), c, opts)
    if got is None:
        raise ConvergenceError(f"the {kind} point did not converge from {names[0]}, {names[1]} = "
                               f"{prob.value(y).tolist()} (extended system: Newton failed)")
    y = got[0]
    c = prob.normalisation(y)
    _, D = prob.eval(y, c)
    t = np.linalg.svd(D)[2][-1]
    t /= math.sqrt(t @ (W * t))
    lead = prob.n + 1 if abs(t[prob.n + 1]) > 1e-8 else prob.n
    t = t if t[lead] > 0 else -t
    curve = _Curve(prob, groups if block else None, opts, W)
    fwd, sp_f, why_f = curve.walk(y, c, t)
    pts, special, stopped = fwd, sp_f, [why_f]
    if opts.both_sides and not why_f.startswith("closed"):
        back, sp_b, why_b = curve.walk(y, c, -t)
        pts, special, stopped = back[::-1] + fwd[1:], sp_b[::-1] + sp_f, [why_b, why_f]
    return _result(prob, curve, pts, special, stopped, time.perf_counter() - t0, _on_axis(system, prob, y))


def _on_axis(system, prob: _Problem, y) -> int:
    """Eigenvalues (pairs once) of the whole Jacobian within 1e-6 max|lambda| of the imaginary axis."""
    ev = np.linalg.eigvals(system.jacobian(y[:prob.n], prob.params(y)))
    near = ev[(np.abs(ev.real) <= 1e-6 * np.max(np.abs(ev))) & (ev.imag >= 0)]
    return int(len(near))


def _weights(prob: _Problem, params: Parameters, opts: CurveOptions) -> np.ndarray:
    W = np.full(prob.size, opts.theta)
    for i, n in enumerate(prob.names):
        v = parameter_mask(params, n)[1]
        if n in opts.bounds:
            lo, hi = opts.bounds[n]
            scale = math.log(hi / lo) if prob.log[i] else hi - lo
        else:
            scale = 1.0 if prob.log[i] else max(abs(v), 1e-3)
        W[prob.n + i] = 1 / scale ** 2
    return W


def _result(prob, curve: _Curve, pts, special, stopped, seconds, on_axis: int) -> Codim2Curve:
    Y = np.array(pts)
    kap = np.array([prob.kappa(y) for y in Y])
    omega = np.where(kap >= 0, np.sqrt(np.abs(kap)), np.nan) if prob.kind == "hopf" else np.zeros(len(Y))
    return Codim2Curve(prob.kind, prob.names, prob.block, np.array([prob.value(y) for y in Y]), Y[:, :prob.n],
                       omega, kap, np.array([curve.l1(y) for y in Y]), special, stopped, seconds, on_axis)


def continue_hopf(system, params, point, names: tuple[str, str] = ("V0", "k"), *, options: CurveOptions | None = None,
                  groups=None, guess=None) -> Codim2Curve:
    """Continue a Hopf point of equilibria in two parameters.

    Parameters
    ----------
    system : System
    params : Parameters or dict
        The parameters at the start (the continued ones are overwritten from ``point``).
    point : dict or FixedPoint
        A Hopf record of ``continuation(...).bifurcations`` (its value of one of ``names``,
        ``omega`` (1/tau) and ``subspace``), or a FixedPoint at ``params`` (then the pair nearest
        the axis is continued).
    names : (str, str)
        The two parameters (or group names such as ``V0``, ``k``).
    options : CurveOptions
        Steps, tolerances, the box and log parameters.
    groups : list or False, optional
        Synchronisation groups (default ``system.groups``; False: no in-phase / anti-phase split).
    guess : state, optional
        Newton guess of the equilibrium (default zeros).

    Returns
    -------
    Codim2Curve
        The curve, its block, and the Bogdanov-Takens, Bautin, zero-Hopf and double Hopf points on it.
    """
    return _continue("hopf", system, params, point, names, options, groups, guess)


def continue_fold(system, params, point, names: tuple[str, str] = ("V0", "k"), *, options: CurveOptions | None = None,
                  groups=None, guess=None) -> Codim2Curve:
    """Continue a fold (saddle-node) of equilibria in two parameters; as :func:`continue_hopf`, with
    ``point`` a fold record of ``continuation(...).bifurcations`` or a FixedPoint (the real
    eigenvalue nearest 0 is continued).  Codim-2 points: Bogdanov-Takens, zero-Hopf, double zero."""
    return _continue("fold", system, params, point, names, options, groups, guess)


__all__ = ["CurveOptions", "Codim2Curve", "continue_hopf", "continue_fold"]
