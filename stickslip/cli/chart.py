"""``stickslip chart``: the synchronisation chart (Hopf and fold curves of steady sliding in
(V0, k) and the regions of its stability per block)."""
from __future__ import annotations

import argparse

from .common import add_progress_options, emit_json, overrides_from_args


def _chart(args: argparse.Namespace) -> int:
    from ..chart import sync_chart
    from ..chart_plots import sync_chart_figure
    from ..cycle_chart import cycle_charts
    from ..params import Parameters
    from ..plots import save
    from ..support import to_jsonable
    from ..system import System

    system = System.load(args.model)
    params = Parameters.defaults(system, **overrides_from_args(args, system, skip=("V0", "k")))
    chart = sync_chart(system, params, "V0", tuple(args.V0), "k", tuple(args.k), grid=tuple(args.grid))
    cycles = cycle_charts(system, params, chart) if args.cycles else []
    d = to_jsonable(chart.to_dict())
    cyc = [to_jsonable({"hopf": e["hopf"], "branch": e["branch"].to_dict(), "transverse": e["transverse"].to_dict()})
           for e in cycles]
    if args.plot:
        save(sync_chart_figure(d, cycles=cyc), args.plot)
    if args.json:
        emit_json({"parameters": params.to_dict(), **d, "cycles": cyc, "plot": args.plot})
    else:
        print(repr(chart))
        for c in chart.curves:
            print(repr(c))
        for e in cycles:
            print(repr(e["branch"]))
            print(repr(e["transverse"]))
    return 0


def register(sub) -> None:
    p = sub.add_parser("chart", help="Hopf/fold curves of steady sliding in (V0, k) and its stability per block")
    p.add_argument("--V0", type=float, nargs=2, default=[0.001, 0.08], metavar=("LO", "HI"),
                   help="belt speed range (V_I0 = V_II0)")
    p.add_argument("--k", type=float, nargs=2, default=[0.01, 10.0], metavar=("LO", "HI"),
                   help="coupling range (k_I = k_II; log axis when it spans a factor >= 100)")
    p.add_argument("--grid", type=int, nargs=2, default=[41, 31], metavar=("N_V0", "N_K"),
                   help="cells of the stability grid")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="any other parameter by name (repeatable), e.g. --set mu0=0.7")
    p.add_argument("--model", default=None, help="a generated folder (default: the packaged paper model); "
                   "it holds native code that is compiled and run: use only folders you trust")
    p.add_argument("--cycles", action="store_true", help="also the synchronous cycles born on the simple in-phase "
                   "Hopf curves: their in-phase folds / Neimark-Sacker points and transverse (anti-phase) "
                   "stability over k, sampled at the branch's cycles (~1-2 min)")
    p.add_argument("--plot", default=None, metavar="PNG", help="write the chart figure here")
    p.add_argument("--json", action="store_true", help="print one JSON object to stdout")
    add_progress_options(p)
    p.set_defaults(func=_chart)


__all__ = ["register"]
