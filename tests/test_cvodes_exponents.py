"""Lyapunov exponents by CVODES and its forward sensitivities (``cvodes_exponents``): a published
spectrum, the RK4 Benettin run as a second integrator, the recorded states against a plain CVODES
run, the decision of a start by CVODES alone, bad input."""
from __future__ import annotations

import json

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.cli import main
from stickslip.errors import ParameterError, StateError
from stickslip.lyapunov import cvodes_exponents, lyapunov_spectrum
from stickslip.motion import decide_starts
from stickslip.runs import simulate

#: Sprott, Chaos and Time-Series Analysis (2003), Table A.1: Lorenz at sigma 10, r 28, b 8/3
LORENZ = (0.9056, 0.0, -14.5723)


@pytest.fixture(scope="module")
def lorenz():
    x, y, z = sp.symbols("x y z")
    s, r, b = sp.symbols("sigma r b")
    return build_system([x, y, z], [s * (y - x), x * (r - z) - y, x * y - b * z],
                        {s: 10.0, r: 28.0, b: sp.Rational(8, 3)}, "Lorenz")


@pytest.fixture(scope="module")
def spectrum(lorenz):
    return cvodes_exponents(lorenz, None, 3, t_transient=10.0, t_end=510.0, x0=[1.0, 1.0, 1.0], renorm_every=1.0,
                            rtol=1e-7, atol=1e-9, tol=0.01)


def test_lorenz_spectrum_by_cvodes_is_the_published_one(spectrum):
    """The full spectrum within 4 block errors (and 0.01) of Sprott's table over 500 tau; its sum
    is the constant trace -(sigma + 1 + b)."""
    assert np.all(np.abs(spectrum.exponents - LORENZ) <= 4 * spectrum.stderr + 0.01), spectrum
    assert spectrum.sum == pytest.approx(-(10.0 + 1.0 + 8.0 / 3.0), abs=1e-3)
    assert spectrum.exponents[0] > 4 * spectrum.stderr[0]
    assert spectrum.t_transient == 10.0 and spectrum.t_end == pytest.approx(510.0)


def test_cvodes_and_rk4_exponents_agree_within_their_errors(lorenz, spectrum):
    """A second integrator: the compiled RK4 Benettin run (h = 1e-3) over the same span, the
    difference of every exponent within 4 combined block errors (and 0.03)."""
    rk4 = lyapunov_spectrum(lorenz, None, 3, t_transient=10.0, t_end=510.0, x0=[1.0, 1.0, 1.0], tol=0.01)
    bound = 4 * np.hypot(rk4.stderr, spectrum.stderr) + 0.03
    assert np.all(np.abs(rk4.exponents - spectrum.exponents) <= bound), (rk4, spectrum)


def test_recorded_states_are_cvodes_states_and_the_run_goes_on(lorenz):
    """The states recorded on the RK4 grid match a plain CVODES run to the tolerance while chaos has
    not amplified the difference (tau < 2); going on from ``x_final`` with ``Q_final`` continues the
    same run: its exponents over [0, 20] + [20, 40] pool to those of [0, 40] within errors."""
    r = cvodes_exponents(lorenz, None, 2, t_end=2.0, x0=[1.0, 1.0, 1.0], renorm_every=0.5, record_every=10, h=0.01)
    plain = simulate(lorenz, None, t_end=2.0, h=0.01, x0=[1.0, 1.0, 1.0], record_every=10, method="cvodes")
    np.testing.assert_array_equal(r.trajectory.t, plain.t)
    assert np.abs(r.trajectory.x - plain.x).max() < 1e-5 * (1 + np.abs(plain.x).max())  # restarts differ
    np.testing.assert_array_equal(r.trajectory.x[-1], r.x_final)
    a = cvodes_exponents(lorenz, None, 2, t_end=20.0, x0=[1.0, 1.0, 1.0], renorm_every=0.5)
    b = cvodes_exponents(lorenz, None, 2, t_end=20.0, x0=a.x_final, Q0=a.Q_final, renorm_every=0.5)
    whole = cvodes_exponents(lorenz, None, 2, t_end=40.0, x0=[1.0, 1.0, 1.0], renorm_every=0.5)
    assert (a.exponents[0] + b.exponents[0]) / 2 == pytest.approx(whole.exponents[0], abs=0.05)


