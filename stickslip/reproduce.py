"""``stickslip reproduce``: the whole story of the paper, with embedded defaults.

1. ``derivation.verify`` (loaded lazily): what the paper prints against the derivation.
2. The paper's two cases (section 5: V0 = 0.002 and 0.05, zero initial state, RK4 h = 0.001,
   tau in [10,000, 12,000] after the transient): phase trajectories, Poincare maps and power
   spectra (Figs. 2-7), the Lyapunov spectrum, the exponents transverse to the
   synchronisation manifold, synchronisation and stick-slip measures, the equilibrium.
3. The equilibrium branch along V0 with its bifurcations.
4. The coupling k, which the paper does not give: transverse exponents and a run from a tiny
   asymmetric perturbation for a few k, to show what depends on it.
5. A few probe belt speeds for the regimes the paper claims in general (periodic, ...).

Everything goes into one folder (default ``./results``): the figures (PNG), ``summary.json``
(one entry per case, with the paper's claim and a verdict *computed* from the measured
regime) and ``report.md``.  The work runs on a process pool; files are written atomically.
"""
from __future__ import annotations

import concurrent.futures as cf
import heapq
import json
import math
import os
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from . import __version__
from .atomic import write_text
from .simulate import progress

#: the paper's claims (section 5), used when derivation/paper.py is not importable
CASES_FALLBACK = {0.002: "chaotic (Figs. 2-4: phase trajectories, Poincare map, power spectrum)",
                  0.05: "periodic (Figs. 5-7)"}
REGIME_WORDS = ("hyperchaotic", "quasi-periodic", "fixed point", "chaotic", "periodic")
#: an orbit whose positions vary less than this over the record is at rest
AMPLITUDE_TOL = 1e-7
FIGURE_NUMBERS = {0: (2, 3, 4), 1: (5, 6, 7)}


@dataclass(frozen=True)
class Settings:
    """Spans and choices of a reproduction run (dimensionless time)."""

    cases: tuple[float, ...] = (0.002, 0.05)
    k: float = 0.1
    k_values: tuple[float, ...] = (0.01, 0.1, 1.0)
    t_transient: float = 10000.0
    t_record: float = 2000.0
    h: float = 1e-3
    record_every: int = 10
    t_lyapunov: float = 2000.0
    t_lyapunov_scan: float = 1000.0
    perturbation: float = 1e-6
    perturb_state: str = "X_II1"
    probes: tuple[float, ...] = (0.02, 0.075)
    continuation: tuple[float, float, int] = (0.001, 0.08, 80)
    section: tuple[str, float, int] = ("dX_I2", 0.0, -1)
    quick: bool = False

    def to_dict(self) -> dict:
        return asdict(self)


FULL = Settings()
QUICK = Settings(t_transient=1000.0, t_record=500.0, t_lyapunov=800.0, t_lyapunov_scan=200.0,
                 probes=(0.075,), continuation=(0.001, 0.08, 40), quick=True)


# ---- the paper's claims and verdicts ---------------------------------------------------------
def paper_cases() -> dict[float, str]:
    try:
        from derivation.paper import CASES
        return {float(k): str(v) for k, v in CASES.items()}
    except Exception:  # derivation not importable (installed without it): the same text
        return dict(CASES_FALLBACK)


def claimed_regime(text: str) -> str:
    """The regime word a claim names first (``"chaotic (Figs. 2-4 ...)"`` -> ``"chaotic"``)."""
    low = text.lower()
    hits = [(low.find(w), -len(w), w) for w in REGIME_WORDS if w in low]
    if not hits:
        return "unknown"
    return min(hits)[2]


#: (claimed, measured) -> verdict; everything else is "not reproduced"
_VERDICTS = {("chaotic", "chaotic"): "reproduced", ("chaotic", "hyperchaotic"): "reproduced",
             ("hyperchaotic", "hyperchaotic"): "reproduced", ("hyperchaotic", "chaotic"): "partly",
             ("periodic", "periodic"): "reproduced", ("periodic", "quasi-periodic"): "partly",
             ("quasi-periodic", "quasi-periodic"): "reproduced", ("quasi-periodic", "periodic"): "partly",
             ("fixed point", "fixed point"): "reproduced"}


def verdict(claimed: str, measured: str) -> str:
    """``reproduced`` / ``partly`` / ``not reproduced`` from the claimed and measured regimes.
    Hyperchaos counts as chaos; quasi-periodic and periodic are 'partly' each other."""
    return _VERDICTS.get((claimed, measured), "not reproduced")


def measured_regime(amplitude: float, lyap_regime: str | None) -> str:
    """At rest (amplitude < AMPLITUDE_TOL) is a fixed point whatever the finite-time exponents
    say (near a weakly attracting equilibrium they are within tolerance of zero); otherwise
    the regime from the signs of the Lyapunov exponents."""
    if amplitude < AMPLITUDE_TOL:
        return "fixed point"
    return lyap_regime or "unknown"


def amplitude(x: np.ndarray, n_positions: int) -> float:
    """Largest peak-to-peak excursion of any position over the samples."""
    return float(np.max(np.ptp(np.asarray(x)[:, :n_positions], axis=0)))


# ---- the tasks (run in worker processes) --------------------------------------------------------
def _model(V0: float, k: float):
    from .params import Parameters
    from .system import System

    system = System.load()
    return system, Parameters.defaults(system, V0=V0, k=k)


def _fig_name(kind: str, number: int, V0: float) -> str:
    return f"fig{number}_{kind}_V0-{V0:g}.png"


