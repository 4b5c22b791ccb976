"""System: the generated model functions, compiled C cached by hash, names <-> indices.

Everything the runtime knows about a model (state and parameter names, order, defaults,
functions) is read from a generated folder's ``manifest.json``.
"""
from __future__ import annotations

import ctypes
import hashlib
import json
import threading
from collections.abc import Mapping
from pathlib import Path

import casadi as ca
import numpy as np

from .compiler import LANES_FALLBACK_FLAGS, LANES_FLAGS, load_library, loaded_library
from .errors import CompileError, FileFormatError, ParameterError, StateError
from .manifest import PREFIX, SIZE_SYMBOLS, validate
from .params import Parameters
from .paths import packaged_folder
from .support import check_number
from .trust import record, require_trusted

_LOADED: dict[tuple[Path, str], "System"] = {}
_DP = ctypes.POINTER(ctypes.c_double)
_LLP = ctypes.POINTER(ctypes.c_longlong)
_LANES_LOCK = threading.Lock()  # the first load of a lanes library (System._lanes)


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(_DP)


def _check_arrays(where: str, arrays: dict) -> None:
    """Refuse, before any pointer goes to C, an array of another shape or dtype or not C-ordered:
    ``arrays`` maps a name to (array, shape, dtype)."""
    for name, (a, shape, dt) in arrays.items():
        if a.shape != shape or a.dtype != dt or not a.flags.c_contiguous:
            raise TypeError(f"{where}: {name} has shape {a.shape} and dtype {a.dtype}; expected a "
                            f"C-contiguous {np.dtype(dt).name} array of shape {shape}")


def _check_swap(perm: np.ndarray | None, n: int) -> None:
    """The compiled loops project with (x + P x) / 2: ``perm`` must be a swap (P P = 1), not the
    cycle of three or more subsystems (whose projection the Python loop does)."""
    if perm is not None and not (np.all((perm >= 0) & (perm < n)) and np.array_equal(perm[perm], np.arange(n))):
        raise ValueError("perm must be a swap of two subsystems (perm[perm] = identity) for the compiled "
                         "loops; more subsystems are projected by the Python loop (lyapunov._benettin)")


def _records(where: str, nsteps: int, first: int, every: int) -> int:
    """How many states a time loop records (steps first, first + every, ... <= nsteps)."""
    if nsteps < 0 or first < 0 or every < 1:
        raise ValueError(f"{where}: nsteps={nsteps}, first={first}, every={every}; allowed: nsteps >= 0, "
                         f"first >= 0, every >= 1")
    return (nsteps - first) // every + 1 if first <= nsteps else 0


def _check_record(where: str, out: np.ndarray, offset: int, nrec: int, n: int, W: int) -> None:
    """A record array (members, records, n states) of a lanes loop that can take ``nrec`` records from ``offset``."""
    if out.ndim != 3 or not (1 <= out.shape[0] <= W) or not (0 <= offset <= out.shape[1] - nrec):
        raise ValueError(f"{where}: out of shape {out.shape} cannot take {nrec} records from offset "
                         f"{offset}; allowed: (1..{W} members, >= offset + {nrec} records, {n} states)")
    _check_arrays(where, {"out": (out, (out.shape[0], out.shape[1], n), np.float64)})


