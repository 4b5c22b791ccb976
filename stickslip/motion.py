"""Decided motions (issue 19): an ensemble of starts in SIMD lanes, run window after window until the
evidence decides what the motion is, or the budget is spent.

:func:`regime` runs the start and ``members - 1`` perturbations of it (size ``perturbation``; for an
exactly synchronous start, symmetric ones that keep the synchronisation manifold) as one batch of the
lanes kernel.  After each window (the first ``window`` tau, then doubling) every unsettled member is
judged, in this order (the rules are :mod:`stickslip.regimes`'s, the numbers :mod:`stickslip.evidence`'s):

1. unbounded -- the state turned non-finite or left the box ``max abs(x_i) <= box`` (the model's
   stated scale, ``System.box``: 10 for the paper's), with its peaks per window as the growth evidence;
2. equilibria -- at rest on a stable equilibrium, or converging to / escaping from one at a fitted
   rate that matches its eigenvalue's real part (``RATE_MATCH``);
3. periodic orbits -- the section points recur (periods up to ``MAX_PERIOD`` crossings) or their
   spread decays, then the orbit is solved by shooting (:func:`stickslip.orbits.orbit_from_run`);
   it settles the member when its multipliers make it stable (in-phase ones for a synchronous motion);
4. exponents -- the member's Lyapunov exponents over the window (in lanes, accumulated over windows);
   the ensemble's mean and standard error decide: a value is resolved when more than ``confidence``
   standard errors from zero, or inside ``±tol`` at that confidence.  Chaos ("chaotic" /
   "hyperchaotic") is settled only when resolved and sustained over ``chaos_span``; a torus
   ("quasi-periodic") only with two resolved zero exponents, two incommensurate spectral lines and no
   recurrence up to ``MAX_PERIOD`` crossings.

Members that settle on different objects are reported as such ("6 of 8 settle on ...; 2 still
chaotic at the budget": a chaotic transient).  "undecided" is given only after the budget, with
the reason.  Times are tau; rates and exponents per unit tau.
"""
from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from .errors import ConvergenceError, ParameterError, SimulationError
from .evidence import check_section, gather, torus_lines
from .lyapunov import cvodes_exponents, largest_exponents_batch
from .orbits import orbit_from_run
from .regimes import (DEFAULT_TOL, MAX_PERIOD, PERIODIC_TOL, RATE_MATCH, Label, evidence_label, exponent_verdict, fit_rate,
                      full_space_label, resolved_sign)
from .runs import simulate
from .stiffness import RK4_REAL_BOUND, StepSizeWarning
from .stiff import DEFAULT_ATOL, DEFAULT_RTOL
from .support import check_choice, check_integer, check_number, to_jsonable
from .symmetry import group_order, is_equivariant, orbit_average, swap_permutation, sync_error
from .system import System
from .trajectory import Trajectory, run_metadata

#: the default evidence budget per start (tau)
DEFAULT_BUDGET = 1e5
#: exponents, rates: resolved beyond this many standard errors
CONFIDENCE = 4.0
#: at most this many samples per member and window are recorded (the record step grows with the window)
MAX_SAMPLES = 50_000
#: members per lanes batch of a window (a member turning non-finite re-runs only its batch)
RUN_BATCH = 16
#: escaping counts as decided while the distance to the equilibrium is below this fraction of the state's
#: scale 1 + max|x*| (still in its neighbourhood, where the linearisation's rate is what the fit shows)
ESCAPE_NEAR = 0.5
#: section points recurring to this fraction of their range are worth a shooting attempt
NEAR_RECURRENCE = 1e-3
#: at most this many ensemble members (eight SIMD blocks of the lanes kernel)
MAX_MEMBERS = 64
#: two chaotic sets (or tori) are one when every state's time average agrees within this fraction of
#: its standard deviation, or within CONFIDENCE standard errors of the two averages (block means)
FEATURE_MATCH = 0.25
#: blocks of a window whose means give its time averages' standard errors
FEATURE_BLOCKS = 16
#: a member whose end state lies within this fraction of the scale of a stable orbit already found,
#: with a matching section return time, is on that orbit (no second shooting)
ON_KNOWN_ORBIT = 1e-6
#: the longest CVODES run of a window (tau): where CVODES fails, the window is judged up to there
CVODES_PIECE = 2000.0


class StepTooLarge(Exception):
    """A window left RK4's stability region (``max_h_lambda`` at ``tau``) and ``h / divisor`` fits it:
    :func:`regime` runs again at that step."""

    def __init__(self, divisor: int, max_h_lambda: float, tau: float) -> None:
        super().__init__(f"max h|lambda| = {max_h_lambda:.3g} > {RK4_REAL_BOUND} by tau = {tau:.6g}")
        self.divisor, self.max_h_lambda, self.tau = divisor, max_h_lambda, tau


def _check_step(ctx: "Evidence", trajs: dict) -> None:
    """Raise :class:`StepTooLarge` when a window left RK4's stability region and a step divisor of at
    most ``ctx.refine_limit`` brings it back inside (with 5 % to spare) -- unless |lambda| has grown
    by more than half over what a coarser step saw (``ctx.stiffness_seen``): then the smaller step
    resolves stiffer states (stick phases), no step within reach fits, and the run goes on flagged."""
    worst = max((((tr.meta.get("stiffness") or {}).get("max_h_lambda") or 0.0), float(tr.t[-1]))
                for tr in trajs.values()) if trajs else (0.0, 0.0)
    growing = ctx.stiffness_seen > 0 and worst[0] / ctx.h > 1.5 * ctx.stiffness_seen
    if worst[0] > RK4_REAL_BOUND and not growing:
        divisor = int(np.ceil(1.05 * worst[0] / RK4_REAL_BOUND))
        if divisor <= ctx.refine_limit:
            raise StepTooLarge(divisor, *worst)


@dataclass
class Member:
    """One start of the ensemble and what is known of it so far."""

    index: int
    x: np.ndarray
    t: float = 0.0
    label: Label | None = None
    settled: bool = False
    settled_at: float | None = None
    windows: list = field(default_factory=list)
    orbit: object = None
    chaotic_since: float | None = None
    chaos: Label | None = None  # its exponents' chaotic label, once resolved
    aperiodic: bool = False  # its last window showed no object (only exponents could decide)
    evidence: dict | None = None
    mean: np.ndarray | None = None  # the last window's time average of every state
    spread: np.ndarray | None = None  # and its standard deviation (a chaotic set's features)
    mean_se: np.ndarray | None = None  # and the standard error of that average (FEATURE_BLOCKS block means)
    sync: float | None = None  # the largest synchronisation error |x_I - x_II| over the last window's last quarter
    place: np.ndarray | None = None  # the equilibrium a member settled on, or its orbit's time average
    period: float | None = None  # of the periodic orbit it settled on (tau)
    lines: dict | None = None  # the spectral line structure of its last window (evidence.torus_lines)
    window: Trajectory | None = None  # that window, kept until its exponents are judged
    recurrence: tuple | None = None  # (crossings, return time) of the last window's recurring section
    failure: str | None = None  # why CVODES could not carry it on (method "cvodes")
    failed_nonfinite: bool = False  # and whether its run had turned non-finite
    Q: np.ndarray | None = None  # tangent columns where its exponent run stopped
    x_tangent: np.ndarray | None = None  # and the state there
    sums: dict = field(default_factory=dict)  # exponent accumulators: span, weighted sums, squared errors
    peaks: list = field(default_factory=list)  # max abs(x_i) of each judged window (the growth evidence)

    def accumulate(self, key: str, values: np.ndarray, stderr: np.ndarray, span: float) -> None:
        s = self.sums.setdefault(key, {"span": 0.0, "sum": np.zeros(len(values)), "var": np.zeros(len(values))})
        s["span"] += span
        s["sum"] = s["sum"] + np.asarray(values, float) * span
        s["var"] = s["var"] + (np.nan_to_num(np.asarray(stderr, float), nan=0.0) * span) ** 2

    def estimate(self, key: str) -> tuple[np.ndarray, np.ndarray, float] | None:
        s = self.sums.get(key)
        if not s or s["span"] <= 0:
            return None
        return s["sum"] / s["span"], np.sqrt(s["var"]) / s["span"], s["span"]

    def to_dict(self) -> dict:
        ex = self.estimate("exponents")
        return {"member": self.index, "regime": self.label.regime if self.label else "undecided",
                "label": self.label.text if self.label else "undecided", "attractor":
                self.label.attractor if self.label else "undecided", "basis": self.label.basis if self.label else "",
                "settled": self.settled, "settled_at": self.settled_at, "span": self.t, "windows": self.windows,
                "period": self.period, "place": self.place,
                "exponents": None if ex is None else {"values": ex[0], "block_stderr": ex[1], "span": ex[2]}}


