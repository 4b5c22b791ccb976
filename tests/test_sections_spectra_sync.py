"""Poincaré sections (exact linear oscillator), power spectra, synchronisation, stick-slip stats."""
from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.errors import ParameterError, StateError
from stickslip.params import Parameters
from stickslip.sections import poincare_section
from stickslip.runs import simulate
from stickslip.spectra import power_spectrum
from stickslip.sync import stick_fraction, stick_slip_statistics, stick_text, stick_tolerance, synchronisation
from stickslip.trajectory import Trajectory

W = 1.3
X0 = np.array([1.0, 0.5])


@pytest.fixture(scope="module")
def oscillator():
    x, y, w = sp.symbols("x y omega")
    return build_system([x, y], [y, -w**2 * x], {w: W})


@pytest.fixture(scope="module")
def osc_traj(oscillator):
    return simulate(oscillator, np.array([W]), t_end=100.0, h=1e-3, x0=X0, record_every=10)


def exact(t):
    amp, ph = np.hypot(X0[0], X0[1] / W), np.arctan2(X0[1] / W, X0[0])
    return np.c_[amp * np.cos(W * t - ph), -amp * W * np.sin(W * t - ph)]


@pytest.mark.parametrize("direction", [1, -1, 0])
def test_crossings_lie_on_the_exact_solution(oscillator, osc_traj, direction):
    sec = poincare_section(osc_traj, "x", 0.3, direction=direction, system=oscillator)
    assert len(sec) == {1: 20, -1: 21, 0: 41}[direction]
    np.testing.assert_allclose(sec.points, exact(sec.t), rtol=0, atol=1e-10)
    np.testing.assert_allclose(sec["x"], 0.3, atol=1e-14)
    if direction:
        assert np.all(np.sign(sec["y"]) == direction)
    # crossing times against the closed form: W t - ph = +-acos(0.3 / amp) + 2 pi k
    amp, ph = np.hypot(X0[0], X0[1] / W), np.arctan2(X0[1] / W, X0[0])
    th = (W * sec.t - ph) % (2 * np.pi)
    a = np.arccos(0.3 / amp)
    assert np.all(np.minimum(np.abs(th - a), np.abs(th - (2 * np.pi - a))) < 1e-10)


def test_hermite_alone_is_fourth_order_and_beats_linear(oscillator, osc_traj):
    sec = poincare_section(osc_traj, "x", 0.3, system=oscillator, refine=False)
    err = np.abs(sec.points - exact(sec.t)).max()
    assert err < 3e-10  # dt = 0.01: (W dt)^4 / 384 ~ 7e-11 per unit amplitude
    i = np.flatnonzero((osc_traj["x"][:-1] < 0.3) & (osc_traj["x"][1:] >= 0.3))
    s = (0.3 - osc_traj["x"][i]) / (osc_traj["x"][i + 1] - osc_traj["x"][i])
    lin_t = osc_traj.t[i] + s * 0.01
    assert np.abs(lin_t - sec.t).max() > 100 * err


def test_linear_forms_and_sources(oscillator, osc_traj):
    a = poincare_section(osc_traj, {"x": 1.0, "y": 2.0}, 0.1, system=oscillator)
    b = poincare_section(osc_traj, [1.0, 2.0], 0.1, system=oscillator)
    np.testing.assert_array_equal(a.t, b.t)
    np.testing.assert_allclose(a.points @ [1.0, 2.0], 0.1, atol=1e-13)
    np.testing.assert_allclose(a.points, exact(a.t), atol=1e-10)
    c = poincare_section((oscillator, np.array([W]), dict(t_end=100.0, x0=X0)), [1.0, 2.0], 0.1)
    np.testing.assert_allclose(c.t, a.t, atol=1e-12)
    d = poincare_section(oscillator, "x", 0.3, params=np.array([W]), t_end=100.0, x0=X0, t_from=50.0)
    assert len(d) and np.all(d.t >= 50.0)


