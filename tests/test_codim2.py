"""Two-parameter continuation of Hopf and fold points (stickslip.codim2) and the chart
(stickslip.chart), against closed forms of small systems built with build_system."""
from __future__ import annotations

import json

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.chart import sync_chart
from stickslip.codim2 import CurveOptions, continue_fold, continue_hopf
from stickslip.equilibria import continuation
from stickslip.errors import ParameterError
from stickslip.params import Parameters
from stickslip.support import dumps


def _brusselator():
    x, y, a, b = sp.symbols("x y a b")
    return build_system([x, y], [a - (b + 1) * x + x**2 * y, b * x - x**2 * y], {a: 1.0, b: 1.5})


def _coupled_brusselators():
    """Two identical Brusselators coupled through x with strength d."""
    x1, y1, x2, y2, a, b, d = sp.symbols("x1 y1 x2 y2 a b d")
    f = lambda x, y, xo: [a - (b + 1) * x + x**2 * y + d * (xo - x), b * x - x**2 * y]
    return build_system([x1, y1, x2, y2], f(x1, y1, x2) + f(x2, y2, x1), {a: 1.0, b: 1.5, d: 0.3})


GROUPS = [["x1", "x2"], ["y1", "y2"]]


def test_brusselator_hopf_curve_is_b_equals_1_plus_a_squared():
    """Closed form: the Brusselator's equilibrium (a, b/a) has trace b - 1 - a^2 and determinant
    a^2, so its Hopf curve is b = 1 + a^2 with omega = a; the curve is continued from the Hopf
    point that one-parameter continuation in b locates at a = 1."""
    s = _brusselator()
    P = Parameters.defaults(s)
    hopf = [q for q in continuation(s, P, "b", 1.5, 3.0, n=16, guess=[1.0, 1.5]).bifurcations
            if q["type"] == "hopf"]
    r = continue_hopf(s, P, hopf[0], ("a", "b"), options=CurveOptions(bounds={"a": (0.3, 2.5)}), guess=[1.0, 2.0])
    a, b = r.values.T
    assert r.kind == "hopf" and r.block is None and len(a) > 20
    assert a.min() < 0.31 and a.max() > 2.49  # both ends reached the box
    assert np.max(np.abs(b - 1 - a**2)) < 1e-9
    assert np.max(np.abs(r.omega - a)) < 1e-9
    assert np.max(np.abs(r.x[:, 0] - a)) < 1e-9 and np.max(np.abs(r.x[:, 1] - b / a)) < 1e-9
    assert not r.special and all("left the box" in w for w in r.stopped)
    d = json.loads(dumps(r.to_dict()))
    assert d["kind"] == "hopf" and len(d["a"]) == len(a)
    assert "hopf curve in (a, b)" in repr(r)


def test_bogdanov_takens_normal_form():
    """x' = y, y' = b1 + b2 x + x^2 - x y (Kuznetsov's normal form, s = -1).  Closed forms: the fold
    curve is b1 = b2^2 / 4 (double root x = -b2/2), the Hopf curve b1 = 0 with omega^2 = -b2 (for
    b2 < 0; a neutral saddle, kappa = -b2 < 0, beyond); both meet at the BT point (0, 0), tangent
    there to the b2 axis.  Both continuations locate the BT point."""
    x, y, b1, b2 = sp.symbols("x y b1 b2")
    s = build_system([x, y], [y, b1 + b2 * x + x**2 - x * y], {b1: 0.0, b2: -1.0})
    P = Parameters.defaults(s)
    c = continuation(s, P, "b1", -0.5, 0.5, n=21, guess=[1.2, 0.0])
    fold = next(q for q in c.bifurcations if q["type"] == "fold")
    hopf = next(q for q in c.bifurcations if q["type"] == "hopf")
    opts = CurveOptions(bounds={"b1": (-1, 1), "b2": (-2, 2)})
    rf = continue_fold(s, P, fold, ("b1", "b2"), options=opts, guess=[0.5, 0.0])
    rh = continue_hopf(s, P, hopf, ("b1", "b2"), options=opts)
    f1, f2 = rf.values.T
    h1, h2 = rh.values.T
    assert np.max(np.abs(f1 - f2**2 / 4)) < 1e-9 and np.max(np.abs(rf.x[:, 0] + f2 / 2)) < 1e-9
    assert np.max(np.abs(h1)) < 1e-9 and np.max(np.abs(rh.kappa + h2)) < 1e-9
    assert h2.min() < -1.9 and h2.max() > 1.9  # through BT into the neutral saddle
    for r in (rf, rh):
        bt = [q for q in r.special if q["type"] == "bogdanov_takens"]
        assert len(bt) == 1 and abs(bt[0]["b1"]) < 1e-8 and abs(bt[0]["b2"]) < 1e-8 and bt[0]["converged"]
    # the common tangent at BT: both curves' slope d b1 / d b2 -> 0 there
    near = np.abs(f2) < 0.3
    assert np.all(np.abs(f1[near]) <= 0.3 * np.abs(f2[near]))


