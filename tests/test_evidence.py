"""Acceptance tests of the honest labels (issue 12) on small systems whose answer is known in closed
form: a Hopf normal form approached slowly, a spiral source, a stiff linear decay, a torus of two
incommensurate oscillators and a commensurate (1:2) periodic motion."""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.evidence import label_motion
from stickslip.regimes import decide
from stickslip.runs import simulate
from stickslip.stiffness import RK4_REAL_BOUND, StepSizeWarning, rk4_growth


@pytest.fixture(scope="module")
def hopf():
    """x' = mu x - w y - x r^2, y' = w x + mu y - y r^2: limit cycle r = sqrt(mu), radial rate -2 mu."""
    x, y, mu, w = sp.symbols("x y mu w")
    r2 = x**2 + y**2
    return build_system([x, y], [mu * x - w * y - x * r2, w * x + mu * y - y * r2], {mu: 0.02, w: 1.0},
                        "Hopf normal form")


@pytest.fixture(scope="module")
def modes():
    """Two uncoupled oscillators (frequencies w1, w2) seen in the rotated coordinates u = x1 + x2,
    v = x1 - x2, so that one state (u) carries both frequencies."""
    u, v, du, dv, w1, w2 = sp.symbols("u v du dv w1 w2")
    a, b = (w1**2 + w2**2) / 2, (w1**2 - w2**2) / 2
    return build_system([u, v, du, dv], [du, dv, -(a * u + b * v), -(b * u + a * v)], {w1: 1.0, w2: math.sqrt(2)},
                        "two uncoupled oscillators, rotated")


def test_slow_approach_to_a_limit_cycle_is_transient_or_periodic_not_quasi_periodic(hopf):
    """Checked against the linearisation of r' = mu r - r^3 at r = sqrt(mu): rate -2 mu."""
    mu = 0.02
    m = label_motion(hopf, {"mu": mu}, x0=[1.5 * math.sqrt(mu), 0.0], t_transient=20.0, t_end=150.0, h=0.01,
                     section=("y", 0.0, -1, "x"), budget=0.0)
    assert m.label.regime == "transient" and m.label.attractor == "periodic", m.label
    assert m.evidence["section"]["trend"]["rate"] == pytest.approx(-2 * mu, rel=0.15)
    longer = label_motion(hopf, {"mu": mu}, x0=[1.5 * math.sqrt(mu), 0.0], t_transient=20.0, t_end=150.0, h=0.01,
                          section=("y", 0.0, -1, "x"), budget=2000.0)
    assert longer.label.regime in ("transient", "periodic") and longer.label.regime != "quasi-periodic"
    assert len(longer.windows) > 1 and longer.span[1] > 150.0  # the window was extended


def test_unstable_equilibrium_started_nearby_is_escaping_at_its_eigenvalue_rate(hopf):
    """Checked against the eigenvalue mu +- i w of the origin (the cubic terms are ~1e-12 there)."""
    mu = 0.02
    m = label_motion(hopf, {"mu": mu}, x0=[1e-6, 0.0], t_transient=0.0, t_end=200.0, h=0.01,
                     section=("y", 0.0, -1, "x"), budget=0.0)
    assert m.label.regime == "escaping", m.label
    assert m.evidence["distance"]["rate"] == pytest.approx(mu, rel=0.05)
    assert "matching" in m.label.text and m.evidence["equilibrium"]["max_real"] == pytest.approx(mu, rel=1e-6)


def test_rk4_outside_its_stability_region_is_flagged():
    """Checked against RK4's stability polynomial: x' = -lam x at h lam = 5 > 2.785 grows by |R(-5)| per step."""
    x, lam = sp.symbols("x lam")
    system = build_system([x], [-lam * x], {lam: 1000.0}, "linear decay")
    assert abs(rk4_growth(-RK4_REAL_BOUND) - 1) < 1e-3 and rk4_growth(-5.0) > 1
    with pytest.warns(StepSizeWarning):
        bad = simulate(system, None, t_end=0.05, h=0.005, x0=[1.0], record_every=1, quiet=True)
    st = bad.meta["stiffness"]
    assert st["max_h_lambda"] == pytest.approx(5.0) and not st["inside"] and st["max_growth"] > 1
    assert abs(bad.x[-1, 0]) > 1  # the numerical solution grows where the exact one decays
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        good = simulate(system, None, t_end=0.05, h=0.001, x0=[1.0], record_every=1, quiet=True)
    assert good.meta["stiffness"]["inside"]
    ev = {"amplitude": 1.0, "finite": True, "stiffness": st, "section": {"crossings": 0}}
    assert decide(ev).flagged and not decide(dict(ev, stiffness=good.meta["stiffness"])).flagged


def test_a_torus_is_quasi_periodic_and_a_period_2_orbit_is_not(modes):
    """Checked against the frequencies of the two modes: sqrt(2) is irrational (a torus), 2 is not
    (a closed orbit, crossing the section twice per period)."""
    x0 = [1.0, 0.3, 0.0, 0.0]
    torus = label_motion(modes, None, x0=x0, t_transient=0.0, t_end=3000.0, h=0.01, section=("dv", 0.0, -1, "u"),
                         budget=0.0)
    assert torus.label.regime == "quasi-periodic", torus.label
    f1, f2 = sorted(torus.evidence["spectrum"]["pair"])
    assert f1 == pytest.approx(1 / (2 * np.pi), abs=0.01) and f2 == pytest.approx(math.sqrt(2) / (2 * np.pi), abs=0.01)
    closed = label_motion(modes, {"w2": 2.0}, x0=x0, t_transient=0.0, t_end=3000.0, h=0.01,
                          section=("dv", 0.0, -1, "u"), budget=0.0)
    assert closed.label.regime == "periodic" and closed.label.regime != "quasi-periodic", closed.label
    assert closed.evidence["section"]["period"] >= 2
    assert closed.evidence["spectrum"]["structure"] == "one frequency"
