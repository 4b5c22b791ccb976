"""Synchronisation of the I/II subsystems and stick-slip statistics (symmetry helpers: :mod:`.symmetry`)."""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .errors import ParameterError, StateError
from .system import System
from .symmetry import check_groups, normal_forces, subsystem_labels, sync_error
from .trajectory import Trajectory

# ---- synchronisation measures ----------------------------------------------------------------


@dataclass
class SyncMeasures:
    """Synchronisation of the grouped states over a trajectory.

    ``error``: ``|x_I - x_II|`` (Euclidean over all groups; with more subsystems over every member's
    difference from subsystem I's, :func:`stickslip.symmetry.sync_error`) at every sample; ``rms``/``max``
    of it; ``correlation``: Pearson r of each member with the group's first (keyed ``"A~B"``; NaN for a
    constant series);
    ``phase_difference``: unwrapped Hilbert phase of ``phase_pair[0]`` minus that of
    ``phase_pair[1]`` (after removing the means); ``phase_locking``: ``|<exp(i dphi)>|`` in [0, 1]."""

    t: np.ndarray
    error: np.ndarray
    rms: float
    max: float
    correlation: dict[str, float]
    phase_pair: tuple[str, str]
    phase_difference: np.ndarray
    phase_locking: float
    groups: list[list[str]] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"rms": self.rms, "max": self.max, "correlation": self.correlation,
                "phase_pair": list(self.phase_pair), "phase_locking": self.phase_locking,
                "mean_phase_difference": float(np.mean(self.phase_difference)) if len(self.t) else None}


def _default_groups(names: Sequence[str]):
    packaged = System.load()
    if list(names) == packaged.state_names:
        return packaged.groups
    raise StateError("this trajectory is not of the packaged model; pass groups=[[state_I, state_II], ...]")


def synchronisation(trajectory: Trajectory, groups=None, phase_pair: Sequence[str] | None = None,
                    t_from: float | None = None) -> SyncMeasures:
    """Synchronisation measures of ``trajectory`` (samples with t >= ``t_from``) for the groups
    (default: the packaged model's I/II pairs).  ``phase_pair`` defaults to the group of
    ``dX_I2`` when present, else the first group."""
    names = list(trajectory.names)
    groups = _default_groups(names) if groups is None else groups
    checked = check_groups(names, groups)
    pairs = [(g[0], j) for g in checked for j in g[1:]]
    if not pairs:
        raise StateError("synchronisation needs at least one group")
    sel = slice(None) if t_from is None else trajectory.t >= t_from
    t, x = trajectory.t[sel], trajectory.x[sel]
    if len(t) < 2:
        raise StateError(f"synchronisation needs at least 2 samples; got {len(t)} (t_from={t_from})")
    err = sync_error(names, groups, x)
    corr = {}
    for i, j in pairs:
        u, v = x[:, i] - x[:, i].mean(), x[:, j] - x[:, j].mean()
        den = np.sqrt(np.sum(u * u) * np.sum(v * v))
        corr[f"{names[i]}~{names[j]}"] = float(np.sum(u * v) / den) if den > 0 else float("nan")
    if phase_pair is None:
        hit = [pr for pr in pairs if names[pr[0]] == "dX_I2"]
        i, j = hit[0] if hit else pairs[0]
    else:
        if len(phase_pair) != 2:
            raise StateError(f"phase_pair={phase_pair!r}; allowed: two state names")
        for s in phase_pair:
            if s not in names:
                raise StateError(f"unknown state {s!r}; allowed: {names}")
        i, j = names.index(phase_pair[0]), names.index(phase_pair[1])
    from scipy.signal import hilbert

    pa = np.unwrap(np.angle(hilbert(x[:, i] - x[:, i].mean())))
    pb = np.unwrap(np.angle(hilbert(x[:, j] - x[:, j].mean())))
    dphi = pa - pb
    lock = float(np.abs(np.mean(np.exp(1j * dphi))))
    return SyncMeasures(t, err, float(np.sqrt(np.mean(err ** 2))), float(err.max()), corr,
                        (names[i], names[j]), dphi, lock, [[names[i] for i in g] for g in checked])


# ---- stick-slip statistics -------------------------------------------------------------------


def _runs(mask: np.ndarray, t: np.ndarray) -> list[float]:
    """Durations of the maximal runs of True in ``mask`` (open runs at either end included)."""
    if not mask.any():
        return []
    m = np.concatenate([[False], mask, [False]]).astype(np.int8)
    d = np.diff(m)
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    dt = np.median(np.diff(t)) if len(t) > 1 else 0.0
    return [float(t[e] - t[s] + dt) for s, e in zip(starts, ends)]


def _summary(durations: list[float]) -> dict:
    if not durations:
        return {"count": 0, "mean": None, "max": None, "min": None}
    d = np.asarray(durations)
    return {"count": int(d.size), "mean": float(d.mean()), "max": float(d.max()), "min": float(d.min())}


#: the stick fraction's tolerance: a contact j is stuck while |v_rel| = |V_j0 - dX_j2| < STICK_TOL_EPS * eps,
#: inside the smoothing layer of the regularised friction law (eqs. 35-36; tanh(5) = 0.9999)
STICK_TOL_EPS = 5.0
#: ... and, for dry friction (eps = 0), while |v_rel| < STICK_TOL_DRY: the event-driven stick mode holds
#: v_rel = 0 to round-off, and a slip phase passes this band in ~1e-9 / |dv_rel/dtau| tau
STICK_TOL_DRY = 1e-9


