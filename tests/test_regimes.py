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
    assert classify([0.0002, -0.0003, -1.0]) == "undecided (two zero exponents)"  # a torus needs its lines
    assert classify([0.9, 0.0, -14.6]) == "chaotic"
    assert classify([0.2, 0.05, 0.0, -3.0]) == "hyperchaotic"
    assert classify([0.0004, 0.0004, -1.0], at_rest=True) == "fixed point"
    assert classify([0.02, -0.3, -1.0], tol=0.05) == "periodic"
    assert classify([0.02, 0.0, -1.0], stderr=[0.01, 0.001, 0.1]) == "undecided"  # 0.02 +- 4 x 0.01 spans zero
    assert classify([0.02, 0.004, -1.0], stderr=[0.002, 0.002, 0.1]) == "undecided"  # chaos or hyperchaos?
    assert classify([0.02, 0.004, -1.0], stderr=[0.002, 0.0005, 0.1]) == "hyperchaotic"
    with pytest.raises(ParameterError):
        classify([])
    assert kaplan_yorke([-1.0, -2.0]) == 0.0
    assert kaplan_yorke([0.9, 0.0, -14.5]) == pytest.approx(2 + 0.9 / 14.5)
    assert kaplan_yorke([0.1, 0.1]) == 2.0


def test_regime_from_exponents_uses_the_standard_errors():
    class R:
        exponents = np.array([0.02, 0.004, -0.1])
        stderr = np.array([0.002, 0.002, 0.01])
    assert regime_of(R, 0.1) == "undecided"  # 0.004 is within 4 standard errors of zero and of tol
    R.stderr = np.array([0.001, 0.0005, 0.01])
    assert regime_of(R, 0.1) == "hyperchaotic"
    R.exponents, R.stderr = np.array([0.02, 0.0002, -0.1]), np.array([0.002, 0.0001, 0.01])
    assert regime_of(R, 0.1) == "chaotic"  # lambda2 resolved inside +-tol
    assert regime_of(R, 0.0) == "fixed point"


def test_without_a_positive_exponent_the_section_tells_periodic_and_nothing_says_quasi_periodic():
    class R:
        exponents = np.array([0.0002, -0.002, -0.1])
        stderr = np.array([0.001, 0.001, 0.01])
    assert regime_of(R, 0.1, np.tile([0.11, 0.13], 20)) == "periodic"
    assert regime_of(R, 0.1, np.linspace(0.1, 0.2, 40)) == "undecided"  # no lines, no resolved zeros
    R.exponents, R.stderr = np.array([0.02, -0.002, -0.1]), np.array([0.001, 0.0001, 0.01])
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


def test_a_resting_or_periodic_synchronous_motion_with_a_positive_transverse_exponent_is_not_chaos():
    """Checked against the definition of transverse instability: the in-manifold attractor stays what it is."""
    from stickslip.regimes import Label, full_space_label

    rest = Label("fixed point", "fixed point", "fixed point", "at rest")
    cycle = Label("periodic", "periodic (period-2)", "periodic", "recurs")
    away = Label("chaotic", "chaotic", "chaotic", "lambda1 > 0")
    assert full_space_label(rest, "unstable", away) == \
        "transversally unstable synchronous fixed point; a perturbed start: chaotic"
    assert full_space_label(cycle, "unstable").startswith("transversally unstable synchronous periodic orbit")
    assert "chaotic" not in full_space_label(cycle, "unstable")
    assert full_space_label(cycle, "stable") == "periodic (period-2)"


def test_a_computed_stable_orbit_decides_first_and_an_unstable_one_does_not():
    """Checked against Floquet theory: an orbit is an attractor iff its non-trivial multipliers lie inside |mu| = 1."""
    from types import SimpleNamespace

    from stickslip.regimes import decide

    ev = {"amplitude": 0.1, "finite": True, "section": {"crossings": 0}}
    stable = SimpleNamespace(multipliers=[1.0, 0.5, 0.1j], stable=True, period=12.5)
    assert decide(ev, orbit=stable).regime == "periodic" and "12.5" in decide(ev, orbit=stable).text
    unstable = SimpleNamespace(multipliers=[1.0, 1.5], stable=False, period=12.5)
    assert decide(ev, orbit=unstable).regime == "undecided"  # too few crossings, and no attractor computed


def test_spectral_lines_one_frequency_two_frequencies_or_neither():
    """Checked against hand-made line sets: harmonics of f/2, combinations of 1 and sqrt(2), and a
    rational pair that is only a subharmonic series."""
    from stickslip.regimes import spectral_structure

    assert spectral_structure([0.5, 1.0, 1.5], 1e-4)["structure"] == "one frequency"
    assert spectral_structure([0.25, 0.75], 1e-4) == {"structure": "one frequency", "base": 0.25, "pair": None}
    r = spectral_structure([1.0, 2 ** 0.5, 1.0 + 2 ** 0.5], 1e-4)
    assert r["structure"] == "two frequencies" and r["pair"] == [1.0, 2 ** 0.5]
    assert spectral_structure([0.3, 0.5], 1e-4)["structure"] == "one frequency"  # 0.1 x (3, 5)
    assert spectral_structure([], 1e-4)["structure"] == "none"


def test_the_largest_exponent_alone_says_undecided_at_zero():
    """One exponent within 3 standard errors of zero cannot tell a cycle from a torus or a slow
    approach to rest; significant signs can."""
    from stickslip.regimes import largest_exponent_regime

    assert largest_exponent_regime(-0.0035, 0.0031) == "undecided"
    assert largest_exponent_regime(0.02, 0.003) == "chaotic"
    assert largest_exponent_regime(-0.05, 0.003) == "fixed point"
    assert largest_exponent_regime(0.5, 0.1, at_rest=True) == "fixed point"


def test_a_computed_orbit_labels_by_its_multipliers():
    """The in-phase block decides within the synchronisation manifold, the anti-phase block
    transversally; the trivial multiplier (closest to 1) is left out."""
    from stickslip.regimes import orbit_text

    orbit = {"period": 21.8, "synchronous": True, "trivial_multiplier_error": 1e-9,
             "in_phase_multipliers": [[1.0, 0.0], [0.5, 0.2], [0.1, 0.0]],
             "anti_phase_multipliers": [[1.078, 0.428], [0.2, 0.0]], "multipliers": []}
    text = orbit_text({"from_run": orbit})
    assert "within the synchronisation manifold stable" in text and "transversally unstable" in text
    assert "1.16" in text  # |1.078 + 0.428i|
    none = orbit_text({"from_run": None, "from_run_note": "no return", "on_branches": [{"period": 36.5, "stable": False}]})
    assert none.startswith("no attracting periodic orbit") and "none stable" in none
