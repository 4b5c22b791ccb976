"""Step-size adequacy of a fixed-step RK4 run: the largest h abs(lambda) of the Jacobian along the run.

RK4 applied to y' = lambda y multiplies y by R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 per step,
z = h lambda; the run is stable in a direction only where abs(R(z)) <= 1.  On the negative real axis
that region ends at z = -2.785 (:data:`RK4_REAL_BOUND`): a stuck mass in the regularised friction
law (eq. 36, slope mu0 N / eps with eps = 1e-4) has a large negative real eigenvalue, and with
h abs(lambda) beyond the bound the numerical motion in the stick phases is an artefact of the step.

The monitor evaluates the generated CasADi ``jacobian`` (mapped over the samples, its non-zero
entries only) at up to :data:`MAX_SAMPLES` recorded samples.  The spectral radius of each is
bounded above by min(max row sum, max column sum) of abs(J) (both norms); eigenvalues are
computed only for the samples, in order of decreasing bound, whose bound exceeds the largest
radius found so far or whose h times bound exceeds :data:`RK4_SAFE_RADIUS` (where a decaying
direction could be amplified).  The maximum over the samples is therefore exact, at the cost of a
few eigen-decompositions in runs far from the bound.  The result goes into the trajectory's
metadata (``meta["stiffness"]``) for every run of :func:`stickslip.runs.simulate`.
"""
from __future__ import annotations

import warnings

import numpy as np

from .errors import ParameterError
from .support import check_integer, check_number
from .system import System

#: |h lambda| where RK4's stability region meets the negative real axis
RK4_REAL_BOUND = 2.785
#: samples at which the Jacobian is evaluated (evenly spaced over the record)
MAX_SAMPLES = 2000
#: min abs(z) on the boundary abs(R(z)) = 1 in the left half-plane (2.6157 by a polar scan, see
#: tests/test_stiffness.py): every z = h lambda with Re z <= 0 and abs(z) <= this has abs(R(z)) <= 1
RK4_SAFE_RADIUS = 2.6
#: samples whose Jacobians are evaluated in one mapped call
CHUNK = 500
#: Jacobians eigen-decomposed at a time
GROUP = 32


class StepSizeWarning(UserWarning):
    """A run left RK4's stability region somewhere along its record."""


def rk4_growth(z: np.ndarray) -> np.ndarray:
    """abs(R(z)) of RK4's stability polynomial R(z) = sum_{k<=4} z^k / k! (z = h lambda)."""
    z = np.asarray(z, complex)
    return np.abs(1 + z * (1 + z / 2 * (1 + z / 3 * (1 + z / 4))))


