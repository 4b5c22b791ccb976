"""Global continuation of attractors along one parameter (issue 23): the attractor set at each
value (:func:`stickslip.basins.attractors`), the points of one value's attractors reused as
seeds at the next, attractors matched between neighbouring values by object distance (an optimal
assignment, :func:`scipy.optimize.linear_sum_assignment`), births and deaths recorded.  A folder
makes it resumable: each finished value is one JSON file, never recomputed."""
from __future__ import annotations

import hashlib
import inspect
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import linear_sum_assignment

from .basins import Attractor, AttractorSet, attractors
from . import __version__
from .errors import FileFormatError, OutputError, StickSlipError
from .motion import feature_distance
from .support import check_number, dumps, make_folder, to_jsonable, write_text
from .params import Parameters
from .system import System

#: attractors at neighbouring values are one when their distance (relative to their scale) is below this
MATCH = 0.2
#: the folder's own spec file (a folder with other files and without it is refused)
SPEC = "attractors.json"


@dataclass
class AttractorContinuation:
    """Attractor sets along ``name`` (:func:`continue_attractors`): ``values``, ``sets``, per set the
    global ``ids`` of its entries (matched across values; exit classes keep one id per kind),
    ``births`` and ``deaths`` as (id, value) at the first value where an id appears / is gone."""

    name: str
    values: list
    sets: list
    ids: list
    births: list
    deaths: list
    cpu: float
    meta: dict = field(default_factory=dict)

    def fractions(self) -> np.ndarray:
        """(values, ids) fractions of the sampled starts; 0 where an id is absent."""
        out = np.zeros((len(self.values), 1 + max((max(i) for i in self.ids if i), default=-1)))
        for row, (s, ids) in enumerate(zip(self.sets, self.ids)):
            for a, i in zip(s.attractors, ids):
                out[row, i] = a.fraction
        return out

    def entry(self, i: int) -> Attractor | None:
        """The first attractor carrying id ``i``."""
        return next((a for s, ids in zip(self.sets, self.ids) for a, j in zip(s.attractors, ids) if j == i), None)

    def to_dict(self) -> dict:
        return to_jsonable({"name": self.name, "values": self.values, "ids": self.ids, "births": self.births,
                            "deaths": self.deaths, "cpu": self.cpu, "meta": self.meta,
                            "sets": [s.to_dict() for s in self.sets]})

    def __repr__(self) -> str:
        rows = []
        for v, s, ids in zip(self.values, self.sets, self.ids):
            parts = [f"#{i} {a.label} {a.fraction:.0%}" for a, i in zip(s.attractors, ids)]
            rows.append(f"  {self.name} = {v:.6g}: " + "; ".join(parts))
        return (f"AttractorContinuation({len(self.values)} values of {self.name}, {len(self.births)} births, "
                f"{len(self.deaths)} deaths, {self.cpu:.1f} s CPU)\n" + "\n".join(rows))


def distance(a: Attractor, b: Attractor) -> float:
    """How far apart two attractors are, relative to their scale: inf for different kinds; the
    place (equilibrium, orbit average) and period for objects; time averages over spreads for
    chaotic sets; 0 between exit classes of one kind."""
    if a.kind != b.kind:
        return np.inf
    if not a.is_attractor:
        return 0.0
    if a.kind in ("fixed point", "periodic") and a.place is not None and b.place is not None:
        scale = 1.0 + max(float(np.max(np.abs(a.place))), float(np.max(np.abs(b.place))))
        d = float(np.max(np.abs(a.place - b.place))) / scale
        if a.kind == "periodic" and a.period and b.period:
            d = max(d, abs(a.period - b.period) / max(a.period, b.period))
        return d
    if a.mean is None or b.mean is None:
        return np.inf
    return feature_distance(a.mean, a.spread, b.mean, b.spread, a.mean_se, b.mean_se)


def match(prev: list, new: list, prev_ids: list, next_id: int, threshold: float = MATCH,
          exits: dict | None = None) -> tuple[list, int]:
    """Global ids for the attractors ``new``: those of ``prev`` they match (optimal assignment of
    :func:`distance` below ``threshold``), new ids for the rest; an exit class ("unbounded",
    "undecided") takes its kind's id in ``exits`` (kind -> id, filled in here), wherever it was last seen."""
    exits = {} if exits is None else exits
    ids = [-1] * len(new)
    if prev and new:
        cost = np.array([[distance(a, b) for b in new] for a in prev])
        rows, cols = linear_sum_assignment(np.where(np.isfinite(cost), cost, 1e9))
        for r, c in zip(rows, cols):
            if cost[r, c] <= threshold and new[c].is_attractor:
                ids[c] = prev_ids[r]
    for c, a in enumerate(new):
        if not a.is_attractor and a.kind in exits:
            ids[c] = exits[a.kind]
        elif ids[c] < 0:
            ids[c], next_id = next_id, next_id + 1
            if not a.is_attractor:
                exits[a.kind] = ids[c]
    return ids, next_id


