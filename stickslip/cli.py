"""The ``stickslip`` command line (argparse subcommands; ``--json`` prints one JSON object)."""
from __future__ import annotations

import argparse
import sys


def _cmd_verify(args: argparse.Namespace) -> int:
    from derivation.verify import cli as verify_cli  # lazy: SymPy only for this command

    return verify_cli(as_json=args.json)


def _cmd_derive(args: argparse.Namespace) -> int:
    from derivation.codegen import cli as derive_cli

    return derive_cli(out=args.out, check=args.check)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="stickslip", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("verify", help="check every printed equation and number of the paper")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_verify)

    p = sub.add_parser("derive", help="regenerate generated/ from the derivation")
    p.add_argument("--out", default=None, help="output folder (default: the project's generated/)")
    p.add_argument("--check", action="store_true",
                   help="regenerate into a temporary folder; exit 1 naming files that differ")
    p.set_defaults(func=_cmd_derive)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
