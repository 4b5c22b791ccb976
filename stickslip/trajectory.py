"""Trajectory: sampled times and states with names and metadata; atomic .npz save / load."""
from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .errors import FileFormatError, StateError
from .support import atomic_path, check_number, dumps, optional_import, read_npz, write_npz

FORMAT = "stickslip-trajectory-1"


def run_metadata(system, p: np.ndarray, x0: np.ndarray, **fields) -> dict:
    """What every run records: the parameters by name, the start, the toolkit's version and the
    hashes of the generated C (``generated_hash``), of the manifest (``manifest_hash``) and of the
    native code that ran (``native_hash``: the C source compiled, or ``"casadi-vm"``), plus the
    run's own ``fields``."""
    return {"parameters": dict(zip(system.parameter_names, map(float, p))), "x0": list(map(float, x0)),
            "version": __version__, "generated_hash": system.generated_hash,
            "manifest_hash": getattr(system, "manifest_hash", None),
            "native_hash": getattr(system, "native_hash", None), **fields}


def state_long_name(name: str, names: list[str]) -> str:
    """A readable description of the state ``name`` among ``names`` (dimensionless, section 3's
    scaling): a coordinate q whose ``dq`` is also a state is "position q" ("angle q" for
    ``phi*``), ``dq`` is "velocity dq/dtau"; any other name is itself."""
    if name.startswith("d") and name[1:] in names:
        return f"velocity d{name[1:]}/dtau"
    if "d" + name in names:
        return f"angle {name}" if name.startswith("phi") else f"position {name}"
    return name


