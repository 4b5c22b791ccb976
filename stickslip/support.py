"""Shared machinery of the runtime: atomic files, folder locks, the one JSON encoder, progress bars, argument checks.

Files: a temporary file in the target folder, then rename; a reader never sees a half-written
file, an interrupted write leaves the old file (or none); files get the usual permissions
(0666 less the umask), not mkstemp's 0600.  JSON: :func:`to_jsonable` is the one conversion of
NumPy values (non-finite numbers become ``null``: JSON has no NaN).  Checks: :func:`check_number`
and :func:`check_integer` are the one way a public function validates a scalar argument.
"""
from __future__ import annotations

import dataclasses
import html
import concurrent.futures as cf
import importlib
import json
import math
import numbers
import os
import secrets
import signal
import sys
import tempfile
import threading
import time
import warnings
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from filelock import FileLock, Timeout
from threadpoolctl import threadpool_limits

from .errors import FileFormatError, OutputError, ParameterError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_path(path: str | Path, mode: int | None = None) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success it replaces ``path``, with permissions
    ``mode`` (default: 0666 less the umask)."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise OutputError(f"cannot write {path}: folder {folder} does not exist")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror}") from None
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask() if mode is None else mode)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


@contextmanager
def exclusive_lock(path: str | Path, busy: str | None = None, *, mode: int = -1) -> Iterator[None]:
    """Hold an exclusive OS lock on the file ``path``.

    Parameters
    ----------
    path : str or Path
        The lock file, created with permissions ``mode`` (-1: 0666 less the umask) if absent.
    busy : str, optional
        Raise OutputError ``busy`` at once when the lock is held (by another process, thread or
        lock of this thread); None: wait for it.
    mode : int
        Permission bits of a new lock file.

    Notes
    -----
    A :class:`filelock.FileLock` (``flock`` on POSIX, ``msvcrt`` on Windows): the OS frees it when
    the holding process dies, and filelock closes it in forked children, so a worker that outlives
    its parent does not keep it.  OutputError naming ``path`` when its folder does not exist
    (filelock would create it) or the file cannot be written.
    """
    if not Path(path).parent.is_dir():
        raise OutputError(f"cannot write {path}: folder {Path(path).parent} does not exist")
    lock = FileLock(path, timeout=-1 if busy is None else 0, mode=mode)
    try:
        lock.acquire()
    except Timeout:
        raise OutputError(busy) from None
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror}") from None
    try:
        yield
    finally:
        lock.release()


def make_folder(path: str | Path, *, private: bool = False) -> Path:
    """Create ``path`` (and parents), or raise OutputError naming it; ``private``: as
    :func:`mkdir_private`."""
    path = Path(path)
    try:
        mkdir_private(path) if private else path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create folder {path}: {exc.strerror}") from None
    return path


def mkdir_private(path: Path) -> Path:
    """Create the folder ``path`` and its missing parents with mode 0700 whatever the umask (an
    existing folder is left as it is); OSError when that is impossible."""
    path = Path(path)
    for folder in reversed([p for p in (path, *path.parents) if not p.is_dir()]):
        try:
            folder.mkdir(mode=0o700)
        except FileExistsError:  # made meanwhile by another process, or a file (mkdir below fails)
            continue
        os.chmod(folder, 0o700)
    if not path.is_dir():
        raise NotADirectoryError(20, "Not a directory", str(path))
    return path


def set_aside(path: Path, why: str, stacklevel: int = 3) -> Path | None:
    """Rename the damaged or tampered cache entry ``path`` (file or folder) to a new sibling
    ``<name>.tampered-<UTC time>-<random>`` -- never deleting it -- and warn, naming both paths
    and ``why``; None when it vanished meanwhile (another process moved it first)."""
    when = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
    aside = path.with_name(f"{path.name}.tampered-{when}-{secrets.token_hex(4)}")
    try:
        os.rename(path, aside)
    except FileNotFoundError:
        return None
    warnings.warn(f"{path}: {why}; moved aside to {aside} (kept for you to inspect or delete) and built "
                  f"again", RuntimeWarning, stacklevel=stacklevel)
    return aside


