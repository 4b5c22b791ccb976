"""Synchronisation of more than two identical subsystems: groups of one state per subsystem, the
orbit average as projection on the synchronous manifold, transverse exponents (known answers)."""
from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.errors import ModelError, ParameterError, StateError
from stickslip.params import Parameters
from stickslip.lyapunov import largest_exponents_batch, transverse_exponents
from stickslip.symmetry import (check_groups, group_order, is_equivariant, orbit_average, orbit_deviation,
                                swap_permutation, symmetry_bases, sync_error)


def _chain(end_damping: float = 0.0):
    """Three Duffing oscillators in a chain, coupled through x and v (symmetric couplings);
    ``end_damping`` adds damping to the last one only (no longer identical)."""
    x, v = sp.symbols("x1:4", real=True), sp.symbols("v1:4", real=True)
    w2, c, k, g = sp.symbols("w2 c k g", real=True)
    nb = {0: [1], 1: [0, 2], 2: [1]}
    acc = [-w2 * x[j] - c * v[j] - x[j] ** 3 + sum(k * (v[m] - v[j]) + g * (x[m] - x[j]) for m in nb[j])
           - (end_damping * v[j] if j == 2 else 0) for j in range(3)]
    return list(x) + list(v), list(v) + acc, {w2: W2, c: C, k: K, g: G}


GROUPS = [("x1", "x2", "x3"), ("v1", "v2", "v3")]
W2, C, K, G = 0.2, 1.2, 1.0, 0.05  # overdamped modes: real, well separated eigenvalues


@pytest.fixture(scope="module")
def chain():
    states, rhs, params = _chain()
    return build_system(states, rhs, params, "chain of three Duffing oscillators", groups=GROUPS)


def _mode_roots(lam: float) -> list[float]:
    """Roots of s^2 + (c + k lam) s + (w2 + g lam): the chain's Laplacian mode lam (0, 1, 3)."""
    return sorted(np.roots([1.0, C + K * lam, W2 + G * lam]).real.tolist(), reverse=True)


def test_transverse_exponents_of_three_subsystems_are_the_transverse_eigenvalues(chain):
    """At the stable synchronous equilibrium x = 0 the transverse (tangential) exponents are the
    real parts of the eigenvalues of the Jacobian restricted to the transverse (in-phase)
    subspace, computed independently with numpy.linalg.eigvals and in closed form (the chain's
    Laplacian modes 1 and 3 transverse, 0 in-phase)."""
    p = chain.check_parameters(None)
    J = chain.jacobian(np.zeros(6), p)
    Bs, Ba = symmetry_bases(chain.state_names, GROUPS)
    expected_t = np.sort(np.linalg.eigvals(Ba.T @ J @ Ba).real)[::-1]
    expected_s = np.sort(np.linalg.eigvals(Bs.T @ J @ Bs).real)[::-1]
    np.testing.assert_allclose(expected_t, sorted(_mode_roots(1) + _mode_roots(3), reverse=True), atol=1e-12)
    np.testing.assert_allclose(expected_s, _mode_roots(0), atol=1e-12)
    res = transverse_exponents(chain, p, t_transient=0.0, t_end=1000.0, h=0.05, renorm_every=1.0, quiet=True)
    assert len(res.exponents) == 4
    np.testing.assert_allclose(res.exponents, expected_t, atol=5e-3)
    np.testing.assert_allclose(res.tangential.exponents, expected_s, atol=5e-3)
    assert sync_error(chain.state_names, GROUPS, res.x_final[None, :])[0] == 0.0


def test_projection_keeps_the_motion_on_the_manifold(chain):
    """From an off-manifold start the run is projected (orbit average) and stays synchronous."""
    p = chain.check_parameters(None)
    x0 = np.array([0.3, 0.1, -0.2, 0.0, 0.05, 0.1])
    res = transverse_exponents(chain, p, t_transient=5.0, t_end=20.0, h=0.05, x0=x0, quiet=True)
    assert sync_error(chain.state_names, GROUPS, res.x_final[None, :])[0] == 0.0
    assert np.max(np.abs(res.x_final)) > 0  # not trivially at rest at the origin


def test_an_asymmetric_chain_is_refused_symbolically():
    states, rhs, params = _chain(end_damping=0.1)
    with pytest.raises(ModelError, match="not identical"):
        build_system(states, rhs, params, groups=GROUPS)


def test_is_equivariant_checks_the_manifold_and_its_transverse_subspace(chain):
    p = chain.check_parameters(None)
    assert is_equivariant(chain, p)
    assert is_equivariant(chain, p, groups=[("x1", "x3", "x2"), ("v3", "v1", "v2")])  # the same manifold
    assert not is_equivariant(chain, p, groups=[("x1", "x2", "v3"), ("v1", "v2", "x3")])  # not invariant


