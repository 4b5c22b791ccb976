"""The stiffness monitor (stickslip.stiffness) against brute force: every sample's Jacobian from
single System.jacobian calls, eigen-decomposed in full, and RK4's stability polynomial scanned."""
from __future__ import annotations

import numpy as np
import pytest

import stickslip as ss
from stickslip.errors import ParameterError
from stickslip.stiffness import RK4_SAFE_RADIUS, jacobian_entries, rk4_growth, step_adequacy


def jacobians(system, p, X):
    """Dense Jacobians (k, n, n) from the monitor's mapped non-zeros."""
    vals, rows, cols = jacobian_entries(system, p, X)
    J = np.zeros((len(X), system.n_states, system.n_states))
    J[:, rows, cols] = vals
    return J


@pytest.fixture(scope="module")
def paper():
    return ss.System.load()


def test_safe_radius_lies_inside_the_rk4_stability_region():
    """A polar scan of the closed left half-plane: abs(R(z)) <= 1 for every abs(z) <= RK4_SAFE_RADIUS,
    and the boundary comes within 2% of it (the constant is not needlessly small)."""
    theta = np.linspace(np.pi / 2, 3 * np.pi / 2, 721)
    r = np.linspace(0, RK4_SAFE_RADIUS, 400)
    z = r[:, None] * np.exp(1j * theta[None, :])
    assert rk4_growth(z).max() <= 1 + 1e-12
    assert rk4_growth(1.02 * RK4_SAFE_RADIUS * np.exp(1j * theta)).max() > 1


@pytest.mark.parametrize("V0", [0.002, 0.075])
def test_monitor_equals_brute_force_over_every_sample(paper, V0):
    """max h|lambda|, its time and max |R(h lambda)| equal a full eigen-decomposition of every
    sample's Jacobian (one System.jacobian call each); the monitor decomposes fewer."""
    params = ss.Parameters.paper(V0=V0, k=0.1)
    tr = ss.simulate(paper, params, t_end=300.0, record_every=100, quiet=True)
    h, p = 1e-3, paper.check_parameters(params)
    J = np.array([paper.jacobian(x, p) for x in tr.x])
    assert np.array_equal(jacobians(paper, p, tr.x), J)
    ev = np.linalg.eigvals(J)
    rad = np.abs(ev).max(axis=1)
    st = step_adequacy(paper, params, tr.x, h, t=tr.t, max_samples=len(tr.x))
    assert st["max_h_lambda"] == pytest.approx(h * rad.max(), rel=1e-12)
    assert st["at_tau"] == pytest.approx(tr.t[np.argmax(rad)])
    assert st["samples"] == len(tr.x) and st["decomposed"] < len(tr.x)
    grow = np.where(ev.real < 0, rk4_growth(h * ev), 0.0).max()
    assert grow <= 1 and st["max_growth"] <= 1


def test_monitor_decomposes_every_sample_that_could_grow(paper):
    """At h = 4e-3 the stuck masses give h|lambda| > 2.785: the flagged run's max |R| equals the brute
    force one (> 1), because every sample beyond RK4_SAFE_RADIUS is decomposed."""
    params = ss.Parameters.paper(V0=0.002, k=0.1)
    tr = ss.simulate(paper, params, t_end=200.0, record_every=100, quiet=True)
    h, p = 4e-3, paper.check_parameters(params)
    ev = np.linalg.eigvals(jacobians(paper, p, tr.x))
    with pytest.warns(ss.stiffness.StepSizeWarning):
        st = step_adequacy(paper, params, tr.x, h, t=tr.t, max_samples=len(tr.x))
    grow = np.where(ev.real < 0, rk4_growth(h * ev), 0.0).max()
    assert grow > 1 and st["max_growth"] == pytest.approx(grow, rel=1e-12) and not st["inside"]


def test_a_record_at_rest_is_decomposed_once_and_a_non_finite_one_is_refused(paper):
    """Identical samples (a motion at rest) need one eigen-decomposition, with the brute-force
    radius; a NaN sample is a ParameterError naming it, not a silently skipped sample."""
    params = ss.Parameters.paper(V0=0.05, k=0.1)
    x = np.repeat(ss.simulate(paper, params, t_end=1.0, quiet=True).x[-1:], 500, axis=0)
    st = step_adequacy(paper, params, x, 1e-3)
    rad = np.abs(np.linalg.eigvals(paper.jacobian(x[0], paper.check_parameters(params)))).max()
    assert st["decomposed"] == 1 and st["max_h_lambda"] == pytest.approx(1e-3 * rad, rel=1e-12)
    x[7, 3] = np.nan
    with pytest.raises(ParameterError, match="sample 7 of x is not finite"):
        step_adequacy(paper, params, x, 1e-3)
