"""Writing a generated model folder safely: never over anything the toolkit did not write, atomically.

A folder may be replaced only when it is new, empty, or a generated model of the current
format (``manifest.json`` with ``"format": FORMAT``) holding nothing but the files its
manifest lists, each with the sha256 listed: a user's file, folder or edit, a symbolic link,
or an older or unknown manifest make it refused, naming what would be lost.  A new folder is
written beside the target, then swapped in (the old one renamed aside, the new one renamed
into place), so a reader sees the old model or the new one, never a mixture, and an
interrupted write leaves the old model in place; the old one is deleted only once the new
one is in place and only if it still holds nothing else.  Model folders are made 0700 (their
files 0600) whatever the umask.  A folder of the cache that the toolkit regenerates by itself
(``build_system``, the variants) and that holds anything else is moved aside, not refused
(:func:`clear_cache_entry`): no user chose that folder, so "give another folder" cannot apply.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
import warnings
from collections.abc import Callable
from pathlib import Path

from stickslip.errors import OutputError
from stickslip.support import make_folder, set_aside

#: The manifest's ``"format"`` marker of a generated model folder.
FORMAT = "stickslip-model-1"
MANIFEST = "manifest.json"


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


def _entries(folder: Path) -> list[Path]:
    """Everything under ``folder`` but ``__pycache__`` folders holding only ``.pyc`` files."""
    out = []
    for p in sorted(folder.rglob("*")):
        parts = p.relative_to(folder).parts
        if "__pycache__" in parts:
            cache = folder.joinpath(*parts[:parts.index("__pycache__") + 1])
            if p == cache or (p.suffix == ".pyc" and p.is_file() and not p.is_symlink()):
                continue
        out.append(p)
    return out


def not_written_by_us(folder: Path) -> list[str]:
    """What a replacement of the generated folder ``folder`` would lose that the toolkit did not
    write: files its manifest does not list or whose bytes differ, symbolic links, folders with
    no listed file, listed files that are missing.  Raises OutputError when ``folder`` holds no
    manifest of the current format."""
    try:
        manifest = json.loads((folder / MANIFEST).read_text())
        listed = manifest["files"] if manifest.get("format") == FORMAT else None
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        listed = None
    if not isinstance(listed, dict):
        names = [p.relative_to(folder).as_posix() for p in _entries(folder)]
        raise OutputError(f"output {folder} is a non-empty folder that is not a generated stickslip model of "
                          f"this version (no manifest.json of format {FORMAT!r} listing its files; older "
                          f"model folders too): refusing to replace it and its {len(names)} entries "
                          f"({_some(names)}): give a new or empty folder, or move them out")
    extra = []
    for p in _entries(folder):
        rel = p.relative_to(folder).as_posix()
        if p.is_symlink():
            extra.append(f"{rel} (symbolic link)")
        elif p.is_dir():
            if not any(name.startswith(rel + "/") for name in listed):
                extra.append(f"{rel}/")
        elif rel != MANIFEST and (rel not in listed or hashlib.sha256(p.read_bytes()).hexdigest() != listed[rel]):
            extra.append(rel if rel not in listed else f"{rel} (edited)")
    return extra + [f"{rel} (missing)" for rel in listed if not (folder / rel).is_file()]


def _some(names: list[str]) -> str:
    return ", ".join(names[:5]) + (", ..." if len(names) > 5 else "")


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
        extra = not_written_by_us(out)
        if extra:
            raise OutputError(f"output {out} is a generated model but also holds what stickslip did not write "
                              f"({_some(extra)}); refusing to replace it: move them out or give another folder")
    return out


def clear_cache_entry(folder: Path) -> None:
    """Let :func:`install_folder` regenerate the cache's model folder ``folder``: one holding
    anything the toolkit did not write (an edited or foreign file, an unreadable manifest) is
    moved aside with a warning naming both paths (:func:`~stickslip.support.set_aside`), never
    deleted; one holding only its own files is left to be replaced."""
    if not folder.is_dir() or not any(folder.iterdir()):
        return
    try:
        extra = not_written_by_us(folder)
    except OutputError:
        extra = [f"no manifest.json of format {FORMAT!r}"]
    if extra:
        set_aside(folder, f"it no longer holds what stickslip generated there ({_some(extra)})", stacklevel=4)


def install_folder(out: Path, fill: Callable[[Path], None]) -> Path:
    """Write a new folder with ``fill(tmp)`` beside ``out`` and swap it in (see the module docstring).

    ``out`` is checked with :func:`check_target` first; returns the absolute target.
    """
    out = check_target(out)
    make_folder(out.parent, private=True)  # missing parents 0700 too, whatever the umask
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.new-", dir=out.parent))
    old = None
    try:
        fill(tmp)
        for path in [tmp, *tmp.rglob("*")]:  # whatever the umask: folders 0700, files 0600
            if not path.is_symlink():
                os.chmod(path, 0o700 if path.is_dir() else 0o600)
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
            _remove_old(old)
    return out


def _remove_old(old: Path) -> None:
    """Delete the replaced folder, unless something foreign arrived in it after the last check."""
    if any(old.iterdir()) and not_written_by_us(old):
        warnings.warn(f"the replaced model folder, kept as {old}, holds files stickslip did not write "
                      f"({_some(not_written_by_us(old))}); it is left for you to sort out", RuntimeWarning,
                      stacklevel=3)
        return
    shutil.rmtree(old, ignore_errors=True)