def write_text(path: str | Path, text: str, mode: int | None = None) -> Path:
    """``text`` written atomically (:func:`atomic_path`, permissions ``mode``)."""
    with atomic_path(path, mode) as tmp:
        tmp.write_text(text)
    return Path(path)


#: At most this many bytes of data per compressed byte in a deflated member (deflate's limit ~1032).
_MAX_DEFLATE_RATIO = 1100


def read_npz(path: str | Path) -> dict[str, np.ndarray]:
    """The arrays of the .npz archive ``path`` (no pickles), each member checked before anything
    is allocated: its size must fit the file, and an array header must describe exactly the data
    behind it (a header claiming 119 GiB in a few kB is refused, not allocated).

    Raises
    ------
    FileNotFoundError
        No file ``path``.
    stickslip.errors.FileFormatError
        Not an .npz archive, a member whose header or size does not match its data (naming the
        member, the claimed shape and size), or an array of Python objects.
    """
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            if fh.read(4) not in (b"PK\x03\x04", b"PK\x05\x06"):
                raise FileFormatError(f"{path} is not an .npz archive")
        disk = os.path.getsize(path)
        with zipfile.ZipFile(path) as zf:
            for info in zf.infolist():
                _check_member(path, zf, info, disk)
        with np.load(path, allow_pickle=False) as data:
            return {k: np.array(data[k]) for k in data.files}
    except FileNotFoundError:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        if isinstance(exc, FileFormatError):
            raise
        raise FileFormatError(f"{path} is not a readable .npz archive: {exc}") from None


def _check_member(path: Path, zf: zipfile.ZipFile, info: zipfile.ZipInfo, disk: int) -> None:
    """Refuse a member of ``zf`` whose sizes or array header disagree with what it holds."""
    ratio = 1 if info.compress_type == zipfile.ZIP_STORED else _MAX_DEFLATE_RATIO
    if info.compress_size > disk or info.file_size > ratio * info.compress_size + 1024:
        raise FileFormatError(f"{path}: member {info.filename} claims {_size(info.file_size)} in "
                              f"{_size(info.compress_size)} of a {_size(disk)} file")
    with zf.open(info) as fh:
        if fh.read(len(np.lib.format.MAGIC_PREFIX)) != np.lib.format.MAGIC_PREFIX:
            return  # raw bytes: at most file_size, checked above
        version = (ord(fh.read(1)), ord(fh.read(1)))
        readers = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}
        if version not in readers:
            raise FileFormatError(f"{path}: member {info.filename} is .npy format {version}; allowed: 1.0, 2.0")
        shape, _, dtype = readers[version](fh)
        data = info.file_size - fh.tell()
    if dtype.hasobject:
        raise FileFormatError(f"{path}: member {info.filename} holds Python objects; refused (no pickles)")
    claimed = math.prod(shape) * dtype.itemsize
    if claimed != data:
        raise FileFormatError(f"{path}: member {info.filename} claims an array of shape {shape} ({dtype}, "
                              f"{_size(claimed)}) but holds {data} bytes of data")


def _size(n: int) -> str:
    """``n`` bytes for a message: bytes, or GiB to one decimal."""
    return f"{n} bytes" if n < 2**30 else f"{n / 2**30:.1f} GiB"


