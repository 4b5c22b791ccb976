"""The one place a regime is decided: from invariant objects, convergence evidence, Lyapunov
exponents, section values, amplitudes and the transverse exponents of a synchronous motion.

Every label of the toolkit (``lyapunov`` results, sweep points, ``stickslip reproduce``'s
verdicts) comes from the functions here, so the rules are written once.

:func:`decide` (the full rules; the numbers come from :mod:`stickslip.evidence`) reads, in order:

1. computed invariant objects -- a periodic orbit with its Floquet multipliers
   (:func:`orbit_label`, the hook for the orbit continuation), the nearest equilibrium and its
   eigenvalues: the distance to it decaying / growing exponentially gives "fixed point",
   "transient (converging to the equilibrium, rate r)" or "escaping (from the equilibrium at rate
   r, matching its eigenvalue lambda)";
2. convergence evidence -- the spread abs(P_(n+m) - P_n) of the Poincare section points for
   m = 1..16 and its exponential decay rate, the return times, and whether the spectral lines are
   multiples of one frequency or combinations of two: "periodic (period-m)", "transient
   (converging to a period-m orbit, rate r)", "quasi-periodic", "unbounded / drifting",
   "undecided (span too short: ...)";
3. exponents with standard errors, resolved at 4 of them (:func:`resolved_sign`): "chaotic" /
   "hyperchaotic" only where no convergence is seen.

Any label drawn from a run whose stiffness monitor (:mod:`stickslip.stiffness`) left RK4's
stability region carries ``flagged=True``.

The short rules of :func:`classify` / :func:`regime_of` (exponents, amplitude and section values
alone) are:

- at rest (positions vary less than :data:`AMPLITUDE_TOL` over the record) -> ``fixed point``,
  whatever the finite-time exponents say;
- an exponent is resolved positive / negative beyond both 4 standard errors and ``tol`` (1e-3 per
  unit tau), zero when inside ±tol at 4 standard errors (:func:`resolved_sign`); two or more
  positive -> ``hyperchaotic``, one with the next not positive -> ``chaotic``; unresolved -> ``undecided``;
- otherwise the section values decide when given (a few values visited again and again ->
  ``periodic``), else the resolved zeros (one -> ``periodic``; two -> undecided: a torus needs its
  lines and no recurrence, which only :func:`stickslip.regime` looks for).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ParameterError
from .support import check_integer, check_number

REGIMES = ("fixed point", "periodic", "quasi-periodic", "chaotic", "hyperchaotic")
#: exponents within this of zero (per unit tau) cannot be told from zero over spans of ~10^4
DEFAULT_TOL = 1e-3
#: an orbit whose positions vary less than this over the record is at rest
AMPLITUDE_TOL = 1e-7


@dataclass(frozen=True)
class Exponents:
    """Exponents (descending) with their standard errors: what the rules below read."""

    exponents: np.ndarray
    stderr: np.ndarray


def amplitude(x: np.ndarray, n_positions: int) -> float:
    """Largest peak-to-peak excursion of any of the first ``n_positions`` states over the samples."""
    return float(np.max(np.ptp(np.asarray(x)[:, :n_positions], axis=0)))


def n_significant(exponents, stderr, tol: float = DEFAULT_TOL) -> int:
    """How many exponents are resolved positive (:func:`resolved_sign`: beyond 4 standard errors and tol)."""
    return resolved_sign(exponents, np.zeros(np.size(exponents)) if stderr is None else stderr, tol).count("+")


#: exponents are resolved beyond this many standard errors (the decisive rules, issue 19)
CONFIDENCE = 4.0


def resolved_sign(values, stderr, tol: float = DEFAULT_TOL, z: float = CONFIDENCE) -> list[str]:
    """Per exponent (1/tau): "+" when above both ``z`` standard errors and ``tol``, "-" when below
    both their negatives, "0" when the whole interval value ± z stderr lies inside ±tol, else "?"
    (not resolved: extend the span); "<=" when only ``value + z stderr <= tol`` is (not positive)."""
    lam = np.asarray(values, float).ravel()
    se = np.nan_to_num(np.abs(np.asarray(stderr, float).ravel()), nan=np.inf)
    out = []
    for v, s in zip(lam, se):
        if v - z * s > 0 and v > tol:
            out.append("+")
        elif v + z * s < 0 and v < -tol:
            out.append("-")
        elif abs(v) + z * s <= tol:
            out.append("0")
        elif v + z * s <= tol:
            out.append("<=")  # not positive, not yet told from zero
        else:
            out.append("?")
    return out


def exponent_verdict(signs: list[str]) -> str | None:
    """What resolved exponent signs (descending exponents of a flow, :func:`resolved_sign`) say: two
    "+" -> "hyperchaotic"; one "+" with the next resolved not positive -> "chaotic"; "0", "0" on top -> "quasi-periodic" (a torus: still
    to be shown by its lines); "0", "-" -> "periodic"; all "-" -> "fixed point"; None while an
    exponent that decides is not resolved."""
    if not signs or signs[0] == "?":
        return None
    pos = 0
    for s in signs:
        if s != "+":
            break
        pos += 1
    if pos >= 2:
        return "hyperchaotic"
    rest = signs[pos:pos + 1]
    if not rest or rest[0] == "?":
        return None
    if pos == 1:
        return "chaotic"
    if signs[0] == "<=":
        return None
    if signs[0] == "-":
        return "fixed point"
    nxt = signs[1:2]
    if not nxt:
        return "periodic"  # one exponent, resolved zero
    if nxt[0] in ("?", "<="):
        return None
    return "quasi-periodic" if nxt[0] == "0" else "periodic"


def classify(exponents, tol: float = DEFAULT_TOL, stderr=None, at_rest: bool = False,
             conserved: int = 0, z: float | None = None) -> str:
    """The regime of a flow from the signs of its Lyapunov exponents (per unit tau), by the rules of
    :func:`resolved_sign` and :func:`exponent_verdict` (issue 19): "hyperchaotic", "chaotic",
    "periodic", "fixed point", or "undecided" while an exponent that decides is not resolved at
    ``z`` standard errors (default :data:`CONFIDENCE`; no ``stderr``: the values are taken as exact).

    Two resolved zero exponents say "undecided (two zero exponents)": a torus is shown only by its
    lines and the absence of recurrence (:func:`stickslip.regime`), never by exponents alone.
    ``at_rest``: the orbit has come to rest -> "fixed point" whatever the signs.  ``conserved``: the
    number of conserved quantities, each adding a zero exponent that is no direction of the orbit."""
    lam = np.asarray(exponents, float).ravel()
    if lam.size == 0:
        raise ParameterError("classify needs at least one exponent")
    if not np.all(np.isfinite(lam)):
        raise ParameterError(f"non-finite exponents {lam}")
    check_number("tol", tol, low=0)
    check_integer("conserved", conserved, low=0, high=lam.size - 1)
    if at_rest:
        return "fixed point"
    se = np.zeros(lam.size) if stderr is None else np.asarray(stderr, float).ravel()
    order = np.argsort(-lam)
    signs = resolved_sign(lam[order], se[order], tol, CONFIDENCE if z is None else z)
    for _ in range(int(conserved)):  # drop the zero closest to zero of each conserved quantity
        zeros = [i for i, s in enumerate(signs) if s == "0"]
        if zeros:
            signs.pop(min(zeros, key=lambda i: abs(lam[order][i])))
    verdict = exponent_verdict(signs)
    if verdict is None:
        return "undecided"
    return "undecided (two zero exponents)" if verdict == "quasi-periodic" else verdict


def classify_points(values: np.ndarray, rel_tol: float = 1e-3) -> str:
    """A label from section values (or local maxima) of one state alone: ``fixed point`` for
    one value, ``period-m`` for m distinct values (m <= 16, each visited at least twice),
    else ``irregular``; ``no crossings`` when there are none."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return "no crossings"
    if v.size == 1:
        return "fixed point"
    if np.ptp(v) < 1e-7 * max(1.0, np.abs(v).max()):
        return "period-1"
    scale = max(np.ptp(v), 1e-12)
    m = np.unique(np.round((v - v.min()) / (rel_tol * scale))).size
    return f"period-{m}" if m <= 16 and v.size >= 2 * m else "irregular"


