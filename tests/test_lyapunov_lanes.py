"""The Benettin loop in SIMD lanes (``tangent_run_qr_lanes``, ``largest_exponents_batch``) against
the scalar compiled loop and the unbatched functions; padding, lane independence, the fallback
without a compiler, bad input."""
from __future__ import annotations

import numpy as np
import pytest

from stickslip.errors import ParameterError, SimulationError, StateError
from stickslip.lyapunov import (SPREAD_MAX, SPREAD_MIN, largest_exponents_batch, lyapunov_spectrum,
                                transverse_exponents)
from stickslip.runs import simulate
from stickslip.symmetry import swap_permutation, symmetry_bases
from stickslip.system import System

V0S = (0.002, 0.01, 0.02, 0.03, 0.045, 0.06, 0.07, 0.08)


@pytest.fixture(scope="module")
def stick_slip_states(system):
    """Eight states in stick-slip (tau = 20 from a symmetric kick), parameters V0S, k = 0.1."""
    if not system.batched:
        pytest.skip("no compiler: no lanes kernel")
    W = system.lanes
    P = np.ascontiguousarray(np.stack([system.check_parameters({"V0": v, "k": 0.1}) for v in V0S[:W]], axis=1))
    x0 = np.zeros(system.n_states)
    x0[system.index("dX_I2")] = x0[system.index("dX_II2")] = 1e-3
    X = np.ascontiguousarray(np.repeat(x0[:, None], W, axis=1))
    assert system.run_lanes(X, P, 1e-3, 20_000, 10**9, 1, None, 0, np.zeros(W, dtype=np.int64)) == 0
    return X, P


def test_lanes_kernel_matches_the_scalar_loop_member_by_member(system, stick_slip_states):
    """Independent check: the scalar compiled loop ``tangent_run_qr`` (itself held to CasADi's
    tangent_step with NumPy's QR in test_lyapunov.py), run member by member with the same
    columns.  The lanes mix three kinds: transverse (8 antisymmetric + 8 symmetric columns,
    projected), the full spectrum (16 columns) and the 2 largest exponents (2 used columns, the
    others zero and unused).  Over 10^4 steps the log sums agree to 1e-12 relative, the states
    to round-off, and each lane's adaptive interval follows its own columns: m = 400 steps is
    too long for the spread of 16 columns in stick-slip (it shrinks and grows as the scalar
    loop's does), not for 2.  The two most contracted of 16 directions (~ -600/tau) are resolved to a few
    digits only, by design (a spread of e^24 per re-orthonormalisation leaves ~6 digits of
    them; any round-off difference shows there): they agree to 1e-2."""
    X, P = stick_slip_states
    W, N = system.lanes, system.n_states
    perm = np.ascontiguousarray(swap_permutation(system.state_names, system.groups), dtype=np.int64)
    Bs, Ba = symmetry_bases(system.state_names, system.groups)
    kind = np.arange(W) % 3
    Q, used = np.zeros((N, N, W)), np.ones((N, W), dtype=np.int64)
    for b in range(W):
        Q[:, :, b] = np.hstack([Ba, Bs]).T if kind[b] == 0 else np.eye(N)
        if kind[b] == 2:
            Q[2:, :, b], used[2:, b] = 0, 0
    split = np.choose(kind, [8, 16, 2]).astype(np.int64)
    mk, logs, status = np.full(W, 400, dtype=np.int64), np.zeros((N, W)), np.zeros(W, dtype=np.int64)
    Xl, Ql = X.copy(), Q.copy()
    assert system.tangent_qr_lanes(Xl, Ql, P, 1e-3, 10_000, 400, mk, split, used, perm,
                                   (kind == 0).astype(np.int64), (SPREAD_MAX, SPREAD_MIN), logs, status) == 0
    assert not status.any()
    for b in range(W):
        ncol = 2 if kind[b] == 2 else N
        x, Qs = X[:, b].copy(), np.zeros((N, N))
        Qs[:, :ncol] = Q[:ncol, :, b].T
        mks, ls = np.array([400], dtype=np.int64), np.zeros(ncol)
        assert system.tangent_qr_steps(x, Qs, np.ascontiguousarray(P[:, b]), 1e-3, 10_000, 400, mks, int(split[b]),
                                       ncol, perm if kind[b] == 0 else None, (SPREAD_MAX, SPREAD_MIN), ls) == 0
        rel = np.abs(ls - logs[:ncol, b]) / np.abs(ls).max()
        resolved = np.argsort(ls)[2 if ncol == N else 0:]  # not the two most contracted directions
        assert rel[resolved].max() <= 1e-12 and rel.max() <= 1e-2, (b, rel)
        assert np.abs(x - Xl[:, b]).max() <= 1e-13 * max(1.0, np.abs(x).max())
        np.testing.assert_allclose(Ql[resolved, :, b].T, Qs[:, resolved], atol=1e-10)
        assert mks[0] == mk[b]
    assert np.all(mk[kind == 2] == 400) and np.any(mk[kind == 1] < 400)


