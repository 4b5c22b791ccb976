"""Event-driven dry friction (eps = 0): closed-form Coulomb orbits, the eps -> 0 limit of the
regularised model, event times against bisection on RK4, bad input and Zeno stops; tangent maps
with saltation matrices, Lyapunov exponents and Poincare sections of the non-smooth flow."""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

import stickslip as ss

from derivation.codegen import build_system
from stickslip.errors import ModelError, ParameterError
from stickslip.lyapunov import LyapunovResult
from stickslip.nonsmooth import DryFriction, Settings, ZenoError, integrate_modes, simulate_dry
from stickslip.nonsmooth_analysis import dry_lyapunov_spectrum, dry_poincare_section
from stickslip.params import Parameters
from stickslip.stiff import simulate_cvodes
from stickslip.system import System

V, N, MU_K, MU_S = 0.1, 0.5, 0.3, 0.45


@pytest.fixture(scope="module")
def oscillator(tmp_path_factory):
    """The one-mass belt oscillator x'' + x = N mu_k sign(V - x') built by the derivation's public
    builder: ``derive(n=1)`` with a Coulomb law (Laws: mu0 tanh(v/eps), the paper's contact law),
    X_I1, phi_I decoupled (a_I3 = c_I4 = c_I2 = 0, zero start) and a constant normal force
    (e_I1 = e_I2 = 0, n = f_g = N)."""
    from derivation import codegen
    from derivation.laws import Laws, eps, mu0, stribeck_tanh

    laws = Laws(friction=lambda v: mu0 * sp.tanh(v / eps), contact=stribeck_tanh().contact,
                parameters={mu0: MU_K, eps: 1e-4}, positive=(eps,))
    codegen.derive(tmp_path_factory.mktemp("coulomb") / "one", n=1, laws=laws)
    system = System.load(tmp_path_factory.getbasetemp() / "coulomb0" / "one")
    p = Parameters.defaults(system, a_I3=0, c_I4=0, c_I2=0, e_I1=0, e_I2=0, f_g=N, mu0=MU_K, V_I0=V)
    x0 = np.zeros(8)
    x0[3], x0[7] = (2 * MU_K - MU_S) * N, V  # the start of a stick phase of the limit cycle
    return system, p, x0


def test_coulomb_oscillator_matches_the_closed_form_orbit(oscillator):
    """Closed form (Popp & Stelter 1990): stick x' = V until x = mu_s N (t_stick = 2 (mu_s - mu_k)
    N / V); slip x = mu_k N + A cos s + V sin s, A = (mu_s - mu_k) N, until x' = V again at
    s = 2 pi - 2 atan2(A, V), where x = (2 mu_k - mu_s) N; event times and positions to 1e-8."""
    system, p, x0 = oscillator
    run = simulate_dry(system, p, t_end=40.0, x0=x0, mu_s=MU_S, record_every=100, rtol=1e-12, atol=1e-14)
    A = (MU_S - MU_K) * N
    t_stick, t_slip = 2 * A / V, 2 * math.pi - 2 * math.atan2(A, V)
    expected = np.cumsum([t_stick, t_slip] * 6)
    times = np.array([e[0] for e in run.events])
    assert len(times) == int(np.sum(expected < 40.0))
    np.testing.assert_allclose(times, expected[:len(times)], rtol=0, atol=1e-8)
    assert [m for _, _, (m,) in run.phases[:4]] == ["stick", "slip+", "stick", "slip+"]
    period = t_stick + t_slip
    s = np.mod(run.t, period)
    exact = np.where(s < t_stick, (2 * MU_K - MU_S) * N + V * s,
                     MU_K * N + A * np.cos(s - t_stick) + V * np.sin(s - t_stick))
    np.testing.assert_allclose(run["X_I2"], exact, rtol=0, atol=1e-8)
    stuck = sum(min(max(40.0 - k * period, 0.0), t_stick) for k in range(10))
    assert run.mode_time("stick")[0] == pytest.approx(stuck, abs=1e-8)