def test_bautin_normal_form_l1_zero_at_the_known_point():
    """z' = (mu + i) z + c |z|^2 z - |z|^4 z with mu = b1 + b2^2, c = b2 - 1/2 (the Bautin normal form,
    shifted).  Closed forms: the Hopf curve is b1 = -b2^2, omega = 1, and l1 = 2 c / omega =
    2 (b2 - 1/2) in the normalisation of first_lyapunov_coefficient; the generalized Hopf point is
    (b1, b2) = (-1/4, 1/2)."""
    x, y, b1, b2 = sp.symbols("x y b1 b2")
    r2, mu, c = x**2 + y**2, b1 + b2**2, b2 - sp.Rational(1, 2)
    s = build_system([x, y], [mu * x - y + c * x * r2 - x * r2**2, x + mu * y + c * y * r2 - y * r2**2],
                     {b1: -1.0, b2: 0.0})
    P = Parameters.defaults(s)
    hopf = continuation(s, P, "b1", -1.0, 1.0, n=21, guess=[0.0, 0.0]).bifurcations[0]
    r = continue_hopf(s, P, hopf, ("b1", "b2"), options=CurveOptions(bounds={"b1": (-3, 1), "b2": (-1.5, 1.5)}))
    v1, v2 = r.values.T
    assert np.max(np.abs(v1 + v2**2)) < 1e-9 and np.max(np.abs(r.omega - 1)) < 1e-9
    assert np.max(np.abs(r.l1 - 2 * (v2 - 0.5))) < 1e-7
    gh = [q for q in r.special if q["type"] == "bautin"]
    assert len(gh) == 1 and abs(gh[0]["b2"] - 0.5) < 1e-8 and abs(gh[0]["b1"] + 0.25) < 1e-8


def test_coupled_oscillators_anti_phase_hopf_curve():
    """Two Brusselators coupled through x by d.  On the synchronous equilibrium (a, b/a) the
    in-phase block is the single Brusselator (Hopf: b = 1 + a^2, whatever d); the anti-phase
    block is J - diag(2d, 0), trace b - 1 - a^2 - 2d, determinant a^2 (1 + 2d): its Hopf curve is
    b = 1 + a^2 + 2d with omega = a sqrt(1 + 2d) (here a = 1: b = 2 + 2d)."""
    s = _coupled_brusselators()
    P = Parameters.defaults(s).replace(d=0.3)
    g = [1.0, 1.5, 1.0, 1.5]
    c = continuation(s, P, "b", 1.5, 3.5, n=21, guess=g, groups=GROUPS)
    byblock = {q["subspace"]: q for q in c.bifurcations if q["type"] == "hopf"}
    assert set(byblock) == {"in-phase", "anti-phase"}
    opts = CurveOptions(bounds={"d": (0.05, 1.0)})
    anti = continue_hopf(s, P, byblock["anti-phase"], ("d", "b"), options=opts, groups=GROUPS, guess=g)
    inph = continue_hopf(s, P, byblock["in-phase"], ("d", "b"), options=opts, groups=GROUPS, guess=g)
    assert anti.block == "anti-phase" and inph.block == "in-phase"
    d, b = anti.values.T
    assert d.min() < 0.051 and d.max() > 0.99
    assert np.max(np.abs(b - 2 - 2 * d)) < 1e-9 and np.max(np.abs(anti.omega - np.sqrt(1 + 2 * d))) < 1e-9
    assert np.max(np.abs(inph.values[:, 1] - 2)) < 1e-9 and np.max(np.abs(inph.omega - 1)) < 1e-9


