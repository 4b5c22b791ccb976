"""``stickslip attractors`` (which motions coexist, at one point or along a parameter) and
``stickslip basin-stability`` (how robust synchronisation is)."""
from __future__ import annotations

import argparse

import numpy as np

from ..attractor_continuation import continue_attractors
from ..attractor_plots import attractor_values_plot, fractions_plot
from ..basins import attractors, sync_basin_stability
from ..errors import ParameterError
from ..plots import save
from ..support import check_integer
from ..sweeps.atlas import attractor_atlas
from .common import add_box_option, add_model_options, emit_json, figure_path, model_from_args, parse_state


def _sampler(args: argparse.Namespace, system) -> dict:
    around = "zero" if args.around == "zero" else parse_state(system, args.around)
    return dict(around=around, size=args.size, symmetry=None if args.symmetry == "generic" else args.symmetry,
                n=args.n, seed=args.seed)


def _evidence(args: argparse.Namespace) -> dict:
    return dict(budget=args.budget, window=args.window, h=args.h, tol=args.tol, box=args.box)


def _attractors(args: argparse.Namespace) -> int:
    system, params = model_from_args(args)
    unused = [flag for flag, v, needs in (("--values2", args.values2, args.param2), ("--workers", args.workers,
              args.param2), ("--scheduler", args.scheduler, args.param2), ("--param2", args.param2, args.param),
              ("-o/--out", args.out, args.param), ("--plot", args.plot, args.param)) if v is not None and needs is None]
    if unused:
        raise ParameterError(f"{', '.join(unused)} only apply along a parameter (--param, and --param2 for the "
                             f"second one); give them with it or leave them out")
    if args.param is None:
        res = attractors(system, params, cvodes_check=args.cvodes_check, **_sampler(args, system), **_evidence(args))
        if args.json:
            emit_json({"parameters": params.to_dict(), **res.to_dict()})
        else:
            print(res)
        return 0
    if args.start is None or args.stop is None:
        raise ParameterError("--param needs --from and --to (the range of values)")
    values = np.linspace(args.start, args.stop, check_integer("--values", args.values, low=1, high=10_000))
    if args.param2 is not None:
        return _atlas(args, system, params, values)
    cont = continue_attractors(system, params, args.param, values, folder=args.out, quiet=args.quiet or args.json,
                               cvodes_check=args.cvodes_check, **_sampler(args, system), **_evidence(args))
    if args.plot:
        save(fractions_plot(cont), args.plot)
        save(attractor_values_plot(cont), args.plot.with_name(args.plot.stem + "_values" + args.plot.suffix))
    if args.json:
        emit_json({"parameters": params.to_dict(), **cont.to_dict()})
    else:
        print(cont)
    return 0


def _atlas(args: argparse.Namespace, system, params, values) -> int:
    if not args.values2 or args.out is None:
        raise ParameterError("--param2 needs --values2 (one or more values) and -o/--out (the atlas folder)")
    rows = attractor_atlas(system, params, args.param, values, args.param2, args.values2, args.out,
                           workers=args.workers, scheduler=args.scheduler, cvodes_check=args.cvodes_check,
                           **_sampler(args, system), **_evidence(args))
    if args.plot:
        for v, cont in zip(args.values2, rows):
            save(fractions_plot(cont), args.plot.with_name(f"{args.plot.stem}_{args.param2}-{v:g}{args.plot.suffix}"))
    if args.json:
        emit_json({"parameters": params.to_dict(), "param2": args.param2, "values2": args.values2,
                   "rows": [c.to_dict() for c in rows]})
    else:
        for v, cont in zip(args.values2, rows):
            print(f"{args.param2} = {v:g}: {cont}")
    return 0


def _basin_stability(args: argparse.Namespace) -> int:
    system, params = model_from_args(args)
    around = "zero" if args.around == "zero" else parse_state(system, args.around)
    res = sync_basin_stability(system, params, size=args.size, n=args.n, around=around, seed=args.seed,
                               **_evidence(args))
    if args.json:
        emit_json({"parameters": params.to_dict(), **res.to_dict()})
    else:
        print(res)
    return 0


def _add_evidence(p: argparse.ArgumentParser) -> None:
    p.add_argument("--n", type=int, default=64, help="number of starts (per value)")
    p.add_argument("--around", default="zero", help="'zero' or a state (16 numbers or NAME=VALUE pairs)")
    p.add_argument("--seed", type=int, default=0, help="seed of the sampler")
    p.add_argument("--budget", type=float, default=2e4, help="evidence budget per start, tau")
    p.add_argument("--window", type=float, default=1000.0, help="first window, tau (each next one doubles)")
    p.add_argument("--h", type=float, default=1e-3, help="RK4 step, tau")
    p.add_argument("--tol", type=float, default=1e-3, help="exponents inside ±tol at 4 standard errors are zero")
    add_box_option(p)


def register(sub) -> None:
    p = sub.add_parser("attractors", help="which motions coexist: basin fractions at a point or along a parameter")
    add_model_options(p)
    _add_evidence(p)
    p.add_argument("--size", type=float, default=1e-3, help="perturbations uniform in [-size, size] per state")
    p.add_argument("--symmetry", choices=("generic", "symmetric", "antisymmetric"), default="generic",
                   help="perturbations kept on the synchronisation manifold, off it, or generic")
    p.add_argument("--cvodes-check", action="store_true",
                   help="decide the first start that RK4's step leaves undecided again by CVODES (~4 ms CPU per tau)")
    p.add_argument("--param", default=None, help="continue along this parameter (e.g. V0)")
    p.add_argument("--from", dest="start", type=float, default=None, help="first value of --param")
    p.add_argument("--to", dest="stop", type=float, default=None, help="last value of --param")
    p.add_argument("--values", type=int, default=40, help="number of values of --param")
    p.add_argument("-o", "--out", default=None, help="folder keeping each finished value (a rerun resumes)")
    p.add_argument("--plot", type=figure_path, default=None, help="stacked-fraction figure (and NAME_values.EXT)")
    p.add_argument("--param2", default=None, help="a second parameter (e.g. k): one continuation per value")
    p.add_argument("--values2", type=float, nargs="+", default=None, help="the values of --param2")
    p.add_argument("--workers", type=int, default=None, help="local processes for the --param2 rows")
    p.add_argument("--scheduler", default=None, help="a Dask scheduler address for the --param2 rows")
    p.set_defaults(func=_attractors)

    p = sub.add_parser("basin-stability", help="fraction of perturbations of the synchronous attractor that return")
    add_model_options(p)
    _add_evidence(p)
    p.add_argument("--size", type=float, nargs="+", default=[1e-3], help="perturbation size(s): one row each")
    p.set_defaults(func=_basin_stability)
