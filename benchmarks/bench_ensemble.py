"""Cost of the decisive labeller's 8-member ensemble (issue 19) against one single run of the same span.

Run by hand:  python benchmarks/bench_ensemble.py [--t 2000] [--V0 0.002] [--repeat 2]
Prints CPU seconds (best of --repeat, variants interleaved) of: one single simulate() run; the 8-member
batch of that span in the SIMD lanes (what every window of ``stickslip.regime`` runs); the 8-member
lanes Benettin loop with 3 in-manifold + 1 transverse exponents; their sum (what a window that only
exponents can decide cost before the tangent loop recorded the state); that loop recording the state
(what such a window costs now: one run gives the judge its window and the exponents their span);
each as a ratio to the single run (target: ensemble <= 2.5x).
Also the CPU model, the lanes' vector width and flags, since the ratios depend on them.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from stickslip.compiler import LANES_FLAGS, _cpuinfo, vector_width
from stickslip.lyapunov import largest_exponents_batch
from stickslip.params import Parameters
from stickslip.runs import simulate
from stickslip.system import System


def _cpu(fn) -> float:
    c0 = time.process_time()
    fn()
    return time.process_time() - c0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--t", type=float, default=2000.0, help="span tau (default 2,000: the first window)")
    ap.add_argument("--V0", type=float, default=0.002)
    ap.add_argument("--k", type=float, default=0.1)
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()
    system = System.load()
    p = Parameters.paper(V0=args.V0, k=args.k)
    x0 = [np.zeros(system.n_states)] * 8
    simulate(system, [p] * 8, t_end=10.0, quiet=True)  # warm up: compile and load both libraries
    runs = {"single run": lambda: simulate(system, p, t_end=args.t, record_every=10, quiet=True),
            "8-member batch": lambda: simulate(system, [p] * 8, t_end=args.t, record_every=40, quiet=True),
            "8-member exponents (3 + 1 transverse)": lambda: largest_exponents_batch(
                system, [p] * 8, n=3, transverse=1, x0=x0, t_transient=0.0, t_end=args.t, quiet=True),
            "8-member exponents, recording the state": lambda: largest_exponents_batch(
                system, [p] * 8, n=3, transverse=1, x0=x0, t_transient=0.0, t_end=args.t, quiet=True,
                record_every=40)}
    best = {name: min(_cpu(fn) for _ in range(args.repeat)) for name, fn in runs.items()}
    model = next((ln.split(":", 1)[1].strip() for ln in _cpuinfo().splitlines() if ln.startswith("model name")), "?")
    print(f"CPU {model}; lanes vector width {vector_width()} bits; lanes flags {' '.join(LANES_FLAGS)}")
    print(f"V0 = {args.V0}, k = {args.k}, span {args.t:g} tau, CPU seconds (best of {args.repeat}):")
    base = best["single run"]
    for name, c in best.items():
        print(f"  {name:40s} {c:8.2f} s   {c / base:5.2f}x the single run")
    both = best["8-member batch"] + best["8-member exponents (3 + 1 transverse)"]
    print(f"  {'exponent window before (batch + exponents)':40s} {both:8.2f} s   {both / base:5.2f}x the single run")
    one = best["8-member exponents, recording the state"]
    print(f"  {'exponent window now (one recording run)':40s} {one:8.2f} s   {one / base:5.2f}x the single run")


if __name__ == "__main__":
    main()
