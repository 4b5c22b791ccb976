"""Cost of the attractor search (issue 23) per start, against the plain lanes batch of the same span.

Run by hand:  python benchmarks/bench_attractors.py [--V0 0.05] [--n 16] [--budget 20000] [--symmetry generic]
Runs :func:`stickslip.attractors` from ``--n`` starts within 1e-3 of the zero state, then, as the
baseline in the same run, one plain lanes batch of the same ``--n`` starts (recorded every 100 steps) over the span each start
actually used (its own span in the result); prints CPU seconds of both, the ratio (target: <= 1.2x),
what the evidence stopped on, and the extrapolation to the 40 x 64 atlas along V0.  Also the CPU model,
the lanes' vector width and flags, since the ratio depends on them.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from stickslip.basins import attractors, sample_starts
from stickslip.compiler import LANES_FLAGS, _cpuinfo, vector_width
from stickslip.params import Parameters
from stickslip.runs import simulate
from stickslip.system import System


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--V0", type=float, default=0.05)
    ap.add_argument("--k", type=float, default=0.1)
    ap.add_argument("--n", type=int, default=16)
    ap.add_argument("--budget", type=float, default=2e4)
    ap.add_argument("--symmetry", choices=("generic", "symmetric"), default="generic")
    args = ap.parse_args()
    system = System.load()
    p = Parameters.paper(V0=args.V0, k=args.k)
    sym = None if args.symmetry == "generic" else args.symmetry
    simulate(system, [p] * 8, t_end=10.0, quiet=True)  # warm up: compile and load both libraries
    c0, w0 = time.process_time(), time.perf_counter()
    res = attractors(system, p, n=args.n, size=1e-3, symmetry=sym, budget=args.budget)
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    span = float(np.mean(res.spans))
    xs, _ = sample_starts(system, n=args.n, size=1e-3, symmetry=sym)
    c1 = time.process_time()
    simulate(system, [p] * args.n, x0=xs, t_end=round(span / 0.1) * 0.1, record_every=100, quiet=True)
    base = time.process_time() - c1
    model = next((ln.split(":", 1)[1].strip() for ln in _cpuinfo().splitlines() if ln.startswith("model name")), "?")
    print(f"CPU {model}; lanes vector width {vector_width()} bits; lanes flags {' '.join(LANES_FLAGS)}")
    print(res)
    print(f"attractors(): {cpu:.1f} s CPU, {wall:.1f} s wall for {args.n} starts (mean span {span:,.0f} tau)")
    print(f"plain lanes batch of the same starts and span: {base:.1f} s CPU  ->  ratio {cpu / base:.2f}x "
          f"(target <= 1.2x)")
    per = cpu / args.n
    print(f"per start {per:.2f} s CPU; a 40 x 64 atlas at this cost: {40 * 64 * per / 2 / 60:.0f} min on 2 cores")


if __name__ == "__main__":
    main()