def regime_of(res, amp: float, section=None, tol: float = DEFAULT_TOL) -> str:
    """The regime from exponents ``res`` (anything with ``.exponents`` and ``.stderr``), the
    amplitude ``amp`` of the motion and, optionally, section values (or local maxima) of one state
    over the same motion: at rest -> "fixed point"; resolved positive exponents (:func:`classify`)
    -> "chaotic" / "hyperchaotic"; section values visited again and again -> "periodic"; else what
    :func:`classify` says ("undecided" while not resolved; never "quasi-periodic" from these alone)."""
    if amp < AMPLITUDE_TOL:
        return "fixed point"
    verdict = classify(res.exponents, tol, stderr=res.stderr)
    if verdict in ("chaotic", "hyperchaotic"):
        return verdict
    if section is not None and np.size(section) >= 2 and classify_points(np.asarray(section, float)).startswith(
            "period-"):
        return "periodic"
    return verdict


def union(transverse, tangential) -> Exponents:
    """The full spectrum along a synchronous orbit: in-manifold and transverse exponents
    together (the Jacobian splits into the two blocks there), sorted descending."""
    ex = np.concatenate([np.asarray(transverse.exponents, float), np.asarray(tangential.exponents, float)])
    se = np.concatenate([np.asarray(transverse.stderr, float), np.asarray(tangential.stderr, float)])
    o = np.argsort(-ex)
    return Exponents(ex[o], se[o])


