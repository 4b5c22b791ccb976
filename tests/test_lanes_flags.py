"""Issue 21: the time loops' compile flags.  ``-fno-math-errno -fno-trapping-math`` let GCC
vectorise the 8-lane loop on AVX2; they must change no finite arithmetic, the scalar library keeps
its plain -O3, and every flag tuple and CPU has its own cache entry."""
from __future__ import annotations

import ctypes

import numpy as np
import pytest

from stickslip import compiler
from stickslip.errors import CompileError
from stickslip.params import Parameters
from stickslip.runs import simulate

STEPS = 100_000

#: libmvec's unmasked expm1 variants (SSE, AVX2, AVX-512 ABI; the kernels' tanh is printed as
#: ``ss_tanh``, one expm1) computed lane by lane with glibc's scalar expm1; hidden, so a library
#: linked with this file calls these instead of libmvec.
SCALAR_TANH_SHIM = r"""
#include <math.h>
#include <immintrin.h>
#define SHIM(name, type, n, load, store) \
  __attribute__((visibility("hidden"))) type name(type x) { \
    double a[n]; store(a, x); for (int i = 0; i < n; ++i) a[i] = expm1(a[i]); return load(a); }
SHIM(_ZGVbN2v_expm1, __m128d, 2, _mm_loadu_pd, _mm_storeu_pd)
#ifdef __AVX2__
SHIM(_ZGVdN4v_expm1, __m256d, 4, _mm256_loadu_pd, _mm256_storeu_pd)
#endif
#ifdef __AVX512F__
SHIM(_ZGVeN8v_expm1, __m512d, 8, _mm512_loadu_pd, _mm512_storeu_pd)
#endif
"""


def old_flags(flags: tuple[str, ...]) -> tuple[str, ...]:
    """``flags`` without :data:`compiler.IF_CONVERT_FLAGS` (the flags before issue 21)."""
    return tuple(f for f in flags if f not in compiler.IF_CONVERT_FLAGS)


def run_library(lib, system, nsteps: int = STEPS) -> np.ndarray:
    """(lanes, nsteps + 1, n_states): every step of ``stickslip_run_lanes`` from ``lib``, V0 = 0.002,
    k = 0.1 (chaotic) in every lane, lane b started with X_II1 = b * 1e-4 (lane 0 synchronous)."""
    fn = ctypes.CDLL(str(lib)).stickslip_run_lanes
    fn.restype = ctypes.c_longlong
    W, n = system.lanes, system.n_states
    p = system.check_parameters(Parameters.paper(V0=0.002, k=0.1))
    P = np.ascontiguousarray(np.repeat(p[:, None], W, axis=1))
    X = np.zeros((n, W))
    X[system.index("X_II1")] = np.arange(W) * 1e-4
    out, status = np.zeros((W, nsteps + 1, n)), np.zeros(W, dtype=np.int64)
    ptr = ctypes.c_void_p
    ll = ctypes.c_longlong
    assert fn(ptr(X.ctypes.data), ptr(P.ctypes.data), ctypes.c_double(1e-3), ll(nsteps), ll(0), ll(1),
              ptr(out.ctypes.data), ll(out[0].size), ll(W), ptr(status.ctypes.data)) == 0
    return out


@pytest.fixture(scope="module")
def native(system):
    if not compiler.vector_width() or not system.batched:
        pytest.skip("no AVX2 or no compiler: the lanes library is the plain fallback")
    try:
        return run_library(compiler.build_library(system.source, compiler.LANES_FLAGS), system)
    except CompileError as exc:
        pytest.skip(f"no native lanes library here: {exc}")


def test_the_if_convert_flags_are_in_both_native_widths_and_nothing_unsafe_anywhere():
    for width in (256, 512):
        flags = compiler.lanes_flags(width)
        assert set(compiler.IF_CONVERT_FLAGS) <= set(flags) and f"-mprefer-vector-width={width}" in flags
    assert compiler.lanes_flags(0) == compiler.LANES_FALLBACK_FLAGS
    assert compiler.FLAGS == ("-O3", "-fPIC", "-shared")  # scalar library: I/II synchrony bit for bit
    unsafe = ("-ffast-math", "-Ofast", "-ffinite-math-only", "-funsafe-math-optimizations",
              "-fassociative-math", "-freciprocal-math", "-fno-signed-zeros")
    for flags in (compiler.FLAGS, compiler.LANES_FALLBACK_FLAGS, *map(compiler.lanes_flags, (256, 512))):
        assert not set(unsafe) & set(flags)


