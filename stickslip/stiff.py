"""Adaptive stiff integration of any System with SUNDIALS CVODES (BDF, Newton, exact Jacobian).

The regularised friction of eqs. (35)-(38) makes the slip direction stiff during stick phases
(eigenvalue ~ mu0 n / eps): a fixed-step RK4 needs h < 2.8 eps / (mu0 n).  CVODES, through
CasADi's ``integrator(..., "cvodes", ...)``, takes variable-order BDF steps (order <= 5) with a
Newton iteration on the Jacobian that CasADi differentiates from the generated SX right-hand
side (the same expression graph as the generated ``jacobian``), dense-factorised by CSparse.
Its step is set by the local error test ``|e_i| <= rtol |x_i| + atol``.

Output is on the RK4 grid of :func:`stickslip.runs.simulate`: tau_k = (first + k
record_every) h with first = ceil(t_transient / h), up to t_end, so trajectories of both
methods compare sample by sample.  The integration restarts every ``CHUNK_SAMPLES`` samples
(bounded memory); section crossings follow from the returned Trajectory with
:func:`stickslip.sections.poincare_section`.

The runtime's CasADi glue lives here too: :func:`sx_function` (a generated function as SX, to
differentiate) and :class:`NumericCall` (fast numeric calls through CasADi's buffer interface).
"""
from __future__ import annotations

import functools
import math
from pathlib import Path

import casadi as ca
import numpy as np

from .errors import SimulationError
from .grid import check_tolerances, sample_grid
from .system import System
from .trajectory import Trajectory, run_metadata

CHUNK_SAMPLES = 20_000  # output samples per CVODES call
MAX_STEPS = 10**8  # CVODES steps allowed between two output samples (cost is bounded by tau)
#: CVODES's smallest step (tau): a run that needs smaller ones (a blow-up, a state turning non-finite)
#: fails at once instead of taking MAX_STEPS steps at round-off size
MIN_STEP = 1e-12
DEFAULT_RTOL, DEFAULT_ATOL = 1e-8, 1e-10


def sx_function(system: System, name: str) -> ca.Function:
    """The serialised (SX) generated function ``name`` of ``system``: it can be called on CasADi
    symbols and differentiated, unlike the compiled one of ``system.function``."""
    if name not in system.manifest["functions"]:
        raise KeyError(f"no generated function {name!r}; have {sorted(system.manifest['functions'])}")
    return ca.Function.load(str(Path(system.folder) / f"{name}.casadi"))


class NumericCall:
    """A CasADi Function of one dense vector, evaluated through its buffer interface: the
    SWIG conversions of ``fn(x)`` cost ~35 us a call, this ~1 us (the event-driven modes call
    their right-hand side ~10^5 times a run).  ``call(x)`` returns fresh dense NumPy outputs
    (vectors 1-D, matrices 2-D); not re-entrant (one input buffer)."""

    def __init__(self, fn: ca.Function) -> None:
        if fn.n_in() != 1 or not fn.sparsity_in(0).is_dense() or fn.size2_in(0) != 1:
            raise ValueError(f"NumericCall needs a function of one dense column vector; {fn.name()} has "
                             f"inputs {[str(fn.sparsity_in(i).dim()) for i in range(fn.n_in())]}")
        if not all(fn.sparsity_out(i).is_dense() for i in range(fn.n_out())):
            xs = ca.SX.sym("x", fn.size1_in(0))
            fn = ca.Function(fn.name(), [xs], [ca.densify(o) for o in fn.call([xs])])
        self.fn = fn
        self._x = np.zeros(fn.size1_in(0))
        self._out = [np.zeros(fn.numel_out(i)) for i in range(fn.n_out())]
        self._shape = [fn.size_out(i) for i in range(fn.n_out())]
        self._buf, self._eval = fn.buffer()
        self._buf.set_arg(0, memoryview(self._x))
        for i, o in enumerate(self._out):
            self._buf.set_res(i, memoryview(o))

    def __call__(self, x: np.ndarray) -> list[np.ndarray]:
        self._x[:] = x
        self._eval()
        return [o.copy() if c == 1 else o.reshape((r, c), order="F").copy()
                for o, (r, c) in zip(self._out, self._shape)]