def _check_times(path, t: np.ndarray) -> None:
    """A time axis of real finite numbers, strictly increasing, else FileFormatError."""
    if t.dtype.kind != "f":
        raise FileFormatError(f"{path}: times t have dtype {t.dtype}; allowed: real floating-point numbers")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise FileFormatError(f"{path}: t[{bad[0]}] = {float(t[bad[0]])!r}; allowed: finite times (tau)")
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        i = back[0]
        raise FileFormatError(f"{path}: t[{i + 1}] = {float(t[i + 1])!r} does not follow t[{i}] = {float(t[i])!r}; "
                              f"allowed: strictly increasing times")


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

    def __repr__(self) -> str:
        span = f"tau in [{self.t[0]:g}, {self.t[-1]:g}]" if len(self.t) else "no samples"
        h, every = self.meta.get("h"), self.meta.get("record_every")
        step = f", h = {h:g}" if h else ""
        rec = f", every {every} steps" if every else ""
        return f"Trajectory({len(self.t):,} samples x {len(self.names)} states, {span}{step}{rec})"

    def _repr_html_(self) -> str:
        head = "".join(f"<th>{n}</th>" for n in self.names[:8])
        last = "".join(f"<td>{v:.4g}</td>" for v in (self.x[-1, :8] if len(self.t) else []))
        return (f"<b>Trajectory</b>: {self!r}"
                f"<table><tr><th></th>{head}</tr><tr><td>end</td>{last}</tr></table>")

    def shifted(self, t0: float, t: np.ndarray | None = None, **meta) -> Trajectory:
        """The same samples on a clock ``t0`` later (a run continued from an earlier run's state at
        tau = t0): times ``t`` (default self.t + t0, tau) and the stiffness monitor's ``at_tau``
        shifted, the metadata updated with ``meta``."""
        t0 = check_number("t0", t0)
        if t is not None and np.shape(t) != np.shape(self.t):
            raise ValueError(f"t has shape {np.shape(t)}; allowed: the samples' shape {np.shape(self.t)}")
        stiffness = dict(self.meta.get("stiffness") or {})
        if stiffness.get("at_tau") is not None:
            stiffness["at_tau"] = float(stiffness["at_tau"]) + t0
        m = dict(self.meta, **meta, **({"stiffness": stiffness} if "stiffness" in self.meta else {}))
        return Trajectory(self.t + t0 if t is None else t, self.x, self.names, m)

    @property
    def final_state(self) -> np.ndarray:
        """The state at the last sample (``simulate`` records the end of the run last)."""
        return self.x[-1].copy()

    def to_xarray(self):
        """An ``xarray.DataArray`` ``x`` (dims ``t``, ``state``) with CF-style attributes.

        ``t`` is dimensionless time (``units`` "1", ``long_name`` "dimensionless time tau"); each
        state's ``long_name`` (:func:`state_long_name`) is in the coordinate ``long_name`` along
        ``state``; the states are dimensionless (``units`` "1"); ``attrs["meta"]`` holds the
        run's metadata as JSON.  Needs the optional ``xarray`` (``pip install 'stickslip[xarray]'``).
        """
        xr = optional_import("xarray")
        return xr.DataArray(
            self.x, dims=("t", "state"), name="x",
            coords={"t": ("t", self.t, {"units": "1", "long_name": "dimensionless time tau"}),
                    "state": list(self.names),
                    "long_name": ("state", [state_long_name(n, self.names) for n in self.names])},
            attrs={"units": "1", "long_name": "dimensionless state", "meta": dumps(self.meta)})

    def to_netcdf(self, path: str | Path) -> Path:
        """Write :meth:`to_xarray` as netCDF (``path``; the scipy engine, netCDF3, unless netCDF4 is
        installed), atomically.  Needs the optional ``xarray``."""
        path = Path(path)
        data = self.to_xarray()
        with atomic_path(path) as tmp:
            data.to_netcdf(tmp)
        return path

    def to_dataframe(self):
        """A ``pandas.DataFrame`` indexed by t, one column per state (needs the optional pandas)."""
        pd = optional_import("pandas")
        return pd.DataFrame(self.x, index=pd.Index(self.t, name="t"), columns=list(self.names))

    def save(self, path: str | Path) -> Path:
        """Write a compressed ``.npz`` (``numpy.savez_compressed``), atomically.

        Layout: ``t`` float64 (samples,), tau; ``x`` float64 (samples, states), states in the
        order of ``names``; ``meta`` a 0-d string array holding JSON: the run metadata plus
        ``"format": "stickslip-trajectory-1"`` and ``"names"``.  Any npz reader opens it
        (``numpy.load(path)["x"]``); :meth:`load` also reads the uncompressed files of
        earlier versions."""
        path = Path(path)
        meta = dict(self.meta, format=FORMAT, names=list(self.names))
        write_npz(path, compressed=True, t=self.t, x=self.x, meta=np.array(json.dumps(meta)))
        return path

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a file written by :meth:`save`; a truncated or foreign file is a FileFormatError."""
        try:
            data = read_npz(path)
            meta = json.loads(str(data["meta"]))
            t, x = data["t"], data["x"]
        except FileNotFoundError:
            raise FileFormatError(f"no trajectory file {path}") from None
        except FileFormatError:
            raise
        except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as exc:
            reason = "not an .npz archive" if "pickle" in str(exc) else str(exc)
            raise FileFormatError(f"{path} is not a stickslip trajectory file: {reason}") from None
        if not isinstance(meta, dict) or meta.get("format") != FORMAT:
            found = meta.get("format") if isinstance(meta, dict) else type(meta).__name__
            raise FileFormatError(f"{path} has format {found!r}; expected {FORMAT!r}")
        names = meta.pop("names", None)
        meta.pop("format")
        if not (isinstance(names, list) and all(isinstance(n, str) for n in names)) or len(set(names)) != len(names):
            raise FileFormatError(f"{path}: metadata 'names' must be a list of distinct state names, got {names!r:.80}")
        if x.ndim != 2 or t.ndim != 1 or x.shape != (len(t), len(names)) or x.dtype.kind != "f":
            raise FileFormatError(f"{path}: x has shape {x.shape} ({x.dtype}), t {t.shape}, {len(names)} names")
        _check_times(path, t)
        return cls(t, x, names, meta)
