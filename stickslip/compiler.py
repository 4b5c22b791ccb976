"""Compile the generated C source once, cache the shared library by a hash of source + flags.

The cache is private to the user (folders 0700 whatever the umask, entries owned by the user and
not writable by others): it holds libraries that get loaded into the process.  A compile that
fails, leaves no loadable library, or loses its folder never leaves a stamped entry behind; an
entry that no longer matches its stamp, or does not load, is moved aside (never deleted) with a
warning and built again.
"""
from __future__ import annotations

import ctypes
import hashlib
import json
import os
import shutil
import stat
import subprocess
import tempfile
import warnings
from pathlib import Path

from .errors import CompileError, OutputError
from .paths import cache_dir
from .support import exclusive_lock, mkdir_private, set_aside

FLAGS = ("-O3", "-fPIC", "-shared")
#: In the time loops' flags where libmvec is used: GCC may then assume math functions leave errno
#: alone and that floating-point operations do not trap (none is unmasked here), so it if-converts
#: the loops and calls the vector expm1 of the kernels' tanh; without them the 8-lane loop stays
#: scalar on AVX2 (2x slower).
#: Neither changes finite arithmetic (unlike -ffast-math).
IF_CONVERT_FLAGS = ("-fno-math-errno", "-fno-trapping-math")
#: Without AVX2 (or off x86-64): the lanes loop at plain -O3, no libmvec.
LANES_FALLBACK_FLAGS = ("-O3", "-fopenmp-simd", "-DSS_SIMD_LOOP", "-DSS_KERNELS_ONLY", "-fPIC", "-shared")
_warned: set[str] = set()


def _cpuinfo() -> str:
    try:
        return Path("/proc/cpuinfo").read_text()
    except OSError:
        return ""


def _cpu_signature() -> bytes:
    """What -march=native depends on: the CPU model and feature flags."""
    text = _cpuinfo()
    if not text:
        import platform

        return platform.processor().encode()
    keep = [ln for ln in text.splitlines() if ln.startswith(("model name", "flags"))][:2]
    return "\n".join(keep).encode()


def vector_width(cpuinfo: str | None = None) -> int:
    """Bits of the vector registers the lanes kernel should use: 512 where the CPU has AVX-512
    (``avx512f`` in /proc/cpuinfo), 256 with AVX2, 0 elsewhere (a plain loop)."""
    text = _cpuinfo() if cpuinfo is None else cpuinfo
    flags = next((ln.split(":", 1)[1].split() for ln in text.splitlines() if ln.startswith("flags")), [])
    return 512 if "avx512f" in flags else 256 if "avx2" in flags else 0


def lanes_flags(width: int | None = None) -> tuple[str, ...]:
    """Flags of the native library of the time loops (lanes and tangent loops): ``-march=native``
    with ``-mprefer-vector-width`` set to the CPU's :func:`vector_width` (GCC prefers 256-bit
    vectors on AVX-512 CPUs unless told; 512-bit measured ~1.9x faster per trajectory), expm1 (the
    kernels' tanh) from glibc's libmvec, :data:`IF_CONVERT_FLAGS` (without them the 8-lane loop is not vectorised on
    AVX2), and ``-DSS_KERNELS_ONLY`` (the printed loops without the CasADi functions, which the
    scalar library carries); :data:`LANES_FALLBACK_FLAGS` without AVX2.  The flags are part of
    the cache key."""
    width = vector_width() if width is None else width
    if not width:
        return LANES_FALLBACK_FLAGS
    return ("-O3", "-march=native", f"-mprefer-vector-width={width}", *IF_CONVERT_FLAGS, "-fopenmp-simd",
            "-DSS_SIMD", "-DSS_KERNELS_ONLY", "-fPIC", "-shared", "-lmvec")


#: The batched (lanes) kernel's flags on this CPU.
LANES_FLAGS = lanes_flags()


def _warn_once(message: str) -> None:
    if message not in _warned:
        _warned.add(message)
        warnings.warn(message, RuntimeWarning, stacklevel=4)