def task_case(index: int, V0: float, k: float, s: dict, out: str) -> dict:
    """Simulate a paper case from zero, draw its Figs. (phase, Poincare, spectra), and measure
    section, spectra, synchronisation, stick-slip and the equilibrium."""
    from . import plots
    from .equilibria import fixed_points
    from .sections import poincare_section
    from .simulate import simulate
    from .spectra import power_spectrum
    from .sync import stick_slip_statistics, synchronisation

    t0 = time.perf_counter()
    st = Settings(**s)
    system, p = _model(V0, k)
    T, R = st.t_transient, st.t_record
    traj = simulate(system, p, t_end=T + R, h=st.h, record_from=T, record_every=st.record_every, quiet=True)
    t_sim = time.perf_counter() - t0
    npos = system.n_positions
    amp = amplitude(traj.x, npos)
    plane, value, direction = st.section
    sec = poincare_section(traj, plane, value, direction=direction, system=system)
    positions = system.state_names[:npos]
    spectra = {n: power_spectrum(traj, n) for n in positions}
    sync = synchronisation(traj)
    stats = stick_slip_statistics(traj, p)
    fps = fixed_points(system, p)
    fig_phase, fig_sec, fig_psd = FIGURE_NUMBERS.get(index, (0, 0, 0))
    label = f"$V_0$ = {V0:g}, $k$ = {k:g}"
    figs = {}
    name = _fig_name("phase", fig_phase, V0)
    plots.save(plots.phase_portraits(traj, title=f"Phase trajectories, {label}"), Path(out) / name)
    figs["phase"] = name
    name = _fig_name("poincare", fig_sec, V0)
    sec_label = f"{plots.symbol(plane, False)} = {value:g}, {'decreasing' if direction < 0 else 'increasing'}"
    at_rest = amp < AMPLITUDE_TOL  # crossings of round-off-sized wiggles are no Poincare map
    if at_rest:
        sec_label += f"; the orbit is at rest at the fixed point (excursions {amp:.0e})"
    plots.save(plots.poincare_map(sec.points[:0] if at_rest else sec.points, sec.names,
                                  title=f"Poincaré map, {label}", section_label=sec_label,
                                  rest_state=traj.x[-1]), Path(out) / name)
    figs["poincare"] = name
    name = _fig_name("spectra", fig_psd, V0)
    plots.save(plots.power_spectra(spectra, title=f"Power spectra, {label} ({plots._span(traj.t)})"),
               Path(out) / name)
    figs["spectra"] = name
    sec_vals = sec.points[:, system.index("X_I2")] if len(sec) else np.empty(0)
    from .sweep import classify_points, local_maxima

    maxima = local_maxima(traj.t, traj["X_I2"])[1]

    return {
        "V0": V0, "k": k, "x_T": traj.x[0].copy(), "x_end": traj.x[-1].copy(), "amplitude": amp,
        "maxima": maxima, "maxima_class": classify_points(maxima),
        "span": [float(traj.t[0]), float(traj.t[-1])],
        # at rest, crossings and spectral peaks are round-off: report none
        "section": {"plane": plane, "value": value, "direction": direction,
                    "crossings": 0 if at_rest else len(sec),
                    "X_I2_values": "none: at rest" if at_rest else
                    (classify_points(sec_vals) if len(sec) else "no crossings")},
        "spectra": {n: {"peaks": [] if at_rest else [[float(f), float(pw)] for f, pw in sp.peaks[:3]]}
                    for n, sp in spectra.items()},
        "synchronisation": sync.to_dict(), "stick_slip": stats,
        "equilibria": [f.to_dict() for f in fps], "figures": figs,
        "seconds": {"simulate": t_sim, "total": time.perf_counter() - t0},
    }


def task_exponents(V0: float, k: float, x0, t: float, h: float, kind: str):
    """Lyapunov spectrum (``kind="full"``) or transverse exponents from x0 over a span t."""
    from .lyapunov import lyapunov_spectrum, transverse_exponents

    system, p = _model(V0, k)
    t0 = time.perf_counter()
    if kind == "full":
        res = lyapunov_spectrum(system, p, t_transient=0.0, t=t, h=h, x0=np.asarray(x0), quiet=True)
    else:
        res = transverse_exponents(system, p, t_transient=0.0, t=t, h=h, x0=np.asarray(x0), quiet=True)
    res.seconds = time.perf_counter() - t0
    return res


def task_regime(V0: float, k: float, s: dict, perturbation: float) -> dict:
    """The regime of the run from the zero state plus ``perturbation`` on one subsystem-II
    coordinate (0: the paper's protocol): simulate to the end of the record, then the
    Lyapunov exponents from the state at the transient's end -- within the synchronisation
    manifold when the run is exactly synchronous, else the full spectrum."""
    from .lyapunov import lyapunov_spectrum, transverse_exponents
    from .simulate import simulate
    from .sweep import classify_points
    from .sync import synchronisation

    st = Settings(**s)
    t0 = time.perf_counter()
    system, p = _model(V0, k)
    x0 = np.zeros(system.n_states)
    if perturbation:
        x0[system.index(st.perturb_state)] = perturbation
    T, R = st.t_transient, st.t_record
    traj = simulate(system, p, t_end=T + R, h=st.h, x0=x0, record_from=T, record_every=st.record_every,
                    quiet=True)
    amp = amplitude(traj.x, system.n_positions)
    sync = synchronisation(traj)
    from .sweep import local_maxima

    maxima = local_maxima(traj.t, traj["X_I2"])[1]
    extra = {}
    if sync.max == 0.0 and system.groups:
        # exactly synchronous (the symmetric zero start): the motion lives on the manifold; its
        # regime is that of the in-manifold exponents, the transverse ones say whether it is stable
        tr = transverse_exponents(system, p, t_transient=0.0, t=st.t_lyapunov_scan, h=st.h, x0=traj.x[0], quiet=True)
        lyap = tr.tangential
        extra = {"in_manifold": True, "transverse_max": float(tr.exponents[0]),
                 "transverse_stderr": float(tr.stderr[0]),
                 "regime_full_space": regime_of(_union(tr), amp, maxima)}
    else:
        lyap = lyapunov_spectrum(system, p, t_transient=0.0, t=st.t_lyapunov_scan, h=st.h, x0=traj.x[0], quiet=True)
        extra = {"in_manifold": False}
    return {"V0": V0, "k": k, "perturbation": perturbation, "perturb_state": st.perturb_state,
            "amplitude": amp, "regime": regime_of(lyap, amp, maxima), "lyapunov_regime": lyap.regime,
            "maxima_X_I2": classify_points(maxima),
            "exponents": [float(v) for v in lyap.exponents[:6]], "lambda1": float(lyap.exponents[0]),
            "stderr1": float(lyap.stderr[0]), "sync_rms": sync.rms, "sync_max": sync.max,
            **extra, "seconds": time.perf_counter() - t0}


