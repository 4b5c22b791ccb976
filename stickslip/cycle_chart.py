"""Transverse stability of synchronous cycles in two parameters, sampled (not continued).

A synchronous cycle (x_I = x_II) of identical subsystems has in-phase Floquet multipliers (those
of the motion within the synchronisation manifold) and anti-phase ones (transverse).
:func:`transverse_chart` takes the cycles of a branch in the first parameter (each a
:class:`~stickslip.orbits.PeriodicOrbit`, e.g. ``continue_orbit(...).orbits``), re-solves each by
shooting (:func:`~stickslip.orbits.periodic_orbit`, seeded by the orbit itself) at every value of
a second parameter, and counts its anti-phase multipliers outside the unit circle.  Where the
count changes between two values the crossing is bisected (in log for a log axis) to ``rtol``,
and typed by the crossing multiplier: +1 (``branch_point``, a symmetry-breaking
pitchfork of cycles), -1 (``period_doubling``) or a complex pair (``neimark_sacker``).  The
curves of transverse-stability loss are thus sampled at the branch's cycles: between two
cycles nothing is known, and two crossings between the same two values of the second parameter
that leave the count unchanged are not seen.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .errors import ConvergenceError, ParameterError
from .orbits import CycleBranch, cycles_from_hopf, parameter_mask, periodic_orbit
from .params import Parameters
from .support import check_integer, check_number, html_pre


@dataclass
class TransverseChart:
    """Transverse stability of the cycles ``values_a`` (one per cycle) over ``values_b``.

    ``periods`` (n_a,); ``in_phase_stable`` (n_a,): every in-phase multiplier but the trivial
    one inside; ``outside`` (n_a, n_b): anti-phase multipliers outside the unit circle (-1 where
    shooting failed); ``max_modulus`` (n_a, n_b): the largest anti-phase modulus;
    ``in_phase_change`` (n_a,): the largest change over ``values_b`` of the sorted moduli of the
    in-phase multipliers (0 to round-off when the second parameter does not act within the
    synchronisation manifold, as k for the paper model: then the in-phase fold and NS of the
    branch are lines in the second parameter);
    ``crossings``: {"type", name_a, name_b, "multiplier": [re, im], "converged"}; ``seconds``."""

    names: tuple[str, str]
    values_a: np.ndarray
    values_b: np.ndarray
    periods: np.ndarray
    in_phase_stable: np.ndarray
    outside: np.ndarray
    max_modulus: np.ndarray
    crossings: list[dict]
    seconds: float
    in_phase_change: np.ndarray | None = None

    def stable_cells(self) -> list[dict]:
        """Per cycle, the values of the second parameter where it is stable in both blocks."""
        a, b = self.names
        return [{a: float(va), b: self.values_b[self.outside[i] == 0].tolist()}
                for i, va in enumerate(self.values_a) if self.in_phase_stable[i] and np.any(self.outside[i] == 0)]

    def __repr__(self) -> str:
        a, b = self.names
        lines = [f"TransverseChart: {len(self.values_a)} cycles ({a} {self.values_a.min():.6g} .. "
                 f"{self.values_a.max():.6g}) x {len(self.values_b)} values of {b}, {len(self.crossings)} "
                 f"crossings, {self.seconds:.1f} s"]
        lines += [f"  {c['type']:16s} {a} = {c[a]:.8g}, {b} = {c[b]:.8g}" for c in self.crossings]
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        return html_pre(repr(self))

    def to_dict(self) -> dict:
        a, b = self.names
        return {"names": list(self.names), a: self.values_a.tolist(), b: self.values_b.tolist(),
                "periods": self.periods.tolist(), "in_phase_stable": self.in_phase_stable.tolist(),
                "outside": self.outside.tolist(), "max_modulus": self.max_modulus.tolist(),
                "crossings": self.crossings, "stable_cells": self.stable_cells(), "seconds": self.seconds,
                "in_phase_change": None if self.in_phase_change is None else self.in_phase_change.tolist()}


class _Cycle:
    """One cycle re-solved at other values of the second parameter."""

    def __init__(self, system, orbit, mask: np.ndarray, tol: float, groups) -> None:
        self.system, self.orbit, self.mask, self.tol, self.groups = system, orbit, mask, tol, groups

    def at(self, vb: float):
        p = np.array(self.orbit.params, float)
        p[self.mask] = vb
        o = self.orbit
        try:
            return periodic_orbit(self.system, p, o.segments, o.period, n_segments=len(o.segments), h=o.h,
                                  tol=self.tol, maxiter=8, groups=self.groups)
        except ConvergenceError:
            return None

    @staticmethod
    def outside(o) -> int:
        return -1 if o is None or o.anti_phase_multipliers is None else \
            int(np.count_nonzero(np.abs(o.anti_phase_multipliers) > 1))


def _crossing(cyc: _Cycle, lo, hi, olo, ohi, log: bool, rtol: float, scale: float) -> dict:
    """Bisection in the second parameter between lo (orbit olo) and hi (ohi) on the count outside,
    to ``rtol`` relative to the value (log axis) or to ``scale`` (linear axis)."""
    n_lo = cyc.outside(olo)
    width = (lambda a, b: rtol * abs(b)) if log else (lambda a, b: rtol * scale)
    while abs(hi - lo) > width(lo, hi):
        mid = math.sqrt(lo * hi) if log else 0.5 * (lo + hi)
        om = cyc.at(mid)
        if om is None or cyc.outside(om) < 0:
            break
        if cyc.outside(om) == n_lo:
            lo, olo = mid, om
        else:
            hi, ohi = mid, om
    a_hi = ohi.anti_phase_multipliers
    near = a_hi[int(np.argmin(np.abs(np.abs(a_hi) - 1)))] if a_hi.size else complex("nan")
    if abs(near.imag) > 1e-6:
        kind = "neimark_sacker"
    else:
        kind = "branch_point" if near.real > 0 else "period_doubling"
    return {"type": kind, "value": 0.5 * (lo + hi), "multiplier": [float(near.real), float(near.imag)],
            "converged": bool(abs(hi - lo) <= width(lo, hi)), "transverse": True,
            "outside_before": n_lo, "outside_after": cyc.outside(ohi), "bracket": [float(lo), float(hi)]}


def transverse_chart(system, params, orbits, name_b: str, values_b, *, name_a: str | None = None,
                     tol: float = 1e-9, rtol: float = 1e-6, groups=None) -> TransverseChart:
    """Anti-phase (transverse) stability of synchronous cycles over a second parameter.

    Parameters
    ----------
    system : System
    params : Parameters
        Used for the parameter names (the cycles carry their own parameter vectors).
    orbits : CycleBranch or sequence of PeriodicOrbit
        Synchronous cycles, e.g. a branch of :func:`~stickslip.orbits.continue_orbit`.
    name_b : str
        The second parameter (e.g. ``k``).
    values_b : sequence of float
        Its values, increasing (a log axis is used for bisection when they are geometric).
    name_a : str, optional
        The first parameter (default: the branch's ``param``).
    tol : float
        Shooting tolerance.
    rtol : float
        Accuracy of a located crossing in ``name_b``: relative to the value on a log axis, to
        the largest absolute value of ``values_b`` on a linear one.
    groups : list, optional
        Synchronisation groups (default ``system.groups``).

    Returns
    -------
    TransverseChart
    """
    t0 = time.perf_counter()
    params = Parameters.of(system, params)  # Parameters, a dict of names or None (else a clear error)
    if isinstance(orbits, CycleBranch):
        name_a = name_a or orbits.param
        orbits = orbits.orbits
    if name_a is None:
        raise ParameterError("name_a is needed when orbits is a list (the parameter the cycles vary in)")
    vb = np.array([check_number(f"values_b[{i}]", v) for i, v in enumerate(values_b)])
    if len(vb) < 2 or np.any(np.diff(vb) <= 0):
        raise ParameterError(f"values_b={list(values_b)!r} is invalid; allowed: at least two increasing numbers")
    check_number("rtol", rtol, low=0, low_open=True)
    orbits = [o for o in orbits if o.anti_phase_multipliers is not None]
    if not orbits:
        raise ParameterError("no synchronous cycle among the orbits (none has anti-phase multipliers)")
    mask_a, mask_b = parameter_mask(params, name_a)[0], parameter_mask(params, name_b)[0]
    log = bool(vb[0] > 0 and np.allclose(np.diff(np.log(vb)), np.log(vb[1] / vb[0])))
    va = np.array([float(np.asarray(o.params)[mask_a][0]) for o in orbits])
    rows = [_row(_Cycle(system, o, mask_b, tol, groups), vb, log, rtol) for o in orbits]
    crossings = [{name_a: float(v), name_b: c.pop("value"), **c} for v, r in zip(va, rows) for c in r[2]]
    inph = np.array([_in_phase_stable(o) for o in orbits])
    return TransverseChart((name_a, name_b), va, vb, np.array([o.period for o in orbits]), inph,
                           np.array([r[0] for r in rows]), np.array([r[1] for r in rows]), crossings,
                           time.perf_counter() - t0, np.array([r[3] for r in rows]))


def _row(cyc: _Cycle, vb: np.ndarray, log: bool, rtol: float) -> tuple:
    """One cycle over ``vb``: (count outside, largest anti-phase modulus, crossings, in-phase change)."""
    solved = [cyc.at(v) for v in vb]
    outside = np.array([cyc.outside(s) for s in solved])
    modulus = np.array([float(np.max(np.abs(s.anti_phase_multipliers)))
                        if s is not None and s.anti_phase_multipliers is not None else np.nan for s in solved])
    crossings = [_crossing(cyc, vb[j], vb[j + 1], solved[j], solved[j + 1], log, rtol, float(np.max(np.abs(vb))))
                 for j in range(len(vb) - 1)
                 if min(outside[j], outside[j + 1]) >= 0 and outside[j] != outside[j + 1]]
    return outside, modulus, crossings, _in_phase_change(cyc.orbit, solved)


def _in_phase_change(o, solved) -> float:
    ref = np.sort(np.abs(o.in_phase_multipliers))
    got = [np.max(np.abs(np.sort(np.abs(s.in_phase_multipliers)) - ref)) for s in solved
           if s is not None and s.in_phase_multipliers is not None]
    return float(max(got)) if got else math.nan


def _in_phase_stable(o) -> bool:
    """Every in-phase multiplier inside the unit circle but the trivial one (the nearest to 1)."""
    mu = np.asarray(o.in_phase_multipliers)
    return bool(np.all(np.abs(np.delete(mu, int(np.argmin(np.abs(mu - 1))))) < 1))


def cycle_charts(system, params, chart, *, n_values: int = 13, n_segments: int = 4, groups=None,
                 rtol: float = 1e-6) -> list[dict]:
    """The synchronous cycles born on the chart's simple in-phase Hopf curves, and their transverse chart.

    For every Hopf curve of ``chart`` (a :class:`~stickslip.chart.SyncChart`) in the in-phase block
    with a simple start (``on_axis == 1``), the cycle branch is continued in the first parameter
    from the curve's point nearest the current value of the second (:func:`~stickslip.orbits.cycles_from_hopf`,
    within the chart's range) and its cycles are charted over ``n_values`` values of the second
    parameter spanning the chart (geometric on a log chart); ``groups``: synchronisation groups
    (default ``system.groups``); ``rtol``: see :func:`transverse_chart`.

    Returns
    -------
    list of dict
        ``{"hopf": {name: value}, "branch": CycleBranch, "transverse": TransverseChart}`` per curve.
    """
    params = Parameters.of(system, params)
    a, b = chart.names
    ga, gb = chart.grid
    check_integer("n_values", n_values, low=2, high=1000)
    values = np.geomspace(gb[0], gb[-1], n_values) if chart.log else np.linspace(gb[0], gb[-1], n_values)
    now = parameter_mask(params, b)[1]
    out = []
    for c in chart.curves:
        if c.kind != "hopf" or c.block != "in-phase" or c.on_axis > 1:
            continue
        i = int(np.argmin(np.abs(c.values[:, 1] - now)))
        at = params.replace(**{b: float(c.values[i, 1])})
        br = cycles_from_hopf(system, at, a, float(c.values[i, 0]), bounds=(float(ga[0]), float(ga[-1])),
                              omega=float(c.omega[i]), n_segments=n_segments, groups=groups)
        out.append({"hopf": {a: float(c.values[i, 0]), b: float(c.values[i, 1])}, "branch": br,
                    "transverse": transverse_chart(system, at, br, b, values, groups=groups, rtol=rtol)})
    return out


__all__ = ["TransverseChart", "transverse_chart", "cycle_charts"]