def _agree(a, b, rtol: float = 1e-9) -> None:
    """Exponent lists (descending) equal to ``rtol``, but for a most contracted direction of
    8 (~ -500/tau, resolved to ~4 digits by design, see above), to 1e-3."""
    np.testing.assert_allclose(a[:7], b[:7], rtol=rtol, atol=1e-12)
    np.testing.assert_allclose(a[7:], b[7:], rtol=1e-3)


def test_batch_members_equal_the_unbatched_functions(system):
    """A partial batch (5 members: 3 padding lanes) with different parameters and both kinds:
    full-spectrum members (n = 2) against :func:`lyapunov_spectrum` (n = 2), transverse members
    (all 8 + 8 columns) against :func:`transverse_exponents`, both unbatched, scalar and written
    independently of the lanes path: the same exponents to round-off, the same kinds and fields.
    (With fewer columns the unbatched functions would sort more columns than the batch carries:
    over a short span the leading column need not be the largest yet.)"""
    params = [{"V0": v, "k": 0.1} for v in V0S[:5]]
    x0 = np.zeros(system.n_states)
    x0[system.index("dX_I2")] = x0[system.index("dX_II2")] = 1e-3
    kw = dict(t_transient=5.0, t_end=25.0, x0=x0, quiet=True)
    kinds = [8, 0, 8, 0, 0]
    perm = swap_permutation(system.state_names, system.groups)
    res = largest_exponents_batch(system, params, n=[8 if k else 2 for k in kinds], transverse=kinds, **kw)
    assert len(res) == 5
    for p, k, r in zip(params, kinds, res):
        if k:
            ref = transverse_exponents(system, p, **kw)
            assert type(r) is type(ref) and r.subspace == "transverse"
            _agree(r.tangential.exponents, ref.tangential.exponents)
            assert np.array_equal(r.x_final, r.x_final[perm])  # kept on the manifold
        else:
            ref = lyapunov_spectrum(system, p, n=2, **kw)
            assert type(r) is type(ref) and r.subspace == "full"
        assert r.exponents.shape == ref.exponents.shape
        _agree(r.exponents, ref.exponents)
        _agree(r.stderr, ref.stderr, rtol=1e-7)
        np.testing.assert_allclose(r.times, ref.times)
        assert (r.regime, r.t_transient, r.t_end, r.blocks) == (ref.regime, ref.t_transient, ref.t_end, ref.blocks)
        np.testing.assert_allclose(r.x_final, ref.x_final, rtol=0, atol=1e-12)


def test_a_member_does_not_depend_on_its_batch_mates(system):
    """Lane independence: a member with one batch-mate (6 padding lanes, 2 columns) and the same
    member among seven others of another kind (3 columns, projected) give bit-identical results:
    a sweep point's exponents do not depend on how its points were batched.  A member alone runs
    the scalar loop: the same to round-off."""
    x0 = {"dX_I2": 1e-3, "dX_II2": 1e-3}
    kw = dict(t_transient=2.0, t_end=12.0, quiet=True)
    pair = largest_exponents_batch(system, [{"V0": 0.03, "k": 0.1}, {"V0": 0.07, "k": 0.2}], n=2, x0=x0, **kw)[0]
    mixed = largest_exponents_batch(system, [{"V0": v, "k": 0.1} for v in V0S], n=2,
                                    transverse=[1, 1, 1, 0, 1, 1, 1, 1], x0=x0, **kw)[3]
    for field in ("exponents", "stderr", "running", "x_final"):
        assert np.array_equal(getattr(mixed, field), getattr(pair, field)), field
    alone = largest_exponents_batch(system, [{"V0": 0.03, "k": 0.1}], n=2, x0=[x0], **kw)[0]  # x0 per member
    np.testing.assert_allclose(alone.exponents, pair.exponents, rtol=1e-10)