def test_the_cache_key_depends_on_flags_and_on_the_cpu_only_with_march_native(tmp_path, monkeypatch):
    src = tmp_path / "k.c"
    src.write_text("int k(void) { return 1; }\n")
    new, cc = compiler.lanes_flags(256), "/usr/bin/cc"
    assert compiler.cache_key(src, new, cc, b"cpu A") != compiler.cache_key(src, old_flags(new), cc, b"cpu A")
    assert compiler.cache_key(src, new, cc, b"cpu A") != compiler.cache_key(src, new, cc, b"cpu B")
    assert compiler.cache_key(src, new, cc, b"cpu A") == compiler.cache_key(src, new, cc, b"cpu A")
    assert compiler.cache_key(src, compiler.FLAGS, cc, b"cpu A") == compiler.cache_key(src, compiler.FLAGS, cc,
                                                                                        b"cpu B")
    if compiler.find_compiler() is None:
        pytest.skip("no compiler")
    monkeypatch.setenv("STICKSLIP_CACHE", str(tmp_path / "cache"))
    lib = compiler.build_library(src)
    assert lib.parent.name == compiler.cache_key(src, compiler.FLAGS, compiler.find_compiler())
    monkeypatch.setattr(compiler, "_cpu_signature", lambda: b"another CPU")
    native = ("-O3", "-march=native", "-fPIC", "-shared")
    first = compiler.build_library(src, native)
    assert first.parent != lib.parent
    monkeypatch.setattr(compiler, "_cpu_signature", lambda: b"a third CPU")
    assert compiler.build_library(src, native).parent not in (first.parent, lib.parent)


def test_the_new_flags_change_no_bit_when_the_same_tanh_is_called(system, native, tmp_path, monkeypatch):
    """The flags alone: the lanes library built without them and with them, both with libmvec's
    expm1 replaced by glibc's scalar expm1 (the old build calls that one on AVX2, where its loop
    was not vectorised), runs 10^5 chaotic steps in 8 lanes bit for bit alike."""
    shim = tmp_path / "scalar_tanh.c"
    shim.write_text(SCALAR_TANH_SHIM)
    monkeypatch.setenv("STICKSLIP_CACHE", str(tmp_path / "cache"))
    flags = tuple(f for f in compiler.LANES_FLAGS if f != "-lmvec") + (str(shim),)
    old = run_library(compiler.build_library(system.source, old_flags(flags)), system)
    new = run_library(compiler.build_library(system.source, flags), system)
    assert np.array_equal(old, new)
    assert not np.array_equal(new[0], new[1])  # the lanes ran different trajectories


def test_the_new_flags_against_the_old_ones_and_the_scalar_run(system, native):
    """With libmvec's tanh (the library in use) against the build without the flags and against the
    scalar library's runs, over 10^5 chaotic steps: whether any bit changed is printed; the
    differences stay at the 1e-15 level (expm1's last bits grown by the chaos).  The single run
    is the same library's one-lane loop, which calls the same vector expm1 on its four tanh
    arguments: it equals its lane of the batch bit for bit (measured on an AVX2 EPYC)."""
    old = run_library(compiler.build_library(system.source, old_flags(compiler.LANES_FLAGS)), system)
    scale = np.abs(old).max()
    print(f"new flags vs old, {STEPS:,} steps: bit-identical: {'yes' if np.array_equal(old, native) else 'no'}; "
          f"max |dx| / max |x| = {np.abs(old - native).max() / scale:.2e}")
    assert np.abs(old - native).max() <= 2e-14 * scale
    for b in (0, system.lanes - 1):
        x0 = np.zeros(system.n_states)
        x0[system.index("X_II1")] = b * 1e-4
        single = simulate(system, Parameters.paper(V0=0.002, k=0.1), t_end=STEPS * 1e-3, x0=x0, record_every=1,
                          quiet=True)
        assert single.x.shape == native[b].shape
        same = np.array_equal(single.x, native[b])
        print(f"lane {b} vs the single run: bit-identical: {'yes' if same else 'no'}, max |dx| = "
              f"{np.abs(single.x - native[b]).max():.2e}, old flags {np.abs(single.x - old[b]).max():.2e}")
        assert np.abs(single.x - native[b]).max() <= 2e-14 * np.abs(single.x).max()
        if compiler.vector_width() == 256:  # measured there; AVX-512 calls the 8-wide expm1 in both
            assert same


def test_skipping_saturated_tanh_calls_changes_no_bit(system, native):
    """Independent check of the skip (``ss_saturated``: every argument at or beyond the clamp, then
    copysign(1, a) instead of the vector call): the same library with the clamp moved to 1e300, so
    that nothing is skipped and every tanh is computed (expm1 of the unclamped argument, exactly -1
    there), runs the 10^5 chaotic steps in 8 lanes and the single run bit for bit alike.  The
    contact laws' arguments are beyond the clamp nearly always, so the skip is taken."""
    lib = compiler.build_library(system.source, compiler.LANES_FLAGS)
    bound = ctypes.c_double.in_dll(ctypes.CDLL(str(lib)), "stickslip_tanh_bound")
    assert bound.value == 20.0
    run = lambda: simulate(system, Parameters.paper(V0=0.002, k=0.1), t_end=STEPS * 1e-3, record_every=1, quiet=True)
    try:
        bound.value = 0.5  # the single run reads this library's clamp too: a wrong one changes it
        clamped = run()
        bound.value = 1e300
        computed, single = run_library(lib, system), run()
    finally:
        bound.value = 20.0
    assert np.array_equal(computed, native)
    skipped = run()
    assert np.array_equal(single.x, skipped.x) and not np.array_equal(clamped.x, skipped.x)
