"""Options shared by the commands that run the model: parameters, step, spans, output."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from ..errors import ParameterError, StateError
from ..params import Parameters
from ..support import PROGRESS_MODES, dumps
from ..system import System


def add_model_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--V0", type=float, default=None, help="belt speed of every subsystem (V_I0 = V_II0)")
    p.add_argument("--k", type=float, default=None, help="coupling of every subsystem (k_I = k_II); "
                   "not given in the paper, default 0.1 is ours")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="any other parameter by name (repeatable), e.g. --set mu0=0.7")
    p.add_argument("--model", default=None, help="a generated folder (default: the packaged paper model); "
                   "it holds native code that is compiled and run: use only folders you trust")
    p.add_argument("--json", action="store_true", help="print one JSON object to stdout")
    add_progress_options(p)


def add_box_option(p: argparse.ArgumentParser) -> None:
    """``--box``: the labeller's box (default None: the model's stated ``System.box``)."""
    p.add_argument("--box", type=float, default=None,
                   help="a state component beyond ±BOX is unbounded (default: the model's stated box, 10 for the paper's)")


def add_progress_options(p: argparse.ArgumentParser) -> None:
    """``--progress auto|bar|plain|none`` and ``--quiet`` (= none), read by :func:`stickslip.cli.main`."""
    p.add_argument("--progress", choices=PROGRESS_MODES, default="auto",
                   help="progress on stderr: auto (a bar on a terminal, a plain line per finished task "
                   "otherwise), bar, plain or none")
    p.add_argument("--quiet", action="store_true", help="no progress (--progress none)")


def overrides_from_args(args: argparse.Namespace, system: System, skip: tuple = ()) -> dict[str, object]:
    """--V0, --k and --set NAME=VALUE as parameter overrides (names in ``skip`` left out); a
    parameter set twice (``--V0 0.01 --set V_I0=0.02``) is an error naming both."""
    given = [("--V0", "V0", args.V0), ("--k", "k", args.k)]
    for item in args.set:
        name, sep, value = item.partition("=")
        if not sep:
            raise ParameterError(f"--set expects NAME=VALUE, got {item!r}")
        given.append((f"--set {item}", name.strip(), value))
    overrides, setter = {}, {}
    for flag, name, value in given:
        if value is None or name in skip:
            continue
        for target in Parameters.defaults(system).targets(name):
            if target in setter:
                raise ParameterError(f"{target} is set twice, by {setter[target]} and {flag}; give it once")
            setter[target] = flag
        overrides[name] = value
    return overrides


def model_from_args(args: argparse.Namespace) -> tuple[System, Parameters]:
    """The System of ``--model`` and its parameters with the command line's overrides."""
    system = System.load(args.model)
    return system, Parameters.defaults(system, **overrides_from_args(args, system))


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


def figure_path(text: str) -> Path:
    """An argparse type: a figure's path ending in .png, .pdf or .svg (checked before any work)."""
    path = Path(text)
    if path.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise argparse.ArgumentTypeError(f"--plot must end in .png, .pdf or .svg; got {text!r}")
    return path


def emit_json(obj) -> None:
    """One strict JSON object on stdout (non-finite numbers as null)."""
    sys.stdout.write(dumps(obj) + "\n")