def jacobian_entries(system: System, p: np.ndarray, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The non-zero entries of df/dx at many states, from mapped CasADi calls.

    Parameters
    ----------
    system : System
        The model (its generated ``jacobian``).
    p : ndarray (n_parameters,)
        Parameter vector.
    X : ndarray (k, n_states)
        The states.

    Returns
    -------
    vals : ndarray (k, nnz)
        The entries (1/tau) in the order of the Jacobian's sparsity triplets.
    rows, cols : ndarray (nnz,)
        Their row and column indices.
    """
    f = system.function("jacobian")
    rows, cols = (np.asarray(v, int) for v in f.sparsity_out(0).get_triplet())
    vals = np.empty((len(X), len(rows)))
    p = np.asarray(p, float)[:, None]
    for a in range(0, len(X), CHUNK):
        b = X[a:a + CHUNK]
        out = f.map(len(b))(b.T, np.repeat(p, len(b), axis=1))  # column blocks, each in f's sparsity
        vals[a:a + len(b)] = np.asarray(out.nonzeros()).reshape(len(b), len(rows))
    return vals, rows, cols


def _radius_bounds(vals: np.ndarray, rows: np.ndarray, cols: np.ndarray, n: int) -> np.ndarray:
    """min(max row sum, max column sum) of abs(J) per sample: upper bounds of the spectral radius.
    Summed entry by entry, not as a product with an indicator matrix: a BLAS product this size
    wakes OpenBLAS's threads, which then spin for ~0.1 s of CPU on the other core after every run."""
    a = np.abs(vals)
    rs, cs = np.zeros((len(a), n)), np.zeros((len(a), n))
    for j, (r, c) in enumerate(zip(rows, cols)):
        rs[:, r] += a[:, j]
        cs[:, c] += a[:, j]
    return np.minimum(rs.max(axis=1, initial=0.0), cs.max(axis=1, initial=0.0))


def _largest_radius(vals, rows, cols, n: int, h: float) -> tuple[float, int, float, int]:
    """(max spectral radius, its sample, max abs(R(h lambda)) over Re lambda < 0, samples
    decomposed): eigenvalues only where the bound could beat the maximum or leave RK4_SAFE_RADIUS."""
    vals, first = np.unique(vals, axis=0, return_index=True)  # a record at rest: one Jacobian
    bound = _radius_bounds(vals, rows, cols, n)
    order = np.argsort(-bound, kind="stable")
    radius, worst, growth, done = 0.0, 0, 0.0, 0
    while done < len(order) and (bound[order[done]] > radius or h * bound[order[done]] > RK4_SAFE_RADIUS):
        sel = order[done:done + GROUP]
        J = np.zeros((len(sel), n, n))
        J[:, rows, cols] = vals[sel]
        ev = np.linalg.eigvals(J)
        rad = np.max(np.abs(ev), axis=1)
        if rad.max() > radius:
            radius, worst = float(rad.max()), int(first[sel[np.argmax(rad)]])
        growth = max(growth, float(np.max(np.where(ev.real < 0, rk4_growth(h * ev), 0.0), initial=0.0)))
        done += len(sel)
    return radius, worst, growth, done


def step_adequacy(system: System, params, x: np.ndarray, h: float, *, t=None,
                  max_samples: int = MAX_SAMPLES, warn: bool = True) -> dict:
    """The stiffness monitor of a run: max h abs(lambda) of the Jacobian over its recorded samples.

    Parameters
    ----------
    system : System
        The model (its generated ``jacobian`` function is used).
    params : Parameters, dict or vector
        Parameter values of the run.
    x : ndarray (samples, n_states)
        The recorded states.
    h : float
        The RK4 step, tau.
    t : ndarray, optional
        Sample times (tau), to say where the maximum was reached.
    max_samples : int
        At most this many samples, evenly spaced, are evaluated.
    warn : bool
        Issue a :class:`StepSizeWarning` when the bound is exceeded.

    Returns
    -------
    dict
        ``max_h_lambda`` (max over samples of h times the spectral radius of J), ``at_tau``,
        ``max_growth`` (max abs(R(h lambda)) over the eigenvalues with Re lambda < 0 of the
        decomposed samples; the others cannot exceed 1: above 1 the numerical solution grows where
        the exact one decays), ``bound`` (2.785), ``inside`` (max_h_lambda <= bound), ``samples``
        evaluated, ``decomposed`` (eigen-decompositions done), ``h``.
    """
    h = check_number("h", h, low=0, low_open=True)
    max_samples = check_integer("max_samples", max_samples, low=1)
    x = np.asarray(x, float)
    p = system.check_parameters(params)
    idx = np.unique(np.linspace(0, len(x) - 1, min(len(x), max_samples)).round().astype(int)) if len(x) else []
    bad = np.flatnonzero(~np.all(np.isfinite(x[idx]), axis=1)) if len(idx) else []
    if len(bad):
        raise ParameterError(f"step_adequacy: sample {int(idx[bad[0]])} of x is not finite; allowed: finite states")
    radius, worst, growth, done = _largest_radius(*jacobian_entries(system, p, x[idx]), system.n_states, h) \
        if len(idx) else (0.0, 0, 0.0, 0)
    out = {"max_h_lambda": h * radius,
           "at_tau": float(np.asarray(t)[idx[worst]]) if t is not None and len(idx) else None,
           "max_growth": growth, "bound": RK4_REAL_BOUND, "samples": int(len(idx)), "decomposed": done, "h": h}
    out["inside"] = bool(out["max_h_lambda"] <= RK4_REAL_BOUND)
    if warn and not out["inside"]:
        warnings.warn(f"RK4 at h = {h:g} is outside its stability region along this run: max h abs(lambda) = "
                      f"{out['max_h_lambda']:.3g} > {RK4_REAL_BOUND} (at tau = {out['at_tau']}); "
                      f"results drawn from it are flagged", StepSizeWarning, stacklevel=3)
    return out
