"""Periodic orbits, Floquet multipliers, Hopf coefficients and cycle continuation, on systems
whose answers are known independently (closed forms, literature values, h against h/2)."""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.errors import ConvergenceError, ParameterError, StateError
from stickslip.orbits import (continue_orbit, cycles_from_hopf, cycles_from_period_doubling,
                              first_lyapunov_coefficient, orbit_from_run, periodic_orbit)
from stickslip.params import Parameters
from stickslip.runs import simulate

VDP_PERIOD = 6.663286859616  # van der Pol, mu = 1 (e.g. Strogatz 2015, table of limit-cycle periods)


@pytest.fixture(scope="module")
def vdp():
    x, y, mu = sp.symbols("x y mu")
    return build_system([x, y], [y, mu * (1 - x**2) * y - x], {mu: 1.0})


def _normal_form(transform: bool):
    """z' = (mu + i omega) z + (sigma + i gamma) |z|^2 z in x, y (omega = 2), optionally in
    coordinates (u, v) with x = u + u^2/2, y = v + u v / 3 (a near-identity change)."""
    u, v, mu, w, s, g = sp.symbols("u v mu omega sigma gamma")
    if transform:
        phi = sp.Matrix([u + u**2 / 2, v + u * v / 3])
    else:
        phi = sp.Matrix([u, v])
    x, y = phi
    r2 = x**2 + y**2
    F = sp.Matrix([mu * x - w * y + (s * x - g * y) * r2, w * x + mu * y + (g * x + s * y) * r2])
    rhs = phi.jacobian([u, v]).LUsolve(F) if transform else F
    return build_system([u, v], [sp.simplify(e) for e in rhs], {mu: 0.0, w: 2.0, s: -1.5, g: 0.7})


def _bautin():
    """r' = r (mu + 2 r^2 - r^4), theta' = 1: subcritical Hopf at mu = 0, fold of cycles at mu = -1, r = 1."""
    x, y, mu = sp.symbols("x y mu")
    r2 = x**2 + y**2
    g = mu + 2 * r2 - r2**2
    return build_system([x, y], [g * x - y, g * y + x], {mu: 0.0})


def _half_twist():
    """A cycle whose Floquet multipliers are known in closed form.

    (x, y): r' = r(1 - r^2), theta' = 1, the unit circle of period 2 pi.  (z, w): u' = A(theta) u - |u|^2 u,
    A = (lam-1)/2 I + (lam+1)/2 [[x, y], [y, -x]] + J/2, which in the frame v = R(-theta/2) u is
    v' = diag(lam, -1) v - |v|^2 v.  R(pi) = -I, so the multipliers of u = 0 are -exp(2 pi lam) and
    -exp(-2 pi): a period doubling at lam = 0 exactly; for lam > 0 the doubled orbit has |u| = sqrt(lam),
    period 4 pi, and multipliers exp(-8 pi lam), exp(-4 pi (1 + lam)) (and 1, exp(-8 pi) from (x, y)).
    (The half-twist construction of period doubling: Kuznetsov, Elements of Applied Bifurcation
    Theory, 3rd ed. 2004, section 7.3.)"""
    x, y, z, w, lam = sp.symbols("x y z w lam")
    r2, u2 = x**2 + y**2, z**2 + w**2
    a, b = (lam - 1) / 2, (lam + 1) / 2
    return build_system([x, y, z, w],
                             [x - y - x * r2, x + y - y * r2,
                              a * z + b * (x * z + y * w) - w / 2 - u2 * z,
                              a * w + b * (y * z - x * w) + z / 2 - u2 * w], {lam: -0.3})


