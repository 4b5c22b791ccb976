"""Where things live: the packaged model folder and the user's compile/model cache.

A leaf module: both ``derivation`` and the runtime import it, it imports nothing of theirs.
"""
from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

from platformdirs import user_cache_path


def packaged_folder() -> Path:
    """The paper model's generated folder: package data ``stickslip.generated`` when installed,
    the checkout's ``generated/`` when ``stickslip`` is imported from a source tree."""
    try:
        return Path(str(resources.files("stickslip.generated")))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parent.parent / "generated"


def cache_dir() -> Path:
    """The compile and trust cache: ``$STICKSLIP_CACHE``, else the user's cache folder for
    ``stickslip`` as platformdirs names it (Linux: ``$XDG_CACHE_HOME/stickslip``, else
    ``~/.cache/stickslip``; macOS: ``~/Library/Caches/stickslip``; Windows:
    ``%LOCALAPPDATA%\\stickslip\\Cache``).  Not created here."""
    if os.environ.get("STICKSLIP_CACHE"):
        return Path(os.environ["STICKSLIP_CACHE"])
    return user_cache_path("stickslip", appauthor=False)
