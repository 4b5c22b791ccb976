"""The ``stickslip`` command line (argparse subcommands; ``--json`` prints one JSON object).

Subcommands are registered by small modules (``cli_*.py``), each with ``register(subparsers)``.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from . import __version__
from .errors import StickSlipError

COMMAND_MODULES = ("stickslip.cli_model", "stickslip.cli_simulate", "stickslip.cli_analysis",
                   "stickslip.cli_reproduce", "stickslip.cli_orbits")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="stickslip", allow_abbrev=False, description="Coupled stick-slip "
                                     "systems: verified equations, generated code and dynamics.")
    parser.add_argument("--version", action="version", version=f"stickslip {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    _no_abbreviations(sub)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise
            continue  # a command module not written yet
        module.register(sub)
    return parser


def _no_abbreviations(sub) -> None:
    """Subcommand options must be spelt out: ``--t`` is not silently ``--t-end``."""
    make = sub.add_parser

    def add_parser(*args, **kwargs):
        return make(*args, allow_abbrev=False, **kwargs)

    sub.add_parser = add_parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (StickSlipError, OSError) as exc:
        print(f"stickslip {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
