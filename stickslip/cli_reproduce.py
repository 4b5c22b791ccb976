"""``stickslip reproduce`` and ``stickslip sweep``."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from .cli_common import add_model_options, emit_json


def _reproduce(args: argparse.Namespace) -> int:
    from .reproduce import reproduce

    t0 = time.perf_counter()
    s = reproduce(out=args.out, quick=args.quick, workers=args.workers, quiet=args.quiet or None)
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
    if not s["verify"].get("available"):
        print(f"  verify summary unavailable: {s['verify'].get('reason')}")
    return 0


def _values(start: float, stop: float, n: int, log: bool):
    from .sweep import grid

    return grid(start, stop, n, log)


def _sweep(args: argparse.Namespace) -> int:
    from .cli_common import model_from_args
    from .sweep import SweepSpec, run_sweep

    system, _ = model_from_args(args)
    # the base: every parameter the user set, except the swept one(s)
    base = {}
    if args.V0 is not None and args.param != "V0" and args.param2 != "V0":
        base["V0"] = args.V0
    if args.k is not None and args.param != "k" and args.param2 != "k":
        base["k"] = args.k
    for item in args.set:
        name, _, value = item.partition("=")
        base[name] = float(value)
    for name in (args.state, args.section_state):
        if name is not None:
            system.index(name)  # StateError for an unknown name
    perturb = {}
    if args.perturb:
        perturb[args.perturb_state] = args.perturb
    kind = "map" if args.map else "bifurcation"
    spec = SweepSpec(
        param=args.param, values=_values(args.start, args.stop, args.n, args.log), kind=kind,
        mode=args.mode, param2=args.param2 if kind == "map" else None,
        values2=_values(args.from2, args.to2, args.n2, args.log2) if kind == "map" else (),
        state=args.state, method=args.method, section_state=args.section_state,
        section_value=args.section_value, direction=args.direction,
        t_transient=args.t_transient, t_record=args.t_record, h=args.h, record_every=args.record_every,
        lyapunov=args.lyapunov, transverse=args.transverse, n_exponents=args.n_exponents,
        t_lyapunov=args.t_lyapunov, base=base, perturb=perturb, model=args.model)
    res = run_sweep(spec, args.out, workers=args.workers, scheduler=args.scheduler, batch=args.batch,
                    quiet=args.quiet or None, limit=args.limit, retry_failed=args.retry_failed)
    if args.plot:
        from . import plots

        fig = plots.regime_map(res) if kind == "map" else plots.bifurcation_diagram(res)
        plots.save(fig, args.plot)
    summary = res.summary()
    if args.json:
        emit_json(summary)
    else:
        print(f"stickslip sweep: {summary['finished']}/{summary['n_points']} points in {args.out} "
              f"({summary['computed_now']} computed now in {summary['seconds']:.1f} s, "
              f"{len(summary['failed'])} failed)" + (f"; plot {args.plot}" if args.plot else ""))
        for f in summary["failed"][:5]:
            print(f"  failed {f['values']}: {f['error']}", file=sys.stderr)
    return 0 if (res.complete or args.limit) and not summary["failed"] else 1


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="run the whole paper: verify, the two cases, figures 2-7, "
                       "equilibria, Lyapunov spectra, summary.json and report.md")
    p.add_argument("--out", default="results", help="output folder (default ./results)")
    p.add_argument("--quick", action="store_true", help="shorter spans (a smoke test, ~20 s)")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default 2)")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_reproduce)

    p = sub.add_parser("sweep", help="bifurcation diagram over one parameter, or a 2-D regime map; "
                       "resumable, on a process pool or a Dask cluster")
    add_model_options(p)
    p.add_argument("--param", default="V0", help="parameter (or group name) to sweep (default V0)")
    p.add_argument("--from", dest="start", type=float, default=0.001)
    p.add_argument("--to", dest="stop", type=float, default=0.08)
    p.add_argument("--n", type=int, default=200, help="number of values")
    p.add_argument("--log", action="store_true", help="logarithmic spacing")
    p.add_argument("--mode", choices=("fresh", "follow"), default="fresh",
                   help="fresh: zero start at every point; follow: seed from the previous point's final "
                   "state, both directions (hysteresis)")
    p.add_argument("--state", default="X_I2", help="state whose maxima / section values are drawn")
    p.add_argument("--method", choices=("maxima", "section"), default="maxima")
    p.add_argument("--section-state", default=None, help="section plane: this state = --section-value "
                   "(default d<state>)")
    p.add_argument("--section-value", type=float, default=0.0)
    p.add_argument("--direction", type=int, default=1, choices=(-1, 0, 1))
    p.add_argument("--t-transient", type=float, default=10000.0)
    p.add_argument("--t-record", type=float, default=2000.0)
    p.add_argument("--h", type=float, default=1e-3)
    p.add_argument("--record-every", type=int, default=10)
    p.add_argument("--lyapunov", action="store_true", help="largest exponents at every point")
    p.add_argument("--transverse", action="store_true", help="transverse exponents at every point")
    p.add_argument("--n-exponents", type=int, default=4)
    p.add_argument("--t-lyapunov", type=float, default=1000.0, help="span averaged for the exponents")
    p.add_argument("--perturb", type=float, default=0.0, help="add this to --perturb-state at the start")
    p.add_argument("--perturb-state", default="X_II1")
    p.add_argument("--map", action="store_true", help="2-D map over (--param, --param2): regime and "
                   "largest exponent")
    p.add_argument("--param2", default="k")
    p.add_argument("--from2", type=float, default=0.01)
    p.add_argument("--to2", type=float, default=1.0)
    p.add_argument("--n2", type=int, default=10)
    p.add_argument("--log2", action="store_true")
    p.add_argument("-o", "--out", default="sweep", help="output folder (one file per point)")
    p.add_argument("--plot", default=None, help="write the diagram / map to this PNG")
    p.add_argument("--workers", type=int, default=None, help="local worker processes (default: all cores)")
    p.add_argument("--scheduler", default=None, help="a Dask scheduler address tcp://host:port")
    p.add_argument("--batch", type=int, default=None, help="points per task (fresh mode)")
    p.add_argument("--limit", type=int, default=None, help="stop after this many new points")
    p.add_argument("--retry-failed", action="store_true", help="recompute points that failed before")
    p.set_defaults(func=_sweep)
