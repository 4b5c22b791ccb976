"""Step-size adequacy of a fixed-step RK4 run: the largest h abs(lambda) of the Jacobian along the run.

RK4 applied to y' = lambda y multiplies y by R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 per step,
z = h lambda; the run is stable in a direction only where abs(R(z)) <= 1.  On the negative real axis
that region ends at z = -2.785 (:data:`RK4_REAL_BOUND`): a stuck mass in the regularised friction
law (eq. 36, slope mu0 N / eps with eps = 1e-4) has a large negative real eigenvalue, and with
h abs(lambda) beyond the bound the numerical motion in the stick phases is an artefact of the step.

The monitor evaluates the generated CasADi ``jacobian`` (mapped over the samples, one call) at up
to :data:`MAX_SAMPLES` recorded samples and takes the spectral radius of each; the result goes
into the trajectory's metadata (``meta["stiffness"]``) for every run of
:func:`stickslip.simulate.simulate`.
"""
from __future__ import annotations

import warnings

import numpy as np

from .support import check_integer, check_number
from .system import System

#: |h lambda| where RK4's stability region meets the negative real axis
RK4_REAL_BOUND = 2.785
#: samples at which the Jacobian is evaluated (evenly spaced over the record)
MAX_SAMPLES = 2000
#: samples whose Jacobians are evaluated in one mapped call
CHUNK = 200


class StepSizeWarning(UserWarning):
    """A run left RK4's stability region somewhere along its record."""


def rk4_growth(z: np.ndarray) -> np.ndarray:
    """abs(R(z)) of RK4's stability polynomial R(z) = sum_{k<=4} z^k / k! (z = h lambda)."""
    z = np.asarray(z, complex)
    return np.abs(1 + z * (1 + z / 2 * (1 + z / 3 * (1 + z / 4))))


def jacobians(system: System, p: np.ndarray, X: np.ndarray) -> np.ndarray:
    """The Jacobians df/dx (k, n, n) at the rows of X (k, n), from one mapped CasADi call."""
    k, n = X.shape
    if k == 0:
        return np.zeros((0, n, n))
    J = np.asarray(system.function("jacobian").map(k)(X.T, np.repeat(np.asarray(p, float)[:, None], k, axis=1)))
    return J.reshape(n, k, n).transpose(1, 0, 2)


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
        ``max_growth`` (max abs(R(h lambda)) over the eigenvalues with Re lambda < 0: above 1 the
        numerical solution grows where the exact one decays), ``bound`` (2.785), ``inside``
        (max_h_lambda <= bound), ``samples`` evaluated, ``h``.
    """
    h = check_number("h", h, low=0, low_open=True)
    max_samples = check_integer("max_samples", max_samples, low=1)
    x = np.asarray(x, float)
    p = system.check_parameters(params)
    idx = np.unique(np.linspace(0, len(x) - 1, min(len(x), max_samples)).round().astype(int)) if len(x) else []
    radius, growth = np.zeros(len(idx)), 0.0
    for a in range(0, len(idx), CHUNK):  # chunks: the Jacobians of a block at a time (bounded memory)
        ev = np.linalg.eigvals(jacobians(system, p, x[idx[a:a + CHUNK]]))
        radius[a:a + CHUNK] = np.max(np.abs(ev), axis=1)
        growth = max(growth, float(np.max(np.where(ev.real < 0, rk4_growth(h * ev), 0.0), initial=0.0)))
    worst = int(np.argmax(radius)) if len(idx) else 0
    out = {"max_h_lambda": float(h * radius[worst]) if len(idx) else 0.0,
           "at_tau": float(np.asarray(t)[idx[worst]]) if t is not None and len(idx) else None,
           "max_growth": growth, "bound": RK4_REAL_BOUND, "samples": int(len(idx)), "h": h}
    out["inside"] = bool(out["max_h_lambda"] <= RK4_REAL_BOUND)
    if warn and not out["inside"]:
        warnings.warn(f"RK4 at h = {h:g} is outside its stability region along this run: max h abs(lambda) = "
                      f"{out['max_h_lambda']:.3g} > {RK4_REAL_BOUND} (at tau = {out['at_tau']}); "
                      f"results drawn from it are flagged", StepSizeWarning, stacklevel=3)
    return out
