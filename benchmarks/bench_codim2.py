"""Cost of the paper model's two-parameter Hopf curves and of the chart, against a plain
one-parameter equilibrium continuation measured in the same run.

Run by hand:  python benchmarks/bench_codim2.py [--repeat 3] [--no-chart]
Prints wall and CPU seconds (best of --repeat) of: the one-parameter continuation in V0 from
0.036 to 0.08 at k = 0.03 (45 values, Hopf points bisected: the baseline); the anti-phase and the
first in-phase Hopf curve continued from its points over V0 in [0.001, 0.08], k in [0.01, 10]
(log k); and ``sync_chart`` over that box (41 x 31 cells).  Ratios are curve / baseline.
"""
from __future__ import annotations

import argparse
import time

from stickslip.chart import sync_chart
from stickslip.codim2 import CurveOptions, continue_hopf
from stickslip.equilibria import continuation
from stickslip.params import Parameters
from stickslip.system import System


def _best(f, repeat: int) -> tuple[float, float, object]:
    best, cpu, out = float("inf"), float("inf"), None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = f()
        best, cpu = min(best, time.perf_counter() - t0), min(cpu, time.process_time() - c0)
    return best, cpu, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-chart", action="store_true", help="skip the chart (~25 s)")
    args = ap.parse_args()
    s = System.load()
    P = Parameters.defaults(s).replace(k=0.03)
    base, base_cpu, c = _best(lambda: continuation(s, P, "V0", 0.036, 0.08, n=45), args.repeat)
    print(f"one-parameter continuation (45 values): {base:.2f} s wall, {base_cpu:.2f} s CPU")
    first: dict = {}
    for q in c.bifurcations:
        first.setdefault(q["subspace"], q)
    opts = CurveOptions(bounds={"V0": (0.001, 0.08), "k": (0.01, 10.0)}, log=("k",))
    for block, q in first.items():
        w, cpu, r = _best(lambda: continue_hopf(s, P, q, ("V0", "k"), options=opts), args.repeat)
        print(f"{block} Hopf curve: {len(r.values)} points, {len(r.special)} codim-2 points, {w:.2f} s wall, "
              f"{cpu:.2f} s CPU; ratio {w / base:.1f} (wall), {cpu / base_cpu:.1f} (CPU)")
    if not args.no_chart:
        w, cpu, ch = _best(lambda: sync_chart(s, Parameters.defaults(s), "V0", (0.001, 0.08), "k", (0.01, 10.0)), 1)
        print(f"sync_chart 41 x 31: {len(ch.curves)} curves, {w:.1f} s wall, {cpu:.1f} s CPU; ratio {w / base:.1f}")


if __name__ == "__main__":
    main()
