"""``stickslip sweep``: a bifurcation diagram or a 2-D regime map into a resumable folder."""
from __future__ import annotations

import argparse
import sys

from .. import plots
from ..regimes import DEFAULT_TOL
from ..sweeps import SweepSpec, grid, run_sweep
from ..sweeps.spec import SWEEP_BUDGET, SWEEP_MEMBERS, SWEEP_WINDOW
from .common import add_model_options, emit_json, model_from_args, overrides_from_args


def _sweep(args: argparse.Namespace) -> int:
    system, _ = model_from_args(args)
    # the base: every parameter the user set, except the swept one(s)
    base = overrides_from_args(args, system, skip=(args.param, args.param2 if args.map else None))
    for name in (args.state, args.section_state):
        if name is not None:
            system.index(name)  # StateError for an unknown name
    perturb = {}
    if args.perturb:
        perturb[args.perturb_state] = args.perturb
    kind = "map" if args.map else "bifurcation"
    spec = SweepSpec(
        param=args.param, values=grid(args.start, args.stop, args.n, args.log), kind=kind,
        mode=args.mode, param2=args.param2 if kind == "map" else None,
        values2=grid(args.from2, args.to2, args.n2, args.log2) if kind == "map" else (),
        state=args.state, method=args.method, section_state=args.section_state,
        section_value=args.section_value, direction=args.direction,
        t_transient=args.t_transient, t_end=args.t_end, h=args.h, record_every=args.record_every,
        budget=args.budget, members=args.members, window=args.window, n_exponents=args.n_exponents, tol=args.tol,
        base=base, perturb=perturb, model=args.model)
    res = run_sweep(spec, args.out, workers=args.workers, scheduler=args.scheduler, batch=args.batch,
                    quiet=args.quiet or None, limit=args.limit, retry_failed=args.retry_failed)
    if args.plot:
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
    p.add_argument("--t-transient", type=float, default=10000.0, help="record from this time on, tau")
    p.add_argument("--t-end", type=float, default=12000.0, help="end time of each run, tau")
    p.add_argument("--h", type=float, default=1e-3, help="RK4 step, tau")
    p.add_argument("--record-every", type=int, default=10)
    p.add_argument("--budget", type=float, default=SWEEP_BUDGET, help="each point's label is decided by "
                   "`stickslip regime` from the run's final state: evidence budget per member, tau")
    p.add_argument("--members", type=int, default=SWEEP_MEMBERS, help="ensemble members of each decision")
    p.add_argument("--window", type=float, default=SWEEP_WINDOW, help="first evidence window, tau (then doubling)")
    p.add_argument("--n-exponents", type=int, default=3, help="exponents per member where only exponents decide "
                   "(in-manifold ones plus the largest transverse one for a synchronous run)")
    p.add_argument("--tol", type=float, default=DEFAULT_TOL, help="an exponent inside +-tol (1/tau) at 4 "
                   "standard errors is zero")
    p.add_argument("--perturb", type=float, default=0.0, help="add this to --perturb-state at the start")
    p.add_argument("--perturb-state", default="X_II1")
    p.add_argument("--map", action="store_true", help="2-D map over (--param, --param2): regime and "
                   "largest exponent (where exponents decided)")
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
    p.set_defaults(func=_sweep, kept=lambda a: f"finished sweep points are kept in {a.out}; run the same "
                   f"command to resume")
