"""The synchronisation chart: where steady sliding is stable, per block, in two parameters.

:func:`sync_chart` evaluates the equilibrium (steady sliding for the paper model) on a grid of
the two parameters (natural continuation along the first one, row by row) and counts the
unstable eigenvalues of its in-phase and anti-phase blocks.  Every change of a count between
neighbouring cells that the curves found so far do not explain (fewer curves of that block within
one cell than pairs crossing; a located crossing is skipped when a curve of the same block and
kind passes within 1.5 cells with a frequency within 2 %) is located by a one-parameter :func:`continuation` between the
two cells and continued in both parameters (:func:`stickslip.codim2.continue_hopf` /
``continue_fold``), once per crossing pair.  Regions are the connected components of cells with
the same stability (in-phase, anti-phase); the curves are their boundaries, computed to the
continuation's tolerance, while a region's extent is known to one cell.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import ndimage

from .codim2 import Codim2Curve, CurveOptions, continue_fold, continue_hopf
from .equilibria import continuation, fixed_points
from .errors import ConvergenceError, ParameterError, StickSlipError
from .params import Parameters
from .support import check_integer, check_number, html_pre

#: region codes: 2 * (in-phase unstable) + (anti-phase unstable); a plain system uses 0 and 3
LABELS = {0: "stable in both blocks", 1: "stable in-phase, unstable anti-phase",
          2: "unstable in-phase, stable anti-phase", 3: "unstable in both blocks", -1: "no equilibrium found"}
PLAIN_LABELS = {0: "stable", 3: "unstable", -1: "no equilibrium found"}


@dataclass
class SyncChart:
    """The chart in (``names[0]``, ``names[1]``).

    ``grid`` (two arrays): the cell centres; ``codes`` (n1, n0): region code per cell (rows: the
    second parameter; see :data:`LABELS`); ``counts``: {block: (n1, n0) unstable eigenvalues};
    ``curves``: the Hopf and fold curves; ``regions``: one dict per connected region ({"code",
    "label", "cells", "fraction", name: [lo, hi] per parameter, "point": a cell centre inside});
    ``log``: whether the second axis is logarithmic; ``seconds``: wall time; ``notes``: the stability
    changes whose curve was not continued (a failed continuation, or ``max_curves`` reached), and why."""

    names: tuple[str, str]
    grid: tuple[np.ndarray, np.ndarray]
    codes: np.ndarray
    counts: dict
    curves: list[Codim2Curve]
    regions: list[dict]
    log: bool
    plain: bool
    seconds: float
    notes: list = field(default_factory=list)  # stability changes whose curve was not continued, and why

    def stable_everywhere(self) -> list[dict]:
        """The regions where the equilibrium is stable (in both blocks)."""
        return [r for r in self.regions if r["code"] == 0]

    def __repr__(self) -> str:
        a, b = self.names
        lines = [f"SyncChart in ({a}, {b}): {self.codes.shape[1]} x {self.codes.shape[0]} cells, "
                 f"{len(self.curves)} curves, {len(self.regions)} regions, {self.seconds:.1f} s"]
        for c in self.curves:
            lines.append(f"  {c.kind} curve ({c.block or 'whole system'}): {len(c.values)} points, "
                         f"{len(c.special)} codim-2 points")
        lines += [f"  not continued: {n}" for n in self.notes]
        for r in self.regions:
            lines.append(f"  region {r['label']}: {r['fraction']:.1%} of the cells, {a} {r[a][0]:.4g} .. {r[a][1]:.4g}, "
                         f"{b} {r[b][0]:.4g} .. {r[b][1]:.4g}")
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        return html_pre(repr(self))

    def to_dict(self) -> dict:
        a, b = self.names
        return {"names": list(self.names), a: self.grid[0].tolist(), b: self.grid[1].tolist(), "log": self.log,
                "codes": self.codes.tolist(), "labels": {str(k): v for k, v in self._labels().items()},
                "counts": {str(k): v.tolist() for k, v in self.counts.items()},
                "curves": [c.to_dict() for c in self.curves], "regions": self.regions,
                "stable_everywhere": self.stable_everywhere(), "seconds": self.seconds, "notes": self.notes}

    def _labels(self) -> dict:
        return PLAIN_LABELS if self.plain else LABELS


def _axis(lo: float, hi: float, n: int, log: bool) -> np.ndarray:
    return np.geomspace(lo, hi, n) if log else np.linspace(lo, hi, n)


def _grid(system, params, names, ga, gb, groups, guess):
    """Equilibria on the grid: states (n1, n0, n) (NaN where none) and unstable counts per block."""
    a, b = names
    X = np.full((len(gb), len(ga), system.n_states), np.nan)
    counts: dict = {}
    for i, vb in enumerate(gb):
        seed = guess
        for j, va in enumerate(ga):
            fps = fixed_points(system, params.replace(**{a: float(va), b: float(vb)}), guesses=[seed], groups=groups)
            if not fps:
                continue
            fp = fps[0]
            seed = fp.x
            X[i, j] = fp.x
            blocks = ({None: fp.eigenvalues} if fp.in_phase_eigenvalues is None else
                      {"in-phase": fp.in_phase_eigenvalues, "anti-phase": fp.anti_phase_eigenvalues})
            for key, ev in blocks.items():
                counts.setdefault(key, np.full((len(gb), len(ga)), -1))[i, j] = int(np.count_nonzero(ev.real > 0))
    return X, counts


def _codes(counts: dict) -> np.ndarray:
    if None in counts:
        c = counts[None]
        return np.where(c < 0, -1, np.where(c > 0, 3, 0))
    ci, ca = counts["in-phase"], counts["anti-phase"]
    return np.where((ci < 0) | (ca < 0), -1, 2 * (ci > 0) + (ca > 0))


def _regions(codes, names, ga, gb, labels) -> list[dict]:
    out = []
    a, b = names
    for code in sorted(set(codes.ravel().tolist())):
        lab, n = ndimage.label(codes == code)
        for k in range(1, n + 1):
            ii, jj = np.nonzero(lab == k)
            c = len(ii) // 2
            out.append({"code": int(code), "label": labels[int(code)], "cells": int(len(ii)),
                        "fraction": len(ii) / codes.size, a: [float(ga[jj.min()]), float(ga[jj.max()])],
                        b: [float(gb[ii.min()]), float(gb[ii.max()])],
                        "point": {a: float(ga[jj[c]]), b: float(gb[ii[c]])}})
    return out


class _Seeder:
    """Locates the count changes between neighbouring cells and continues the unexplained ones."""

    def __init__(self, system, params, names, ga, gb, log, opts, groups, max_curves) -> None:
        self.system, self.params, self.names = system, params, names
        self.ga, self.gb, self.log, self.opts, self.groups = ga, gb, log, opts, groups
        self.max_curves = max_curves
        self.curves: list[Codim2Curve] = []
        self.notes: list[str] = []

    def scaled(self, va, vb) -> np.ndarray:
        """Cell coordinates (fractional indices) of parameter values."""
        ga, gb = self.ga, self.gb
        ia = np.interp(va, ga, np.arange(len(ga)))
        ib = np.interp(np.log(vb) if self.log else vb, np.log(gb) if self.log else gb, np.arange(len(gb)))
        return np.stack([ia, ib], axis=-1)

    def explained(self, kind, block, where, omega) -> bool:
        for c in self.curves:
            if c.kind != kind or c.block != block:
                continue
            d = np.linalg.norm(self.scaled(c.values[:, 0], c.values[:, 1]) - where, axis=1)
            i = int(np.argmin(d))
            if d[i] <= 1.5 and (kind == "fold" or abs(c.omega[i] - omega) <= 0.02 * omega):
                return True
        return False

    def nearby(self, block, where) -> int:
        """How many curves of ``block`` pass within one cell of ``where``."""
        return sum(1 for c in self.curves if c.block == block and
                   np.min(np.linalg.norm(self.scaled(c.values[:, 0], c.values[:, 1]) - where, axis=1)) <= 1.0)

    def scan(self, X, counts: dict) -> None:
        """Seed a curve at every count change between neighbouring cells not yet explained."""
        for key, cnt in counts.items():
            n1, n0 = cnt.shape
            for i in range(n1):
                for j in range(n0):
                    for di, dj in ((0, 1), (1, 0)):
                        if i + di >= n1 or j + dj >= n0 or min(cnt[i, j], cnt[i + di, j + dj]) < 0:
                            continue
                        change = abs(int(cnt[i, j]) - int(cnt[i + di, j + dj]))
                        mid = np.array([j + dj / 2, i + di / 2])
                        if change and self.nearby(key, mid) < math.ceil(change / 2):
                            self.seed(X, i, j, di, dj)

    def seed(self, X, i, j, di, dj) -> None:
        """The change between cell (i, j) and (i + di, j + dj)."""
        a, b = self.names
        ga, gb = self.ga, self.gb
        at = self.params.replace(**{a: float(ga[j]), b: float(gb[i])})
        free, v0, v1 = (a, ga[j], ga[j + dj]) if dj else (b, gb[i], gb[i + di])
        c = continuation(self.system, at, free, float(v0), float(v1), n=2, guess=X[i, j], tol=1e-9 * abs(v1 - v0),
                         groups=self.groups)
        for rec in c.bifurcations:
            omegas = [2 * math.pi * f for f in rec.get("frequencies", [rec["frequency"]])] or [rec["omega"]]
            for om in (omegas if rec["type"] == "hopf" else [0.0]):
                where = self.scaled(rec[free] if dj else ga[j], gb[i] if dj else rec[free])
                if self.explained(rec["type"], rec["subspace"], where, om):
                    continue
                if len(self.curves) >= self.max_curves:
                    self.notes.append(f"{rec['type']} at {free} = {rec[free]:.8g}: not continued (max_curves = "
                                      f"{self.max_curves} reached)")
                    continue
                point = {**rec, "omega": om}
                go = continue_hopf if rec["type"] == "hopf" else continue_fold
                try:
                    self.curves.append(go(self.system, at, point, self.names, options=self.opts,
                                          groups=self.groups, guess=X[i, j]))
                except StickSlipError as exc:
                    self.notes.append(f"{rec['type']} at {free} = {rec[free]:.8g}: {exc}")


def sync_chart(system, params, name_a: str, range_a: tuple[float, float], name_b: str, range_b: tuple[float, float],
               *, grid: tuple[int, int] = (41, 31), log: bool | None = None, options: CurveOptions | None = None,
               groups=None, max_curves: int = 24, guess=None) -> SyncChart:
    """Hopf and fold curves of the equilibrium in two parameters and the regions they bound.

    Parameters
    ----------
    system : System
    params : Parameters or dict
        The other parameters.
    name_a, range_a : str, (float, float)
        The first parameter (e.g. ``V0``) and its range (dimensionless).
    name_b, range_b : str, (float, float)
        The second parameter (e.g. ``k``) and its range.
    grid : (int, int)
        Cells along the two parameters (each at least 3).
    log : bool, optional
        Second axis logarithmic (default: when range_b spans a factor of 100 or more).
    options : CurveOptions, optional
        For the curves (``bounds`` and ``log`` are set from the chart).
    groups : list or False, optional
        Synchronisation groups (default ``system.groups``).
    max_curves : int
        At most this many curves are continued.
    guess : state, optional
        Newton guess of the equilibrium at the start of each grid row (default zeros).

    Returns
    -------
    SyncChart
    """
    t0 = time.perf_counter()
    params = Parameters.of(system, params)  # Parameters, a dict of names or None (else a clear error)
    names = (name_a, name_b)
    (lo_a, hi_a), (lo_b, hi_b), (n0, n1), log = _checked(names, range_a, range_b, grid, log, max_curves)
    opts = replace(options or CurveOptions(), bounds={name_a: (lo_a, hi_a), name_b: (lo_b, hi_b)},
                   log=(name_b,) if log else ()).checked(names)
    groups = system.groups if groups is None else (groups or False)
    ga, gb = _axis(lo_a, hi_a, n0, False), _axis(lo_b, hi_b, n1, log)
    guess = np.zeros(system.n_states) if guess is None else system.check_state(guess, "guess")
    X, counts = _grid(system, params, names, ga, gb, groups, guess)
    if not counts:
        raise ConvergenceError(f"no equilibrium found anywhere on the {n0} x {n1} grid")
    seeder = _Seeder(system, params, names, ga, gb, log, opts, groups, max_curves)
    seeder.scan(X, counts)
    codes = _codes(counts)
    plain = None in counts
    regions = _regions(codes, names, ga, gb, PLAIN_LABELS if plain else LABELS)
    return SyncChart(names, (ga, gb), codes, counts, seeder.curves, regions, log, plain, time.perf_counter() - t0,
                     seeder.notes)


def _checked(names, range_a, range_b, grid, log, max_curves):
    """The two ranges, the grid and the log switch, checked (ParameterError naming a bad one)."""
    if names[0] == names[1]:
        raise ParameterError(f"the chart needs two different parameters; got {names[0]!r} twice")
    ranges = []
    for nm, rng in zip(names, (range_a, range_b)):
        lo, hi = (check_number(f"{nm} range", v) for v in _pair(nm, rng))
        if not lo < hi:
            raise ParameterError(f"range of {nm} ({lo:g}, {hi:g}) is invalid; allowed: lo < hi")
        ranges.append((lo, hi))
    cells = tuple(check_integer(f"grid[{i}]", g, low=3, high=1000) for i, g in enumerate(_pair("grid", grid)))
    check_integer("max_curves", max_curves, low=0, high=1000)
    lo_b, hi_b = ranges[1]
    log = bool(lo_b > 0 and hi_b / lo_b >= 100) if log is None else bool(log)
    if log and lo_b <= 0:
        raise ParameterError(f"log axis needs a positive range of {names[1]}; got ({lo_b:g}, {hi_b:g})")
    return ranges[0], ranges[1], cells, log


def _pair(name, value) -> tuple:
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise ParameterError(f"{name}={value!r} is invalid; allowed: two numbers (lo, hi)") from None
    return lo, hi


__all__ = ["SyncChart", "sync_chart", "LABELS"]
