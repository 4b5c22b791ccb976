"""The numbers behind a regime label, gathered from a run, and the window extended until the label
is stable.

:func:`gather` measures one recorded window: the nearest equilibrium and its eigenvalues, the
distance to it and the oscillation envelope as exponential trends, the Poincare section's
recurrence (:func:`stickslip.regimes.section_convergence`), the spectral lines and the
stiffness monitor of the run.  :func:`label_motion` runs, decides with
:func:`stickslip.regimes.decide` and, while the label is unsettled (transient, escaping,
undecided), continues the run window after window (each twice the last) within a budget.
Times are dimensionless tau; rates per unit tau; frequencies in cycles per unit tau.
"""
from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .equilibria import fixed_points
from .errors import ParameterError, StateError
from .lyapunov import lyapunov_spectrum, transverse_exponents
from .regimes import (UNSETTLED, Label, amplitude, decide, evidence_label, exponential_trend,
                      section_convergence, spectral_structure)
from .sections import linear_form, poincare_section
from .runs import simulate
from .spectra import power_spectrum
from .stiffness import StepSizeWarning
from .support import check_number, to_jsonable
from .symmetry import sync_error
from .system import System
from .trajectory import Trajectory

#: the paper's section (the paper does not say which; ours): dX_I2 = 0, decreasing
PAPER_SECTION = ("dX_I2", 0.0, -1, "X_I2")
#: spectral lines weaker than this fraction of the strongest are not used for the line structure
LINE_FLOOR = 1e-3


def nearest_equilibrium(system: System, p, x: np.ndarray, synchronous: bool = False) -> dict | None:
    """The equilibrium nearest to ``x`` with its eigenvalue of largest real part (in-phase block
    for an exactly ``synchronous`` motion, whose transverse directions it never feels) and the
    largest real part of its anti-phase block (``max_real_transverse``, None without one)."""
    nq = system.n_positions or system.n_states
    pts = fixed_points(system, p, guesses=[np.asarray(x, float)[:nq], np.zeros(nq)], n_random=0)
    if not pts:
        return None
    fp = min(pts, key=lambda f: float(np.max(np.abs(f.x - x))))
    ev = fp.in_phase_eigenvalues if synchronous and fp.in_phase_eigenvalues is not None else fp.eigenvalues
    top = ev[int(np.argmax(np.real(ev)))]
    anti = fp.anti_phase_eigenvalues
    return {"x": fp.x, "max_real": float(top.real), "eigenvalue": [float(top.real), float(top.imag)],
            "stable": bool(top.real < 0), "subspace": "in-phase block" if ev is not fp.eigenvalues else None,
            "max_real_transverse": None if anti is None or not anti.size else float(np.max(anti.real))}


def _spectrum(traj: Trajectory, state: str) -> dict:
    sp = power_spectrum(traj, state, n_peaks=8, prominence=1e-4)
    df = float(sp.freq[1] - sp.freq[0]) if sp.freq.size > 1 else 0.0
    top = sp.peaks[0][1] if sp.peaks else 0.0
    lines = [f for f, pw in sp.peaks if pw >= LINE_FLOOR * top]
    return {"state": state, "peaks": [[f, pw] for f, pw in sp.peaks[:5]], "resolution": df,
            **spectral_structure(lines, df)}


def torus_lines(traj: Trajectory, states) -> dict:
    """The line structure (:func:`stickslip.regimes.spectral_structure`) of the spectral lines of
    several ``states`` together (each state's lines above :data:`LINE_FLOOR` of its strongest): two
    frequencies of a torus may live in different states (uncoupled oscillators)."""
    lines, df = [], 0.0
    for state in states:
        sp = power_spectrum(traj, state, n_peaks=8, prominence=1e-4)
        df = max(df, float(sp.freq[1] - sp.freq[0]) if sp.freq.size > 1 else 0.0)
        top = sp.peaks[0][1] if sp.peaks else 0.0
        lines += [f for f, pw in sp.peaks if pw >= LINE_FLOOR * top]
    lines = sorted(lines)
    distinct = [f for i, f in enumerate(lines) if i == 0 or f - lines[i - 1] > 1.5 * df]
    return {"states": list(states), "lines": distinct, "resolution": df, **spectral_structure(distinct, df)}


def _deviation(x: np.ndarray, c: np.ndarray) -> np.ndarray:
    """max_j abs(x[i, j] - c[j]) per sample i: a column at a time into one buffer (the same numbers
    as ``np.max(np.abs(x - c), axis=1)`` without its (samples, n) temporaries)."""
    out = np.abs(x[:, 0] - c[0])
    tmp = np.empty_like(out)
    for j in range(1, x.shape[1]):
        np.abs(np.subtract(x[:, j], c[j], out=tmp), out=tmp)
        np.maximum(out, tmp, out=out)
    return out