def write_npz(path: str | Path, compressed: bool = False, **arrays) -> Path:
    """``numpy.savez`` (``compressed``: ``numpy.savez_compressed``, deflate) atomically (the name
    is kept as given, no ``.npz`` appended)."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            (np.savez_compressed if compressed else np.savez)(fh, **arrays)
    return Path(path)


RESULT_FORMAT = "stickslip-result-1"


def save_result(path: str | Path, obj) -> Path:
    """Write the dataclass ``obj`` (a FixedPoint, LyapunovResult, ...) to a compressed ``.npz``,
    atomically.

    Layout: every field holding a NumPy array is an array entry of that name (complex arrays
    kept), a list of arrays of one shape is stacked into one entry; every other field is in the
    JSON entry ``meta`` (:func:`dumps`: ``{"format": RESULT_FORMAT, "type": class name,
    "fields": {...}, "arrays": [...], "array_lists": [...]}``).  Read it with :func:`load_result`.
    """
    arrays, lists, fields = {}, [], {}
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, np.ndarray):
            arrays[f.name] = v
        elif isinstance(v, list) and v and all(isinstance(a, np.ndarray) for a in v):
            arrays[f.name] = np.stack(v)
            lists.append(f.name)
        else:
            fields[f.name] = v
    meta = {"format": RESULT_FORMAT, "type": type(obj).__name__, "fields": fields, "arrays": sorted(arrays),
            "array_lists": lists}
    return write_npz(path, compressed=True, meta=np.array(dumps(meta)), **arrays)


def load_result(path: str | Path, cls):
    """The ``cls`` instance written by :func:`save_result`; a missing, foreign or truncated file, or
    one of another type, is a :class:`stickslip.errors.FileFormatError` naming it.  Floats saved as
    JSON ``null`` (NaN, infinities) come back as NaN."""
    try:
        data = read_npz(path)  # every member checked before anything is allocated
        meta = json.loads(str(data["meta"]))
        arrays = {name: np.array(data[name]) for name in meta["arrays"]}
    except FileNotFoundError:
        raise FileFormatError(f"no result file {path}") from None
    except (OSError, ValueError, KeyError, TypeError, AttributeError, zipfile.BadZipFile, EOFError) as exc:
        raise FileFormatError(f"{path} is not a stickslip result file: {exc}") from None
    if not isinstance(meta, dict) or meta.get("format") != RESULT_FORMAT or meta.get("type") != cls.__name__:
        found = (meta.get("format"), meta.get("type")) if isinstance(meta, dict) else type(meta).__name__
        raise FileFormatError(f"{path} holds {found!r}; expected ({RESULT_FORMAT!r}, {cls.__name__!r})")
    values = dict(meta.get("fields") or {}, **arrays)
    for name in meta.get("array_lists") or []:
        values[name] = list(values[name])
    for f in dataclasses.fields(cls):
        if values.get(f.name, 0) is None and f.type in ("float", float):
            values[f.name] = math.nan
    known = {f.name for f in dataclasses.fields(cls) if f.init}
    if set(values) - known:
        raise FileFormatError(f"{path}: fields {sorted(set(values) - known)} are not fields of {cls.__name__}")
    return cls(**values)


def to_jsonable(o):
    """Plain JSON values from NumPy arrays and scalars, tuples, complex numbers (``[re, im]``)
    and non-finite floats (``None``): the one JSON conversion of the toolkit."""
    if isinstance(o, dict):
        return {str(k): to_jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [to_jsonable(v) for v in o]
    if isinstance(o, np.ndarray):
        return to_jsonable(o.tolist())
    if isinstance(o, (bool, np.bool_)):
        return bool(o)
    if isinstance(o, (int, np.integer)):
        return int(o)
    if isinstance(o, (float, np.floating)):
        v = float(o)
        return v if math.isfinite(v) else None
    if isinstance(o, (complex, np.complexfloating)):
        return [to_jsonable(o.real), to_jsonable(o.imag)]
    if isinstance(o, Path):
        return str(o)
    return o


def dumps(obj, indent: int | None = None) -> str:
    """``json.dumps`` of :func:`to_jsonable` (strict JSON: never ``NaN``)."""
    return json.dumps(to_jsonable(obj), indent=indent, allow_nan=False)



class SavedResult:
    """Mixin of the result dataclasses: :meth:`save` and :meth:`load` through :func:`save_result`."""

    def save(self, path: str | Path) -> Path:
        """Write this result to ``path`` (compressed ``.npz``: arrays plus a JSON ``meta`` entry,
        see :func:`save_result`), atomically; returns the path."""
        return save_result(path, self)

    @classmethod
    def load(cls, path: str | Path):
        """Read a result written by :meth:`save` (FileFormatError for another file or type)."""
        return load_result(path, cls)

# ---- progress --------------------------------------------------------------------------------
#: ``--progress`` choices: a tqdm bar on a terminal and plain lines elsewhere (auto), always a bar,
#: always plain lines, nothing.
PROGRESS_MODES = ("auto", "bar", "plain", "none")
_progress = {"mode": "auto"}
#: Units counted in whole tasks: plain mode prints a line for each one that finishes.
TASK_UNITS = ("task", "pt")
#: Plain mode's interval between lines for other units (steps, intervals), seconds.
PLAIN_INTERVAL = 10.0


def set_progress_mode(mode: str) -> None:
    """How :func:`progress` reports from now on in this process (``--progress``): one of
    :data:`PROGRESS_MODES`."""
    if mode not in PROGRESS_MODES:
        raise ParameterError(f"progress mode {mode!r} is invalid; allowed: {', '.join(PROGRESS_MODES)}")
    _progress["mode"] = mode


class PlainProgress:
    """Progress as plain lines on stderr (a log, CI, ``nohup``): ``desc: done/total units (elapsed
    s)``, one line per finished task (:data:`TASK_UNITS`) or at most one per :data:`PLAIN_INTERVAL`
    seconds, and the last one always.  tqdm's interface as used here: ``update``, ``total``
    (may grow), ``close``."""

    def __init__(self, total: int, unit: str, desc: str | None) -> None:
        self.total, self.unit, self.desc, self.n = total, unit, desc or "progress", 0
        self.interval = 0.0 if unit in TASK_UNITS else PLAIN_INTERVAL
        self._t0 = self._last = time.perf_counter()

    def update(self, n: int = 1) -> None:
        self.n += n
        now = time.perf_counter()
        if now - self._last >= self.interval or self.n >= self.total:
            self._last = now
            print(f"{self.desc}: {self.n:,}/{self.total:,} {self.unit}{'s' if self.total != 1 else ''} "
                  f"({now - self._t0:.1f} s)", file=sys.stderr, flush=True)

    def close(self) -> None:
        """Nothing to clear (each line is final)."""


def progress(total: int, quiet: bool | None, min_total: int = 10_000_000, unit: str = "step",
             desc: str | None = None):
    """A progress reporter for work of at least ``min_total`` units (default: 10^7 RK4 steps,
    ~2 s), or None: nothing when ``quiet`` or in mode "none" (:func:`set_progress_mode`); a tqdm
    bar (``tqdm.auto``: a widget in Jupyter) in mode "bar", and in mode "auto" (the default) with
    stderr a terminal or ``quiet=False``; :class:`PlainProgress` lines in mode "plain", and in mode
    "auto" with ``quiet`` None and no terminal for work counted in tasks (:data:`TASK_UNITS`:
    reproduce's tasks, a sweep's points; a long run's steps stay silent there)."""
    mode = _progress["mode"]
    if quiet or mode == "none" or total < max(min_total, 1):
        return None
    if mode == "auto" and quiet is None and not sys.stderr.isatty():
        if unit not in TASK_UNITS:
            return None
        mode = "plain"
    if mode == "plain":
        return PlainProgress(total, unit, desc)
    from tqdm.auto import tqdm

    return tqdm(total=total, unit=unit, unit_scale=unit == "step", file=sys.stderr, leave=False, desc=desc)


# ---- argument checks -------------------------------------------------------------------------
def check_number(name: str, value, *, low: float | None = None, high: float | None = None,
                 low_open: bool = False, error: type = ParameterError) -> float:
    """``value`` as a float, or ``error`` naming it and what is allowed.

    Accepts Python and NumPy real numbers (not bools, strings or None); requires a finite value
    in [low, high] (``low_open``: low excluded)."""
    ok = isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
    v = float(value) if ok else math.nan
    if ok and math.isfinite(v) and (low is None or (v > low if low_open else v >= low)) \
            and (high is None or v <= high):
        return v
    bound = [] if low is None else [f"{'>' if low_open else '>='} {low:g}"]
    bound += [] if high is None else [f"<= {high:g}"]
    raise error(f"{name}={value!r} is invalid; allowed: a finite number{' ' + ' and '.join(bound) if bound else ''}")


def check_integer(name: str, value, *, low: int | None = None, high: int | None = None,
                  error: type = ParameterError) -> int:
    """``value`` as an int (Python or NumPy integer, not a bool or a float), within [low, high]."""
    ok = isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))
    if ok and (low is None or value >= low) and (high is None or value <= high):
        return int(value)
    bound = [] if low is None else [f">= {low}"]
    bound += [] if high is None else [f"<= {high}"]
    raise error(f"{name}={value!r} is invalid; allowed: an integer{' ' + ' and '.join(bound) if bound else ''}")


