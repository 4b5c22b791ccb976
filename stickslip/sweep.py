"""Bifurcation diagrams and parameter maps over any ``concurrent.futures.Executor``.

A sweep is described by a :class:`SweepSpec` (what to vary, how to start each run, what to
measure) and written into one output folder:

``sweep.json``
    the spec (a rerun with a different spec into the same folder is refused);
``points/<id>.npz``
    one file per finished point, written atomically the moment its result arrives: the
    section points (or local maxima) of the observed state, the final state, optional
    Lyapunov exponents, the regime, the error of a failed point;
``log.jsonl``
    one line per point computed (its id, worker process, seconds), appended as results arrive.

An interrupted sweep rerun with the same spec skips the finished points and computes the rest;
a failing point is recorded with its error and does not stop the sweep.

Two ways to start each run (``mode``): ``"fresh"`` starts every point from the same initial
state (zeros, optionally perturbed), so points are independent and run in batches
(``simulate(system, [params, ...])``); ``"follow"`` seeds every point with the previous point's
final state and walks the parameter both up and down (two chains, in parallel), which exposes
hysteresis.  A 2-D ``map`` over two parameters (default V0 and the coupling k) records the
regime and the largest Lyapunov exponent.

Executors: a local process pool by default (``workers``), or a Dask cluster (``scheduler``,
``tcp://host:port``; needs the optional ``distributed``), or any Executor you pass.
"""
from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import math
import os
import time
import traceback
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .atomic import json_default, write_npz, write_text
from .errors import FileFormatError, ParameterError, StateError
from .simulate import progress

SPEC_FORMAT = "stickslip-sweep-1"
POINT_FORMAT = "stickslip-sweep-point-1"
MODES = ("fresh", "follow")
KINDS = ("bifurcation", "map")
METHODS = ("maxima", "section")


