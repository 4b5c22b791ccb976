"""The smoothing question: do a case's results survive eps -> 0 (eqs. 35-38 without regularisation)?

For one case (parameters, start) the study runs the regularised model at eps = 1e-4, 1e-5, 1e-6
with CVODES (and with RK4 at h and h/2 where RK4 is stable: h max|lambda_stick| < 2.78 along the
CVODES run, lambda_stick = d(dX_j2')/d(dX_j2) ~ -mu0 n_j / eps) and the dry-friction limit eps = 0
event-driven (:mod:`stickslip.nonsmooth`, mu_s = mu0).  Per run: the largest Lyapunov exponent,
the regime it implies, the stick fraction and the I/II synchronisation error on
[t_transient, t_end].

For the regularised runs the largest exponent comes from the two-trajectory method (Benettin et
al. 1976): a companion started d0 away is advanced over every ``renorm_every`` and pulled back
to d0 along the separation; the exponent is the mean log growth.  It needs only a map
x -> x(tau + dt), so the same estimator serves RK4 and CVODES.  At eps = 0 the row's exponents
are the saltation-matrix variational ones (:func:`~stickslip.nonsmooth_analysis.dry_lyapunov_spectrum`;
Mueller 1995, Chaos Solitons Fractals 5, 1671-1681; Leine & Nijmeijer 2004, ch. 7): the
``N_DRY`` largest with standard errors, and the two-trajectory estimate of the same flow beside
them as a cross-check.  Every row says which in ``exponent_method``; the regime of every row is
read from lambda_1 alone, so the rows compare like with like.
"""
from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np

from .errors import SimulationError
from .evidence import nearest_equilibrium
from .regimes import AMPLITUDE_TOL, FIT_R2, MIN_EFOLDS, RATE_MATCH, exponential_trend, fit_rate, largest_exponent_regime
from .nonsmooth import DryFriction, Settings, integrate_modes, simulate_dry
from .nonsmooth_analysis import dry_lyapunov_spectrum
from .params import Parameters
from .runs import simulate
from .stiff import cvodes_integrator, simulate_cvodes
from .support import check_number
from .symmetry import sync_error
from .sync import stick_fraction, stick_text, synchronisation
from .system import System

EPS_VALUES = (1e-4, 1e-5, 1e-6)
RK4_STABLE = 2.78  # RK4's stability interval on the negative real axis
D0 = 1e-8  # companion distance of the two-trajectory method
N_DRY = 4  # exponents of the saltation spectrum reported at eps = 0
BLOCKS = 10  # block means behind a two-trajectory exponent's standard error
#: the latest t_end (tau from 0) an undecided study extends its window to
DEFAULT_STUDY_BUDGET = 11000.0


