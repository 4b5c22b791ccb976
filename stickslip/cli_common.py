"""Options shared by the commands that run the model: parameters, step, spans, output."""
from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from .atomic import json_default
from .errors import ParameterError, StateError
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
            raise ParameterError(f"--set expects NAME=VALUE, got {item!r}")
        overrides[name] = value
    return system, Parameters.defaults(system, **overrides)


def parse_state(system: System, text: str | None) -> np.ndarray | None:
    """``--x0`` as n comma-separated numbers or NAME=VALUE pairs (the others zero)."""
    if text is None:
        return None
    items = [s.strip() for s in text.split(",") if s.strip()]
    if any("=" in s for s in items):
        x = np.zeros(system.n_states)
        seen = set()
        for s in items:
            name, sep, value = s.partition("=")
            if not sep:
                raise StateError(f"--x0 item {s!r} is not NAME=VALUE")
            i = system.index(name.strip())
            if i in seen:
                raise StateError(f"--x0 sets {name.strip()} twice")
            seen.add(i)
            x[i] = _number(value, f"--x0 {name.strip()}")
        return system.check_state(x, "x0")
    return system.check_state([_number(s, f"--x0 entry (give {system.n_states} numbers or NAME=VALUE pairs)")
                               for s in items], "x0")


def _number(text: str, what: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise StateError(f"{what}: {text!r} is not a number") from None


def emit_json(obj) -> None:
    json.dump(obj, sys.stdout, default=json_default)
    sys.stdout.write("\n")
