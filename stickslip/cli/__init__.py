"""The ``stickslip`` command line (argparse subcommands; ``--json`` prints one JSON object).

Subcommands are registered by the modules of this package, each with ``register(subparsers)``;
options use the Python API's names (``--t-transient``, ``--t-end``, ``--h``, ``--x0``,
``--record-every``) and ``--help`` shows every default.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys

from .. import __version__
from ..errors import StickSlipError
from ..support import set_progress_mode

COMMAND_MODULES = ("model", "simulate", "analysis", "sweep", "reproduce", "convergence", "orbits", "attractors",
                   "chart")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="stickslip", allow_abbrev=False, description="Coupled stick-slip "
                                     "systems: verified equations, generated code and dynamics.")
    parser.add_argument("--version", action="version", version=f"stickslip {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    _no_abbreviations(sub)
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


class _Defaults(argparse.ArgumentDefaultsHelpFormatter):
    """Shows each option's default, unless it is None or False or the help already names it."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if action.default is None or action.default is False or action.default == argparse.SUPPRESS \
                or "default" in text:
            return text
        return super()._get_help_string(action)


def _no_abbreviations(sub) -> None:
    """Subcommand options must be spelt out (``--t`` is not silently ``--t-end``); help shows defaults."""
    make = sub.add_parser

    def add_parser(*args, **kwargs):
        kwargs["formatter_class"] = _Defaults
        return make(*args, allow_abbrev=False, **kwargs)

    sub.add_parser = add_parser


#: What an interrupted command leaves, unless its subcommand sets ``kept`` (a function of the args).
NOTHING_KEPT = "nothing was written (results are written only when a command finishes)"


def main(argv: list[str] | None = None) -> int:
    """Run one command; exit status 0 (done), 1 (a check failed), 2 (an error, printed), 130 (Ctrl-C:
    one line saying what was kept, no traceback)."""
    args = build_parser().parse_args(argv)
    set_progress_mode("none" if getattr(args, "quiet", False) else getattr(args, "progress", "auto"))
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        kept = getattr(args, "kept", None)
        print(f"stickslip {args.command}: interrupted: {kept(args) if kept else NOTHING_KEPT}", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (``stickslip verify | head``): stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except (StickSlipError, OSError) as exc:
        print(f"stickslip {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