def sync_stability(transverse, amp: float = np.inf, equilibrium: dict | None = None,
                   tol: float = DEFAULT_TOL) -> tuple[str, str]:
    """("stable" | "unstable" | "undecided", basis) of a synchronous motion.

    At rest the exact answer is the sign of the equilibrium's largest transverse eigenvalue
    (``equilibrium["max_real_part_transverse"]``); otherwise the largest transverse exponent
    resolved as :func:`resolved_sign` says (beyond 4 standard errors and tol)."""
    if amp < AMPLITUDE_TOL and equilibrium and equilibrium.get("max_real_part_transverse") is not None:
        re = equilibrium["max_real_part_transverse"]
        return ("stable" if re < 0 else "unstable"), f"equilibrium's transverse eigenvalues (max Re {re:+.2e})"
    lam = np.asarray(transverse.exponents, float)
    if lam.size == 0:
        raise ParameterError("sync_stability needs at least one transverse exponent")
    top = int(np.argmax(lam))
    se = float(np.nan_to_num(np.asarray(transverse.stderr, float)[top], nan=0.0))
    sign = resolved_sign([lam[top]], [se], tol)[0]
    state = {"+": "unstable", "-": "stable"}.get(sign, "undecided")
    return state, f"largest transverse exponent {lam[top]:+.2e} ± {se:.1e}"



STABLE = {"stable": True, "unstable": False, "undecided": None}

# ---- the full rules: invariant objects, convergence evidence, exponents ---------------------------

#: the categories of :class:`Label` (``regime``)
LABELS = ("fixed point", "periodic", "quasi-periodic", "chaotic", "hyperchaotic", "transient", "escaping",
          "unbounded", "unbounded / drifting", "multistable", "undecided")
#: categories that are not the answer yet: a window with one of these is extended
UNSETTLED = ("transient", "escaping", "undecided")
#: an exponential trend counts when its fit explains this much of the variance of the log ...
FIT_R2 = 0.9
#: ... and it spans at least this many e-folds over the window
MIN_EFOLDS = 1.0
#: a fitted rate matches an eigenvalue's real part within this relative difference
RATE_MATCH = 0.3
#: section points recur (periodic orbit) when abs(P_(n+m) - P_n) / (their range) is below this
PERIODIC_TOL = 1e-5
#: section periods tried (crossings per period)
MAX_PERIOD = 64
#: fewest crossings for a section verdict
MIN_CROSSINGS = 12