def test_van_der_pol_period_and_multiplier(vdp):
    """Period against the literature value; the non-trivial multiplier against Liouville's
    formula exp(oint div f dt) = exp(oint mu (1 - x^2) dt) on the computed profile; h vs h/2."""
    o = periodic_orbit(vdp, [1.0], [2.0, 0.0], 6.6, h=1e-3)
    assert abs(o.period - VDP_PERIOD) < 1e-6
    assert o.trivial_multiplier_error < 1e-6 and o.stable and o.residual < 1e-9
    o2 = periodic_orbit(vdp, [1.0], o.x0, o.period, h=5e-4, n_segments=3)
    assert abs(o2.period - o.period) < 1e-8
    from stickslip.orbits.shooting import Shooting

    prof = Shooting(vdp, np.array([1.0]), 1, 20000).profile(o.segments, o.period, samples=20000)
    div = 1 - prof[:, 0] ** 2
    liouville = math.exp(np.trapezoid(div, dx=o.period / (len(prof) - 1)))
    assert o.nontrivial_multipliers[0].real == pytest.approx(liouville, rel=1e-5)
    assert "PeriodicOrbit" in repr(o) and "stable" in repr(o)


@pytest.mark.parametrize("transform", [False, True])
def test_hopf_normal_form_l1_radius_period(transform):
    """l1 = 2 sigma / omega = sigma (omega = 2) exactly, also after a near-identity change of
    coordinates (tests the quadratic terms of the formula); the cycle at mu = 0.01 has radius
    sqrt(mu / -l1) and period 2 pi / (omega + gamma r^2) (closed forms), multiplier exp(-2 mu T)."""
    s = _normal_form(transform)
    info = first_lyapunov_coefficient(s, [0.0, 2.0, -1.5, 0.7], [0.0, 0.0])
    assert info["l1"] == pytest.approx(-1.5, abs=1e-10) and info["criticality"] == "supercritical"
    assert info["omega"] == pytest.approx(2.0, abs=1e-12)
    if transform:
        return
    mu = 0.01
    r = math.sqrt(mu / 1.5)
    o = periodic_orbit(s, [mu, 2.0, -1.5, 0.7], [1.1 * r, 0.0], 3.0, h=1e-3)
    assert np.linalg.norm(o.x0) == pytest.approx(r, abs=1e-9)
    assert o.period == pytest.approx(2 * math.pi / (2.0 + 0.7 * r**2), abs=1e-9)
    assert o.nontrivial_multipliers[0].real == pytest.approx(math.exp(-2 * mu * o.period), abs=1e-8)
    assert o.trivial_multiplier_error < 1e-6