def test_section_bad_input(oscillator, osc_traj):
    with pytest.raises(StateError, match="unknown state 'q'"):
        poincare_section(osc_traj, "q", 0.0, system=oscillator)
    with pytest.raises(StateError, match="unknown state 'q'"):
        poincare_section(osc_traj, {"q": 1.0}, 0.0, system=oscillator)
    with pytest.raises(StateError, match="shape"):
        poincare_section(osc_traj, [1.0, 0.0, 0.0], 0.0, system=oscillator)
    with pytest.raises(StateError, match="not all zero"):
        poincare_section(osc_traj, [0.0, 0.0], 0.0, system=oscillator)
    with pytest.raises(ParameterError, match="direction"):
        poincare_section(osc_traj, "x", 0.0, direction=2, system=oscillator)
    with pytest.raises(ParameterError, match="packaged model"):
        poincare_section(osc_traj, "x", 0.0)


def test_paper_model_section(system):
    tr = simulate(system, Parameters.paper(V0=0.002, k=0.1), t_end=300.0, record_every=10)
    sec = poincare_section(tr, "dX_I2", 0.0, direction=-1)
    assert len(sec) > 0 and sec.points.shape[1] == 16
    np.testing.assert_allclose(sec["dX_I2"], 0.0, atol=1e-12)
    with pytest.raises(StateError):
        poincare_section(tr, "X_III2", 0.0)


def _traj(t, cols, names, meta=None):
    return Trajectory(t, np.column_stack(cols), list(names), meta or {})


def test_power_spectrum_peaks():
    t = np.arange(0, 2000.0, 0.05)
    y = np.sin(2 * np.pi * 0.1 * t) + 0.5 * np.sin(2 * np.pi * 0.37 * t)
    tr = _traj(t, [y, np.cos(t)], ["a", "b"])
    for method in ("welch", "periodogram"):
        s = power_spectrum(tr, "a", method=method)
        assert s.fs == pytest.approx(20.0)
        f = [p[0] for p in s.peaks[:2]]
        assert f[0] == pytest.approx(0.1, abs=2e-3) and f[1] == pytest.approx(0.37, abs=2e-3)
        assert s.peaks[0][1] > s.peaks[1][1]
    s = power_spectrum(tr, "b", nperseg=4096)
    assert s.peaks[0][0] == pytest.approx(1 / (2 * np.pi), abs=0.01)
    with pytest.raises(StateError, match="unknown state"):
        power_spectrum(tr, "c")
    with pytest.raises(ParameterError, match="method"):
        power_spectrum(tr, "a", method="fft")


def test_synchronisation_measures():
    t = np.linspace(0, 100, 5001)
    u = np.sin(t)
    groups = [["u1", "u2"], ["v1", "v2"]]
    same = synchronisation(_traj(t, [u, np.cos(t), u, np.cos(t)], ["u1", "v1", "u2", "v2"]), groups)
    assert same.max == 0.0 and same.rms == 0.0
    assert same.correlation["u1~u2"] == pytest.approx(1.0) and same.phase_locking == pytest.approx(1.0)
    anti = synchronisation(_traj(t, [u, np.cos(t), -u, -np.cos(t)], ["u1", "v1", "u2", "v2"]), groups)
    assert anti.correlation["u1~u2"] == pytest.approx(-1.0)
    assert anti.rms == pytest.approx(2.0, rel=1e-3)
    mid = np.abs(np.angle(np.exp(1j * anti.phase_difference[500:-500])))
    np.testing.assert_allclose(mid, np.pi, atol=0.05)
    with pytest.raises(StateError, match="unknown state"):
        synchronisation(_traj(t, [u, u], ["u1", "u2"]), [["u1", "w"]])


def test_paper_model_zero_start_stays_synchronised(system):
    tr = simulate(system, Parameters.paper(V0=0.002, k=0.1), t_end=200.0, record_every=10)
    s = synchronisation(tr)
    assert s.max == 0.0 and s.phase_pair == ("dX_I2", "dX_II2")