def test_chart_of_coupled_oscillators_matches_the_closed_form():
    """sync_chart in (b, d) at a = 1: the in-phase Hopf line b = 2 and the anti-phase line b = 2 + 2d
    (closed forms above) bound three regions; every cell's label agrees with the closed form
    (cells within 0.02 of a line excepted)."""
    s = _coupled_brusselators()
    ch = sync_chart(s, Parameters.defaults(s), "b", (1.2, 4.0), "d", (0.05, 0.8), grid=(16, 6), groups=GROUPS,
                    guess=[1.0, 1.5, 1.0, 1.5])
    kinds = sorted((c.block, round(float(np.ptp(c.values[:, 0] - 2 * (c.block == "anti-phase") * c.values[:, 1])), 9))
                   for c in ch.curves)
    assert kinds == [("anti-phase", 0.0), ("in-phase", 0.0)]
    gb, gd = np.meshgrid(*ch.grid)
    want = 2 * (gb > 2) + (gb > 2 + 2 * gd)
    far = (np.abs(gb - 2) > 0.02) & (np.abs(gb - 2 - 2 * gd) > 0.02)
    assert np.array_equal(ch.codes[far], want[far])
    stable = ch.stable_everywhere()
    assert len(stable) == 1 and stable[0]["b"][1] < 2
    d = json.loads(dumps(ch.to_dict()))
    assert d["labels"]["0"] == "stable in both blocks" and len(d["curves"]) == 2


def test_bad_input_is_named():
    s = _brusselator()
    P = Parameters.defaults(s)
    point = {"type": "hopf", "b": 2.0, "omega": 1.0}
    with pytest.raises(ParameterError, match="names="):
        continue_hopf(s, P, point, ("a", "a"))
    with pytest.raises(ParameterError, match="unknown|'z'"):
        continue_hopf(s, P, point, ("a", "z"))
    with pytest.raises(ParameterError, match="bounds"):
        continue_hopf(s, P, point, ("a", "b"), options=CurveOptions(bounds={"a": (2.0, 1.0)}))
    with pytest.raises(ParameterError, match="ds="):
        continue_hopf(s, P, point, ("a", "b"), options=CurveOptions(ds=-1.0))
    with pytest.raises(ParameterError, match="continue_fold needs a 'fold'"):
        continue_fold(s, P, point, ("a", "b"))
    with pytest.raises(ParameterError, match="point="):
        continue_hopf(s, P, {"c": 1.0}, ("a", "b"))
    with pytest.raises(ParameterError, match="range of b"):
        sync_chart(s, P, "a", (0.5, 2.0), "b", (3.0, 1.0))
    with pytest.raises(ParameterError, match="grid"):
        sync_chart(s, P, "a", (0.5, 2.0), "b", (1.0, 3.0), grid=(2, 5))
    with pytest.raises(ParameterError, match="two different parameters"):
        sync_chart(s, P, "a", (0.5, 2.0), "a", (1.0, 3.0))
    with pytest.raises(ParameterError, match="params="):
        sync_chart(s, np.array([1.0, 2.0]), "a", (0.5, 2.0), "b", (1.0, 3.0))


def test_overlapping_group_names_are_refused(system):
    """V0 sets V_I0 and V_II0: continuing (V0, V_I0) would weight V_I0 twice."""
    with pytest.raises(ParameterError, match="overlap"):
        continue_hopf(system, Parameters.paper(), {"type": "hopf", "V0": 0.07, "omega": 0.3}, ("V0", "V_I0"))


