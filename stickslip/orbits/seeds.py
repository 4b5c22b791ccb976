"""Seeds for periodic orbits: the end of a simulation (an attractor, period from Poincaré
section returns) and a Hopf point (critical eigenvector), with the first Lyapunov coefficient.

The first Lyapunov coefficient follows Kuznetsov, *Elements of Applied Bifurcation Theory*
(3rd ed., 2004), eq. (3.20) in n dimensions (the form MatCont uses): with A q = i omega q,
A^T p = -i omega p, <q, q> = 1, <p, q> = 1 (<u, v> = conj(u)^T v),

    l1 = Re[ <p, C(q,q,conj q)> - 2 <p, B(q, A^-1 B(q, conj q))>
             + <p, B(conj q, (2 i omega - A)^-1 B(q, q))> ] / (2 omega),

B and C the second and third derivatives of f at the equilibrium, taken exactly by CasADi
(``jtimes`` of the generated ``rhs`` expression graph).  l1 < 0: supercritical (a stable cycle
grows on the side where the equilibrium is unstable); l1 > 0: subcritical.  For the planar
normal form ``z' = (mu + i omega) z + c |z|^2 z`` this normalisation gives l1 = 2 Re(c) / omega.
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ..errors import ConvergenceError, ParameterError, SimulationError, StateError
from ..sections import linear_form, poincare_section
from ..runs import simulate
from ..support import check_integer, check_number
from ..trajectory import Trajectory
from .shooting import MAX_TOL, PeriodicOrbit, periodic_orbit

_FORMS: dict = {}


def _forms(system):
    """CasADi Functions B(x, p, u, v) and C(x, p, u, v, w): 2nd / 3rd directional derivatives."""
    key = str(system.folder)
    if key not in _FORMS:
        rhs = ca.Function.load(str(system.folder / "rhs.casadi"))
        n = system.n_states
        x, u, v, w = (ca.SX.sym(s, n) for s in "xuvw")
        p = ca.SX.sym("p", system.n_parameters)
        f = rhs(x, p)
        Bu = ca.jtimes(ca.jtimes(f, x, u), x, v)
        Cu = ca.jtimes(Bu, x, w)
        _FORMS[key] = (ca.Function("B", [x, p, u, v], [Bu]), ca.Function("C", [x, p, u, v, w], [Cu]))
    return _FORMS[key]


def _complex_form(F, x, p, *vectors) -> np.ndarray:
    """A real multilinear form evaluated at complex vectors (expanded into real and imaginary parts)."""
    out = np.zeros(len(x), complex)
    k = len(vectors)
    for mask in range(2 ** k):
        parts, coef = [], 1 + 0j
        for j, z in enumerate(vectors):
            if mask >> j & 1:
                parts.append(np.imag(z)); coef *= 1j
            else:
                parts.append(np.real(z))
        out += coef * np.asarray(F(x, p, *parts)).ravel()
    return out


def critical_pair(J: np.ndarray, omega: float | None = None) -> tuple[complex, np.ndarray, np.ndarray]:
    """The eigenvalue with Im > 0 nearest the imaginary axis (or, given ``omega``, the one whose
    imaginary part is nearest omega), its eigenvector q (<q, q> = 1) and the adjoint vector p
    (A^T p = conj(lambda) p, <p, q> = 1)."""
    ev, V = np.linalg.eig(J)
    cand = np.flatnonzero(ev.imag > 1e-12)
    if not cand.size:
        raise SimulationError("no complex eigenvalue pair at this equilibrium: not a Hopf point")
    i = cand[np.argmin(np.abs(ev[cand].real) if omega is None else np.abs(ev[cand].imag - omega))]
    lam, q = ev[i], V[:, i] / np.linalg.norm(V[:, i])
    evT, W = np.linalg.eig(J.T)
    pvec = W[:, int(np.argmin(np.abs(evT - np.conj(lam))))]
    pvec = pvec / np.conj(np.vdot(pvec, q))
    return complex(lam), q, pvec


def first_lyapunov_coefficient(system, params, x_eq, omega: float | None = None) -> dict:
    """First Lyapunov coefficient at the equilibrium ``x_eq`` (a Hopf point) of the critical pair
    (the one nearest the imaginary axis, or the one with frequency nearest ``omega``).

    Returns {"l1", "omega" (1/tau), "eigenvalue": [re, im], "criticality": "supercritical" |
    "subcritical" | "degenerate", "note", "nonlinear_size"}.  Degenerate when the three terms
    are all below ``1e-10 ||J||`` (f is linear along the critical mode to that order) or cancel to
    1e-8 of their size: then l1 does not decide the side of the cycles."""
    p = system.check_parameters(params)
    x = system.check_state(x_eq, "x_eq")
    J = system.jacobian(x, p)
    lam, q, pv = critical_pair(J, omega)
    omega = lam.imag
    B, C = _forms(system)
    n = len(x)
    qb = np.conj(q)
    a = np.linalg.solve(J, _complex_form(B, x, p, q, qb))
    b = np.linalg.solve(2j * omega * np.eye(n) - J, _complex_form(B, x, p, q, q))
    terms = (np.vdot(pv, _complex_form(C, x, p, q, q, qb)), -2 * np.vdot(pv, _complex_form(B, x, p, q, a)),
             np.vdot(pv, _complex_form(B, x, p, qb, b)))
    l1 = float(np.real(sum(terms)) / (2 * omega))
    size = float(sum(abs(t) for t in terms))
    if size <= 1e-10 * float(np.linalg.norm(J)):
        kind, why = "degenerate", "the nonlinear terms vanish along the critical mode (locally linear: l1 = 0)"
    elif abs(l1) <= 1e-8 * size / (2 * omega):
        kind, why = "degenerate", "the three terms of l1 cancel to round-off (l1 = 0)"
    else:
        kind, why = ("supercritical" if l1 < 0 else "subcritical"), None
    return {"l1": l1, "omega": float(omega), "eigenvalue": [float(lam.real), float(lam.imag)],
            "criticality": kind, "note": why, "nonlinear_size": size}


def hopf_cycle_seed(system, params, x_eq, amplitude: float, n_segments: int,
                    omega: float | None = None) -> tuple[np.ndarray, float, np.ndarray]:
    """Small-amplitude cycle x_eq + a Re(q e^{i omega t}) of the critical pair (or of the pair
    with frequency nearest ``omega``), sampled at the
    ``n_segments`` segment starts, its period 2 pi / omega, and the direction U (M, n) it spans,
    normalised to ``(1/M) sum |U_i|^2 = 1``: the predictor of a cycle branch born at a Hopf point."""
    p = system.check_parameters(params)
    x = system.check_state(x_eq, "x_eq")
    lam, q, _ = critical_pair(system.jacobian(x, p), omega)
    q = q / np.max(np.abs(q))
    T = 2 * math.pi / lam.imag
    phases = np.exp(1j * lam.imag * T * np.arange(n_segments) / n_segments)
    U = np.real(q[None, :] * phases[:, None])
    U /= np.linalg.norm(U) / math.sqrt(n_segments)
    return x[None, :] + amplitude * U, T, U


def _recurrence(sec, size: float, max_multiple: int, rtol: float) -> tuple[int, float]:
    """Smallest k such that the last section point returns after k crossings to within ``rtol``
    of ``size`` (the attractor's extent), and the closest return relative to ``size``."""
    pts = sec.points
    best = math.inf
    for k in range(1, min(max_multiple, len(pts) - 1) + 1):
        d = float(np.max(np.abs(pts[-1] - pts[-1 - k]))) / size
        if d <= rtol:
            return k, d
        best = min(best, d)
    return 0, best


def _check_run(system, p: np.ndarray, traj) -> None:
    """``traj`` must be a Trajectory of ``system``'s states with at least 3 samples, run at ``p``
    (when its metadata say at which parameters)."""
    if not isinstance(traj, Trajectory):
        raise ParameterError(f"traj={type(traj).__name__} is invalid; allowed: a Trajectory (stickslip.simulate)")
    if list(traj.names) != list(system.state_names) or len(traj.t) < 3:
        raise StateError(f"traj has {len(traj.t)} samples of {list(traj.names)[:3]}...; allowed: >= 3 samples of "
                         f"this system's states {list(system.state_names)[:3]}...")
    ran = traj.meta.get("parameters") or {}
    off = [f"{k}={ran[k]:g} (asked {v:g})" for k, v in zip(system.parameter_names, map(float, p))
           if k in ran and not math.isclose(float(ran[k]), v, rel_tol=1e-12, abs_tol=0.0)]
    if off:
        raise ParameterError(f"traj was run at other parameters: {', '.join(off[:4])}; allowed: a run at params")


def orbit_from_run(system, params, *, t_transient: float = 10000.0, t_end: float = 12000.0, h: float = 1e-3,
                   x0=None, record_every: int = 10, plane=None, n_segments: int = 1, max_multiple: int = 8,
                   rtol: float = 1e-3, tol: float = 1e-10, quiet: bool | None = None, groups=None,
                   traj: Trajectory | None = None) -> PeriodicOrbit:
    """The periodic orbit the motion from ``x0`` settles on: run to ``t_end`` (tau), take the
    Poincaré section ``plane`` (a state name or linear form; default the state that varies most,
    through its mean, upward) over [t_transient, t_end], find the smallest k <= ``max_multiple``
    for which the last section point returns (within ``rtol`` of the attractor's size) and
    solve by shooting from it with the period of those k returns.  ``traj``: that run, already
    made (its whole record is used, its step h is the shooting's; the run options are then unused).

    ConvergenceError when the motion settles at rest, has fewer than three returns, or does not
    return (quasi-periodic or chaotic motion: say which was seen)."""
    p = system.check_parameters(params)
    check_integer("n_segments", n_segments, low=1)
    check_number("tol", tol, low=0, low_open=True, high=MAX_TOL)
    if traj is None:
        traj = simulate(system, params, t_end=t_end, h=h, x0=x0, t_transient=t_transient,
                        record_every=record_every, quiet=quiet)
    else:
        _check_run(system, p, traj)
        h, t_transient, t_end = float(traj.meta.get("h", h)), float(traj.t[0]), float(traj.t[-1])
    spread = np.ptp(traj.x, axis=0)
    if float(np.max(spread)) <= 1e-9 * (1 + float(np.max(np.abs(traj.x)))):
        raise ConvergenceError(f"the motion is at rest over tau in [{t_transient:g}, {t_end:g}] (spread "
                               f"{float(np.max(spread)):.1e}): no periodic orbit to seed from", float(np.max(spread)))
    if plane is None:
        i = int(np.argmax(spread))
        plane, value = system.state_names[i], float(np.mean(traj.x[:, i]))
    else:
        value = float(np.mean(traj.x @ linear_form(system.state_names, plane)))
    sec = poincare_section(traj, plane, value, +1, system=system, params=p)
    if len(sec) < 3:
        raise ConvergenceError(f"only {len(sec)} returns to the section {plane} = {value:.6g} over "
                               f"tau in [{t_transient:g}, {t_end:g}]: run longer", math.nan)
    k, d = _recurrence(sec, float(np.max(spread)), max_multiple, rtol)
    if not k:
        raise ConvergenceError(f"the section points do not return within {max_multiple} crossings (closest "
                               f"return {d:.2e} of the attractor's size): the motion is not periodic here "
                               f"(quasi-periodic or chaotic) or not yet settled", d)
    T = float(sec.t[-1] - sec.t[-1 - k])
    return periodic_orbit(system, p, sec.points[-1 - k], T, n_segments=n_segments, h=h, tol=tol, groups=groups)