def cvodes_integrator(system: System, grid, rtol: float, atol: float, name: str = "cvodes") -> ca.Function:
    """CasADi CVODES integrator of x' = f(x, p) from tau = 0 with outputs at ``grid`` (> 0)."""
    rhs = sx_function(system, "rhs")
    x, p = ca.SX.sym("x", system.n_states), ca.SX.sym("p", system.n_parameters)
    opts = {"abstol": atol, "reltol": rtol, "max_num_steps": MAX_STEPS, "min_step_size": MIN_STEP,
            "linear_multistep_method": "bdf", "fsens_err_con": True,
            "nonlinear_solver_iteration": "newton", "newton_scheme": "direct", "disable_internal_warnings": True}
    return ca.integrator(name, "cvodes", {"x": x, "p": p, "ode": rhs(x, p)}, 0.0, list(map(float, grid)), opts)


@functools.lru_cache(maxsize=64)
def tangent_flow(system: System, n_out: int, dt: float, k: int, rtol: float, atol: float) -> ca.Function:
    """``G(x0, p, Q) -> (X, QT)`` by CVODES: the states at tau = dt, 2 dt, ..., n_out dt from ``x0``
    (columns of X) and the k tangent columns ``Q`` carried to T = n_out dt, QT = dphi_T/dx0 Q,
    by CVODES's forward sensitivities of the same run (error-controlled with the state)."""
    F = cvodes_integrator(system, dt * np.arange(1, n_out + 1), rtol, atol, name="cvodes_tangent")
    x0, p, Q = (ca.MX.sym("x0", system.n_states), ca.MX.sym("p", system.n_parameters),
                ca.MX.sym("Q", system.n_states, k))
    X = F(x0=x0, p=p)["xf"]
    return ca.Function("tangent_flow", [x0, p, Q], [X, ca.jtimes(X[:, -1], x0, Q)])


def tangent_advance(G: ca.Function, x: np.ndarray, p: np.ndarray, Q: np.ndarray, t0: float) -> tuple:
    """(states (n_out, n_states), tangent columns) of :func:`tangent_flow`'s ``G`` from ``x``, ``Q`` at
    tau = t0; SimulationError (``non_finite`` set when the run diverged) when CVODES fails."""
    X, QT = _guarded(lambda: G(x, p, Q), t0, " tangent")
    return X.T, QT


def scaled_flow(system: System, rtol: float, atol: float) -> ca.Function:
    """x(sigma) from x(0) by CVODES for any span sigma >= 0 (tau): the time-scaled ODE
    dx/ds = sigma f(x, p) on s in [0, 1], so one integrator serves every span; call it as
    ``F(x0=x, p=vertcat(p, sigma))["xf"]``."""
    rhs = sx_function(system, "rhs")
    x, p, sigma = ca.SX.sym("x", system.n_states), ca.SX.sym("p", system.n_parameters), ca.SX.sym("sigma")
    opts = {"abstol": atol, "reltol": rtol, "max_num_steps": MAX_STEPS, "min_step_size": MIN_STEP,
            "linear_multistep_method": "bdf",
            "nonlinear_solver_iteration": "newton", "newton_scheme": "direct", "disable_internal_warnings": True}
    return ca.integrator("cvodes_scaled", "cvodes", {"x": x, "p": ca.vertcat(p, sigma), "ode": sigma * rhs(x, p)},
                         0.0, [1.0], opts)


