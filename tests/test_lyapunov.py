"""Lyapunov spectra: Lorenz, a limit cycle, a stable equilibrium, transverse exponents, errors."""
from __future__ import annotations

import json

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.cli import main
from stickslip.equilibria import fixed_points
from stickslip.errors import ParameterError, StateError
from stickslip.lyapunov import kaplan_yorke, lyapunov_spectrum, transverse_exponents
from stickslip.regimes import classify, sync_stability
from stickslip.system import System

SIGMA, RHO, BETA = 10.0, 28.0, 8.0 / 3.0


@pytest.fixture(scope="module")
def lorenz():
    x, y, z = sp.symbols("x y z")
    s, r, b = sp.symbols("sigma rho beta")
    return build_system([x, y, z], [s * (y - x), x * (r - z) - y, x * y - b * z],
                             {s: SIGMA, r: RHO, b: sp.Rational(8, 3)})


@pytest.fixture(scope="module")
def lorenz_spectrum(lorenz):
    return lyapunov_spectrum(lorenz, np.array([SIGMA, RHO, BETA]), t_transient=10.0, t_end=1010.0, x0=[1.0, 1.0, 1.0])


def test_lorenz_spectrum(lorenz_spectrum):
    np.testing.assert_allclose(lorenz_spectrum.exponents, [0.906, 0.0, -14.57], atol=0.02)
    assert lorenz_spectrum.regime == "chaotic"
    assert lorenz_spectrum.kaplan_yorke == pytest.approx(2 + 0.906 / 14.57, abs=0.01)
    assert lorenz_spectrum.running.shape == (len(lorenz_spectrum.times), 3)
    np.testing.assert_allclose(lorenz_spectrum.running[-1], lorenz_spectrum.exponents)
    assert np.all(lorenz_spectrum.stderr > 0) and np.all(lorenz_spectrum.stderr < 0.05)


def test_lorenz_sum_is_the_constant_trace(lorenz_spectrum):
    # sum of log|R_ii| = log|det| of the tangent map: exactly the trace integral
    assert abs(lorenz_spectrum.sum + (SIGMA + 1 + BETA)) < 1e-6


def test_van_der_pol_limit_cycle_is_periodic():
    x, y, mu = sp.symbols("x y mu")
    vdp = build_system([x, y], [y, mu * (1 - x**2) * y - x], {mu: 1.0})
    r = lyapunov_spectrum(vdp, np.array([1.0]), t_transient=100.0, t_end=1100.0, x0=[2.0, 0.0])
    assert abs(r.exponents[0]) < 1e-3
    assert r.exponents[1] < -0.5
    assert r.regime == "periodic" and not r.at_rest
    # the sum is the mean divergence mu (1 - x^2) along the cycle
    assert r.kaplan_yorke == pytest.approx(1.0, abs=1e-3)


def test_stable_equilibrium_exponents_are_the_eigenvalue_real_parts():
    x, y, z, c = sp.symbols("x y z c")
    s = build_system([x, y, z], [y, -x - c * y + y * z, -z + x**2], {c: 0.2})
    p = np.array([0.2])
    fp = fixed_points(s, p, guesses=[np.zeros(3)])[0]
    r = lyapunov_spectrum(s, p, t_transient=0.0, t_end=2000.0, x0=[0.1, 0.0, 0.05])
    np.testing.assert_allclose(r.exponents, np.sort(fp.eigenvalues.real)[::-1], atol=1e-3)
    np.testing.assert_allclose(r.exponents, [-0.1, -0.1, -1.0], atol=1e-3)
    assert np.all(r.exponents < 0) and r.regime == "fixed point" and r.at_rest


def test_fewer_exponents_are_the_leading_ones(lorenz, lorenz_spectrum):
    r = lyapunov_spectrum(lorenz, np.array([SIGMA, RHO, BETA]), n=1, t_transient=10.0, t_end=1010.0,
                          x0=[1.0, 1.0, 1.0])
    assert r.exponents.shape == (1,)
    assert r.exponents[0] == pytest.approx(lorenz_spectrum.exponents[0], abs=1e-9)


@pytest.fixture(scope="module")
def coupled_lorenz():
    """Two identical Lorenz systems coupled diffusively in x with strength c."""
    x1, y1, z1, x2, y2, z2, c = sp.symbols("x1 y1 z1 x2 y2 z2 c")
    s1, s2 = sp.symbols("sigma1 sigma2")

    def f(x, y, z, xo, s):
        return [s * (y - x) + c * (xo - x), x * (RHO - z) - y, x * y - sp.Rational(8, 3) * z]

    rhs = f(x1, y1, z1, x2, s1) + f(x2, y2, z2, x1, s2)
    return build_system([x1, y1, z1, x2, y2, z2], rhs, {c: 0.0, s1: SIGMA, s2: SIGMA})


