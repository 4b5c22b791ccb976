"""``stickslip derive``, ``stickslip verify`` (they load the SymPy side lazily) and ``stickslip trust``."""
from __future__ import annotations

import argparse


def _verify(args: argparse.Namespace) -> int:
    from derivation.verify import cli

    return cli(as_json=args.json)


def _derive(args: argparse.Namespace) -> int:
    from derivation.codegen import cli

    return cli(out=args.out, check=args.check, n=args.n, box=args.box)


def _trust(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..errors import FileFormatError
    from ..system import System

    folder = Path(args.dir).resolve()
    if not folder.is_dir():
        raise FileFormatError(f"model folder {folder} is not a folder" if folder.exists()
                              else f"model folder {folder} does not exist")
    System(folder, compile=False, trust=True)  # the manifest and every file's hash checked first
    print(f"trusted {folder}: its native code may now be compiled and loaded (until any file in it changes)")
    return 0


def register(sub) -> None:
    """Add the ``verify``, ``derive`` and ``trust`` subcommands."""
    p = sub.add_parser("verify", help="check every printed equation and number of the paper")
    p.add_argument("--json", action="store_true", help="print one JSON object (strict JSON: no NaN)")
    p.set_defaults(func=_verify)

    p = sub.add_parser("derive", help="regenerate generated/ from the derivation",
                       description="Derive the model and write a generated model folder. DIR is replaced only "
                                   "if it is new, empty or a generated model holding nothing else (atomically: "
                                   "written beside, then swapped); anything else is refused. A model folder "
                                   "holds native code that is compiled and loaded: treat it as trusted code.")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (default: the project's generated/, or the installed package's)")
    p.add_argument("--n", type=int, default=2,
                   help="number of coupled subsystems (2 = the paper, 1 = its ref. [4]); other than 2 needs --out")
    p.add_argument("--box", type=float, default=None, metavar="B",
                   help="the model's scale: a state component beyond +-B is unbounded (default 10, measured on "
                        "the paper's parameters); other than the default needs --out")
    p.add_argument("--check", action="store_true",
                   help="check DIR: every file against the hashes in its manifest, and (when built from the "
                        "command line) against a fresh derivation with the options it records; exit 1 naming "
                        "the files that differ")
    p.set_defaults(func=_derive, kept=lambda a: "the new model is built aside and swapped in when complete: "
                   f"{a.out or 'generated/'} holds the old model or the complete new one")

    p = sub.add_parser("trust", help="trust a model folder you did not generate, so its native code may be loaded",
                       description="Record DIR's present content (the sha256 of every file, manifest included) "
                                   "in your private trust record: its C code will then be compiled and loaded. "
                                   "Folders your own stickslip derived are trusted already; any later edit of a "
                                   "file makes the folder untrusted again. Only trust folders whose code you "
                                   "would run.")
    p.add_argument("dir", metavar="DIR", help="a generated model folder")
    p.set_defaults(func=_trust)
