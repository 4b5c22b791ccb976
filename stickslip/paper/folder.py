"""The results folder of ``reproduce``: one run at a time, and nothing overwritten that it did not write.

Its own outputs (``summary.json``, ``report.md``, ``fig*.png`` / ``.pdf`` / ``.svg``) are listed with their sha256 in
:data:`LISTING`; a file with one of those names that is not listed with its current hash (the
user's own, or edited since) is refused before any work.  A second run into the folder while one
holds :data:`LOCK` is refused at once.
"""
from __future__ import annotations

import hashlib
import json
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from ..errors import OutputError
from ..support import dumps, exclusive_lock, make_folder, write_text
from .settings import FIGURE_FORMATS

LISTING = ".stickslip-reproduce.json"
LOCK = ".stickslip-reproduce.lock"
LISTING_FORMAT = 1
FIGURE_SUFFIXES = tuple(f".{f}" for f in FIGURE_FORMATS)


def is_output_name(name: str) -> bool:
    """Whether reproduce may write a file of this name (its summary, report and figures)."""
    return name in ("summary.json", "report.md") or (name.startswith("fig") and name.endswith(FIGURE_SUFFIXES))


def _sha256(path: Path) -> str | None:
    if not path.is_file() or path.is_symlink():
        return None
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _listed(out: Path) -> dict[str, str]:
    """{name: sha256} of the listing; a missing, damaged or foreign listing lists nothing."""
    try:
        d = json.loads((out / LISTING).read_text())
    except (OSError, ValueError):
        return {}
    files = d.get("files") if isinstance(d, dict) and d.get("format") == LISTING_FORMAT else None
    return {k: v for k, v in files.items() if isinstance(v, str)} if isinstance(files, dict) else {}


def _outputs(out: Path) -> list[str]:
    return sorted(p.name for p in out.iterdir() if is_output_name(p.name))


@contextmanager
def results_folder(out: str | Path) -> Iterator[Path]:
    """Create and lock ``out`` for one reproduce run; refuse (OutputError naming the files) if it
    holds outputs this toolkit did not write.  On leaving, even by an error or Ctrl-C, every output
    file in it is listed with its hash (those there before were checked; the new ones are this run's)."""
    out = make_folder(out)
    with exclusive_lock(out / LOCK, f"another `stickslip reproduce` is writing into {out} (it holds "
                        f"{out / LOCK}); wait for it to finish or use another --out"):
        listed = _listed(out)
        foreign = [n for n in _outputs(out) if listed.get(n) is None or listed[n] != _sha256(out / n)]
        if foreign:
            raise OutputError(f"{out} holds {', '.join(foreign)}, not written by stickslip reproduce (or changed "
                              f"since; no match in {LISTING}): reproduce does not overwrite them; move them away "
                              f"or use another --out")
        try:
            yield out
        finally:
            files = {n: _sha256(out / n) for n in _outputs(out)}
            write_text(out / LISTING, dumps({"format": LISTING_FORMAT, "files": files}, indent=1))