def check_choice(name: str, value, allowed, error: type = ParameterError):
    """``value`` if it is one of ``allowed``, else ``error`` naming it and the choices."""
    if isinstance(value, str) and value in allowed:
        return value
    raise error(f"{name}={value!r} is invalid; allowed: one of {', '.join(map(repr, allowed))}")


def optional_import(name: str):
    """Import an optional dependency (xarray, pandas), or say how to install it."""
    try:
        return importlib.import_module(name)
    except ImportError:
        raise ImportError(f"this needs the optional dependency {name!r}: pip install 'stickslip[xarray]'") from None


def die_with_parent() -> None:
    """Make this (worker) process exit when its parent dies, even by ``kill -9``.

    A process-pool initializer: on Linux the kernel sends SIGKILL on the parent's death
    (prctl PR_SET_PDEATHSIG); elsewhere a daemon thread polls the parent's pid."""
    parent = os.getppid()
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(1, signal.SIGKILL, 0, 0, 0) == 0:  # 1 = PR_SET_PDEATHSIG
            if os.getppid() != parent:  # the parent died before prctl took effect
                os._exit(1)
            return
    except (OSError, AttributeError):
        pass

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


@contextmanager
def sigint_held() -> Iterator[None]:
    """Hold Ctrl-C (SIGINT blocked, not lost) in this thread while the block runs: processes forked
    in it start with SIGINT blocked until :func:`pool_worker` ignores it, so a Ctrl-C that lands
    while a pool starts never kills a half-started worker; the parent gets it on leaving."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def process_pool(workers: int) -> cf.ProcessPoolExecutor:
    """The toolkit's process pool: ``workers`` processes initialised by :func:`pool_worker`, forked
    at once with Ctrl-C held (:func:`sigint_held`), so none is ever killed half-started."""
    pool = cf.ProcessPoolExecutor(max_workers=workers, initializer=pool_worker)
    with sigint_held():
        pool.submit(int)  # the workers are forked here
    return pool


def pool_worker() -> None:
    """The initializer of the toolkit's process pools (one worker per core): the worker dies with
    its parent (:func:`die_with_parent`), ignores Ctrl-C (the parent stops the pool), its BLAS runs on one thread, and NumPy stops advising
    transparent huge pages for its arrays.

    BLAS threads in every worker oversubscribe the cores, and OpenBLAS's idle threads spin after
    each threaded product (~0.1 s of CPU each time), taking it from the other workers: ~0.5 s of
    CPU per sweep task of 8 paper-span points.  A worker allocates a new record block per task
    (~200 MB for such a task); with the huge-page advice the kernel compacts memory for 2 MB pages
    on first touch, 0.3-0.5 s of system time per block here against ~0.07 s with 4 KB pages (and
    no user time lost); the advice is left on where NumPy has no such switch."""
    die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle (one clean line)
    threadpool_limits(1)
    try:
        from numpy._core.multiarray import _set_madvise_hugepage
    except ImportError:  # another NumPy layout: keep its default
        return
    _set_madvise_hugepage(False)


def html_pre(text: str) -> str:
    """``text`` (a result's repr) as escaped preformatted HTML, for ``_repr_html_`` in notebooks."""
    return f"<pre>{html.escape(text)}</pre>"