def find_compiler() -> str | None:
    """``$CC`` when set (a missing one is warned about), else cc, gcc or clang on the PATH."""
    cc = os.environ.get("CC")
    if cc:
        found = shutil.which(cc)
        if found:
            return found
        _warn_once(f"CC={cc!r} is not an executable on the PATH; trying cc, gcc, clang")
    for cand in ("cc", "gcc", "clang"):
        if shutil.which(cand):
            return shutil.which(cand)
    return None


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def private_folder(path: Path) -> Path:
    """Create ``path`` (and its missing parents) with mode 0700 whatever the umask
    (:func:`~stickslip.support.mkdir_private`); refuse one owned by another user or writable by
    group or others (it would hold code that gets loaded)."""
    try:
        st = mkdir_private(path).stat()
    except OSError as exc:
        raise CompileError(f"cannot use the cache folder {path}: {exc.strerror}") from None
    if hasattr(os, "getuid") and st.st_uid != os.getuid():
        raise CompileError(f"the cache folder {path} belongs to another user (uid {st.st_uid}); "
                           f"set STICKSLIP_CACHE to a folder of your own")
    if st.st_mode & 0o022:
        raise CompileError(f"the cache folder {path} is writable by others (mode {st.st_mode & 0o777:o}); "
                           f"chmod go-w it or set STICKSLIP_CACHE")
    return path


def _stamp_text(key: str, digest: str) -> str:
    """The stamp beside a library: the sha256 of its bytes under the entry's cache key."""
    return json.dumps({"key": key, "sha256": digest}) + "\n"


def _problem(lib: Path, stamp: Path, key: str) -> str | None:
    """Why the cached ``lib`` may not be loaded (None: it may): it is not a plain file of ours,
    is writable by others, or its bytes or key differ from its stamp's.  ``"absent"``: no
    library, or an intact one stamped by an older version (both simply built again)."""
    try:
        st = lib.lstat()
    except FileNotFoundError:
        return "absent"
    if not stat.S_ISREG(st.st_mode):
        return "it is not a plain file"
    if (hasattr(os, "getuid") and st.st_uid != os.getuid()) or st.st_mode & 0o022:
        return "it belongs to another user or is writable by others"
    try:
        text, digest = stamp.read_text(), _digest(lib)
    except OSError:
        return "it has no readable stamp (.sha256) of its bytes"
    if text.strip() == digest:
        return "absent"  # a stamp of an older version (no key): intact, rebuilt with the key
    try:
        record = json.loads(text)
    except ValueError:
        record = None
    if not isinstance(record, dict) or record.get("sha256") != digest:
        return "its bytes differ from the sha256 recorded when it was built"
    if record.get("key") != key:
        return f"it was built for another cache entry ({record.get('key')!r:.40})"
    return None


def _build(cc: str, source: Path, flags: tuple[str, ...], lib: Path, stamp: Path, key: str) -> None:
    """Compile into a temporary file beside ``lib``, check it loads, then stamp and rename
    (the stamp first: a reader never sees the new library with the old stamp)."""
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=lib.parent)
    os.close(fd)
    try:
        opts = [f for f in flags if not f.startswith("-l")]
        libs = [f for f in flags if f.startswith("-l")]
        proc = subprocess.run([cc, *opts, str(source), "-o", tmp, *libs, "-lm"], capture_output=True, text=True)
        if proc.returncode != 0:
            raise CompileError(f"compiling {source.name} with {cc} failed (exit {proc.returncode}):\n"
                               f"{proc.stderr[-2000:]}")
        if os.path.getsize(tmp) == 0:
            raise CompileError(f"{cc} exited 0 but wrote an empty library for {source.name}")
        probe = tmp + ".probe"  # loaded from a copy that is then unlinked: the process never maps the cache
        shutil.copyfile(tmp, probe)  # entry itself, so an entry truncated later cannot SIGBUS it at exit
        try:
            ctypes.CDLL(probe)
        except OSError as exc:
            raise CompileError(f"{cc} produced no loadable library for {source.name}: {exc}") from None
        finally:
            os.unlink(probe)
        os.chmod(tmp, 0o700)
        sfd, stamp_tmp = tempfile.mkstemp(suffix=".sha256", dir=lib.parent)  # unique: workers may race
        with os.fdopen(sfd, "w") as fh:
            fh.write(_stamp_text(key, _digest(Path(tmp))))
        os.replace(stamp_tmp, stamp)
        os.replace(tmp, lib)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def cache_key(source: Path, flags: tuple[str, ...], cc: str, cpu: bytes | None = None) -> str:
    """Name of the cache folder of ``source`` built by ``cc`` with ``flags``: a sha256 of the
    source, the compiler path, the flags and, with ``-march=native``, the CPU signature (``cpu``,
    default :func:`_cpu_signature`; ignored without ``-march=native``)."""
    native = (_cpu_signature() if cpu is None else cpu) if "-march=native" in flags else b""
    return hashlib.sha256(source.read_bytes() + " ".join((cc, *flags)).encode() + native).hexdigest()[:24]