def stick_tolerance(eps: float) -> float:
    """The stick fraction's tolerance on ``|v_rel|`` (dimensionless velocity) for friction smoothing
    ``eps``: ``STICK_TOL_EPS * eps`` (5 eps), or ``STICK_TOL_DRY`` (1e-9) for dry friction (eps = 0)."""
    eps = float(eps)
    if not (np.isfinite(eps) and eps >= 0):
        raise ParameterError(f"eps={eps!r} is invalid; allowed: a finite number >= 0")
    return STICK_TOL_EPS * eps if eps > 0 else STICK_TOL_DRY


def _parameter_dict(trajectory: Trajectory, params) -> dict:
    """``params`` (Parameters or a mapping) as name -> value; default the trajectory's metadata."""
    if params is None:
        pdict = dict(trajectory.meta.get("parameters") or {})
        if not pdict:
            raise ParameterError("the trajectory carries no parameters; pass params")
        return pdict
    return params.to_dict() if hasattr(params, "to_dict") else dict(params)


def _stuck(trajectory: Trajectory, pdict: dict, tol: float | None, t_from: float | None) -> tuple:
    """(samples' t, x, tolerance, {j: stuck mask}) of the stick fraction (:func:`stick_fraction`)."""
    if tol is None:
        eps = trajectory.meta["eps"] if trajectory.meta.get("eps") is not None else pdict.get("eps")
        if eps is None:
            raise ParameterError("the stick fraction's tolerance follows the friction smoothing eps, which neither "
                                 "the trajectory's metadata nor the parameters give; pass tol")
        tol = stick_tolerance(eps)
    if not (isinstance(tol, (int, float)) and np.isfinite(tol) and tol > 0):
        raise ParameterError(f"tol={tol!r} is invalid; allowed: a finite number > 0")
    names = list(trajectory.names)
    labels = subsystem_labels(names, list(pdict))
    if not labels:
        raise StateError(f"no stick-slip subsystems (states dX_j2, Y_j1, phi_j with parameters "
                         f"e_j1, e_j2, f_g, V_j0) in states {names}")
    sel = slice(None) if t_from is None else trajectory.t >= t_from
    t, x = trajectory.t[sel], trajectory.x[sel]
    if len(t) < 2:
        raise StateError(f"a stick fraction needs at least 2 samples; got {len(t)}")
    return t, x, float(tol), {j: np.abs(pdict[f"V_{j}0"] - x[:, names.index(f"dX_{j}2")]) < tol for j in labels}


def stick_fraction(trajectory: Trajectory, params=None, *, tol: float | None = None,
                   t_from: float | None = None) -> dict:
    """The one stick fraction of the toolkit: per contact j, the fraction of the recorded samples in
    [t_from, end] at which its relative velocity ``|v_rel| = |V_j0 - dX_j2|`` is below ``tol``.

    ``tol`` (dimensionless velocity): default :func:`stick_tolerance` of the run's friction smoothing
    eps (the metadata's ``eps``, 0 for an event-driven dry-friction run, else the parameter): 5 eps
    for the regularised law, 1e-9 for dry friction (whose stick mode holds ``v_rel = 0``).  ``params``:
    Parameters or a name -> value mapping (default the trajectory's metadata).  Returns
    ``{"fractions": {j: fraction}, "tol", "t_from", "t_to"}``; print it with :func:`stick_text`."""
    pdict = _parameter_dict(trajectory, params)
    t, _, tol, stuck = _stuck(trajectory, pdict, tol, t_from)
    return {"fractions": {j: float(m.mean()) for j, m in stuck.items()}, "tol": tol, "t_from": float(t[0]),
            "t_to": float(t[-1])}


def stick_text(fraction: float, tol: float) -> str:
    """How a stick fraction is printed everywhere: ``"stick fraction 0.31 (|v_rel| < 5e-04)"``."""
    return f"stick fraction {fraction:.2f} (|v_rel| < {tol:.0e})"


def stick_slip_statistics(trajectory: Trajectory, params=None, tol: float | None = None,
                          t_from: float | None = None) -> dict:
    """Per subsystem j: the stick fraction (``stuck_fraction``, :func:`stick_fraction` with its
    tolerance ``tol``), stick and slip durations (count, mean, max, min; runs cut by the ends of
    the record are included), and contact loss (n_j <= 0): fraction of time and number of events
    (entries into n_j <= 0).  ``params``: Parameters or a name -> value mapping; default the
    trajectory's metadata."""
    pdict = _parameter_dict(trajectory, params)
    t, x, tol, stuck_by = _stuck(trajectory, pdict, tol, t_from)
    forces = normal_forces(list(trajectory.names), x, pdict)
    out = {"tol": tol, "t_from": float(t[0]), "t_to": float(t[-1]), "subsystems": {}}
    for j, stuck in stuck_by.items():
        nj = forces[f"n_{j}"]
        lost = nj <= 0
        events = int(np.count_nonzero(lost[1:] & ~lost[:-1]) + (1 if lost[0] else 0))
        out["subsystems"][j] = {
            "stuck_fraction": float(stuck.mean()),
            "stick": _summary(_runs(stuck, t)),
            "slip": _summary(_runs(~stuck, t)),
            "contact_loss_fraction": float(lost.mean()),
            "contact_loss_events": events,
            "normal_force_min": float(nj.min()),
            "normal_force_max": float(nj.max()),
        }
    return out
