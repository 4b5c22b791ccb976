"""Cost of periodic orbits against plain RK4 runs of one period, measured in the same run.

Run by hand:  python benchmarks/bench_orbits.py [--V0 0.075] [--k 0.1] [--h 0.001] [--steps 8]
Prints seconds and two ratios: one Newton-converged orbit from a simulation seed (target <= 30
plain runs of one period) and one pseudo-arclength continuation step (target <= 20).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from stickslip.orbits import continue_orbit, periodic_orbit
from stickslip.params import Parameters
from stickslip.sections import poincare_section
from stickslip.runs import simulate
from stickslip.system import System


def _best(f, repeat: int = 5) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--V0", type=float, default=0.075)
    ap.add_argument("--k", type=float, default=0.1)
    ap.add_argument("--h", type=float, default=1e-3)
    ap.add_argument("--seed-time", type=float, default=6000.0, help="end of the seeding run (tau)")
    ap.add_argument("--steps", type=int, default=8, help="continuation steps to average over")
    args = ap.parse_args()
    system = System.load()
    params = Parameters.paper(V0=args.V0, k=args.k)
    p = params.vector()

    # the seed: last section return of a run that has not fully settled
    traj = simulate(system, params, t_end=args.seed_time, h=args.h, t_transient=args.seed_time - 200, quiet=True)
    i = system.index("X_I1")
    sec = poincare_section(traj, "X_I1", float(np.mean(traj.x[:, i])), +1, system=system)
    x0, T0 = sec.points[-2], float(sec.t[-1] - sec.t[-2])
    steps = int(np.ceil(T0 / args.h))

    def periods(k: int) -> None:  # k back-to-back plain runs of one period (as many runs as a step makes)
        for _ in range(k):
            system.run_steps(x0.copy(), p, T0 / steps, steps, steps + 1, 1, None)

    t_period = _best(lambda: periods(10), 3) / 10

    orbit = periodic_orbit(system, params, x0, T0, h=args.h)  # warm up (CasADi functions loaded)
    t_orbit = _best(lambda: periodic_orbit(system, params, x0, T0, h=args.h), 3)

    runs = []
    t_cont = _best(lambda: runs.append(continue_orbit(system, params, orbit, "V0", stop=args.V0 + 0.01, ds=2e-3,
                                                      max_points=args.steps)), 3) / args.steps
    br = runs[-1]

    print(f"V0 = {args.V0}, k = {args.k}, h = {args.h:g}; seed from tau = {args.seed_time:g}: "
          f"period {T0:.8f} -> {orbit.period:.8f} with {orbit.iterations + 1} Jacobian(s), "
          f"residual {orbit.residual:.1e}, |trivial multiplier - 1| = {orbit.trivial_multiplier_error:.1e}")
    print(f"plain RK4 run of one period ({steps} steps): {t_period * 1e3:8.2f} ms")
    print(f"Newton-converged orbit:                     {t_orbit * 1e3:8.2f} ms  = {t_orbit / t_period:5.1f} "
          f"plain periods (target <= 30)")
    print(f"continuation step ({len(br.points)} points, no bifurcation): {t_cont * 1e3:8.2f} ms  = "
          f"{t_cont / t_period:5.1f} plain periods (target <= 20)")
    print(f"  (every time is the best of 3; the plain period is the mean over 10 back-to-back runs, the step the "
          f"mean over {args.steps} steps, so both see the machine's load alike)")


if __name__ == "__main__":
    main()