def _verify_cache_path() -> Path | None:
    """A cache file keyed by the derivation's source (verify() is a pure function of it)."""
    import hashlib

    try:
        import derivation
    except Exception:
        return None
    from .paths import cache_dir

    h = hashlib.sha256()
    for f in sorted(Path(derivation.__file__).parent.glob("*.py")):
        h.update(f.name.encode() + b"\0" + f.read_bytes())
    return cache_dir() / "verify" / f"{h.hexdigest()[:24]}.json"


def task_verify(use_cache: bool = True) -> dict:
    """derivation.verify, reduced to what the report needs; {"available": False} without it.
    The result is cached under the hash of the derivation's source files."""
    t0 = time.perf_counter()
    try:
        from derivation.verify import verify
    except Exception as exc:
        return {"available": False, "reason": f"derivation.verify not importable: {type(exc).__name__}: {exc}"}
    cache = _verify_cache_path() if use_cache else None
    if cache is not None and cache.exists():
        try:
            out = json.loads(cache.read_text())
            out["cached"] = True
            out["seconds"] = time.perf_counter() - t0
            return out
        except ValueError:
            pass
    try:
        v = verify()
    except Exception as exc:
        return {"available": False, "reason": f"verify() failed: {type(exc).__name__}: {exc}"}
    keep = ("location", "printed", "derived", "kind", "changes_math", "note")
    findings = [{k: f.get(k) for k in keep} for f in v.get("findings", [])]
    phys = v.get("physical_parameters", {}) or {}
    out = {"available": True, "summary": v.get("summary", {}), "findings": findings,
            "coefficients": [{k: c.get(k) for k in ("name", "verdict", "readings") if k in c}
                             for c in v.get("coefficients", [])],
            "consistency": [{k: c.get(k) for k in ("check", "kind", "ok", "value", "tolerance")}
                            for c in v.get("consistency", [])],
            "physical_parameters": {k: phys.get(k) for k in ("found", "method", "values", "units",
                                                             "max_scaled_residual", "coupling_note")
                                    if k in phys}}
    out = _jsonable(out)
    if cache is not None:
        try:
            cache.parent.mkdir(parents=True, exist_ok=True)
            write_text(cache, json.dumps(out))
        except OSError:
            pass
    out["cached"] = False
    out["seconds"] = time.perf_counter() - t0
    return out


#: span (tau) over which zero-start runs with different k are compared
K_CHECK_SPAN = 100.0


def _swap(system) -> list[int]:
    """For each position of subsystem I the index of its subsystem-II partner (for the packaged
    model's groups; positions only)."""
    partner = {a: b for a, b in (system.groups or [])}
    partner.update({b: a for a, b in (system.groups or [])})
    names = system.state_names[:system.n_positions]
    return [system.index(partner.get(n, n)) for n in names]


# ---- helpers --------------------------------------------------------------------------------------
def _jsonable(o):
    if isinstance(o, dict):
        return {str(k): _jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_jsonable(v) for v in o]
    if isinstance(o, np.ndarray):
        return _jsonable(o.tolist())
    if isinstance(o, (np.bool_,)):
        return bool(o)
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (float, np.floating)):
        v = float(o)
        return v if math.isfinite(v) else None
    if isinstance(o, complex):
        return [o.real, o.imag]
    return o


def _equilibrium_entry(equilibria: list[dict]) -> dict | None:
    if not equilibria:
        return None
    e = equilibria[0]
    sym = e.get("symmetric_eigenvalues")
    anti = e.get("antisymmetric_eigenvalues")
    return {"point": e["state"], "stable": e["stable"], "max_real_part": e["max_real_part"],
            "stable_in_phase": None if sym is None else bool(max(r for r, _ in sym) < 0),
            "max_real_part_in_phase": None if sym is None else max(r for r, _ in sym),
            "stable_transverse": None if anti is None else bool(max(r for r, _ in anti) < 0),
            "max_real_part_transverse": None if anti is None else max(r for r, _ in anti),
            "normal_forces": e.get("normal_forces"), "contact": e.get("contact"),
            "count": len(equilibria)}


def _n_significant(ex, stderr, tol: float = 1e-3) -> int:
    """Exponents above max(tol, 3 standard errors)."""
    ex = np.asarray(ex, float)
    se = np.nan_to_num(np.asarray(stderr, float), nan=0.0)
    return int(np.count_nonzero(ex > np.maximum(tol, 3 * se)))


def _evidence(case: dict) -> str:
    span = case["span"]
    sp = f"over tau in [{span[0]:,.0f}, {span[1]:,.0f}] from the paper's zero initial state"
    ex, se = case["exponents"], case["exponent_stderr"]
    claim = case["claimed_regime"]
    if case["regime"] == "fixed point":
        eq = case.get("equilibrium") or {}
        extra = ""
        if eq.get("max_real_part_in_phase") is not None:
            extra = (f"; the equilibrium is {'stable' if eq['stable_in_phase'] else 'unstable'} within the "
                     f"synchronisation manifold (in-phase eigenvalues max Re {eq['max_real_part_in_phase']:+.1e}) "
                     f"and transversally {'stable' if eq['stable_transverse'] else 'unstable'} "
                     f"(max Re {eq['max_real_part_transverse']:+.1e})")
        return (f"The motion comes to rest at the equilibrium, a fixed point, {sp} (largest excursion of a position "
                f"{case['amplitude']:.1e}){extra}, whereas the paper claims {claim} motion.")
    if case.get("in_manifold_exponents") is not None:
        ex, se, ky = case["in_manifold_exponents"], case["in_manifold_stderr"], case["in_manifold_kaplan_yorke"]
        which = "in-manifold (synchronous) Lyapunov exponent"
    else:
        ky, which = case["kaplan_yorke"], "Lyapunov exponent"
    n = _n_significant(ex, se)
    return (f"{sp[0].upper() + sp[1:]} the largest {which} is {ex[0]:+.4f} ± {se[0]:.4f}, and "
            f"{n} of these exponents {'lies' if n == 1 else 'lie'} more than 3 standard errors (and 0.001) above "
            f"zero (Kaplan-Yorke dimension "
            f"{ky:.1f}): {case['regime']} motion, where the paper claims {claim} motion.")