# ---- the spec ------------------------------------------------------------------------------
@dataclass(frozen=True)
class SweepSpec:
    """What a sweep varies, how each run starts and what it measures.

    ``values`` (and ``values2`` for a ``map``) are the parameter values; ``base`` holds other
    parameter overrides (``{"k": 0.1}``); ``x0`` is the initial state of fresh runs (zeros when
    None) and ``perturb`` adds an asymmetric kick to it (``{"X_II1": 1e-6}``) to leave the
    synchronisation manifold.  Spans are dimensionless time; the paper's are a transient to
    10,000 and a record of 2,000 at h = 0.001.
    """

    param: str = "V0"
    values: tuple[float, ...] = ()
    kind: str = "bifurcation"
    mode: str = "fresh"
    param2: str | None = None
    values2: tuple[float, ...] = ()
    state: str = "X_I2"
    method: str = "maxima"
    section_state: str | None = None
    section_value: float = 0.0
    direction: int = 1
    t_transient: float = 10000.0
    t_record: float = 2000.0
    h: float = 1e-3
    record_every: int = 10
    lyapunov: bool = False
    transverse: bool = False
    n_exponents: int = 4
    t_lyapunov: float = 1000.0
    base: dict = field(default_factory=dict)
    x0: tuple[float, ...] | None = None
    perturb: dict = field(default_factory=dict)
    model: str | None = None
    max_points: int = 2000

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ParameterError(f"sweep kind {self.kind!r} is invalid; allowed: {KINDS}")
        if self.mode not in MODES:
            raise ParameterError(f"sweep mode {self.mode!r} is invalid; allowed: {MODES}")
        if self.method not in METHODS:
            raise ParameterError(f"sweep method {self.method!r} is invalid; allowed: {METHODS}")
        if self.kind == "map" and (self.param2 is None or not self.values2):
            raise ParameterError("a map needs param2 and values2 (e.g. param2='k')")
        if self.kind == "map" and self.mode != "fresh":
            raise ParameterError(f"a map runs in mode 'fresh'; got {self.mode!r}")
        if not self.values:
            raise ParameterError("a sweep needs at least one parameter value")
        bad = [v for v in (*self.values, *self.values2) if not math.isfinite(float(v))]
        if bad:
            raise ParameterError(f"sweep values {bad} are not finite; allowed: finite numbers")
        if self.direction not in (1, -1, 0):
            raise ParameterError(f"direction={self.direction!r} is invalid; allowed: +1, -1, 0")
        for name, v in (("t_transient", self.t_transient), ("t_record", self.t_record),
                        ("t_lyapunov", self.t_lyapunov), ("h", self.h)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ParameterError(f"{name}={v!r} is invalid; allowed: a finite number >= 0")
        if self.t_record <= 0 or self.h <= 0:
            raise ParameterError(f"t_record={self.t_record} and h={self.h} must be > 0")
        object.__setattr__(self, "values", tuple(float(v) for v in self.values))
        object.__setattr__(self, "values2", tuple(float(v) for v in self.values2))
        if self.x0 is not None:
            object.__setattr__(self, "x0", tuple(float(v) for v in self.x0))

    def to_dict(self) -> dict:
        d = asdict(self)
        d["values"], d["values2"] = list(self.values), list(self.values2)
        d["x0"] = None if self.x0 is None else list(self.x0)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> SweepSpec:
        d = dict(d)
        d.pop("format", None)
        d.pop("key", None)
        d["values"] = tuple(d.get("values", ()))
        d["values2"] = tuple(d.get("values2", ()))
        if d.get("x0") is not None:
            d["x0"] = tuple(d["x0"])
        return cls(**d)

    def key(self) -> str:
        """A hash of everything that changes the results."""
        text = json.dumps(self.to_dict(), sort_keys=True, default=float)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def point_list(self) -> list[dict]:
        """Every point: ``{"id", "branch", "index", "values": {param: v}}`` in computing order."""
        if self.kind == "map":
            return [{"id": f"m{i:04d}_{j:04d}", "branch": "map", "index": i * len(self.values2) + j,
                     "values": {self.param: v, self.param2: w}}
                    for i, v in enumerate(self.values) for j, w in enumerate(self.values2)]
        if self.mode == "fresh":
            return [{"id": f"p{i:05d}", "branch": "fresh", "index": i, "values": {self.param: v}}
                    for i, v in enumerate(self.values)]
        up = [{"id": f"up{i:05d}", "branch": "up", "index": i, "values": {self.param: v}}
              for i, v in enumerate(self.values)]
        down = [{"id": f"down{i:05d}", "branch": "down", "index": i, "values": {self.param: v}}
                for i, v in enumerate(reversed(self.values))]
        return up + down


def grid(start: float, stop: float, n: int, log: bool = False) -> tuple[float, ...]:
    """n values from start to stop, evenly or logarithmically spaced."""
    if not (isinstance(n, int) and n >= 1):
        raise ParameterError(f"n={n!r} is invalid; allowed: an integer >= 1")
    if log:
        if start <= 0 or stop <= 0:
            raise ParameterError(f"a log grid needs start, stop > 0; got {start}, {stop}")
        return tuple(float(v) for v in np.geomspace(start, stop, n))
    return tuple(float(v) for v in np.linspace(start, stop, n))


# ---- what one point computes (runs in the workers) ------------------------------------------
def local_maxima(t: np.ndarray, y: np.ndarray, amp_tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """Times and values of the strict local maxima of a sampled series, refined by a parabola
    through each maximum and its neighbours.  A (numerically) constant series -- a fixed
    point -- gives its one value at the last time."""
    y = np.asarray(y, float)
    if y.size < 3 or np.ptp(y) <= amp_tol * max(1.0, float(np.max(np.abs(y)))):
        return np.array([t[-1]]), np.array([y[-1] if y.size else np.nan])
    i = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
    if i.size == 0:
        return np.empty(0), np.empty(0)
    a, b, c = y[i - 1], y[i], y[i + 1]
    den = a - 2 * b + c
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(den != 0, 0.5 * (a - c) / den, 0.0)
    s = np.clip(s, -1, 1)
    dt = t[1] - t[0]
    return t[i] + s * dt, b - 0.25 * (a - c) * s


def _section_points(system, traj, spec: SweepSpec) -> tuple[np.ndarray, np.ndarray]:
    if spec.method == "maxima":
        return local_maxima(traj.t, traj[spec.state])
    from .sections import poincare_section

    sec = poincare_section(traj, spec.section_state or "d" + spec.state, spec.section_value,
                           direction=spec.direction, system=system)
    pts = np.asarray(sec.points)
    col = traj.names.index(spec.state)
    vals = pts[:, col] if pts.ndim == 2 and pts.shape[1] == len(traj.names) else pts.ravel()
    return np.asarray(sec.t, float), np.asarray(vals, float)


def classify_points(values: np.ndarray, rel_tol: float = 1e-3) -> str:
    """A regime guess from section points alone (without exponents): ``fixed point`` for one
    value, ``period-m`` for m distinct values (m <= 16), else ``irregular``."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return "no crossings"
    if v.size == 1:
        return "fixed point"
    scale = max(np.ptp(v), 1e-12)
    distinct = np.unique(np.round((v - v.min()) / (rel_tol * scale)))
    if np.ptp(v) < 1e-7 * max(1.0, np.abs(v).max()):
        return "period-1"
    m = distinct.size
    # a cycle of period m visits m values again and again; chaos and tori fill an interval
    return f"period-{m}" if m <= 16 and v.size >= 2 * m else "irregular"


def _make_params(system, spec: SweepSpec, values: dict):
    from .params import Parameters

    return Parameters.defaults(system, **spec.base).replace(**values)


def _initial_state(system, spec: SweepSpec) -> np.ndarray:
    x = np.zeros(system.n_states) if spec.x0 is None else np.array(spec.x0, float)
    for name, dv in spec.perturb.items():
        x[system.index(name)] += float(dv)
    return system.check_state(x, "x0")


def _exponents(system, params, x0, spec: SweepSpec, synchronous: bool, amp: float, section=None) -> dict:
    """Lyapunov measurements asked for by the spec, from the attractor point ``x0``.

    An exactly synchronous run (the symmetric zero start of identical subsystems) lives on the
    synchronisation manifold: its exponents are split into in-manifold ones (``exponents``,
    ``lambda1``, the ``regime`` of the motion) and transverse ones (``transverse``,
    ``lambda_t``), from one run of :func:`lyapunov.transverse_exponents`.  Other runs get the
    ``n_exponents`` largest of the full spectrum (and, if asked, the transverse exponents of
    the synchronous motion through their projection on the manifold)."""
    from .reproduce import regime_of

    out: dict = {}
    want_l = spec.lyapunov or spec.kind == "map"
    if not (want_l or spec.transverse):
        return out
    from .lyapunov import lyapunov_spectrum, transverse_exponents

    n = max(1, min(spec.n_exponents, system.n_states))
    if synchronous and system.groups:
        tr = transverse_exponents(system, params, t_transient=0.0, t=spec.t_lyapunov, h=spec.h, x0=x0, quiet=True)
        if want_l and tr.tangential is not None:
            out["exponents"] = np.asarray(tr.tangential.exponents[:n], float)
            out["lambda1"] = float(tr.tangential.exponents[0])
            out["regime"] = regime_of(tr.tangential, amp, section)
        out["transverse"] = np.asarray(tr.exponents, float)
        out["lambda_t"] = float(tr.exponents[0])
        out["synchronisation"] = "stable" if tr.exponents[0] < -max(1e-3, 3 * float(
            np.nan_to_num(tr.stderr[0]))) else "not stable"
        return out
    if want_l:
        res = lyapunov_spectrum(system, params, n=n, t_transient=0.0, t=spec.t_lyapunov, h=spec.h, x0=x0, quiet=True)
        out["exponents"] = np.asarray(res.exponents, float)
        out["lambda1"] = float(res.exponents[0])
        out["regime"] = regime_of(res, amp, section)
    if spec.transverse:
        tr = transverse_exponents(system, params, t_transient=0.0, t=spec.t_lyapunov, h=spec.h, x0=x0, quiet=True)
        out["transverse"] = np.asarray(tr.exponents, float)
        out["lambda_t"] = float(tr.exponents[0])
    return out


def _finish(system, spec: SweepSpec, point: dict, params, traj, t0: float) -> dict:
    ts, vals = _section_points(system, traj, spec)
    if vals.size > spec.max_points:
        ts, vals = ts[-spec.max_points:], vals[-spec.max_points:]
    x_end = np.array(traj.x[-1], float)
    res = dict(point, points=vals, times=ts, x_end=x_end, regime=classify_points(vals), error=None)
    synchronous = False
    if system.groups:
        a = [system.index(g[0]) for g in system.groups]
        b = [system.index(g[1]) for g in system.groups]
        d = traj.x[:, a] - traj.x[:, b]
        res["sync_error"] = float(np.sqrt(np.mean(np.sum(d ** 2, axis=1))))
        synchronous = bool(np.max(np.abs(d)) == 0.0)
    npos = system.n_positions or system.n_states
    amp = float(np.max(np.ptp(traj.x[:, :npos], axis=0)))
    res["amplitude"] = amp
    res.update(_exponents(system, params, x_end, spec, synchronous, amp, vals))
    res["elapsed"] = time.perf_counter() - t0
    res["pid"] = os.getpid()
    return res


def _failed(point: dict, exc: BaseException, t0: float) -> dict:
    return dict(point, points=np.empty(0), times=np.empty(0), x_end=None, regime="failed",
                error=f"{type(exc).__name__}: {exc}", traceback=traceback.format_exc(limit=4),
                elapsed=time.perf_counter() - t0, pid=os.getpid())


def compute_batch(spec_dict: dict, points: list[dict], x0s: list | None = None) -> list[dict]:
    """Compute points (a task): one batched ``simulate`` for all of them, then each point's
    section and exponents.  Never raises: a failing point comes back with its ``error``."""
    from .simulate import simulate
    from .system import System

    spec = SweepSpec.from_dict(spec_dict)
    t0 = time.perf_counter()
    system = System.load(spec.model)
    t_end = spec.t_transient + spec.t_record
    ready, out = [], {}
    for k, pt in enumerate(points):
        try:
            p = _make_params(system, spec, pt["values"])
            x = _initial_state(system, spec) if (x0s is None or x0s[k] is None) \
                else system.check_state(np.asarray(x0s[k], float), "x0")
            ready.append((k, pt, p, x))
        except Exception as exc:  # recorded, not raised
            out[k] = _failed(pt, exc, t0)
    if len(ready) > 1:
        try:
            trajs = simulate(system, [r[2] for r in ready], t_end=t_end, h=spec.h,
                             x0=np.array([r[3] for r in ready]), record_from=spec.t_transient,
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
                system, p, t_end=t_end, h=spec.h, x0=x, record_from=spec.t_transient,
                record_every=spec.record_every, quiet=True)
            out[k] = _finish(system, spec, pt, p, traj, t1 - share)  # its share of the batched run
        except Exception as exc:
            out[k] = _failed(pt, exc, t1)
    return [out[k] for k in range(len(points))]


# ---- files -----------------------------------------------------------------------------------
def write_point(folder: Path, res: dict, key: str) -> Path:
    """``points/<id>.npz`` with the arrays and a JSON metadata entry, atomically."""
    arrays = {"points": np.asarray(res.get("points", []), float),
              "times": np.asarray(res.get("times", []), float)}
    for name in ("x_end", "exponents", "transverse"):
        if res.get(name) is not None:
            arrays[name] = np.asarray(res[name], float)
    meta = {k: v for k, v in res.items() if k not in arrays and k not in ("points", "times")}
    meta.update(format=POINT_FORMAT, key=key, version=__version__)
    path = folder / "points" / f"{res['id']}.npz"
    write_npz(path, meta=np.array(json.dumps(meta, default=json_default)), **arrays)
    return path


def read_point(path: Path) -> dict:
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            arrays = {k: np.array(data[k]) for k in data.files if k != "meta"}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
        raise FileFormatError(f"{path} is not a sweep point file: {exc}") from None
    if meta.get("format") != POINT_FORMAT:
        raise FileFormatError(f"{path} has format {meta.get('format')!r}; expected {POINT_FORMAT!r}")
    return {**meta, **arrays}


def _prepare_folder(folder: Path, spec: SweepSpec) -> None:
    (folder / "points").mkdir(parents=True, exist_ok=True)
    path = folder / "sweep.json"
    mine = dict(spec.to_dict(), format=SPEC_FORMAT, key=spec.key())
    if path.exists():
        try:
            theirs = json.loads(path.read_text())
        except ValueError as exc:
            raise FileFormatError(f"{path} is not a sweep spec: {exc}") from None
        if theirs.get("key") != spec.key():
            raise ParameterError(f"{folder} holds another sweep (key {theirs.get('key')} != {spec.key()}); "
                                 "use the same arguments to resume it, or another output folder")
        return
    write_text(path, json.dumps(mine, indent=1, default=json_default))


def _finished(folder: Path, key: str) -> dict[str, dict]:
    done = {}
    for f in sorted((folder / "points").glob("*.npz")):
        try:
            r = read_point(f)
        except FileFormatError:
            continue  # unreadable: computed again
        if r.get("key") == key:
            done[r["id"]] = r
    return done


def _log(folder: Path, res: dict) -> None:
    line = json.dumps({"event": "computed", "id": res["id"], "pid": res.get("pid"),
                       "seconds": round(float(res.get("elapsed", 0.0)), 4),
                       "error": res.get("error"), "time": time.time()}) + "\n"
    with open(folder / "log.jsonl", "a") as fh:  # one short O_APPEND write per point
        fh.write(line)


# ---- results -----------------------------------------------------------------------------------
@dataclass
class SweepResult:
    """All finished points of a sweep folder, in spec order; ``missing`` ids not done yet."""

    spec: SweepSpec
    points: list[dict]
    missing: list[str]
    folder: Path | None = None
    computed: int = 0
    seconds: float = 0.0

    @property
    def complete(self) -> bool:
        return not self.missing

    @property
    def failed(self) -> list[dict]:
        return [p for p in self.points if p.get("error")]

    def branch(self, name: str) -> list[dict]:
        return [p for p in self.points if p["branch"] == name]

    def scatter(self, branch: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(parameter, section value) pairs of every point, for a bifurcation diagram."""
        xs, ys = [], []
        for p in self.points:
            if (branch is None or p["branch"] == branch) and not p.get("error"):
                v = np.asarray(p["points"], float)
                xs.append(np.full(v.size, p["values"][self.spec.param]))
                ys.append(v)
        if not xs:
            return np.empty(0), np.empty(0)
        return np.concatenate(xs), np.concatenate(ys)

    def grid(self, field_name: str) -> np.ndarray:
        """A map's field (``lambda1``, ``regime``, ``sync_error``) as a (len(values), len(values2)) array."""
        n1, n2 = len(self.spec.values), len(self.spec.values2)
        obj = field_name == "regime"
        g = np.full((n1, n2), None if obj else np.nan, dtype=object if obj else float)
        for p in self.points:
            i, j = divmod(int(p["index"]), n2)
            g[i, j] = p.get(field_name, None if obj else np.nan)
            if not obj and g[i, j] is None:
                g[i, j] = np.nan
        return g

    def summary(self) -> dict:
        regimes: dict[str, int] = {}
        for p in self.points:
            regimes[p.get("regime", "?")] = regimes.get(p.get("regime", "?"), 0) + 1
        return {"folder": str(self.folder) if self.folder else None, "key": self.spec.key(),
                "kind": self.spec.kind, "mode": self.spec.mode, "param": self.spec.param,
                "n_points": len(self.points) + len(self.missing), "finished": len(self.points),
                "missing": len(self.missing), "failed": [{"id": p["id"], "values": p["values"],
                                                          "error": p["error"]} for p in self.failed],
                "computed_now": self.computed, "seconds": round(self.seconds, 3), "regimes": regimes}


def load_sweep(folder: str | Path) -> SweepResult:
    """Read a sweep folder (finished or not)."""
    folder = Path(folder)
    try:
        d = json.loads((folder / "sweep.json").read_text())
    except FileNotFoundError:
        raise FileFormatError(f"{folder} has no sweep.json: not a sweep folder") from None
    except ValueError as exc:
        raise FileFormatError(f"{folder}/sweep.json is malformed: {exc}") from None
    spec = SweepSpec.from_dict(d)
    return _result(folder, spec, _finished(folder, spec.key()))


def _result(folder: Path, spec: SweepSpec, done: dict) -> SweepResult:
    order = spec.point_list()
    pts = [done[p["id"]] for p in order if p["id"] in done]
    return SweepResult(spec, pts, [p["id"] for p in order if p["id"] not in done], folder)


# ---- running ------------------------------------------------------------------------------------
def make_executor(workers: int | None = None, scheduler: str | None = None):
    """(executor, closer): a local process pool, or a Dask cluster's executor."""
    if scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise ParameterError("--scheduler needs the optional dependency 'distributed' "
                                 "(pip install 'stickslip[dask]')") from None
        client = Client(scheduler)
        ex = client.get_executor()

        def close():
            ex.shutdown(wait=False)
            client.close()
        return ex, close
    n = (os.cpu_count() or 1) if workers is None else workers
    if not (isinstance(n, int) and n >= 1):
        raise ParameterError(f"workers={workers!r} is invalid; allowed: an integer >= 1")
    ex = cf.ProcessPoolExecutor(max_workers=n)
    return ex, lambda: ex.shutdown(wait=False, cancel_futures=True)


def validate(spec: SweepSpec) -> None:
    """Fail before any work (and before any folder is written) on a spec no point could run:
    unknown parameter or state names, non-finite values, no recording, no Lyapunov span."""
    from .system import System

    system = System.load(spec.model)
    for p in (spec.point_list()[0], spec.point_list()[-1]):
        system.check_parameters(_make_params(system, spec, p["values"]))
    _initial_state(system, spec)
    system.index(spec.state)
    if spec.method == "section":
        system.index(spec.section_state or "d" + spec.state)
    if not (isinstance(spec.record_every, int) and spec.record_every >= 1):
        raise ParameterError(f"record_every={spec.record_every!r} is invalid; allowed: an integer >= 1")
    if (spec.lyapunov or spec.transverse) and not spec.t_lyapunov > 0:
        raise ParameterError(f"t_lyapunov={spec.t_lyapunov!r} is invalid with exponents on; allowed: > 0")


def run_sweep(spec: SweepSpec, out: str | Path, executor: cf.Executor | None = None,
              workers: int | None = None, scheduler: str | None = None, batch: int | None = None,
              quiet: bool | None = None, limit: int | None = None,
              callback: Callable[[dict], bool | None] | None = None,
              retry_failed: bool = False) -> SweepResult:
    """Run (or resume) ``spec`` into folder ``out``; returns the :class:`SweepResult`.

    Finished points in ``out`` are skipped (failed ones too, unless ``retry_failed``).  Each
    result is written the moment it arrives.  ``limit`` stops after that many new points, and a
    ``callback(result)`` returning False stops too (both leave a resumable folder).  ``batch``
    points share one task and one batched ``simulate`` (fresh mode; default: one SIMD block of
    the batched kernel, ``system.lanes`` members, or fewer to give every worker work).
    """
    folder = Path(out)
    validate(spec)
    _prepare_folder(folder, spec)
    key = spec.key()
    done = _finished(folder, key)
    if retry_failed:
        done = {k: v for k, v in done.items() if not v.get("error")}
    own = executor is None
    closer = None
    if own:
        executor, closer = make_executor(workers, scheduler)
    n_workers = workers or getattr(executor, "_max_workers", None) or os.cpu_count() or 1
    todo = [p for p in spec.point_list() if p["id"] not in done]
    bar = progress(len(todo), quiet, 1, "pt", "sweep")
    state = {"computed": 0, "stop": False}
    t0 = time.perf_counter()

    def accept(res: dict) -> None:
        write_point(folder, res, key)
        _log(folder, res)
        done[res["id"]] = res
        state["computed"] += 1
        if bar is not None:
            bar.update(1)
        if callback is not None and callback(res) is False:
            state["stop"] = True
        if limit is not None and state["computed"] >= limit:
            state["stop"] = True

    try:
        if spec.mode == "fresh":
            _run_fresh(spec, executor, todo, batch, n_workers, accept, state)
        else:
            _run_follow(spec, executor, done, accept, state)
    finally:
        if bar is not None:
            bar.close()
        if closer is not None:
            closer()
    res = _result(folder, spec, _finished(folder, key))
    res.computed, res.seconds = state["computed"], time.perf_counter() - t0
    return res


def _fail_all(points: list[dict], exc: BaseException) -> list[dict]:
    t = time.perf_counter()
    return [_failed(p, exc, t) for p in points]


def _lanes(spec) -> int:
    """Members per SIMD block of the batched kernel (8 when unknown)."""
    try:
        from .system import System

        return int(getattr(System.load(spec.model), "lanes", 8) or 8)
    except Exception:
        return 8


def _run_fresh(spec, executor, todo, batch, n_workers, accept, state) -> None:
    if not todo:
        return
    if batch is None:  # whole SIMD blocks of the batched kernel, spread over the workers
        batch = max(1, min(_lanes(spec), math.ceil(len(todo) / n_workers)))
    chunks = [todo[i:i + batch] for i in range(0, len(todo), batch)]
    spec_dict = spec.to_dict()
    futures = {executor.submit(compute_batch, spec_dict, c): c for c in chunks}
    try:
        pending = set(futures)
        while pending:
            finished, pending = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
            for fut in finished:
                if fut.cancelled():
                    continue
                try:
                    results = fut.result()
                except Exception as exc:  # the task itself died (worker lost, pickling, ...)
                    results = _fail_all(futures[fut], exc)
                for r in results:  # a returned task is finished work: keep all of it
                    accept(r)
            if state["stop"]:
                # no new work; tasks already running are finished and kept, not thrown away
                pending = {f for f in pending if not f.cancel()}
    finally:
        for f in futures:
            f.cancel()


def _run_follow(spec, executor, done, accept, state) -> None:
    """Two chains (up, down); each next point is seeded with the previous final state."""
    order = spec.point_list()
    chains = {b: [p for p in order if p["branch"] == b] for b in ("up", "down")}
    spec_dict = spec.to_dict()
    running: dict = {}

    def next_of(branch: str):
        chain = chains[branch]
        seed = None
        for p in chain:
            if p["id"] in done:
                r = done[p["id"]]
                if r.get("x_end") is not None and not r.get("error"):
                    seed = np.asarray(r["x_end"], float).tolist()
                continue
            return p, seed
        return None, None

    def submit(branch: str) -> None:
        p, seed = next_of(branch)
        if p is not None and not state["stop"]:
            running[executor.submit(compute_batch, spec_dict, [p], [seed])] = (branch, p)

    for b in chains:
        submit(b)
    try:
        while running:
            finished, _ = cf.wait(list(running), return_when=cf.FIRST_COMPLETED)
            for fut in finished:
                branch, p = running.pop(fut)
                try:
                    results = fut.result()
                except Exception as exc:
                    results = _fail_all([p], exc)
                for r in results:
                    accept(r)
                submit(branch)
    finally:
        for f in running:
            f.cancel()


# ---- convenience ---------------------------------------------------------------------------------
def bifurcation(param: str = "V0", start: float = 0.001, stop: float = 0.08, n: int = 200,
                out: str | Path = "bif", mode: str = "fresh", **options) -> SweepResult:
    """A bifurcation diagram over one parameter (spec options and run options as keywords)."""
    run_keys = {"executor", "workers", "scheduler", "batch", "quiet", "limit", "callback", "retry_failed"}
    run = {k: options.pop(k) for k in list(options) if k in run_keys}
    spec = SweepSpec(param=param, values=grid(start, stop, n), mode=mode, **options)
    return run_sweep(spec, out, **run)


def regime_map(values: Sequence[float], values2: Sequence[float], out: str | Path = "map",
               param: str = "V0", param2: str = "k", **options) -> SweepResult:
    """A 2-D map of the regime and the largest Lyapunov exponent over (param, param2)."""
    run_keys = {"executor", "workers", "scheduler", "batch", "quiet", "limit", "callback", "retry_failed"}
    run = {k: options.pop(k) for k in list(options) if k in run_keys}
    spec = SweepSpec(param=param, values=tuple(values), kind="map", param2=param2,
                     values2=tuple(values2), **options)
    return run_sweep(spec, out, **run)


def check_state_name(system, name: str) -> str:
    if name not in system.state_names:
        raise StateError(f"unknown state {name!r}; allowed: {system.state_names}")
    return name