@dataclass(frozen=True)
class Label:
    """A regime label with what it rests on.

    ``regime``: one of :data:`LABELS`; ``text``: the full label ("transient (converging to a
    period-1 orbit, rate -2.1e-03 per tau)"); ``attractor``: what the motion is or converges to
    ("fixed point", "periodic", ..., "none"); ``basis``: the evidence in words; ``flagged``: drawn
    from a run outside RK4's stability region (not to be trusted)."""

    regime: str
    text: str
    attractor: str
    basis: str
    flagged: bool = False

    def to_dict(self) -> dict:
        return {"regime": self.regime, "label": self.text, "attractor": self.attractor, "basis": self.basis,
                "flagged": self.flagged}

    def __str__(self) -> str:
        return self.text + (" [FLAGGED: step outside RK4's stability region]" if self.flagged else "")


def exponential_trend(t, y, blocks: int = 20) -> dict:
    """Fit log(block maxima of y) = a + rate t (the envelope of an oscillating decay or growth).

    Returns ``rate`` (per unit tau), ``r2`` of the fit, ``efolds`` = |rate| x span, ``start`` and
    ``end`` (first and last block maxima); rate NaN when fewer than 4 positive blocks."""
    t, y = np.asarray(t, float), np.abs(np.asarray(y, float))
    nb = max(1, min(blocks, len(t) // 2))
    tb = np.array([b.mean() for b in np.array_split(t, nb)]) if len(t) else np.zeros(0)
    yb = np.array([b.max() for b in np.array_split(y, nb)]) if len(y) else np.zeros(0)
    ok = yb > 0
    out = {"rate": float("nan"), "r2": 0.0, "efolds": 0.0, "start": float(yb[0]) if yb.size else 0.0,
           "end": float(yb[-1]) if yb.size else 0.0}
    if ok.sum() < 4:
        return out
    ly = np.log(yb[ok])
    A = np.vstack([np.ones(ok.sum()), tb[ok]]).T
    coef, *_ = np.linalg.lstsq(A, ly, rcond=None)
    res = ly - A @ coef
    var = float(np.sum((ly - ly.mean()) ** 2))
    out.update(rate=float(coef[1]), r2=float(1 - np.sum(res ** 2) / var) if var > 0 else 0.0,
               efolds=float(abs(coef[1]) * (tb[ok][-1] - tb[ok][0])))
    return out


def fit_rate(fit: dict | None) -> float:
    """The rate of an :func:`exponential_trend` fit, NaN when there is none (JSON's null included)."""
    r = None if not fit else fit.get("rate")
    return float("nan") if r is None else float(r)


def _is_trend(fit: dict | None, sign: int) -> bool:
    r = fit_rate(fit)
    return bool(np.isfinite(r) and np.sign(r) == sign and fit["r2"] >= FIT_R2 and fit["efolds"] >= MIN_EFOLDS)


def section_convergence(times, points) -> dict:
    """How the section points P_n (rows of ``points``, crossing ``times``) recur.

    For m = 1..16, D_m(n) = max_i abs(P_(n+m),i - P_n,i) / (range of the points); ``period`` is the
    smallest m whose final level (median of the last quarter of D_m) is within 10x the best,
    ``spread`` that level, ``trend`` the exponential fit of D_m against time
    (:func:`exponential_trend`), ``return_time_cv`` the relative spread of t_(n+m) - t_n over the
    last quarter."""
    t, P = np.asarray(times, float), np.atleast_2d(np.asarray(points, float))
    keep = np.isfinite(t) & np.all(np.isfinite(P), axis=1) if len(t) else np.zeros(0, bool)
    t, P = t[keep], P[keep]  # a crossing the refinement could not place is no evidence
    n = len(t)
    out = {"crossings": int(n), "period": None, "spread": None, "trend": None, "return_time_cv": None}
    if n < MIN_CROSSINGS:
        return out
    scale = max(float(np.max(np.ptp(P, axis=0))), AMPLITUDE_TOL)
    levels, series = {}, {}
    for m in range(1, min(MAX_PERIOD, n // 3) + 1):
        d = np.max(np.abs(P[m:] - P[:-m]), axis=1) / scale
        series[m] = d
        levels[m] = float(np.median(d[-max(2, len(d) // 4):]))
    best = min(levels.values())
    m = min(k for k, v in levels.items() if v <= max(10 * best, PERIODIC_TOL))
    rt = t[m:] - t[:-m]
    last = rt[-max(2, len(rt) // 4):]
    out.update(period=m, spread=levels[m], trend=exponential_trend(t[m:], series[m], blocks=10),
               return_time=float(np.mean(last)), return_time_cv=float(np.std(last) / np.mean(last)))
    return out


def spectral_structure(freqs, resolution: float) -> dict:
    """Whether spectral lines ``freqs`` (cycles per tau, strongest first) are multiples of one
    frequency or integer combinations abs(a f1 + b f2) (abs(a), abs(b) <= 4) of two whose ratio is no p/q with q <= 8
    at this resolution, within
    2 x ``resolution``: ``{"structure": "none" | "one frequency" | "two frequencies" |
    "other", "base": f0, "pair": [f1, f2]}``."""
    f = np.sort(np.asarray([x for x in freqs if x > 0], float))
    tol = 1.5 * float(resolution)
    if f.size == 0:
        return {"structure": "none", "base": None, "pair": None}

    def harmonics_of(f0):
        return f0 > 4 * tol and bool(np.all(np.abs(f / f0 - np.round(f / f0)) * f0 <= tol))

    for q in range(1, 9):  # the base may be a subharmonic of the lowest line (period-q)
        if harmonics_of(f[0] / q):
            return {"structure": "one frequency", "base": float(f[0] / q), "pair": None}
    ab = [(a, b) for a in range(-4, 5) for b in range(-4, 5) if (a, b) != (0, 0)]
    for j in range(1, f.size):
        f1, f2 = f[0], f[j]
        if f1 <= 4 * tol or any(abs(q * f2 - round(q * f2 / f1) * f1) <= q * tol for q in range(1, 9)):
            continue  # too close to a rational ratio p/q (q <= 8) at this resolution: not independent
        combos = np.array([abs(a * f1 + b * f2) for a, b in ab])
        if all(np.min(np.abs(combos - x)) <= tol for x in f):
            return {"structure": "two frequencies", "base": None, "pair": [float(f1), float(f2)]}
    return {"structure": "other", "base": None, "pair": None}


def orbit_label(orbit) -> Label | None:
    """The label from a computed periodic orbit (the hook for the orbit continuation): anything
    with ``multipliers`` (Floquet multipliers, the trivial one included), ``stable`` (bool) and
    ``period`` (tau).  A stable orbit is the attractor -> "periodic"; an unstable one is no
    attractor -> None (the other evidence decides)."""
    if orbit is None or not getattr(orbit, "stable", False):
        return None
    mu = np.sort(np.abs(np.asarray(orbit.multipliers, complex)))[::-1]
    nontrivial = mu[1:] if mu.size > 1 else mu
    return Label("periodic", f"periodic (computed orbit, period {orbit.period:.6g} tau)", "periodic",
                 f"a computed periodic orbit of period {orbit.period:.6g} with largest non-trivial Floquet "
                 f"multiplier |mu| = {nontrivial.max() if nontrivial.size else 0:.4f} < 1")


def _largest(pairs) -> float:
    """The largest |multiplier| of [re, im] pairs other than the trivial one (closest to 1)."""
    mu = [complex(*m) for m in pairs or []]
    if not mu:
        return 0.0
    trivial = min(range(len(mu)), key=lambda i: abs(mu[i] - 1))
    rest = [abs(m) for i, m in enumerate(mu) if i != trivial]
    return max(rest, default=0.0)


def largest_exponent_regime(lam: float, stderr: float, at_rest: bool = False, tol: float = DEFAULT_TOL) -> str:
    """What the largest exponent alone can say (1/tau), resolved as :func:`resolved_sign` says: at
    rest or negative -> "fixed point"; positive -> "chaotic"; else "undecided": one exponent at
    zero cannot tell a periodic orbit from a torus or a slow approach to rest."""
    sign = resolved_sign([lam], [float(np.nan_to_num(stderr, nan=0.0))], tol)[0]
    if at_rest or sign == "-":
        return "fixed point"
    return "chaotic" if sign == "+" else "undecided"


def orbit_text(found: dict) -> str:
    """The label a computed periodic orbit gives at one parameter value (an entry of
    :func:`stickslip.orbits.paper_orbit_summary`: ``from_run`` -- the orbit the paper protocol's
    run settles on, Newton-converged -- and ``on_branches`` -- cycles of the continued branches).

    A synchronous orbit is classified within the synchronisation manifold by its in-phase
    multipliers and, in the full space, by its anti-phase ones; others by all multipliers."""
    o = found.get("from_run")
    if o is None:
        others = found.get("on_branches") or []
        periods = ", ".join(f"{b['period']:.5g}" for b in others[:4])
        return (f"no attracting periodic orbit from the run ({found.get('from_run_note') or 'not periodic'})"
                + (f"; {len(others)} cycle(s) on the computed branches (period {periods}), none stable"
                   if others and not any(b.get("stable") for b in others) else
                   f"; {len(others)} cycle(s) on the computed branches (period {periods})" if others else ""))
    T = o["period"]
    if o.get("synchronous"):
        mi, ma = _largest(o["in_phase_multipliers"]), max((abs(complex(*m)) for m in o["anti_phase_multipliers"]),
                                                           default=0.0)
        return (f"periodic (computed synchronous orbit, period {T:.6g} tau): within the synchronisation manifold "
                f"{'stable' if mi < 1 else 'unstable'} (largest in-phase |multiplier| {mi:.4g}); transversally "
                f"{'stable' if ma < 1 else 'unstable'} (largest anti-phase |multiplier| {ma:.4g}); "
                f"|trivial multiplier - 1| = {o['trivial_multiplier_error']:.1e}")
    m = _largest(o["multipliers"])
    return (f"periodic (computed orbit, period {T:.6g} tau): {'stable' if m < 1 else 'unstable'} (largest "
            f"non-trivial |multiplier| {m:.4g}); |trivial multiplier - 1| = {o['trivial_multiplier_error']:.1e}")


def _equilibrium_label(ev: dict) -> Label | None:
    """Rule 1: the distance to the nearest equilibrium decaying or growing exponentially (a growth
    wins even below the at-rest threshold: a slow escape from an unstable equilibrium), or at rest."""
    eq, dist = ev.get("equilibrium"), ev.get("distance")
    if not eq or not dist:
        return None
    re, lam = eq["max_real"], complex(*eq["eigenvalue"])
    which = f"its eigenvalue {lam.real:+.3e}{lam.imag:+.3e}i" + (f" ({eq['subspace']})" if eq.get("subspace") else "")
    r = fit_rate(dist)
    match = np.isfinite(r) and abs(r - re) <= RATE_MATCH * max(abs(re), 1e-12)
    if _is_trend(dist, -1) and not (ev["amplitude"] < AMPLITUDE_TOL and dist["end"] < AMPLITUDE_TOL):
        return Label("transient", f"transient (converging to the equilibrium, rate {r:+.2e} per tau)", "fixed point",
                     f"distance to the equilibrium decays from {dist['start']:.1e} to {dist['end']:.1e} "
                     f"({dist['efolds']:.1f} e-folds, fit r2 {dist['r2']:.3f}); max Re of {which}"
                     + (" matches" if match else ""))
    if _is_trend(dist, +1):
        tail = f", matching {which}" if match else f"; {which} does not match"
        return Label("escaping", f"escaping (from the equilibrium at rate {r:+.2e} per tau{tail})", "none",
                     f"distance to the equilibrium grows from {dist['start']:.1e} to {dist['end']:.1e} "
                     f"({dist['efolds']:.1f} e-folds, fit r2 {dist['r2']:.3f})")
    if ev["amplitude"] < AMPLITUDE_TOL and dist["end"] < AMPLITUDE_TOL:
        if re < 0:
            return Label("fixed point", "fixed point", "fixed point",
                         f"at rest at the equilibrium (distance {dist['end']:.1e}; stable: max Re of {which})")
        return Label("fixed point", f"fixed point (unstable: max Re of {which} > 0)", "none",
                     f"at rest on an unstable equilibrium (distance {dist['end']:.1e}): a perturbation grows")
    return None


def _section_label(ev: dict) -> Label | None:
    """Rule 2: recurrence of the section points (periodic, converging, or not recurring)."""
    sec = ev.get("section") or {}
    if not sec.get("period"):
        return None
    m, spread, tr = sec["period"], sec["spread"], sec["trend"]
    rt = f"return time {sec['return_time']:.6g} tau (relative spread {sec['return_time_cv']:.1e})"
    if spread <= PERIODIC_TOL:
        return Label("periodic", f"periodic (period-{m})", "periodic",
                     f"{sec['crossings']} section crossings recur every {m} to {spread:.1e} of their range; {rt}")
    if _is_trend(tr, -1):
        return Label("transient", f"transient (converging to a period-{m} orbit, rate {tr['rate']:+.2e} per tau)",
                     "periodic", f"the section spread |P(n+{m}) - P(n)| decays from {tr['start']:.1e} to "
                     f"{tr['end']:.1e} of the points' range ({tr['efolds']:.1f} e-folds, fit r2 {tr['r2']:.3f}); {rt}")
    if tr and fit_rate(tr) < 0 and tr["r2"] >= FIT_R2:
        return Label("undecided", f"undecided (span too short: the period-{m} section spread decays at "
                     f"{tr['rate']:+.2e} per tau, only {tr['efolds']:.2f} e-folds over the window)", "undecided",
                     f"section spread {spread:.1e} of the range, still decaying; {rt}")
    return None


def _exponent_label(ev: dict, exponents, tol: float) -> Label:
    """Rule 3: no convergence seen -- the exponents and the spectral lines decide."""
    sec, spec = ev.get("section") or {}, ev.get("spectrum") or {}
    lines = spec.get("structure", "none")
    spread = f"section spread {sec['spread']:.2e} (period-{sec['period']} best)" if sec.get("period") else \
        f"{sec.get('crossings', 0)} section crossings"
    if exponents is None:
        if lines == "two frequencies":
            return Label("quasi-periodic", "quasi-periodic", "quasi-periodic",
                         f"{spread}, not recurring; spectral lines are combinations of f1, f2 = {spec['pair']}")
        return Label("undecided", "undecided (no exponents and no recurrence)", "undecided", spread)
    lam = np.asarray(exponents.exponents, float)
    se = np.nan_to_num(np.asarray(exponents.stderr, float))
    verdict = exponent_verdict(resolved_sign(lam, se, tol))
    ex = f"lambda1 = {lam[0]:+.4f} ± {se[0]:.4f}" + (f", lambda2 = {lam[1]:+.4f} ± {se[1]:.4f}" if lam.size > 1 else "")
    if verdict in ("chaotic", "hyperchaotic"):
        return Label(verdict, verdict, verdict, f"{ex} (resolved beyond {CONFIDENCE:g} standard errors and {tol:g}); "
                     f"{spread}, not recurring")
    if verdict == "quasi-periodic" and lines == "two frequencies":
        return Label("quasi-periodic", "quasi-periodic", "quasi-periodic",
                     f"{ex}; {spread}, not recurring; lines at combinations of f1, f2 = {spec['pair']}")
    if verdict is None:
        return Label("undecided", f"undecided (span too short: {ex} not resolved at {CONFIDENCE:g} standard "
                     f"errors)", "undecided", f"{spread}, not recurring; spectral lines: {lines}")
    return Label("undecided", f"undecided (span too short: {spread}, not recurring, no positive exponent, "
                 f"spectral lines: {lines})", "undecided", ex)


def decide(ev: dict, exponents=None, orbit=None, tol: float = DEFAULT_TOL) -> Label:
    """The regime label of one window of a run from its evidence (see the module's rules).

    Parameters
    ----------
    ev : dict
        Evidence as made by :func:`stickslip.evidence.gather`: ``amplitude``, ``finite``,
        ``equilibrium`` (``max_real``, ``eigenvalue`` [re, im], ``subspace``), ``distance`` and
        ``envelope`` (:func:`exponential_trend` fits), ``section``
        (:func:`section_convergence`), ``spectrum`` (:func:`spectral_structure` plus peaks),
        ``stiffness`` (:func:`stickslip.stiffness.step_adequacy`).
    exponents : optional
        Anything with ``exponents`` and ``stderr`` (per unit tau), of the same motion.
    orbit : optional
        A computed periodic orbit (``multipliers``, ``stable``, ``period``): see :func:`orbit_label`.
    tol : float
        Exponents inside ±tol at 4 standard errors count as zero (1/tau; :func:`resolved_sign`).

    Returns
    -------
    Label
    """
    label = _decide(ev, exponents, orbit, tol)
    st = ev.get("stiffness") or {}
    if st and not st.get("inside", True):
        label = Label(label.regime, label.text, label.attractor,
                      label.basis + f"; RUN FLAGGED: max h abs(lambda) = {st['max_h_lambda']:.3g} > {st['bound']}", True)
    return label


def evidence_label(ev: dict, orbit=None) -> Label | None:
    """Rules 1 and 2 alone (invariant objects and convergence evidence): None when only the
    exponents can decide (then compute them and call :func:`decide`)."""
    if not ev.get("finite", True):
        return Label("unbounded / drifting", "unbounded / drifting (the run became non-finite)", "none",
                     "non-finite state")
    for rule in (lambda: orbit_label(orbit), lambda: _equilibrium_label(ev)):
        label = rule()
        if label is not None:
            return label
    env = ev.get("envelope")
    if _is_trend(env, +1):
        return Label("unbounded / drifting", f"unbounded / drifting (amplitude grows at {env['rate']:+.2e} per tau)",
                     "none", f"oscillation envelope grows from {env['start']:.2e} to {env['end']:.2e} "
                     f"({env['efolds']:.1f} e-folds, fit r2 {env['r2']:.3f}), no equilibrium eigenvalue matches")
    label = _section_label(ev)
    if label is not None:
        return label
    sec = ev.get("section") or {}
    if sec.get("crossings", 0) < MIN_CROSSINGS:
        return Label("undecided", f"undecided (span too short: {sec.get('crossings', 0)} section crossings, "
                     f"at least {MIN_CROSSINGS} needed)", "undecided", f"amplitude {ev['amplitude']:.2e}")
    return None


def _decide(ev: dict, exponents, orbit, tol: float) -> Label:
    label = evidence_label(ev, orbit)
    return label if label is not None else _exponent_label(ev, exponents, tol)


def full_space_label(in_manifold: Label, transverse_state: str, perturbed: Label | None = None) -> str:
    """The label of a synchronous motion in the full phase space: a periodic or resting in-manifold
    motion with an unstable transverse direction is "transversally unstable synchronous ...", not
    chaos; ``perturbed``: what a slightly asymmetric start does."""
    what = {"fixed point": "fixed point", "periodic": "periodic orbit"}.get(in_manifold.attractor)
    if what is None or transverse_state == "stable":
        text = in_manifold.text if transverse_state == "stable" else \
            f"{in_manifold.text}, synchronisation {transverse_state}"
    else:
        text = f"transversally {transverse_state} synchronous {what}"
        if in_manifold.regime == "transient":
            text += " (approached slowly)"
    if perturbed is not None and transverse_state != "stable":
        text += f"; a perturbed start: {perturbed.text}"
    return text