# ---- the run ----------------------------------------------------------------------------------------
def reproduce(out: str | Path = "results", quick: bool = False, workers: int | None = None,
              executor: cf.Executor | None = None, quiet: bool | None = None,
              settings: Settings | None = None) -> dict:
    """Run everything and write figures, ``summary.json`` and ``report.md`` into ``out``;
    returns the summary."""
    from . import plots
    from .equilibria import continuation, fixed_points
    from .params import Parameters
    from .simulate import simulate
    from .system import System

    t_start = time.perf_counter()
    st = settings or (QUICK if quick else FULL)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    sd = st.to_dict()
    claims = paper_cases()
    from . import equilibria, lyapunov, sections, spectra, sync  # noqa: F401  loaded before the workers fork
    own = executor is None
    n_workers = workers or min(2, os.cpu_count() or 1)
    if own:
        executor = cf.ProcessPoolExecutor(max_workers=n_workers)
    system = System.load()
    timeline: dict = {}
    results: dict = {}
    # our own queue, so that work unlocked by a finished case (its exponents) goes first:
    # (priority, -expected seconds, order, tag, fn, args); at most n_workers + 1 in flight
    queue: list = []
    order = [0]

    def push(priority, cost, tag, fn, *args):
        order[0] += 1
        heapq.heappush(queue, (priority, -cost, order[0], tag, fn, args))

    T = st.t_transient + st.t_record
    for i, V0 in enumerate(st.cases):
        push(0, T, ("case", i), task_case, i, V0, st.k, sd, str(out))
    push(2, 1500.0, ("verify",), task_verify)
    for i, V0 in enumerate(st.cases):
        for k in st.k_values:
            push(3, T + 4 * st.t_lyapunov_scan, ("perturbed", i, k), task_regime, V0, k, sd, st.perturbation)
    for V0 in st.probes:
        push(3, T + 4 * st.t_lyapunov_scan, ("probe", V0), task_regime, V0, st.k, sd, 0.0)
    n_tasks = len(queue) + len(st.cases) * (1 + len(st.k_values))
    bar = progress(n_tasks, quiet, 1, "task", "reproduce")
    running: dict = {}

    def fill():
        while queue and len(running) < n_workers + 1:
            _, _, _, tag, fn, args = heapq.heappop(queue)
            running[executor.submit(fn, *args)] = tag

    try:
        fill()
        # in the meantime, here: the equilibrium branch and the k-independence of the zero start
        a, b, n = st.continuation
        cont = continuation(system, Parameters.defaults(system, k=st.k), "V0", start=a, stop=b, n=int(n))
        plots.save(plots.equilibrium_stability(cont, cases=st.cases), out / "fig_equilibria.png")
        kk = sorted({*st.k_values, st.k})
        same = [simulate(system, Parameters.defaults(system, V0=st.cases[0], k=k_), t_end=K_CHECK_SPAN,
                         record_every=100, quiet=True).x for k_ in kk]
        k_check = {"span": K_CHECK_SPAN, "k_values": kk,
                   "max_difference": float(max(np.max(np.abs(same[0] - x)) for x in same)),
                   "sync_error": float(max(np.max(np.abs(x[:, :system.n_positions] - x[:, _swap(system)]))
                                           for x in same))}
        equilibria_k = {(i, k): _equilibrium_entry([f.to_dict() for f in fixed_points(
            system, Parameters.defaults(system, V0=V0, k=k))]) for i, V0 in enumerate(st.cases) for k in kk}
        timeline["main: continuation, k check, equilibria"] = round(time.perf_counter() - t_start, 2)
        while running:
            done, _ = cf.wait(list(running), return_when=cf.FIRST_COMPLETED)
            for f in done:
                tag = running.pop(f)
                results[tag] = f.result()
                timeline[str(tag)] = round(time.perf_counter() - t_start, 2)
                if os.environ.get("STICKSLIP_TIMELINE"):
                    print(f"[{timeline[str(tag)]:7.2f} s] {tag}", file=sys.stderr)
                if bar is not None:
                    bar.update(1)
                if tag[0] == "case":
                    i = tag[1]
                    x_T, V0 = results[tag]["x_T"], st.cases[i]
                    push(1, 4 * st.t_lyapunov, ("lyapunov", i), task_exponents, V0, st.k, x_T,
                         st.t_lyapunov, st.h, "full")
                    push(1, 4 * st.t_lyapunov, ("transverse", i, st.k), task_exponents, V0, st.k, x_T,
                         st.t_lyapunov, st.h, "transverse")
                    for k in st.k_values:
                        if k != st.k:
                            push(1, 4 * st.t_lyapunov_scan, ("transverse", i, k), task_exponents, V0, k, x_T,
                                 st.t_lyapunov_scan, st.h, "transverse")
            fill()
        if bar is not None:
            bar.close()
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)

    # ---- figures from the exponents
    lyap_results = {f"$V_0$ = {V0:g}": results[("lyapunov", i)] for i, V0 in enumerate(st.cases)}
    plots.save(plots.lyapunov_running(lyap_results, offset=st.t_transient, title=f"Lyapunov spectra (k = {st.k:g}; "
                                      f"averaged over tau in [{st.t_transient:,.0f}, "
                                      f"{st.t_transient + st.t_lyapunov:,.0f}])"),
               out / "fig_lyapunov.png")
    tv = {f"$V_0$ = {V0:g}": [float(results[("transverse", i, k)].exponents[0]) for k in st.k_values]
          for i, V0 in enumerate(st.cases)}
    tv_err = {f"$V_0$ = {V0:g}": [float(np.nan_to_num(results[("transverse", i, k)].stderr[0])) for k in st.k_values]
              for i, V0 in enumerate(st.cases)}
    tv_exact = {f"$V_0$ = {V0:g}": ([equilibria_k[(i, k)]["max_real_part_transverse"] for k in st.k_values]
                                   if results[("case", i)]["amplitude"] < AMPLITUDE_TOL
                                   and all(equilibria_k.get((i, k)) for k in st.k_values) else None)
                for i, V0 in enumerate(st.cases)}
    plots.save(plots.transverse_vs_k(list(st.k_values), tv, errors=tv_err, exact=tv_exact),
               out / "fig_transverse_vs_k.png")

    # ---- summary
    verify_summary = results[("verify",)]
    cases = []
    for i, V0 in enumerate(st.cases):
        c = results[("case", i)]
        ly = results[("lyapunov", i)]
        tr = results[("transverse", i, st.k)]
        amp = c["amplitude"]
        claim = claims.get(V0, claims.get(round(V0, 6), "no claim"))
        eq = _equilibrium_entry(c["equilibria"])
        sync_state, basis = sync_stability(tr, amp, eq)
        entry = {
            "V0": V0, "k": st.k, "claim": claim, "claimed_regime": claimed_regime(claim),
            # the zero start stays exactly on the synchronisation manifold: the regime of the motion
            # is that of the in-manifold exponents; the full-space one also counts the transverse
            # exponents (an unstable-but-followed synchronous orbit has positive ones)
            "regime": regime_of(tr.tangential if tr.tangential else ly, amp, c["maxima"]),
            "regime_full_space": regime_of(ly, amp, c["maxima"]),
            "maxima_X_I2": c["maxima_class"],
            "lyapunov_regime": ly.regime,
            "in_manifold_exponents": tr.tangential.exponents if tr.tangential else None,
            "in_manifold_stderr": tr.tangential.stderr if tr.tangential else None,
            "in_manifold_kaplan_yorke": tr.tangential.kaplan_yorke if tr.tangential else None,
            "exponents": ly.exponents, "exponent_stderr": ly.stderr, "kaplan_yorke": ly.kaplan_yorke,
            "transverse_exponents": tr.exponents, "transverse_stderr": tr.stderr,
            "synchronisation": sync_state, "synchronisation_basis": basis,
            "synchronisation_stable": {"stable": True, "unstable": False}.get(sync_state),
            "synchronisation_error": {"rms": c["synchronisation"]["rms"], "max": c["synchronisation"]["max"],
                                      "phase_locking": c["synchronisation"]["phase_locking"]},
            "amplitude": amp, "span": c["span"],
            "equilibrium": eq,
            "section": c["section"], "spectral_peaks": c["spectra"], "stick_slip": c["stick_slip"],
            "coupling_scan": [_scan_entry(results, i, k, st, equilibria_k) for k in st.k_values],
            "figures": c["figures"],
        }
        entry["verdict"] = verdict(entry["claimed_regime"], entry["regime"])
        entry["evidence"] = _evidence(entry)
        entry["claim_matched_by_perturbed_start"] = [
            e["k"] for e in entry["coupling_scan"]
            if verdict(entry["claimed_regime"], e["perturbed_regime"]) == "reproduced"]
        cases.append(entry)
    probes = [results[("probe", V0)] for V0 in st.probes]
    summary = {
        "paper": "Dynamics of two coupled 4-DOF mechanical linear sliding systems with dry friction",
        "version": __version__, "generated_hash": system.generated_hash, "quick": st.quick,
        "settings": sd, "parameters": Parameters.defaults(system, k=st.k).to_dict(),
        "coupling": {"k": st.k, "note": "The paper gives no value for the coupling k (eq. 39); "
                     f"{st.k:g} is ours", "zero_start_check": k_check,
                     "k_values": list(st.k_values)},
        "cases": cases, "probes": probes,
        "bifurcations": cont.bifurcations, "continuation_stopped": cont.stopped,
        "verify": verify_summary,
        "figures": {"equilibria": "fig_equilibria.png", "lyapunov": "fig_lyapunov.png",
                    "transverse_vs_k": "fig_transverse_vs_k.png"},
    }
    summary["claims"] = claim_comparison(summary)
    summary["seconds"] = time.perf_counter() - t_start
    summary["timeline"] = timeline
    write_text(out / "summary.json", json.dumps(_jsonable(summary), indent=1))
    write_text(out / "report.md", report_markdown(_jsonable(summary)))
    return _jsonable(summary)


