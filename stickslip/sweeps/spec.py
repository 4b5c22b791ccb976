"""What a sweep varies, how each run starts and what it measures: :class:`SweepSpec`."""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from ..errors import ParameterError
from ..motion import MAX_MEMBERS
from ..params import Parameters
from ..regimes import DEFAULT_TOL
from ..support import check_integer, check_number
from ..system import System

#: format 2 (issue 19): every point's label is decided by :func:`stickslip.motion.regime`; format 3:
#: the spec records the model's manifest hash (``model_hash``)
SPEC_FORMAT = "stickslip-sweep-3"
#: what an older format lacks, for the error that refuses it
OLD_FORMATS = {"stickslip-sweep-1": "whose point labels were not decided by regime()",
               "stickslip-sweep-2": "that did not record the model's manifest hash"}
MODES = ("fresh", "follow")
KINDS = ("bifurcation", "map")
METHODS = ("maxima", "section")
#: at most this many values per swept parameter (each point is a run: more cannot finish anyway)
MAX_VALUES = 1_000_000
#: a sweep point's decision: evidence budget per member (tau after the point's run), members, first window
SWEEP_BUDGET, SWEEP_MEMBERS, SWEEP_WINDOW = 20000.0, 8, 2000.0


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep varies, how each run starts and what it measures.

    ``values`` (and ``values2`` for a ``map``) are the parameter values; ``base`` holds other
    parameter overrides (``{"k": 0.1}``); ``x0`` is the initial state of fresh runs (zeros when
    None) and ``perturb`` adds an asymmetric kick to it (``{"X_II1": 1e-6}``) to leave the
    synchronisation manifold.  Times are dimensionless tau from the start of each run: samples
    in [t_transient, t_end] are the diagram's (the paper's: [10,000, 12,000] at h = 0.001).

    Each point's label is decided by :func:`stickslip.motion.regime` from the run's state at
    ``t_end``: an ensemble of ``members`` starts (that state and ``members - 1`` perturbations of
    1e-8), judged window after window (the first ``window`` tau, then doubling) until decided or
    ``budget`` tau per member are spent; ``n_exponents`` exponents per member when only exponents
    can decide (in-manifold ones, plus the largest transverse one, for a synchronous run), zero
    when inside ``±tol`` (1/tau) at 4 standard errors.
    The default budget, 20,000 tau, is a fifth of the direct call's (10^5): a sweep has many points.
    ``model_hash`` (sha256 of the model's ``manifest.json``) is set by :func:`validate` when the
    sweep runs, so a model re-derived at the same ``model`` folder is another sweep, never resumed
    with the old model's points.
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
    t_end: float = 12000.0
    h: float = 1e-3
    record_every: int = 10
    budget: float = SWEEP_BUDGET
    members: int = SWEEP_MEMBERS
    window: float = SWEEP_WINDOW
    n_exponents: int = 3
    tol: float = DEFAULT_TOL
    base: dict = field(default_factory=dict)
    x0: tuple[float, ...] | None = None
    perturb: dict = field(default_factory=dict)
    model: str | None = None
    max_points: int = 2000
    model_hash: str | None = None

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
        check_number("t_transient", self.t_transient, low=0)
        check_number("t_end", self.t_end, low=self.t_transient, low_open=True)
        check_number("h", self.h, low=0, low_open=True)
        check_integer("record_every", self.record_every, low=1)
        object.__setattr__(self, "budget", check_number("budget", self.budget, low=0, low_open=True))
        object.__setattr__(self, "members", check_integer("members", self.members, low=1, high=MAX_MEMBERS))
        object.__setattr__(self, "window", check_number("window", self.window, low=0, low_open=True))
        check_integer("n_exponents", self.n_exponents, low=2)
        object.__setattr__(self, "tol", check_number("tol", self.tol, low=0, low_open=True))
        check_integer("max_points", self.max_points, low=1)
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
        """The spec of a ``sweep.json`` (or :meth:`to_dict`); unknown keys are an error naming them."""
        d = dict(d)
        d.pop("format", None)
        d.pop("key", None)
        unknown = sorted(set(d) - set(cls.__dataclass_fields__))
        if unknown:
            raise ParameterError(f"unknown sweep spec keys {unknown}; allowed: {sorted(cls.__dataclass_fields__)}")
        d["values"] = tuple(d.get("values", ()))
        d["values2"] = tuple(d.get("values2", ()))
        if d.get("x0") is not None:
            d["x0"] = tuple(d["x0"])
        return cls(**d)

    def key(self) -> str:
        """A hash of everything that changes the results (every field, the decision's options
        ``budget``, ``members``, ``window``, ``n_exponents``, ``tol`` included): a changed option is another
        sweep, whose points are computed anew."""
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
    check_integer("n", n, low=1, high=MAX_VALUES)
    start, stop = check_number("start", start), check_number("stop", stop)
    if log:
        if start <= 0 or stop <= 0:
            raise ParameterError(f"a log grid needs start, stop > 0; got {start}, {stop}")
        return tuple(float(v) for v in np.geomspace(start, stop, n))
    return tuple(float(v) for v in np.linspace(start, stop, n))


def make_params(system: System, spec: SweepSpec, values: dict) -> Parameters:
    """The parameters of one point: the system's defaults, the spec's ``base``, the point's values."""
    return Parameters.defaults(system, **spec.base).replace(**values)


def initial_state(system: System, spec: SweepSpec) -> np.ndarray:
    """x0 of fresh runs: ``spec.x0`` (zeros when None) plus the ``perturb`` kicks."""
    x = np.zeros(system.n_states) if spec.x0 is None else np.array(spec.x0, float)
    for name, dv in spec.perturb.items():
        x[system.index(name)] += float(dv)
    return system.check_state(x, "x0")


def validate(spec: SweepSpec) -> SweepSpec:
    """Fail before any work (and before any folder is written) on a spec no point could run:
    unknown parameter or state names, non-finite values, no recording, a ``model_hash`` that is not
    the model's; returns the spec with the model's hash."""
    system = System.load(spec.model)
    if spec.model_hash not in (None, system.manifest_hash):
        raise ParameterError(f"model_hash={spec.model_hash!r} is not the hash of the model in {system.folder} "
                             f"({system.manifest_hash!r}): it was re-derived since; allowed: None or that hash "
                             f"(dataclasses.replace(spec, model_hash=None) sweeps the re-derived model)")
    for p in (spec.point_list()[0], spec.point_list()[-1]):
        system.check_parameters(make_params(system, spec, p["values"]))
    initial_state(system, spec)
    system.index(spec.state)
    if spec.method == "section":
        system.index(spec.section_state or "d" + spec.state)
    if spec.n_exponents > system.n_states:
        raise ParameterError(f"n_exponents={spec.n_exponents!r} is invalid for {system.n_states} states; allowed: "
                             f"2 to {system.n_states}")
    return replace(spec, model_hash=system.manifest_hash)


