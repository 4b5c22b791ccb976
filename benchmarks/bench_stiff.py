"""Time adaptive stiff integration (CVODES via CasADi) against SciPy Radau/BDF and fixed-step RK4.

    python benchmarks/bench_stiff.py [--tau 50] [--eps 1e-4 1e-5] [--rtol 1e-8]

Same work for every variant: the paper case V0 = 0.002, k = 0.1, zero start, tau 0..tau, the
states on the grid every 0.01 tau.  CVODES and SciPy run at equal tolerances (rtol, atol =
rtol / 100) with the exact Jacobian (SciPy gets the generated, compiled ``jacobian``).  The error
of each run is its largest state difference from a reference (CVODES at rtol = 1e-13); RK4 is
timed at the largest h = 1e-3 / 2^k whose error is no larger than CVODES's.  Ratios are
variant time / CVODES time, all from the same run.  See benchmarks/README.md.
"""
from __future__ import annotations

import argparse
import json
import time

import numpy as np
from scipy.integrate import solve_ivp

from stickslip.params import Parameters
from stickslip.runs import simulate
from stickslip.stiff import simulate_cvodes
from stickslip.system import System

DT = 0.01  # output spacing (tau)


def timed(fn, repeat: int = 1):
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def scipy_run(system, p, tau, method, rtol, atol):
    rhs, jac = system.function("rhs"), system.function("jacobian")
    pv = p.vector()
    grid = DT * np.arange(int(round(tau / DT)) + 1)
    sol = solve_ivp(lambda t, x: np.asarray(rhs(x, pv)).ravel(), (0, tau), np.zeros(system.n_states),
                    method=method, t_eval=grid, rtol=rtol, atol=atol, jac=lambda t, x: np.asarray(jac(x, pv)))
    return sol.y.T, sol.nfev


def case(system, eps, tau, rtol):
    p = Parameters.paper(V0=0.002, k=0.1, eps=eps)
    every = int(round(DT / 1e-3))
    ref = simulate_cvodes(system, p, t_end=tau, record_every=every, rtol=1e-13, atol=1e-15).x
    atol = rtol / 100
    t_cv, cv = timed(lambda: simulate_cvodes(system, p, t_end=tau, record_every=every, rtol=rtol, atol=atol), 3)
    err_cv = float(np.abs(cv.x - ref).max())
    row = {"eps": eps, "tau": tau, "rtol": rtol, "atol": atol, "cvodes_s": t_cv, "cvodes_error": err_cv}
    for method in ("Radau", "BDF"):
        t_sp, (y, nfev) = timed(lambda: scipy_run(system, p, tau, method, rtol, atol))
        row[f"{method}_s"], row[f"{method}_error"] = t_sp, float(np.abs(y - ref).max())
        row[f"{method}_over_cvodes"] = t_sp / t_cv
    h = 1e-3
    while True:
        n = int(round(DT / h))
        try:
            t_rk, run = timed(lambda: simulate(system, p, t_end=tau, h=h, record_every=n, quiet=True))
            err = float(np.abs(run.x - ref).max())
        except Exception:  # noqa: BLE001 - a diverged RK4 run is a result: try a smaller h
            t_rk, err = float("nan"), float("inf")
        if err <= err_cv or h < 1e-7:
            break
        h /= 2
    row.update(rk4_h=h, rk4_s=t_rk, rk4_error=err, rk4_over_cvodes=t_rk / t_cv)
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tau", type=float, default=50.0)
    ap.add_argument("--eps", type=float, nargs="+", default=[1e-4, 1e-5])
    ap.add_argument("--rtol", type=float, default=1e-8)
    args = ap.parse_args()
    system = System.load()
    rows = [case(system, e, args.tau, args.rtol) for e in args.eps]
    for r in rows:
        print(f"eps={r['eps']:g} tau={r['tau']:g} rtol={r['rtol']:g}: CVODES {r['cvodes_s']:.3f} s (err "
              f"{r['cvodes_error']:.1e}); Radau {r['Radau_s']:.2f} s = {r['Radau_over_cvodes']:.0f}x (err "
              f"{r['Radau_error']:.1e}); BDF {r['BDF_s']:.2f} s = {r['BDF_over_cvodes']:.0f}x (err "
              f"{r['BDF_error']:.1e}); RK4 h={r['rk4_h']:.3g} {r['rk4_s']:.3f} s = {r['rk4_over_cvodes']:.2f}x "
              f"(err {r['rk4_error']:.1e})")
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