def build_library(source: Path, flags: tuple[str, ...] = FLAGS) -> Path:
    """The shared library built from ``source`` with ``flags``, compiled once and cached in
    ``cache_dir()/<key>/`` (:func:`cache_key`) next to a ``.sha256`` stamp of its bytes and key.
    An entry that fails the stamp (:func:`_problem`: edited, copied from another entry, not ours)
    is moved aside with a warning (:func:`~stickslip.support.set_aside`) and built again.
    CompileError when there is no compiler or the build fails."""
    cc = find_compiler()
    if cc is None:
        raise CompileError("no C compiler found (set CC)")
    key = cache_key(source, flags, cc)
    root = private_folder(cache_dir())
    folder = private_folder(root / key)
    lib = folder / f"{source.stem}{'-lanes' if '-fopenmp-simd' in flags else ''}.so"
    stamp = lib.with_name(lib.name + ".sha256")
    try:
        with exclusive_lock(root / f"{key}.lock", mode=0o600):  # no other process between its stamp and library
            problem = _problem(lib, stamp, key)
            if problem not in (None, "absent"):
                set_aside(folder, f"the cached library {lib.name} may not be loaded: {problem}", stacklevel=5)
                private_folder(folder)
            if problem is not None:
                _build(cc, source, flags, lib, stamp, key)
    except (OSError, OutputError) as exc:  # the cache vanished or filled up meanwhile
        raise CompileError(f"compiling {source.name} into {folder} failed: {exc}") from None
    return lib


def load_library(source: Path, flags: tuple[str, ...] = FLAGS) -> tuple[Path, ctypes.CDLL]:
    """:func:`build_library` and the library loaded; a cached library that does not load (its
    stamp matched, yet it is no library of this machine) is moved aside and built once more."""
    lib = build_library(source, flags)
    try:
        return lib, ctypes.CDLL(str(lib))
    except OSError as exc:
        set_aside(lib.parent, f"the cached library {lib.name} does not load ({exc})", stacklevel=3)
    lib = build_library(source, flags)
    try:
        return lib, ctypes.CDLL(str(lib))
    except OSError as exc:
        raise CompileError(f"the library {lib} built from {source.name} does not load: {exc}") from None


def loaded_library(source: Path, flags: tuple[str, ...] = FLAGS) -> tuple[Path, ctypes.CDLL] | None:
    """:func:`load_library`, or None with one warning (the caller falls back to CasADi's
    virtual machine, ~5-10x slower)."""
    try:
        return load_library(source, flags)
    except CompileError as exc:
        _warn_once(f"{exc}; falling back to CasADi's virtual machine, which is ~5-10x slower")
        return None


def compiled_library(source: Path, flags: tuple[str, ...] = FLAGS) -> Path | None:
    """:func:`build_library`, or None with one warning (as :func:`loaded_library`)."""
    try:
        return build_library(source, flags)
    except CompileError as exc:
        _warn_once(f"{exc}; falling back to CasADi's virtual machine, which is ~5-10x slower")
        return None
