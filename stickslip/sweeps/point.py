"""What one sweep point computes (in the workers): a batched run (the diagram's section points or
maxima, amplitude, synchronisation error, final state), then the point's label, decided by
:func:`stickslip.motion.regime` from the run's final state -- the one decision of every path --
with the evidence, exponents, span and CPU time of its :class:`~stickslip.motion.RegimeResult`."""
from __future__ import annotations

import os
import time
import traceback

import numpy as np

from ..errors import ModelError
from ..evidence import default_section
from ..motion import RegimeResult, regime
from ..regimes import amplitude, classify_points
from ..runs import simulate
from ..sections import local_maxima, poincare_section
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


def decision_section(spec: SweepSpec, system: System) -> tuple:
    """The section the decision reads, (plane state, value, direction, observed state): the diagram's
    plane for ``method="section"`` (downward when ``direction`` is 0), and for maxima the downward
    zero crossings of the observed state's velocity (``d<state>``), where its maxima lie -- or, for a
    state without such a velocity in ``system``, the first velocity's (:func:`default_section`)."""
    if spec.method == "section":
        return (spec.section_state or "d" + spec.state, spec.section_value, spec.direction or -1, spec.state)
    if "d" + spec.state in system.state_names:
        return ("d" + spec.state, 0.0, -1, spec.state)
    plane, value, direction, _ = default_section(system)
    return (plane, value, direction, spec.state)


def decide_point(system: System, spec: SweepSpec, params, x_end: np.ndarray) -> RegimeResult:
    """The point's decision: :func:`stickslip.motion.regime` from the state at ``t_end`` with the
    spec's ``budget`` (tau per member), ``members``, first ``window``, ``n_exponents``, ``tol``,
    ``h``, ``record_every`` and :func:`decision_section`."""
    return regime(system, params, x0=x_end, budget=spec.budget, members=spec.members, window=spec.window,
                  h=spec.h, record_every=spec.record_every, section=decision_section(spec, system),
                  n_exponents=spec.n_exponents, tol=spec.tol, quiet=True)


def _first(block: dict | None, key: str = "values") -> tuple[np.ndarray | None, float | None]:
    """(the array, its first entry) of a RegimeResult's ``exponents``/``transverse`` entry, or (None, None)."""
    if not block:
        return None, None
    a = np.asarray(block[key], float)
    return a, float(a[0])


def _label(decision: RegimeResult) -> dict:
    """What a point stores of its decision: the label, exponents (None where an object decided
    first: the label says which), the full-space label, span, CPU seconds, and the whole record."""
    lab = decision.label
    exponents, lambda1 = _first(decision.exponents)
    transverse, lambda_t = _first(decision.transverse)
    return {"regime": lab.regime, "label": lab.text, "label_basis": lab.basis, "attractor": lab.attractor,
            "flagged": lab.flagged, "full_space": decision.full_space, "exponents": exponents,
            "stderr": _first(decision.exponents, "stderr")[0], "lambda1": lambda1, "transverse": transverse,
            "transverse_stderr": _first(decision.transverse, "stderr")[0], "lambda_t": lambda_t,
            "span": decision.span, "stopped": decision.stopped, "cpu": decision.cpu,
            "decision": decision.to_dict()}


def _measure(system, spec: SweepSpec, point: dict, traj) -> dict:
    """Section points, final state, synchronisation error, amplitude and max h|lambda| of a point's run."""
    ts, vals = _section_points(system, traj, spec)
    if vals.size > spec.max_points:
        ts, vals = ts[-spec.max_points:], vals[-spec.max_points:]
    res = dict(point, points=vals, times=ts, x_end=np.array(traj.x[-1], float), section_class=classify_points(vals),
               error=None, amplitude=amplitude(traj.x, system.n_positions or system.n_states),
               max_h_lambda=(traj.meta.get("stiffness") or {}).get("max_h_lambda"))
    if system.groups:
        d = sync_error(system.state_names, system.groups, traj.x)
        res["sync_error"] = float(np.sqrt(np.mean(d ** 2)))
    return res


def failed(point: dict, exc: BaseException, t0: float) -> dict:
    """The record of a point that could not be computed: its error and a short traceback."""
    return dict(point, points=np.empty(0), times=np.empty(0), x_end=None, regime="failed",
                error=f"{type(exc).__name__}: {exc}", traceback=traceback.format_exc(limit=4),
                elapsed=time.perf_counter() - t0, pid=os.getpid())


def _runs(system, spec: SweepSpec, ready: list) -> list | None:
    """The points' runs in one batched ``simulate``; None when there is one point or a member failed
    (then they run one by one, so that only the failing point fails)."""
    if len(ready) < 2:
        return None
    try:
        return simulate(system, [r[2] for r in ready], t_end=spec.t_end, h=spec.h,
                        x0=np.array([r[3] for r in ready]), t_transient=spec.t_transient,
                        record_every=spec.record_every, quiet=True)
    except Exception:  # redone one by one below
        return None


def compute_batch(spec_dict: dict, points: list[dict], x0s: list | None = None) -> list[dict]:
    """Compute points (a task): one batched ``simulate`` for all of them, then each point's section
    and its decision (:func:`decide_point`).  Never raises: a failing point comes back with its ``error``."""
    spec = SweepSpec.from_dict(spec_dict)
    t0 = time.perf_counter()
    system = System.load(spec.model)
    ready, out = [], {}
    for k, pt in enumerate(points):
        try:
            if spec.model_hash not in (None, system.manifest_hash):
                raise ModelError(f"this worker's model in {system.folder} has manifest hash "
                                 f"{system.manifest_hash!r}, not the sweep's {spec.model_hash!r}: re-derived since, "
                                 f"or another copy")
            p = make_params(system, spec, pt["values"])
            x = initial_state(system, spec) if (x0s is None or x0s[k] is None) \
                else system.check_state(np.asarray(x0s[k], float), "x0")
            ready.append((k, pt, p, x))
        except Exception as exc:  # recorded, not raised
            out[k] = failed(pt, exc, t0)
    trajs = _runs(system, spec, ready)
    share = (time.perf_counter() - t0) / max(1, len(ready)) if trajs is not None else 0.0
    for j, (k, pt, p, x) in enumerate(ready):
        t1 = time.perf_counter()
        try:
            traj = trajs[j] if trajs is not None else simulate(
                system, p, t_end=spec.t_end, h=spec.h, x0=x, t_transient=spec.t_transient,
                record_every=spec.record_every, quiet=True)
            res = _measure(system, spec, pt, traj)
            res.update(_label(decide_point(system, spec, p, res["x_end"])))
            out[k] = dict(res, elapsed=share + time.perf_counter() - t1, pid=os.getpid())
        except Exception as exc:
            out[k] = failed(pt, exc, t1)
    return [out[k] for k in range(len(points))]
