"""A/B of the one-trajectory tangent loops of two commits' generated C, interleaved in one process.

Run by hand:  python benchmarks/bench_tangent_builds.py [--against 946927f] [--steps 300000] [--repeat 7]
Builds ``generated/c/stickslip_model.c`` of ``--against`` (a git revision) and of the working tree
with the lanes flags (``compiler.lanes_flags()``) into a temporary cache, then times, build after
build and round after round (best of ``--repeat``, CPU time), from the same chaotic state
(V0 = 0.002, k = 0.1, tau = 500): the plain single run (``stickslip_run``, the baseline of each
build), the bare 16-column tangent loop (``stickslip_tangent_run``) and the Benettin loop
(``stickslip_tangent_run_qr``, re-orthonormalised every 100 steps or less).  Prints ns per step,
the Benettin loop over the plain run, and the four largest and the most contracted exponents of
each build's Benettin run (round-off apart, the same).
"""
from __future__ import annotations

import argparse
import ctypes
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from stickslip import compiler
from stickslip.lyapunov import SPREAD_MAX, SPREAD_MIN
from stickslip.params import Parameters
from stickslip.runs import simulate
from stickslip.system import System

ROOT = Path(__file__).resolve().parents[1]
SOURCE = "generated/c/stickslip_model.c"


def _builds(against: str, tmp: Path) -> dict[str, ctypes.CDLL]:
    """The two builds, compiled by the toolkit's own compiler path into ``tmp``."""
    old = tmp / "against" / "stickslip_model.c"
    old.parent.mkdir()
    old.write_bytes(subprocess.run(["git", "show", f"{against}:{SOURCE}"], cwd=ROOT, check=True,
                                   capture_output=True).stdout)
    return {name: compiler.load_library(src, compiler.LANES_FLAGS)[1]
            for name, src in ((against, old), ("working tree", ROOT / SOURCE))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--against", default="946927f", help="git revision of the other build")
    ap.add_argument("--steps", type=int, default=300_000, help="steps per timed run (shorter is noisy)")
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    params = Parameters.paper(V0=0.002, k=0.1)
    x0 = simulate(System.load(), params, t_end=500.0, quiet=True).x[-1].copy()
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["STICKSLIP_CACHE"] = tmp  # the two builds stay out of the user's cache
        libs = _builds(args.against, Path(tmp))
        _compare(libs, x0, params.vector(), args.steps, args.repeat, (SPREAD_MAX, SPREAD_MIN))


def _compare(libs: dict, x0: np.ndarray, p: np.ndarray, n: int, repeat: int, spread: tuple[float, float]) -> None:
    D, L = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_longlong)
    for lib in libs.values():
        for f in (lib.stickslip_run, lib.stickslip_tangent_run, lib.stickslip_tangent_run_qr):
            f.restype = ctypes.c_longlong
    h, N = ctypes.c_double(1e-3), ctypes.c_longlong(n)

    def ptr(a: np.ndarray):
        return a.ctypes.data_as(D)

    def timed(call) -> float:
        c = time.process_time()
        status = call()
        if status:
            raise SystemExit(f"a run failed (status {status}): not timed")
        return time.process_time() - c

    best = {name: {"plain": np.inf, "bare": np.inf, "qr": np.inf} for name in libs}
    logs = {}
    for _ in range(repeat):
        for name, lib in libs.items():
            x, Q, mk, lg = x0.copy(), np.eye(16), np.array([100], np.int64), np.zeros(16)
            runs = {"plain": lambda: lib.stickslip_run(ptr(x), ptr(p), h, N, ctypes.c_longlong(n + 1),
                                                       ctypes.c_longlong(1), None),
                    "bare": lambda: lib.stickslip_tangent_run(ptr(x), ptr(Q), ptr(p), h, N),
                    "qr": lambda: lib.stickslip_tangent_run_qr(ptr(x), ptr(Q), ptr(p), h, N, ctypes.c_longlong(100),
                                                               mk.ctypes.data_as(L), ctypes.c_longlong(16),
                                                               ctypes.c_longlong(16), None, ctypes.c_double(spread[0]),
                                                               ctypes.c_double(spread[1]), ptr(lg))}
            for what, call in runs.items():
                x[:], Q[:], mk[0], lg[:] = x0, np.eye(16), 100, 0.0
                best[name][what] = min(best[name][what], timed(call))
            logs[name] = np.sort(lg)[::-1] / (n * 1e-3)
    print(f"{n:,} steps from a chaotic state (V0 = 0.002, k = 0.1), CPU time, best of {repeat}, interleaved")
    for name, b in best.items():
        per = {k: v / n * 1e9 for k, v in b.items()}
        print(f"  {name:14s} plain {per['plain']:5.0f}  bare tangent {per['bare']:5.0f}  Benettin {per['qr']:5.0f} ns "
              f"per step; Benettin / plain {b['qr'] / b['plain']:.2f}x; exponents "
              f"{np.array2string(logs[name][[0, 1, 2, 3, 15]], precision=6)}")


if __name__ == "__main__":
    main()
