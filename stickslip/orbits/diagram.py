"""The complete one-parameter bifurcation diagram: the equilibrium branch, every cycle branch born
at its Hopf points (and at their period doublings), and the orbits at chosen parameter values.

Everything is returned as plain JSON-ready dicts, for the command line and ``stickslip reproduce``.
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..equilibria import continuation
from ..errors import ConvergenceError, ParameterError
from ..params import Parameters
from ..support import check_number
from .branches import _DEFAULTS, CycleBranch, cycles_from_hopf, cycles_from_period_doubling
from .seeds import orbit_from_run
from .shooting import periodic_orbit

DEGENERATE_NOTE = ("{k} eigenvalue pairs cross the imaginary axis at the same value at once (frequencies "
                   "{freqs} per unit tau): a degenerate Hopf point of codimension > 1.  The centre manifold "
                   "is {dim}-dimensional, so the first Lyapunov coefficient of one pair does not decide the "
                   "local dynamics and no single cycle branch is implied; what can be said: the number of "
                   "unstable eigenvalues changes by {change} here (the equilibrium's stability changes), and "
                   "whatever oscillation exists nearby involves several modes.  For the paper model this is "
                   "V0 = sqrt(alpha / (3 beta)), where the slope of the friction law, the model's only "
                   "damping, vanishes.")


#: What ``**options`` of :func:`bifurcation_branches` may hold: cycles_from_hopf's own options and the
#: continuation's (``max_points`` is named).
_HOPF_OPTIONS = ("amplitude", "ds", "tol", "groups", *(k for k in _DEFAULTS if k != "max_points"))


def _hopf_entry(b: dict, param: str) -> dict:
    out = {"type": "hopf", param: b[param], "branch": 0, "eigenvalue": [0.0, b["omega"]], "subspace": b["subspace"],
           "frequency": b["frequency"], "criticality": None, "crossing": b.get("crossing", 2)}
    if b.get("crossing", 2) > 2:
        out["criticality"] = "degenerate"
        out["note"] = DEGENERATE_NOTE.format(k=b["crossing"] // 2, dim=b["crossing"],
                                             freqs=", ".join(f"{f:.4g}" for f in b.get("frequencies", [])),
                                             change=abs(b["unstable_after"] - b["unstable_before"]))
    return out


def _cycle_entries(br: CycleBranch, index: int, param: str) -> list[dict]:
    return [{**b, "branch": index} for b in br.bifurcations]


def _start_cycles(system, params, param, b: dict, entry: dict, bounds, options, branches, objects, bifs,
                  period_doublings: bool, omega: float | None = None) -> None:
    """Follow the cycle branch from one Hopf point (pair ``omega``), appending to the lists."""
    try:
        br = cycles_from_hopf(system, params, param, b[param], bounds=bounds, omega=omega, **options)
    except ConvergenceError as exc:
        entry.setdefault("branches_not_started", []).append(f"omega {omega}: {exc}")
        return
    if omega is None:
        entry.update(criticality=br.start["criticality"], l1=br.start["l1"], branch_side=br.start["branch_side"],
                     consistent=br.start["consistent"], **{param: br.start["value"]})
    branches.append(br.to_dict())
    objects[len(branches) - 1] = br
    entry.setdefault("cycle_branches", []).append(len(branches) - 1)
    bifs += _cycle_entries(br, len(branches) - 1, param)
    if not period_doublings:
        return
    for i, cb in enumerate(br.bifurcations):
        if cb["type"] != "period_doubling":
            continue
        try:
            d = cycles_from_period_doubling(system, params, br, i, bounds=bounds, max_points=options["max_points"])
        except ConvergenceError as exc:
            cb["note"] = f"no doubled branch could be started: {exc}"
            continue
        branches.append(d.to_dict())
        objects[len(branches) - 1] = d
        bifs += _cycle_entries(d, len(branches) - 1, param)


def bifurcation_branches(system, params: Parameters, param: str = "V0", start: float = 0.001,
                         stop: float = 0.08, *, n: int = 51, h: float = 1e-3, n_segments: int = 4,
                         max_points: int = 80, period_doublings: bool = False, degenerate: str | None = None,
                         location_tol: float | None = None, **options) -> dict:
    """Equilibrium branch in ``param`` over [start, stop] (``n`` values, pseudo-arclength past
    folds), the cycle branch born at each simple Hopf point on it (followed within [start, stop]
    by pseudo-arclength, RK4 step ``h`` (tau), ``n_segments`` shooting segments, at most
    ``max_points`` orbits each) and, with ``period_doublings``, the doubled branch at each period
    doubling of those.  A degenerate Hopf point (several pairs at once) is reported with what
    can be said; with ``degenerate`` = "in_phase" (the in-phase block's pairs) or "all", a
    branch is tried from each of its pairs too (Newton from the pair's eigenvector: found
    numerically, not implied by a normal form; for the paper model these branches are long and
    crowded with bifurcations, minutes rather than seconds).  ``location_tol`` (``--tol`` of
    ``stickslip continuation --cycles``): where bifurcations are located, in the parameter on the
    equilibrium branch (``continuation``'s ``tol``, default 1e-6) and on the cycle branches
    (``tol_param``, relative, default 1e-7; ``tol_s`` in arclength at folds, default 1e-9);
    other ``options`` go to :func:`~stickslip.orbits.branches.cycles_from_hopf` (``tol``: the
    shooting residual).

    Returns {"param", "branches": [{"kind": "equilibrium" | "cycle", "points", "bifurcations",
    "stopped", ...}], "bifurcations": [{"type", param, "branch", "multiplier" or "eigenvalue",
    "criticality", "subspace", ...}], "seconds"}; ``"objects"``: {branch index: CycleBranch}
    (not JSON; dropped by :func:`json_ready`)."""
    t0 = time.perf_counter()
    unknown = set(options) - set(_HOPF_OPTIONS)
    if unknown:
        raise ParameterError(f"unknown option(s) {sorted(unknown)}; allowed: {sorted(_HOPF_OPTIONS)} besides the "
                             f"named ones")
    located = {}
    if location_tol is not None:
        location_tol = check_number("location_tol", location_tol, low=0, low_open=True)
        options = {"tol_param": location_tol, "tol_s": location_tol, **options}
        located = {"tol": location_tol}
    eq = continuation(system, params, param, start, stop, n=n, **located)
    branches = [{"kind": "equilibrium", "param": param, "points": eq.branch, "bifurcations": eq.bifurcations,
                 "stopped": eq.stopped}]
    bifs, objects = [], {}
    bounds = tuple(sorted((float(start), float(stop))))
    opts = dict(h=h, n_segments=n_segments, max_points=max_points, **options)
    for b in eq.bifurcations:
        entry = _hopf_entry(b, param) if b["type"] == "hopf" else {**b, "branch": 0}
        bifs.append(entry)
        if b["type"] != "hopf":
            continue
        if entry["criticality"] != "degenerate":
            _start_cycles(system, params, param, b, entry, bounds, opts, branches, objects, bifs, period_doublings)
        elif degenerate == "all" or (degenerate == "in_phase" and b["subspace"] in ("in-phase", None)):
            for f in b.get("frequencies", []):
                _start_cycles(system, params, param, b, entry, bounds, opts, branches, objects, bifs,
                              period_doublings, omega=2 * math.pi * f)
    return {"param": param, "branches": branches, "bifurcations": bifs, "seconds": time.perf_counter() - t0,
            "objects": objects}


def json_ready(result: dict) -> dict:
    """The result without its Python objects."""
    return {k: v for k, v in result.items() if k != "objects"}


def orbit_at(system, params: Parameters, param: str, value: float, branches) -> list[dict]:
    """Every cycle of the continued branches ({index: CycleBranch}, e.g. the ``"objects"`` of
    :func:`bifurcation_branches`, or a list) at ``param = value``: Newton from the branch point
    before each pass over the value (multiple shooting), as PeriodicOrbit.to_dict() plus
    "branch" (its index) and "origin"."""
    out = []
    p = params.replace(**{param: value})
    items = branches.items() if isinstance(branches, dict) else enumerate(branches)
    for k, br in items:
        vals = np.array([q[param] for q in br.points])
        for j in np.flatnonzero(np.diff(np.sign(vals - value)) != 0):  # every pass of the branch over value
            o = br.orbits[j]
            try:
                orb = periodic_orbit(system, p, o.segments, o.period, n_segments=len(o.segments), h=o.h)
            except ConvergenceError:
                continue
            out.append({**orb.to_dict(), "branch": k, "origin": br.origin})
    return out


def _regime(o: dict) -> str:
    mu = o["multipliers"]
    lead = max((complex(*m) for m in mu if abs(complex(*m) - 1) > 1e-6), key=abs, default=0j)
    sync = ("" if o["synchronisation_stable"] is None else
            ", synchronous, " + ("transversally stable" if o["synchronisation_stable"] else "transversally unstable"))
    return (f"periodic: orbit of period {o['period']:.6g} tau, {'stable' if o['stable'] else 'unstable'}{sync}; "
            f"largest non-trivial |multiplier| {abs(lead):.4g}")


def run_orbit(system, params, **kw) -> tuple[dict | None, str | None]:
    """(:func:`orbit_from_run` as a dict, None), or (None, why there is none)."""
    try:
        return orbit_from_run(system, params, **kw).to_dict(), None
    except ConvergenceError as exc:
        return None, str(exc)


def orbit_entry(param: str, value: float, from_run: dict | None, note: str | None, on_branches: list) -> dict:
    """The orbits found at ``param = value``: from the run (or why not) and on the branches, whether
    any exists, and the regime the first one implies."""
    found = ([from_run] if from_run else []) + list(on_branches)
    return {"from_run": from_run, "from_run_note": note, "on_branches": list(on_branches), "exists": bool(found),
            "regime": _regime(found[0]) if found else
            f"no periodic orbit found at {param} = {value:g} (from the run: {note})"}


def paper_orbit_summary(system, params: Parameters, values=(0.05, 0.075), *, param: str = "V0",
                        branches=None, t_transient: float = 10000.0,
                        t_end: float = 12000.0, h: float = 1e-3, x0=None, quiet: bool | None = True) -> dict:
    """For each value of ``param``: the orbit the motion from ``x0`` (zeros) settles on, if it is
    periodic (``orbit_from_run``; else why not), and every cycle of ``branches`` (from
    :func:`bifurcation_branches`) at that value.  Returns
    {value: {"from_run": dict | None, "from_run_note", "on_branches": [dict], "exists": bool,
    "regime": str}} (:func:`orbit_entry`)."""
    out = {}
    for v in values:
        p = params.replace(**{param: v})
        fr, note = run_orbit(system, p, t_transient=t_transient, t_end=t_end, h=h, x0=x0, quiet=quiet)
        out[float(v)] = orbit_entry(param, v, fr, note, orbit_at(system, params, param, v, branches) if branches
                                    else [])
    return out


__all__ = ["bifurcation_branches", "json_ready", "orbit_at", "orbit_entry", "paper_orbit_summary", "run_orbit"]