def locate_crossings(system: System, p: np.ndarray, y0: np.ndarray, sigma: np.ndarray, c: np.ndarray,
                     value: float, rtol: float, atol: float, tol: float = 1e-12, *, upper: np.ndarray,
                     guess: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Crossing times and states of ``c . x = value`` located by CVODES itself: Newton on the span
    sigma (tau) from each left sample ``y0[i]`` (first guess ``sigma[i]``, with the state ``guess[i]``),
    dg/dsigma = c . f(x), until the correction is below ``tol`` tau.  A crossing whose iterate
    leaves its sample interval [0, ``upper[i]``] or which CVODES cannot reach keeps its first guess
    (the interpolated one).  Returns (sigma, states)."""
    F, f = scaled_flow(system, rtol, atol), system.function("rhs")
    sig, pts = np.array(sigma, float), np.array(guess, float)
    for i, x0 in enumerate(np.asarray(y0, float)):
        s, inside = sig[i], True
        try:
            for _ in range(30):
                x = np.asarray(F(x0=x0, p=np.concatenate([p, [s]]))["xf"]).ravel()
                d = float(c @ np.asarray(f(x, p)).ravel())
                step = (float(c @ x) - value) / d if d else 0.0
                s -= step
                inside = 0.0 <= s <= upper[i]
                if not inside or abs(step) <= tol:
                    break
            if inside:
                pts[i], sig[i] = np.asarray(F(x0=x0, p=np.concatenate([p, [s]]))["xf"]).ravel(), s
        except RuntimeError:  # CVODES failed: the interpolated crossing
            continue
    return sig, pts


def _advance(F: ca.Function, x: np.ndarray, p: np.ndarray, t0: float) -> np.ndarray:
    """States at F's grid (columns) from x at tau = t0; SimulationError when CVODES fails."""
    return _guarded(lambda: [F(x0=x, p=p)["xf"]], t0, "")[0]


def _guarded(call, t0: float, what: str) -> list[np.ndarray]:
    """``call()``'s CasADi outputs as arrays, for a CVODES run starting at tau = t0; SimulationError
    when CVODES fails, with ``non_finite`` set when the run diverged (``what``: e.g. " tangent")."""
    try:
        out = [np.asarray(v) for v in call()]
    except RuntimeError as exc:
        raise SimulationError(f"CVODES failed in the{what} span starting at tau = {t0:.6g} (a step below "
                              f"{MIN_STEP:g} tau, or no convergence: a blow-up or a singular state): "
                              f"{str(exc).strip().splitlines()[-1]}") from None
    if not all(np.all(np.isfinite(v)) for v in out):
        err = SimulationError(f"the CVODES{what} run diverged after tau = {t0:.6g} (non-finite values)")
        err.non_finite = True
        raise err
    return out


def simulate_cvodes(system: System, params, *, t_end: float = 12000.0, t_transient: float = 0.0,
                    h: float = 1e-3, x0=None, record_every: int = 10, quiet: bool | None = None,
                    rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL) -> Trajectory:
    """Integrate x' = f(x, p) (eq. 34 for the packaged model) with adaptive BDF from ``x0``
    (zeros) at tau = 0 and return the states at the RK4 sample times in [t_transient, t_end].

    ``h`` and ``record_every`` only define the output grid (spacing h record_every, tau);
    the steps are CVODES's own under ``rtol``/``atol``.  ``quiet`` is accepted for the common
    signature (CVODES runs show no progress bar).  The metadata record ``method = "cvodes"``,
    the tolerances and the number of restarts."""
    rtol, atol = check_tolerances(rtol, atol)
    first, dt, nrec = sample_grid(t_end, h, t_transient, record_every, system.n_states)
    p = system.check_parameters(params)
    x = system.check_state(np.zeros(system.n_states) if x0 is None else x0, "x0").copy()
    start = x.copy()
    out = np.empty((nrec, system.n_states))
    if first > 0:
        x = _advance(cvodes_integrator(system, [first], rtol, atol), x, p, 0.0)[:, -1]
    out[0] = x
    cache: dict[int, ca.Function] = {}
    k = 1
    while k < nrec:
        m = min(CHUNK_SAMPLES, nrec - k)
        if m not in cache:
            cache[m] = cvodes_integrator(system, dt * np.arange(1, m + 1), rtol, atol)
        block = _advance(cache[m], x, p, first + (k - 1) * dt)
        out[k:k + m] = block.T
        x = block[:, -1]
        k += m
    t = first + dt * np.arange(nrec)
    meta = run_metadata(system, p, start, h=h, t_end=t_end, t_transient=t_transient, record_every=record_every,
                        method="cvodes", rtol=rtol, atol=atol, restarts=math.ceil((nrec - 1) / CHUNK_SAMPLES))
    return Trajectory(t, out, list(system.state_names), meta)