def test_the_stick_fraction_of_an_event_driven_run_is_its_stick_phases(oscillator):
    """The one stick fraction (:func:`stickslip.sync.stick_fraction`, samples with |v_rel| < 1e-9 for
    dry friction) against the closed form's stick phases (t_stick = 2 (mu_s - mu_k) N / V of each
    period t_stick + t_slip): equal within the sampling resolution, one sample (1e-3 tau) per phase edge."""
    from stickslip.sync import STICK_TOL_DRY, stick_fraction, stick_text

    system, p, x0 = oscillator
    run = simulate_dry(system, p, t_end=40.0, x0=x0, mu_s=MU_S, h=1e-3, record_every=1, rtol=1e-12, atol=1e-14)
    A = (MU_S - MU_K) * N
    t_stick, t_slip = 2 * A / V, 2 * math.pi - 2 * math.atan2(A, V)
    exact = sum(min(max(40.0 - k * (t_stick + t_slip), 0.0), t_stick) for k in range(10)) / 40.0
    sf = stick_fraction(run)
    assert sf["tol"] == STICK_TOL_DRY and list(sf["fractions"]) == ["I"]
    edges = 2 * math.ceil(40.0 / (t_stick + t_slip))
    assert abs(sf["fractions"]["I"] - exact) <= edges * 1e-3 / 40.0 + 1e-12, (sf, exact)
    assert 0.05 < exact < 0.95  # both phases present: the check can fail either way
    assert stick_text(sf["fractions"]["I"], sf["tol"]) == f"stick fraction {sf['fractions']['I']:.2f} (|v_rel| < 1e-09)"


def test_event_time_agrees_with_bisection_on_fine_rk4(system):
    """The first slip -> stick time of the paper case (V0 = 0.002, zero start) against a bisection
    on fixed-step RK4 (h = 1e-4) of the slip+ mode field: the root of v = V0 - dX_I2 within the
    bracketing step, by bisection on single RK4 steps of shrinking length from the step start."""
    p = Parameters.paper(V0=0.002)
    run = simulate_dry(system, p, t_end=1.0, rtol=1e-12, atol=1e-14)
    model = DryFriction(system, p)
    f = model.mode(("slip+", "slip+"))[0]
    rhs = lambda x: np.asarray(f(x)).ravel()

    def rk4(x, h):
        k1 = rhs(x)
        k2 = rhs(x + h / 2 * k1)
        k3 = rhs(x + h / 2 * k2)
        return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + rhs(x + h * k3))

    h, x, t = 1e-4, np.zeros(16), 0.0
    while 0.002 - rk4(x, h)[11] > 0:
        x, t = rk4(x, h), t + h
    lo, hi = 0.0, h
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if 0.002 - rk4(x, mid)[11] > 0 else (lo, mid)
    assert run.events[0][2] == "slip+ -> stick"
    assert abs(run.events[0][0] - (t + lo)) < 1e-10, run.events[0][0] - (t + lo)


def test_regularised_model_converges_to_the_dry_limit(system):
    """CVODES runs of the regularised model (eqs. 35-38) at eps = 1e-4, 1e-5, 1e-6 against the
    event-driven eps = 0 run (mu_s = mu0, the regularised law's limit): the state error over
    [0, 30] falls with eps at a rate (log10 error per decade) near 1."""
    p = Parameters.paper(V0=0.002)
    dry = simulate_dry(system, p, t_end=30.0, record_every=100, rtol=1e-11, atol=1e-13)
    errors = []
    for e in (1e-4, 1e-5, 1e-6):
        reg = simulate_cvodes(system, p.replace(eps=e), t_end=30.0, record_every=100, rtol=1e-11, atol=1e-13)
        errors.append(np.abs(reg.x - dry.x).max())
    rates = -np.diff(np.log10(errors))
    print("errors", errors, "rates", rates)
    assert np.all(rates > 0.7), (errors, rates)


def test_model_without_a_frictional_contact_is_refused():
    """A build_system model has no 'nonsmooth' manifest entry: ModelError, not a wrong run."""
    x, k = sp.symbols("x k")
    osc = build_system([x, sp.Symbol("v")], [sp.Symbol("v"), -k * x], {k: 1.0})
    with pytest.raises(ModelError, match="no frictional contact"):
        simulate_dry(osc, [1.0], t_end=1.0)


@pytest.mark.parametrize("bad, match", [({"rtol": 0.0}, "rtol"), ({"atol": -1.0}, "atol"),
                                        ({"mu_s": 0.5}, "mu_s=0.5"), ({"zeno_events": 1}, "zeno_events")])