def gather(traj: Trajectory, system: System, params, *, section=PAPER_SECTION, synchronous: bool | None = None,
           equilibrium: dict | None | bool = True) -> dict:
    """The evidence of one recorded window (see the module docstring), JSON-ready.

    Parameters
    ----------
    traj : Trajectory
        The window (its ``meta["stiffness"]`` is copied).
    system, params
        The model and its parameters.
    section : (plane state, value, direction, state)
        Poincare section ``plane = value`` crossed in ``direction``; ``state`` for the spectrum.
    synchronous : bool, optional
        The motion is exactly on the synchronisation manifold (default: measured).
    equilibrium : dict, None or True
        The equilibrium (as :func:`nearest_equilibrium` gives); True: computed here.
    """
    p = system.check_parameters(params)
    x = traj.x
    npos = system.n_positions or system.n_states
    if synchronous is None:
        synchronous = bool(system.groups) and float(np.max(sync_error(system.state_names, system.groups, x))) == 0.0
    ev: dict = {"span": [float(traj.t[0]), float(traj.t[-1])], "h": traj.meta.get("h"),
                "stiffness": traj.meta.get("stiffness"), "finite": bool(np.all(np.isfinite(x))),
                "amplitude": amplitude(x, npos), "synchronous": synchronous}
    if not ev["finite"]:
        return ev
    eq = nearest_equilibrium(system, p, x[-1], synchronous) if equilibrium is True else equilibrium
    if eq is not None:
        ev["equilibrium"] = dict(eq)
        ev["distance"] = exponential_trend(traj.t, _deviation(x, np.asarray(eq["x"], float)))
    ev["envelope"] = exponential_trend(traj.t, _deviation(x[:, :npos], x[:, :npos].mean(0)))
    plane, value, direction, state = section
    sec = poincare_section(traj, plane, value, direction=direction, system=system, params=p)
    ev["section"] = section_convergence(sec.t, sec.points)
    ev["spectrum"] = _spectrum(traj, state)
    return to_jsonable(ev)


def default_exponents(system: System, p, h: float, synchronous: bool, n: int = 4) -> Callable:
    """``f(x0, span)`` -> exponents of the motion from x0 over span: in-manifold ones for an
    exactly synchronous motion, else the ``n`` largest of the full spectrum."""
    def f(x0, span):
        if synchronous and system.groups:
            return transverse_exponents(system, p, t_transient=0.0, t_end=span, h=h, x0=x0, quiet=True).tangential
        return lyapunov_spectrum(system, p, n=min(n, system.n_states), t_transient=0.0, t_end=span, h=h, x0=x0,
                                 quiet=True)
    return f


@dataclass
class Motion:
    """The label of a motion, the evidence of its last window, the windows tried ``(t0, t1,
    label text)``, the exponents (if they were needed), the last window's trajectory and ``start``:
    (tau, state) of the first recorded sample."""

    label: Label
    evidence: dict
    windows: list = field(default_factory=list)
    exponents: object = None
    trajectory: Trajectory | None = None
    start: tuple | None = None

    @property
    def span(self) -> list[float]:
        return self.evidence["span"]

    def to_dict(self) -> dict:
        ex = self.exponents
        return to_jsonable({**self.label.to_dict(), "evidence": self.evidence, "windows": self.windows,
                            "exponents": None if ex is None else {"values": ex.exponents, "stderr": ex.stderr}})


def _window_label(traj, system, p, section, exponents, lyapunov_span, orbit):
    ev = gather(traj, system, p, section=section)
    label, ex = evidence_label(ev, orbit), None
    if label is None and exponents is not None:
        ex = exponents(traj.x[0], lyapunov_span or float(traj.t[-1] - traj.t[0]))
        ev["exponents"] = {"values": list(map(float, ex.exponents)), "stderr": list(map(float, ex.stderr)),
                           "span": lyapunov_span}
    return decide(ev, ex, orbit), ev, ex


