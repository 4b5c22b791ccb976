"""``stickslip reproduce``: the whole paper into one folder."""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from ..paper import reproduce
from ..paper.settings import FIGURE_FORMATS
from .common import add_progress_options, emit_json


def _reproduce(args: argparse.Namespace) -> int:
    t0 = time.perf_counter()
    s = reproduce(out=args.out, quick=args.quick, workers=args.workers, quiet=args.quiet or None,
                  figure_format=args.format)
    if args.json:
        emit_json(s)
        return 0
    print(f"stickslip reproduce: wrote {Path(args.out) / 'report.md'}, summary.json and figures "
          f"in {time.perf_counter() - t0:.1f} s")
    if args.quick:
        print("  --quick: short spans, the verdicts below are indicative only (run without --quick)")
    for c in s["cases"]:
        print(f"  V0 = {c['V0']:g}: paper claims {c['claimed_regime']}, measured {c['regime']} -> "
              f"{c['verdict']}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="run the whole paper: verify, the two cases, figures 2-7, "
                       "equilibria, Lyapunov spectra, summary.json and report.md")
    p.add_argument("--out", default="results", help="output folder")
    p.add_argument("--quick", action="store_true", help="shorter spans (a smoke test, ~20 s)")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: up to 2)")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.add_argument("--format", choices=FIGURE_FORMATS, default="png",
                   help="file format of the figures (pdf and svg: vector); the report links them")
    add_progress_options(p)
    p.set_defaults(func=_reproduce, kept=lambda a: f"the figures finished so far are kept in {a.out}; "
                   f"summary.json and report.md are written when a run completes: run the same command again")