def test_orbit_projections_for_two_members_are_the_swap_formulas():
    """Bit for bit (x + Px)/2 and (x - Px)/2, as the compiled loops project two subsystems."""
    names = ["a1", "b1", "a2", "b2"]
    perm = swap_permutation(names, [["a1", "a2"], ["b1", "b2"]])
    x = np.random.default_rng(1).normal(size=(4, 3))
    assert np.array_equal(orbit_average(x, perm, 2), 0.5 * (x + x[perm]))
    assert np.array_equal(orbit_deviation(x, perm, 2), 0.5 * (x - x[perm]))


def test_three_member_groups():
    names = ["a1", "a2", "a3", "c"]
    groups = [["a1", "a2", "a3"]]
    perm = swap_permutation(names, groups)
    assert perm.tolist() == [1, 2, 0, 3] and group_order(names, groups) == 3
    x = np.array([1.0, 2.0, 6.0, 5.0])
    np.testing.assert_allclose(orbit_average(x, perm, 3), [3.0, 3.0, 3.0, 5.0])
    r = orbit_average(np.random.default_rng(2).normal(size=(4, 50)), perm, 3)
    assert np.array_equal(r[0], r[1]) and np.array_equal(r[0], r[2])  # exactly synchronous
    np.testing.assert_allclose(orbit_deviation(x, perm, 3), [-2.0, -1.0, 3.0, 0.0])
    Bs, Ba = symmetry_bases(names, groups)
    np.testing.assert_allclose(np.hstack([Bs, Ba]).T @ np.hstack([Bs, Ba]), np.eye(4), atol=1e-15)
    np.testing.assert_allclose(Ba.sum(axis=0), 0.0, atol=1e-15)
    assert sync_error(names, groups, x[None, :])[0] == pytest.approx(np.sqrt(1.0 + 25.0))
    with pytest.raises(StateError, match="the same number"):
        check_groups(names, [["a1", "a2", "a3"], ["c", "a1"]][::-1] + [["a2"]])


def test_batched_transverse_exponents_of_three_subsystems_match_the_single_run(chain):
    """Members of more than two subsystems run the same loop one by one: bit-identical exponents."""
    p = chain.check_parameters(None)
    kw = dict(t_transient=1.0, t_end=200.0, h=0.05, renorm_every=1.0, quiet=True)
    one = transverse_exponents(chain, p, n=2, **kw)
    batch = largest_exponents_batch(chain, [p, p], n=2, transverse=2, **kw)
    for res in batch:
        assert np.array_equal(res.exponents, one.exponents)
        assert np.array_equal(res.tangential.exponents, one.tangential.exponents)
    with pytest.raises(ParameterError, match="record_every=10 needs the compiled lanes kernel .* at most two"):
        largest_exponents_batch(chain, [p, p], n=2, transverse=2, record_every=10, **kw)


def test_groups_whose_transverse_directions_leak_into_an_ungrouped_state_are_refused_and_ungrouped_states_kept():
    """Found in review: x_i' = -x_i + z, z' = x1 - x2 - z keeps x1 = x2 = x3 invariant, but the
    transverse direction x1 - x2 drives the ungrouped z (B_s^T J B_a != 0): derive accepted it
    while ``is_equivariant`` refused it at run time.  And the projection leaves z's bits alone."""
    x1, x2, x3, z, a = sp.symbols("x1 x2 x3 z a")
    with pytest.raises(ModelError, match="does not keep its transverse subspace"):
        build_system([x1, x2, x3, z], [-x1 + z, -x2 + z, -x3 + z, x1 - x2 - a * z], {a: 1.0},
                     groups=[["x1", "x2", "x3"]])
    v = orbit_average(np.array([0.1, 0.2, 0.3, 0.7]), np.array([1, 2, 0, 3]), 3)
    assert v[3] == 0.7 and v[0] == v[1] == v[2]


def test_the_compiled_benettin_loops_refuse_a_permutation_that_is_not_a_swap(system):
    """They project with (x + P x) / 2, right only for a swap; the cycle of three subsystems would
    have been accepted silently (found in review)."""
    n = system.n_states
    x, Q, p = np.zeros(n), np.eye(n), system.check_parameters(Parameters.paper(V0=0.05, k=0.1))
    cycle = np.roll(np.arange(n), 1).astype(np.int64)
    with pytest.raises(ValueError, match="perm must be a swap"):
        system.tangent_qr_steps(x, Q, p, 1e-3, 10, 10, np.array([10], np.int64), 0, n, cycle, (24.0, 8.0), np.zeros(n))