def regime_of(res, amp: float, section=None) -> str:
    """The regime from Lyapunov exponents (``res.exponents``, ``res.stderr``) and, optionally,
    the section values (or local maxima) of one state over the same motion.

    At rest (amplitude < AMPLITUDE_TOL) -> fixed point.  Exponents more than max(1e-3, 3
    standard errors) above zero are positive: two or more -> hyperchaotic, one -> chaotic.
    Without a positive one, finite-time exponents cannot tell a weakly attracting periodic orbit
    from a torus, so the section decides when given: a few values visited again and again ->
    periodic, a continuum -> quasi-periodic; without it the signs decide (lyapunov.classify)."""
    from .lyapunov import classify
    from .sweep import classify_points

    if amp < AMPLITUDE_TOL:
        return "fixed point"
    se = np.nan_to_num(np.asarray(res.stderr, float), nan=0.0)
    n = _n_significant(res.exponents, se)
    if n >= 2:
        return "hyperchaotic"
    if n == 1:
        return "chaotic"
    if section is not None and np.size(section) >= 2:
        return "periodic" if classify_points(np.asarray(section, float)).startswith("period-") else "quasi-periodic"
    return classify(res.exponents, stderr=se)


class _Exponents:
    def __init__(self, exponents, stderr):
        self.exponents, self.stderr = exponents, stderr


def _union(tr, tangential=None) -> _Exponents:
    """The full spectrum along a synchronous orbit: the in-manifold and the transverse exponents
    (the Jacobian splits into the two blocks there).  ``tangential``: in-manifold exponents to use
    instead of ``tr``'s own (they do not depend on k, so the longest run's serve every k)."""
    tangential = tangential or tr.tangential
    ex = np.concatenate([tr.exponents, tangential.exponents])
    se = np.concatenate([tr.stderr, tangential.stderr])
    o = np.argsort(-ex)
    return _Exponents(ex[o], se[o])


def sync_stability(tr, amp: float, eq: dict | None, tol: float = 1e-3) -> tuple[str, str]:
    """("stable" | "unstable" | "undecided", basis) of the synchronous motion.  At rest the
    exact answer is the sign of the equilibrium's largest transverse eigenvalue; otherwise the
    largest transverse exponent against max(tol, 3 standard errors)."""
    if amp < AMPLITUDE_TOL and eq and eq.get("max_real_part_transverse") is not None:
        re = eq["max_real_part_transverse"]
        return ("stable" if re < 0 else "unstable"), f"equilibrium's transverse eigenvalues (max Re {re:+.2e})"
    lam = float(np.max(tr.exponents))
    se = float(np.nan_to_num(tr.stderr[0], nan=0.0))
    thr = max(tol, 3 * se)
    state = "stable" if lam < -thr else ("unstable" if lam > thr else "undecided")
    return state, f"largest transverse exponent {lam:+.2e} ± {se:.1e}"


