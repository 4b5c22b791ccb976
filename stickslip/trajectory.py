"""Trajectory: sampled times and states with names and metadata; atomic .npz save / load."""
from __future__ import annotations

import json
import os
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import FileFormatError, StateError

FORMAT = "stickslip-trajectory-1"


@dataclass
class Trajectory:
    """``t`` (samples,), ``x`` (samples, states), state ``names`` and run metadata ``meta``."""

    t: np.ndarray
    x: np.ndarray
    names: list[str]
    meta: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        """The time series of one state, by name: ``trajectory["dX_I2"]``."""
        try:
            return self.x[:, self.names.index(name)]
        except ValueError:
            raise StateError(f"unknown state {name!r}; allowed: {self.names}") from None

    def __len__(self) -> int:
        return len(self.t)

    def save(self, path: str | Path) -> Path:
        """Write ``.npz`` with a JSON metadata entry, atomically (temporary file, then rename)."""
        path = Path(path)
        meta = dict(self.meta, format=FORMAT, names=list(self.names))
        fd, tmp = tempfile.mkstemp(suffix=".npz", dir=path.parent if str(path.parent) else ".")
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, t=self.t, x=self.x, meta=np.array(json.dumps(meta)))
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        return path

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a file written by :meth:`save`; a truncated or foreign file is a FileFormatError."""
        try:
            with np.load(path, allow_pickle=False) as data:
                meta = json.loads(str(data["meta"]))
                t, x = np.array(data["t"]), np.array(data["x"])
        except FileNotFoundError:
            raise
        except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as exc:
            raise FileFormatError(f"{path} is not a stickslip trajectory file: {exc}") from None
        if meta.get("format") != FORMAT:
            raise FileFormatError(f"{path} has format {meta.get('format')!r}; expected {FORMAT!r}")
        names = meta.pop("names")
        meta.pop("format")
        if x.ndim != 2 or x.shape != (len(t), len(names)):
            raise FileFormatError(f"{path}: x has shape {x.shape}, t {t.shape}, {len(names)} names")
        return cls(t, x, names, meta)
