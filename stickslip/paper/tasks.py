"""The work of ``stickslip reproduce``, one function per task (they run in worker processes).

Each task loads the packaged model itself and returns plain data (dicts, LyapunovResults), so
any Executor can run it.
"""
from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

import numpy as np

import derivation

from .. import plots
from ..equilibria import fixed_points
from ..lyapunov import lyapunov_spectrum, transverse_exponents
from ..params import Parameters
from ..paths import cache_dir
from ..regimes import AMPLITUDE_TOL, amplitude, classify_points, regime_of, union
from ..sections import local_maxima, poincare_section
from ..runs import simulate
from ..spectra import power_spectrum
from ..support import to_jsonable, write_text
from ..sync import stick_slip_statistics, synchronisation
from ..system import System
from .settings import FIGURE_NUMBERS, Settings


def _model(V0: float, k: float) -> tuple[System, Parameters]:
    system = System.load()
    return system, Parameters.defaults(system, V0=V0, k=k)


def _run(system: System, p: Parameters, st: Settings, x0=None):
    """The paper protocol: from x0 (zeros) to t_end, recording [t_transient, t_end]."""
    return simulate(system, p, t_end=st.t_end, t_transient=st.t_transient, h=st.h, x0=x0,
                    record_every=st.record_every, quiet=True)


def _draw_case(index: int, V0: float, k: float, traj, sec, spectra, at_rest: bool, amp: float,
               st: Settings, out: Path) -> dict:
    """Figs. 2-4 (V0 = 0.002) or 5-7 (V0 = 0.05): phase portraits, Poincare map, spectra."""
    fig_phase, fig_sec, fig_psd = FIGURE_NUMBERS.get(index, (0, 0, 0))
    label = f"$V_0$ = {V0:g}, $k$ = {k:g}"
    plane, value, direction = st.section
    names = {"phase": f"fig{fig_phase}_phase_V0-{V0:g}.png", "poincare": f"fig{fig_sec}_poincare_V0-{V0:g}.png",
             "spectra": f"fig{fig_psd}_spectra_V0-{V0:g}.png"}
    plots.save(plots.phase_portraits(traj, title=f"Phase trajectories, {label}"), out / names["phase"])
    sec_label = f"{plots.symbol(plane, False)} = {value:g}, {'decreasing' if direction < 0 else 'increasing'}"
    if at_rest:
        sec_label += f"; the orbit is at rest at the fixed point (excursions {amp:.0e})"
    plots.save(plots.poincare_map(sec.points[:0] if at_rest else sec.points, sec.names,
                                  title=f"Poincaré map, {label}", section_label=sec_label,
                                  rest_state=traj.x[-1]), out / names["poincare"])
    plots.save(plots.power_spectra(spectra, title=f"Power spectra, {label} ({plots._span(traj.t)})"),
               out / names["spectra"])
    return names


def task_case(index: int, V0: float, k: float, s: dict, out: str) -> dict:
    """Simulate a paper case from zero, draw its figures, and measure section, spectra,
    synchronisation, stick-slip and the equilibrium."""
    t0 = time.perf_counter()
    st = Settings(**s)
    system, p = _model(V0, k)
    traj = _run(system, p, st)
    t_sim = time.perf_counter() - t0
    amp = amplitude(traj.x, system.n_positions)
    at_rest = amp < AMPLITUDE_TOL  # crossings of round-off-sized wiggles are no Poincare map
    plane, value, direction = st.section
    sec = poincare_section(traj, plane, value, direction=direction, system=system)
    spectra = {n: power_spectrum(traj, n) for n in system.state_names[:system.n_positions]}
    figs = _draw_case(index, V0, k, traj, sec, spectra, at_rest, amp, st, Path(out))
    sec_vals = sec.points[:, system.index("X_I2")] if len(sec) else np.empty(0)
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
        "synchronisation": synchronisation(traj).to_dict(), "stick_slip": stick_slip_statistics(traj, p),
        "equilibria": [f.to_dict() for f in fixed_points(system, p)], "figures": figs,
        "seconds": {"simulate": t_sim, "total": time.perf_counter() - t0},
    }


def task_exponents(V0: float, k: float, x0, span: float, h: float, kind: str):
    """Lyapunov spectrum (``kind="full"``) or transverse exponents from x0 over ``span``."""
    system, p = _model(V0, k)
    t0 = time.perf_counter()
    fn = lyapunov_spectrum if kind == "full" else transverse_exponents
    res = fn(system, p, t_transient=0.0, t_end=span, h=h, x0=np.asarray(x0), quiet=True)
    res.seconds = time.perf_counter() - t0
    return res


def task_regime(V0: float, k: float, s: dict, perturbation: float) -> dict:
    """The regime of the run from the zero state plus ``perturbation`` on one subsystem-II
    coordinate (0: the paper's protocol), from the exponents at the transient's end -- within
    the synchronisation manifold when the run is exactly synchronous, else the full spectrum."""
    st = Settings(**s)
    t0 = time.perf_counter()
    system, p = _model(V0, k)
    x0 = {st.perturb_state: perturbation} if perturbation else None
    traj = _run(system, p, st, x0)
    amp = amplitude(traj.x, system.n_positions)
    sync = synchronisation(traj)
    maxima = local_maxima(traj.t, traj["X_I2"])[1]
    opts = dict(t_transient=0.0, t_end=st.lyapunov_span_scan, h=st.h, x0=traj.x[0], quiet=True)
    if sync.max == 0.0 and system.groups:
        # exactly synchronous (the symmetric zero start): the motion lives on the manifold; its
        # regime is that of the in-manifold exponents, the transverse ones say whether it is stable
        tr = transverse_exponents(system, p, **opts)
        lyap = tr.tangential
        extra = {"in_manifold": True, "transverse_max": float(tr.exponents[0]),
                 "transverse_stderr": float(tr.stderr[0]),
                 "regime_full_space": regime_of(union(tr, tr.tangential), amp, maxima)}
    else:
        lyap = lyapunov_spectrum(system, p, **opts)
        extra = {"in_manifold": False}
    return {"V0": V0, "k": k, "perturbation": perturbation, "perturb_state": st.perturb_state,
            "amplitude": amp, "regime": regime_of(lyap, amp, maxima), "lyapunov_regime": lyap.regime,
            "maxima_X_I2": classify_points(maxima), "span": [float(traj.t[0]), float(traj.t[-1])], "h": st.h,
            "exponents": [float(v) for v in lyap.exponents[:6]], "lambda1": float(lyap.exponents[0]),
            "stderr1": float(lyap.stderr[0]), "sync_rms": sync.rms, "sync_max": sync.max,
            **extra, "seconds": time.perf_counter() - t0}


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
        except ValueError:
            out = None  # a damaged cache entry: computed again
    if out is None:
        from derivation.verify import verify  # SymPy: loaded only when the check runs

        out = to_jsonable(_verify_summary(verify()))
        if cache is not None:
            try:
                cache.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
                write_text(cache, json.dumps(out))
            except OSError:
                pass  # no cache: the next run computes it again
        out["cached"] = False
    out["seconds"] = time.perf_counter() - t0
    return out