def _scan_entry(results, i, k, st, equilibria_k) -> dict:
    """For one k: transverse exponents of the zero-start (synchronous) orbit, its regime in the
    full phase space (on the manifold the spectrum is the union of the in-manifold and the
    transverse exponents), and the regime of a slightly asymmetric start."""
    tr = results[("transverse", i, k)]
    pr = results[("perturbed", i, k)]
    amp, mx = results[("case", i)]["amplitude"], results[("case", i)]["maxima"]
    main = results[("transverse", i, st.k)].tangential  # the in-manifold motion is the same for every k
    if k == st.k:  # the case's own full spectrum (a longer run)
        zero = regime_of(results[("lyapunov", i)], amp, mx)
    elif tr.tangential is not None:
        zero = regime_of(_union(tr, main), amp, mx)
    else:
        zero = regime_of(tr, amp, mx)
    eq = equilibria_k.get((i, k))
    sync_state, basis = sync_stability(tr, amp, eq)
    return {"k": k, "zero_start_regime_full_space": zero,
            "zero_start_regime_in_manifold": regime_of(main, amp, mx) if main else None,
            "transverse_max": float(np.max(tr.exponents)), "transverse_stderr": float(tr.stderr[0]),
            "equilibrium_transverse_max_real": eq.get("max_real_part_transverse") if eq else None,
            "synchronisation": sync_state, "synchronisation_basis": basis,
            "synchronisation_stable": {"stable": True, "unstable": False}.get(sync_state),
            "perturbed_regime": pr["regime"], "perturbed_lambda1": pr["lambda1"],
            "perturbed_sync_rms": pr["sync_rms"], "perturbed_amplitude": pr["amplitude"]}


# ---- the comparison with each claim ---------------------------------------------------------------
def claim_comparison(summary: dict) -> list[dict]:
    """One computed statement per claim of the paper (abstract and conclusions)."""
    cases = summary["cases"]
    runs = [(f"V0 = {c['V0']:g} (paper case, zero start)", c["regime"]) for c in cases]
    runs += [(f"V0 = {p['V0']:g} (probe, zero start)", p["regime"]) for p in summary["probes"]]
    for c in cases:
        runs += [(f"V0 = {c['V0']:g}, k = {s['k']:g}, perturbed start", s["perturbed_regime"])
                 for s in c["coupling_scan"]]

    def where(*regimes):
        return [name for name, r in runs if r in regimes]

    out = []
    for claim, regimes in (("chaos", ("chaotic", "hyperchaotic")), ("periodicity", ("periodic",)),
                           ("quasi-periodicity", ("quasi-periodic",)), ("hyperchaos", ("hyperchaotic",))):
        found = where(*regimes)
        out.append({"claim": claim, "found": bool(found), "where": found,
                    "statement": ("found at " + "; ".join(found)) if found else
                    f"not found in any run made here ({len(runs)} runs)"})
    eq_rest = [f"V0 = {c['V0']:g}" for c in cases if c["regime"] == "fixed point"]
    stable_ranges = _stable_ranges(summary)
    out.append({"claim": "fixed points", "found": bool(eq_rest) or bool(stable_ranges), "where": eq_rest,
                "statement": "one equilibrium at every V0 on the branch; "
                + ("in-phase stable for V0 in " + ", ".join(f"[{a:g}, {b:g}]" for a, b in stable_ranges)
                   if stable_ranges else "never in-phase stable")
                + (f"; the paper-protocol run comes to rest at {', '.join(eq_rest)}" if eq_rest else "")})
    sync_parts = []
    for c in cases:
        scan = c["coupling_scan"]
        by = {state: [e["k"] for e in scan if e["synchronisation"] == state]
              for state in ("stable", "unstable", "undecided")}
        desc = "; ".join(f"{state} for k in {ks}" for state, ks in by.items() if ks)
        rms = ", ".join(f"{e['perturbed_sync_rms']:.1e}" for e in scan)
        basis = "equilibrium's eigenvalues" if scan[0]["synchronisation_basis"].startswith("equilibrium") \
            else "transverse Lyapunov exponents"
        sync_parts.append(f"V0 = {c['V0']:g}: the zero start stays exactly synchronous (error "
                          f"{c['synchronisation_error']['rms']:.1e}, by symmetry); the synchronous motion is "
                          f"transversally {desc} (from the {basis}); a perturbation of "
                          f"{summary['settings']['perturbation']:g} grows to a synchronisation error (rms) of "
                          f"{rms} at k = {[e['k'] for e in scan]}")
    out.append({"claim": "synchronisation", "found": True, "where": [], "statement": "; ".join(sync_parts)})
    return out


def _stable_ranges(summary: dict) -> list[list[float]]:
    """V0 intervals where the in-phase block is stable, from the bifurcation list."""
    bifs = [b for b in summary["bifurcations"] if b.get("subspace") in ("symmetric", None)]
    a, b, _ = summary["settings"]["continuation"]
    edges = [a] + sorted(x["V0"] for x in bifs) + [b]
    ranges = []
    after = {round(x["V0"], 12): x.get("unstable_after", 1) for x in bifs}
    before0 = bifs[0].get("unstable_before", 1) if bifs else None
    for lo, hi in zip(edges, edges[1:]):
        n_unstable = before0 if lo == a else after.get(round(lo, 12), 1)
        if n_unstable == 0:
            ranges.append([round(lo, 5), round(hi, 5)])
    return ranges


# ---- report.md ------------------------------------------------------------------------------------
def _fmt_ex(ex, n=6) -> str:
    return ", ".join(f"{v:+.4f}" for v in list(ex)[:n]) + (", ..." if len(ex) > n else "")


