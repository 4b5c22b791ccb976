"""The regime rules (stickslip.regimes): exponent signs with standard errors, section values, amplitude."""
from __future__ import annotations

import numpy as np
import pytest

from stickslip.errors import ParameterError
from stickslip.lyapunov import kaplan_yorke
from stickslip.regimes import classify, regime_of, sync_stability


def test_classify_and_kaplan_yorke():
    assert classify([-0.1, -0.5]) == "fixed point"
    assert classify([0.0004, -0.5]) == "periodic"
    assert classify([0.0002, -0.0003, -1.0]) == "quasi-periodic"
    assert classify([0.9, 0.0, -14.6]) == "chaotic"
    assert classify([0.2, 0.05, 0.0, -3.0]) == "hyperchaotic"
    assert classify([0.0004, 0.0004, -1.0], at_rest=True) == "fixed point"
    assert classify([0.02, -0.3, -1.0], tol=0.05) == "periodic"
    assert classify([0.02, 0.0, -1.0], stderr=[0.01, 0.001, 0.1]) == "quasi-periodic"
    with pytest.raises(ParameterError):
        classify([])
    assert kaplan_yorke([-1.0, -2.0]) == 0.0
    assert kaplan_yorke([0.9, 0.0, -14.5]) == pytest.approx(2 + 0.9 / 14.5)
    assert kaplan_yorke([0.1, 0.1]) == 2.0


def test_regime_from_exponents_uses_the_standard_errors():
    class R:
        exponents = np.array([0.02, 0.004, -0.1])
        stderr = np.array([0.002, 0.002, 0.01])
    assert regime_of(R, 0.1) == "chaotic"  # 0.004 is within 3 standard errors of zero
    R.stderr = np.array([0.001, 0.0005, 0.01])
    assert regime_of(R, 0.1) == "hyperchaotic"
    assert regime_of(R, 0.0) == "fixed point"


def test_without_a_positive_exponent_the_section_tells_periodic_from_quasi_periodic():
    class R:
        exponents = np.array([0.0002, -0.002, -0.1])
        stderr = np.array([0.001, 0.001, 0.01])
    assert regime_of(R, 0.1, np.tile([0.11, 0.13], 20)) == "periodic"
    assert regime_of(R, 0.1, np.linspace(0.1, 0.2, 40)) == "quasi-periodic"
    R.exponents = np.array([0.02, -0.002, -0.1])
    assert regime_of(R, 0.1, np.tile([0.11, 0.13], 20)) == "chaotic"  # a positive exponent wins


def test_sync_stability_uses_the_standard_error_and_the_exact_eigenvalue_at_rest():
    class T:
        exponents = np.array([-0.01, -0.2])
        stderr = np.array([0.001, 0.01])
    assert sync_stability(T)[0] == "stable"
    T.stderr = np.array([0.005, 0.01])
    assert sync_stability(T)[0] == "undecided"  # -0.01 is within 3 standard errors of zero
    T.exponents = np.array([0.05, -0.2])
    assert sync_stability(T)[0] == "unstable"
    state, basis = sync_stability(T, amp=0.0, equilibrium={"max_real_part_transverse": -1e-4})
    assert state == "stable" and "eigenvalues" in basis
