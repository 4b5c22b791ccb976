"""Cost of a sweep point with exponents against a plain sweep point, both through the same batch
code (:func:`stickslip.sweeps.point.compute_batch`, one task of 8 points = one SIMD block).

Run by hand:  python benchmarks/bench_sweep_exponents.py [--spans 1000 12000] [--repeat 3] [--quick]

The points: V0 evenly over [0.005, 0.08], k = 0.1, zero start (synchronous runs), the paper's
protocol (t_transient = 10,000, t_end = 12,000, h = 0.001, recording every 10).  With exponents:
the 2 largest in-manifold and the largest transverse one (n_exponents = 2, n_transverse = 1),
averaged over ``lyapunov_span`` from the state at t_end.  Target (issue 13): <= 3x a plain point
with the exponents over the paper span (12,000).  Plain and exponent tasks take turns, best of
--repeat; CPU time (``time.process_time``, all threads) is the comparable figure on a shared
machine, wall time is printed too.  ``--old`` also times the unbatched path this replaced (per
point, :func:`transverse_exponents` with all 16 columns) over the first span.
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np

from stickslip.lyapunov import transverse_exponents
from stickslip.sweeps import SweepSpec, grid
from stickslip.sweeps.point import compute_batch
from stickslip.sweeps.spec import make_params
from stickslip.system import System


def _timed(fn) -> tuple[float, float, object]:
    c0, t0 = time.process_time(), time.perf_counter()
    out = fn()
    return time.process_time() - c0, time.perf_counter() - t0, out


def _old_path(spec: SweepSpec, points: list[dict], x_ends: list) -> None:
    """What a sweep point did before issue 13's lanes: 16 tangent columns, one point at a time."""
    system = System.load()
    for pt, x in zip(points, x_ends):
        transverse_exponents(system, make_params(system, spec, pt["values"]), t_transient=0.0,
                             t_end=spec.lyapunov_span, h=spec.h, x0=x, quiet=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--spans", type=float, nargs="+", default=[1000.0, 12000.0],
                    help="lyapunov_span values, tau (default: the sweep default 1000 and the paper span 12000)")
    ap.add_argument("--points", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--old", action="store_true", help="also time the unbatched 16-column path (first span)")
    ap.add_argument("--quick", action="store_true", help="t_transient 1000, t_end 1200, spans scaled by 1/10")
    args = ap.parse_args()
    scale = 0.1 if args.quick else 1.0
    base = dict(values=grid(0.005, 0.08, args.points), base={"k": 0.1}, t_transient=10000.0 * scale,
                t_end=12000.0 * scale, record_every=10)
    plain = SweepSpec(**base)
    with_exp = {L: SweepSpec(**base, lyapunov=True, n_exponents=2, n_transverse=1, lyapunov_span=L * scale)
                for L in args.spans}
    points = plain.point_list()
    print(f"load average at start: {os.getloadavg()}; nproc {os.cpu_count()}; lanes {System.load().lanes}")
    compute_batch(SweepSpec(**dict(base, t_transient=1.0, t_end=2.0), lyapunov=True).to_dict(), points)  # warm up
    cpu: dict[str, list[float]] = {}
    wall: dict[str, list[float]] = {}
    res = None
    for _ in range(args.repeat):
        for name, spec in [("plain", plain)] + [(f"span {L:g}", s) for L, s in with_exp.items()]:
            c, w, res = _timed(lambda: compute_batch(spec.to_dict(), points))
            assert all(r["error"] is None for r in res), [r["error"] for r in res]
            cpu.setdefault(name, []).append(c)
            wall.setdefault(name, []).append(w)
    if args.old:
        first = with_exp[args.spans[0]]
        c, w, _ = _timed(lambda: _old_path(first, points, [r["x_end"] for r in res]))
        cpu["old path, exponents only"], wall["old path, exponents only"] = [c], [w]
    n = len(points)
    c_plain, w_plain = min(cpu["plain"]), min(wall["plain"])
    print(f"{n} points, t_end = {plain.t_end:g}, h = {plain.h:g}; exponents: n_exponents = 2, n_transverse = 1; "
          f"best of {args.repeat}")
    print("| variant | CPU s per point | wall s per point | CPU vs plain | wall vs plain |")
    print("|---|---:|---:|---:|---:|")
    for name in cpu:
        c, w = min(cpu[name]), min(wall[name])
        print(f"| {name} | {c / n:.3f} | {w / n:.3f} | {c / c_plain:.2f}x | {w / w_plain:.2f}x |")
    lam = np.array([[r.get("lambda1", np.nan), r.get("lambda_t", np.nan)] for r in res])
    print(f"last run's lambda1, lambda_t per point [1/tau]:\n{np.array2string(lam, precision=4)}")
    print(f"load average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
