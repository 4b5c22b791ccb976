"""``stickslip equilibria``, ``stickslip continuation``, ``stickslip lyapunov`` and ``stickslip regime``."""
from __future__ import annotations

import argparse

import numpy as np

from ..equilibria import MAX_RANDOM, continuation, fixed_points
from ..lyapunov import lyapunov_spectrum, transverse_exponents
from ..motion import DEFAULT_BUDGET, regime
from ..regimes import STABLE, sync_stability
from ..support import check_integer, check_number
from ..symmetry import is_equivariant
from .common import add_box_option, add_model_options, emit_json, model_from_args, parse_state


def _equilibria(args: argparse.Namespace) -> int:
    system, params = model_from_args(args)
    check_number("--box", args.box, low=0, low_open=True)
    check_integer("--random", args.random, low=0, high=MAX_RANDOM)
    fps = fixed_points(system, params, box=args.box, n_random=args.random)
    out = {"parameters": params.to_dict(), "equilibria": [f.to_dict() for f in fps]}
    if args.json:
        emit_json(out)
        return 0
    if not fps:
        print("no equilibrium found")
    for i, f in enumerate(fps):
        lead = f.eigenvalues[0]
        print(f"equilibrium {i}: {'stable' if f.stable else 'unstable'}, leading eigenvalue "
              f"{lead.real:.6g}{lead.imag:+.6g}i, residual {f.residual:.2e}")
        for name, v in f.state.items():
            if v != 0.0:
                print(f"  {name:10s} {v: .10g}")
        if f.normal_forces:
            print("  normal forces: " + ", ".join(f"{k} = {v:.6g}" for k, v in f.normal_forces.items()))
        for label, ev in (("in-phase", f.in_phase_eigenvalues), ("anti-phase", f.anti_phase_eigenvalues)):
            if ev is not None:
                print(f"  {label:10s} max Re = {np.max(ev.real):.6g}")
    return 0


def _continuation(args: argparse.Namespace) -> int:
    if args.cycles:
        from .orbits import continuation_with_cycles

        return continuation_with_cycles(args)
    system, params = model_from_args(args)
    c = continuation(system, params, param=args.param, start=args.start, stop=args.stop, n=args.n,
                     **({} if args.tol is None else {"tol": args.tol}))
    if args.json:
        emit_json(c.to_dict())
        return 0
    print(f"{len(c.branch)} points of {args.param} from {c.values[0]:.6g} to {c.values[-1]:.6g}"
          + (f"; stopped: {c.stopped}" if c.stopped else ""))
    for b in c.bifurcations:
        print(f"  {b['type']:5s} at {args.param} = {b[args.param]:.7g} ({b['subspace']}), "
              f"frequency {b['frequency']:.6g} per unit tau, {b['unstable_before']} -> "
              f"{b['unstable_after']} unstable eigenvalues")
    return 0


def _lyapunov(args: argparse.Namespace) -> int:
    system, params = model_from_args(args)
    x0 = parse_state(system, args.x0)
    kw = dict(t_transient=args.t_transient, t_end=args.t_end, h=args.h, x0=x0, tol=args.tol, quiet=args.quiet or None)
    transverse = bool(system.groups) and not args.no_transverse
    note = None
    if transverse and not is_equivariant(system, system.check_parameters(params)):
        transverse = False
        note = "subsystems not identical at these parameters: no synchronisation manifold, no transverse exponents"
    elif transverse and args.method == "cvodes":
        transverse = False
        note = "transverse exponents are RK4's only (stickslip lyapunov without --method cvodes)"
    if args.renorm_every is not None:  # else each method's own default
        kw["renorm_every"] = args.renorm_every
    full = lyapunov_spectrum(system, params, n=args.n, conserved=args.conserved, method=args.method, **kw)
    out = {"parameters": params.to_dict(), "exponents": full.exponents, "stderr": full.stderr,
           "sum": full.sum, "kaplan_yorke": full.kaplan_yorke, "kaplan_yorke_stderr": full.kaplan_yorke_stderr,
           "regime": full.regime, "at_rest": full.at_rest,
           "t_transient": full.t_transient, "t_end": full.t_end, "h": full.h, "renorm_every": full.renorm_every,
           "method": args.method,
           "transverse_exponents": None, "tangential_exponents": None, "synchronisation_stable": None,
           "note": note}
    if transverse:
        tr = transverse_exponents(system, params, **kw)
        out.update(transverse_exponents=tr.exponents, transverse_stderr=tr.stderr,
                   tangential_exponents=tr.tangential.exponents, tangential_regime=tr.tangential.regime,
                   synchronisation=sync_stability(tr, tol=args.tol)[0],
                   synchronisation_stable=STABLE[sync_stability(tr, tol=args.tol)[0]])
    if args.json:
        emit_json(out)
        return 0
    how = "CVODES with its sensitivities" if args.method == "cvodes" else f"RK4, h = {full.h:g}"
    print(f"Lyapunov exponents over tau in [{full.t_transient:g}, {full.t_end:g}] ({how}):")
    for lam, se in zip(full.exponents, full.stderr):
        print(f"  {lam: .6e} +- {se:.1e}")
    ky = (f"Kaplan-Yorke dimension {full.kaplan_yorke:.4f} ± {full.kaplan_yorke_stderr:.4f}"
          if np.isfinite(full.kaplan_yorke) else "no Kaplan-Yorke dimension (not the full spectrum)")
    print(f"sum {full.sum:.6g}; {ky}; regime from these exponents: {full.regime} (`stickslip regime` runs until "
          f"the evidence decides)")
    if out["transverse_exponents"] is not None:
        print("transverse exponents: " + " ".join(f"{v:.4e}" for v in out["transverse_exponents"]))
        print(f"synchronisation: {out['synchronisation']}")
    if note:
        print(note)
    return 0


