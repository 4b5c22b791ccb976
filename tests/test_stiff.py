"""Adaptive BDF (CVODES) runs: agreement with fine fixed-step RK4, the common grid, bad input."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.errors import ParameterError, SimulationError
from stickslip.motion import decide_starts
from stickslip.params import Parameters
from stickslip.runs import simulate
from stickslip.stiff import NumericCall, locate_crossings, simulate_cvodes


def test_cvodes_matches_rk4_on_a_smooth_case_to_its_tolerance(system):
    """Against compiled fixed-step RK4 at h = 1e-3 (error ~1e-13 here, the slip never stops at
    V0 = 0.05): the CVODES error is within 100 rtol and falls as rtol does."""
    p = Parameters.paper(V0=0.05)
    ref = simulate(system, p, t_end=100.0, h=1e-3, record_every=500)
    errors = []
    for rtol in (1e-6, 1e-9):
        run = simulate(system, p, t_end=100.0, h=1e-3, record_every=500, method="cvodes", rtol=rtol, atol=rtol * 1e-2)
        np.testing.assert_array_equal(run.t, ref.t)
        errors.append(np.abs(run.x - ref.x).max())
        assert errors[-1] < 100 * rtol, (rtol, errors[-1])
    assert errors[1] < errors[0] / 100, errors


def test_cvodes_integrates_a_stiff_stick_slip_case(system):
    """eps = 1e-5 at V0 = 0.002 (stick phases: eigenvalue ~ -mu0 n / eps ~ -1e5, RK4 needs
    h < 3e-5): against RK4 at h = 2e-6, recorded from tau = 5 (a transient that is skipped)."""
    p = Parameters.paper(V0=0.002, eps=1e-5)
    ref = simulate(system, p, t_end=20.0, h=2e-6, t_transient=5.0, record_every=50_000)
    run = simulate_cvodes(system, p, t_end=20.0, t_transient=5.0, h=2e-6, record_every=50_000,
                          rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(run.t, ref.t, rtol=0, atol=1e-12)
    assert np.abs(run.x - ref.x).max() < 1e-6
    assert run.meta["method"] == "cvodes" and run.meta["rtol"] == 1e-10


@pytest.mark.parametrize("bad", [{"rtol": 0.0}, {"atol": -1e-9}, {"rtol": float("nan")}, {"atol": True}])
def test_bad_tolerances_name_the_value(system, paper_params, bad):
    """Tolerances must be finite and > 0; the message names the bad one."""
    name = next(iter(bad))
    with pytest.raises(ParameterError, match=name):
        simulate_cvodes(system, paper_params, t_end=1.0, **bad)


def test_bad_method_and_cvodes_batches_are_refused(system, paper_params):
    """Only 'rk4' and 'cvodes'; a batch is RK4's (the lanes kernel)."""
    with pytest.raises(ParameterError, match="'radau'"):
        simulate(system, paper_params, t_end=1.0, method="radau")
    with pytest.raises(ParameterError, match="batch"):
        simulate(system, [paper_params, paper_params], t_end=1.0, method="cvodes")


def test_cvodes_runs_locate_section_crossings_with_cvodes_to_the_closed_form():
    """x'' = -w^2 x from (1, 0): x crosses 0 downward at tau = (pi/2 + 2 pi n) / w exactly.  The
    crossings of a CVODES run are located by CVODES itself (Newton on the span), not by RK4."""
    import sympy as sp

    from derivation.codegen import build_system
    from stickslip.sections import poincare_section

    x, v, w = sp.symbols("x v w")
    osc = build_system([x, v], [v, -w**2 * x], {w: 1.3})
    traj = simulate(osc, None, t_end=30.0, h=0.01, x0=[1.0, 0.0], record_every=50, method="cvodes",
                    rtol=1e-12, atol=1e-14)
    sec = poincare_section(traj, "x", 0.0, direction=-1, system=osc)
    exact = (np.pi / 2 + 2 * np.pi * np.arange(len(sec))) / 1.3
    assert len(sec) == 6
    np.testing.assert_allclose(sec.t, exact, atol=1e-9)
    np.testing.assert_allclose(sec["v"], -1.3, atol=1e-9)


