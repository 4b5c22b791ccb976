"""``stickslip orbit`` (a periodic orbit and its Floquet multipliers) and the cycle branches of
``stickslip continuation --cycles``."""
from __future__ import annotations

import argparse


from .common import add_model_options, emit_json, model_from_args, parse_state
from ..errors import ParameterError

ORBIT_KEYS = ("period", "x0", "multipliers", "in_phase_multipliers", "anti_phase_multipliers", "stable",
              "synchronisation_stable", "trivial_multiplier_error", "residual")


def _orbit(args: argparse.Namespace) -> int:
    from ..orbits import orbit_from_run, periodic_orbit

    system, params = model_from_args(args)
    x0 = parse_state(system, args.x0)
    if (x0 is None) != (args.period is None):
        raise ParameterError("--x0 and --period go together (a seed); without them the seed is --from-run")
    if x0 is None:
        o = orbit_from_run(system, params, t_transient=args.t_transient, t_end=args.t_end, h=args.h,
                           n_segments=args.segments, tol=args.tol, quiet=args.quiet or None)
    else:
        o = periodic_orbit(system, params, x0, args.period, n_segments=args.segments, h=args.h, tol=args.tol)
    d = o.to_dict()
    out = {k: d[k] for k in ORBIT_KEYS}
    out.update(parameters=params.to_dict(), state=d["state"], synchronous=d["synchronous"], h=d["h"],
               segments=d["segments"])
    if args.json:
        emit_json(out)
    else:
        print(repr(o))
    return 0


def continuation_with_cycles(args: argparse.Namespace) -> int:
    """``stickslip continuation --cycles``: the equilibrium branch and every cycle branch born at its
    Hopf points, {"branches": [...], "bifurcations": [...]}."""
    from ..orbits import bifurcation_branches, json_ready, parameter_mask

    system, params = model_from_args(args)
    start = args.start if args.start is not None else parameter_mask(params, args.param)[1]
    r = json_ready(bifurcation_branches(system, params, args.param, start, args.stop, n=args.n,
                                        location_tol=args.tol))
    if args.json:
        emit_json(r)
        return 0
    for k, b in enumerate(r["branches"]):
        vals = [q[args.param] for q in b["points"]]
        span = f"{min(vals):.6g} .. {max(vals):.6g}" if vals else "-"
        print(f"branch {k}: {b['kind']} ({b.get('origin', 'equilibria')}), {len(vals)} points, "
              f"{args.param} {span}" + (f"; stopped: {b['stopped']}" if b.get("stopped") else ""))
    for b in r["bifurcations"]:
        crit = f", {b['criticality']}" if b.get("criticality") else ""
        print(f"  {b['type']:16s} {args.param} = {b[args.param]:.8g} on branch {b['branch']} "
              f"({b.get('subspace')}{crit})")
    print(f"{r['seconds']:.1f} s")
    return 0


def register(sub) -> None:
    p = sub.add_parser("orbit", help="periodic orbit by shooting: period, Floquet multipliers, stability")
    add_model_options(p)
    p.add_argument("--from-run", action="store_true",
                   help="seed from the end of a run from zeros (the default when --x0 is not given)")
    p.add_argument("--x0", default=None, help="seed state: 16 numbers or NAME=VALUE pairs (with --period)")
    p.add_argument("--period", type=float, default=None, help="seed period (tau)")
    p.add_argument("--segments", type=int, default=1, help="multiple-shooting segments")
    p.add_argument("--h", type=float, default=1e-3, help="largest RK4 step (tau)")
    p.add_argument("--t-transient", type=float, default=10000.0, help="--from-run: Poincaré sections from this time (tau)")
    p.add_argument("--t-end", type=float, default=12000.0, help="--from-run: end of the run (tau)")
    p.add_argument("--tol", type=float, default=1e-10, help="shooting residual tolerance (max-norm, relative)")
    p.set_defaults(func=_orbit)


__all__ = ["register", "continuation_with_cycles"]