def label_motion(system: System, params=None, *, t_transient: float, t_end: float, h: float = 1e-3, x0=None,
                 record_every: int = 10, section=PAPER_SECTION, budget: float | None = None,
                 exponents: Callable | None | bool = True, lyapunov_span: float | None = None, orbit=None,
                 traj: Trajectory | None = None, quiet: bool | None = True) -> Motion:
    """Run from ``x0`` to ``t_end``, label the window [t_transient, t_end], and while the label is
    unsettled (transient, escaping, undecided) by the convergence evidence -- not by exponents,
    whose span is fixed -- run on, each window twice the last, until two windows agree or the
    extra time exceeds ``budget`` (tau, default 4 x the first window).

    ``exponents``: True (:func:`default_exponents`), a callable ``f(x0, span)`` or None; they are
    computed only when the invariant objects and the convergence evidence decide nothing, over
    ``lyapunov_span`` (default the window).  ``traj``: the first window, already run.  Returns a
    :class:`Motion` whose evidence states the span used."""
    p = system.check_parameters(params)
    if traj is None:
        traj = simulate(system, p, t_end=t_end, t_transient=t_transient, h=h, x0=x0, record_every=record_every,
                        quiet=quiet)
    window = float(traj.t[-1] - traj.t[0])
    budget = check_number("budget", 4 * window if budget is None else budget, low=0)
    if exponents is True:
        sync = bool(system.groups) and float(np.max(sync_error(system.state_names, system.groups, traj.x))) == 0.0
        exponents = default_exponents(system, p, h, sync)
    start = (float(traj.t[0]), traj.x[0].copy())
    label, ev, ex = _window_label(traj, system, p, section, exponents, lyapunov_span, orbit)
    windows, spent, previous = [[*ev["span"], label.text]], 0.0, None
    while label.regime in UNSETTLED and ex is None and spent + 2 * window <= budget + 1e-9 and not (
            previous is not None and (previous.regime, previous.attractor) == (label.regime, label.attractor)
            and label.regime != "undecided"):
        window *= 2
        t0 = float(traj.t[-1])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", StepSizeWarning)  # recorded in the metadata, flagged in the label
            nxt = simulate(system, p, t_end=window, h=h, x0=traj.x[-1], record_every=record_every, quiet=quiet)
        traj = nxt.shifted(t0, t_transient=t0, t_end=t0 + window)
        spent += window
        previous = label
        label, ev, ex = _window_label(traj, system, p, section, exponents, lyapunov_span, orbit)
        windows.append([*ev["span"], label.text])
    ev["windows"] = len(windows)
    return Motion(label, ev, windows, ex, traj, start)


def default_section(system: System) -> tuple:
    """The paper's section (:data:`PAPER_SECTION`) where the states exist, else the first velocity = 0, downward."""
    names = system.state_names
    if all(n in names for n in PAPER_SECTION[::3]):
        return PAPER_SECTION
    npos = system.n_positions or len(names) // 2
    return (names[npos] if npos < len(names) else names[0], 0.0, -1, names[0])


def check_section(system: System, section) -> tuple:
    """``section`` as (plane, value, direction, spectrum state) -- the plane a state name, a
    {name: coefficient} mapping or a vector (:func:`~stickslip.sections.linear_form`), the
    direction +1, -1 or 0 -- or ParameterError/StateError naming what is wrong; None: the
    :func:`default_section`."""
    if section is None:
        return default_section(system)
    if isinstance(section, (str, bytes)) or not hasattr(section, "__len__") or len(section) != 4:
        raise ParameterError(f"section={section!r:.80} is invalid; allowed: (plane state, value, direction, "
                             f"spectrum state), e.g. {default_section(system)}")
    plane, value, direction, state = section
    linear_form(system.state_names, plane)
    check_number("section value", value)
    if direction not in (-1, 0, 1) or isinstance(direction, bool):
        raise ParameterError(f"section direction={direction!r} is invalid; allowed: +1, -1 or 0")
    if state not in system.state_names:
        raise StateError(f"section spectrum state {state!r} is unknown; allowed: {list(system.state_names)}")
    return tuple(section)


def step_verdict(system: System, params, traj: Trajectory, *, section=None, lyapunov_span: float = 1000.0,
                 z: float = 3.0) -> dict:
    """The verdict check of ``--check-step``: the run of ``traj`` repeated at h/2 (same samples) must
    get the same label (category and attractor) and the same largest exponent within ``z``
    combined standard errors (exponents over ``lyapunov_span`` from the first sample).

    Returns ``{"agree", "z", "h": {...}, "h/2": {...}}``, each with the label, lambda1 ± stderr and
    max h abs(lambda)."""
    m = traj.meta
    p = system.check_parameters(params)
    section = section or default_section(system)
    half = simulate(system, p, t_end=m["t_end"], h=m["h"] / 2, x0=np.array(m["x0"]), t_transient=m["t_transient"],
                    record_every=2 * m["record_every"], quiet=True)
    out: dict = {}
    labels = []
    for key, tr in (("h", traj), ("h/2", half)):
        ev = gather(tr, system, p, section=section)
        ex = default_exponents(system, p, tr.meta["h"], ev["synchronous"])(tr.x[0], lyapunov_span)
        label = decide(ev, ex)
        labels.append(label)
        out[key] = {"h": tr.meta["h"], "label": label.text, "flagged": label.flagged,
                    "lambda1": float(ex.exponents[0]), "stderr1": float(np.nan_to_num(ex.stderr[0])),
                    "max_h_lambda": (tr.meta.get("stiffness") or {}).get("max_h_lambda")}
    a, b = out["h"], out["h/2"]
    out["z"] = float(abs(a["lambda1"] - b["lambda1"]) / max(np.hypot(a["stderr1"], b["stderr1"]), 1e-12))
    out["same_label"] = (labels[0].regime, labels[0].attractor) == (labels[1].regime, labels[1].attractor)
    out["agree"] = bool(out["same_label"] and out["z"] <= z and not labels[0].flagged)
    return out
