"""``stickslip convergence``: the eps -> 0 study of one case (regularised vs dry friction)."""
from __future__ import annotations

import argparse

from ..convergence import DEFAULT_STUDY_BUDGET, convergence_study
from ..sync import stick_text
from .common import add_model_options, emit_json, model_from_args, parse_state


def _convergence(args: argparse.Namespace) -> int:
    system, params = model_from_args(args)
    out = convergence_study(system, params, t_transient=args.t_transient, t_end=args.t_end,
                            budget=args.budget, h=args.h,
                            x0=parse_state(system, args.x0), eps_values=tuple(args.eps),
                            renorm_every=args.renorm_every, rtol=args.rtol, mu_s=args.mu_s,
                            quiet=args.quiet or None)
    if args.json:
        emit_json(out)
        return 0
    print(f"{'eps':>8} {'integrator':13} {'step/tol':>9} {'lambda_1':>10} {'stderr':>8} {'lambda by':14} {'regime':12} "
          f"{'stick':36} {'sync rms':>9} {'s':>6}")
    for r in out["rows"]:
        how = r.get("h", r.get("rtol"))
        if "regime" not in r:
            print(f"{r['eps']:8.0e} {r['integrator']:13} {how:9.2g}  {r.get('skipped') or r.get('failed')}")
            continue
        sync = "-" if r["sync_error_rms"] is None else f"{r['sync_error_rms']:.1e}"
        print(f"{r['eps']:8.0e} {r['integrator']:13} {how:9.2g} {r['largest_exponent']:10.4f} "
              f"{r['stderr']:8.4f} {r['exponent_method']:14} {r['regime']:12} "
              f"{stick_text(max(r['stick_fraction']), r['stick_tol']):36} "
              f"{sync:>9} {r['seconds']:6.1f}")
        if "exponents" in r:
            shown = ", ".join(f"{v:+.4f}±{e:.4f}" for v, e in zip(r["exponents"], r["exponent_stderr"]))
            two = r["two_trajectory"]
            print(f"{'':8} saltation spectrum: {shown}; two-trajectory lambda_1 = "
                  f"{two['largest_exponent']:+.4f}±{two['stderr']:.4f}")
    print(f"verdict: {out['verdict']} ({out['why']}); over [{out['t_transient']:g}, {out['t_end']:g}] tau: "
          f"{out['stopped']}; {out['seconds']:.0f} s")
    return 0


def register(sub) -> None:
    p = sub.add_parser("convergence", help="regularised (eps = 1e-4 ... 1e-6) against dry friction (eps = 0): "
                                           "exponent, regime, stick fraction, sync error and a verdict")
    add_model_options(p)
    p.add_argument("--t-transient", type=float, default=1000.0, help="averaging starts here (tau)")
    p.add_argument("--t-end", type=float, default=3000.0, help="end of every run (tau from 0)")
    p.add_argument("--budget", type=float, default=None,
                   help=f"an undecided study doubles its window while t_end stays within this (tau from 0; "
                        f"default {DEFAULT_STUDY_BUDGET:g})")
    p.add_argument("--h", type=float, default=1e-3, help="RK4 step (also run at h/2); output grid unit")
    p.add_argument("--x0", default=None, help="initial state, e.g. X_I1=0.01 (default zeros)")
    p.add_argument("--eps", type=float, nargs="+", default=[1e-4, 1e-5, 1e-6], help="regularisation widths")
    p.add_argument("--renorm-every", type=float, default=1.0, help="two-trajectory renormalisation interval")
    p.add_argument("--rtol", type=float, default=1e-9, help="CVODES and event-driven tolerance (atol = rtol/100)")
    p.add_argument("--mu-s", type=float, default=None, help="static coefficient at eps = 0 (default mu0)")
    p.set_defaults(func=_convergence)