def test_without_a_compiler_members_run_one_by_one_with_the_same_results(system):
    """The CasADi-VM fallback (tangent_step + NumPy QR, member by member) against the lanes
    kernel: the same members and columns, to round-off (short span: the VM is slow)."""
    vm = System(system.folder, compile=False)
    assert not vm.batched
    params = [{"V0": 0.02, "k": 0.1}, {"V0": 0.05, "k": 0.2}]
    kw = dict(n=2, transverse=[1, 0], t_transient=0.5, t_end=1.5, x0={"dX_I2": 1e-3, "dX_II2": 1e-3}, quiet=True)
    slow = largest_exponents_batch(vm, params, **kw)
    fast = largest_exponents_batch(system, params, **kw)
    for a, b in zip(slow, fast):
        assert type(a) is type(b)
        np.testing.assert_allclose(a.exponents, b.exponents, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(slow[0].tangential.exponents, fast[0].tangential.exponents, rtol=1e-9, atol=1e-12)


def test_a_diverging_member_is_named(system):
    """A member whose state overflows stops the batch with an error naming that member."""
    x0 = [np.zeros(system.n_states)] * 3
    x0[2] = np.full(system.n_states, 1e150)
    with pytest.raises(SimulationError, match="batch member 2"):
        largest_exponents_batch(system, [{"V0": 0.02}] * 3, n=1, t_transient=0.0, t_end=1.0, x0=x0, quiet=True)


def test_bad_input_names_the_value(system):
    """Bad counts, lengths and spans are ParameterErrors naming the value and what is allowed."""
    ps = [{"V0": 0.02}, {"V0": 0.03}]
    kw = dict(t_transient=0.0, t_end=1.0, quiet=True)
    with pytest.raises(ParameterError, match=r"n\[1\]=17 is invalid"):
        largest_exponents_batch(system, ps, n=[2, 17], **kw)
    with pytest.raises(ParameterError, match="transverse=9, n=2"):
        largest_exponents_batch(system, ps, transverse=9, **kw)
    with pytest.raises(ParameterError, match="transverse has 3 entries for 2 members"):
        largest_exponents_batch(system, ps, transverse=[1, 0, 1], **kw)
    with pytest.raises(StateError, match="x0 has 3 states for 2 members"):
        largest_exponents_batch(system, ps, x0=np.zeros((3, system.n_states)), **kw)
    with pytest.raises(ParameterError, match="member 1: the subsystems are not identical"):
        largest_exponents_batch(system, [{"V0": 0.02}, {"V_I0": 0.02, "V_II0": 0.03}], transverse=1, **kw)
    with pytest.raises(ParameterError, match="t_transient=2"):
        largest_exponents_batch(system, ps, t_transient=2.0, t_end=1.0, quiet=True)
    assert largest_exponents_batch(system, [], **kw) == []
    if system.batched:
        W, N = system.lanes, system.n_states
        with pytest.raises(TypeError, match=r"Q has shape \(3, 16\)"):
            system.tangent_qr_lanes(np.zeros((N, W)), np.zeros((3, N)), np.zeros((system.n_parameters, W)), 1e-3,
                                    1, 1, np.ones(W, np.int64), np.zeros(W, np.int64), np.ones((3, W), np.int64),
                                    None, np.zeros(W, np.int64), (SPREAD_MAX, SPREAD_MIN), np.zeros((3, W)),
                                    np.zeros(W, np.int64))


def test_a_recording_tangent_run_records_what_the_plain_run_does(system):
    """Independent check: the plain lanes run (``simulate``, the RK4 kernel without tangents) from
    the same starts.  The Benettin loop's own record (``record_every``) of a chaotic window
    (V0 = 0.002, 100 tau) and of a transverse member (projected on the manifold at every
    re-orthonormalisation) matches it sample by sample to round-off, on the same time grid, with
    block edges that do not fall on record steps (123.4 tau, every 8 steps); its end is
    ``x_final``, its stiffness monitor the plain run's; the grid is checked as simulate checks it."""
    vm = System(system.folder, compile=False)
    with pytest.raises(ParameterError, match="record_every=10 needs the compiled lanes kernel"):
        largest_exponents_batch(vm, [{"V0": 0.002}], t_transient=0.0, t_end=1.0, record_every=10, quiet=True)
    if not system.batched:
        pytest.skip("no compiler: no lanes kernel")
    rng = np.random.default_rng(3)
    x0 = np.array([1e-3 * rng.standard_normal(system.n_states) for _ in range(3)])
    kw = dict(t_transient=0.0, t_end=123.4, h=1e-3, quiet=True)
    res = largest_exponents_batch(system, [{"V0": 0.002}] * 3, n=3, x0=list(x0), record_every=8, **kw)
    runs = simulate(system, [{"V0": 0.002}] * 3, x0=x0, record_every=8, **kw)
    for r, tr in zip(res, runs):
        assert r.trajectory.x.shape == tr.x.shape == (15426, system.n_states)
        np.testing.assert_array_equal(r.trajectory.t, tr.t)
        assert np.abs(r.trajectory.x - tr.x).max() <= 1e-12
        np.testing.assert_array_equal(r.trajectory.x[-1], r.x_final)
        assert r.trajectory.meta["stiffness"]["max_h_lambda"] == pytest.approx(tr.meta["stiffness"]["max_h_lambda"],
                                                                                rel=1e-9)
    sync = largest_exponents_batch(system, [{"V0": 0.002}], n=2, transverse=1, t_transient=0.0, t_end=100.0,
                                   quiet=True, record_every=10)[0]
    plain = simulate(system, {"V0": 0.002}, t_end=100.0, record_every=10, quiet=True)
    assert np.abs(sync.trajectory.x - plain.x).max() <= 1e-12
    with pytest.raises(ParameterError, match="record_every=7 does not divide"):
        largest_exponents_batch(system, [{"V0": 0.002}], t_transient=0.0, t_end=1.0, record_every=7, quiet=True)


def _graded(rng, n: int, cond: float) -> np.ndarray:
    """An n x n matrix U diag(1 .. 1/cond) V^T: its later columns nearly in the span of the earlier ones."""
    u, _ = np.linalg.qr(rng.standard_normal((n, n)))
    v, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return u @ np.diag(np.geomspace(1.0, 1.0 / cond, n)) @ v.T


def test_gram_schmidt_of_nearly_dependent_columns_against_householder(system):
    """The compiled re-orthonormalisation alone (one step of h = 0 leaves Q as it was), scalar and
    in lanes, on columns of condition number 1e10 (a log|R_ii| spread of ~23, SPREAD_MAX's scale)
    in odd lanes and 3 in even ones (their columns mostly keep their norm: one pass each), against
    NumPy's Householder QR: Q orthonormal to 1e-14 and Q R = A, as a second Gram-Schmidt pass
    gives where a column lost most of its norm; one classical pass (NumPy, here) is off by more
    than 1e-4 at 1e10.  log|R_ii| agree to round-off amplified by the conditioning (1e-5 at 1e10)."""
    if not system.batched:
        pytest.skip("no compiler: the Python loop uses NumPy's QR itself")
    rng = np.random.default_rng(7)
    N, W = system.n_states, system.lanes
    A = np.stack([_graded(rng, N, 1e10 if b % 2 else 3.0) for b in range(W)])
    P = np.ascontiguousarray(np.repeat(system.check_parameters({"V0": 0.002})[:, None], W, axis=1))
    one = A[1].copy()
    for c in range(1, N):  # classical Gram-Schmidt, one pass
        one[:, c] -= one[:, :c] @ (one[:, :c].T @ one[:, c])
        one[:, c] /= np.linalg.norm(one[:, c])
    assert np.abs(one.T @ one - np.eye(N)).max() > 1e-4
    splits = np.array([16, 8, 0, 5, 16, 1, 15, 8][:W], dtype=np.int64)
    mk, logs, status = np.ones(W, dtype=np.int64), np.zeros((N, W)), np.zeros(W, dtype=np.int64)
    Ql = np.ascontiguousarray(A.transpose(2, 1, 0))  # Q[column][state][lane]
    assert system.tangent_qr_lanes(np.zeros((N, W)), Ql, P, 0.0, 1, 1, mk, splits, np.ones((N, W), np.int64), None,
                                   np.zeros(W, np.int64), (1e300, 0.0), logs, status) == 0
    for b in range(W):
        x, Qs, ls = np.zeros(N), A[b].copy(), np.zeros(N)
        assert system.tangent_qr_steps(x, Qs, np.ascontiguousarray(P[:, b]), 0.0, 1, 1, np.ones(1, np.int64),
                                       int(splits[b]), N, None, (1e300, 0.0), ls) == 0
        groups = [g for g in (slice(0, splits[b]), slice(splits[b], N)) if g.stop > g.start]
        ref = np.concatenate([np.log(np.abs(np.diag(np.linalg.qr(A[b][:, g])[1]))) for g in groups])
        for Q, lg in ((Qs, ls), (Ql[:, :, b].T, logs[:, b])):
            for g in groups:
                R = Q[:, g].T @ A[b][:, g]
                assert np.abs(Q[:, g].T @ Q[:, g] - np.eye(g.stop - g.start)).max() <= 1e-14
                assert np.abs(np.tril(R, -1)).max() <= 1e-14 and np.abs(Q[:, g] @ np.triu(R) - A[b][:, g]).max() <= 1e-14
            np.testing.assert_allclose(lg, ref, rtol=0, atol=1e-5)
