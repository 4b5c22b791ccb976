"""Writing a generated model folder safely: never over anything but a generated model, atomically.

A generated folder is recognised by its ``manifest.json`` (``"format": FORMAT``) and by holding
nothing but the files that manifest lists.  A new folder is written beside the target, then
swapped in (the old one renamed aside, the new one renamed into place, the old one deleted), so
a reader sees the old model or the new one, never a mixture, and an interrupted write leaves the
old model in place.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from stickslip.errors import OutputError

#: The manifest's ``"format"`` marker of a generated model folder.
FORMAT = "stickslip-model-1"
MANIFEST = "manifest.json"
#: What a generated folder held before manifests carried ``format`` and ``files``.
_LEGACY_SUFFIXES = (".casadi", ".md", ".py", ".c", ".h")


def _files(folder: Path) -> list[str]:
    """Relative POSIX paths of the files under ``folder``, ``__pycache__`` excluded, sorted."""
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*")
                  if not p.is_dir() and "__pycache__" not in p.relative_to(folder).parts)


def file_hashes(folder: Path) -> dict[str, str]:
    """``{relative path: sha256 of its bytes}`` for every file but the manifest (the manifest's
    ``"files"`` entry)."""
    return {name: hashlib.sha256((folder / name).read_bytes()).hexdigest()
            for name in _files(folder) if name != MANIFEST}


def read_manifest(folder: Path) -> dict | None:
    """The folder's manifest if it is a generated model's (current or legacy format), else None."""
    try:
        manifest = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(manifest, dict):
        return None
    if manifest.get("format") == FORMAT and isinstance(manifest.get("files"), dict):
        return manifest
    legacy = {"states", "parameters", "functions", "c", "source_hash"}
    return manifest if "format" not in manifest and legacy <= set(manifest) else None


def foreign_files(folder: Path, manifest: dict) -> list[str]:
    """Files in a generated folder that its manifest does not account for (a user's files)."""
    listed = manifest.get("files")
    if isinstance(listed, dict):
        return [f for f in _files(folder) if f != MANIFEST and f not in listed]
    return [f for f in _files(folder) if f != MANIFEST and not f.endswith(_LEGACY_SUFFIXES)]


def check_target(out: Path) -> Path:
    """The absolute target folder, if writing a model there may replace what it holds.

    Allowed: a path that does not exist, an empty folder, or a generated model folder holding
    only its own files.  Raises OutputError naming the path otherwise: a file, a symbolic link,
    a folder with other content, or the current working directory (or one above it).
    """
    out = Path(os.path.abspath(out))
    cwd = Path.cwd().resolve()
    if out.is_symlink():
        raise OutputError(f"output {out} is a symbolic link; allowed: a new folder or a generated model folder")
    if out.exists() and not out.is_dir():
        raise OutputError(f"output {out} is a file, not a folder; allowed: a new folder or a generated model folder")
    if out.exists() and (out.resolve() == cwd or out.resolve() in cwd.parents):
        raise OutputError(f"output {out} is the current working directory or contains it; give a subfolder "
                          f"(e.g. --out {out / 'model'})")
    if out.is_dir() and any(out.iterdir()):
        manifest = read_manifest(out)
        if manifest is None:
            raise OutputError(f"output {out} is a non-empty folder that is not a generated stickslip model "
                              f"(no manifest.json with format {FORMAT!r}); refusing to replace it: give a new "
                              f"or empty folder")
        extra = foreign_files(out, manifest)
        if extra:
            raise OutputError(f"output {out} is a generated model but also holds files it did not write "
                              f"({', '.join(extra[:5])}{', ...' if len(extra) > 5 else ''}); refusing to "
                              f"replace it: move them out or give another folder")
    return out


def install_folder(out: Path, fill: Callable[[Path], None]) -> Path:
    """Write a new folder with ``fill(tmp)`` beside ``out`` and swap it in (see the module docstring).

    ``out`` is checked with :func:`check_target` first; returns the absolute target.
    """
    out = check_target(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.new-", dir=out.parent))
    old = None
    try:
        fill(tmp)
        os.chmod(tmp, 0o755)
        check_target(out)  # again, just before the swap: nothing foreign arrived meanwhile
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
            os.replace(out, old)  # an empty placeholder is replaced by the old folder
        try:
            os.replace(tmp, out)
        except BaseException:
            if old is not None:
                os.replace(old, out)
                old = None
            raise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    return out