def test_stick_fraction_of_a_trajectory_with_known_sticking_samples(system):
    """A record built with 31 of 100 samples stuck: |v_rel| = 0, or just inside the tolerance 5 eps
    (0.99 of it), the rest just outside (1.01) or far: 0.31 for I; II always stuck: 1.0.  The default
    tolerance is 5 eps of the run's parameters, 1e-9 for a dry-friction run (metadata eps = 0)."""
    p = Parameters.paper(V0=0.002, k=0.1)
    eps = p.to_dict()["eps"]
    tol = 5 * eps
    t = np.arange(100) * 0.1
    x = np.zeros((100, 16))
    v = np.full(100, 0.002 - 0.01)  # slipping
    v[:20], v[20:31] = 0.002, 0.002 - 0.99 * tol  # stuck: exactly, and just inside
    v[31:40] = 0.002 + 1.01 * tol  # just outside
    x[:, system.index("dX_I2")], x[:, system.index("dX_II2")] = v, 0.002
    tr = Trajectory(t, x, list(system.state_names), {"parameters": p.to_dict()})
    sf = stick_fraction(tr)
    assert sf["tol"] == pytest.approx(tol) and sf["fractions"] == {"I": 0.31, "II": 1.0}
    assert stick_text(sf["fractions"]["I"], sf["tol"]) == "stick fraction 0.31 (|v_rel| < 5e-04)"
    assert stick_slip_statistics(tr)["subsystems"]["I"]["stuck_fraction"] == 0.31  # the same definition
    assert stick_fraction(tr, tol=1.0)["fractions"]["I"] == 1.0 and stick_fraction(tr, t_from=5.0)["fractions"]["I"] == 0.0
    dry = Trajectory(t, x, list(system.state_names), {"parameters": p.to_dict(), "eps": 0.0})
    assert stick_fraction(dry)["tol"] == stick_tolerance(0.0) == 1e-9 and stick_fraction(dry)["fractions"]["I"] == 0.2
    for bad in ({"tol": 0.0}, {"tol": float("nan")}):
        with pytest.raises(ParameterError, match="tol="):
            stick_fraction(tr, **bad)
    with pytest.raises(ParameterError, match="eps=-1"):
        stick_tolerance(-1.0)


