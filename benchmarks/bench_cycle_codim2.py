"""Cost of the paper model's curves of cycle bifurcations in (V0, k), against the cycle branch they
start from, measured in the same run.

Run by hand:  python benchmarks/bench_cycle_codim2.py [--repeat 1]
Prints wall and CPU seconds (best of --repeat) of: the cycle branch born at the in-phase Hopf
point V0 = 0.0728536 at k = 0.025 (``cycles_from_hopf``, V0 in [0.06, 0.08]: the baseline); the
anti-phase (transverse) Neimark-Sacker curve from its point on that branch over V0 in
[0.0728, 0.085], k in [0.01, 0.1] (log k); and the in-phase Neimark-Sacker curve (a line
V0 = const) over k in [0.02, 0.1].  Ratios are curve / baseline, and per point.
"""
from __future__ import annotations

import argparse

from bench_codim2 import _best  # run from benchmarks/: the same best-of-N timer
from stickslip.codim2 import CurveOptions
from stickslip.cycle_codim2 import continue_cycle_bifurcation
from stickslip.orbits import cycles_from_hopf
from stickslip.params import Parameters
from stickslip.system import System


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    s = System.load()
    P = Parameters.paper(V0=0.0728536, k=0.025)
    base, base_cpu, br = _best(lambda: cycles_from_hopf(s, P, "V0", 0.0728536, bounds=(0.06, 0.08), n_segments=4),
                               args.repeat)
    print(f"cycle branch: {len(br.points)} cycles, {len(br.bifurcations)} bifurcations, {base:.2f} s wall, "
          f"{base_cpu:.2f} s CPU")
    kinds = [(b["type"], b["subspace"]) for b in br.bifurcations]
    runs = {"anti-phase NS curve": (kinds.index(("neimark_sacker", "anti_phase")), {"V0": (0.0728, 0.085)}),
            "in-phase NS line": (kinds.index(("neimark_sacker", "in_phase")), {"V0": (0.07, 0.08)})}
    for label, (i, box) in runs.items():
        opts = CurveOptions(bounds={**box, "k": (0.01, 0.1) if "anti" in label else (0.02, 0.1)}, log=("k",),
                            ds=0.03, ds_max=0.08, tol=1e-9)
        w, cpu, c = _best(lambda: continue_cycle_bifurcation(s, P, (br, i), ("V0", "k"), options=opts), args.repeat)
        print(f"{label}: {len(c.values)} points, {w:.2f} s wall, {cpu:.2f} s CPU ({cpu / len(c.values):.2f} s CPU "
              f"per point); ratio {w / base:.1f} (wall), {cpu / base_cpu:.1f} (CPU); ends: {'; '.join(c.stopped)}")


if __name__ == "__main__":
    main()
