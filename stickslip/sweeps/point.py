"""What one sweep point computes (in the workers): a batched run, the section, the exponents, and
the evidence behind the point's label (:func:`stickslip.evidence.gather`, decided by
:func:`stickslip.regimes.decide`): exponents with standard errors, section spread and its decay,
spectral peaks, max h|lambda| of the run, the span."""
from __future__ import annotations

import os
import time
import traceback
from dataclasses import dataclass

import numpy as np

from ..evidence import gather
from ..lyapunov import largest_exponents_batch
from ..regimes import amplitude, classify_points, decide, sync_stability
from ..sections import local_maxima, poincare_section
from ..runs import simulate
from ..symmetry import symmetry_bases, sync_error
from ..system import System
from .spec import SweepSpec, initial_state, make_params


@dataclass
class _Measured:
    """A point between its run and its label: the record so far, what its exponents need."""

    k: int
    point: dict
    params: object
    traj: object
    res: dict
    amp: float
    jobs: list
    cost: float  # seconds spent on it so far, its shares of batched work included
    synchronous: bool = False  # exactly on the synchronisation manifold (I/II bit-identical)

    @property
    def x_end(self) -> np.ndarray:
        return self.res["x_end"]


def _section_points(system, traj, spec: SweepSpec) -> tuple[np.ndarray, np.ndarray]:
    if spec.method == "maxima":
        return local_maxima(traj.t, traj[spec.state])
    sec = poincare_section(traj, spec.section_state or "d" + spec.state, spec.section_value,
                           direction=spec.direction, system=system)
    pts = np.asarray(sec.points)
    col = traj.names.index(spec.state)
    vals = pts[:, col] if pts.ndim == 2 and pts.shape[1] == len(traj.names) else pts.ravel()
    return np.asarray(sec.t, float), np.asarray(vals, float)


def _exponent_jobs(system, spec: SweepSpec, synchronous: bool) -> list[tuple[str, int, int]]:
    """The Lyapunov runs one point asks for, as (role, n, transverse) of
    :func:`lyapunov.largest_exponents_batch`.

    An exactly synchronous run (the symmetric zero start of identical subsystems) lives on the
    synchronisation manifold: one run ("manifold") gives its ``n_exponents`` largest in-manifold
    exponents (``exponents``, ``lambda1``, the ``regime`` of the motion) and its ``n_transverse``
    largest transverse ones (``transverse``, ``lambda_t``).  Other runs get the ``n_exponents``
    largest of the full spectrum ("full") and, if asked, the transverse exponents of the
    synchronous motion through their projection on the manifold ("transverse")."""
    want_l = spec.lyapunov or spec.kind == "map"
    if not (want_l or spec.transverse):
        return []
    n = max(1, min(spec.n_exponents, system.n_states))
    if not (synchronous and system.groups) and not spec.transverse:
        return [("full", n, 0)]
    ns, na = (b.shape[1] for b in symmetry_bases(system.state_names, system.groups))
    k = min(spec.n_transverse, na)
    if synchronous and system.groups:
        return [("manifold", min(n, ns), k)]
    return ([("full", n, 0)] if want_l else []) + [("transverse", 1, k)]


def _exponents(system, spec: SweepSpec, items: list[_Measured]) -> list:
    """Every item's exponent runs in one :func:`lyapunov.largest_exponents_batch` (SIMD lanes),
    from its final state; when the batch fails, item by item, so that only the failing points
    fail.  Per item: its results by role, or the exception."""
    def run(members):
        if not members:
            return []
        return largest_exponents_batch(system, [m.params for m, _ in members], n=[job[1] for _, job in members],
                                       transverse=[job[2] for _, job in members], t_transient=0.0,
                                       t_end=spec.lyapunov_span, h=spec.h, x0=[m.x_end for m, _ in members],
                                       quiet=True)

    def by_item(members, results):
        out = {id(m): {} for m in items}
        for (m, job), r in zip(members, results):
            out[id(m)][job[0]] = r
        return [out[id(m)] for m in items]

    members = [(m, job) for m in items for job in m.jobs]
    try:
        return by_item(members, run(members))
    except Exception:  # recorded per point below
        done = []
        for m in items:
            try:
                done.append({job[0]: r for job, r in zip(m.jobs, run([(m, job) for job in m.jobs]))})
            except Exception as exc:
                done.append(exc)
        return done


