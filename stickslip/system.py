"""System: the generated model functions, compiled C cached by hash, names <-> indices.

Everything the runtime knows about a model (state and parameter names, order, defaults,
functions) is read from a generated folder's ``manifest.json``.
"""
from __future__ import annotations

import ctypes
import hashlib
import json
from collections.abc import Mapping
from pathlib import Path

import casadi as ca
import numpy as np

from .compiler import LANES_FALLBACK_FLAGS, LANES_FLAGS, build_library, compiled_library
from .errors import CompileError, FileFormatError, ParameterError, StateError
from .params import Parameters
from .paths import packaged_folder
from .support import check_number

_LOADED: dict[tuple[Path, str], "System"] = {}
_DP = ctypes.POINTER(ctypes.c_double)
_LLP = ctypes.POINTER(ctypes.c_longlong)


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(_DP)


def _names(v, what: str) -> list[str]:
    """A list of distinct non-empty strings from the manifest."""
    if not (isinstance(v, list) and v and all(isinstance(n, str) and n for n in v)) or len(set(v)) != len(v):
        raise TypeError(f"{what} must be a list of distinct names, got {v!r:.80}")
    return list(v)


class System:
    """A generated model: ``rhs``, ``jacobian``, RK4 steps and loops, equilibrium functions."""

    def __init__(self, folder: Path, compile: bool = True) -> None:
        self.folder = Path(folder)
        self._initialize_manifest()
        self._initialize_provenance()
        self._initialize_library(compile)
        self._functions: dict[str, ca.Function] = {}
        self._lanes_lib = None

    def _initialize_manifest(self) -> None:
        """Names, sizes and defaults from ``manifest.json``; a malformed one is a FileFormatError."""
        try:
            m = json.loads((self.folder / "manifest.json").read_text())
            self.state_names: list[str] = _names(m["states"], "states")
            self.parameter_names: list[str] = _names(m["parameters"], "parameters")
            self.defaults: dict[str, float] = {n: float(m["defaults"][n]) for n in self.parameter_names}
            self.n_positions = int(m.get("n_positions", 0))
            self.lanes = int(m["c"].get("lanes", 0))
            source = str(m["c"]["source"])
            if not isinstance(m["functions"], dict):
                raise TypeError("functions is not a mapping")
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
            raise FileFormatError(f"{self.folder} is not a valid generated stickslip folder: "
                                  f"manifest.json: {type(exc).__name__}: {exc}") from None
        self.manifest = m
        self.n_states = len(self.state_names)
        self.n_parameters = len(self.parameter_names)
        self.groups = m.get("groups")
        self.generated_hash = m.get("source_hash", "")
        self.source = (self.folder / source).resolve()
        if not self.source.is_relative_to(self.folder.resolve()):
            raise FileFormatError(f"{self.folder}/manifest.json names the C source {source!r}, outside the "
                                  f"model folder; a model folder may only compile its own files")

    def _initialize_provenance(self) -> None:
        """Every generated file must match the sha256 the generator recorded in the manifest
        (``"files"``), so edited or foreign code is never compiled or loaded."""
        files = self.manifest.get("files")
        if files is None:
            return
        bad = []
        for rel, digest in files.items():
            path = (self.folder / rel).resolve()
            if not path.is_relative_to(self.folder.resolve()):
                raise FileFormatError(f"{self.folder}/manifest.json lists {rel!r}, outside the model folder")
            try:
                if hashlib.sha256(path.read_bytes()).hexdigest() != digest:
                    bad.append(rel)
            except OSError:
                bad.append(f"{rel} (missing)")
        if bad:
            raise FileFormatError(f"{self.folder}: {bad} differ from what generated them (sha256 in "
                                  f"manifest.json); re-derive the folder (`stickslip derive --out ...`)")

    def _initialize_library(self, compile: bool) -> None:
        """The compiled scalar library (None: CasADi's VM), its sizes checked against the manifest."""
        self.library = compiled_library(self.source) if compile else None
        self.native_hash = hashlib.sha256(self.source.read_bytes()).hexdigest() if self.library else "casadi-vm"
        self._lib = None
        if self.library is not None:
            lib = ctypes.CDLL(str(self.library))
            self._check_sizes(lib)
            lib.stickslip_run.restype = ctypes.c_longlong
            self._lib = lib

    def _check_sizes(self, lib) -> None:
        """Refuse a manifest whose state or parameter count disagrees with the compiled code."""
        for name, expected in (("stickslip_n_states", self.n_states), ("stickslip_n_parameters", self.n_parameters)):
            fn = getattr(lib, name, None)
            if fn is None:  # MERGE: mandatory once derivation exports the sizes
                return
            fn.restype = ctypes.c_longlong
            if int(fn()) != expected:
                raise FileFormatError(f"{self.folder}: the compiled code has {name[10:]} = {int(fn())} but "
                                      f"manifest.json lists {expected}; the manifest was edited: re-derive")

    # ---- construction ---------------------------------------------------------------------
    @classmethod
    def load(cls, path: str | Path | None = None) -> System:
        """The packaged paper model, or the generated folder at ``path`` (a folder of native
        code: load only folders you trust).  Loaded once per folder and manifest content, so a
        folder re-derived in a running program is loaded afresh."""
        folder = Path(path).resolve() if path is not None else packaged_folder()
        if not folder.is_dir():
            raise FileFormatError(f"model folder {folder} is not a folder" if folder.exists()
                                  else f"model folder {folder} does not exist")
        try:
            key = (folder, hashlib.sha256((folder / "manifest.json").read_bytes()).hexdigest())
        except OSError:
            raise FileFormatError(f"no readable manifest.json in {folder}: not a generated stickslip folder") from None
        if key not in _LOADED:
            _LOADED[key] = cls(folder)
        return _LOADED[key]

    # ---- names ----------------------------------------------------------------------------
    def index(self, name: str) -> int:
        """Index of a state by name (``system.index("X_I2")``)."""
        try:
            return self.state_names.index(name)
        except ValueError:
            raise StateError(f"unknown state {name!r}; allowed: {self.state_names}") from None

    @property
    def compiled(self) -> bool:
        return self._lib is not None

    # ---- checked arrays -------------------------------------------------------------------
    @staticmethod
    def _vector(v, names: list[str], error: type, what: str) -> np.ndarray:
        """A contiguous float vector of len(names), real and finite, or ``error`` saying what is wrong."""
        try:
            a = np.asarray(v)
            if a.dtype.kind not in "biuf":
                raise TypeError(f"entries of type {a.dtype}")
            a = np.ascontiguousarray(a, dtype=float)
        except (TypeError, ValueError) as exc:
            raise error(f"{what} {v!r} is invalid ({exc}); allowed: {len(names)} real numbers "
                        f"for {names}, or a dict of them by name") from None
        if a.shape != (len(names),):
            raise error(f"{what} has shape {a.shape}; expected ({len(names)},) for {names}")
        if not np.all(np.isfinite(a)):
            raise error(f"{what} has non-finite entries {[names[i] for i in np.flatnonzero(~np.isfinite(a))]}; "
                        f"allowed: finite numbers")
        return a

    def check_state(self, x=None, what: str = "state") -> np.ndarray:
        """A state vector from a vector, ``{"X_I1": 0.01, ...}`` (others zero) or None (zeros)."""
        if x is None:
            return np.zeros(self.n_states)
        if isinstance(x, Mapping):
            v = np.zeros(self.n_states)
            for name, value in x.items():
                v[self.index(name)] = check_number(f"{what} {name}", value, error=StateError)
            return v
        return self._vector(x, self.state_names, StateError, what)

    def check_parameters(self, p=None) -> np.ndarray:
        """A parameter vector from Parameters, ``{"V0": 0.05}`` (names or group names over the
        defaults), a vector, or None (the defaults); positive parameters are checked."""
        if p is None or isinstance(p, Mapping):
            p = Parameters.defaults(self, **(p or {}))
        if isinstance(p, Parameters):
            if list(p.names) != self.parameter_names:
                differ = sorted(set(p.names) ^ set(self.parameter_names))
                raise ParameterError(f"these Parameters belong to another system: names {differ} differ "
                                     f"(or the order does); use Parameters.defaults(system, ...)")
            p = p.vector()
        p = self._vector(p, self.parameter_names, ParameterError, "parameter vector")
        for name in self.manifest.get("positive", []):
            check_number(f"parameter {name}", float(p[self.parameter_names.index(name)]), low=0, low_open=True)
        return p

    @staticmethod
    def check_step(h: float) -> float:
        """The RK4 step h (tau), a finite number > 0."""
        return check_number("step h", h, low=0, low_open=True)

    # ---- functions ------------------------------------------------------------------------
    def function(self, name: str) -> ca.Function:
        """A generated CasADi Function: compiled (``casadi.external``) or the serialised one."""
        if name not in self._functions:
            if name not in self.manifest["functions"]:
                raise KeyError(f"no generated function {name!r}; have {sorted(self.manifest['functions'])}")
            if self.library is not None:
                self._functions[name] = ca.external(name, str(self.library))
            else:
                self._functions[name] = ca.Function.load(str(self.folder / f"{name}.casadi"))
        return self._functions[name]

    def rhs(self, x, p) -> np.ndarray:
        """f(x, p) of x' = f(x, p)."""
        return np.asarray(self.function("rhs")(self.check_state(x), self.check_parameters(p))).ravel()

    def jacobian(self, x, p) -> np.ndarray:
        """df/dx, shape (n_states, n_states)."""
        return np.asarray(self.function("jacobian")(self.check_state(x), self.check_parameters(p)))

    def rk4_step(self, x, p, h: float) -> np.ndarray:
        return np.asarray(self.function("rk4_step")(self.check_state(x), self.check_parameters(p),
                                                    self.check_step(h))).ravel()

    def tangent_step(self, x, Q, p, h: float) -> tuple[np.ndarray, np.ndarray]:
        xn, Qn = self.function("tangent_step")(self.check_state(x), np.asarray(Q, float),
                                               self.check_parameters(p), self.check_step(h))
        return np.asarray(xn).ravel(), np.asarray(Qn)

    # ---- time loops -----------------------------------------------------------------------
    def run_steps(self, x: np.ndarray, p: np.ndarray, h: float, nsteps: int, first: int,
                  every: int, out: np.ndarray | None) -> int:
        """``nsteps`` RK4 steps from x (in place), recording into ``out`` from step ``first``
        every ``every`` steps.  Returns 0 or the 1-based step at which x became non-finite."""
        if self._lib is not None:
            return int(self._lib.stickslip_run(_ptr(x), _ptr(p), ctypes.c_double(h),
                                               ctypes.c_longlong(nsteps), ctypes.c_longlong(first),
                                               ctypes.c_longlong(every),
                                               _ptr(out) if out is not None else None))
        return self._run_vm(x, p, h, nsteps, first, every, out)

    def _run_vm(self, x, p, h, nsteps, first, every, out) -> int:
        step = self.function("rk4_step")
        k = 0
        if first == 0 and out is not None:
            out[0] = x
            k = 1
        for s in range(1, nsteps + 1):
            x[:] = np.asarray(step(x, p, h)).ravel()
            if not np.all(np.isfinite(x)):
                return s
            if out is not None and s >= first and (s - first) % every == 0:
                out[k] = x
                k += 1
        return 0

    def _lanes(self):
        """The batched kernel's library, compiled on first use (vectorised for this CPU), or
        None without a compiler (batches then run member by member)."""
        if self._lanes_lib is None:
            try:
                lib = build_library(self.source, LANES_FLAGS)
            except CompileError:  # no -march=native or no libmvec here: plain -O3 lanes
                lib = compiled_library(self.source, LANES_FALLBACK_FLAGS)
            self._lanes_lib = False
            if lib is not None:
                self._lanes_lib = ctypes.CDLL(str(lib))
                self._check_sizes(self._lanes_lib)
                self._lanes_lib.stickslip_run_lanes.restype = ctypes.c_longlong
                self._lanes_lib.stickslip_tangent_run.restype = ctypes.c_longlong
        return self._lanes_lib or None

    @property
    def batched(self) -> bool:
        """Whether batches run in the SIMD lanes kernel (else member by member)."""
        return self.lanes > 0 and self._lib is not None and self._lanes() is not None

    def run_lanes(self, x: np.ndarray, p: np.ndarray, h: float, nsteps: int, first: int, every: int,
                  out: np.ndarray | None, status: np.ndarray) -> int:
        """Like :meth:`run_steps` for ``self.lanes`` trajectories at once: x (n_states, lanes) and
        p (n_parameters, lanes) C-ordered, out (records, n_states, lanes); per-lane ``status``."""
        lib = self._lanes()
        return int(lib.stickslip_run_lanes(_ptr(x), _ptr(p), ctypes.c_double(h), ctypes.c_longlong(nsteps),
                                           ctypes.c_longlong(first), ctypes.c_longlong(every),
                                           _ptr(out) if out is not None else None,
                                           status.ctypes.data_as(_LLP)))

    def tangent_steps(self, x: np.ndarray, Q: np.ndarray, p: np.ndarray, h: float, nsteps: int) -> int:
        """``nsteps`` RK4 steps of the state and the tangent matrix (columns = tangent vectors),
        both in place; the compiled loop (vectorised over the columns) when a compiler exists."""
        if self._lib is not None and self._lanes() is not None:
            Qc = np.ascontiguousarray(Q)
            status = int(self._lanes().stickslip_tangent_run(_ptr(x), _ptr(Qc), _ptr(p), ctypes.c_double(h),
                                                              ctypes.c_longlong(nsteps)))
            if Qc is not Q:
                Q[...] = Qc
            return status
        f = self.function("tangent_step")
        for s in range(1, nsteps + 1):
            xn, Qn = f(x, Q, p, h)
            x[:] = np.asarray(xn).ravel()
            Q[:] = np.asarray(Qn)
            if not np.all(np.isfinite(x)):
                return s
        return 0

    def __repr__(self) -> str:
        mode = "compiled C" if self.compiled else "CasADi VM"
        return f"System({self.manifest.get('description', '')!r}, {self.n_states} states, {mode})"
