"""``stickslip simulate``: one RK4 run to an .npz trajectory file."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import plots
from ..evidence import step_verdict
from ..runs import simulate
from ..stepcheck import check_step
from ..support import make_folder
from .common import add_model_options, emit_json, model_from_args, parse_state


def _simulate(args: argparse.Namespace) -> int:
    system, params = model_from_args(args)
    x0 = parse_state(system, args.x0)
    traj = simulate(system, params, t_end=args.t_end, t_transient=args.t_transient, h=args.h, x0=x0,
                    record_every=args.record_every, quiet=args.quiet)
    out = {"file": None, "samples": len(traj), "t": [float(traj.t[0]), float(traj.t[-1])],
           "final_state": dict(zip(traj.names, map(float, traj.x[-1])))}
    if args.output:
        out["file"] = str(traj.save(args.output))
    if args.check_step:
        out["step_check"] = check_step(system, params, traj).to_dict()
        out["verdict_check"] = step_verdict(system, params, traj)
        out["step_check"]["agree"] = out["step_check"]["agree"] and out["verdict_check"]["agree"]
    if args.plot:
        make_folder(args.plot)
        title = f"Phase trajectories, V0 = {params['V_I0']:g}" if "V_I0" in params.names else "Phase trajectories"
        out["figure"] = str(plots.save(plots.phase_portraits(traj, title), Path(args.plot) / "phase_portraits.png"))
    if args.json:
        emit_json(out)
    else:
        print(f"{out['samples']} samples, tau {out['t'][0]:g} .. {out['t'][1]:g}"
              + (f", written to {out['file']}" if out["file"] else ""))
        if "step_check" in out:
            sc = out["step_check"]
            verdict = "agree" if sc["agree"] else "DISAGREE"
            print(f"step check (h vs h/2): {verdict} by {sc['mode']} "
                  f"(pointwise {sc['max_pointwise_difference']:.2e}, "
                  f"statistics z = {sc['max_statistics_z']:.2f})")
            vc = out["verdict_check"]
            print(f"verdict check: label at h = {vc['h']['h']:g}: {vc['h']['label']} (lambda1 {vc['h']['lambda1']:+.4f} "
                  f"± {vc['h']['stderr1']:.4f}, max h|lambda| {vc['h']['max_h_lambda']:.2f}); at h/2: {vc['h/2']['label']} "
                  f"(lambda1 {vc['h/2']['lambda1']:+.4f} ± {vc['h/2']['stderr1']:.4f}); "
                  f"{'same' if vc['agree'] else 'NOT the same'} (z = {vc['z']:.2f})")
    if args.check_step and not out["step_check"]["agree"]:
        print("the run is not converged in h: use a smaller --h", file=sys.stderr)
        return 1
    return 0


def register(sub) -> None:
    p = sub.add_parser("simulate", help="fixed-step RK4 run of the model to an .npz file")
    add_model_options(p)
    p.add_argument("--t-end", type=float, default=12000.0, help="end time of the run, tau")
    p.add_argument("--h", type=float, default=1e-3, help="RK4 step, tau (the paper's)")
    p.add_argument("--t-transient", type=float, default=0.0, help="record from this time on, tau")
    p.add_argument("--record-every", type=int, default=10, help="record every N steps")
    p.add_argument("--x0", default=None,
                   help="initial state: 16 comma-separated numbers or NAME=VALUE,... (default: zeros)")
    p.add_argument("-o", "--output", default=None, help="trajectory file (.npz)")
    p.add_argument("--plot", default=None, metavar="DIR", help="write phase portraits into DIR")
    p.add_argument("--check-step", action="store_true", help="repeat at h/2 and compare: statistics, and the verdict (same label, same "
                   "largest exponent within 3 standard errors)")
    p.set_defaults(func=_simulate)
