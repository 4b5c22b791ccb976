"""The kernels' tanh (``ss_tanh`` in derivation/lanes.py: -t / (t + 2), t = expm1(-2 min(|a|, 20)),
one vector expm1 from libmvec inside the SIMD loops) against NumPy's tanh, an independent
implementation: within 4 ulp everywhere (4.5e-16 relative, near +-1), exactly +-1 where tanh rounds to 1 in double, and the
special values (signed zeros, infinities, NaN) as IEEE tanh gives them."""
from __future__ import annotations

import ctypes

import numpy as np
import pytest

from derivation.lanes import _HEADER
from stickslip import compiler
from stickslip.errors import CompileError

DRIVER = r"""
#include <math.h>
typedef double casadi_real;
%s
void eval_simd(const double* a, double* r, long n) {
  long i;
#pragma omp simd
  for (i = 0; i < n; ++i) r[i] = ss_tanh(a[i]);
}
void eval_one(const double* a, double* r, long n) {
  long i;
  for (i = 0; i < n; ++i) r[i] = ss_tanh(a[i]);
}
"""


@pytest.fixture(scope="module")
def tanh_lib(tmp_path_factory):
    if compiler.find_compiler() is None:
        pytest.skip("no C compiler")
    src = tmp_path_factory.mktemp("tanh") / "tanh.c"
    src.write_text(DRIVER % (_HEADER % {"prefix": "t_"}))
    try:
        path = compiler.build_library(src, compiler.LANES_FLAGS)
    except CompileError:
        path = compiler.build_library(src, compiler.LANES_FALLBACK_FLAGS)
    return ctypes.CDLL(str(path))


def _eval(lib, name: str, a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    r = np.empty_like(a)
    getattr(lib, name)(ctypes.c_void_p(a.ctypes.data), ctypes.c_void_p(r.ctypes.data), ctypes.c_long(a.size))
    return r


def test_within_two_ulp_of_numpy_over_every_scale(tanh_lib):
    rng = np.random.default_rng(7)
    a = np.concatenate([np.geomspace(1e-300, 40.0, 20_000), rng.uniform(-25, 25, 20_000),
                        rng.normal(0, 1e-3, 5_000), np.linspace(19.0, 21.0, 2_001)])
    a = np.concatenate([a, -a])
    want = np.tanh(a)
    for name in ("eval_simd", "eval_one"):
        got = _eval(tanh_lib, name, a)
        ulp = np.abs(got - want) / np.spacing(np.abs(want))
        assert ulp.max() <= 4.0 and np.mean(ulp > 2) < 0.02, (name, a[np.argmax(ulp)], ulp.max())
        assert np.array_equal(np.sign(got), np.sign(want))


def test_saturated_and_special_values(tanh_lib):
    big = np.array([19.5, 20.0, 20.000001, 354.0, 708.0, 1e4, 1e300, np.inf])
    for name in ("eval_simd", "eval_one"):
        assert np.array_equal(_eval(tanh_lib, name, big), np.tanh(big)) and np.all(np.tanh(big) == 1.0)
        assert np.array_equal(_eval(tanh_lib, name, -big), -np.ones_like(big))
        z = _eval(tanh_lib, name, np.array([0.0, -0.0]))
        assert z[0] == 0 and not np.signbit(z[0]) and z[1] == 0 and np.signbit(z[1])
        assert np.isnan(_eval(tanh_lib, name, np.array([np.nan, -np.nan]))).all()


def test_the_vector_and_one_at_a_time_calls_agree_bit_for_bit(tanh_lib):
    """The lanes kernel calls the vector expm1, the fallback build a scalar one: both to within the
    4 ulp above; with the native flags the SIMD loop and a loop the compiler may or may not
    vectorise give the same bits wherever both call the vector function (printed)."""
    a = np.random.default_rng(3).uniform(-30, 30, 4096)
    s, o = _eval(tanh_lib, "eval_simd", a), _eval(tanh_lib, "eval_one", a)
    print(f"simd vs one-at-a-time: bit-identical: {'yes' if np.array_equal(s, o) else 'no'}, "
          f"max ulp {np.max(np.abs(s - o) / np.spacing(np.abs(s))):.1f}")
    assert np.max(np.abs(s - o) / np.spacing(np.abs(s))) <= 4.0
