"""The one place a regime is decided: from Lyapunov exponents, section values, amplitudes and
the transverse exponents of a synchronous motion.

Every label of the toolkit (``lyapunov`` results, sweep points, ``stickslip reproduce``'s
verdicts) comes from the functions here, so the rules are written once:

- at rest (positions vary less than :data:`AMPLITUDE_TOL` over the record) -> ``fixed point``,
  whatever the finite-time exponents say;
- an exponent counts as positive above max(``tol``, 3 standard errors) (tol = 1e-3 per unit tau);
  two or more positive -> ``hyperchaotic``, one -> ``chaotic``;
- otherwise the section values decide when given (a few values visited again and again ->
  ``periodic``, a continuum -> ``quasi-periodic``), else the number of zero exponents.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ParameterError
from .support import check_integer, check_number

REGIMES = ("fixed point", "periodic", "quasi-periodic", "chaotic", "hyperchaotic")
#: exponents within this of zero (per unit tau) cannot be told from zero over spans of ~10^4
DEFAULT_TOL = 1e-3
#: an orbit whose positions vary less than this over the record is at rest
AMPLITUDE_TOL = 1e-7


@dataclass(frozen=True)
class Exponents:
    """Exponents (descending) with their standard errors: what the rules below read."""

    exponents: np.ndarray
    stderr: np.ndarray


def amplitude(x: np.ndarray, n_positions: int) -> float:
    """Largest peak-to-peak excursion of any of the first ``n_positions`` states over the samples."""
    return float(np.max(np.ptp(np.asarray(x)[:, :n_positions], axis=0)))


def _thresholds(lam: np.ndarray, tol: float, stderr) -> np.ndarray:
    thr = np.full(lam.shape, float(tol))
    if stderr is not None:
        se = np.nan_to_num(np.abs(np.asarray(stderr, float).ravel()), nan=0.0)
        thr = np.maximum(thr, 3 * se)
    return thr


def n_significant(exponents, stderr, tol: float = DEFAULT_TOL) -> int:
    """How many exponents lie above max(tol, 3 standard errors)."""
    lam = np.asarray(exponents, float).ravel()
    return int(np.count_nonzero(lam > _thresholds(lam, tol, stderr)))


def classify(exponents, tol: float = DEFAULT_TOL, stderr=None, at_rest: bool = False,
             conserved: int = 0) -> str:
    """The regime of a flow from the signs of its Lyapunov exponents (per unit tau).

    An exponent counts as zero when ``|l| <= max(tol, 3 stderr)``, positive above, negative below.
    Two or more positive -> "hyperchaotic"; one -> "chaotic"; none: no zero exponent ->
    "fixed point", one -> "periodic", two or more -> "quasi-periodic".  ``at_rest``: the orbit
    has come to rest -> "fixed point" whatever the signs (a resting orbit has no zero exponent
    along the flow; weak eigenvalues ``|Re| < tol`` would read as zeros).  ``conserved``: the number
    of conserved quantities, each adding a zero exponent that is no direction of the orbit."""
    lam = np.asarray(exponents, float).ravel()
    if lam.size == 0:
        raise ParameterError("classify needs at least one exponent")
    if not np.all(np.isfinite(lam)):
        raise ParameterError(f"non-finite exponents {lam}")
    check_number("tol", tol, low=0)
    check_integer("conserved", conserved, low=0, high=lam.size - 1)
    if at_rest:
        return "fixed point"
    thr = _thresholds(lam, tol, stderr)
    pos = int(np.count_nonzero(lam > thr))
    zero = max(0, int(np.count_nonzero(np.abs(lam) <= thr)) - int(conserved))
    if pos >= 2:
        return "hyperchaotic"
    if pos == 1:
        return "chaotic"
    return "fixed point" if zero == 0 else ("periodic" if zero == 1 else "quasi-periodic")


def classify_points(values: np.ndarray, rel_tol: float = 1e-3) -> str:
    """A label from section values (or local maxima) of one state alone: ``fixed point`` for
    one value, ``period-m`` for m distinct values (m <= 16, each visited at least twice),
    else ``irregular``; ``no crossings`` when there are none."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return "no crossings"
    if v.size == 1:
        return "fixed point"
    if np.ptp(v) < 1e-7 * max(1.0, np.abs(v).max()):
        return "period-1"
    scale = max(np.ptp(v), 1e-12)
    m = np.unique(np.round((v - v.min()) / (rel_tol * scale))).size
    return f"period-{m}" if m <= 16 and v.size >= 2 * m else "irregular"


def regime_of(res, amp: float, section=None, tol: float = DEFAULT_TOL) -> str:
    """The regime from exponents ``res`` (anything with ``.exponents`` and ``.stderr``), the
    amplitude ``amp`` of the motion and, optionally, section values (or local maxima) of one
    state over the same motion (see the module's rules)."""
    if amp < AMPLITUDE_TOL:
        return "fixed point"
    n = n_significant(res.exponents, res.stderr, tol)
    if n >= 2:
        return "hyperchaotic"
    if n == 1:
        return "chaotic"
    if section is not None and np.size(section) >= 2:
        return "periodic" if classify_points(np.asarray(section, float)).startswith("period-") else "quasi-periodic"
    return classify(res.exponents, tol, stderr=res.stderr)


def union(transverse, tangential) -> Exponents:
    """The full spectrum along a synchronous orbit: in-manifold and transverse exponents
    together (the Jacobian splits into the two blocks there), sorted descending."""
    ex = np.concatenate([np.asarray(transverse.exponents, float), np.asarray(tangential.exponents, float)])
    se = np.concatenate([np.asarray(transverse.stderr, float), np.asarray(tangential.stderr, float)])
    o = np.argsort(-ex)
    return Exponents(ex[o], se[o])


def sync_stability(transverse, amp: float = np.inf, equilibrium: dict | None = None,
                   tol: float = DEFAULT_TOL) -> tuple[str, str]:
    """("stable" | "unstable" | "undecided", basis) of a synchronous motion.

    At rest the exact answer is the sign of the equilibrium's largest transverse eigenvalue
    (``equilibrium["max_real_part_transverse"]``); otherwise the largest transverse exponent
    against max(tol, 3 standard errors)."""
    if amp < AMPLITUDE_TOL and equilibrium and equilibrium.get("max_real_part_transverse") is not None:
        re = equilibrium["max_real_part_transverse"]
        return ("stable" if re < 0 else "unstable"), f"equilibrium's transverse eigenvalues (max Re {re:+.2e})"
    lam = np.asarray(transverse.exponents, float)
    if lam.size == 0:
        raise ParameterError("sync_stability needs at least one transverse exponent")
    top = int(np.argmax(lam))
    se = float(np.nan_to_num(np.asarray(transverse.stderr, float)[top], nan=0.0))
    thr = max(tol, 3 * se)
    state = "stable" if lam[top] < -thr else ("unstable" if lam[top] > thr else "undecided")
    return state, f"largest transverse exponent {lam[top]:+.2e} ± {se:.1e}"



STABLE = {"stable": True, "unstable": False, "undecided": None}