def report_markdown(s: dict) -> str:
    st = s["settings"]
    kc = s["coupling"]["zero_start_check"]
    L = ["# Reproduction of the coupled stick-slip paper", ""]
    L.append(f"*{s['paper']}* — generated by `stickslip reproduce{' --quick' if s['quick'] else ''}` "
             f"(stickslip {s['version']}, model hash `{s['generated_hash'][:12]}`), in {s['seconds']:.0f} s.")
    L.append("")
    if s["quick"]:
        L += ["> **Quick run**: spans are shortened (transient {:,.0f}, record {:,.0f}); the paper's are "
              "10,000 and 2,000. Verdicts of a quick run are indicative only.".format(st["t_transient"], st["t_record"]), ""]
    L += ["## Set-up", "",
          f"RK4 with h = {st['h']}, zero initial state, transient to tau = {st['t_transient']:,.0f}, "
          f"record tau in [{st['t_transient']:,.0f}, {st['t_transient'] + st['t_record']:,.0f}] "
          f"(every {st['record_every']} steps), section-4 parameters of the paper.",
          f"Lyapunov exponents: Benettin/QR over {st['t_lyapunov']:,.0f} time units from the state at "
          f"tau = {st['t_transient']:,.0f}. Regime: a run whose positions vary less than {AMPLITUDE_TOL:g} over "
          "the record is at rest (fixed point) whatever its finite-time exponents; otherwise exponents more than "
          "max(0.001, 3 standard errors) above zero are positive (two or more: hyperchaotic, one: chaotic); "
          "without a positive one the local maxima of X_I2 decide (a few values repeated: periodic, a "
          "continuum: quasi-periodic). The zero start stays exactly synchronous, so its motion is classified "
          "by the exponents within the synchronisation manifold; the transverse ones decide whether that "
          "synchronous motion is stable.", "",
          f"**Coupling.** {s['coupling']['note']}. From the paper's zero initial state the two identical "
          "subsystems stay exactly equal (phi_I = phi_II), so the coupling term k (phi_I - phi_II) vanishes: "
          "mathematically the trajectory does not depend on k. "
          + (f"Numerically too: zero-start runs with k in {kc['k_values']} over tau <= {kc['span']:g} are "
             "bit-identical (the generated code forms the difference phi_I - phi_II first, exactly 0 here). "
             if kc["max_difference"] == 0 and kc["sync_error"] == 0 else
             f"Numerically, zero-start runs with k in {kc['k_values']} over tau <= {kc['span']:g} differ by at "
             f"most {kc['max_difference']:.1e} (while I and II stay equal to {kc['sync_error']:.1e}): k enters "
             "only through rounding, which a chaotic orbit amplifies without changing its statistics. ")
          + "What depends on k is whether the synchronous motion is stable to asymmetric perturbations "
          "(transverse exponents) and what a slightly asymmetric start does — see *Coupling* below.", ""]
    L += ["## Verdicts", "", "| case | paper's claim | measured | verdict |", "|---|---|---|---|"]
    for c in s["cases"]:
        L.append(f"| V0 = {c['V0']:g}, k = {c['k']:g} | {c['claim']} | {c['regime']} | **{c['verdict']}** |")
    L.append("")
    for c in s["cases"]:
        L.append(f"- V0 = {c['V0']:g}: {c['evidence']}")
        if c["verdict"] != "reproduced" and c["claim_matched_by_perturbed_start"]:
            L.append(f"  The claimed {c['claimed_regime']} motion does appear when the symmetry is broken: from the "
                     f"zero state with {st['perturb_state']} = {st['perturbation']:g} at k = "
                     f"{c['claim_matched_by_perturbed_start']} (see *Coupling*).")
    L.append("")
    for c in s["cases"]:
        f = c["figures"]
        L += [f"## Case V0 = {c['V0']:g}", ""]
        L.append(f"Measured regime of the motion: **{c['regime']}** (the zero start stays on the synchronisation "
                 f"manifold; counting the transverse directions too: {c['regime_full_space']}). "
                 f"Largest excursion of a position over the record: {c['amplitude']:.3g}.")
        L.append("")
        if c.get("in_manifold_exponents") is not None:
            L.append(f"In-manifold exponents: {_fmt_ex(c['in_manifold_exponents'])} (standard errors "
                     f"{_fmt_ex(c['in_manifold_stderr'], 3)}).")
        L.append(f"Full Lyapunov spectrum: {_fmt_ex(c['exponents'])} (standard errors "
                 f"{_fmt_ex(c['exponent_stderr'], 3)}); Kaplan-Yorke dimension {c['kaplan_yorke']:.2f}.")
        L.append(f"Transverse exponents: {_fmt_ex(c['transverse_exponents'], 4)} -> synchronisation "
                 f"{c['synchronisation']} at k = {c['k']:g} (from the {c['synchronisation_basis']}); "
                 f"synchronisation error of the zero-start run (rms) {c['synchronisation_error']['rms']:.2e}.")
        eq = c.get("equilibrium")
        if eq:
            L.append(f"Equilibrium: X_I2 = {eq['point']['X_I2']:.5f}, "
                     f"{'stable' if eq['stable'] else 'unstable'} (max Re eigenvalue {eq['max_real_part']:+.2e}; "
                     f"in-phase block {eq['max_real_part_in_phase']:+.2e}, transverse block "
                     f"{eq['max_real_part_transverse']:+.2e}).")
        sec = c["section"]
        L.append(f"Poincaré section {sec['plane']} = {sec['value']:g} ({'decreasing' if sec['direction'] < 0 else 'increasing'}; "
                 f"our choice, the paper does not say): {sec['crossings']} crossings, X_I2 at the crossings: "
                 f"{sec['X_I2_values']}.")
        pk = c["spectral_peaks"].get("X_I2", {}).get("peaks", [])
        if pk:
            L.append("Strongest spectral peaks of X_I2 at f = " + ", ".join(f"{p[0]:.4f}" for p in pk) + " per unit tau.")
        else:
            L.append("No spectral peaks: the orbit is at rest (the spectra show round-off, ~1e-22).")
        ss = c["stick_slip"]["subsystems"].get("I", {})
        if ss:
            L.append(f"Stick-slip (subsystem I): stuck {100 * ss['stuck_fraction']:.1f} % of the time, "
                     f"{ss['stick']['count']} stick phases, contact lost {100 * ss['contact_loss_fraction']:.1f} % of the time.")
        L.append("")
        for key, cap in (("phase", "Phase trajectories"), ("poincare", "Poincaré map"), ("spectra", "Power spectra")):
            L += [f"![{cap}, V0 = {c['V0']:g}]({f[key]})", ""]
    L += ["## Equilibria and stability along V0", "", "![Equilibria](fig_equilibria.png)", ""]
    if s["bifurcations"]:
        L += ["| type | V0 | frequency [1/tau] | subspace | unstable eigenvalues before -> after |",
              "|---|---|---|---|---|"]
        degenerate = False
        for b in s["bifurcations"]:
            n_cross = abs((b.get("unstable_before") or 0) - (b.get("unstable_after") or 0))
            degenerate |= n_cross > 2
            L.append(f"| {b['type']}{' (degenerate)' if n_cross > 2 else ''} | {b['V0']:.5f} | "
                     f"{b.get('frequency', 0):.4f} | {b.get('subspace')} | "
                     f"{b.get('unstable_before')} -> {b.get('unstable_after')} |")
        L.append("")
        if degenerate:
            p = s.get("parameters", {})
            v_flat = math.sqrt(p["alpha"] / (3 * p["beta"])) if p.get("alpha") and p.get("beta") else None
            L += ["*Degenerate* marks crossings of more than one complex pair at once: not a generic Hopf "
                  "bifurcation. " + (f"At V0 = sqrt(alpha / (3 beta)) = {v_flat:.5f} the friction slope "
                                     "-alpha + 3 beta V0^2 vanishes, and the model has no other damping, so every "
                                     "pair reaches the imaginary axis together." if v_flat else ""), ""]
    if s.get("continuation_stopped"):
        L += [f"The branch stopped early: {s['continuation_stopped']}.", ""]
    L += ["## Lyapunov spectra", "", "![Lyapunov](fig_lyapunov.png)", ""]
    L += ["## Coupling", "", "![Transverse exponents against k](fig_transverse_vs_k.png)", "",
          f"Perturbed start: zero state with {st['perturb_state']} = {st['perturbation']:g} (one subsystem only).", "",
          "| case | k | zero start: regime (full space) | largest transverse exponent | synchronisation | "
          "perturbed start: regime | λ1 | sync error (rms) |",
          "|---|---|---|---|---|---|---|---|"]
    for c in s["cases"]:
        for e in c["coupling_scan"]:
            L.append(f"| V0 = {c['V0']:g} | {e['k']:g} | {e['zero_start_regime_full_space']} | "
                     f"{e['transverse_max']:+.5f} ± {e['transverse_stderr']:.5f} | "
                     f"{e['synchronisation']} ({e['synchronisation_basis']}) | {e['perturbed_regime']} | "
                     f"{e['perturbed_lambda1']:+.4f} | {e['perturbed_sync_rms']:.2e} |")
    L.append("")
    for c in s["cases"]:
        scan = c["coupling_scan"]
        regs = sorted({e["perturbed_regime"] for e in scan})
        zero = sorted({e["zero_start_regime_full_space"] for e in scan})
        stab = sorted({e["synchronisation"] for e in scan})
        L.append(f"- V0 = {c['V0']:g}: zero start — the motion itself ({c['regime']}, within the synchronisation "
                 f"manifold) does not depend on k; its classification in the full phase space, which counts the "
                 f"transverse exponents, is {' / '.join(zero)} "
                 f"({'depends on k' if len(zero) > 1 else 'the same for every k tried'}); synchronisation is "
                 f"{' / '.join(stab)} ({'depends on k' if len(stab) > 1 else 'for every k tried'}). "
                 f"Perturbed start: {' / '.join(regs)} — the answer "
                 f"{'**depends** on k' if len(regs) > 1 else 'is the same for every k tried'}.")
    L.append("")
    if s["probes"]:
        L += ["## Probe belt speeds", "",
              f"Zero start, k = {s['coupling']['k']:g}; exponents over {st['t_lyapunov_scan']:,.0f} time units.", "",
              "| V0 | regime of the motion | largest in-manifold exponent | largest transverse exponent | "
              "counting transverse directions |", "|---|---|---|---|---|"]
        for p in s["probes"]:
            tr = (f"{p['transverse_max']:+.4f} ± {p['transverse_stderr']:.4f}" if p.get("in_manifold") else "—")
            L.append(f"| {p['V0']:g} | {p['regime']} | {p['lambda1']:+.4f} ± {p['stderr1']:.4f} | {tr} | "
                     f"{p.get('regime_full_space', '—')} |")
        L.append("")
    L += ["## The paper's claims, one by one", ""]
    for c in s["claims"]:
        L.append(f"- **{c['claim']}** — {c['statement']}.")
    L.append("")
    L += ["## Errata found by `stickslip verify`", ""]
    v = s["verify"]
    if not v.get("available"):
        L += [f"The verify summary is unavailable: {v.get('reason')}.", ""]
    else:
        sm = v["summary"]
        L.append(f"{sm.get('findings')} findings ({', '.join(f'{n} {k}' for k, n in sorted(sm.get('findings_by_kind', {}).items()))}); "
                 f"{sm.get('findings_changing_math')} change the mathematics as printed. Coefficients of eqs. 10-29: "
                 + ", ".join(f"{n} {k}" for k, n in sorted(sm.get("coefficient_verdicts", {}).items()))
                 + f". Section-4 numbers consistent with the definitions: {sm.get('consistency_ok')}; "
                 f"physical parameter set reproducing section 4 found: {sm.get('physical_parameters_found')}.")
        L += ["", "Findings that change the mathematics:", "", "| where | printed | derived | kind | note |",
              "|---|---|---|---|---|"]
        for f in v["findings"]:
            if f.get("changes_math"):
                note = str(f.get("note") or "").replace("|", "/").replace("\n", " ")
                L.append(f"| {f['location']} | `{_cell(f.get('printed'))}` | `{_cell(f.get('derived'))}` | "
                         f"{f['kind']} | {note[:220]} |")
        others = [f["location"] for f in v["findings"] if not f.get("changes_math")]
        L += ["", f"The other {len(others)} (OCR typos, notation, missing items that a reading of the text "
              "resolves) are listed in `summary.json` under `verify.findings`.", ""]
    return "\n".join(L) + "\n"


def _cell(x) -> str:
    return str(x).replace("|", "/").replace("`", "'")[:80]
