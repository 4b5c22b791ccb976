"""Throughput of the paper-length V0 bifurcation sweep against the numba baseline in the same run.

    python benchmarks/bench_sweep.py [--n 200] [--workers 2] [--numba-steps 3000000]

Times ``stickslip sweep --param V0 --from 0.001 --to 0.08 --n N -o DIR --quiet`` (a subprocess:
pool start, batched runs, sections, evidence and labels, point files and the summary all
included) and the numba RK4 of ``bench_simulate.py`` (best of 3 over ``--numba-steps``).  The
ratio is RK4 steps per second of the sweep (N x t_end / h over its wall time) over numba's
single-run rate; issue 13's target is >= 7x on 2 cores.  A fresh output folder each run, so
nothing is resumed.
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_simulate import H, NX, RECORD_EVERY, _build_numba, best_of, loadavg, machine, paper_vector  # noqa: E402

T_END = 12000.0  # the sweep's default t_end (paper section 5)


def numba_ns_per_step(steps: int) -> tuple[float, float]:
    """(wall, CPU) ns per step of the numba baseline, best of 3 after a JIT warm-up."""
    _, run = _build_numba()
    p = paper_vector()
    run(np.zeros(NX), p, H, 20, RECORD_EVERY, np.empty((3, NX)))
    out = np.empty((steps // RECORD_EVERY + 1, NX))
    wall, cpu = best_of(lambda: run(np.zeros(NX), p, H, steps, RECORD_EVERY, out), 3)
    return wall / steps * 1e9, cpu / steps * 1e9


def sweep_seconds(n: int, workers: int | None) -> float:
    """Wall seconds of one fresh ``stickslip sweep`` of n points."""
    folder = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    cmd = [sys.executable, "-m", "stickslip.cli", "sweep", "--param", "V0", "--from", "0.001", "--to", "0.08",
           "--n", str(n), "-o", str(folder / "out"), "--quiet"] + (["--workers", str(workers)] if workers else [])
    try:
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        return time.perf_counter() - t0
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=200, help="sweep points (default 200)")
    ap.add_argument("--workers", type=int, default=None, help="sweep workers (default: the sweep's own, all CPUs)")
    ap.add_argument("--numba-steps", type=int, default=3_000_000, help="steps of each numba baseline run")
    args = ap.parse_args(argv)
    print(f"# {machine()}; load average at start {loadavg()}")
    nb_wall, nb_cpu = numba_ns_per_step(args.numba_steps)
    wall = sweep_seconds(args.n, args.workers)
    nb_after, _ = numba_ns_per_step(args.numba_steps)
    steps = args.n * int(round(T_END / H))
    ns = wall / steps * 1e9
    base = min(nb_wall, nb_after)
    print(f"numba baseline: {nb_wall:.0f} ns per step wall before the sweep, {nb_after:.0f} after "
          f"({nb_cpu:.0f} CPU); best {base:.0f} used")
    print(f"sweep of {args.n} points x {T_END:g} tau (h = {H:g}): {wall:.1f} s wall for {steps:.3g} steps = "
          f"{ns:.1f} ns per step = {base / ns:.2f}x numba's single-run rate (target >= 7x)")
    print(f"(load average at the end {loadavg()})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
