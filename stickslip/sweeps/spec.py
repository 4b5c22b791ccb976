"""What a sweep varies, how each run starts and what it measures: :class:`SweepSpec`."""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..errors import ParameterError
from ..params import Parameters
from ..support import check_integer, check_number
from ..system import System

SPEC_FORMAT = "stickslip-sweep-1"
MODES = ("fresh", "follow")
KINDS = ("bifurcation", "map")
METHODS = ("maxima", "section")
#: at most this many values per swept parameter (each point is a run: more cannot finish anyway)
MAX_VALUES = 1_000_000
#: fields added to the spec after its format was fixed, with their defaults (see SweepSpec.key)
_LATER = {"n_transverse": 1}


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep varies, how each run starts and what it measures.

    ``values`` (and ``values2`` for a ``map``) are the parameter values; ``base`` holds other
    parameter overrides (``{"k": 0.1}``); ``x0`` is the initial state of fresh runs (zeros when
    None) and ``perturb`` adds an asymmetric kick to it (``{"X_II1": 1e-6}``) to leave the
    synchronisation manifold.  Times are dimensionless tau from the start of each run: samples
    in [t_transient, t_end] are analysed (the paper's: [10,000, 12,000] at h = 0.001);
    ``lyapunov_span`` is the span over which exponents are averaged, from the state at t_end:
    the ``n_exponents`` largest (in-manifold ones for a synchronous run) and, for synchronous
    runs or with ``transverse``, the ``n_transverse`` largest transverse ones.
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
    lyapunov: bool = False
    transverse: bool = False
    n_exponents: int = 4
    n_transverse: int = 1
    lyapunov_span: float = 1000.0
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
        check_number("t_transient", self.t_transient, low=0)
        check_number("t_end", self.t_end, low=self.t_transient, low_open=True)
        check_number("lyapunov_span", self.lyapunov_span, low=0)
        check_number("h", self.h, low=0, low_open=True)
        check_integer("record_every", self.record_every, low=1)
        check_integer("n_exponents", self.n_exponents, low=1)
        check_integer("n_transverse", self.n_transverse, low=1)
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
        """A hash of everything that changes the results.  Fields added later (``_LATER``) enter
        it only away from their defaults and only in sweeps whose results they change (those with
        exponents), so folders of plain sweeps written before them keep their key, and an older
        folder with exponents (all transverse exponents, from 16 columns) is never resumed with
        newer points."""
        exponents = self.lyapunov or self.transverse or self.kind == "map"
        d = {k: v for k, v in self.to_dict().items() if k not in _LATER or exponents or v != _LATER[k]}
        text = json.dumps(d, sort_keys=True, default=float)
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


def validate(spec: SweepSpec) -> None:
    """Fail before any work (and before any folder is written) on a spec no point could run:
    unknown parameter or state names, non-finite values, no recording, no Lyapunov span."""
    system = System.load(spec.model)
    for p in (spec.point_list()[0], spec.point_list()[-1]):
        system.check_parameters(make_params(system, spec, p["values"]))
    initial_state(system, spec)
    system.index(spec.state)
    if spec.method == "section":
        system.index(spec.section_state or "d" + spec.state)
    if (spec.lyapunov or spec.transverse or spec.kind == "map") and not spec.lyapunov_span > 0:
        raise ParameterError(f"lyapunov_span={spec.lyapunov_span!r} is invalid with exponents on; allowed: > 0")


