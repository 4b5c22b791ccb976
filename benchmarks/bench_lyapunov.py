"""Cost of the full 16-exponent Lyapunov spectrum against a plain simulate() run of the same span.

Run by hand:  python benchmarks/bench_lyapunov.py [--t 10000] [--V0 0.002] [--renorm-every 0.1] [--repeat 3]
Prints seconds per run (best of --repeat, runs interleaved, and the spread), ns per RK4 step and the
cost ratio (target <= 3x, issue 13; <= 2.5x on AVX2, issue 21), by wall and by CPU time (the machine
may be shared).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from stickslip.compiler import vector_width
from stickslip.lyapunov import lyapunov_spectrum
from stickslip.params import Parameters
from stickslip.runs import simulate
from stickslip.system import System


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--t", type=float, default=1e4, help="span tau (default 10^4)")
    ap.add_argument("--V0", type=float, default=0.002)
    ap.add_argument("--k", type=float, default=0.1)
    ap.add_argument("--h", type=float, default=1e-3)
    ap.add_argument("--renorm-every", type=float, default=0.1)
    ap.add_argument("--repeat", type=int, default=3, help="runs of each variant, interleaved; best is reported")
    args = ap.parse_args()
    system = System.load()
    params = Parameters.paper(V0=args.V0, k=args.k)
    steps = int(round(args.t / args.h))

    simulate(system, params, t_end=10.0, h=args.h)  # warm up (compile / load)
    lyapunov_spectrum(system, params, n=16, t_transient=0.0, t_end=10.0, h=args.h, quiet=True)
    walls: dict[str, list[float]] = {"simulate": [], "lyapunov": []}
    cpus: dict[str, list[float]] = {"simulate": [], "lyapunov": []}
    r = None
    for _ in range(args.repeat):
        c0, t0 = time.process_time(), time.perf_counter()
        simulate(system, params, t_end=args.t, h=args.h, record_every=10, quiet=True)
        walls["simulate"].append(time.perf_counter() - t0)
        cpus["simulate"].append(time.process_time() - c0)
        c0, t0 = time.process_time(), time.perf_counter()
        r = lyapunov_spectrum(system, params, n=16, t_transient=0.0, t_end=args.t, h=args.h,
                              renorm_every=args.renorm_every, quiet=True)
        walls["lyapunov"].append(time.perf_counter() - t0)
        cpus["lyapunov"].append(time.process_time() - c0)

    # the bare compiled tangent loop, without re-orthonormalisation, for the breakdown
    x = np.zeros(system.n_states)
    Q = np.eye(system.n_states)
    n_bare = min(steps, 1_000_000)
    c0 = time.process_time()
    system.tangent_steps(x, Q, params.vector(), args.h, n_bare)
    c_bare = (time.process_time() - c0) * steps / n_bare

    t_sim, t_lyap = min(walls["simulate"]), min(walls["lyapunov"])
    c_sim, c_lyap = min(cpus["simulate"]), min(cpus["lyapunov"])
    print(f"V0 = {args.V0}, k = {args.k}, tau = {args.t:g}, h = {args.h:g} ({steps} steps), best of {args.repeat}")
    for name in walls:
        w = walls[name]
        print(f"{name + '():':24s} {min(w):8.2f} s wall ({min(w) / steps * 1e9:5.0f} ns/step; spread "
              f"{min(w):.2f}-{max(w):.2f} s), {min(cpus[name]):8.2f} s CPU")
    print(f"  bare tangent loop:     {c_bare:8.2f} s CPU  (re-orthonormalisation + Python: "
          f"{100 * (1 - c_bare / c_lyap):.0f} %)")
    print(f"cost ratio lyapunov / simulate: {t_lyap / t_sim:.2f}x wall, {c_lyap / c_sim:.2f}x CPU (target <= "
          f"{'2.5x, AVX2, issue 21' if vector_width() == 256 else '3x, issue 13'})")
    print(f"largest exponents: {np.array2string(r.exponents[:4], precision=5)}; regime {r.regime}")


if __name__ == "__main__":
    main()
