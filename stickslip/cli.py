"""The ``stickslip`` command line (argparse subcommands; ``--json`` prints one JSON object).

Subcommands are registered by small modules (``cli_*.py``), each with ``register(subparsers)``.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from .errors import StickSlipError

COMMAND_MODULES = ("stickslip.cli_model", "stickslip.cli_simulate", "stickslip.cli_analysis",
                   "stickslip.cli_reproduce")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="stickslip", description="Coupled stick-slip systems: "
                                     "verified equations, generated code and dynamics.")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise
            continue  # a command module not written yet
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except StickSlipError as exc:
        print(f"stickslip {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
