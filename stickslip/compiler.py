"""Compile the generated C source once, cache the shared library by a hash of source + flags."""
from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import warnings
from pathlib import Path

from .paths import cache_dir

FLAGS = ("-O3", "-fPIC", "-shared")
#: The batched (lanes) kernel: vectorised for this CPU, tanh from glibc's libmvec.
LANES_FLAGS = ("-O3", "-march=native", "-fopenmp-simd", "-DSS_SIMD", "-fPIC", "-shared", "-lmvec")
LANES_FALLBACK_FLAGS = ("-O3", "-fopenmp-simd", "-DSS_SIMD_LOOP", "-fPIC", "-shared")
_warned = False


def _cpu_signature() -> bytes:
    """What -march=native depends on: the CPU model and feature flags."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        import platform

        return platform.processor().encode()
    keep = [ln for ln in text.splitlines() if ln.startswith(("model name", "flags"))][:2]
    return "\n".join(keep).encode()


def find_compiler() -> str | None:
    for cand in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if cand and shutil.which(cand):
            return shutil.which(cand)
    return None


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def compiled_library(source: Path, flags: tuple[str, ...] = FLAGS) -> Path | None:
    """Path of the shared library built from ``source``; None (with one warning) without a compiler.

    The library lives in ``cache_dir()/<sha256(source, flags, compiler)>/`` next to a
    ``.sha256`` of its bytes; a library whose bytes do not match is rebuilt, never loaded.
    """
    global _warned
    cc = find_compiler()
    if cc is None:
        if not _warned:
            warnings.warn("no C compiler found (set CC): falling back to CasADi's virtual "
                          "machine, which is ~5-10x slower", RuntimeWarning, stacklevel=3)
            _warned = True
        return None
    native = _cpu_signature() if "-march=native" in flags else b""
    key = hashlib.sha256(source.read_bytes() + " ".join((cc, *flags)).encode() + native).hexdigest()[:24]
    folder = cache_dir() / key
    lib = folder / f"{source.stem}{'-lanes' if '-fopenmp-simd' in flags else ''}.so"
    stamp = lib.with_name(lib.name + ".sha256")
    if lib.exists() and stamp.exists() and stamp.read_text().strip() == _digest(lib):
        return lib
    folder.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=folder)
    os.close(fd)
    try:
        opts = [f for f in flags if not f.startswith("-l")]
        libs = [f for f in flags if f.startswith("-l")]
        proc = subprocess.run([cc, *opts, str(source), "-o", tmp, *libs, "-lm"], capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"compiling {source} with {cc} failed:\n{proc.stderr[-2000:]}")
        digest = _digest(Path(tmp))
        os.replace(tmp, lib)
        sfd, stamp_tmp = tempfile.mkstemp(suffix=".sha256", dir=folder)  # unique: workers may race
        with os.fdopen(sfd, "w") as fh:
            fh.write(digest + "\n")
        os.replace(stamp_tmp, stamp)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return lib
