"""Cost of the full 16-exponent Lyapunov spectrum against a plain simulate() run of the same span.

Run by hand:  python benchmarks/bench_lyapunov.py [--t 10000] [--V0 0.002] [--renorm-every 0.1]
Prints seconds per run, ns per RK4 step and the cost ratio (target <= 25x).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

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
    args = ap.parse_args()
    system = System.load()
    params = Parameters.paper(V0=args.V0, k=args.k)
    steps = int(round(args.t / args.h))

    simulate(system, params, t_end=10.0, h=args.h)  # warm up (compile / load)
    t0 = time.perf_counter()
    simulate(system, params, t_end=args.t, h=args.h, record_every=10, quiet=True)
    t_sim = time.perf_counter() - t0

    t0 = time.perf_counter()
    r = lyapunov_spectrum(system, params, n=16, t_transient=0.0, t=args.t, h=args.h,
                          renorm_every=args.renorm_every)
    t_lyap = time.perf_counter() - t0

    # the bare compiled tangent loop, without QR / Python, for the breakdown
    x = np.zeros(system.n_states)
    Q = np.asfortranarray(np.eye(system.n_states))
    n_bare = min(steps, 1_000_000)
    t0 = time.perf_counter()
    system.tangent_steps(x, Q, params.vector(), args.h, n_bare)
    t_bare = (time.perf_counter() - t0) * steps / n_bare

    print(f"V0 = {args.V0}, k = {args.k}, tau = {args.t:g}, h = {args.h:g} ({steps} steps)")
    print(f"simulate():              {t_sim:8.2f} s  {t_sim / steps * 1e9:8.0f} ns/step")
    print(f"lyapunov_spectrum(16):   {t_lyap:8.2f} s  {t_lyap / steps * 1e9:8.0f} ns/step")
    print(f"  bare tangent loop:     {t_bare:8.2f} s  (QR + Python: {100 * (1 - t_bare / t_lyap):.0f} %)")
    print(f"cost ratio lyapunov / simulate: {t_lyap / t_sim:.1f}x (target <= 25x)")
    print(f"largest exponents: {np.array2string(r.exponents[:4], precision=5)}; regime {r.regime}")


if __name__ == "__main__":
    main()
