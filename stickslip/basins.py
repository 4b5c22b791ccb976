"""Attractors and their basins (issue 23): which motions coexist at a parameter point, from which
starts, and which of them is synchronised.

:func:`attractors` samples starts (a box in named states, perturbations of a given size around a
state, or given arrays), decides every start's motion with the evidence loop of
:func:`stickslip.motion.regime` (lanes batches of 8 on both cores, window after window until the
rules of :mod:`stickslip.regimes` decide or the budget is spent; each start decided by its own
evidence) and groups the starts by the invariant object they end on
(:func:`stickslip.motion.same_object`: the same equilibrium; the same periodic orbit by period
and time average; a chaotic set by its time averages and spreads).  "unbounded" and "undecided
at the budget" are classes of their own, never folded into an attractor.  Fractions carry
Wilson 95 % intervals.  :func:`sync_basin_stability` is the basin stability of synchronisation
(Menck et al., Nature Physics 9, 89, 2013); :func:`continue_attractors` follows the set along a
parameter (:mod:`stickslip.attractor_continuation`).  Times are tau.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.stats import binomtest

from .errors import ParameterError, StickSlipError
from .motion import Evidence, Member, decide_starts, object_kind, object_name, same_object, transverse_state
from .regimes import DEFAULT_TOL
from .runs import simulate
from .support import check_integer, check_number, to_jsonable
from .symmetry import group_order, is_equivariant, orbit_average, orbit_deviation, swap_permutation, sync_error
from .system import System

#: the synchronisation error |x_I - x_II| of a synchronous attractor, as a fraction of 1 + max|x|
SYNC_TOL = 1e-6
#: the starts' kinds that are attractors (the others are exit classes)
OBJECTS = ("fixed point", "periodic", "quasi-periodic", "chaotic", "hyperchaotic")
#: a run of at most this many tau samples points on a chaotic reference attractor
SAMPLE_SPAN = 200.0
#: starts decided together (one evidence loop; memory ~6.4 MB per start and window)
CHUNK = 64
#: at most this many starts of one chaotic set (feature group) run exponents, for all of it: one SIMD block
EXPONENT_MEMBERS = 8


@dataclass
class Attractor:
    """One attractor (or exit class) of an :class:`AttractorSet`.

    ``kind``: "fixed point", "periodic", "quasi-periodic", "chaotic", "hyperchaotic", "unbounded" or
    "undecided"; ``label``: the decided label's text; ``count`` of the sampled starts (seeds not
    counted) and ``fraction`` with its Wilson 95 % ``interval``; ``members``: indices of the starts
    (seeds first) that end on it; ``synchronous``: True/False (None without symmetry groups) with
    ``sync_error`` (``|x_I - x_II|`` on it); ``transverse``: the stability of its synchronisation when
    the attractor lies in the manifold ("stable", "unstable" or None, with ``transverse_basis``);
    ``period`` (tau), ``place`` (the equilibrium or the orbit's time average), ``mean``/``spread``/``mean_se``
    (time average, standard deviation and the average's block standard error over the last window:
    a chaotic set's features),
    ``exponents`` (of a chaotic set or torus: mean of the members' own, 1/tau), ``point`` (a state
    on it: seeds the next parameter value), ``after_chaos``: how many of its sampled starts reached
    it after a chaotic phase (lambda1 > 0 resolved over a window: a chaotic transient)."""

    kind: str
    label: str
    count: int
    fraction: float
    interval: tuple
    members: list
    synchronous: bool | None = None
    sync_error: float | None = None
    transverse: str | None = None
    transverse_basis: str = ""
    period: float | None = None
    place: np.ndarray | None = None
    mean: np.ndarray | None = None
    spread: np.ndarray | None = None
    mean_se: np.ndarray | None = None
    exponents: np.ndarray | None = None
    point: np.ndarray | None = None
    basis: str = ""
    after_chaos: int = 0

    @property
    def is_attractor(self) -> bool:
        return self.kind in OBJECTS

    def to_dict(self) -> dict:
        return to_jsonable(self.__dict__)

    @classmethod
    def from_dict(cls, d: dict) -> "Attractor":
        arrays = ("place", "mean", "spread", "mean_se", "exponents", "point")
        return cls(**{k: (None if d.get(k) is None else np.asarray(d[k], float)) if k in arrays else
                      tuple(d[k]) if k == "interval" else d[k] for k in cls.__dataclass_fields__ if k in d})

    def summary(self) -> str:
        lo, hi = self.interval
        sync = {True: ", synchronous", False: ", not synchronous", None: ""}[self.synchronous]
        trans = f" (synchronisation {self.transverse})" if self.transverse else ""
        chaos = f"; {self.after_chaos} of {self.count} after a chaotic transient" if self.after_chaos else ""
        return f"{self.fraction:6.1%} [{lo:.1%}, {hi:.1%}]  {self.label}{sync}{trans}{chaos}"


@dataclass
class AttractorSet:
    """What coexists at one parameter point (:func:`attractors`): ``attractors`` (largest fraction
    first, exit classes included), the number of sampled starts ``n`` and of seeds ``n_seeds``, the
    ``sampler`` in words, the ``budget`` and longest ``span`` per start (tau), ``stopped``, ``cpu``
    seconds, ``meta`` (parameters, options) and each sampled start's span ``spans`` (tau)."""

    attractors: list
    n: int
    n_seeds: int
    sampler: str
    budget: float
    span: float
    stopped: str
    cpu: float
    meta: dict = field(default_factory=dict)
    spans: list = field(default_factory=list)  # tau each sampled start ran

    @property
    def fractions(self) -> dict:
        """``{"#i label": fraction}`` in the order of ``attractors`` (the index keeps two attractors
        with one label, e.g. mirror-image orbits, apart)."""
        return {f"#{i} {a.label}": a.fraction for i, a in enumerate(self.attractors)}

    def to_dict(self) -> dict:
        return to_jsonable({**{k: v for k, v in self.__dict__.items() if k != "attractors"},
                            "attractors": [a.to_dict() for a in self.attractors]})

    @classmethod
    def from_dict(cls, d: dict) -> "AttractorSet":
        return cls(**{**{k: d[k] for k in cls.__dataclass_fields__ if k in d},
                      "attractors": [Attractor.from_dict(a) for a in d["attractors"]]})

    def __repr__(self) -> str:
        rows = "\n".join("  " + a.summary() for a in self.attractors)
        return (f"AttractorSet({len([a for a in self.attractors if a.is_attractor])} attractor(s) from {self.n} "
                f"starts ({self.sampler}); budget {self.budget:.6g} tau per start, {self.stopped}; "
                f"{self.cpu:.1f} s CPU)\n{rows}")


def wilson_interval(k: int, n: int) -> tuple[float, float]:
    """The Wilson score 95 % interval of a fraction k / n (scipy.stats.binomtest)."""
    if n == 0:
        return (0.0, 1.0)
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    return (float(ci.low), float(ci.high))


def sample_starts(system: System, starts=None, *, around="zero", size: float = 1e-3, symmetry: str | None = None,
                  n: int = 64, seed: int = 0) -> tuple[np.ndarray, str]:
    """Starts of an attractor search and the sampler in words.

    Parameters
    ----------
    starts : dict, array or None
        ``{state: (low, high)}``: uniform in that box (other states at ``around``); an array
        (m, n_states): those starts; None: ``around`` plus uniform perturbations in ``[-size, size]``
        in every state.
    around : "zero", vector or dict
        The state perturbed (``"zero"``: the paper's start).
    symmetry : None, "symmetric" or "antisymmetric"
        Perturbations kept on the synchronisation manifold (d + P d) / 2 or off it (d - P d) / 2
        (P swaps the identical subsystems; for more, the orbit average and the deviation from it,
        :func:`stickslip.symmetry.orbit_average`); None: generic.
    n, seed
        Number of starts drawn, and the generator's seed.
    """
    center = system.check_state(None if isinstance(around, str) and around == "zero" else around, "around")
    if isinstance(around, str) and around != "zero":
        raise StickSlipError(f"around must be 'zero', a state vector or a dict of states; got {around!r}")
    if starts is not None and not isinstance(starts, dict):
        try:
            arr = np.asarray(starts, float)
        except (TypeError, ValueError):
            raise StickSlipError(f"starts must be a dict of state ranges or a numeric array; got {starts!r}") from None
        if arr.ndim != 2 or arr.shape[1] != system.n_states or arr.shape[0] < 1 or not np.all(np.isfinite(arr)):
            raise StickSlipError(f"starts must be a finite array of shape (m >= 1, {system.n_states}); got shape "
                                 f"{arr.shape}")
        return arr.copy(), f"{arr.shape[0]} given starts"
    n = check_integer("n", n, low=1, high=100_000)
    rng = np.random.default_rng(check_integer("seed", seed, low=0))
    if isinstance(starts, dict):
        return _box(system, starts, center, n, rng)
    size = check_number("size", size, low=0, low_open=True)
    d = rng.uniform(-size, size, (n, system.n_states))
    if symmetry is not None:
        if symmetry not in ("symmetric", "antisymmetric") or not system.groups:
            raise StickSlipError(f"symmetry must be None, 'symmetric' or 'antisymmetric' (and the model needs "
                                 f"symmetry groups); got {symmetry!r}")
        perm, order = swap_permutation(system.state_names, system.groups), group_order(system.state_names, system.groups)
        d = (orbit_average if symmetry == "symmetric" else orbit_deviation)(d.T, perm, order).T
    what = "the zero state" if isinstance(around, str) else "the given state"
    return center + d, f"{n} {symmetry or 'generic'} perturbations in [-{size:g}, {size:g}] around {what}"


def _box(system: System, box: dict, center: np.ndarray, n: int, rng) -> tuple[np.ndarray, str]:
    names = system.state_names
    out = np.tile(center, (n, 1))
    for name, bounds in box.items():
        if name not in names:
            raise StickSlipError(f"starts: {name!r} is not a state of the model; states: {', '.join(names)}")
        if not isinstance(bounds, (tuple, list)) or len(bounds) != 2:
            raise StickSlipError(f"starts[{name!r}] must be (low, high); got {bounds!r}")
        lo, hi = (check_number(f"starts[{name!r}]", b) for b in bounds)
        if not hi > lo:
            raise StickSlipError(f"starts[{name!r}] must be (low, high) with high > low; got {bounds!r}")
        out[:, names.index(name)] = rng.uniform(lo, hi, n)
    text = ", ".join(f"{k} in [{v[0]:g}, {v[1]:g}]" for k, v in box.items())
    return out, f"{n} starts uniform in the box {text}"


def attractors(system: System, params=None, *, starts=None, around="zero", size: float = 1e-3,
               symmetry: str | None = None, n: int = 64, seeds=None, budget: float = 2e4, window: float = 1000.0,
               h: float = 1e-3, record_every: int = 10, section=None, tol: float = DEFAULT_TOL, box: float | None = None,
               chaos_span: float | None = None, n_exponents: int = 3, seed: int = 0,
               cvodes_check: bool = False) -> AttractorSet:
    """Which motions coexist at ``params``, and the fraction of starts that ends on each.

    Parameters
    ----------
    system, params
        The model and its parameters (names or group names over the defaults).
    starts, around, size, symmetry, n, seed
        The sampler (:func:`sample_starts`): a box ``{state: (low, high)}``, given starts, or ``n``
        perturbations of max size ``size`` around ``around``.
    seeds : array (k, n_states), optional
        Extra starts (e.g. points of the attractors at a neighbouring parameter) that help find
        attractors; they are decided and grouped but not counted in the fractions.
    budget, window, h, record_every, section, tol, box, chaos_span, n_exponents
        The evidence options of :func:`stickslip.regime` (tau, 1/tau); every start is decided by
        its own evidence, at most ``budget`` tau.
    cvodes_check : bool
        Decide the first start left undecided with windows outside RK4's stability region again
        from its start by CVODES, with its own exponents (~4 ms CPU per tau: at V0 = 0.002 it doubled
        a 16-start set's cost); its finding is added to the undecided class's label and ``meta["cvodes"]``.

    Returns
    -------
    AttractorSet
        The attractors with their objects, fractions and intervals, the exit classes "unbounded"
        and "undecided", and the cost.
    """
    t_cpu = time.process_time()
    if not isinstance(cvodes_check, bool):
        raise ParameterError(f"cvodes_check={cvodes_check!r} is invalid; allowed: True or False")
    xs, sampler = sample_starts(system, starts, around=around, size=size, symmetry=symmetry, n=n, seed=seed)
    extra = [] if seeds is None else [system.check_state(x, "seeds[i]") for x in np.atleast_2d(seeds)]
    ctx, ms, stopped = _decide(system, params, extra + list(xs), [], budget=budget, window=window, h=h,
                               record_every=record_every, section=section, tol=tol, box=box, chaos_span=chaos_span,
                               n_exponents=n_exponents)
    classes = classify_members(ctx, ms, len(extra))
    check = _check_flagged(system, params, ms[len(extra):], list(xs), len(extra), classes, dict(
        budget=budget, window=window, h=h, record_every=record_every, section=section, tol=tol, box=box,
        chaos_span=chaos_span, n_exponents=n_exponents)) if cvodes_check else None
    return AttractorSet(classes, len(xs), len(extra), sampler, ctx.budget, max(m.t for m in ms), stopped,
                        time.process_time() - t_cpu,
                        {"parameters": dict(zip(system.parameter_names, map(float, ctx.p))), "h": ctx.h,
                         "box": ctx.box, "seed": seed, "synchronous_starts": ctx.synchronous,
                         "section": list(ctx.section), "cvodes": check},
                        [m.t for m in ms[len(extra):]])


def _check_flagged(system: System, params, ms: list[Member], starts: list, n_seeds: int, classes: list,
                   options: dict) -> dict | None:
    """The first sampled start (``ms``, ``starts``: after the ``n_seeds`` seeds) left undecided whose
    windows left RK4's stability region, decided again from its start by CVODES (as
    :func:`stickslip.regime` checks a flagged label; exponents from CVODES's sensitivities).  What
    CVODES finds is added to the undecided class's label and returned (the start's index among the
    sampled ones, label, span, why it stopped, CPU s); the class stays undecided: one start is not a basin."""
    i = next((i for i, m in enumerate(ms) if not m.settled and
              not ((m.evidence or {}).get("stiffness") or {}).get("inside", True)), None)
    if i is None:
        return None
    t_cpu = time.process_time()
    _, (c,), stopped = decide_starts(system, params, [starts[i]], pooled=True, method="cvodes", **options)
    found = c.label.text if c.settled and c.label is not None else "undecided"
    out = {"start": i, "label": found, "settled": c.settled, "span": c.t, "stopped": stopped,
           "cpu": time.process_time() - t_cpu}
    for a in classes:
        if a.kind == "undecided" and ms[i].index in a.members:
            a.label += f"; CVODES from sampled start {i}: {found} (to tau = {c.t:.6g})"
    return out


def _decide(system: System, params, starts: list, known: list, **options) -> tuple[Evidence, list[Member], str]:
    """Each start decided by its own evidence (:func:`stickslip.motion.decide_starts`: escaping runs
    on, chaos must last to the budget, the exponents of a chaotic set from :data:`EXPONENT_MEMBERS`
    of its starts), in chunks of :data:`CHUNK` (bounded memory); stable orbits found in one chunk
    (or passed in ``known``) are reused by the next."""
    ms, stops = [], []
    for k in range(0, len(starts), CHUNK):
        ctx, part, stopped = decide_starts(system, params, starts[k:k + CHUNK], pooled=False, settle_escape=False,
                                           chaos_to_budget=True, known=known,
                                           exponent_members=EXPONENT_MEMBERS, **options)
        for m in part:
            m.index += k
        ms, known = ms + part, ctx.known
        stops.append(stopped)
    stopped = stops[0] if len(stops) == 1 else f"{len(stops)} chunks of up to {CHUNK} starts: " + "; ".join(stops)
    return ctx, ms, stopped


def _kind(m: Member) -> str:
    return object_kind(m) if m.settled else "undecided"


def classify_members(ctx: Evidence, ms: list[Member], n_seeds: int = 0) -> list[Attractor]:
    """Group the decided members by the object they end on (:func:`stickslip.motion.same_object`);
    unsettled members form the class "undecided", unbounded ones "unbounded".  The first
    ``n_seeds`` members are seeds: grouped, not counted."""
    groups: list[list[Member]] = []
    for m in ms:
        g = next((g for g in groups if _kind(g[0]) == _kind(m) and
                  (_kind(m) not in OBJECTS or same_object(g[0], m))), None)
        if g is None:
            groups.append([m])
        else:
            g.append(m)
    n = len(ms) - n_seeds
    out = [_attractor(ctx, g, sum(1 for m in g if m.index >= n_seeds), n, n_seeds) for g in groups]
    return sorted(out, key=lambda a: (not a.is_attractor, -a.count))


def _attractor(ctx: Evidence, g: list[Member], count: int, n: int, n_seeds: int) -> Attractor:
    m = next((x for x in g if x.orbit is not None), g[0])
    kind = _kind(m)
    est = [x.estimate("exponents") for x in g] if kind in ("chaotic", "hyperchaotic", "quasi-periodic") else []
    est = [e[0] for e in est if e is not None]  # an object's are its transient's: not shown
    a = Attractor(kind, _name(kind, g, ctx.system.state_names), count, count / n if n else 0.0,
                  wilson_interval(count, n), [x.index for x in g], period=m.period, place=m.place, mean=m.mean,
                  spread=m.spread, mean_se=m.mean_se, exponents=np.mean(est, axis=0) if est else None, point=m.x.copy(),
                  basis=m.label.basis if m.label is not None else "",
                  after_chaos=sum(1 for x in g if x.chaotic_since is not None and x.index >= n_seeds))
    if ctx.system.groups and a.is_attractor:
        _synchronisation(ctx, a, g)
    return a


def _name(kind: str, g: list[Member], names) -> str:
    if kind == "undecided":
        seen = sorted({x.label.text if x.label else "no evidence yet" for x in g})
        return "undecided at the budget (provisional: " + "; ".join(seen[:3]) + (" ..." if len(seen) > 3 else "") + ")"
    if kind in ("fixed point", "periodic"):
        return object_name(g[0], names)
    return g[0].label.text


def _synchronisation(ctx: Evidence, a: Attractor, g: list[Member]) -> None:
    """Whether the attractor is synchronous (its sync error within :data:`SYNC_TOL` of the scale)
    and, when it is, whether its synchronisation is stable (anti-phase eigenvalues, multipliers or
    transverse exponent)."""
    names, groups = ctx.system.state_names, ctx.system.groups
    m = g[0]
    if a.kind == "fixed point" and a.place is not None:
        err, scale = float(sync_error(names, groups, a.place[None, :])[0]), 1.0 + float(np.max(np.abs(a.place)))
    elif m.orbit is not None:
        err, scale = (0.0 if m.orbit.synchronous else np.inf), 1.0
    else:
        err, scale = max(x.sync or 0.0 for x in g), 1.0 + float(np.max(np.abs(m.mean)))
    a.sync_error = float(err) if np.isfinite(err) else None
    a.synchronous = bool(ctx.synchronous or err <= SYNC_TOL * scale)
    if a.synchronous:
        state, basis = transverse_state(ctx, m.label, g)
        a.transverse = None if state == "undecided" and not ctx.synchronous else state
        a.transverse_basis = basis


@dataclass
class BasinStability:
    """The basin stability of a synchronous attractor (:func:`sync_basin_stability`): the
    ``reference`` attractor (decided from the synchronous start), and per perturbation size a row
    with the starts ``n``, how many ``returned`` to it (same object, synchronous), the ``fraction``
    with its Wilson 95 % ``interval`` and where the others went (``elsewhere``: a list of label, count
    and whether synchronous)."""

    reference: Attractor | None
    rows: list
    budget: float
    cpu: float
    meta: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return to_jsonable({"reference": None if self.reference is None else self.reference.to_dict(),
                            "rows": self.rows, "budget": self.budget, "cpu": self.cpu, "meta": self.meta})

    def __repr__(self) -> str:
        if self.reference is None:
            return f"BasinStability(no synchronous attractor decided: {self.meta.get('reason', '')})"
        rows = "\n".join(f"  size {r['size']:.3g}: {r['returned']} of {r['n']} return = {r['fraction']:.1%} "
                         f"[{r['interval'][0]:.1%}, {r['interval'][1]:.1%}]" for r in self.rows)
        return (f"BasinStability(of {self.reference.label}; budget {self.budget:.6g} tau per start; "
                f"{self.cpu:.1f} s CPU)\n{rows}")


def sync_basin_stability(system: System, params=None, *, size=1e-3, n: int = 64, around="zero",
                         budget: float = 2e4, window: float = 1000.0, h: float = 1e-3, record_every: int = 10,
                         section=None, tol: float = DEFAULT_TOL, box: float | None = None, chaos_span: float | None = None,
                         n_exponents: int = 3, seed: int = 0) -> BasinStability:
    """The fraction of generic perturbations of max size ``size`` (a number or a sequence: the
    curve) from points on the synchronous attractor that return to it (Menck et al. 2013).

    The synchronous attractor is what the exactly synchronous start ``around`` (default the zero
    state) settles on, decided in the synchronisation manifold; the perturbed starts are points on
    it (the equilibrium; random phases of the orbit; random samples of a chaotic set over
    :data:`SAMPLE_SPAN` tau) plus uniform perturbations in ``[-size, size]`` in every state, each
    decided by its own evidence (the evidence options are those of :func:`attractors`).  A start
    returns when it ends on the same object with synchronisation error within :data:`SYNC_TOL`.
    The subsystems must be identical at ``params``.
    """
    t_cpu = time.process_time()
    if not system.groups:
        raise StickSlipError("sync_basin_stability needs a model with symmetry groups (identical subsystems)")
    sizes = [check_number("size", s, low=0, low_open=True) for s in np.atleast_1d(np.asarray(size, object))]
    if not sizes:
        raise StickSlipError("size must be a number or a non-empty sequence of numbers")
    n = check_integer("n", n, low=1, high=100_000)
    rng = np.random.default_rng(check_integer("seed", seed, low=0))
    if not is_equivariant(system, system.check_parameters(params)):
        raise StickSlipError("sync_basin_stability needs identical subsystems at these parameters (f(Px) = P f(x)); "
                             "set the I and II parameters equal")
    x_ref = system.check_state(None if isinstance(around, str) and around == "zero" else around, "around")[None, :]
    if float(sync_error(system.state_names, system.groups, x_ref)[0]) != 0.0:
        raise StickSlipError("around must be an exactly synchronous state (subsystem I equal to subsystem II)")
    kw = dict(budget=budget, window=window, h=h, record_every=record_every, section=section, tol=tol, box=box,
              chaos_span=chaos_span, n_exponents=n_exponents)
    ctx, (ref,), _ = _decide(system, params, list(x_ref), [], **kw)
    meta = {"parameters": dict(zip(system.parameter_names, map(float, ctx.p))), "seed": seed, "h": ctx.h,
            "box": ctx.box}
    if not ref.settled or _kind(ref) not in OBJECTS:
        return BasinStability(None, [], ctx.budget, time.process_time() - t_cpu,
                              {**meta, "reason": ref.label.text if ref.label else "no evidence"})
    reference = classify_members(ctx, [ref])[0]
    points = _points_on(ctx, ref, n, rng)
    rows = []
    for s in sizes:
        starts = points + rng.uniform(-s, s, points.shape)
        c2, ms, _ = _decide(system, ctx.p, list(starts), ctx.known, **kw)
        back = [m for m in ms if _kind(m) == _kind(ref) and same_object(ref, m) and _returned_sync(c2, m)]
        others = [{"label": a.label, "count": a.count, "synchronous": a.synchronous}
                  for a in classify_members(c2, [m for m in ms if m not in back])]
        rows.append({"size": s, "n": n, "returned": len(back), "fraction": len(back) / n,
                     "interval": wilson_interval(len(back), n), "elsewhere": others})
    return BasinStability(reference, rows, ctx.budget, time.process_time() - t_cpu, meta)


def _returned_sync(ctx: Evidence, m: Member) -> bool:
    a = classify_members(ctx, [m])[0]
    return bool(a.synchronous)


def _points_on(ctx: Evidence, ref: Member, n: int, rng) -> np.ndarray:
    """``n`` states on the reference attractor: its equilibrium, random phases of its orbit, or
    random samples of a run on it."""
    if _kind(ref) == "fixed point":
        return np.tile(ref.place, (n, 1))
    span = ref.orbit.period if ref.orbit is not None else SAMPLE_SPAN
    x0 = ref.orbit.x0 if ref.orbit is not None else ref.x
    steps = max(1, int(round(span / ctx.h)))
    run = simulate(ctx.system, ctx.p, x0=x0, t_end=steps * ctx.h, h=ctx.h, record_every=1, quiet=True)
    return run.x[rng.integers(0, len(run.t) - 1, n)]