def test_stick_slip_statistics(system):
    p = Parameters.paper(V0=0.002, k=0.1)
    n = 1000
    t = np.arange(n) * 0.1
    x = np.zeros((n, 16))
    i2, ii2 = system.index("dX_I2"), system.index("dX_II2")
    x[:, i2] = np.where((np.arange(n) // 100) % 2 == 0, 0.002, -0.01)  # stuck, slipping, ... 100 each
    x[:, ii2] = 0.002
    y = system.index("Y_II1")
    x[300:350, y] = 1.0  # n_II = f_g - e1 * 1 < 0: contact lost for 50 samples
    tr = Trajectory(t, x, list(system.state_names), {"parameters": p.to_dict()})
    st = stick_slip_statistics(tr, p)
    a, b = st["subsystems"]["I"], st["subsystems"]["II"]
    assert a["stuck_fraction"] == 0.5 and b["stuck_fraction"] == 1.0
    assert a["stick"]["count"] == 5 and a["slip"]["count"] == 5
    assert a["stick"]["mean"] == pytest.approx(10.0)
    assert a["contact_loss_events"] == 0 and b["contact_loss_events"] == 1
    assert b["contact_loss_fraction"] == pytest.approx(0.05)
    assert stick_slip_statistics(tr)["subsystems"]["I"] == a  # parameters from the metadata
    with pytest.raises(ParameterError, match="tol"):
        stick_slip_statistics(tr, p, tol=-1.0)


def test_a_crossing_in_every_interval_gets_its_own_root(oscillator, osc_traj):
    """Samples 2.3 tau apart (W dt = 3 rad): each interval brackets a crossing of x = 0, so
    neighbouring intervals share their samples.  Each gets the root inside it (not its
    neighbour's), and after refinement (RK4 from the left sample) every time is the closed form's
    W t - ph = pi/2 + pi n to 1e-9."""
    every = 230
    coarse = Trajectory(osc_traj.t[::every], osc_traj.x[::every], osc_traj.names, dict(osc_traj.meta))
    g = coarse["x"]
    n_brackets = int(np.count_nonzero(np.sign(g[:-1]) != np.sign(g[1:])))
    assert n_brackets >= 0.9 * (len(g) - 1)  # nearly every interval holds one
    for refine in (False, True):
        sec = poincare_section(coarse, "x", 0.0, direction=0, system=oscillator, refine=refine)
        assert len(sec) == n_brackets
        i = np.searchsorted(coarse.t, sec.t) - 1
        assert np.all((coarse.t[i] <= sec.t) & (sec.t <= coarse.t[i + 1])) and len(np.unique(i)) == len(i)
    ph = np.arctan2(X0[1] / W, X0[0])
    phase = (W * sec.t - ph - np.pi / 2) / np.pi
    assert np.abs(phase - np.round(phase)).max() * np.pi / W < 1e-9


def test_a_crossing_on_the_last_sample_of_its_interval_is_kept(monkeypatch):
    """A sample exactly on the plane ends its interval's bracket; CubicHermiteSpline.solve can
    round that root just past the interval and drop it (found in review: t, g, g' below).  The
    crossing is then that sample's time, also when another crossing comes before it."""
    from stickslip import sections

    t = np.array([0.09217417578777365, 0.17399863249544834])
    g, dg = np.array([-0.7455003883280519, 0.0]), np.array([3.4499829341458006, 0.43465794703751176])
    monkeypatch.setattr(sections, "_rhs_many", lambda system, X, p: dg[np.searchsorted(g, X[:, 0])][:, None])
    tc, pts = sections._hermite_crossings(None, None, t, g[:, None], np.array([1.0]), 0.0, np.array([0]))
    assert tc[0] == t[1] and abs(pts[0, 0]) < 1e-15
    T, G, D = np.r_[t[0] - 2, t[0] - 1, t], np.r_[-1.0, 1.0, g], np.r_[2.0, 2.0, dg]
    monkeypatch.setattr(sections, "_rhs_many", lambda system, X, p: D[[list(G).index(v) for v in X[:, 0]]][:, None])
    tc, _ = sections._hermite_crossings(None, None, T, G[:, None], np.array([1.0]), 0.0, np.array([0, 2]))
    assert T[0] < tc[0] < T[1] and tc[1] == t[1]


@pytest.mark.filterwarnings("ignore::stickslip.stiffness.StepSizeWarning")
def test_refined_crossings_are_the_runs_own_steps(system):
    """A chaotic run of the paper model (V0 = 0.002, X_II1 = 1e-3), tau 3,500 to 4,000 recorded every
    200 steps: its refined crossing times are those of the same run recorded at every step (Hermite
    on samples h apart, error O(h^4)) to 1e-9, and its points lie on the plane.  Independent of the
    refinement: the dense record is the kernel's own states.  (Re-integrating from each sample on
    another step grid, as before, was 1.5e-6 off here: the chaos amplifies the other grid's error.)"""
    p = Parameters.paper(V0=0.002, k=0.1)
    kw = dict(t_transient=3500.0, t_end=4000.0, x0={"X_II1": 1e-3}, quiet=True)
    sec = poincare_section(simulate(system, p, record_every=200, **kw), "dX_I1", 0.0, system=system)
    ref = poincare_section(simulate(system, p, record_every=1, **kw), "dX_I1", 0.0, system=system, refine=False)
    assert len(sec) == len(ref) > 10
    assert np.max(np.abs(sec.t - ref.t)) < 1e-9
    assert np.max(np.abs(sec["dX_I1"])) < 1e-12