def test_stick_slip_transitions_of_a_cvodes_run_are_crossings_of_the_belt_speed(system):
    """Stick/slip transitions of contact I are the crossings of dX_I2 = V_I0 (v_rel = 0); the
    CVODES-located times agree with a fine RK4 run's (h = 1e-5) to well below its sample spacing."""
    from stickslip.sections import poincare_section

    p = Parameters.paper(V0=0.002)
    run = simulate(system, p, t_end=60.0, h=1e-3, record_every=10, method="cvodes", rtol=1e-10, atol=1e-12)
    ref = simulate(system, p, t_end=60.0, h=1e-5, record_every=10)
    a = poincare_section(run, "dX_I2", 0.002, direction=+1, system=system)
    b = poincare_section(ref, "dX_I2", 0.002, direction=+1, system=system)
    assert len(a) == len(b) >= 1
    np.testing.assert_allclose(a.t, b.t, atol=1e-5)


def test_numeric_call_matches_the_casadi_call():
    """The buffer-interface call gives CasADi's own fn(x) results (an independent evaluation path),
    a sparse Jacobian output densified, and fresh arrays each call; a matrix input is refused."""
    x = ca.SX.sym("x", 3)
    fn = ca.Function("f", [x], [ca.jacobian(ca.vertcat(x[0] * x[1], ca.sin(x[2])), x), ca.tanh(x)])
    call = NumericCall(fn)
    v = np.array([0.3, -1.2, 2.5])
    J, t = call(v)
    assert np.array_equal(J, np.asarray(fn(v)[0])) and J.shape == (2, 3)
    assert np.array_equal(t, np.asarray(fn(v)[1]).ravel()) and t.shape == (3,)
    again = call(2 * v)[1]
    assert not np.array_equal(again, t) and np.array_equal(t, np.tanh(v))
    with pytest.raises(ValueError, match="one dense column vector"):
        NumericCall(ca.Function("m", [ca.SX.sym("M", 2, 2)], [ca.SX(1)]))


def test_crossings_located_by_cvodes_and_the_fallback_when_it_cannot(system, paper_params):
    """locate_crossings against the section's own condition: from the sample before a downward
    crossing of dX_I2 = 0 of a CVODES run, Newton on the span lands on c . x = 0 to 1e-9.  When an
    iterate leaves the sample interval (here an interval shorter than the crossing's span), the
    crossing keeps its interpolated guess, unchanged, instead of a CVODES traceback."""
    run = simulate_cvodes(system, paper_params, t_end=20.0, h=1e-3, record_every=10)
    c = np.zeros(system.n_states)
    c[system.index("dX_I2")] = 1.0
    g = run.x @ c
    k = int(np.flatnonzero((g[:-1] > 0) & (g[1:] <= 0))[0])
    dt = float(run.t[k + 1] - run.t[k])
    guess_sig = np.array([dt * g[k] / (g[k] - g[k + 1])])
    kw = dict(rtol=run.meta["rtol"], atol=run.meta["atol"], guess=run.x[k:k + 1])
    p = system.check_parameters(paper_params)
    sig, pts = locate_crossings(system, p, run.x[k:k + 1], guess_sig, c, 0.0, upper=np.array([dt]), **kw)
    assert 0 < sig[0] <= dt and abs(pts[0] @ c) <= 1e-9
    sig, pts = locate_crossings(system, p, run.x[k:k + 1], guess_sig, c, 0.0, upper=guess_sig / 10, **kw)
    assert sig[0] == guess_sig[0] and np.array_equal(pts, run.x[k:k + 1])


def test_a_blow_up_ends_the_cvodes_run_with_its_reason():
    """x' = x^2 from 1e-3 blows up at tau = 1000 (closed form x = 1 / (1000 - tau)).  CVODES's steps
    shrink towards it; below MIN_STEP the run fails with a SimulationError naming the span (it once
    took 10^8 round-off-sized steps per sample, hours), and the CVODES evidence loop labels the start
    "undecided" with that reason, judged as far as CVODES got: the failed window [500, 1500] again in
    tenths, to tau = 900, where the state is the closed form's 1 / (1000 - 900)."""
    x, y, a = sp.symbols("x y a")
    blow = build_system([x, y], [a * x ** 2, -y], {a: 1.0}, "blow-up")
    with pytest.raises(SimulationError, match=r"CVODES failed in the span starting at tau = \d+ \(a step below"):
        simulate(blow, None, x0=[1e-3, 1.0], t_end=2000.0, h=1e-3, record_every=40, method="cvodes")
    _, (m,), _ = decide_starts(blow, None, [[1e-3, 1.0]], pooled=True, budget=5000.0, window=500.0, method="cvodes",
                               section=("y", 0.5, -1, "x"))
    assert m.label.regime == "undecided" and "CVODES could not go on from tau = 900" in m.label.text
    assert m.settled_at == 900.0 and m.x[0] == pytest.approx(1 / (1000 - 900), rel=1e-3)