GROUPS = [["x1", "x2"], ["y1", "y2"], ["z1", "z2"]]


def test_transverse_exponents_of_coupled_lorenz(coupled_lorenz):
    kw = dict(groups=GROUPS, t_transient=10.0, t_end=510.0, x0=[1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    weak = transverse_exponents(coupled_lorenz, np.array([0.0, SIGMA, SIGMA]), **kw)
    # uncoupled: the transverse dynamics is a Lorenz system's own tangent dynamics
    np.testing.assert_allclose(weak.exponents, [0.906, 0.0, -14.57], atol=0.05)
    np.testing.assert_allclose(weak.tangential.exponents, [0.906, 0.0, -14.57], atol=0.05)
    assert sync_stability(weak)[0] != "stable"
    strong = transverse_exponents(coupled_lorenz, np.array([5.0, SIGMA, SIGMA]), **kw)
    assert np.all(strong.exponents < -0.1) and sync_stability(strong)[0] == "stable"
    # the transverse trace is that of Lorenz minus 2c; the motion stays exactly synchronised
    assert abs(strong.sum + (SIGMA + 1 + BETA + 2 * 5.0)) < 1e-6
    x = strong.x_final
    assert np.array_equal(x[:3], x[3:])


def test_transverse_needs_identical_subsystems(coupled_lorenz):
    with pytest.raises(ParameterError, match="not identical"):
        transverse_exponents(coupled_lorenz, np.array([1.0, SIGMA, 11.0]), groups=GROUPS, t_transient=0.0, t_end=1.0)
    with pytest.raises(StateError, match="no synchronisation groups"):
        transverse_exponents(coupled_lorenz, np.array([1.0, SIGMA, SIGMA]), t_transient=0.0, t_end=1.0)
    with pytest.raises(StateError, match="unknown state"):
        transverse_exponents(coupled_lorenz, np.array([1.0, SIGMA, SIGMA]), groups=[["x1", "w"]],
                             t_transient=0.0, t_end=1.0)


def test_bad_input(lorenz):
    p = np.array([SIGMA, RHO, BETA])
    with pytest.raises(ParameterError, match=r"n=4 exponents requested; allowed: 1 <= n <= 3"):
        lyapunov_spectrum(lorenz, p, n=4, t_transient=0.0, t_end=1.0)
    with pytest.raises(ParameterError, match="t_transient=20"):
        lyapunov_spectrum(lorenz, p, t_transient=20.0, t_end=10.0)
    with pytest.raises(ParameterError, match="renorm_every"):
        lyapunov_spectrum(lorenz, p, t_transient=0.0, t_end=1.0, renorm_every=0.0)
    with pytest.raises(StateError, match="x0"):
        lyapunov_spectrum(lorenz, p, t_transient=0.0, t_end=1.0, x0=[1.0, 2.0])


def test_cli_lyapunov_json_paper_model(capsys):
    assert main(["lyapunov", "--V0", "0.05", "--k", "0.1", "--n", "16", "--t-transient", "5",
                 "--t-end", "25", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["exponents"]) == 16 and len(out["transverse_exponents"]) == 8
    assert {"kaplan_yorke", "regime", "synchronisation_stable"} <= set(out)
    assert out["synchronisation"] in ("stable", "unstable", "undecided")
    assert main(["lyapunov", "--n", "17", "--t-end", "5", "--json"]) == 2


def test_conserved_quantities_are_discounted_in_the_classification():
    """An undamped pendulum's libration: two zero exponents, one of them the energy's."""
    import sympy as sp

    from stickslip.system import System

    th, om, w = sp.symbols("theta omega w")
    pend = build_system([th, om], [om, -w**2 * sp.sin(th)], {w: 1.0})
    r = lyapunov_spectrum(pend, np.array([1.0]), t_transient=10.0, t_end=20010.0, h=0.05, x0=[1.0, 0.0], renorm_every=5.0)
    assert np.all(np.abs(r.exponents) < 1e-3)  # neutral shear: ~ ln(t)/t
    assert r.regime == "quasi-periodic"
    assert classify(r.exponents, stderr=r.stderr, conserved=1) == "periodic"
    again = lyapunov_spectrum(pend, np.array([1.0]), t_transient=10.0, t_end=20010.0, h=0.05, x0=[1.0, 0.0], renorm_every=5.0, conserved=1)
    assert again.regime == "periodic"
