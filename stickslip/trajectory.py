"""Trajectory: sampled times and states with names and metadata; atomic .npz save / load."""
from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .atomic import write_npz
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
        write_npz(path, t=self.t, x=self.x, meta=np.array(json.dumps(meta)))
        return path

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a file written by :meth:`save`; a truncated or foreign file is a FileFormatError."""
        try:
            data = np.load(path, allow_pickle=False)
            if not isinstance(data, np.lib.npyio.NpzFile):
                raise ValueError("a single array, not an .npz archive")
            with data:
                meta = json.loads(str(data["meta"]))
                t, x = np.array(data["t"]), np.array(data["x"])
        except FileNotFoundError:
            raise FileFormatError(f"no trajectory file {path}") from None
        except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as exc:
            reason = "not an .npz archive" if "pickle" in str(exc) else str(exc)
            raise FileFormatError(f"{path} is not a stickslip trajectory file: {reason}") from None
        if meta.get("format") != FORMAT:
            raise FileFormatError(f"{path} has format {meta.get('format')!r}; expected {FORMAT!r}")
        names = meta.pop("names")
        meta.pop("format")
        if x.ndim != 2 or x.shape != (len(t), len(names)):
            raise FileFormatError(f"{path}: x has shape {x.shape}, t {t.shape}, {len(names)} names")
        return cls(t, x, names, meta)
