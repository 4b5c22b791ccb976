"""The work of ``stickslip reproduce``, one function per task (they run in worker processes).

Each task loads the packaged model itself and returns plain data (dicts, LyapunovResults), so
any Executor can run it.
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

import derivation

from .. import plots
from ..equilibria import fixed_points
from ..evidence import Motion, gather, label_motion
from ..lyapunov import lyapunov_spectrum, transverse_exponents
from ..attractor_continuation import AttractorContinuation, continue_attractors
from ..basins import attractors
from ..chart import sync_chart
from ..chart_plots import sync_chart_figure
from ..motion import regime
from ..orbits import run_orbit
from ..params import Parameters
from ..paths import cache_dir
from ..regimes import AMPLITUDE_TOL, amplitude, classify_points, evidence_label, full_space_label, sync_stability
from ..sections import local_maxima, poincare_section
from ..runs import simulate
from ..spectra import power_spectrum
from ..stiffness import RK4_REAL_BOUND, StepSizeWarning, step_adequacy
from ..support import mkdir_private, set_aside, to_jsonable, write_text
from ..sync import stick_slip_statistics, synchronisation
from ..symmetry import sync_error
from ..system import System
from ..trajectory import Trajectory
from .settings import FIGURE_NUMBERS, Settings


def _model(V0: float, k: float) -> tuple[System, Parameters]:
    system = System.load()
    return system, Parameters.defaults(system, V0=V0, k=k)


#: how the transients of :func:`task_transients` ran, in each continued run's metadata
BATCH_TRANSIENT = ("RK4 at h in one SIMD batch with the other paper-protocol starts (stickslip_run_lanes; "
                   "equal to a single run to round-off, not bit for bit)")


def _quiet_steps(task):
    """A task with StepSizeWarning off: a flagged step is in each run's metadata and in its label.
    Set once per task, around any threads it starts (``warnings.catch_warnings`` is not thread-safe)."""
    @functools.wraps(task)
    def wrapped(*args, **kw):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", StepSizeWarning)
            return task(*args, **kw)
    return wrapped


def _start(system: System, st: Settings, perturbation: float) -> np.ndarray:
    """The zero state plus ``perturbation`` on ``st.perturb_state`` (0: the paper's zero start)."""
    return system.check_state({st.perturb_state: perturbation} if perturbation else None, "x0")


@_quiet_steps
def task_transients(members: list, s: dict) -> list[np.ndarray]:
    """The transients tau in [0, t_transient] at h of the paper protocol's starts ``members``
    ((V0, k, perturbation) each, :func:`_start`) as one SIMD batch on all cores; returns the state
    at t_transient of each, from which :func:`_run` records the window."""
    st = Settings(**s)
    system = System.load()
    ps = [Parameters.defaults(system, V0=V0, k=k) for V0, k, _ in members]
    x0 = np.stack([_start(system, st, d) for *_, d in members])
    runs = simulate(system, ps, t_end=st.t_transient, t_transient=st.t_transient - st.h, h=st.h, x0=x0,
                    record_every=1, quiet=True)
    return [r.x[-1].copy() for r in runs]


def _continue(system: System, p: Parameters, st: Settings, x0: np.ndarray, transient: np.ndarray,
              every: int) -> Trajectory:
    """The paper protocol's window [t_transient, t_end] at st.h from the state ``transient`` that
    :func:`task_transients` reached from x0; the metadata describe the whole run from x0."""
    traj = simulate(system, p, t_end=st.t_end - st.t_transient, h=st.h, x0=transient, record_every=every,
                    quiet=True)
    t = (round(st.t_transient / st.h) + every * np.arange(len(traj.t))) * st.h  # as the single run's, exactly
    return traj.shifted(st.t_transient, t, x0=list(map(float, x0)), t_end=st.t_end, t_transient=st.t_transient,
                        transient={"tau": st.t_transient, "state": list(map(float, transient)),
                                   "method": BATCH_TRANSIENT})


def _run(system: System, p: Parameters, st: Settings, x0=None, h: float | None = None, restart=None,
         transient: np.ndarray | None = None):
    """The paper protocol: from x0 (zeros) to t_end, recording [t_transient, t_end] (every
    record_every steps at st.h: the same sample spacing at a smaller h); at st.h from
    ``transient``, the state at t_transient of a batch (:func:`task_transients`), when given.
    ``restart``: (tau, state) of an earlier run: continue from there, settle for half
    ``lyapunov_span_scan`` and record a window as long as the paper's (times on the clock of the
    earlier run)."""
    h = st.h if h is None else h
    every = int(round(st.record_every * st.h / h))
    if restart is None and transient is not None and h == st.h:
        return _continue(system, p, st, system.check_state(x0, "x0"), transient, every)
    if restart is None:
        return simulate(system, p, t_end=st.t_end, t_transient=st.t_transient, h=h, x0=x0, record_every=every,
                        quiet=True)
    t0, state = restart
    settle, window = st.lyapunov_span_scan / 2, st.t_end - st.t_transient
    traj = simulate(system, p, t_end=settle + window, t_transient=settle, h=h, x0=state, record_every=every,
                    quiet=True)
    return traj.shifted(t0, restart_tau=t0)


def _section(st: Settings) -> tuple:
    return (*st.section, "X_I2")


def stuck_step(system: System, p, traj: Trajectory, h: float) -> float:
    """The largest step at which RK4 stays in its stability region even where a mass sticks: the
    Jacobian at the recorded states with each subsystem's block velocity set to its belt speed
    (relative velocity 0, where the friction slope mu0 n / eps of eq. 36 peaks: an upper bound,
    both subsystems stuck at once)."""
    X, pv = np.array(traj.x, float), system.check_parameters(p)
    for label in ("I", "II"):
        if f"dX_{label}2" in system.state_names and f"V_{label}0" in system.parameter_names:
            X[:, system.index(f"dX_{label}2")] = pv[system.parameter_names.index(f"V_{label}0")]
    worst = step_adequacy(system, pv, X, h, warn=False)["max_h_lambda"] / h
    return RK4_REAL_BOUND / max(worst, 1e-300)


def _retry(run, h: float, start: tuple, tried: list, row, max_halvings: int) -> tuple:
    """Runs from ``start`` at h, h/2, ... until one is not flagged (``tried`` at most
    max_halvings + 1 rows), each next step computed ahead in a thread while the current one runs
    (it is the check or the next try; none ahead of the last try allowed, so nothing is run for
    nothing).  Returns (motion, h, the run at h/2 or None when still flagged)."""
    with ThreadPoolExecutor(max_workers=1) as pool:
        m = None
        while True:
            ahead = pool.submit(run, h / 2, start) if len(tried) < max_halvings else None
            m = run(h, start) if m is None else m
            tried.append(row(h, m))
            if not m.label.flagged:
                return m, h, (ahead.result() if ahead is not None else run(h / 2, start))
            if ahead is None:
                return m, h, None
            h, m = h / 2, ahead.result()


def step_adequate(run, h: float, shortest=None, max_halvings: int = 4) -> tuple[Motion, float, dict]:
    """``run(h, restart) -> Motion`` at h; while the stiffness monitor flags the run, again at a
    smaller step (first h / n, n the smallest whole number that brings the step below
    ``shortest()``, the step :func:`stuck_step` predicted from the last run; then halving, at
    most ``max_halvings`` re-runs), restarted from the flagged run's first recorded state; once
    inside RK4's stability region, once more at half that step: the label must agree.  The half
    step runs ahead in a thread (:func:`_retry`: both cores at the end of a reproduction, no
    extra work), so ``run`` must be thread-safe.  Returns the motion, the step used, and
    ``{"tried": [[h, label, flagged, max h|lambda|], ...], "verdict_check": ..., "note": ...}``."""
    m = run(h, None)

    def row(h_, mm):
        return [h_, mm.label.text, mm.label.flagged, (mm.evidence.get("stiffness") or {}).get("max_h_lambda")]

    tried, start, half = [row(h, m)], m.start, None
    rec = {"tried": tried, "verdict_check": None, "note": "inside RK4's stability region at the paper's step"}
    if m.label.flagged:
        bound = shortest() if shortest is not None else 0.0
        n = min(max(2, math.ceil(h / bound - 1e-9)) if bound > 0 else 2, 2 ** max_halvings)
        m, h, half = _retry(run, h / n, start, tried, row, max_halvings)  # h / n, n whole: same samples
    if m.label.flagged:
        rec["note"] = f"could not: still outside RK4's stability region at h = {h:g}"
    elif half is not None:
        same = (half.label.regime, half.label.attractor) == (m.label.regime, m.label.attractor)
        rec["verdict_check"] = {"h": h, "h_half": h / 2, "label_half": half.label.text, "same": same}
        rec["note"] = (f"re-run at h = {h:g} from the state at tau = {start[0]:,.0f}: inside the region, same label at "
                       f"h/2" if same else f"could not: the label differs at h = {h:g} and h/2 "
                       f"({m.label.text} / {half.label.text})")
    return m, h, rec


def _draw_case(index: int, V0: float, k: float, traj, sec, spectra, at_rest: bool, amp: float,
               st: Settings, out: Path, ref=None) -> dict:
    """Figs. 2-4 (V0 = 0.002) or 5-7 (V0 = 0.05): phase portraits, Poincare map, spectra; with an
    equilibrium state ``ref`` the phase portraits show the deviation from it, and one more figure
    the same curve autoscaled next to the deviation."""
    fig_phase, fig_sec, fig_psd = FIGURE_NUMBERS.get(index, (0, 0, 0))
    label = f"$V_0$ = {V0:g}, $k$ = {k:g}"
    plane, value, direction = st.section
    names = {"phase": st.figure_name(f"fig{fig_phase}_phase_V0-{V0:g}"),
             "poincare": st.figure_name(f"fig{fig_sec}_poincare_V0-{V0:g}"),
             "spectra": st.figure_name(f"fig{fig_psd}_spectra_V0-{V0:g}")}
    plots.save(plots.phase_portraits(traj, title=f"Phase trajectories, {label}", reference=ref), out / names["phase"])
    if ref is not None:
        names["autoscale"] = st.figure_name(f"fig{fig_phase}b_autoscaled_V0-{V0:g}")
        plots.save(plots.autoscale_comparison(traj, ref, "X_I2", title=f"{label}: the same run drawn twice"),
                   out / names["autoscale"])
    sec_label = f"{plots.symbol(plane, False)} = {value:g}, {'decreasing' if direction < 0 else 'increasing'}"
    if at_rest:
        sec_label += f"; the orbit is at rest at the fixed point (excursions {amp:.0e})"
    plots.save(plots.poincare_map(sec.points[:0] if at_rest else sec.points, sec.names,
                                  title=f"Poincaré map, {label}", section_label=sec_label,
                                  rest_state=traj.x[-1]), out / names["poincare"])
    if at_rest:  # the summary reports no peaks at rest (round-off): the figure marks none either
        spectra = {n: dataclasses.replace(sp, peaks=[]) for n, sp in spectra.items()}
    plots.save(plots.power_spectra(spectra, title=f"Power spectra, {label} ({plots._span(traj.t)})"),
               out / names["spectra"])
    return names


@_quiet_steps
def task_case(index: int, V0: float, k: float, s: dict, out: str, transient: np.ndarray | None = None) -> dict:
    """Simulate a paper case from zero (from ``transient``, its state at t_transient, when given),
    draw its figures, and measure section, spectra, synchronisation, stick-slip, the equilibrium
    and the periodic orbit the run settles on (``"orbit"``: :func:`stickslip.orbits.run_orbit`)."""
    t0 = time.perf_counter()
    st = Settings(**s)
    system, p = _model(V0, k)
    traj = _run(system, p, st, transient=transient)
    t_sim = time.perf_counter() - t0
    amp = amplitude(traj.x, system.n_positions)
    at_rest = amp < AMPLITUDE_TOL  # crossings of round-off-sized wiggles are no Poincare map
    plane, value, direction = st.section
    sec = poincare_section(traj, plane, value, direction=direction, system=system)
    spectra = {n: power_spectrum(traj, n) for n in system.state_names[:system.n_positions]}
    eqs = fixed_points(system, p)
    ev = gather(traj, system, p, section=_section(st))
    near = evidence_label(ev)  # at rest at, or converging to, the equilibrium: draw the deviation from it
    ref = eqs[0].x if eqs and near is not None and near.attractor == "fixed point" else None
    figs = _draw_case(index, V0, k, traj, sec, spectra, at_rest, amp, st, Path(out), ref)
    sec_vals = sec.points[:, system.index("X_I2")] if len(sec) else np.empty(0)
    maxima = local_maxima(traj.t, traj["X_I2"])[1]
    return {
        "V0": V0, "k": k, "x_T": traj.x[0].copy(), "x_end": traj.x[-1].copy(), "amplitude": amp,
        "half_range_X_I2": 0.5 * float(np.ptp(traj["X_I2"])),
        "maxima": maxima, "maxima_class": classify_points(maxima),
        "span": [float(traj.t[0]), float(traj.t[-1])],
        # at rest, crossings and spectral peaks are round-off: report none
        "section": {"plane": plane, "value": value, "direction": direction,
                    "crossings": 0 if at_rest else len(sec),
                    "X_I2_values": "none: at rest" if at_rest else
                    (classify_points(sec_vals) if len(sec) else "no crossings")},
        "spectra": {n: {"peaks": [] if at_rest else [[float(f), float(pw)] for f, pw in sp.peaks[:3]]}
                    for n, sp in spectra.items()},
        "synchronisation": synchronisation(traj).to_dict(), "stick_slip": stick_slip_statistics(traj, p),
        "equilibria": [f.to_dict() for f in eqs], "figures": figs, "evidence": ev,
        "orbit": run_orbit(system, p, traj=traj), "seconds": {"simulate": t_sim, "total": time.perf_counter() - t0},
    }


def task_exponents(V0: float, k: float, x0, span: float, h: float, kind: str):
    """Lyapunov spectrum (``kind="full"``) or transverse exponents from x0 over ``span``."""
    system, p = _model(V0, k)
    t0 = time.perf_counter()
    fn = lyapunov_spectrum if kind == "full" else transverse_exponents
    res = fn(system, p, t_transient=0.0, t_end=span, h=h, x0=np.asarray(x0), quiet=True)
    res.seconds = time.perf_counter() - t0
    return res


def _exponents_fn(system, p, h: float, synchronous: bool, cache: dict):
    """f(x0, span): in-manifold exponents of an exactly synchronous motion (transverse ones kept in
    ``cache``), else the 2 largest of the full spectrum (enough for chaotic / hyperchaotic)."""
    def f(x0, span):
        if synchronous and system.groups:
            cache["transverse"] = transverse_exponents(system, p, t_transient=0.0, t_end=span, h=h, x0=x0, quiet=True)
            cache["x0"] = np.array(x0)
            return cache["transverse"].tangential
        cache["full"] = lyapunov_spectrum(system, p, n=2, t_transient=0.0, t_end=span, h=h, x0=x0, quiet=True)
        cache["x0"] = np.array(x0)
        return cache["full"]
    return f


@_quiet_steps
def task_regime(V0: float, k: float, s: dict, perturbation: float, transient: np.ndarray | None = None) -> dict:
    """The label of the run from the zero state plus ``perturbation`` on one subsystem-II
    coordinate (0: the paper's protocol), with its evidence (:func:`stickslip.evidence.label_motion`:
    the window extended while the label is unsettled, within 4 windows), at a step the stiffness
    monitor accepts (:func:`step_adequate`).  Exponents (in-manifold when the run is exactly
    synchronous, else the full spectrum) over ``lyapunov_span_scan`` from the last window's start;
    from a zero start also the periodic orbit of the last window (``"orbit"``).  ``transient``: the
    state at t_transient of a batch (:func:`task_transients`)."""
    st = Settings(**s)
    t0 = time.perf_counter()
    system, p = _model(V0, k)
    x0 = _start(system, st, perturbation) if perturbation else None
    caches: dict = {}  # per step h: the run's sync flag, stuck step and exponents

    def run(h, restart):
        traj = _run(system, p, st, x0, h, restart, transient)
        sync = bool(system.groups) and float(np.max(sync_error(system.state_names, system.groups, traj.x))) == 0.0
        c = caches[h] = {"sync": sync, "shortest": stuck_step(system, p, traj, h)}
        return label_motion(system, p, t_transient=st.t_transient, t_end=st.t_end, h=h, traj=traj,
                            record_every=int(round(st.record_every * st.h / h)), section=_section(st),
                            exponents=_exponents_fn(system, p, h, sync, c), lyapunov_span=st.lyapunov_span_scan,
                            budget=None if restart is None else 0.0)

    motion, h, step = step_adequate(run, st.h, lambda: caches[st.h]["shortest"])
    traj, cache = motion.trajectory, caches[h]  # the adopted step's, not the h/2 check's
    sync_run = cache["sync"]
    fn = _exponents_fn(system, p, h, sync_run, cache)
    if "x0" not in cache or not np.array_equal(cache["x0"], traj.x[0]):
        fn(traj.x[0], st.lyapunov_span_scan)
    lyap = cache["transverse"].tangential if sync_run else cache["full"]
    extra = {"in_manifold": False}
    if sync_run:
        state = sync_stability(cache["transverse"])[0]
        extra = {"in_manifold": True, "transverse_max": float(cache["transverse"].exponents[0]),
                 "transverse_stderr": float(cache["transverse"].stderr[0]), "synchronisation": state,
                 "regime_full_space": full_space_label(motion.label, state)}
    if not perturbation:  # a zero start: the orbit it settles on (on its last window), if periodic
        extra["orbit"] = run_orbit(system, p, traj=traj)
    d = sync_error(system.state_names, system.groups, traj.x)
    sync = {"rms": float(np.sqrt(np.mean(d ** 2))), "max": float(np.max(d))}
    return {"V0": V0, "k": k, "perturbation": perturbation, "perturb_state": st.perturb_state,
            "half_range_X_I2": 0.5 * float(np.ptp(traj["X_I2"])),
            "amplitude": motion.evidence["amplitude"], **motion.to_dict(), "regime": motion.label.regime,
            "lyapunov_regime": lyap.regime, "span": motion.span, "h": h, "step": step,
            "max_h_lambda": (motion.evidence.get("stiffness") or {}).get("max_h_lambda"),
            "exponents": [float(v) for v in lyap.exponents[:6]], "lambda1": float(lyap.exponents[0]),
            "stderr1": float(lyap.stderr[0]), "sync_rms": sync["rms"], "sync_max": sync["max"],
            **extra, "seconds": time.perf_counter() - t0}


@_quiet_steps
def task_decide(V0: float, k: float, s: dict, perturbation: float) -> dict:
    """The decided label of a paper-protocol start (zero, or zero plus ``perturbation`` on
    ``perturb_state``): :func:`stickslip.regime` with the settings' budget and ensemble size at
    the paper's step; the label every verdict of the report reads."""
    st = Settings(**s)
    system, p = _model(V0, k)
    t0 = time.perf_counter()
    res = regime(system, p, x0=_start(system, st, perturbation) if perturbation else None, budget=st.decide_budget,
                 members=st.decide_members, h=st.h, section=_section(st))
    return {"V0": V0, "k": k, "perturbation": perturbation, "perturb_state": st.perturb_state, **res.to_dict(),
            "seconds": time.perf_counter() - t0}


def task_chart(s: dict, out: str) -> dict:
    """Where steady sliding is stable in (V0, k) (:func:`stickslip.sync_chart`: the in-phase and
    anti-phase Hopf curves and the regions they bound), with its figure in ``out``."""
    st = Settings(**s)
    system, p = _model(st.cases[0], st.k)
    a, b, c, d = st.chart
    chart = sync_chart(system, p, "V0", (a, b), "k", (c, d), grid=tuple(st.chart_grid))
    out_d = to_jsonable(chart.to_dict())
    return {**out_d, "figure": draw_chart(out_d, st, Path(out))}


def draw_chart(chart: dict, st: Settings, out: Path) -> str:
    """The chart's figure (``SyncChart.to_dict()``) in ``out``; returns its file name."""
    name = st.figure_name("fig_sync_chart")
    plots.save(sync_chart_figure(chart), out / name)
    return name


def task_attractors(V0: float, k: float, s: dict, symmetry: str | None) -> dict:
    """Which motions coexist at (V0, k): :func:`stickslip.attractors` from the settings' starts
    around the zero state (``symmetry``: "symmetric" keeps them synchronous, None generic), at the
    paper's step."""
    st = Settings(**s)
    system, p = _model(V0, k)
    t0 = time.perf_counter()
    res = attractors(system, p, n=st.atlas_n, size=st.atlas_size, symmetry=symmetry, budget=st.atlas_budget,
                     h=st.h, section=_section(st))
    return {"V0": V0, "k": k, "symmetry": symmetry or "generic", **res.to_dict(), "seconds": time.perf_counter() - t0}


def task_along(s: dict) -> AttractorContinuation:
    """The attractors along V0 at the settings' k (:func:`stickslip.continue_attractors` over
    ``along_values``, generic starts around the zero state, each value's attractors seeding the
    next), at the paper's step."""
    st = Settings(**s)
    system, p = _model(st.along_values()[0], st.k)
    return continue_attractors(system, p, "V0", st.along_values(), n=st.along_n, size=st.atlas_size,
                               budget=st.atlas_budget, h=st.h, section=_section(st))


@_quiet_steps
def task_variant(name: str, folder: str, V0: float, s: dict) -> dict:
    """The decided label (:func:`stickslip.regime`, the settings' budget and ensemble, the paper's
    step, zero start) of an erratum variant of the model (``derivation.variants``) at belt speed V0:
    the same decision as the packaged model's cases."""
    st = Settings(**s)
    t0 = time.perf_counter()
    system = System.load(folder)
    res = regime(system, Parameters.defaults(system, V0=V0, k=st.k), budget=st.decide_budget,
                 members=st.decide_members, h=st.h, section=_section(st))
    return {"variant": name, "V0": V0, **res.to_dict(), "h": st.h,
            "notes": system.manifest.get("variant", {}).get("notes"), "seconds": time.perf_counter() - t0}


def _verify_cache_path() -> Path:
    """A cache file keyed by the derivation's source (verify() is a pure function of it)."""
    h = hashlib.sha256()
    root = Path(derivation.__file__).parent
    for f in sorted(root.rglob("*.py")):
        h.update(str(f.relative_to(root)).encode() + b"\0" + f.read_bytes())
    return cache_dir() / "verify" / f"{h.hexdigest()[:24]}.json"


def _verify_summary(v: dict) -> dict:
    """What the report needs of ``derivation.verify.verify()``."""
    keep = ("location", "printed", "derived", "kind", "changes_math", "note")
    phys = v.get("physical_parameters", {}) or {}
    return {"available": True, "summary": v.get("summary", {}),
            "findings": [{k: f.get(k) for k in keep} for f in v.get("findings", [])],
            "coefficients": [{k: c.get(k) for k in ("name", "verdict", "readings") if k in c}
                             for c in v.get("coefficients", [])],
            "consistency": [{k: c.get(k) for k in ("check", "kind", "ok", "value", "tolerance")}
                            for c in v.get("consistency", [])],
            "physical_parameters": {k: phys.get(k) for k in ("found", "method", "values", "units",
                                                             "max_scaled_residual", "coupling_note") if k in phys}}


def task_verify(use_cache: bool = True) -> dict:
    """derivation.verify, reduced to what the report needs, cached under the hash of the
    derivation's source files."""
    t0 = time.perf_counter()
    cache = _verify_cache_path() if use_cache else None
    out = None
    if cache is not None and cache.exists():
        try:
            out = dict(json.loads(cache.read_text()), cached=True)
        except (ValueError, TypeError, OSError):  # a damaged cache entry: kept aside, computed again
            set_aside(cache, "the cached verify summary is not a JSON object", stacklevel=2)
            out = None
    if out is None:
        from derivation.verify import verify  # SymPy: loaded only when the check runs

        out = to_jsonable(_verify_summary(verify()))
        if cache is not None:
            try:
                mkdir_private(cache.parent)
                write_text(cache, json.dumps(out), mode=0o600)
            except OSError:
                pass  # no cache: the next run computes it again
        out["cached"] = False
    out["seconds"] = time.perf_counter() - t0
    return out