def test_paper_model_hopf_curves_in_V0_and_k(system):
    """The paper model's steady sliding.  In-phase: the coupling spring is not stretched by
    in-phase motion, so the in-phase block does not contain k and its Hopf curve must be the line
    V0 = const (checked against the one-parameter bisection at k = 0.5, an independent method).
    Anti-phase: a point in the middle of the continued curve is checked against one-parameter
    continuation in V0 at that point's k (bisection on the eigenvalue count)."""
    import stickslip as ss

    P = Parameters.defaults(system).replace(k=0.03)
    c = continuation(system, P, "V0", 0.036, 0.08, n=23)
    hopf: dict = {}
    for q in c.bifurcations:  # the first of each block (in-phase: V0 = 0.06995, then 0.07285)
        hopf.setdefault(q["subspace"], q)
    opts = ss.CurveOptions(bounds={"V0": (0.036, 0.08), "k": (0.02, 0.5)}, log=("k",))
    inph = ss.continue_hopf(system, P, hopf["in-phase"], ("V0", "k"), options=opts)
    anti = ss.continue_hopf(system, P, hopf["anti-phase"], ("V0", "k"), options=opts)
    assert inph.block == "in-phase" and anti.block == "anti-phase"
    assert inph.values[:, 1].min() < 0.021 and inph.values[:, 1].max() > 0.49
    at_half = next(q for q in continuation(system, P.replace(k=0.5), "V0", 0.06, 0.075, n=4, tol=1e-9).bifurcations
                   if q["subspace"] == "in-phase")
    assert np.max(np.abs(inph.values[:, 0] - at_half["V0"])) < 1e-8
    mid = len(anti.values) // 2
    v0, k = anti.values[mid]
    assert 0.02 < k < 0.5 and np.ptp(anti.values[:, 1]) > 0.02  # a genuine curve in k
    one = [q for q in continuation(system, P.replace(k=float(k)), "V0", v0 - 0.002, v0 + 0.002, n=5,
                                   tol=1e-10).bifurcations if q["subspace"] == "anti-phase"]
    assert len(one) == 1 and abs(one[0]["V0"] - v0) < 1e-8 and abs(one[0]["omega"] - anti.omega[mid]) < 1e-6


def test_paper_model_degenerate_line_at_the_friction_minimum(system):
    """At V0* = sqrt(alpha / (3 beta)) the friction slope -alpha + 3 beta V0^2 vanishes (tanh(V0/eps)
    is saturated), the linearisation is conservative and all four in-phase pairs cross at once.
    Each pair's Hopf curve must be the line V0 = V0* (closed form) and be flagged degenerate."""
    import stickslip as ss

    P = Parameters.defaults(system).replace(k=0.03)
    vstar = float(np.sqrt(P["alpha"] / (3 * P["beta"])))
    rec = next(q for q in continuation(system, P, "V0", 0.03, 0.04, n=3).bifurcations if q["subspace"] == "in-phase")
    assert rec["crossing"] == 8
    opts = ss.CurveOptions(bounds={"V0": (0.03, 0.04), "k": (0.02, 0.05)})
    curve = ss.continue_hopf(system, P, {**rec, "omega": 2 * np.pi * rec["frequencies"][0]}, ("V0", "k"), options=opts)
    assert curve.block == "in-phase" and curve.on_axis >= 4 and "degenerate start" in repr(curve)
    assert np.max(np.abs(curve.values[:, 0] - vstar)) < 1e-6 and np.ptp(curve.values[:, 1]) > 0.02


