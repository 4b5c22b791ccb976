"""What one sweep point computes (in the workers): a batched run, the section, the exponents, and
the evidence behind the point's label (:func:`stickslip.evidence.gather`, decided by
:func:`stickslip.regimes.decide`): exponents with standard errors, section spread and its decay,
spectral peaks, max h|lambda| of the run, the span."""
from __future__ import annotations

import os
import time
import traceback

import numpy as np

from ..evidence import gather
from ..lyapunov import lyapunov_spectrum, transverse_exponents
from ..regimes import amplitude, classify_points, decide, sync_stability
from ..sections import local_maxima, poincare_section
from ..runs import simulate
from ..symmetry import sync_error
from ..system import System
from .spec import SweepSpec, initial_state, make_params


def _section_points(system, traj, spec: SweepSpec) -> tuple[np.ndarray, np.ndarray]:
    if spec.method == "maxima":
        return local_maxima(traj.t, traj[spec.state])
    sec = poincare_section(traj, spec.section_state or "d" + spec.state, spec.section_value,
                           direction=spec.direction, system=system)
    pts = np.asarray(sec.points)
    col = traj.names.index(spec.state)
    vals = pts[:, col] if pts.ndim == 2 and pts.shape[1] == len(traj.names) else pts.ravel()
    return np.asarray(sec.t, float), np.asarray(vals, float)


def _exponents(system, params, x0, spec: SweepSpec, synchronous: bool, amp: float) -> tuple[dict, object]:
    """Lyapunov measurements asked for by the spec, from the attractor point ``x0``.

    An exactly synchronous run (the symmetric zero start of identical subsystems) lives on the
    synchronisation manifold: its exponents are split into in-manifold ones (``exponents``,
    ``lambda1``, the ``regime`` of the motion) and transverse ones (``transverse``,
    ``lambda_t``), from one run of :func:`lyapunov.transverse_exponents`.  Other runs get the
    ``n_exponents`` largest of the full spectrum (and, if asked, the transverse exponents of
    the synchronous motion through their projection on the manifold).  Also returns the result
    the label reads (None when no exponents were asked for)."""
    out: dict = {}
    want_l = spec.lyapunov or spec.kind == "map"
    if not (want_l or spec.transverse):
        return out, None
    n = max(1, min(spec.n_exponents, system.n_states))
    if synchronous and system.groups:
        tr = transverse_exponents(system, params, t_transient=0.0, t_end=spec.lyapunov_span, h=spec.h, x0=x0, quiet=True)
        if want_l and tr.tangential is not None:
            out["exponents"] = np.asarray(tr.tangential.exponents[:n], float)
            out["stderr"] = np.asarray(tr.tangential.stderr[:n], float)
            out["lambda1"] = float(tr.tangential.exponents[0])
        out["transverse"] = np.asarray(tr.exponents, float)
        out["transverse_stderr"] = np.asarray(tr.stderr, float)
        out["lambda_t"] = float(tr.exponents[0])
        out["synchronisation"] = sync_stability(tr, amp)[0]
        return out, (tr.tangential if want_l else None)
    res = None
    if want_l:
        res = lyapunov_spectrum(system, params, n=n, t_transient=0.0, t_end=spec.lyapunov_span, h=spec.h, x0=x0, quiet=True)
        out["exponents"] = np.asarray(res.exponents, float)
        out["stderr"] = np.asarray(res.stderr, float)
        out["lambda1"] = float(res.exponents[0])
    if spec.transverse:
        tr = transverse_exponents(system, params, t_transient=0.0, t_end=spec.lyapunov_span, h=spec.h, x0=x0, quiet=True)
        out["transverse"] = np.asarray(tr.exponents, float)
        out["lambda_t"] = float(tr.exponents[0])
    return out, res


def _label(system, spec: SweepSpec, params, traj, ex) -> dict:
    """The point's label with the evidence behind it."""
    plane = spec.section_state or "d" + spec.state
    ev = gather(traj, system, params, section=(plane, spec.section_value, spec.direction or -1, spec.state))
    label = decide(ev, ex)
    return {"regime": label.regime, "label": label.text, "label_basis": label.basis, "attractor": label.attractor,
            "flagged": label.flagged, "evidence": ev, "span": ev["span"],
            "max_h_lambda": (ev.get("stiffness") or {}).get("max_h_lambda")}


def _finish(system, spec: SweepSpec, point: dict, params, traj, t0: float) -> dict:
    ts, vals = _section_points(system, traj, spec)
    if vals.size > spec.max_points:
        ts, vals = ts[-spec.max_points:], vals[-spec.max_points:]
    x_end = np.array(traj.x[-1], float)
    res = dict(point, points=vals, times=ts, x_end=x_end, section_class=classify_points(vals), error=None)
    synchronous = False
    if system.groups:
        d = sync_error(system.state_names, system.groups, traj.x)
        res["sync_error"] = float(np.sqrt(np.mean(d ** 2)))
        synchronous = bool(np.max(d) == 0.0)
    amp = amplitude(traj.x, system.n_positions or system.n_states)
    res["amplitude"] = amp
    out, ex = _exponents(system, params, x_end, spec, synchronous, amp)
    res.update(out)
    res.update(_label(system, spec, params, traj, ex))
    res["elapsed"] = time.perf_counter() - t0
    res["pid"] = os.getpid()
    return res


def failed(point: dict, exc: BaseException, t0: float) -> dict:
    """The record of a point that could not be computed: its error and a short traceback."""
    return dict(point, points=np.empty(0), times=np.empty(0), x_end=None, regime="failed",
                error=f"{type(exc).__name__}: {exc}", traceback=traceback.format_exc(limit=4),
                elapsed=time.perf_counter() - t0, pid=os.getpid())


def compute_batch(spec_dict: dict, points: list[dict], x0s: list | None = None) -> list[dict]:
    """Compute points (a task): one batched ``simulate`` for all of them, then each point's
    section and exponents.  Never raises: a failing point comes back with its ``error``."""
    spec = SweepSpec.from_dict(spec_dict)
    t0 = time.perf_counter()
    system = System.load(spec.model)
    t_end = spec.t_end
    ready, out = [], {}
    for k, pt in enumerate(points):
        try:
            p = make_params(system, spec, pt["values"])
            x = initial_state(system, spec) if (x0s is None or x0s[k] is None) \
                else system.check_state(np.asarray(x0s[k], float), "x0")
            ready.append((k, pt, p, x))
        except Exception as exc:  # recorded, not raised
            out[k] = failed(pt, exc, t0)
    if len(ready) > 1:
        try:
            trajs = simulate(system, [r[2] for r in ready], t_end=t_end, h=spec.h,
                             x0=np.array([r[3] for r in ready]), t_transient=spec.t_transient,
                             record_every=spec.record_every, quiet=True)
        except Exception:
            trajs = None  # one member failed: redo them one by one to find which
    else:
        trajs = None
    share = (time.perf_counter() - t0) / max(1, len(ready)) if trajs is not None else 0.0
    for j, (k, pt, p, x) in enumerate(ready):
        t1 = time.perf_counter()
        try:
            traj = trajs[j] if trajs is not None else simulate(
                system, p, t_end=t_end, h=spec.h, x0=x, t_transient=spec.t_transient,
                record_every=spec.record_every, quiet=True)
            out[k] = _finish(system, spec, pt, p, traj, t1 - share)  # its share of the batched run
        except Exception as exc:
            out[k] = failed(pt, exc, t1)
    return [out[k] for k in range(len(points))]


