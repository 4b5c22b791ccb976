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
from stickslip.lyapunov import lyapunov_spectrum, transverse_exponents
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
    """tol = 0.01: the zero exponent's resolution on Lorenz's time scale (lambda1 ~ 0.9)."""
    return lyapunov_spectrum(lorenz, np.array([SIGMA, RHO, BETA]), t_transient=10.0, t_end=1010.0, x0=[1.0, 1.0, 1.0],
                             tol=0.01)


def test_lorenz_spectrum(lorenz_spectrum):
    np.testing.assert_allclose(lorenz_spectrum.exponents, [0.906, 0.0, -14.57], atol=0.02)
    assert lorenz_spectrum.regime == "chaotic"
    assert classify(lorenz_spectrum.exponents, stderr=lorenz_spectrum.stderr) == "undecided"  # not within ±1e-3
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
    short = lyapunov_spectrum(vdp, np.array([1.0]), t_transient=100.0, t_end=1100.0, x0=[2.0, 0.0])
    assert short.regime == "undecided"  # the zero exponent +- 4 stderr is not inside +-1e-3 over 1000
    r = lyapunov_spectrum(vdp, np.array([1.0]), t_transient=100.0, t_end=4100.0, x0=[2.0, 0.0])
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


    th, om, w = sp.symbols("theta omega w")
    pend = build_system([th, om], [om, -w**2 * sp.sin(th)], {w: 1.0})
    r = lyapunov_spectrum(pend, np.array([1.0]), t_transient=10.0, t_end=20010.0, h=0.05, x0=[1.0, 0.0], renorm_every=5.0)
    assert np.all(np.abs(r.exponents) < 1e-3)  # neutral shear: ~ ln(t)/t
    assert r.regime.startswith("undecided")  # two zeros: exponents alone cannot say torus or orbit
    # tol 2e-3: the shear's ln(t)/t bias (3.9e-4 +- 2.6e-4 here) is not inside +-1e-3 at 4 standard errors
    assert classify(r.exponents, tol=2e-3, stderr=r.stderr, conserved=1) == "periodic"
    again = lyapunov_spectrum(pend, np.array([1.0]), t_transient=10.0, t_end=20010.0, h=0.05, x0=[1.0, 0.0],
                              renorm_every=5.0, conserved=1, tol=2e-3)
    assert again.regime == "periodic"


@pytest.mark.parametrize("transverse", [False, True])
def test_compiled_benettin_loop_matches_casadi_and_numpy_qr(system, transverse):
    """tangent_run_qr (RK4 tangent steps, Gram-Schmidt, manifold projection in C) against CasADi's
    tangent_step with NumPy's QR (the fallback without a compiler), to round-off; the adaptive
    interval shrinks alike in both."""
    from stickslip.lyapunov import SPREAD_MAX, SPREAD_MIN, _advance_python, _benettin
    from stickslip.symmetry import swap_permutation, symmetry_bases

    vm = System(system.folder, compile=False)
    p = system.check_parameters({"V0": 0.002})
    x0 = np.zeros(16)
    x0[system.index("dX_I2")] = x0[system.index("dX_II2")] = 1e-3
    system.run_steps(x0, p, 1e-3, 20_000, 10**9, 1, None)  # into stick-slip: log|R_ii| spread ~16 per 100 steps
    perm = np.asarray(swap_permutation(system.state_names, system.groups)) if transverse else None
    split = 8 if transverse else 16
    Q0 = np.hstack(symmetry_bases(system.state_names, system.groups)[::-1]) if transverse else np.eye(16)
    runs = []
    for sysm, compiled in ((system, True), (vm, False)):
        assert sysm.compiled is compiled
        x, Q = x0.copy(), Q0.copy()
        logs, _, _, bs, _ = _benettin(sysm, p, x, Q, 1e-3, 600, 100, split, 16, perm=perm, blocks=3, quiet=True)
        mk, wide = np.array([400]), np.zeros(16)  # 400 steps: spread > SPREAD_MAX, the interval halves
        status = sysm.tangent_qr_steps(x.copy(), Q.copy(), p, 1e-3, 400, 400, mk, split, 16,
                                       None if perm is None else perm.astype(np.int64), (SPREAD_MAX, SPREAD_MIN), wide)
        if status is None:
            status = _advance_python(sysm, p, x.copy(), Q.copy(), 1e-3, 400, 400, mk, split, 16, perm, wide)
        assert status == 0
        runs.append((x, Q, logs, bs, int(mk[0])))
    (x1, Q1, l1, b1, mk1), (x2, Q2, l2, b2, mk2) = runs
    assert np.abs(x1 - x2).max() <= 1e-13 * max(1.0, np.abs(x2).max())
    np.testing.assert_allclose(Q1, Q2, atol=1e-9)
    np.testing.assert_allclose(l1, l2, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(b1, b2, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(Q1.T @ Q1, np.eye(16), atol=1e-13)
    assert mk1 == mk2 < 400


def test_the_compiled_loop_advances_only_the_columns_in_use():
    """ncol = 2 against ncol = 16 from the same start (fixed interval: spread limits out of reach):
    the two leading columns and their log-norm sums are bit-identical, the unused columns of the
    2-column run are untouched."""
    from stickslip.system import System

    system = System.load()
    if not system.compiled:
        pytest.skip("no compiler: the Python loop advances what it is given")
    p = system.check_parameters({"V0": 0.002, "k": 0.1})
    x0 = np.zeros(16)
    x0[system.index("dX_I2")] = 1e-3
    runs = {}
    for ncol in (2, 16):
        x, Q, logs = x0.copy(), np.eye(16), np.zeros(ncol)
        status = system.tangent_qr_steps(x, Q, p, 1e-3, 20_000, 100, np.array([100], np.int64), ncol, ncol,
                                         None, (1e300, 0.0), logs)
        assert status == 0
        runs[ncol] = (x, Q, logs)
    assert np.array_equal(runs[2][0], runs[16][0]) and np.array_equal(runs[2][2], runs[16][2][:2])
    assert np.array_equal(runs[2][1][:, :2], runs[16][1][:, :2]) and np.array_equal(runs[2][1][:, 2:], np.eye(16)[:, 2:])