def test_transverse_chart_of_coupled_stuart_landau_oscillators():
    """z_j' = (1 + i w) z_j - |z_j|^2 z_j + d (1 + i c) (z_k - z_j): the synchronous cycle |z| = 1 does
    not depend on d.  Closed form (derived with z = e^{i w t}, w = z u, u = rho + i theta): the
    transverse block is rho' = -(2 + 2d) rho + 2dc theta, theta' = -2dc rho - 2d theta, trace
    -2 - 4d, determinant 4d (1 + d (1 + c^2)).  With c = 2 the cycle is transversally stable for
    -1/2 < d < -1/5 and d > 0: the determinant vanishes at d = 0 and d = -1/(1 + c^2) (a real
    multiplier through +1) and the trace at d = -1/2 (a complex pair through the circle, since the
    determinant is c^2 - 1 > 0 there)."""
    from stickslip.cycle_chart import transverse_chart
    from stickslip.orbits import periodic_orbit

    x1, y1, x2, y2, w, d, c = sp.symbols("x1 y1 x2 y2 w d c")

    def f(x, y, xo, yo):
        r2, dx, dy = x**2 + y**2, xo - x, yo - y
        return [x - w * y - r2 * x + d * (dx - c * dy), y + w * x - r2 * y + d * (c * dx + dy)]

    s = build_system([x1, y1, x2, y2], f(x1, y1, x2, y2) + f(x2, y2, x1, y1), {w: 1.0, d: 0.1, c: 2.0})
    groups = [["x1", "x2"], ["y1", "y2"]]
    P = Parameters.defaults(s)
    o = periodic_orbit(s, P, [1.0, 0, 1.0, 0], 2 * np.pi, n_segments=2, h=2 * np.pi / 2000, groups=groups)
    tc = transverse_chart(s, P, [o], "d", np.linspace(-0.7, 0.3, 11), name_a="w", groups=groups)
    got = [(q["type"], q["d"]) for q in tc.crossings]
    assert [t for t, _ in got] == ["neimark_sacker", "branch_point", "branch_point"]
    assert np.allclose([v for _, v in got], [-0.5, -0.2, 0.0], atol=2e-6)
    dd = tc.values_b
    want = ((dd > -0.5) & (dd < -0.2)) | (dd > 0)
    assert np.array_equal(tc.outside[0] == 0, want) and tc.in_phase_stable[0]
    assert json.loads(dumps(tc.to_dict()))["crossings"][0]["type"] == "neimark_sacker"


def test_cycle_charts_from_the_chart_of_coupled_stuart_landau_oscillators():
    """As above with z_j' = (mu + i w) z_j - ...: the in-phase Hopf line mu = 0 and the anti-phase
    Hopf line mu = 2d (the origin's anti-phase block is mu - 2d + i (w - 2dc)) bound the chart;
    the cycles |z|^2 = mu born on mu = 0 have the transverse block trace -2 mu - 4d and
    determinant 4d (mu + d (1 + c^2)): with c = 2 the sampled crossings must lie on d = -mu/2
    (a complex pair) and on d = 0 or d = -mu/5 (a real multiplier +1)."""
    from stickslip.cycle_chart import cycle_charts

    x1, y1, x2, y2, mu, w, d, c = sp.symbols("x1 y1 x2 y2 mu w d c")

    def f(x, y, xo, yo):
        r2, dx, dy = x**2 + y**2, xo - x, yo - y
        return [mu * x - w * y - r2 * x + d * (dx - c * dy), mu * y + w * x - r2 * y + d * (c * dx + dy)]

    s = build_system([x1, y1, x2, y2], f(x1, y1, x2, y2) + f(x2, y2, x1, y1), {mu: 0.5, w: 1.0, d: 0.1, c: 2.0})
    groups = [["x1", "x2"], ["y1", "y2"]]
    P = Parameters.defaults(s)
    ch = sync_chart(s, P, "mu", (-0.3, 0.3), "d", (-0.3, 0.3), grid=(5, 5), groups=groups)
    lines = sorted((cv.block, cv.kind) for cv in ch.curves)
    assert lines == [("anti-phase", "hopf"), ("in-phase", "hopf")]
    anti = next(cv for cv in ch.curves if cv.block == "anti-phase")
    assert np.max(np.abs(anti.values[:, 0] - 2 * anti.values[:, 1])) < 1e-9
    out = cycle_charts(s, P, ch, n_values=8, n_segments=1, groups=groups, rtol=1e-4)
    assert len(out) == 1
    tc = out[0]["transverse"]
    assert np.all(tc.in_phase_change < 1e-8)  # d does not act within the synchronisation manifold
    kinds = {q["type"] for q in tc.crossings}
    assert kinds == {"neimark_sacker", "branch_point"}
    for q in tc.crossings:
        m, dv = q["mu"], q["d"]
        target = [-m / 2] if q["type"] == "neimark_sacker" else [0.0, -m / 5]
        assert min(abs(dv - t) for t in target) < 1e-4
    from stickslip.chart_plots import sync_chart_figure

    entry = json.loads(dumps({"branch": out[0]["branch"].to_dict(), "transverse": tc.to_dict()}))
    fig = sync_chart_figure(json.loads(dumps(ch.to_dict())), cycles=[entry])
    marks = [ln for ln in fig.axes[0].lines if ln.get_color() == "tab:green" and ln.get_marker() in ("x", "D")]
    assert len(marks) == len(tc.crossings)


