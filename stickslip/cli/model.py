"""``stickslip derive`` and ``stickslip verify`` (they load the SymPy side lazily)."""
from __future__ import annotations

import argparse


def _verify(args: argparse.Namespace) -> int:
    from derivation.verify import cli

    return cli(as_json=args.json)


def _derive(args: argparse.Namespace) -> int:
    from derivation.codegen import cli

    return cli(out=args.out, check=args.check, n=args.n)


def register(sub) -> None:
    p = sub.add_parser("verify", help="check every printed equation and number of the paper")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_verify)

    p = sub.add_parser("derive", help="regenerate generated/ from the derivation")
    p.add_argument("--out", default=None, help="output folder (default: the project's generated/)")
    p.add_argument("--n", type=int, default=2,
                   help="number of coupled subsystems (2 = the paper, 1 = its ref. [4]); needs --out")
    p.add_argument("--check", action="store_true",
                   help="regenerate into a temporary folder; exit 1 naming the files that differ")
    p.set_defaults(func=_derive)