class System:
    """A generated model: ``rhs``, ``jacobian``, RK4 steps and loops, equilibrium functions.

    Load one with :meth:`load` (the packaged paper model, or a folder ``stickslip derive`` wrote).

    Attributes
    ----------
    folder : pathlib.Path
        The generated model folder.
    manifest : dict
        Its ``manifest.json``, validated (:mod:`stickslip.manifest`).
    state_names : list of str
        The states (positions, then velocities), in the order of every state vector.
    parameter_names : list of str
        The parameters, in the order of every parameter vector.
    defaults : dict of str to float
        The default value of each parameter (dimensionless; section 4's values for the paper).
    n_states : int
        Number of states.
    n_parameters : int
        Number of parameters.
    n_positions : int
        Number of positions (half the states), 0 for a model with no position/velocity split.
    groups : list of list of str or None
        Equivalent states of identical subsystems (the I/II pairs), or None.
    box : float
        The model's stated scale: a state component beyond ±box is "unbounded" (the default of
        :func:`stickslip.regime`'s and :func:`stickslip.attractors`' ``box``; 10 for the paper's,
        whose bounded motions stay within 1.5).
    lanes : int
        Trajectories per SIMD batch of the generated lanes loop.
    source : pathlib.Path
        The generated C source.
    library : pathlib.Path or None
        The compiled scalar library (None: CasADi's virtual machine runs instead).
    generated_hash : str
        sha256 of the C source (recorded in every run's metadata, as are the next two).
    manifest_hash : str
        sha256 of ``manifest.json``.
    native_hash : str
        sha256 of the C source compiled into ``library``, or ``"casadi-vm"``.
    """

    def __init__(self, folder: Path, compile: bool = True, trust: bool = False) -> None:
        self.folder = Path(folder)
        self._initialize_manifest()
        self._initialize_provenance()
        if trust:
            record(self.folder, "System.load(trust=True)")
        require_trusted(self.folder)
        self._initialize_library(compile)
        self._functions: dict[str, ca.Function] = {}
        self._lanes_lib = None

    def _initialize_manifest(self) -> None:
        """Names, sizes and defaults from ``manifest.json``, checked against the schema first
        (:func:`stickslip.manifest.validate`); a malformed one is a FileFormatError."""
        try:
            raw = (self.folder / "manifest.json").read_bytes()
            m = json.loads(raw)
        except (OSError, ValueError) as exc:
            raise FileFormatError(f"{self.folder} is not a valid generated stickslip folder: "
                                  f"manifest.json: {type(exc).__name__}: {exc}") from None
        try:
            self.manifest = validate(m)
        except FileFormatError as exc:
            raise FileFormatError(f"{self.folder}/{exc}") from None
        self.manifest_hash = hashlib.sha256(raw).hexdigest()
        self.state_names: list[str] = list(m["states"])
        self.parameter_names: list[str] = list(m["parameters"])
        self.defaults: dict[str, float] = {n: float(m["defaults"][n]) for n in self.parameter_names}
        self.n_positions = m["n_positions"]
        self.lanes = m["c"].get("lanes", 0)
        self.n_states = len(self.state_names)
        self.n_parameters = len(self.parameter_names)
        self.groups = m.get("groups")
        self.box = float(m["box"])
        self.generated_hash = m["source_hash"]
        self.source = (self.folder / m["c"]["source"]).resolve()
        if not self.source.is_relative_to(self.folder.resolve()):
            raise FileFormatError(f"{self.folder}/manifest.json names the C source {m['c']['source']!r}, outside "
                                  f"the model folder; a model folder may only compile its own files")

    def _initialize_provenance(self) -> None:
        """Every generated file must match the sha256 the generator recorded in the manifest
        (``"files"``), so edited or foreign code is never compiled or loaded."""
        files = self.manifest["files"]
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
        loaded = loaded_library(self.source) if compile else None
        self.library = loaded[0] if loaded else None
        rel = self.source.relative_to(self.folder.resolve()).as_posix()
        self.native_hash = self.manifest["files"][rel] if self.library else "casadi-vm"
        self._lib = None
        if loaded is not None:
            lib = loaded[1]
            self._check_sizes(lib)
            lib.stickslip_run.restype = ctypes.c_longlong
            self._lib = lib

    def _check_sizes(self, lib) -> None:
        """Refuse a manifest whose sizes (states, parameters, lanes) disagree with the compiled
        code, before any buffer sized from the manifest is handed to it.  The size functions'
        names are the generator's (:data:`stickslip.manifest.SIZE_SYMBOLS`), never the manifest's."""
        want = {"n_states": self.n_states, "n_parameters": self.n_parameters, "lanes": self.lanes}
        for key, symbol in SIZE_SYMBOLS.items():
            fn = getattr(lib, symbol, None)
            if fn is None:
                raise FileFormatError(f"{self.folder}: the compiled code exports no {symbol}(); re-derive the folder")
            fn.restype, fn.argtypes = ctypes.c_longlong, []
            if int(fn()) != want[key]:
                raise FileFormatError(f"{self.folder}: the compiled code has {key} = {int(fn())} but "
                                      f"manifest.json says {want[key]}; the manifest was edited: re-derive")

    # ---- construction ---------------------------------------------------------------------
    @classmethod
    def load(cls, path: str | Path | None = None, *, trust: bool = False) -> System:
        """The packaged paper model, or the generated folder at ``path``.

        Its native code is compiled and loaded only if your stickslip generated the folder or
        you trusted it (``trust=True`` or ``stickslip trust DIR`` records its present content,
        see :mod:`stickslip.trust`); else UntrustedError.  Loaded once per folder and manifest
        content, so a folder re-derived in a running program is loaded afresh."""
        folder = Path(path).resolve() if path is not None else packaged_folder()
        if not folder.is_dir():
            raise FileFormatError(f"model folder {folder} is not a folder" if folder.exists()
                                  else f"model folder {folder} does not exist")
        try:
            key = (folder, hashlib.sha256((folder / "manifest.json").read_bytes()).hexdigest())
        except OSError:
            raise FileFormatError(f"no readable manifest.json in {folder}: not a generated stickslip folder") from None
        if key not in _LOADED:
            _LOADED[key] = cls(folder, trust=trust)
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
                self._functions[name] = ca.external(PREFIX + name, str(self.library))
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
        n = self.n_states
        arrays = {"x": (x, (n,), np.float64), "p": (p, (self.n_parameters,), np.float64)}
        if out is not None:
            arrays["out"] = (out, (_records("run_steps", nsteps, first, every), n), np.float64)
        _check_arrays("run_steps", arrays)
        if self._lib is not None:
            lib = self._lanes() or self._lib  # the natively compiled loop where there is one
            return int(lib.stickslip_run(_ptr(x), _ptr(p), ctypes.c_double(h),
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
        None without a compiler (batches then run member by member).  Thread-safe: another
        thread waits for the first load rather than seeing a half-set-up library."""
        with _LANES_LOCK:
            if self._lanes_lib is None:
                try:
                    _, loaded = load_library(self.source, LANES_FLAGS)
                except CompileError:  # no -march=native or no libmvec here: plain -O3 lanes
                    _, loaded = loaded_library(self.source, LANES_FALLBACK_FLAGS) or (None, False)
                if loaded:
                    self._check_sizes(loaded)
                    for name in ("run", "run_lanes", "tangent_run", "tangent_run_qr", "tangent_run_qr_lanes"):
                        getattr(loaded, f"stickslip_{name}").restype = ctypes.c_longlong
                self._lanes_lib = loaded
        return self._lanes_lib or None

    @property
    def batched(self) -> bool:
        """Whether batches run in the SIMD lanes kernel (else member by member)."""
        return self.lanes > 0 and self._lib is not None and self._lanes() is not None

    def run_lanes(self, x: np.ndarray, p: np.ndarray, h: float, nsteps: int, first: int, every: int,
                  out: np.ndarray | None, offset: int, status: np.ndarray) -> int:
        """Like :meth:`run_steps` for ``self.lanes`` trajectories at once: x (n_states, lanes) and
        p (n_parameters, lanes) C-ordered; lane b < len(out) records into out[b, offset:]
        (out: (members, records, n_states), C-ordered); per-lane ``status``."""
        lib = self._lanes()
        n, W = self.n_states, self.lanes
        nrec = _records("run_lanes", nsteps, first, every)
        arrays = {"x": (x, (n, W), np.float64), "p": (p, (self.n_parameters, W), np.float64),
                  "status": (status, (W,), np.int64)}
        if out is not None:
            _check_record("run_lanes", out, offset, nrec, n, W)
        _check_arrays("run_lanes", arrays)
        ptr = _ptr(out[:, offset:]) if out is not None else None
        return int(lib.stickslip_run_lanes(_ptr(x), _ptr(p), ctypes.c_double(h), ctypes.c_longlong(nsteps),
                                           ctypes.c_longlong(first), ctypes.c_longlong(every), ptr,
                                           ctypes.c_longlong(out[0].size if out is not None else 0),
                                           ctypes.c_longlong(len(out) if out is not None else 0),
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

    def tangent_qr_steps(self, x: np.ndarray, Q: np.ndarray, p: np.ndarray, h: float, nsteps: int, m: int,
                         mk: np.ndarray, split: int, ncol: int, perm: np.ndarray | None,
                         spread: tuple[float, float], logs: np.ndarray) -> int | None:
        """The compiled Benettin loop (``tangent_run_qr`` of the generated C): ``nsteps`` RK4 steps
        of x and Q (C-ordered, columns = tangent vectors) in place, the columns ``[0, split)`` and
        ``[split, ncol)`` re-orthonormalised every ``mk[0]`` steps and at the end, log|R_cc| added to
        ``logs``; with ``perm`` (int64 swap permutation) x and Q are projected on the synchronisation
        manifold first.  ``mk`` (int64, one entry) shrinks while the spread of log|R_cc| exceeds
        ``spread[0]`` and grows back to ``m`` below ``spread[1]``.  Returns 0, the first non-finite
        step, or minus the step at which the tangent vectors degenerated; None without the
        compiled loop (the caller re-orthonormalises in Python)."""
        if self._lib is None or self._lanes() is None:
            return None
        n = self.n_states
        arrays = [(x, (n,), np.float64), (Q, (n, n), np.float64), (p, (self.n_parameters,), np.float64),
                  (mk, (1,), np.int64), (logs, (ncol,), np.float64)] + ([(perm, (n,), np.int64)] if perm is not None else [])
        if not (0 <= split <= ncol <= n) or any(a.shape != shape or a.dtype != dt or not a.flags.c_contiguous
                                                for a, shape, dt in arrays):
            raise TypeError("tangent_qr_steps needs C-contiguous arrays of the documented shapes and dtypes")
        _check_swap(perm, n)
        return int(self._lanes().stickslip_tangent_run_qr(
            _ptr(x), _ptr(Q), _ptr(p), ctypes.c_double(h), ctypes.c_longlong(nsteps), ctypes.c_longlong(m),
            mk.ctypes.data_as(_LLP), ctypes.c_longlong(ncol), ctypes.c_longlong(split),
            perm.ctypes.data_as(_LLP) if perm is not None else None, ctypes.c_double(spread[0]),
            ctypes.c_double(spread[1]), _ptr(logs)))

    def tangent_qr_lanes(self, x: np.ndarray, Q: np.ndarray, p: np.ndarray, h: float, nsteps: int, m: int,
                         mk: np.ndarray, split: np.ndarray, used: np.ndarray, perm: np.ndarray | None,
                         project: np.ndarray, spread: tuple[float, float], logs: np.ndarray,
                         status: np.ndarray, record: tuple | None = None) -> int:
        """:meth:`tangent_qr_steps` for ``self.lanes`` trajectories at once (``tangent_run_qr_lanes``
        of the generated C): x (n_states, W) and p (n_parameters, W) float64; Q (ncol, n_states, W)
        float64, column c of lane b is ``Q[c, :, b]``; per lane (int64, shape (W,)): the interval
        ``mk``, the group boundary ``split``, whether to ``project`` on the manifold (with ``perm``);
        ``used`` (ncol, W) int64: the columns whose log|R_cc| are summed into ``logs`` (ncol, W)
        and decide the lane's interval and failure.  ``status`` (W,) int64 gets 0, the first
        non-finite step or minus the step of degenerate tangent vectors per lane; the loop stops
        at the first failure and returns the number of failed lanes.  ``record`` = (first, every,
        out, offset) records the states as :meth:`run_lanes` does (after the projection)."""
        n, W = self.n_states, self.lanes
        ncol = Q.shape[0] if Q.ndim == 3 else -1
        arrays = {"x": (x, (n, W), np.float64), "Q": (Q, (ncol, n, W), np.float64),
                  "p": (p, (self.n_parameters, W), np.float64), "mk": (mk, (W,), np.int64),
                  "split": (split, (W,), np.int64), "used": (used, (ncol, W), np.int64),
                  "project": (project, (W,), np.int64), "logs": (logs, (ncol, W), np.float64),
                  "status": (status, (W,), np.int64)}
        if perm is not None:
            arrays["perm"] = (perm, (n,), np.int64)
        _check_arrays("tangent_qr_lanes", arrays)
        if not 1 <= ncol <= n or np.any((split < 0) | (split > ncol)) or np.any(mk < 1) or \
                (perm is not None and np.any((perm < 0) | (perm >= n))):
            raise ValueError(f"tangent_qr_lanes: ncol={ncol} (allowed 1..{n}), split={split.tolist()} "
                             f"(allowed 0..ncol), mk={mk.tolist()} (allowed >= 1) or perm out of range")
        _check_swap(perm, n)
        first, every, out, offset = record if record is not None else (0, 1, None, 0)
        if out is not None:
            _check_record("tangent_qr_lanes", out, offset, _records("tangent_qr_lanes", nsteps, first, every), n, W)
        ll = ctypes.c_longlong
        return int(self._lanes().stickslip_tangent_run_qr_lanes(
            _ptr(x), _ptr(Q), _ptr(p), ctypes.c_double(h), ll(nsteps), ll(m), mk.ctypes.data_as(_LLP), ll(ncol),
            split.ctypes.data_as(_LLP), used.ctypes.data_as(_LLP),
            perm.ctypes.data_as(_LLP) if perm is not None else None, project.ctypes.data_as(_LLP),
            ctypes.c_double(spread[0]), ctypes.c_double(spread[1]), _ptr(logs), status.ctypes.data_as(_LLP),
            ll(first), ll(every), _ptr(out[:, offset:]) if out is not None else None,
            ll(out[0].size if out is not None else 0), ll(len(out) if out is not None else 0)))

    def __repr__(self) -> str:
        mode = "compiled C" if self.compiled else "CasADi VM"
        return f"System({self.manifest.get('description', '')!r}, {self.n_states} states, {mode})"