@dataclass(frozen=True)
class Evidence:
    """What every judgement of a set of starts needs: the model, parameters and the options
    (:func:`decide_starts`), and the stable orbits found so far."""

    system: System
    p: np.ndarray
    h: float
    section: tuple
    synchronous: bool
    tol: float
    confidence: float
    box: float
    chaos_span: float
    n_exponents: int
    pooled: bool = True  # members share one ensemble of exponents (perturbations of one start)
    known: list = field(default_factory=list)  # stable orbits found so far: (member, one period's samples)
    budget: float = DEFAULT_BUDGET  # tau per member
    settle_escape: bool = True  # escaping an equilibrium at its eigenvalue's rate decides (else: run on)
    chaos_to_budget: bool = False  # chaos settles only at the budget (exponents stop once resolved)
    exponent_members: int | None = None  # independent starts: at most this many of a feature group run exponents
    refine_limit: int = 1  # a window outside RK4's stability region stops the loop if h / n (n <= this) fits
    stiffness_seen: float = 0.0  # the largest |lambda| seen at a coarser step (1/tau; 0: none)
    method: str = "rk4"  # the windows' integrator: the lanes' RK4, or "cvodes" (its exponents off the manifold)


@dataclass
class RegimeResult:
    """What a motion is, with the evidence that decided it (:func:`regime`).

    ``label``: the ensemble's :class:`~stickslip.regimes.Label` (within the synchronisation
    manifold for an exactly synchronous start); ``full_space``: the full-space label of a
    synchronous motion (transverse eigenvalues, anti-phase multipliers or transverse exponents),
    else None; ``members``: per member its label, span (tau), when it settled and its exponents;
    ``groups``: members grouped by the object they settled on; ``exponents``: the ensemble's mean,
    standard error (``stderr``, of the ensemble) and block errors (``block_stderr``) of the members
    still decided by exponents, 1/tau; ``transverse``: the same for the largest transverse exponent;
    ``span``: the longest member's span (tau); ``stopped``: why the evidence stopped; ``cpu``: CPU
    seconds spent."""

    label: Label
    full_space: str | None
    members: list
    groups: list
    exponents: dict | None
    transverse: dict | None
    span: float
    budget: float
    stopped: str
    cpu: float
    synchronous: bool
    orbit: object = None
    meta: dict = field(default_factory=dict)
    synchronisation: str | None = None  # a synchronous motion's: "stable" | "unstable" | "undecided"
    synchronisation_basis: str = ""  # what decided it (eigenvalues, multipliers or transverse exponents)

    @property
    def regime(self) -> str:
        return self.label.regime

    def to_dict(self) -> dict:
        return to_jsonable({**self.label.to_dict(), "full_space": self.full_space, "synchronous": self.synchronous,
                            "span": self.span, "budget": self.budget, "stopped": self.stopped, "cpu_seconds": self.cpu,
                            "members": self.members, "groups": self.groups, "exponents": self.exponents,
                            "transverse": self.transverse, "meta": self.meta,
                            "synchronisation": self.synchronisation, "synchronisation_basis": self.synchronisation_basis,
                            "orbit": None if self.orbit is None else self.orbit.to_dict()})

    def __repr__(self) -> str:
        full = f"; full space: {self.full_space}" if self.full_space else ""
        return (f"RegimeResult({self.label.text}{full}; {len(self.members)} members, span {self.span:.6g} tau of "
                f"{self.budget:.6g}, {self.stopped}; {self.cpu:.1f} s CPU)")

    def _repr_html_(self) -> str:
        rows = "".join(f"<tr><td>{g['count']}</td><td>{g['label']}</td></tr>" for g in self.groups)
        return (f"<b>RegimeResult</b>: {self.label.text}<br>{self.full_space or ''}<br>evidence: {self.label.basis}"
                f"<table><tr><th>members</th><th>object</th></tr>{rows}</table>")


def _synchronous(system: System, p: np.ndarray, xs) -> bool:
    """Every state of ``xs`` exactly synchronous, in a model whose subsystems are identical at ``p``
    (only then does the motion stay on the synchronisation manifold)."""
    return bool(system.groups) and is_equivariant(system, p) and all(
        float(sync_error(system.state_names, system.groups, np.asarray(x)[None, :])[0]) == 0.0 for x in xs)


def _starts(system: System, p: np.ndarray, x0, members: int, perturbation: float, seed: int) -> list:
    """The start and ``members - 1`` perturbations of it (max-norm ``perturbation``); symmetric
    ones (kept on the manifold) when the start is exactly synchronous."""
    x = system.check_state(x0, "x0").copy()
    sync = _synchronous(system, p, [x])
    perm = swap_permutation(system.state_names, system.groups) if sync else None
    order = group_order(system.state_names, system.groups) if sync else 1
    rng = np.random.default_rng(seed)
    out = [x]
    for _ in range(members - 1):
        d = rng.standard_normal(x.size)
        if sync:
            d = orbit_average(d, perm, order)
        out.append(x + perturbation * d / np.max(np.abs(d)))
    return out