def test_bad_input_names_the_value(system, paper_params, bad, match):
    """Tolerances <= 0, mu_s below the kinetic limit mu0 = 0.8, a Zeno window of one event."""
    with pytest.raises(ParameterError, match=match):
        simulate_dry(system, paper_params, t_end=1.0, **bad)


def test_accumulating_events_stop_with_a_stated_reason(oscillator):
    """The Zeno guard: 3 events within 20 tau (the oscillator's legitimate events, declared
    accumulating by this window) stop the run with ZenoError at the third event's time."""
    system, p, x0 = oscillator
    with pytest.raises(ZenoError, match="Zeno behaviour: 3 events") as info:
        simulate_dry(system, p, t_end=100.0, x0=x0, mu_s=MU_S, zeno_events=3, zeno_span=20.0)
    assert info.value.t < 20.0


def test_two_trajectory_exponent_of_a_linear_flow():
    """largest_exponent on x' = A x (advance = expm(A dt)) at its fixed point 0: the exact answer is
    max Re eig(A) = 0.3."""
    from scipy.linalg import expm

    from stickslip.convergence import largest_exponent

    A = np.array([[0.3, 1.0, 0.0], [0.0, -0.5, 0.0], [0.0, 0.0, -2.0]])
    M = expm(A * 0.5)
    lam, err = largest_exponent(lambda x, _k: M @ x, np.zeros(3), 200.0, 0.5)  # the orbit at rest at 0
    assert lam == pytest.approx(0.3, abs=0.01) and err < 0.01


def test_two_trajectory_rk4_interval_is_the_plain_run():
    """The convergence study's RK4 interval map (the compiled loop, no record) ends where
    simulate() over the same steps ends, bit for bit, and refuses a diverging interval."""
    from stickslip.convergence import _rk4_advance

    system = ss.System.load()
    p = system.check_parameters(ss.Parameters.paper(V0=0.002, k=0.1))
    x0 = np.linspace(0.0, 1e-3, system.n_states)
    end = ss.simulate(system, p, t_end=1.0, h=1e-3, x0=x0, record_every=1000, quiet=True).x[-1]
    assert np.array_equal(_rk4_advance(system, p, 1e-3, 1000)(x0, 0), end)
    with pytest.raises(ss.errors.SimulationError, match="diverged"):
        _rk4_advance(system, p, 1e-3, 10)(np.full(system.n_states, np.inf), 0)


def test_two_trajectory_exponent_on_a_recorded_reference():
    """The RK4 rows take the reference's states from the run's records (every interval): the same
    steps from the same state, so the exponent equals the one with the reference advanced
    interval by interval, bit for bit (a chaotic case, where any difference would grow)."""
    from stickslip.convergence import _rk4_advance, largest_exponent

    system = ss.System.load()
    p = system.check_parameters(ss.Parameters.paper(V0=0.002, k=0.1))
    run = ss.simulate(system, p, t_end=300.0, t_transient=100.0, record_every=100, quiet=True)
    advanced = largest_exponent(_rk4_advance(system, p, 1e-3, 1000), run.x[0], 200.0, 1.0)
    recorded = largest_exponent(_rk4_advance(system, p, 1e-3, 1000), run.x[0], 200.0, 1.0, reference=run.x[10::10])
    assert advanced == recorded and advanced[0] > 0
    with pytest.raises(ValueError, match="reference has 20 states; 200 intervals"):
        largest_exponent(_rk4_advance(system, p, 1e-3, 1000), run.x[0], 200.0, 1.0, reference=run.x[:20])


def test_recorded_reference_only_where_the_records_fall_on_the_intervals():
    """Records every 100 steps serve intervals of 1000 steps (every 10th record) but not of 3050
    steps (between records) nor of 3000 steps over 200 tau (the records end before interval 67):
    the study then advances the reference itself; a study with such an interval runs."""
    from stickslip.convergence import _recorded_reference, convergence_study

    rec = np.arange(2001.0)[:, None]  # record k = state after 100 k steps
    assert np.array_equal(_recorded_reference(rec, 1000, 100, 200.0, 1.0)[:3, 0], [10.0, 20.0, 30.0])
    assert _recorded_reference(rec, 3050, 100, 200.0, 3.05) is None
    assert _recorded_reference(rec[:201], 3000, 100, 200.0, 3.0) is None
    system = ss.System.load()
    study = convergence_study(system, ss.Parameters.paper(V0=0.05, k=0.1), t_transient=10.0, t_end=30.0,
                              budget=30.0, eps_values=(1e-4,), renorm_every=3.0)
    assert any(r["integrator"] == "rk4" and "largest_exponent" in r for r in study["rows"])