def test_a_start_decided_by_cvodes_alone_gets_cvodes_exponents(lorenz):
    """decide_starts(method="cvodes") runs its own tangent columns: Lorenz at r = 28 is chaotic
    by CVODES, with lambda1 within 4 standard errors (and 0.05) of Sprott's value (tol 0.05: one
    member resolves the zero exponent to that within 700 tau; lambda1 is 18 times it)."""
    _, (m,), stopped = decide_starts(lorenz, None, [[1.0, 1.0, 1.0]], pooled=True, budget=700.0, window=100.0,
                                     h=0.005, section=("z", 27.0, -1, "x"), tol=0.05, method="cvodes")
    assert m.label.regime == "chaotic", (m.label, stopped)
    lam, se, span = m.estimate("exponents")
    assert span >= 100.0
    assert lam[0] == pytest.approx(LORENZ[0], abs=4 * se[0] + 0.05)


@pytest.mark.parametrize("kw, match", [({"n": 0}, "n=0"), ({"n": 4}, "n=4"), ({"rtol": -1.0}, "rtol"),
                                       ({"Q0": np.eye(3)}, "Q0 has shape"), ({"renorm_every": 0.0}, "renorm_every"),
                                       ({"t_transient": 20.0}, "t_transient")])
def test_bad_input_is_named(lorenz, kw, match):
    args = dict(n=2, t_end=10.0, x0=[1.0, 1.0, 1.0]) | kw
    with pytest.raises((ParameterError, StateError), match=match):
        cvodes_exponents(lorenz, None, **args)


def test_cli_lyapunov_by_cvodes_agrees_with_rk4(capsys):
    """``stickslip lyapunov --method cvodes`` on the paper model (V0 = 0.002, k = 1, perturbed, 300 tau):
    the three largest exponents within 4 combined block errors (and 0.01) of the RK4 run's; no
    transverse exponents (RK4's only), said so."""
    args = ["lyapunov", "--V0", "0.002", "--k", "1", "--n", "3", "--t-transient", "0", "--t-end", "300",
            "--x0", "X_II1=1e-6", "--json"]
    assert main(args + ["--method", "cvodes"]) == 0
    cv = json.loads(capsys.readouterr().out)
    assert main(args + ["--no-transverse"]) == 0
    rk = json.loads(capsys.readouterr().out)
    assert cv["method"] == "cvodes" and rk["method"] == "rk4" and cv["transverse_exponents"] is None
    assert "RK4's only" in cv["note"]
    gap = np.abs(np.array(cv["exponents"]) - rk["exponents"])
    assert np.all(gap <= 4 * np.hypot(cv["stderr"], rk["stderr"]) + 0.01), (cv["exponents"], rk["exponents"])


def test_the_full_spectrum_by_cvodes_resolves_the_contracted_directions(system):
    """All 16 exponents over the paper model's first 4 tau (V0 = 0.002, k = 0.1), against the RK4
    Benettin run of the same tangent flow: the stuck masses' directions contract at ~-171 and -174
    per tau, below what CVODES's atol resolves over a 0.4 tau interval, so the intervals are split;
    every exponent agrees to 1e-3 relative (and 1e-6)."""
    p = {"V0": 0.002, "k": 0.1}
    cv = lyapunov_spectrum(system, p, t_transient=0.0, t_end=4.0, method="cvodes")
    rk = lyapunov_spectrum(system, p, t_transient=0.0, t_end=4.0)
    assert rk.exponents[-1] < -150
    np.testing.assert_allclose(cv.exponents, rk.exponents, rtol=1e-3, atol=1e-6)