def _record_every(h: float, span: float, record_every: int) -> tuple[int, int]:
    """(steps, record stride) of a window: at most :data:`MAX_SAMPLES` samples, a stride dividing the steps."""
    steps = int(round(span / h))
    every = max(record_every, -(-steps // MAX_SAMPLES))
    return steps - steps % every if steps >= every else every, every


def _run_window(ctx: Evidence, active: list[Member], span: float, record_every: int) -> dict:
    """Every active member over ``span`` tau in batches of the lanes kernel (:data:`RUN_BATCH`
    members: two blocks, both cores); a member that turns non-finite is settled "unbounded" and
    the others of its batch run again."""
    out: dict = {}
    for k in range(0, len(active), RUN_BATCH):
        out.update(_run_batch(ctx, active[k:k + RUN_BATCH], span, record_every))
    return out


def _run_batch(ctx: Evidence, active: list[Member], span: float, record_every: int) -> dict:
    steps, every = _record_every(ctx.h, span, record_every)
    if ctx.method == "cvodes":
        return _run_cvodes(ctx, active, steps, every)
    while active:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", StepSizeWarning)  # recorded in the metadata, flagged in the label
                runs = simulate(ctx.system, [ctx.p] * len(active), x0=np.array([m.x for m in active]),
                                t_end=steps * ctx.h, h=ctx.h, record_every=every, quiet=True)
        except SimulationError as exc:
            i = getattr(exc, "member", None)
            if i is None:
                raise
            m = active[i]
            tau = m.t + float(getattr(exc, "tau", np.nan))
            names = str(exc).split("state(s) ")[-1].split(" became")[0]
            _settle(m, Label("unbounded", f"unbounded (the state became non-finite at tau = {tau:.6g})", "none",
                             f"the RK4 run at h = {ctx.h:g} turned {names} non-finite at tau = {tau:.6g}"), tau)
            m.t = tau
            active = active[:i] + active[i + 1:]
            continue
        return {m.index: tr.shifted(m.t, t_transient=m.t, t_end=m.t + steps * ctx.h) for m, tr in zip(active, runs)}
    return {}


def _run_cvodes(ctx: Evidence, active: list[Member], steps: int, every: int) -> dict:
    """Each member's window by CVODES (adaptive BDF, the toolkit's default tolerances) on the RK4
    grid, in pieces of at most :data:`CVODES_PIECE` tau (a synchronous member projected on the
    manifold after each, as the lanes project it); a piece CVODES cannot finish is tried again in
    tenths, and where even one of those fails the window ends (judged as far as it got) and
    ``m.failure`` says why."""
    out = {}
    piece = max(every, int(CVODES_PIECE / ctx.h) // every * every)
    for m in active:
        xs, x, done, m.failure = [], m.x, 0, None
        while done < steps and m.failure is None:
            x, n = _cvodes_piece(ctx, m, x, min(piece, steps - done), every, done, xs)
            done += n
        if done:
            rec = np.concatenate(xs)
            out[m.index] = Trajectory(m.t + every * ctx.h * np.arange(len(rec)), rec, list(ctx.system.state_names),
                                      run_metadata(ctx.system, ctx.p, m.x, h=ctx.h, t_end=m.t + done * ctx.h,
                                                   t_transient=m.t, record_every=every, method="cvodes",
                                                   rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL))
    return out


def _cvodes_piece(ctx: Evidence, m: Member, x: np.ndarray, n: int, every: int, done: int, xs: list) -> tuple:
    """``n`` steps' worth of CVODES from ``x`` (recorded into ``xs``), in tenths if it fails whole;
    returns the state reached and the steps done (fewer when it failed: ``m.failure``)."""
    sync = ctx.synchronous and bool(ctx.system.groups)
    perm = swap_permutation(ctx.system.state_names, ctx.system.groups) if sync else None
    order = group_order(ctx.system.state_names, ctx.system.groups) if sync else 1
    tenth = max(every, n // 10 // every * every)
    covered, size = 0, n
    while covered < n:
        part = min(size, n - covered)
        try:
            tr = simulate(ctx.system, ctx.p, x0=x, t_end=part * ctx.h, h=ctx.h, record_every=every, method="cvodes")
        except SimulationError as exc:
            if size == n and n > tenth:  # the whole piece failed: again in tenths, to get as far as CVODES can
                size = tenth
                continue
            m.failure = f"CVODES could not go on from tau = {m.t + (done + covered) * ctx.h:.6g} ({exc}; its times " \
                        f"from there)"
            m.failed_nonfinite = bool(getattr(exc, "non_finite", False))
            break
        xs.append(tr.x if not xs else tr.x[1:])
        x = tr.x[-1] if perm is None else orbit_average(tr.x[-1], perm, order)
        covered += part
    return x, covered


def _close_failures(ms: list[Member]) -> None:
    """A member CVODES could not carry on and no rule settled: "unbounded" when its run turned
    non-finite, else "undecided" with CVODES's reason."""
    for m in ms:
        if m.failure and not m.settled:
            bad = m.failed_nonfinite
            _settle(m, Label("unbounded" if bad else "undecided", f"{'unbounded' if bad else 'undecided'} "
                             f"({m.failure})", "none" if bad else "undecided", m.failure), m.t)


def _settle(m: Member, label: Label, tau: float) -> None:
    m.label, m.settled, m.settled_at = label, True, float(tau)
    m.windows.append([m.t, float(tau), label.text])


def _matches(fit: dict, eq: dict) -> bool:
    r, re = fit_rate(fit), eq["max_real"]
    return bool(np.isfinite(r) and abs(r - re) <= RATE_MATCH * max(abs(re), 1e-12))


def _in_space_stable(orbit, synchronous: bool) -> bool:
    """Every non-trivial multiplier inside the unit circle: in-phase ones for a synchronous motion."""
    mu = np.asarray(orbit.in_phase_multipliers if synchronous and orbit.synchronous else orbit.multipliers, complex)
    rest = np.delete(mu, int(np.argmin(np.abs(mu - 1)))) if mu.size else mu
    return bool(np.all(np.abs(rest) < 1))


def _stationary(traj) -> bool:
    """The window's two halves span the same extent (within a factor 2 in every state): no settling
    or growth inside it, so a recurrence seen over the window is the motion's own."""
    half = len(traj.t) // 2
    a, b = np.ptp(traj.x[:half], axis=0), np.ptp(traj.x[half:], axis=0)
    big = np.maximum(a, b) > 1e-9 * (1.0 + float(np.max(np.abs(traj.x))))
    return bool(np.all((b[big] <= 2 * a[big]) & (a[big] <= 2 * b[big])))


def _try_orbit(ctx: Evidence, m: Member, traj, period: float) -> bool:
    """Shoot for the periodic orbit the window's section points recur on (multiple shooting, a
    segment per ~100 tau of ``period``); settle ``m`` on it when stable."""
    sec = (m.evidence or {}).get("section") or {}
    if _on_known_orbit(ctx, m, traj, sec):
        return True
    try:
        orbit = orbit_from_run(ctx.system, ctx.p, traj=traj, max_multiple=MAX_PERIOD, rtol=1e-3, tol=1e-10,
                               n_segments=max(1, int(period // 100)))
    except (ConvergenceError, SimulationError) as exc:
        seen, m.recurrence = m.recurrence, (sec.get("period"), sec.get("return_time"))
        if (sec.get("spread") or np.inf) > PERIODIC_TOL or not _stationary(traj) or seen is None or \
                seen[0] != sec["period"] or abs(seen[1] - sec["return_time"]) > 1e-6 * sec["return_time"]:
            return False  # a recurrence without an isolated orbit counts when two windows agree
        m.period = float(sec["return_time"])
        _settle(m, Label("periodic", f"periodic (period-{sec['period']}, T = {m.period:.6g} tau)", "periodic",
                         f"{sec['crossings']} section crossings recur every {sec['period']} to {sec['spread']:.1e} "
                         f"of their range (return time spread {sec['return_time_cv']:.1e}); no isolated orbit "
                         f"by shooting ({exc})"), float(traj.t[-1]))
        return True
    speed = float(np.linalg.norm(ctx.system.rhs(orbit.x0, ctx.p))) * orbit.period
    if speed < 1e-6 * (1.0 + float(np.max(np.abs(orbit.x0)))) or not _in_space_stable(orbit, ctx.synchronous):
        return False  # an equilibrium passed off as an orbit (|f| T ~ 0), or an unstable orbit
    m.orbit, m.period = orbit, float(orbit.period)
    steps = max(1, int(np.ceil(orbit.period / ctx.h)))  # a step dividing the period: spectrally exact averages
    one = simulate(ctx.system, ctx.p, x0=orbit.x0, t_end=orbit.period, h=orbit.period / steps, record_every=1,
                   quiet=True)
    m.place = one.x[:-1].mean(axis=0)  # the orbit's time average: a phase-free place to tell orbits apart
    ctx.known.append((m, one.x))
    mu = np.abs(np.asarray(orbit.in_phase_multipliers if ctx.synchronous and orbit.synchronous
                           else orbit.multipliers, complex))
    lead = np.sort(mu)[-2] if mu.size > 1 else 0.0
    _settle(m, Label("periodic", f"periodic (computed orbit, period {orbit.period:.6g} tau)", "periodic",
                     f"section points recur; shooting converged (residual {orbit.residual:.1e}, |trivial "
                     f"multiplier - 1| = {orbit.trivial_multiplier_error:.1e}); largest non-trivial "
                     f"|multiplier| {lead:.4f} < 1" + (" (in-phase block)" if ctx.synchronous else "")),
            float(traj.t[-1]))
    return True


def _path_distance(path: np.ndarray, x: np.ndarray) -> float:
    """Max-norm distance from ``x`` to the polyline through the samples ``path`` (near its closest sample)."""
    i = int(np.argmin(np.max(np.abs(path - x), axis=1)))
    best = float(np.max(np.abs(path[i] - x)))
    for a, b in ((i - 1, i), (i, i + 1)):
        if 0 <= a and b < len(path):
            d = path[b] - path[a]
            s = float(np.clip(np.dot(x - path[a], d) / max(float(np.dot(d, d)), 1e-300), 0.0, 1.0))
            best = min(best, float(np.max(np.abs(path[a] + s * d - x))))
    return best


def _on_known_orbit(ctx: Evidence, m: Member, traj, sec: dict) -> bool:
    """Settle ``m`` on a stable orbit another member found, when its window ends within
    :data:`ON_KNOWN_ORBIT` of that orbit's path and its section return time matches the period."""
    end = traj.x[-1]
    for other, path in ctx.known:
        if not ctx.synchronous and not _in_space_stable(other.orbit, False):
            continue  # found within the manifold, where only its in-phase multipliers were judged
        near = _path_distance(path, end) <= ON_KNOWN_ORBIT * (1.0 + float(np.max(np.abs(path))))
        t_ret = sec.get("return_time") or 0.0
        if near and t_ret and abs(t_ret - other.period) <= 1e-3 * other.period:
            m.orbit, m.period, m.place = other.orbit, other.period, other.place
            _settle(m, Label("periodic", other.label.text, "periodic", f"{other.label.basis}; this start ends within "
                             f"{ON_KNOWN_ORBIT:g} of the scale of the orbit member {other.index} computed, with the "
                             f"same section return time"), float(traj.t[-1]))
            return True
    return False


def _judge(ctx: Evidence, m: Member, traj) -> bool:
    """Rules 1-3 on one window of member ``m`` (settling it when they decide); True when only the
    exponents can decide."""
    end = float(traj.t[-1])
    x = traj.x
    worst = float(np.max(np.abs(x)))
    if not np.isfinite(worst):  # the largest finite component (a mask only for a non-finite window)
        finite = np.isfinite(x)
        worst = float(np.max(np.abs(x[finite]))) if np.any(finite) else np.inf
    m.peaks.append(worst)
    if not np.all(np.isfinite(x)) or worst > ctx.box:
        grew = " -> ".join(f"{v:.4g}" for v in m.peaks[-5:])
        _settle(m, Label("unbounded", f"unbounded (the state left the box max abs(x_i) <= {ctx.box:g} by tau = {end:.6g})",
                         "none", f"max abs(x_i) = {worst:.3g} over tau in [{traj.t[0]:.6g}, {end:.6g}]; per window "
                         f"{grew}"), end)
        return False
    tail = traj.x[-max(4, len(traj.t) // 4):]
    if float(np.max(np.ptp(tail, axis=0))) < 1e-6 * (1.0 + float(np.max(np.abs(tail)))):
        traj = Trajectory(traj.t[-len(tail):], tail, traj.names, traj.meta)  # came to rest in the window
    with np.errstate(invalid="ignore", over="ignore"):  # a growing motion's crossings may not refine: dropped
        ev = gather(traj, ctx.system, ctx.p, section=ctx.section, synchronous=ctx.synchronous)
    m.evidence = ev
    label = evidence_label(ev)
    eq, dist = ev.get("equilibrium"), ev.get("distance")
    m.windows.append([float(traj.t[0]), end, label.text if label else "no object: exponents decide"])
    sec = ev.get("section") or {}
    if label is None and (sec.get("spread") or np.inf) <= NEAR_RECURRENCE and \
            _try_orbit(ctx, m, traj, sec.get("return_time") or 0.0):
        return False  # a slowly converging orbit whose spread fits no clean exponential: shooting finds it
    if label is None:
        m.lines, m.window = None, traj  # the lines are read only if the exponents say torus
        return True
    m.label = label
    if label.regime == "fixed point" and label.attractor == "fixed point":
        _settle(m, label, end)
    elif label.regime == "transient" and label.attractor == "fixed point" and _matches(dist, eq):
        _settle(m, Label("fixed point", f"fixed point (converging at {dist['rate']:+.2e} per tau, matching "
                         f"its eigenvalue)", "fixed point", label.basis), end)
    elif label.regime == "escaping" and ctx.settle_escape and _matches(dist, eq) and \
            dist["end"] < ESCAPE_NEAR * (1.0 + float(np.max(np.abs(eq["x"])))):
        _settle(m, label, end)
    elif label.attractor == "periodic" or label.regime == "undecided":
        if not _try_orbit(ctx, m, traj, (ev.get("section") or {}).get("return_time") or 0.0):
            return label.regime == "undecided" and label.attractor == "undecided" and \
                (ev.get("section") or {}).get("crossings", 0) >= 12
    return False


def _tangent_runs(ctx: Evidence, ms: list[Member], starts: dict, span: float, every: int | None = None) -> list:
    """The window's tangent runs of members ``ms`` in lanes, from the window's start states, each
    going on from the last window's columns (``every``: recording the state too)."""
    if ctx.method == "cvodes":
        return [_cvodes_tangent(ctx, m, starts[m.index], span, every) for m in ms]
    return largest_exponents_batch(ctx.system, [ctx.p] * len(ms), n=ctx.n_exponents,
                                   transverse=1 if ctx.synchronous else 0, x0=[starts[m.index] for m in ms],
                                   t_transient=0.0, t_end=span, h=ctx.h, tol=ctx.tol, Q0=[m.Q for m in ms],
                                   quiet=True, record_every=every)


def _cvodes_tangent(ctx: Evidence, m: Member, x: np.ndarray, span: float, every: int | None):
    """Member ``m``'s tangent run by CVODES (:func:`~stickslip.lyapunov.cvodes_exponents`) from ``x``
    over ``span`` tau, going on from its last columns; None when CVODES cannot carry it (its plain
    window then decides what it can)."""
    try:
        return cvodes_exponents(ctx.system, ctx.p, ctx.n_exponents, x0=x, Q0=m.Q, t_end=span, tol=ctx.tol, h=ctx.h,
                                record_every=every)
    except SimulationError:
        return None


def _take_exponents(ctx: Evidence, m: Member, r, began: float) -> None:
    """A window's tangent run ``r`` of member ``m``: its exponents accumulated over windows after
    the first (which aligns the columns); its chaos dated from the start (``began``, tau) of the
    first window whose own estimate resolves lambda1 > 0."""
    aligned = m.Q is not None  # the first window only aligns the tangent columns (its O(1/span) bias dropped)
    m.Q, m.x_tangent = r.Q_final, r.x_final  # the Benettin run goes on from here next window
    inner = r.tangential if ctx.synchronous else r
    if m.chaotic_since is None and resolved_sign(inner.exponents[:1], inner.stderr[:1], ctx.tol,
                                                 ctx.confidence)[0] == "+":
        m.chaotic_since = began
    if aligned:
        m.accumulate("exponents", inner.exponents, inner.stderr, span=float(r.t_end - r.t_transient))
        if ctx.synchronous:
            m.accumulate("transverse", r.exponents, r.stderr, float(r.t_end - r.t_transient))


def _run_recorded(ctx: Evidence, ms: list[Member], starts: dict, span: float, record_every: int) -> tuple[dict, dict]:
    """The window of the members that ran exponents in the last one (they will again, unless it
    shows an object) as tangent runs that also record the state: one run gives the judge its
    window and the exponents their span.  Returns their windows and runs by member index; none
    without the lanes kernel (or its projection: more than two synchronous subsystems) or when a
    tangent run fails (the plain run goes instead, and settles a member that turned non-finite)."""
    if not ms or (ctx.method == "rk4" and not ctx.system.batched) or (ctx.method == "cvodes" and ctx.synchronous) \
            or (ctx.synchronous and group_order(ctx.system.state_names, ctx.system.groups) > 2):
        return {}, {}
    steps, every = _record_every(ctx.h, span, record_every)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", StepSizeWarning)  # as the plain run: in the metadata, flagged in the label
            runs = _tangent_runs(ctx, ms, starts, steps * ctx.h, every)
    except SimulationError:
        return {}, {}
    if any(r is None for r in runs):  # a CVODES tangent run failed: the plain windows go instead
        return {}, {}
    trajs = {m.index: r.trajectory.shifted(m.t, t_transient=m.t, t_end=m.t + steps * ctx.h) for m, r in zip(ms, runs)}
    return trajs, {m.index: r for m, r in zip(ms, runs)}


def ensemble_exponents(members: list[Member], key: str = "exponents") -> dict | None:
    """Mean over the members of their exponents (1/tau), the ensemble's standard error, the
    members' block errors (root mean square) and ``stderr`` = the larger of the ensemble's and the
    block errors over sqrt(members), which decides."""
    est = [m.estimate(key) for m in members]
    est = [e for e in est if e is not None]
    if not est:
        return None
    vals, blk = np.array([e[0] for e in est]), np.array([e[1] for e in est])
    k = len(est)
    mean = vals.mean(axis=0)
    ens = vals.std(axis=0, ddof=1) / np.sqrt(k) if k > 1 else np.full(mean.shape, np.nan)
    block = np.sqrt(np.mean(blk ** 2, axis=0))
    se = np.fmax(np.nan_to_num(ens, nan=0.0), block / np.sqrt(k))
    return {"values": mean, "stderr": se, "ensemble_stderr": ens, "block_stderr": block, "members": k,
            "span": float(min(e[2] for e in est))}


def _exponent_text(ens: dict, names=("lambda1", "lambda2", "lambda3")) -> str:
    v, se = ens["values"], ens["stderr"]
    return ", ".join(f"{n} = {a:+.4f} ± {b:.4f}" for n, a, b in zip(names, v, se))


def _torus(ctx: Evidence, m: Member) -> bool:
    """Positive evidence of a torus in the member's last window: two incommensurate spectral lines
    and section points that do not recur within MAX_PERIOD crossings."""
    sec = (m.evidence or {}).get("section") or {}
    if m.lines is None and m.window is not None:
        m.lines = torus_lines(m.window, ctx.system.state_names[:ctx.system.n_positions or ctx.system.n_states])
    return (m.lines or {}).get("structure") == "two frequencies" and sec.get("crossings", 0) >= 2 * MAX_PERIOD \
        and (sec.get("spread") or 0.0) > PERIODIC_TOL


def _exponent_group(ctx: Evidence, group: list[Member], runners: list[Member], began: dict) -> None:
    """Decide the members only exponents can decide, from the ensemble exponents of the group's
    ``runners``: chaos settles once resolved and sustained over ``chaos_span``; a torus on resolved
    zeros with its lines.  A member that ran none shares its group's verdict (one chaotic set); its
    chaos is dated from the start (``began``, tau) of the first window in which its group's verdict
    was chaos or a runner of its group had resolved lambda1 > 0 (as a runner is dated by its own)."""
    ens = ensemble_exponents(runners)
    if ens is None:
        return
    chaos_seen = any(r.chaotic_since is not None for r in runners)
    verdict = exponent_verdict(resolved_sign(ens["values"], ens["stderr"], ctx.tol, ctx.confidence))
    what = (f"{_exponent_text(ens)} (ensemble of {ens['members']}, {ens['span']:.6g} tau each; block errors "
            f"{', '.join(f'{b:.1e}' for b in ens['block_stderr'])}); resolved beyond {ctx.confidence:g} standard "
            f"errors or inside ±{ctx.tol:g}")
    flagged = any(not ((m.evidence or {}).get("stiffness") or {}).get("inside", True) for m in group)
    for m in group:
        if m not in runners and m.chaotic_since is None and (chaos_seen or verdict in ("chaotic", "hyperchaotic")):
            m.chaotic_since = began[m.index]
        if verdict in ("chaotic", "hyperchaotic") and flagged:  # exponents of a step outside RK4's region
            m.label = Label("undecided", f"undecided (the step left RK4's stability region: {_exponent_text(ens)})",
                            "undecided", what)
        elif verdict in ("chaotic", "hyperchaotic"):
            label = Label(verdict, verdict, verdict, what + "; section points do not recur")
            m.chaos = label
            if ctx.chaos_to_budget:
                m.label = label
            elif m.chaotic_since is not None and m.t - m.chaotic_since >= ctx.chaos_span - 1e-9:
                _settle(m, label, m.t)
            else:
                m.label = label
        elif verdict == "quasi-periodic" and _torus(ctx, m):
            _settle(m, Label("quasi-periodic", "quasi-periodic", "quasi-periodic",
                             f"{what}; spectral lines of {', '.join(m.lines['states'])} are combinations of f1, f2 = "
                             f"{m.lines['pair']}; "
                             f"no recurrence within {MAX_PERIOD} section crossings"), m.t)
        else:
            why = {"quasi-periodic": "two zero exponents, but neither a recurrence within the section search nor "
                   "two incommensurate lines", None: "exponents not resolved"}.get(verdict, f"exponents say {verdict}")
            m.label = Label("undecided", f"undecided ({why}: {_exponent_text(ens)})", "undecided", what)


def object_kind(m: Member) -> str:
    """What member ``m`` is on: its label's attractor ("fixed point", "periodic", a chaotic set...)
    or, without one, its regime ("unbounded", "escaping", "undecided")."""
    lab = m.label
    return "undecided" if lab is None else lab.attractor if lab.attractor not in ("none", "undecided") else lab.regime


def same_object(a: Member, b: Member) -> bool:
    """Two members on one object: the same category and, for equilibria and orbits, the same place
    (the equilibrium, or the time averages of the last window, within 1e-4 of the scale) and period
    (1e-4); for chaotic sets and tori, time averages within :data:`FEATURE_MATCH` of the larger
    standard deviation in every state."""
    if object_kind(a) != object_kind(b):
        return False
    if object_kind(a) in ("chaotic", "hyperchaotic", "quasi-periodic") and a.spread is not None and b.spread is not None:
        return _same_features(a, b)
    if object_kind(a) not in ("fixed point", "periodic"):
        return True
    pa, pb = (a.place, b.place) if a.place is not None and b.place is not None else (a.mean, b.mean)
    scale = 1.0 + max(float(np.max(np.abs(pa))), float(np.max(np.abs(pb))))
    if float(np.max(np.abs(pa - pb))) > 1e-4 * scale:
        return False
    return object_kind(a) != "periodic" or (a.period is None) == (b.period is None) and (
        a.period is None or abs(a.period - b.period) <= 1e-4 * a.period)


def object_name(m: Member, names) -> str:
    """A short name of what member ``m`` settled on (or does at the budget)."""
    key = object_kind(m)
    if key == "fixed point" and m.place is not None:
        return "a fixed point at (" + ", ".join(f"{n} = {v:.4g}" for n, v in list(zip(names, m.place))[:3]) + ", ...)"
    if key == "periodic" and m.period is not None:
        return f"a periodic orbit of period {m.period:.6g} tau"
    return m.label.text if m.label is not None else "undecided"


def group_members(members: list[Member]) -> list[list[Member]]:
    out: list[list[Member]] = []
    for m in members:
        g = next((g for g in out if same_object(g[0], m)), None)
        if g is None:
            out.append([m])
        else:
            g.append(m)
    return sorted(out, key=len, reverse=True)


def _group_text(g: list[Member], total: int, names) -> str:
    """"6 of 8 settle on <object> by tau = T" (or "... still <label> at the budget")."""
    if not all(x.settled for x in g):
        return f"{len(g)} of {total} still {object_name(g[0], names)} at the budget"
    last = max(x.settled_at or 0.0 for x in g)
    verb = "settle on" if object_kind(g[0]) in ("fixed point", "periodic") else "are"
    return f"{len(g)} of {total} {verb} {object_name(g[0], names)} by tau = {last:.6g}"


def _overall(members: list[Member], groups: list[list[Member]], names) -> Label:
    """The ensemble's label: one object for all -> its label; objects and chaos, or objects reached
    after chaos -> a chaotic transient; several objects -> multistable; else the largest group's."""
    texts = "; ".join(_group_text(g, len(members), names) for g in groups)
    chaos = ("chaotic", "hyperchaotic")
    objects = [g for g in groups if g[0].settled and g[0].label.regime not in chaos]
    chaotic = [g for g in groups if g[0].label is not None and g[0].label.regime in chaos]
    history = any(x.chaotic_since is not None for g in objects for x in g)
    lab = groups[0][0].label or Label("undecided", "undecided", "undecided", "")
    settled = [g for g in groups if all(x.settled for x in g)]
    if not settled:  # nothing decided within the budget
        if len(groups) == 1 and lab.regime == "escaping" and "matching" in lab.text:  # the equilibrium repels it
            return Label("escaping", f"{lab.text}; still escaping at the budget", "none", f"{lab.basis}; {texts}")
        return Label("undecided", f"undecided at the budget ({lab.text})", "undecided", f"{lab.basis}; {texts}")
    lab = settled[0][0].label  # the largest group that is decided speaks; the others are listed
    if len(objects) == 1 and object_kind(objects[0][0]) == "unbounded" and len(groups) == 1:
        return Label("unbounded", lab.text + (" after a chaotic phase" if history else ""), "none",
                     f"{lab.basis}; {texts}")
    if objects and (chaotic or history):
        return Label("transient", f"transient chaos, then {objects[0][0].label.text}" if len(groups) == 1 else
                     f"transient chaos ({texts})", objects[0][0].label.attractor,
                     f"{objects[0][0].label.basis}; {texts}; chaotic first (lambda1 > 0 resolved over a window): a "
                     f"chaotic transient, not a chaotic attractor")
    if len(objects) > 1 and len(objects) == len(groups):
        return Label("multistable", f"multistable ({texts})", "several",
                     "members started within the perturbation settle on different objects: the start lies near a "
                     "basin boundary")
    if len(groups) == 1:
        return Label(lab.regime, lab.text, lab.attractor, f"{lab.basis}; {texts}")
    return Label(lab.regime, f"{lab.text} ({texts})", lab.attractor, f"{lab.basis}; {texts}")


def transverse_state(ctx: Evidence, label: Label, members: list[Member]) -> tuple[str, str]:
    """("stable" | "unstable" | "undecided", basis) of the synchronisation of a synchronous motion:
    the equilibrium's anti-phase eigenvalues, the orbit's anti-phase multipliers or the ensemble's
    largest transverse exponent."""
    m = members[0]
    if label.attractor == "fixed point":
        eq = (m.evidence or {}).get("equilibrium")  # what gather found at the member's last window
        re = None if eq is None else eq.get("max_real_transverse")
        if re is not None:
            return ("stable" if re < 0 else "unstable"), f"anti-phase eigenvalues (max Re {re:+.3e})"
    orbit = next((x.orbit for x in members if x.orbit is not None), None)
    if label.attractor == "periodic" and orbit is not None and orbit.synchronous:
        top = float(np.max(np.abs(orbit.anti_phase_multipliers)))
        return ("stable" if top < 1 else "unstable"), f"largest anti-phase |multiplier| {top:.4g}"
    ens = ensemble_exponents(members, "transverse")
    if ens is None:
        return "undecided", "no transverse evidence"
    sign = resolved_sign(ens["values"][:1], ens["stderr"][:1], ctx.tol, ctx.confidence)[0]
    state = {"+": "unstable", "-": "stable"}.get(sign, "undecided")
    return state, f"largest transverse exponent {ens['values'][0]:+.4f} ± {ens['stderr'][0]:.4f} (ensemble of " \
                  f"{ens['members']})"


def decide_starts(system: System, params, starts, *, pooled: bool = False, budget: float = DEFAULT_BUDGET,
                  t_transient: float = 0.0, window: float = 2000.0, h: float = 1e-3, record_every: int = 10,
                  section=None, tol: float = DEFAULT_TOL, confidence: float = CONFIDENCE, box: float | None = None,
                  chaos_span: float | None = None, n_exponents: int = 3,
                  settle_escape: bool = True, known: list | None = None, chaos_to_budget: bool = False,
                  exponent_members: int | None = None, refine_limit: int = 1,
                  stiffness_seen: float = 0.0, method: str = "rk4") -> tuple[Evidence, list[Member], str]:
    """Run every start, in lanes batches, window after window until its motion is decided or the
    budget is spent (the rules of :func:`regime`, whose options these are).

    ``pooled``: the starts are perturbations of one start and share one ensemble of exponents;
    otherwise each start's own exponents (with their block errors) decide it.  The starts count as
    synchronous when every one of them is exactly synchronous (and the subsystems identical at ``params``).  ``settle_escape=False`` runs a
    start escaping an equilibrium on until it reaches what it escapes to.  ``known``: stable orbits
    found at the same parameters before (``Evidence.known`` of an earlier call).
    ``chaos_to_budget``: chaos is an attractor only when it lasts to the budget (its exponents stop
    once resolved; the windows go on, watching for an object).  ``exponent_members`` (independent
    starts): at most this many starts of one feature group (one chaotic set) run exponents, for all
    of it; default all.  ``refine_limit`` > 1: a window outside RK4's stability region raises
    :class:`StepTooLarge` when h / n with n <= refine_limit would fit it (``stiffness_seen``: the
    largest |lambda| a coarser step saw, 1/tau).  ``method="cvodes"``: the windows by CVODES, member
    by member, with CVODES's own exponents off the synchronisation manifold (objects only on it).
    Returns the evidence context, the
    members (one per start, in order) and why the loop stopped.
    """
    p = system.check_parameters(params)
    h = system.check_step(h)
    budget = check_number("budget", budget, low=0, low_open=True)
    window = check_number("window", min(window, budget), low=0, low_open=True)
    chaos_span = check_number("chaos_span", budget / 10 if chaos_span is None else chaos_span, low=0, high=budget)
    t_transient = check_number("t_transient", t_transient, low=0, high=budget)
    xs = [system.check_state(x, f"starts[{i}]") for i, x in enumerate(starts)]
    sync = _synchronous(system, p, xs)
    ctx = Evidence(system, p, h, check_section(system, section), sync,
                   check_number("tol", tol, low=0, low_open=True), check_number("confidence", confidence, low=1),
                   check_number("box", system.box if box is None else box, low=0, low_open=True), chaos_span,
                   min(check_integer("n_exponents", n_exponents, low=2), system.n_states), pooled, list(known or []),
                   budget, settle_escape, chaos_to_budget,
                   None if exponent_members is None else check_integer("exponent_members", exponent_members, low=2),
                   check_integer("refine_limit", refine_limit, low=1), float(stiffness_seen),
                   check_choice("method", method, ("rk4", "cvodes")))
    ms = [Member(i, x.copy()) for i, x in enumerate(xs)]
    if t_transient > 0:
        _advance(ctx, ms, t_transient)
    stopped = _evidence_loop(ctx, ms, window, budget, check_integer("record_every", record_every, low=1))
    closed = _close_chaos(ms) if ctx.chaos_to_budget else 0
    if closed:
        stopped += f"; {closed} of them chaotic through the budget"
    for m in ms:
        if object_kind(m) == "fixed point":
            eq = (m.evidence or {}).get("equilibrium")  # already solved by gather; not again
            m.place = m.x.copy() if eq is None else np.asarray(eq["x"], float)
    return ctx, ms, stopped


def regime(system: System, params=None, *, x0=None, budget: float = DEFAULT_BUDGET, members: int = 8,
           perturbation: float = 1e-8, t_transient: float = 0.0, window: float = 2000.0, h: float = 1e-3,
           record_every: int = 10, section=None, tol: float = DEFAULT_TOL, confidence: float = CONFIDENCE,
           box: float | None = None, chaos_span: float | None = None, n_exponents: int = 3, seed: int = 0,
           max_refine: int = 4, cvodes_check: bool = True, quiet: bool | None = True) -> RegimeResult:
    """What the motion from ``x0`` is, decided by an ensemble run until its evidence is resolved.

    Parameters
    ----------
    system, params
        The model and its parameters (names or group names over the defaults).
    x0 : vector or dict, optional
        The start (zeros, the paper's).  An exactly synchronous start gets symmetric perturbations.
    budget : float
        Evidence budget per member (tau from the start); "undecided" only once it is spent.
    members, perturbation, seed
        Ensemble size (the start and ``members - 1`` perturbations of max-norm ``perturbation``, drawn
        with ``seed``), one SIMD block of the lanes kernel per 8.
    t_transient : float
        Run this long (tau) before the first window is judged.
    window : float
        The first window (tau); each next one is twice the last, within the budget.
    h, record_every
        RK4 step (tau) and record stride (grown so that a window records at most 50,000 samples).
    section : (plane state, value, direction, spectrum state), optional
        The Poincare section (default the paper's dX_I2 = 0 downward, or the first velocity).
    tol, confidence
        Exponents are zero when inside ±tol (1/tau) at ``confidence`` standard errors, positive or
        negative beyond both.
    box : float, optional
        A state component beyond ±box is "unbounded" (default: the model's stated scale,
        ``system.box``: 10 for the paper's).
    chaos_span : float, optional
        Chaos is settled only when sustained this long (tau; default budget / 10).
    n_exponents : int
        Exponents per member (at most the state dimension; in-manifold ones for a synchronous motion,
        plus one transverse).
    max_refine : int
        A window outside RK4's stability region (max h|lambda| > 2.785, the stiffness monitor) starts
        the ensemble again at h / n when n <= max_refine (in all) brings it inside; else the run goes
        on at h and its label is flagged.  1: never.
    cvodes_check : bool
        A label still flagged is checked by CVODES (adaptive BDF) from the start itself, window by
        window by the same rules, with exponents from CVODES's own sensitivities off the
        synchronisation manifold (objects only on it): what it decides (rest, escape, an orbit,
        leaving the box, chaos) is the label, unflagged; else the label stays flagged and says so
        (``meta["cvodes"]``).

    Returns
    -------
    RegimeResult
        The label, each member's label and span, the groups, the ensemble exponents, why it stopped;
        ``meta["step"]`` says how the step was refined, if it was.
    """
    t_cpu = time.process_time()
    members = check_integer("members", members, low=1, high=MAX_MEMBERS)
    if not isinstance(cvodes_check, bool):
        raise ParameterError(f"cvodes_check={cvodes_check!r} is invalid; allowed: True or False")
    perturbation = check_number("perturbation", perturbation, low=0, high=1e-2)
    starts = _starts(system, system.check_parameters(params), x0, members, perturbation,
                     check_integer("seed", seed, low=0))
    h0 = system.check_step(h)
    options = dict(pooled=True, budget=budget, t_transient=t_transient, window=window, record_every=record_every,
                   section=section, tol=tol, confidence=confidence, box=box, chaos_span=chaos_span,
                   n_exponents=n_exponents)
    ctx, ms, stopped, refined = _decide_refining(system, params, starts, h0,
                                                 check_integer("max_refine", max_refine, low=1), **options)
    res = _result(ctx, ms, ctx.budget, stopped, time.process_time() - t_cpu,
                  {"x0": starts[0], "perturbation": perturbation, "seed": seed, "h": ctx.h, "box": ctx.box,
                   "t_transient": t_transient,
                   "parameters": dict(zip(system.parameter_names, map(float, ctx.p))),
                   "step": {"h0": h0, "h": ctx.h, "refined": refined} if refined else None})
    if refined:
        res.label = _refined_label(res.label, refined, h0, ctx.h)
    if res.label.flagged and cvodes_check:
        _check_by_cvodes(system, params, starts[0], res, dict(options, h=h0))
    res.cpu = time.process_time() - t_cpu
    return res


def _refined_label(label: Label, refined: list, h0: float, h: float) -> Label:
    """``label`` of a run at the refined step ``h`` saying how h0 was refined (and, still flagged, why no
    RK4 step within the limit decides)."""
    return Label(label.regime, label.text, label.attractor, label.basis +
                 f"; at h = {h:g} (the step h = {h0:g} left RK4's stability region: {'; '.join(refined)})" +
                 ("; still outside at this step: the smaller step reaches stiffer states (stick phases), so no RK4 "
                  "step within the refinement limit decides" if label.flagged else ""), label.flagged)


def _check_by_cvodes(system: System, params, start: np.ndarray, res: RegimeResult, options: dict) -> None:
    """A flagged result checked by CVODES from ``start`` (:func:`decide_starts` with ``method="cvodes"``):
    what it decides (an object, leaving the box, chaos by its own exponents) becomes ``res``'s label,
    unflagged, with the full-space state of a synchronous motion; else the label stays flagged and
    says what CVODES saw.  ``meta["cvodes"]``
    records the check: its label, span, why it stopped, tolerances and CPU seconds."""
    t_cpu = time.process_time()
    ctx, ms, stopped = decide_starts(system, params, [start], method="cvodes", **options)
    m = ms[0]
    decided = m.settled and m.label is not None and m.label.regime != "undecided"
    res.meta["cvodes"] = {"label": None if m.label is None else m.label.to_dict(), "decided": decided, "span": m.t,
                          "stopped": stopped, "rtol": DEFAULT_RTOL, "atol": DEFAULT_ATOL, "member": m.to_dict(),
                          "cpu": time.process_time() - t_cpu}
    how = f"CVODES (BDF, rtol {DEFAULT_RTOL:g}, atol {DEFAULT_ATOL:g}) from the start"
    if not decided:
        env = (m.evidence or {}).get("envelope") or {}
        seen = f", its amplitude {env['start']:.3g} -> {env['end']:.3g} over its last window" if env.get("end") else ""
        why = "objects only on the synchronisation manifold" if ctx.synchronous else \
            f"its last verdict: {m.label.text if m.label else 'none'}"
        res.label = Label(res.label.regime, res.label.text, res.label.attractor, res.label.basis +
                          f"; {how} decides nothing up to tau = {m.t:.6g}{seen} ({stopped}; {why})", True)
        return
    res.label = Label(m.label.regime, f"{m.label.text}, by CVODES", m.label.attractor,
                      f"{how}, judged window by window to tau = {m.t:.6g}: {m.label.basis}; the RK4 ensemble's "
                      f"windows left RK4's stability region ({res.label}; members and groups are that ensemble's, its "
                      f"exponents in meta['rk4'])")
    res.meta["rk4"] = {"exponents": res.exponents, "transverse": res.transverse}
    res.orbit, res.exponents, res.transverse = m.orbit, ensemble_exponents([m]), None
    if ctx.synchronous:
        state, basis = transverse_state(ctx, res.label, ms)
        res.full_space, res.synchronisation, res.synchronisation_basis = \
            f"{full_space_label(res.label, state)} ({basis})", state, basis


def _decide_refining(system: System, params, starts, h0: float, limit: int, **options) -> tuple:
    """:func:`decide_starts` at h0, started again at h0 / n (n <= ``limit`` in all) each time a window
    leaves RK4's stability region and that step would fit it (:class:`StepTooLarge`); returns its
    result and what was refined, in words."""
    divisor, refined, seen = 1, [], 0.0
    while True:
        try:
            return (*decide_starts(system, params, starts, h=h0 / divisor, refine_limit=limit // divisor,
                                   stiffness_seen=seen, **options), refined)
        except StepTooLarge as exc:  # the evidence at this step would be the integrator's: a smaller one
            refined.append(f"at h = {h0 / divisor:g}: {exc}")
            seen = max(seen, exc.max_h_lambda * divisor / h0)
            divisor *= exc.divisor


def _advance(ctx: Evidence, ms: list[Member], span: float) -> None:
    """Every member ``span`` tau on, judged by nothing (a transient)."""
    for m in ms:
        m.windows.append([m.t, m.t + span, "transient (not judged)"])
    trajs = _run_window(ctx, [m for m in ms if not m.settled], span, 10)
    for m in ms:
        if m.index in trajs:
            m.x, m.t = trajs[m.index].x[-1].copy(), float(trajs[m.index].t[-1])
    _close_failures(ms)


def _close_chaos(ms: list[Member]) -> int:
    """Members whose chaos was resolved and whose windows showed no object up to the budget are
    chaotic through it; returns how many."""
    closing = [m for m in ms if not m.settled and m.chaos is not None and m.aperiodic]
    for m in closing:
            since = m.chaotic_since if m.chaotic_since is not None else 0.0
            _settle(m, Label(m.chaos.regime, f"{m.chaos.text} through the budget (from tau = {since:.6g} to "
                             f"{m.t:.6g})", m.chaos.attractor, m.chaos.basis + "; no object up to the budget"), m.t)
    return len(closing)


def _resume_chaos(ms: list[Member]) -> None:
    """Once a member has settled on an object after a chaotic phase, chaos is seen to be transient
    here: members settled as chaotic run on (to the budget, or until they settle too)."""
    if any(m.settled and m.chaotic_since is not None and object_kind(m) in ("fixed point", "periodic", "quasi-periodic")
           for m in ms):
        for m in ms:
            if m.settled and m.label is not None and m.label.regime in ("chaotic", "hyperchaotic"):
                m.settled, m.settled_at = False, None


def _evidence_loop(ctx: Evidence, ms: list[Member], window: float, budget: float, record_every: int) -> str:
    """Windows (each twice the last) of the unsettled members until all are settled or the budget is
    spent; returns why it stopped."""
    w = window
    while True:
        active = [m for m in ms if not m.settled]
        if not active:
            return f"every member decided by tau = {max(m.settled_at or 0.0 for m in ms):.6g}"
        remaining = budget - max(m.t for m in active)
        if remaining <= 1e-9 * budget:
            return f"budget of {budget:.6g} tau spent ({len(active)} of {len(ms)} members not settled)"
        starts, began = {m.index: m.x.copy() for m in active}, {m.index: m.t for m in active}
        trajs, ran = _run_recorded(ctx, [m for m in active if m.Q is not None], starts, min(w, remaining),
                                   record_every)
        trajs.update(_run_window(ctx, [m for m in active if m.index not in ran], min(w, remaining), record_every))
        _check_step(ctx, trajs)
        needing = []
        for m in active:
            if m.index in trajs:
                m.aperiodic = _judge(ctx, m, trajs[m.index])
                if m.aperiodic and not (ctx.chaos_to_budget and m.chaos is not None):
                    needing.append(m)
        for m in active:
            if m.index in trajs:
                _features(ctx, m, trajs[m.index])
        _close_failures(active)
        exponents = ctx.method == "rk4" or not ctx.synchronous  # CVODES's: off the synchronisation manifold
        groups = ([needing] if ctx.pooled else _feature_groups(needing)) if needing and exponents else []
        runners = [m for g in groups for m in _runners(ctx, g, ran)]
        fresh = [m for m in runners if m.index not in ran]
        if fresh:
            tr = trajs[fresh[0].index]
            ran.update((m.index, r) for m, r in zip(fresh, _tangent_runs(ctx, fresh, starts,
                                                                         float(tr.t[-1] - tr.t[0]))) if r is not None)
            runners = [m for m in runners if m.index in ran]
        for m in active:
            if m in runners:  # the tangent run's own state, so that its columns stay its tangents
                _take_exponents(ctx, m, ran[m.index], began[m.index])
                m.x = m.x_tangent.copy()
            else:
                m.Q = None
        for group in groups:
            _exponent_group(ctx, group, [m for m in group if m in runners], began)
        for m in needing:
            m.window = None
        _resume_chaos(ms)
        w *= 2


def _runners(ctx: Evidence, group: list[Member], ran: dict) -> list[Member]:
    """The members of a feature group whose exponents are run: all of them, or (independent starts,
    ``ctx.exponent_members``) those whose tangent run this window is done (``ran``, by index) and
    others up to that many, those already running first (their columns are aligned)."""
    k = ctx.exponent_members
    if ctx.pooled or k is None or len(group) <= k:
        return group
    done = [m for m in group if m.index in ran]
    rest = sorted((m for m in group if m.index not in ran), key=lambda m: (m.Q is None, m.index))
    return done + rest[:max(0, k - len(done))]


def _feature_groups(ms: list[Member]) -> list[list[Member]]:
    """Independent starts whose windows have the same features (time averages within
    :data:`FEATURE_MATCH` of the standard deviations: one chaotic set) pool their exponents."""
    out: list[list[Member]] = []
    for m in ms:
        g = next((g for g in out if _same_features(g[0], m)), None)
        out.append([m]) if g is None else g.append(m)
    return out


def feature_distance(mean_a, spread_a, mean_b, spread_b, se_a=None, se_b=None) -> float:
    """How far apart two windows' features are: the largest difference of a state's time averages
    over the larger of its two standard deviations, or (with the averages' standard errors
    ``se_a``, ``se_b``) over CONFIDENCE / FEATURE_MATCH times their combined error where that is
    larger: at most FEATURE_MATCH when every difference is within the larger of FEATURE_MATCH
    spreads and CONFIDENCE standard errors (a slowly mixing set's averages differ by that much)."""
    width = np.maximum(spread_a, spread_b)
    if se_a is not None and se_b is not None:
        width = np.maximum(width, CONFIDENCE / FEATURE_MATCH * np.hypot(se_a, se_b))
    return float(np.max(np.abs(np.asarray(mean_a) - np.asarray(mean_b)) / np.maximum(width, 1e-12)))


def _same_features(a: Member, b: Member) -> bool:
    return feature_distance(a.mean, a.spread, b.mean, b.spread, a.mean_se, b.mean_se) <= FEATURE_MATCH


def _block_se(x: np.ndarray) -> np.ndarray:
    """Standard error of each column's mean from FEATURE_BLOCKS block means (zeros when too short)."""
    n = len(x) // FEATURE_BLOCKS * FEATURE_BLOCKS
    if n < 2 * FEATURE_BLOCKS:
        return np.zeros(x.shape[1])
    blocks = x[:n].reshape(FEATURE_BLOCKS, -1, x.shape[1]).mean(axis=1)
    return blocks.std(axis=0, ddof=1) / np.sqrt(FEATURE_BLOCKS)


def _features(ctx: Evidence, m: Member, tr) -> None:
    """The member's end state and its last window's features: time average, standard deviation and
    synchronisation error."""
    m.x, m.t, m.mean, m.spread = tr.x[-1].copy(), float(tr.t[-1]), tr.x.mean(axis=0), tr.x.std(axis=0)
    m.mean_se = _block_se(tr.x)
    if ctx.system.groups:
        tail = tr.x[-max(1, len(tr.t) // 4):]
        m.sync = float(np.max(sync_error(ctx.system.state_names, ctx.system.groups, tail)))


def _result(ctx: Evidence, ms: list[Member], budget: float, stopped: str, cpu: float, meta: dict) -> RegimeResult:
    groups = group_members(ms)
    names = ctx.system.state_names
    label = _overall(ms, groups, names)
    stiff = [m.evidence.get("stiffness") for m in ms if m.evidence and m.evidence.get("stiffness")]
    worst = max(stiff, key=lambda s: s.get("max_h_lambda", 0.0), default=None)
    if worst and not worst.get("inside", True):
        label = Label(label.regime, label.text, label.attractor, label.basis + f"; RUN FLAGGED: max h abs(lambda) = "
                      f"{worst['max_h_lambda']:.3g} > {worst['bound']}", True)
    main = [m for m in groups[0] if m.sums.get("exponents")] or [m for m in ms if m.sums.get("exponents")]
    full = state = None
    basis = ""
    if ctx.synchronous:
        state, basis = transverse_state(ctx, label, groups[0])
        full = f"{full_space_label(label, state)} ({basis})"
    orbit = next((m.orbit for m in groups[0] if m.orbit is not None), None)
    return RegimeResult(label, full, [m.to_dict() for m in ms], [
        {"count": len(g), "members": [m.index for m in g], "label": _group_text(g, len(ms), names),
         "regime": g[0].label.regime if g[0].label else "undecided", "settled": all(m.settled for m in g),
         "period": g[0].period} for g in groups],
        ensemble_exponents(main), ensemble_exponents(main, "transverse"), max(m.t for m in ms), budget, stopped,
        cpu, ctx.synchronous, orbit, meta, state, basis)