def test_lorenz_unstable_orbit_by_multiple_shooting():
    """The shortest unstable periodic orbit of Lorenz (sigma 10, rho 28, beta 8/3; symbol AB),
    found from a recurrence of a simulation by multiple shooting; its period 1.5586522 is from
    D. Viswanath, Nonlinearity 16 (2003) 1035, table 1 (1.55865221).  h vs h/2 agree."""
    x, y, z = sp.symbols("x y z")
    s_, r_, b_ = sp.symbols("sigma rho beta")
    lor = build_system([x, y, z], [s_ * (y - x), x * (r_ - z) - y, x * y - b_ * z],
                            {s_: 10.0, r_: 28.0, b_: sp.Rational(8, 3)})
    p = Parameters.defaults(lor)
    tr = simulate(lor, p, t_end=60.0, h=1e-3, x0=[1.0, 1.0, 1.0], t_transient=10.0, record_every=1)
    X, t = tr.x, tr.t
    lag = int(round(1.5586 / 1e-3))
    d = np.linalg.norm(X[lag:] - X[:-lag], axis=1)
    i = int(np.argmin(d))
    seg = X[i:i + lag:lag // 8][:8]
    o = periodic_orbit(lor, p, seg, t[i + lag] - t[i], n_segments=8, h=1e-3)
    assert abs(o.period - 1.5586522) < 1e-6
    assert not o.stable and np.abs(o.multipliers[0]) > 1.5
    assert o.trivial_multiplier_error < 1e-6
    o2 = periodic_orbit(lor, p, o.segments, o.period, n_segments=8, h=5e-4)
    assert abs(o2.period - o.period) < 1e-8


def test_period_doubling_in_closed_form_and_the_doubled_branch():
    """PD at lam = 0 exactly, with multiplier -1; the doubled orbit at lam has period 4 pi and
    |u| = sqrt(lam), and its leading non-trivial multiplier is exp(-8 pi lam) (closed forms in
    ``_half_twist``)."""
    s = _half_twist()
    p = Parameters.defaults(s)
    base = periodic_orbit(s, p, [1.0, 0.0, 0.0, 0.0], 2 * math.pi, n_segments=2, h=2e-3)
    mu = sorted(base.multipliers, key=lambda m: m.real)
    assert mu[0].real == pytest.approx(-math.exp(2 * math.pi * -0.3), rel=1e-8)
    br = continue_orbit(s, p, base, "lam", stop=0.3, ds=0.05, dlam_max=0.1)
    pd = [b for b in br.bifurcations if b["type"] == "period_doubling"]
    assert len(pd) == 1 and abs(pd[0]["lam"]) < 1e-6
    assert pd[0]["multiplier"][0] == pytest.approx(-1.0, abs=1e-5)
    i = br.bifurcations.index(pd[0])
    dbl = cycles_from_period_doubling(s, p, br, i, bounds=(-0.3, 0.3), ds=0.02, dlam_max=0.05, max_points=12)
    pts = [q for q in dbl.points if q["lam"] > 0.01]
    assert pts, dbl.stopped
    for q, o in zip(dbl.points, dbl.orbits):
        if q["lam"] <= 0.01:
            continue
        assert q["period"] == pytest.approx(4 * math.pi, abs=1e-8)
        assert math.hypot(q["max"]["z"], 0) == pytest.approx(math.sqrt(q["lam"]), abs=1e-5)
        assert np.hypot(o.x0[2], o.x0[3]) == pytest.approx(math.sqrt(q["lam"]), abs=1e-8)
        lead = max(o.nontrivial_multipliers, key=abs)
        assert lead.real == pytest.approx(math.exp(-8 * math.pi * q["lam"]), rel=1e-6)
        assert o.trivial_multiplier_error < 1e-6


def test_continuation_passes_the_fold_of_cycles():
    """Bautin-type normal form: cycles r^2 = 1 -+ sqrt(1 + mu); the branch from the subcritical
    Hopf point (l1 = 2 * 2 / omega = 4 exactly) turns at the fold mu = -1, r = 1 and comes back
    stable (closed forms)."""
    s = _bautin()
    b = cycles_from_hopf(s, Parameters.defaults(s), "mu", 0.0, bounds=(-1.5, 0.5), h=1e-2, ds=0.01,
                         ds_max=0.1, max_points=100)
    assert b.start["l1"] == pytest.approx(4.0, abs=1e-10) and b.start["criticality"] == "subcritical"
    assert b.start["consistent"] is True and b.start["branch_side"] == -1
    folds = [x for x in b.bifurcations if x["type"] == "fold"]
    assert len(folds) == 1 and abs(folds[0]["mu"] + 1) < 1e-6
    o = b.special[b.bifurcations.index(folds[0])]
    assert np.linalg.norm(o.x0) == pytest.approx(1.0, abs=1e-3)
    for q, orb in zip(b.points, b.orbits):
        r2 = float(orb.x0 @ orb.x0)
        big = r2 > 1
        assert r2 == pytest.approx(1 + (1 if big else -1) * math.sqrt(1 + q["mu"]), abs=1e-6)
        assert q["stable"] == big or abs(r2 - 1) < 0.05
        assert q["trivial_multiplier_error"] < 1e-6
    assert b.points[-1]["mu"] > 0 and b.points[-1]["stable"]


def test_bad_input(vdp):
    with pytest.raises(ParameterError, match="period=-1"):
        periodic_orbit(vdp, [1.0], [2.0, 0.0], -1.0)
    with pytest.raises(ParameterError, match="period=nan"):
        periodic_orbit(vdp, [1.0], [2.0, 0.0], float("nan"))
    with pytest.raises(StateError, match="non-finite"):
        periodic_orbit(vdp, [1.0], [np.inf, 0.0], 6.6)
    with pytest.raises(StateError, match="equilibrium"):
        periodic_orbit(vdp, [1.0], [0.0, 0.0], 6.6)
    with pytest.raises(ConvergenceError, match="smallest residual") as err:
        periodic_orbit(vdp, [1.0], [2.0, 0.0], 3.1, maxiter=3)
    assert err.value.residual > 1e-6
    o = periodic_orbit(vdp, [1.0], [2.0, 0.0], 6.6)
    with pytest.raises(ParameterError, match="unknown parameter 'nope'"):
        continue_orbit(vdp, Parameters.defaults(vdp), o, "nope", stop=2.0)


def test_paper_orbit_at_0075_is_in_phase_stable_and_transversally_unstable(system):
    """From the zero start the motion settles on a synchronous cycle (period from the section
    returns; the shooting solution then agrees with the run's own return time to 1e-6)."""
    o = orbit_from_run(system, Parameters.paper(V0=0.075, k=0.1))
    assert o.synchronous and o.period == pytest.approx(21.805574, abs=1e-5)
    assert o.trivial_multiplier_error < 1e-6
    nontrivial_in = np.delete(o.in_phase_multipliers, np.argmin(np.abs(o.in_phase_multipliers - 1)))
    assert np.all(np.abs(nontrivial_in) < 1)
    assert o.synchronisation_stable is False and np.abs(o.anti_phase_multipliers[0]) > 1.05
    d = o.to_dict()
    assert {"period", "x0", "multipliers", "in_phase_multipliers", "anti_phase_multipliers", "stable",
            "synchronisation_stable", "trivial_multiplier_error", "residual"} <= set(d)


def test_orbit_from_a_given_run_matches_its_own_run(system, monkeypatch):
    """``traj=``: a run made elsewhere (here a batch member, equal to the single run to round-off,
    over a shorter record) seeds the same orbit as orbit_from_run's own run: same period to the
    shooting tolerance, and no new run is made (a record at another step size sets the step)."""
    p = Parameters.paper(V0=0.075, k=0.1)
    run = simulate(system, [p, p.replace(V0=0.02)], t_end=12000.0, t_transient=11000.0, record_every=10,
                   quiet=True)[0]
    own = orbit_from_run(system, p)
    monkeypatch.setattr("stickslip.orbits.seeds.simulate", lambda *a, **k: pytest.fail("a new run was made"))
    given = orbit_from_run(system, p, traj=run)
    assert given.period == pytest.approx(own.period, abs=1e-8)
    assert given.synchronous and abs(given.h - run.meta["h"]) < 1e-4 * run.meta["h"]  # period / whole steps
    with pytest.raises(ParameterError, match="traj was run at other parameters: V_I0=0.075 \\(asked 0.02\\)"):
        orbit_from_run(system, p.replace(V0=0.02), traj=run)
    with pytest.raises(ParameterError, match="traj=ndarray is invalid"):
        orbit_from_run(system, p, traj=run.x)
    with pytest.raises(StateError, match="traj has 2 samples"):
        orbit_from_run(system, p, traj=type(run)(run.t[:2], run.x[:2], run.names, run.meta))


def test_paper_orbit_at_005_does_not_exist_from_the_zero_start(system):
    with pytest.raises(ConvergenceError, match="at rest"):
        orbit_from_run(system, Parameters.paper(V0=0.05, k=0.1))


def test_cli_orbit_json_and_errors(capsys):
    import json

    from stickslip.cli import main

    assert main(["orbit", "--V0", "0.075", "--k", "0.1", "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"period", "x0", "multipliers", "in_phase_multipliers", "anti_phase_multipliers", "stable",
            "synchronisation_stable", "trivial_multiplier_error", "residual"} <= set(out)
    assert out["period"] == pytest.approx(21.805574, abs=1e-5) and out["synchronisation_stable"] is False
    assert all(len(m) == 2 for m in out["multipliers"]) and len(out["anti_phase_multipliers"]) == 8
    assert main(["orbit", "--V0", "0.075", "--period", "-2", "--x0", "X_I1=0.1"]) == 2
    assert "period=-2" in capsys.readouterr().err


def test_cli_continuation_cycles_on_a_generated_model(capsys):
    """``continuation --cycles`` on the Bautin-type model (any generated folder via --model)."""
    import json

    from stickslip.cli import main

    s = _bautin()
    assert main(["continuation", "--model", str(s.folder), "--param", "mu", "--from", "-1.5", "--to", "0.5",
                 "--n", "9", "--cycles", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    kinds = [b["kind"] for b in out["branches"]]
    assert kinds[0] == "equilibrium" and "cycle" in kinds
    types = {(b["type"], b["branch"]) for b in out["bifurcations"]}
    assert ("hopf", 0) in types and ("fold", 1) in types
    hopf = [b for b in out["bifurcations"] if b["type"] == "hopf"][0]
    assert hopf["criticality"] == "subcritical" and hopf["consistent"] is True
    fold = [b for b in out["bifurcations"] if b["type"] == "fold"][0]
    assert abs(fold["mu"] + 1) < 1e-6


@pytest.mark.slow
def test_paper_cycle_branches_and_orbits(system):
    """The paper model over V0 in [0.001, 0.08]: the Hopf point at sqrt(alpha/(3 beta)) is reported
    degenerate; the two simple ones carry l1 = 0 (their critical modes leave X_I2 at rest, so the
    model is linear along them while contact holds): a vertical family of cycles that bends
    where contact is lost; at V0 = 0.075 the run's orbit is on the first branch."""
    from stickslip.orbits import bifurcation_branches, paper_orbit_summary

    p = Parameters.paper(k=0.1)
    r = bifurcation_branches(system, p, "V0", 0.001, 0.08)
    hopf = [b for b in r["bifurcations"] if b["type"] == "hopf"]
    v_star = math.sqrt(p["alpha"] / (3 * p["beta"]))
    assert all(b["criticality"] == "degenerate" for b in hopf)
    assert [b for b in hopf if abs(b["V0"] - v_star) < 1e-5 and b["crossing"] > 2]
    cycles = [b for b in r["branches"] if b["kind"] == "cycle"]
    assert len(cycles) == 2
    for b in cycles:
        assert max(q["V0"] for q in b["points"]) > 0.079 and all(q["trivial_multiplier_error"] < 1e-6
                                                                 for q in b["points"])
    s = paper_orbit_summary(system, p, (0.05, 0.075), branches=r["objects"])
    assert not s[0.05]["exists"] and s[0.075]["exists"] and len(s[0.075]["on_branches"]) == 2
    run = s[0.075]["from_run"]
    first = [o for o in s[0.075]["on_branches"] if o["branch"] == 1][0]
    assert first["period"] == pytest.approx(run["period"], abs=1e-8)


def test_loss_of_transverse_stability_in_closed_form():
    """Two identical Stuart-Landau oscillators z_j' = (1 + i) z_j - |z_j|^2 z_j + kappa (z_other - z_j):
    the synchronous orbit |z| = 1, period 2 pi, has anti-phase multipliers exp(-4 pi (1 + kappa)) and
    exp(-4 pi kappa) (linearisation in the co-rotating frame; closed form), so synchronisation
    loses stability at kappa = 0 through +1 in the anti-phase block: a symmetry-breaking branch point."""
    x1, y1, x2, y2, kap = sp.symbols("x1 y1 x2 y2 kappa")

    def osc(x, y, xo, yo):
        r2 = x**2 + y**2
        return [x - y - r2 * x + kap * (xo - x), x + y - r2 * y + kap * (yo - y)]

    s = build_system([x1, y1, x2, y2], osc(x1, y1, x2, y2) + osc(x2, y2, x1, y1), {kap: 0.3})
    groups = [["x1", "x2"], ["y1", "y2"]]
    o = periodic_orbit(s, [0.3], [1.0, 0.0, 1.0, 0.0], 6.0, groups=groups, h=2e-3)
    assert o.synchronous and o.period == pytest.approx(2 * math.pi, abs=1e-9)
    anti = sorted(abs(m) for m in o.anti_phase_multipliers)
    assert anti == pytest.approx(sorted([math.exp(-4 * math.pi * 1.3), math.exp(-4 * math.pi * 0.3)]), rel=1e-6)
    assert o.synchronisation_stable
    br = continue_orbit(s, Parameters.defaults(s), o, "kappa", stop=-0.2, ds=0.05, groups=groups)
    bp = [b for b in br.bifurcations if b["transverse"]]
    assert [b["type"] for b in bp] == ["branch_point"] and abs(bp[0]["kappa"]) < 1e-6
    assert bp[0]["multiplier"][0] == pytest.approx(1.0, abs=1e-5) and bp[0]["subspace"] == "anti_phase"
    assert br.points[-1]["synchronisation_stable"] is False


class _Line:
    """A stand-in continuer: the point s along the step has parameter lambda = s exactly."""

    def __init__(self):
        self.calls = 0

    def correct(self, za, ta, ds, ref, DG):
        self.calls += 1
        return (np.array([ds]), None, None)


@pytest.mark.parametrize("g", [lambda s: 0.3137 - s, lambda s: math.exp(3 * (0.3137 - s)) - 1,
                               lambda s: (0.3137 - s) ** 3, lambda s: math.nan])
def test_bisect_keeps_the_bracket_and_costs_at_most_about_twice_bisection(g):
    """Against the known root s* = 0.3137 of test functions (linear, exponential, a flat cubic, and
    none at all): the answer lies in the final bracket, which is within tol, and the corrections
    never exceed twice plain bisection's 24, plus one (the flat cubic is regula falsi's worst case)."""
    from stickslip.orbits.branches import _bisect

    c = _Line()
    sol, ok = _bisect(c, np.array([0.0]), None, None, 1.0, None, lambda z, DG, o: z[-1] < 0.3137, 1.0,
                      (0.0, 1e-7), lambda z, DG, o: g(z[-1]), (g(0.0), g(1.0)))
    assert ok and abs(sol[0][-1] - 0.3137) <= 2e-7
    assert c.calls <= 2 * 24 + 1
    if math.isnan(g(0.5)):
        assert c.calls == 24  # no test function: plain bisection


def test_a_crossing_on_a_nearly_vertical_branch_is_located_on_the_unit_circle(system):
    """The in-phase cycle branch from the Hopf point V0 = 0.0728536 (k = 0.1) is nearly vertical in V0
    where its Neimark-Sacker point lies: the 1e-7 parameter bracket is met while the orbit is still
    far along the arclength (the located multiplier had abs(mu) - 1 = 3.7e-4).  It is now located
    with abs(mu) - 1 <= 1e-6, at the V0 the two-parameter curve found by Brent's method on abs(mu) - 1
    along the arclength (0.072856747, issue 24; checked there at h/2 by plain shooting)."""
    br = cycles_from_hopf(system, Parameters.paper(V0=0.0728536, k=0.1), "V0", 0.0728536, bounds=(0.0725, 0.0735))
    ns = [b for b in br.bifurcations if b["type"] == "neimark_sacker"]
    assert len(ns) == 1 and ns[0]["subspace"] == "in_phase" and ns[0]["converged"]
    assert abs(abs(complex(*ns[0]["multiplier"])) - 1) <= 1e-6
    assert ns[0]["V0"] == pytest.approx(0.072856747, abs=2e-9)