def test_an_undecided_eps_study_doubles_its_window_until_the_budget():
    """Over [10, 30] tau nothing is resolved; each next window ends at 2 t_end - t_transient, and the
    study stops once decided or when the next window would pass the budget (and says which)."""
    from stickslip.convergence import convergence_study

    study = convergence_study(ss.System.load(), ss.Parameters.paper(V0=0.05, k=0.1), t_transient=10.0, t_end=30.0,
                              budget=400.0, eps_values=(1e-4,), renorm_every=3.0)
    ends = [w["t_end"] for w in study["windows"]]
    assert ends[0] == 30.0 and all(b == 2 * a - 10.0 for a, b in zip(ends, ends[1:])) and ends[-1] <= 400.0
    assert all(w["verdict"] == "undecided" for w in study["windows"][:-1])
    assert study["t_end"] == ends[-1] and study["verdict"] == study["windows"][-1]["verdict"]
    if study["verdict"] == "undecided":
        assert 2 * ends[-1] - 10.0 > 400.0 and "budget" in study["stopped"]
    else:
        assert study["stopped"].startswith("decided")
    with pytest.raises(ss.errors.ParameterError, match="budget"):
        convergence_study(ss.System.load(), None, t_transient=10.0, t_end=30.0, budget=20.0)


def test_verdict_rules():
    """The three verdicts from hand-made rows (regimes at eps = 1e-4 (RK4), 1e-6, 0)."""
    from stickslip.convergence import verdict

    def rows(paper, small, dry):
        return [{"eps": 1e-4, "integrator": "rk4", "regime": paper}, {"eps": 1e-6, "integrator": "cvodes",
                "regime": small}, {"eps": 0.0, "integrator": "event-driven", **dry}]

    assert verdict(rows("chaotic", "chaotic", {"regime": "chaotic"}))[0] == "holds for dry friction"
    assert verdict(rows("chaotic", "periodic", {"regime": "periodic"}))[0] == "an artefact of the regularisation"
    assert verdict(rows("chaotic", "fixed point", {"regime": "periodic"}))[0] == "undecided"
    word, why = verdict(rows("chaotic", "chaotic", {"failed": "Zeno behaviour"}))
    assert word == "undecided" and "Zeno" in why