def _measurements(spec: SweepSpec, runs: dict, amp: float) -> tuple[dict, object]:
    """The point's exponent entries from its runs by role (see :func:`_exponent_jobs`), and the
    result its label reads (None when no exponents were asked for)."""
    out: dict = {}
    want_l = spec.lyapunov or spec.kind == "map"
    if "manifold" in runs:
        tr = runs["manifold"]
        if want_l:
            out.update(exponents=np.asarray(tr.tangential.exponents, float),
                       stderr=np.asarray(tr.tangential.stderr, float), lambda1=float(tr.tangential.exponents[0]))
        out.update(transverse=np.asarray(tr.exponents, float), transverse_stderr=np.asarray(tr.stderr, float),
                   lambda_t=float(tr.exponents[0]), synchronisation=sync_stability(tr, amp)[0])
        return out, (tr.tangential if want_l else None)
    res = runs.get("full")
    if res is not None:
        out.update(exponents=np.asarray(res.exponents, float), stderr=np.asarray(res.stderr, float),
                   lambda1=float(res.exponents[0]))
    if "transverse" in runs:
        out.update(transverse=np.asarray(runs["transverse"].exponents, float),
                   lambda_t=float(runs["transverse"].exponents[0]))
    return out, res


def _label(system, spec: SweepSpec, params, traj, ex, synchronous: bool) -> dict:
    """The point's label with the evidence behind it."""
    plane = spec.section_state or "d" + spec.state
    ev = gather(traj, system, params, section=(plane, spec.section_value, spec.direction or -1, spec.state),
                synchronous=synchronous)
    label = decide(ev, ex)
    return {"regime": label.regime, "label": label.text, "label_basis": label.basis, "attractor": label.attractor,
            "flagged": label.flagged, "evidence": ev, "span": ev["span"],
            "max_h_lambda": (ev.get("stiffness") or {}).get("max_h_lambda")}


def _measure(system, spec: SweepSpec, k: int, point: dict, params, traj, cost: float) -> _Measured:
    """Section points, synchronisation error and amplitude of a point's run."""
    t0 = time.perf_counter()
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
    jobs = _exponent_jobs(system, spec, synchronous)
    return _Measured(k, point, params, traj, res, amp, jobs, cost + time.perf_counter() - t0, synchronous)


def _finish(system, spec: SweepSpec, m: _Measured, runs: dict) -> dict:
    """The point's record: its measurements, exponents and label."""
    t0 = time.perf_counter()
    out, ex = _measurements(spec, runs, m.amp)
    res = dict(m.res, **out)
    res.update(_label(system, spec, m.params, m.traj, ex, m.synchronous))
    res["elapsed"] = m.cost + time.perf_counter() - t0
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
    measured = []
    for j, (k, pt, p, x) in enumerate(ready):
        t1 = time.perf_counter()
        try:
            traj = trajs[j] if trajs is not None else simulate(
                system, p, t_end=t_end, h=spec.h, x0=x, t_transient=spec.t_transient,
                record_every=spec.record_every, quiet=True)
            measured.append(_measure(system, spec, k, pt, p, traj, time.perf_counter() - t1 + share))
        except Exception as exc:
            out[k] = failed(pt, exc, t1)
    t2 = time.perf_counter()
    runs = _exponents(system, spec, measured)
    share = (time.perf_counter() - t2) / max(1, len(measured))  # the batched exponents, shared
    for m, r in zip(measured, runs):
        t3 = time.perf_counter()
        try:
            if isinstance(r, Exception):
                raise r
            m.cost += share
            out[m.k] = _finish(system, spec, m, r)
        except Exception as exc:
            out[m.k] = failed(m.point, exc, t3 - m.cost)
    return [out[k] for k in range(len(points))]