def _intervals(span: float, dt: float, blocks: int = BLOCKS) -> tuple[int, int]:
    """(intervals, the first ones skipped) of a two-trajectory exponent over ``span``: span / dt,
    the first tenth skipped, at least ``blocks`` averaged."""
    n = max(1, int(round(span / dt)))
    return max(n, n // 10 + blocks), n // 10


def largest_exponent(advance: Callable, x: np.ndarray, span: float, dt: float, blocks: int = BLOCKS,
                     seed: int = 0, reference: np.ndarray | None = None) -> tuple[float, float]:
    """(lambda_1, standard error from ``blocks`` block means) per unit tau: ``advance(state, k)``
    maps the state of trajectory k (0 reference, 1 companion) over dt.  The first tenth of
    ``span`` aligns the companion with the most unstable direction and is not averaged.
    ``reference``: the reference's states after each interval, already computed (at least as many
    rows as intervals, :func:`_intervals`; e.g. a run's records every dt): then only the
    companion is advanced (``advance(y, 1)``), never the reference."""
    rng = np.random.default_rng(seed)
    u = rng.standard_normal(len(x))
    y = x + D0 * u / np.linalg.norm(u)
    n, skip = _intervals(span, dt, blocks)
    if reference is not None and len(reference) < n:
        raise ValueError(f"reference has {len(reference)} states; {n} intervals need {n}")
    logs = np.empty(n)
    for i in range(n):
        x, y = (advance(x, 0) if reference is None else reference[i]), advance(y, 1)
        d = np.linalg.norm(y - x)
        if not (np.isfinite(d) and d > 0):
            raise SimulationError(f"the companion trajectory collapsed or diverged at step {i} (d = {d})")
        logs[i] = np.log(d / D0)
        y = x + (y - x) * (D0 / d)
    logs = logs[skip:]
    means = np.array([b.mean() for b in np.array_split(logs, blocks)]) / dt
    return float(logs.mean() / dt), float(means.std(ddof=1) / np.sqrt(blocks))


def _dry_advance(model: DryFriction, s: Settings, dt: float) -> Callable:
    """advance(x, k) for the event-driven flow: each trajectory carries its mode; the companion
    starts every interval in the reference's mode at that time (:meth:`DryFriction.continue_mode`),
    so a companion a distance d0 away never switches to the opposite slip direction."""
    modes: dict[int, tuple] = {}

    def advance(x, k):
        x = x.copy()
        if k == 0:
            mode = modes.get(0) or model.initial_mode(x)
            modes["start"] = mode
        else:
            mode = model.continue_mode(x, modes["start"])
        x, modes[k], _, _ = integrate_modes(model, x, mode, 0.0, dt, s)
        return x

    return advance


def _object(run, eq: dict | None) -> dict | None:
    """What a row's run ends on, by the equilibrium ``eq`` (of the paper's eps): the max-norm distance
    to it at the end, its exponential trend over [t_transient, t_end] (:func:`exponential_trend`),
    and whether that is a convergence at its eigenvalue's rate (``converging``) or rest (``at_rest``)."""
    if eq is None:
        return None
    d = np.max(np.abs(run.x - np.asarray(eq["x"], float)), axis=1)
    fit = exponential_trend(run.t, d)
    rate = fit_rate(fit)
    match = bool(np.isfinite(rate) and abs(rate - eq["max_real"]) <= RATE_MATCH * abs(eq["max_real"]))
    return {"distance_end": float(d[-1]), "rate": rate, "r2": fit["r2"], "efolds": fit["efolds"],
            "eigenvalue_real": eq["max_real"], "at_rest": bool(d[-1] < AMPLITUDE_TOL),
            "converging": bool(match and rate < 0 and fit["r2"] >= FIT_R2 and fit["efolds"] >= MIN_EFOLDS)}


def _row(system: System, kind: str, eps: float, run, exp: tuple[float, float], cost: float,
         method: str = "two-trajectory", eq: dict | None = None, **how) -> dict:
    """One table row: the run's regime (the equilibrium ``eq`` when the run rests at or converges to it
    at its eigenvalue's rate, else from lambda_1, estimated by ``method``), stick fraction and
    synchronisation error.  The stick fraction is :func:`stickslip.sync.stick_fraction` with its default
    tolerance (|v_rel| < 5 eps; 1e-9 for the event-driven run at eps = 0), stored as ``stick_tol``."""
    stuck = stick_fraction(run)
    at_rest = bool(np.linalg.norm(run.x[-1, system.n_positions:]) < 1e-9)
    sync = synchronisation(run, groups=system.groups).rms if system.groups else None
    obj = _object(run, eq)
    settled = bool(obj and (obj["at_rest"] or obj["converging"]))  # the object decides before lambda_1
    return {"eps": eps, "integrator": kind, **how, "exponent_method": method, "largest_exponent": exp[0],
            "stderr": exp[1],
            "regime": "fixed point" if settled else largest_exponent_regime(exp[0], exp[1], at_rest),
            "stick_fraction": list(stuck["fractions"].values()), "stick_tol": stuck["tol"], "sync_error_rms": sync,
            "object": obj, "seconds": round(cost, 2)}


def _stiff_rate(system: System, p: np.ndarray, run) -> float:
    """max over the samples of |d(dX_j2')/d(dX_j2)|: RK4's step must keep h times it < 2.78."""
    held = [c["held_state"] for c in system.manifest["nonsmooth"]["contacts"]]
    return max(float(np.max(np.abs(np.diag(system.jacobian(x, p))[held]))) for x in run.x[::10])


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def _rk4_advance(system: System, p: np.ndarray, h: float, n: int) -> Callable:
    """advance(x, k): n RK4 steps of h from x in the compiled loop (no record, no monitor: the
    interval is a slice of a run whose record is monitored)."""
    def advance(x, _k):
        x = np.array(x, float)
        status = system.run_steps(x, p, h, n, n + 1, 1, None)
        if status:
            raise SimulationError(f"the two-trajectory RK4 run diverged at step {status} of an interval (h = {h:g})")
        return x

    return advance


def _recorded_reference(records: np.ndarray, n: int, every: int, span: float, dt: float) -> np.ndarray | None:
    """The reference's states after each interval of n steps, read from a run's ``records`` (one
    every ``every`` steps from the reference's start: the same steps, bit for bit), or None when
    the records do not fall on the interval ends or end before the last interval."""
    if n % every:
        return None
    ref = records[n // every::n // every]
    return ref if len(ref) >= _intervals(span, dt)[0] else None


def _regularised_rows(system, p, eps, x0, kw, h, renorm_every, rtol, max_rk4_steps, eq) -> list[dict]:
    """CVODES, then RK4 at h and h/2 when stable and within max_rk4_steps, at one eps."""
    pe = system.check_parameters(p.replace(eps=eps))
    span = kw["t_end"] - kw["t_transient"]
    run, c1 = _timed(lambda: simulate_cvodes(system, pe, x0=x0, rtol=rtol, atol=rtol * 1e-2, **kw))
    F = cvodes_integrator(system, [renorm_every], rtol, rtol * 1e-2)
    exp, c2 = _timed(lambda: largest_exponent(lambda x, _k: np.asarray(F(x0=x, p=pe)["xf"]).ravel(),
                                              run.x[0], span, renorm_every))
    rows = [_row(system, "cvodes", eps, run, exp, c1 + c2, eq=eq, rtol=rtol, atol=rtol * 1e-2)]
    rate = _stiff_rate(system, pe, run)
    for step in (h, h / 2):
        n = int(round(renorm_every / step))
        why = (f"unstable: h max|lambda| = {step * rate:.3g} > {RK4_STABLE}" if step * rate > RK4_STABLE
               else f"too long: {kw['t_end'] / step:.3g} steps" if kw["t_end"] / step > max_rk4_steps else None)
        if why:
            rows.append({"eps": eps, "integrator": "rk4", "h": step, "skipped": why})
            continue
        every = max(1, int(round(kw["record_every"] * h / step)))
        run, c1 = _timed(lambda: simulate(system, pe, t_end=kw["t_end"], h=step, x0=x0, t_transient=kw["t_transient"], record_every=every, quiet=True))
        exp, c2 = _timed(lambda: largest_exponent(_rk4_advance(system, pe, step, n), run.x[0], span, n * step,
                                                  reference=_recorded_reference(run.x, n, every, span, n * step)))
        rows.append(_row(system, "rk4", eps, run, exp, c1 + c2, eq=eq, h=step))
    return rows


def _dry_row(system, p, x0, kw, renorm_every, rtol, mu_s, eq) -> dict:
    """eps = 0: the event-driven run, the N_DRY largest saltation exponents (lambda_1 decides the
    regime) and the two-trajectory lambda_1 of the same flow."""
    s = Settings(rtol=rtol, atol=rtol * 1e-2)
    span = kw["t_end"] - kw["t_transient"]
    try:
        run, c1 = _timed(lambda: simulate_dry(system, p, x0=x0, rtol=rtol, atol=rtol * 1e-2, mu_s=mu_s, **kw))
        model = DryFriction(system, p, mu_s)
        spec, c2 = _timed(lambda: dry_lyapunov_spectrum(
            system, p, min(N_DRY, system.n_states), t_transient=kw["t_transient"], t_end=kw["t_end"], x0=x0,
            renorm_every=renorm_every, mu_s=mu_s, rtol=rtol, atol=rtol * 1e-2, quiet=True))
        two, c3 = _timed(lambda: largest_exponent(_dry_advance(model, s, renorm_every), run.x[0], span, renorm_every))
    except SimulationError as exc:  # a Zeno stop or a failed mode: the row says so
        return {"eps": 0.0, "integrator": "event-driven", "rtol": rtol, "failed": str(exc)}
    return _row(system, "event-driven", 0.0, run, (float(spec.exponents[0]), float(spec.stderr[0])),
                c1 + c2 + c3, "saltation", eq=eq, rtol=rtol, atol=rtol * 1e-2, mu_s=model.mu_s.tolist(),
                events=len(run.events), exponents=spec.exponents.tolist(), exponent_stderr=spec.stderr.tolist(),
                two_trajectory={"largest_exponent": two[0], "stderr": two[1], "seconds": round(c3, 2)})


def verdict(rows: Sequence[dict]) -> tuple[str, str]:
    """("holds for dry friction" | "an artefact of the regularisation" | "undecided", why): first by
    objects (every row at rest at, or converging at its eigenvalue's rate to, the same equilibrium),
    else from the regimes of lambda_1: the paper's eps (first row) against eps = 0, the smallest eps
    in between."""
    ok = [r for r in rows if "regime" in r]
    paper = ok[0] if ok else None
    dry = next((r for r in rows if r["eps"] == 0.0), None)
    if dry is None or "regime" not in dry:
        return "undecided", f"the event-driven run failed: {dry.get('failed') if dry else 'missing'}"
    objects = [r.get("object") or {} for r in ok]
    if all(o.get("at_rest") or o.get("converging") for o in objects):  # the objects decide, not the exponents
        most = max(ok, key=lambda r: max(r["stick_fraction"], default=0.0))
        stuck = stick_text(max(most["stick_fraction"], default=0.0), most["stick_tol"])
        return "holds for dry friction", (
            f"every eps and eps = 0 end on the same equilibrium (distance {max(o['distance_end'] for o in objects):.1e} "
            f"at the end, decaying at {min(o['rate'] for o in objects):+.3e} to {max(o['rate'] for o in objects):+.3e} "
            f"per tau against its eigenvalue's {objects[0]['eigenvalue_real']:+.3e}); largest {stuck} at eps = {most['eps']:g}")
    if dry["regime"] == "undecided" or (paper and paper["regime"] == "undecided"):
        return "undecided", ("the largest exponent is not resolved (4 standard errors and 0.001) at eps = 0 or at the "
                             "paper's eps: it cannot tell a periodic orbit from a torus or a slow approach to rest "
                             "(longer windows, or the section and orbit evidence, decide)")
    rk4 = [r for r in ok if r["eps"] == paper["eps"] and r["integrator"] == "rk4"]
    if len({r["regime"] for r in rk4}) > 1:
        return "undecided", f"RK4 at h and h/2 disagree at eps = {paper['eps']:g}: {[r['regime'] for r in rk4]}"
    small = [r for r in ok if 0 < r["eps"] < paper["eps"]]
    if paper["regime"] == dry["regime"]:
        off = [f"eps={r['eps']:g}: {r['regime']}" for r in small if r["regime"] != dry["regime"]]
        if off:
            return "undecided", f"eps = {paper['eps']:g} and 0 agree ({dry['regime']}) but not {off}"
        return "holds for dry friction", f"{dry['regime']} at every eps and at eps = 0"
    last = min(small, key=lambda r: r["eps"]) if small else None
    if last is not None and last["regime"] == dry["regime"]:
        return ("an artefact of the regularisation", f"{paper['regime']} at eps = {paper['eps']:g}, "
                f"{dry['regime']} at eps = {last['eps']:g} and at eps = 0")
    return "undecided", (f"{paper['regime']} at eps = {paper['eps']:g}, {dry['regime']} at eps = 0, and the "
                         f"smaller eps do not settle it: {[(r['eps'], r['regime']) for r in small]}")


def _study_rows(system, p, x0, kw: dict, eps_values, renorm_every, rtol, max_rk4_steps, mu_s, eq) -> list[dict]:
    """One window's rows (``kw``: its times, step and record stride): every eps, then eps = 0, sorted."""
    rows = []
    for eps in eps_values:
        rows += _regularised_rows(system, p, eps, x0, kw, kw["h"], renorm_every, rtol, max_rk4_steps, eq)
    rows.append(_dry_row(system, p, x0, kw, renorm_every, rtol, mu_s, eq))
    return sorted(rows, key=lambda r: (-r["eps"], r["integrator"] != "rk4", r.get("h", 0) * -1))


def convergence_study(system: System, params, *, t_transient: float = 1000.0, t_end: float = 3000.0,
                      budget: float | None = None, h: float = 1e-3, x0=None, record_every: int = 100,
                      eps_values=EPS_VALUES, renorm_every: float = 1.0, rtol: float = 1e-9, mu_s=None,
                      max_rk4_steps: float = 2e7, quiet: bool | None = None) -> dict:
    """The eps -> 0 study of one case: a row per (eps, integrator) and a verdict (see the module).

    Times in tau from 0 (exponents, stick fractions and sync errors over [t_transient, t_end]);
    an "undecided" verdict runs the whole study again over a window twice as long (t_end ->
    2 t_end - t_transient) while t_end stays within ``budget`` (tau from 0; default the larger of
    t_end and :data:`DEFAULT_STUDY_BUDGET`; ``budget = t_end``: one window), so "undecided" comes only once the budget is spent (``windows``: each window's
    t_end and verdict; ``stopped``: why).  ``rtol`` for CVODES and the event-driven modes
    (atol = rtol / 100); ``mu_s`` the static coefficient at eps = 0 (default mu0); RK4 runs longer
    than ``max_rk4_steps`` are skipped.  ``quiet`` is accepted for the common signature.  Cost
    of one window at the defaults: ~10-12 s per paper case on one core, a third of it the eps = 0
    row (run, saltation spectrum and two-trajectory check; printed per row as ``seconds``).

    A synchronous start off an integrator that does not keep the I/II symmetry exactly (CVODES,
    the event-driven flow) drifts off the manifold after a few 10^3 tau when that is transversally
    unstable: study the motion on the manifold with the one-subsystem model (``derive(n=1)``)."""
    p = Parameters.of(system, params)
    system.check_parameters(p)
    renorm_every = check_number("renorm_every", renorm_every, low=0, low_open=True)
    t_transient = check_number("t_transient", t_transient, low=0)
    t_end = check_number("t_end", t_end, low=t_transient, low_open=True)
    budget = check_number("budget", max(t_end, DEFAULT_STUDY_BUDGET) if budget is None else budget, low=t_end)
    DryFriction(system, p, mu_s)  # a bad mu_s is an error now, not after the regularised rows
    start = np.zeros(system.n_states) if x0 is None else system.check_state(x0, "x0")
    sync = bool(system.groups) and float(sync_error(system.state_names, system.groups, start[None, :])[0]) == 0.0
    # the paper's eps (every eps here saturates it: tanh(V0/eps) = 1); in-phase block for a synchronous start
    eq = nearest_equilibrium(system, p, start, synchronous=sync)
    windows, seconds = [], 0.0
    while True:
        kw = dict(t_end=t_end, t_transient=t_transient, h=h, record_every=record_every)
        rows = _study_rows(system, p, x0, kw, eps_values, renorm_every, rtol, max_rk4_steps, mu_s, eq)
        word, why = verdict(rows)
        seconds += sum(r.get("seconds", 0.0) for r in rows)
        windows.append({"t_end": t_end, "verdict": word})
        longer = 2 * t_end - t_transient
        if word != "undecided" or longer > budget:
            stopped = (f"decided over [{t_transient:g}, {t_end:g}]" if word != "undecided" else
                       f"budget t_end <= {budget:g} spent (a window to {longer:g} would exceed it)")
            break
        t_end = longer
    return {"parameters": {k: float(v) for k, v in p.to_dict().items() if k in ("V_I0", "V_II0", "k_I", "k_II")},
            "t_transient": t_transient, "t_end": t_end, "budget": budget, "windows": windows, "stopped": stopped,
            "renorm_every": renorm_every, "rows": rows, "verdict": word, "why": why, "seconds": round(seconds, 1)}