def test_convergence_command_reports_every_eps(capsys):
    """`stickslip convergence --json` on a short span: one row per (eps, integrator), RK4 refused
    where it is unstable (eps = 1e-6 at h = 1e-3: h max|lambda| > 2.78), an event-driven row with
    the saltation exponents and the two-trajectory cross-check."""
    import json

    from stickslip.cli import main

    assert main(["convergence", "--V0", "0.002", "--k", "0.1", "--t-transient", "20", "--t-end", "60",
                 "--eps", "1e-4", "1e-6", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    kinds = [(r["eps"], r["integrator"]) for r in out["rows"]]
    assert kinds == [(1e-4, "rk4"), (1e-4, "rk4"), (1e-4, "cvodes"), (1e-6, "rk4"), (1e-6, "rk4"),
                     (1e-6, "cvodes"), (0.0, "event-driven")]
    assert out["rows"][3]["skipped"].startswith("unstable")
    dry = out["rows"][-1]
    assert dry["exponent_method"] == "saltation" and len(dry["exponents"]) == 4
    assert dry["largest_exponent"] == dry["exponents"][0] and "largest_exponent" in dry["two_trajectory"]
    assert {r["exponent_method"] for r in out["rows"][:-1] if "regime" in r} == {"two-trajectory"}
    assert out["verdict"] in ("holds for dry friction", "an artefact of the regularisation", "undecided")


# ---- Lyapunov exponents and sections of the non-smooth flow (saltation matrices) ---------------


def _flow(model, x, t_end, tangent=None, s=None):
    """The event-driven flow map over [0, t_end] from x (its mode from the state)."""
    x = np.array(x, float)
    s = s or Settings(rtol=1e-12, atol=1e-14)
    return integrate_modes(model, x, model.initial_mode(x), 0.0, t_end, s, tangent=tangent)[0]


def _fd_jacobian(model, x, t_end, h=1e-6):
    """Central finite differences of the flow map: the independent answer for the tangent maps."""
    cols = []
    for i in range(len(x)):
        e = np.zeros(len(x))
        e[i] = h
        cols.append((_flow(model, x + e, t_end) - _flow(model, x - e, t_end)) / (2 * h))
    return np.array(cols).T


def test_coulomb_cycle_monodromy_and_exponents_match_the_closed_form(oscillator):
    """One period T = t_stick + t_slip of the closed-form cycle (Popp & Stelter 1990), started mid
    slip: the monodromy from the variational equations and saltation matrices equals central
    finite differences of the event-driven flow map (to 1e-6), and its eigenvalues are the closed
    form: 1 (along the flow, eigenvector f), 0 (sticking forgets dX_I2: the stick phase always
    ends at x = mu_s N) and exp(+-i w_k T) of the undamped X_I1, Y_I1, phi_I block at rest
    (w_k^2 the eigenvalues of its stiffness matrix).  The spectrum: seven exponents 0, one collapsed (-inf)."""
    system, p, _ = oscillator
    model = DryFriction(system, p, MU_S)
    A = (MU_S - MU_K) * N
    t_stick, t_slip = 2 * A / V, 2 * math.pi - 2 * math.atan2(A, V)
    T, u = t_stick + t_slip, t_slip / 2
    d = dict(zip(p.names, p.values))
    x0 = np.zeros(8)
    x0[1] = -N / d["b_I1"]  # Y_I1 at its equilibrium under the weight f_g = N
    x0[3], x0[7] = MU_K * N + A * math.cos(u) + V * math.sin(u), V * math.cos(u) - A * math.sin(u)
    Q = np.eye(8)
    np.testing.assert_allclose(_flow(model, x0, T, Q), x0, atol=1e-9)  # a periodic orbit
    np.testing.assert_allclose(Q, _fd_jacobian(model, x0, T), atol=1e-6)
    f = np.asarray(model.mode(("slip+",))[0](x0)).ravel()
    np.testing.assert_allclose(Q @ f, f, atol=1e-8)
    K = np.array([[d["a_I1"], 0, d["a_I2"]], [0, d["b_I1"], -d["b_I2"]], [d["c_I1"], -d["c_I2"], d["c_I3"]]])
    w = np.sqrt(np.linalg.eigvals(K).real)
    exact = np.concatenate([[0.0, 1.0], np.exp(1j * w * T), np.exp(-1j * w * T)])
    mu = np.linalg.eigvals(Q)
    assert max(np.min(np.abs(mu - e)) for e in exact) < 1e-6, (mu, exact)
    res = dry_lyapunov_spectrum(system, p, t_transient=0.0, t_end=20 * T, x0=x0, renorm_every=T / 4,
                                mu_s=MU_S, rtol=1e-11, atol=1e-13, quiet=True)
    assert res.collapsed == 1 and res.exponents[-1] < -1.0
    assert np.all(np.abs(res.exponents[:7]) < 0.02), res.exponents
    # 7 zeros (a 4-torus here), within 0.02 but not resolved at 4 standard errors over 20 periods: exponents
    # alone never claim a torus (issue 19)
    assert isinstance(res, LyapunovResult) and res.regime == "undecided"


def test_saltation_matrices_of_every_event_kind_against_finite_differences(oscillator):
    """Slip -> stick, release with mu_s > mu_k (f jumps), slip reversal, lift-off (n = 0) and
    landing: the oscillator with the normal force n = f_g - e_I1 Y_I1 (e_I1 = 0.1, Y_I1(0) = -17,
    so n changes sign) and X_I2 acting back on X_I1 (a_I3 = 0.02).  The tangent map over 40 tau
    equals central finite differences of the flow map (1e-6 relative)."""
    system, p, _ = oscillator
    model = DryFriction(system, p.replace(e_I1=0.1, a_I3=0.02), MU_S)
    x0 = np.zeros(8)
    x0[0], x0[1] = 0.01, -17.0
    Q = np.eye(8)
    xe = _flow(model, x0, 40.0, Q)
    run = integrate_modes(model, x0.copy(), model.initial_mode(x0), 0.0, 40.0, Settings(rtol=1e-12, atol=1e-14))
    kinds = {e[2] for e in run[3]}
    assert {"slip+ -> stick", "stick -> slip+", "slip+ -> flight", "slip- -> slip+"} <= kinds, kinds
    assert any(k.startswith("flight ->") for k in kinds), kinds
    np.testing.assert_allclose(xe, run[0], atol=1e-10)
    J = _fd_jacobian(model, x0, 40.0)
    assert np.abs(Q - J).max() < 1e-6 * np.abs(J).max(), np.abs(Q - J).max()


def test_regularised_tangent_map_converges_to_the_saltation_one(system):
    """The Jacobian of the regularised flow map over [0, 25] (CVODES forward sensitivities,
    stickslip.stiff, eqs. 35-38) at eps = 1e-4, 1e-5, 1e-6 approaches the saltation tangent map
    of eps = 0 (the paper's V0 = 0.002 from rest: stick, release, stick of both contacts) at
    rate 1 in eps, and so does the finite-time largest exponent log ||Phi||_2 / 25."""
    from stickslip.stiff import cvodes_integrator

    p, T = Parameters.paper(V0=0.002), 25.0
    Q = np.eye(16)
    _flow(DryFriction(system, p), np.zeros(16), T, Q)
    F = cvodes_integrator(system, [T], 1e-12, 1e-14).factory("J", ["x0", "p"], ["jac:xf:x0"])
    errors, lam = [], np.log(np.linalg.norm(Q, 2)) / T
    for e in (1e-4, 1e-5, 1e-6):
        Je = np.asarray(F(x0=np.zeros(16), p=system.check_parameters(p.replace(eps=e)))["jac_xf_x0"])
        errors.append(np.abs(Je - Q).max() / np.abs(Q).max())
    rates = -np.diff(np.log10(errors))
    assert np.all(rates > 0.9) and errors[-1] < 1e-4, (errors, rates)
    assert abs(np.log(np.linalg.norm(Je, 2)) / T - lam) < 1e-5


def test_saltation_exponent_agrees_with_the_two_trajectory_estimate(system):
    """The paper's V0 = 0.002 at eps = 0 (mu_s = mu0), averaged over tau in [200, 800]: lambda_1
    from the variational equations with saltation matrices and from two trajectories d0 = 1e-8
    apart (finite differences of the event-driven flow, stickslip.convergence) agree within 3
    combined standard errors."""
    from stickslip.convergence import _dry_advance, largest_exponent

    p = Parameters.paper(V0=0.002)
    res = dry_lyapunov_spectrum(system, p, 1, t_transient=200.0, t_end=800.0, rtol=1e-9, atol=1e-11, quiet=True)
    model, s = DryFriction(system, p), Settings(rtol=1e-9, atol=1e-11)
    x = _flow(model, np.zeros(16), 200.0, s=s)
    lam, err = largest_exponent(_dry_advance(model, s, 1.0), x, 600.0, 1.0)
    assert abs(res.exponents[0] - lam) < 3 * math.hypot(res.stderr[0], err), (res, lam, err)


def test_section_crossings_agree_with_a_fine_bisection(system):
    """dry_poincare_section of the paper case (V0 = 0.002, eps = 0) on X_I1 = 0.02 (increasing)
    over [0, 60]: every crossing time and point against a bisection (60 halvings) on the
    event-driven flow from the recorded sample before it, to 1e-9."""
    p = Parameters.paper(V0=0.002)
    sec = dry_poincare_section(system, p, "X_I1", 0.02, +1, t_end=60.0, rtol=1e-12, atol=1e-14)
    run = simulate_dry(system, p, t_end=60.0, record_every=100, rtol=1e-12, atol=1e-14)
    model, s = DryFriction(system, p), Settings(rtol=1e-12, atol=1e-14)
    assert len(sec) >= 3 and np.all(np.diff(sec.t) > 0)
    for tc, pt in zip(sec.t, sec.points):
        k = int(np.searchsorted(run.t, tc)) - 1
        mode = next(m for t0, t1, m in run.phases if t0 <= run.t[k] < t1)
        at = lambda sig: integrate_modes(model, run.x[k].copy(), mode, run.t[k], run.t[k] + sig, s)[0]
        lo, hi = 0.0, run.t[k + 1] - run.t[k]
        for _ in range(60):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if at(mid)[0] < 0.02 else (lo, mid)
        assert abs(run.t[k] + lo - tc) < 1e-9 and np.abs(at(lo) - pt).max() < 1e-9
    assert np.all(np.abs(sec["X_I1"] - 0.02) < 1e-12) and sec.meta["eps"] == 0.0


def test_dry_analysis_bad_input_names_the_value(system, paper_params):
    """n out of range, a section direction of 2, t_transient >= t_end: errors naming the value."""
    with pytest.raises(ParameterError, match="n=17"):
        dry_lyapunov_spectrum(system, paper_params, 17, t_transient=0.0, t_end=1.0)
    with pytest.raises(ParameterError, match="direction=2"):
        dry_poincare_section(system, paper_params, "X_I1", 0.0, 2, t_end=1.0)
    with pytest.raises(ParameterError, match="t_transient=5"):
        dry_lyapunov_spectrum(system, paper_params, t_transient=5.0, t_end=1.0)


def test_regularised_largest_exponent_approaches_the_saltation_one(system):
    """The paper's V0 = 0.002, tau in [1000, 3000] (~15 s): lambda_1 of the regularised model at
    eps = 1e-4 and 1e-5 (CVODES, two trajectories, stickslip.convergence) each within 3 combined
    standard errors of the eps = 0 saltation value (the chaotic orbits agree statistically only)."""
    from stickslip.convergence import largest_exponent
    from stickslip.stiff import cvodes_integrator, simulate_cvodes

    p = Parameters.paper(V0=0.002)
    dry = dry_lyapunov_spectrum(system, p, 1, t_transient=1000.0, t_end=3000.0, rtol=1e-9, atol=1e-11, quiet=True)
    for eps in (1e-4, 1e-5):
        pe = system.check_parameters(p.replace(eps=eps))
        x = simulate_cvodes(system, pe, t_end=1000.0, t_transient=999.0, record_every=1000, rtol=1e-9,
                            atol=1e-11).x[-1]
        F = cvodes_integrator(system, [1.0], 1e-9, 1e-11)
        lam, err = largest_exponent(lambda y, _k: np.asarray(F(x0=y, p=pe)["xf"]).ravel(), x, 2000.0, 1.0)
        assert abs(lam - dry.exponents[0]) < 3 * math.hypot(err, dry.stderr[0]), (eps, lam, err, dry)


def test_a_slip_shorter_than_a_step_from_v_zero_is_not_a_zeno_stop(system):
    """A state met at tau = 3818 of the paper case (V0 = 0.002, eps = 0): contact I at v = 0 fails
    the stick test by 1 % (slip-) and the required force returns inside mu_s n within 0.009 tau,
    less than the first step.  From v = 0 exactly the guard -v read 0 and the run stopped with
    50 events at one time; with the push-off (|v| = 1e-13) it slips 0.0089 tau, then sticks."""
    x = np.array([0.03914856554522844, -0.02691039640967499, -0.020154241178522013, -0.007598048488052802,
                  0.009627050901626463, -0.09560261751564683, -0.029251406008987176, 0.011305700245284546,
                  -0.0039937720834551564, -0.05027118085201417, -0.003123871085267671, 0.002,
                  0.008664847278843597, 0.05100685548150882, 0.004362921145869622, 0.002])
    model = DryFriction(system, Parameters.paper(V0=0.002))
    mode = model.resolve(x, ("slip-", "stick"), [0])
    assert mode == ("slip-", "stick")
    _, _, _, events = integrate_modes(model, x, mode, 0.0, 1.0, Settings(rtol=1e-9, atol=1e-11))
    assert [e[2] for e in events] == ["slip- -> stick"] and 0.008 < events[0][0] < 0.01


def test_cli_convergence_refuses_a_budget_before_its_window(capsys):
    """``stickslip convergence --budget 10 --t-end 3000``: the budget is the latest window end, so one
    below t_end is refused by name before any run."""
    from stickslip.cli import main

    assert main(["convergence", "--V0", "0.05", "--budget", "10", "--t-end", "3000"]) == 2
    assert "budget=10" in capsys.readouterr().err