def _regime(args: argparse.Namespace) -> int:
    system, params = model_from_args(args)
    res = regime(system, params, x0=parse_state(system, args.x0), budget=args.budget, members=args.members,
                 perturbation=args.perturbation, t_transient=args.t_transient, window=args.window, h=args.h,
                 tol=args.tol, seed=args.seed, box=args.box)
    if args.json:
        emit_json({"parameters": params.to_dict(), **res.to_dict()})
        return 0
    print(f"regime: {res.label}")
    if res.full_space:
        print(f"full space: {res.full_space}")
    print(f"evidence: {res.label.basis}")
    for g in res.groups:
        print(f"  {g['label']}")
    print(f"span {res.span:.6g} tau of the budget {res.budget:.6g}; {res.stopped}; {res.cpu:.1f} s CPU")
    return 0


def register(sub) -> None:
    p = sub.add_parser("equilibria", help="fixed points, eigenvalues and stability")
    add_model_options(p)
    p.add_argument("--box", type=float, default=1.0, help="half-width of the box of random Newton guesses (> 0)")
    p.add_argument("--random", type=int, default=8, help="number of random guesses besides the origin (>= 0)")
    p.set_defaults(func=_equilibria)

    p = sub.add_parser("continuation", help="follow an equilibrium in a parameter; fold and Hopf points")
    add_model_options(p)
    p.add_argument("--param", default="V0", help="parameter or group name (default V0)")
    p.add_argument("--from", dest="start", type=float, default=None, help="first value (default: the current one)")
    p.add_argument("--to", dest="stop", type=float, required=True, help="last value")
    p.add_argument("--n", type=int, default=51, help="number of values")
    p.add_argument("--tol", type=float, default=None,
                   help="bifurcation location tolerance in the parameter (default 1e-6; with --cycles, on cycle "
                        "branches relative and in arclength at folds, default 1e-7 and 1e-9)")
    p.add_argument("--cycles", action="store_true", help="also every cycle branch born at a Hopf point")
    p.set_defaults(func=_continuation)

    p = sub.add_parser("lyapunov", help="Lyapunov spectrum, transverse exponents, regime")
    add_model_options(p)
    p.add_argument("--n", type=int, default=None, help="number of exponents (default: all)")
    p.add_argument("--t-transient", type=float, default=1000.0, help="transient, not averaged, tau")
    p.add_argument("--t-end", type=float, default=11000.0, help="end time of the run, tau")
    p.add_argument("--h", type=float, default=1e-3, help="RK4 step, tau")
    p.add_argument("--renorm-every", type=float, default=None,
                   help="longest time between QR steps, tau (default 0.1; 2 with --method cvodes)")
    p.add_argument("--method", choices=("rk4", "cvodes"), default="rk4",
                   help="rk4: the compiled Benettin loop; cvodes: adaptive BDF with its forward sensitivities "
                        "(for stiff stick phases)")
    p.add_argument("--tol", type=float, default=1e-3, help="an exponent within tol of 0 counts as zero")
    p.add_argument("--x0", default=None, help="initial state: 16 numbers or NAME=VALUE pairs (default: zeros)")
    p.add_argument("--no-transverse", action="store_true", help="skip the transverse exponents")
    p.add_argument("--conserved", type=int, default=0,
                   help="number of conserved quantities of the flow (0 for the friction model)")
    p.set_defaults(func=_lyapunov)

    p = sub.add_parser("regime", help="what the motion is: an ensemble run until the evidence decides")
    add_model_options(p)
    p.add_argument("--x0", default=None, help="initial state: 16 numbers or NAME=VALUE pairs (default: zeros)")
    p.add_argument("--budget", type=float, default=DEFAULT_BUDGET, help="evidence budget per member, tau")
    p.add_argument("--members", type=int, default=8, help="ensemble size (the start and its perturbations)")
    p.add_argument("--perturbation", type=float, default=1e-8, help="max-norm of the members' perturbations")
    p.add_argument("--t-transient", type=float, default=0.0, help="run this long before the first window, tau")
    p.add_argument("--window", type=float, default=2000.0, help="first window, tau (each next one doubles)")
    p.add_argument("--h", type=float, default=1e-3, help="RK4 step, tau")
    p.add_argument("--tol", type=float, default=1e-3, help="exponents inside ±tol at 4 standard errors are zero")
    p.add_argument("--seed", type=int, default=0, help="seed of the perturbations")
    add_box_option(p)
    p.set_defaults(func=_regime)
