"""Options shared by the commands that run the model: parameters, step, spans, output."""
from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from .params import Parameters
from .system import System


def add_model_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--V0", type=float, default=None, help="belt speed of every subsystem (V_I0 = V_II0)")
    p.add_argument("--k", type=float, default=None, help="coupling of every subsystem (k_I = k_II); "
                   "not given in the paper, default 0.1 is ours")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="any other parameter by name (repeatable), e.g. --set mu0=0.7")
    p.add_argument("--model", default=None, help="a generated folder (default: the packaged paper model)")
    p.add_argument("--json", action="store_true", help="print one JSON object to stdout")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def model_from_args(args: argparse.Namespace) -> tuple[System, Parameters]:
    system = System.load(args.model)
    overrides = {}
    if args.V0 is not None:
        overrides["V0"] = args.V0
    if args.k is not None:
        overrides["k"] = args.k
    for item in args.set:
        name, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"--set expects NAME=VALUE, got {item!r}")
        overrides[name] = value
    return system, Parameters.defaults(system, **overrides)


def parse_state(system: System, text: str | None) -> np.ndarray | None:
    """``--x0`` as 16 comma-separated numbers or NAME=VALUE pairs (others zero)."""
    if text is None:
        return None
    x = np.zeros(system.n_states)
    items = [s for s in text.split(",") if s.strip()]
    if all("=" in s for s in items):
        for s in items:
            name, _, value = s.partition("=")
            x[system.index(name.strip())] = float(value)
        return x
    return system.check_state([float(s) for s in items], "x0")


def emit_json(obj) -> None:
    json.dump(obj, sys.stdout, default=_default)
    sys.stdout.write("\n")


def _default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o)}")