def continue_attractors(system: System, params, name: str, values, *, folder: str | Path | None = None,
                        threshold: float = MATCH, quiet: bool = True, **options) -> AttractorContinuation:
    """The attractor set at each of ``values`` of parameter ``name``, matched from value to value.

    Parameters
    ----------
    system, params
        The model and the other parameters.
    name, values
        The parameter continued and its values (in the order given; each value's attractor
        points seed the next).
    folder : path, optional
        Keeps one JSON file per finished value; a rerun resumes (same options required).
    threshold : float
        Matching distance (:func:`distance`) below which two attractors are one.
    options
        Those of :func:`stickslip.basins.attractors` (n, starts, around, size, symmetry,
        budget, ...).
    """
    t_cpu = time.process_time()
    base = Parameters.of(system, params)
    values = check_values(system, base, name, values)
    threshold = check_number("threshold", threshold, low=0, low_open=True)
    store = _Store(folder, system, base, name, values, options) if folder is not None else None
    sets, ids, births, deaths, next_id, exits = [], [], [], [], 0, {}
    for i, v in enumerate(values):
        p = base.replace(**{name: v})
        seeds = [a.point for a in sets[-1].attractors if a.is_attractor and a.point is not None] if sets else None
        s = store.load(i) if store else None
        if s is None:
            s = attractors(system, p, seeds=np.array(seeds) if seeds else None, **options)
            if store:
                store.save(i, s)
        if not quiet:
            print(f"{name} = {v:.6g}: {len(s.attractors)} classes, {s.cpu:.1f} s CPU", flush=True)
        new_ids, next_id = match(sets[-1].attractors if sets else [], s.attractors, ids[-1] if ids else [],
                                 next_id, threshold, exits)
        births += [(j, v) for j in new_ids if i > 0 and j not in ids[-1]]
        deaths += [(j, v) for j in (ids[-1] if ids else []) if j not in new_ids]
        sets.append(s)
        ids.append(new_ids)
    return AttractorContinuation(name, values, sets, ids, births, deaths, time.process_time() - t_cpu,
                                 {"options": to_jsonable(options), "threshold": threshold})


def check_values(system: System, base: Parameters, name: str, values) -> list:
    """``values`` of parameter (or group) ``name`` as floats, each valid over ``base``; a clear error
    for an unknown name, no values, or non-numeric / non-finite ones."""
    base.targets(name)  # a parameter or group name, or a clear error
    try:
        vals = [float(v) for v in np.atleast_1d(np.asarray(values, float))]
    except (TypeError, ValueError):
        vals = [np.nan]
    if not vals or not all(np.isfinite(vals)):
        raise StickSlipError(f"values of {name} must be finite numbers, at least one; got {values!r}")
    for v in vals:
        system.check_parameters(base.replace(**{name: v}))
    return vals


class _Store:
    """One JSON file per finished value in a folder the toolkit made (its spec file names the run)."""

    def __init__(self, folder, system, params, name, values, options):
        self.folder = make_folder(folder)
        resolved = {k: v.default for k, v in inspect.signature(attractors).parameters.items()
                    if v.default is not inspect.Parameter.empty}
        spec = {"format": 1, "version": __version__, "model": system.manifest_hash, "parameters": params.to_dict(),
                "name": name, "values": values, "options": to_jsonable({**resolved, **options})}
        self.key = hashlib.sha256(dumps(spec).encode()).hexdigest()[:16]
        path = self.folder / SPEC
        if path.exists():
            try:
                old = json.loads(path.read_text())
            except (OSError, ValueError) as exc:
                raise FileFormatError(f"{path} is not a readable attractor continuation spec: {exc}") from None
            if not isinstance(old, dict) or old.get("key") != self.key:
                raise OutputError(f"{self.folder} holds an attractor continuation with other options, parameters "
                                  f"or toolkit version ({path}); use another folder")
        elif any(self.folder.iterdir()):
            raise OutputError(f"{self.folder} is not empty and is not an attractor continuation folder: "
                              f"refusing to write into it")
        else:
            write_text(path, dumps({**spec, "key": self.key}, indent=1))

    def _path(self, i: int) -> Path:
        return self.folder / f"value_{i:04d}.json"

    def load(self, i: int) -> AttractorSet | None:
        path = self._path(i)
        if not path.exists():
            return None
        try:
            d = json.loads(path.read_text())
            return AttractorSet.from_dict(d["set"]) if d.get("key") == self.key else None
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            return None  # damaged or foreign: computed again (and rewritten: the folder is the toolkit's)

    def save(self, i: int, s: AttractorSet) -> None:
        write_text(self._path(i), dumps({"key": self.key, "set": s.to_dict()}))