def test_fold_of_cycles_born_at_the_bautin_point_sampled():
    """The same shifted Bautin normal form: its cycles rho^2 = u solve mu + c u - u^2 = 0, so for
    c = b2 - 1/2 > 0 (l1 > 0, past the generalized Hopf point) the subcritical cycles fold at
    c^2 + 4 mu = 0, i.e. b1 = -b2^2 - (b2 - 1/2)^2 / 4 (closed form): the fold-of-cycles curve born
    tangentially at (b1, b2) = (-1/4, 1/2).  Sampled at two values of b2 by cycle continuation
    from the Hopf curve b1 = -b2^2 (not continued in two parameters)."""
    from stickslip.orbits import cycles_from_hopf

    x, y, b1, b2 = sp.symbols("x y b1 b2")
    r2, mu, c = x**2 + y**2, b1 + b2**2, b2 - sp.Rational(1, 2)
    s = build_system([x, y], [mu * x - y + c * x * r2 - x * r2**2, x + mu * y + c * y * r2 - y * r2**2],
                     {b1: -1.0, b2: 0.0})
    for v2 in (0.7, 0.9):
        P = Parameters.defaults(s).replace(b2=v2)
        br = cycles_from_hopf(s, P, "b1", -v2**2, bounds=(-v2**2 - 0.2, -v2**2 + 0.2), n_segments=1)
        folds = [q for q in br.bifurcations if q["type"] == "fold"]
        assert len(folds) == 1 and abs(folds[0]["b1"] - (-v2**2 - (v2 - 0.5) ** 2 / 4)) < 1e-6


def test_the_bautin_point_takes_few_corrections(monkeypatch):
    """The Bautin normal form above (closed form (b1, b2) = (-1/4, 1/2)): l1 is continuous along the
    Hopf curve, so brentq finds its root in at most 8 corrector runs (bisection to the same 1e-12
    took 36) and to 1e-10 of the closed form."""
    from stickslip import codim2

    x, y, b1, b2 = sp.symbols("x y b1 b2")
    r2, mu, c = x**2 + y**2, b1 + b2**2, b2 - sp.Rational(1, 2)
    s = build_system([x, y], [mu * x - y + c * x * r2 - x * r2**2, x + mu * y + c * y * r2 - y * r2**2],
                     {b1: -1.0, b2: 0.0})
    P = Parameters.defaults(s)
    hopf = continuation(s, P, "b1", -1.0, 1.0, n=21, guess=[0.0, 0.0]).bifurcations[0]
    calls, corrected = [0], codim2._Curve.corrected

    def counting(self, *a):
        calls[0] += 1
        return corrected(self, *a)

    monkeypatch.setattr(codim2._Curve, "corrected", counting)
    r = continue_hopf(s, P, hopf, ("b1", "b2"), options=CurveOptions(bounds={"b1": (-3, 1), "b2": (-1.5, 1.5)}))
    gh = [q for q in r.special if q["type"] == "bautin"]
    assert len(gh) == 1 and gh[0]["converged"]
    assert abs(gh[0]["b2"] - 0.5) < 1e-10 and abs(gh[0]["b1"] + 0.25) < 1e-10
    assert 0 < calls[0] <= 8
