"""Acceptance tests of the attractor search (issue 23, :func:`stickslip.basins.attractors`) on
systems whose basins are known in closed form; each start's class is checked against the closed
form (or an independent SciPy integration), never against the labeller itself."""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from derivation.codegen import build_system
from stickslip.basins import attractors, wilson_interval
from stickslip.errors import StickSlipError


def _by_member(res) -> dict:
    return {i: a for a in res.attractors for i in a.members}


@pytest.fixture(scope="module")
def duffing():
    x, v, d = sp.symbols("x v d")
    return build_system([x, v], [v, -d * v + x - x**3], {d: 0.15}, "Duffing")


def test_duffing_two_wells_by_start(duffing):
    """x'' + 0.15 x' - x + x^3 = 0: stable equilibria (+-1, 0).  Every start's well is checked
    against SciPy's LSODA run of the same start to t = 200 (an independent integrator); the
    (x, v) -> (-x, -v) symmetry of the box makes the two fractions equal within their intervals."""
    res = attractors(duffing, None, starts={"x": (-2, 2), "v": (-2, 2)}, n=64, budget=2000.0, window=100.0,
                     h=0.01, section=("v", 0.0, -1, "x"), tol=1e-3, seed=3)
    wells = [a for a in res.attractors if a.is_attractor]
    assert len(wells) == 2 and sum(a.count for a in wells) == 64, res
    assert sorted(round(float(a.place[0]), 9) for a in wells) == [-1.0, 1.0]
    lo = max(a.interval[0] for a in wells)
    assert all(a.fraction >= lo - 1e-12 or a.interval[1] >= lo for a in wells)
    rng = np.random.default_rng(3)  # the sampler's draw: one column per boxed state, in the box's order
    starts = np.column_stack([rng.uniform(-2, 2, 64), rng.uniform(-2, 2, 64)])
    by = _by_member(res)
    for i, x0 in enumerate(starts):
        ref = solve_ivp(lambda t, y: [y[1], -0.15 * y[1] + y[0] - y[0] ** 3], (0, 200), x0, method="LSODA",
                        rtol=1e-10, atol=1e-12).y[0, -1]
        assert by[i].place[0] == pytest.approx(np.sign(ref), abs=1e-9), (i, x0)


def test_subcritical_hopf_basin_is_the_disc_inside_the_unstable_cycle():
    """r' = mu r + r^3 - r^5 (mu = -0.2), theta' = 1: stable r = 0, unstable cycle at
    r_u^2 = (1 - sqrt(1 + 4 mu)) / 2, stable cycle r_s^2 = (1 + sqrt(1 + 4 mu)) / 2, period 2 pi.
    Starts with r0 < r_u end at the origin, the others on the cycle; the fraction of the box
    [-1, 1]^2 is pi r_u^2 / 4 = 0.2171."""
    x, y, mu = sp.symbols("x y mu")
    g = mu + (x**2 + y**2) - (x**2 + y**2) ** 2
    sysm = build_system([x, y], [g * x - y, g * y + x], {mu: -0.2}, "subcritical Hopf")
    res = attractors(sysm, None, starts={"x": (-1, 1), "y": (-1, 1)}, n=128, budget=2000.0, window=100.0, h=0.01,
                     section=("y", 0.0, +1, "x"), tol=1e-3, seed=1)
    ru2 = (1 - math.sqrt(1 + 4 * -0.2)) / 2
    kinds = {a.kind: a for a in res.attractors}
    assert set(kinds) == {"fixed point", "periodic"}, res
    assert kinds["periodic"].period == pytest.approx(2 * math.pi, rel=1e-8)
    lo, hi = kinds["fixed point"].interval
    assert lo <= math.pi * ru2 / 4 <= hi
    rng = np.random.default_rng(1)
    starts = np.column_stack([rng.uniform(-1, 1, 128), rng.uniform(-1, 1, 128)])
    by = _by_member(res)
    for i, (a, b) in enumerate(starts):
        if abs(a * a + b * b - ru2) > 1e-3:  # away from the separatrix
            assert by[i].kind == ("fixed point" if a * a + b * b < ru2 else "periodic"), (i, a, b)


def test_divergence_is_its_own_class():
    """x' = x^2 - 1, y' = -y: x0 < 1 goes to x = -1, x0 > 1 blows up at finite time; from x0 in
    [-3, 3] a third diverges.  "unbounded" is its own class, never an attractor."""
    x, y, c = sp.symbols("x y c")
    sysm = build_system([x, y], [x**2 - c, -y], {c: 1.0}, "blow-up")
    res = attractors(sysm, None, starts={"x": (-3, 3), "y": (-1, 1)}, n=64, budget=200.0, window=20.0, h=0.01,
                     section=("y", 0.0, +1, "x"), tol=1e-3, seed=2)
    by = _by_member(res)
    xs = np.random.default_rng(2).uniform(-3, 3, 64)  # the first column drawn (box order: x, then y)
    for i in range(64):
        assert by[i].kind == ("unbounded" if xs[i] > 1 else "fixed point"), (i, xs[i])
    unb = next(a for a in res.attractors if a.kind == "unbounded")
    assert not unb.is_attractor and unb.interval[0] <= 1 / 3 <= unb.interval[1]


def test_lorenz_r28_one_chaotic_attractor(lorenz):
    """r = 28: one chaotic attractor, fraction 1; lambda1 = 0.9056 (Sprott 2003, Table A.1), from
    the exponents of 8 of its 32 starts (EXPONENT_MEMBERS: one SIMD block runs them for the set)."""
    res = attractors(lorenz, {"r": 28.0}, starts={"x": (-20, 20), "y": (-20, 20), "z": (0, 40)}, n=32,
                     budget=1000.0, window=50.0, h=0.005, section=("z", 27.0, -1, "x"), tol=0.01)
    assert [a.kind for a in res.attractors] == ["chaotic"] and res.attractors[0].fraction == 1.0, res
    assert res.attractors[0].exponents[0] == pytest.approx(0.9056, abs=0.03)
    assert "ensemble of 8," in res.attractors[0].basis, res.attractors[0].basis


def test_lorenz_r23_two_fixed_points_after_transient_chaos(lorenz):
    """r = 23 (below 24.06): chaos is transient; the starts end on C+ or C- =
    (+-sqrt(b (r - 1)), +-sqrt(b (r - 1)), r - 1), by the symmetry (x, y) -> (-x, -y) about half each."""
    res = attractors(lorenz, {"r": 23.0}, starts={"x": (-20, 20), "y": (-20, 20), "z": (0, 40)}, n=32,
                     budget=2000.0, window=50.0, h=0.005, section=("z", 22.0, -1, "x"), tol=0.01)
    c = math.sqrt(8 / 3 * 22)
    fps = [a for a in res.attractors if a.kind == "fixed point"]
    assert len(fps) == 2 and sum(a.count for a in fps) == 32, res
    assert sorted(round(float(a.place[0]), 6) for a in fps) == [round(-c, 6), round(c, 6)]
    assert all(a.interval[0] <= 0.5 <= a.interval[1] for a in fps)
    assert sum(a.after_chaos for a in fps) >= 16 and all(a.exponents is None for a in fps)  # transients, counted


def test_wilson_interval_matches_the_closed_form():
    """Wilson score interval, z = 1.959964: for 5 of 20, centre (k + z^2/2) / (n + z^2)."""
    z = 1.959963984540054
    k, n = 5, 20
    centre = (k + z * z / 2) / (n + z * z)
    half = z * math.sqrt(k * (n - k) / n + z * z / 4) / (n + z * z)
    assert wilson_interval(k, n) == pytest.approx((centre - half, centre + half), rel=1e-9)


@pytest.mark.parametrize("kw, word", [
    (dict(starts={"nope": (0, 1)}), "nope"), (dict(starts={"x": (1, 0)}), "high > low"),
    (dict(n=0), "n=0"), (dict(size=-1.0), "size"), (dict(symmetry="sideways"), "symmetry"),
    (dict(starts=np.zeros((3, 5))), "shape"), (dict(budget=0.0), "budget"), (dict(around="one"), "around")])
def test_bad_input_is_refused_before_any_work(duffing, kw, word):
    with pytest.raises(StickSlipError, match=word):
        attractors(duffing, None, **{"h": 0.01, "section": ("v", 0.0, -1, "x"), **kw})


def test_one_slowly_mixing_set_is_one_class_by_the_standard_errors_of_its_averages():
    """Windows of one Ornstein-Uhlenbeck process (correlation time 200 samples, 20,000 samples: the
    time averages' standard error is ~0.14 standard deviations, sqrt(2 tau / N)) differ by more than a
    quarter of a standard deviation in 8 of 20 pairs here: by spreads alone they would be two chaotic
    sets.  Within CONFIDENCE standard errors of their block means every pair is one set, while the
    same process shifted by one standard deviation is never merged with it."""
    from scipy.signal import lfilter

    from stickslip.motion import FEATURE_MATCH, _block_se, feature_distance

    rng = np.random.default_rng(1)
    a = math.exp(-1 / 200)

    def ou(shift=0.0):
        return lfilter([math.sqrt(1 - a * a)], [1, -a], rng.normal(size=(20000, 3)), axis=0) + shift

    def dist(x, y, se=True):
        return feature_distance(x.mean(0), x.std(0), y.mean(0), y.std(0),
                                *((_block_se(x), _block_se(y)) if se else (None, None)))

    pairs = [(ou(), ou(), ou(1.0)) for _ in range(20)]
    assert sum(dist(x, y, se=False) > FEATURE_MATCH for x, y, _ in pairs) >= 4  # spreads alone split them
    assert all(dist(x, y) <= FEATURE_MATCH for x, y, _ in pairs)
    assert all(dist(x, z) > FEATURE_MATCH for x, _, z in pairs)


def test_a_class_undecided_for_rk4s_step_is_checked_by_cvodes():
    """x'' + 0.1 x' + x = 0 beside z' = -4000 sin z at h = 1e-3 (h K = 4, outside RK4's stability
    interval): the RK4 windows stay undecided, flagged; CVODES from the first such start finds the
    closed form's rest (converging at Re lambda = -0.05), said in the class's label and ``meta``,
    and the class stays undecided (one start is not a basin).  Without a flag, or by default
    (``cvodes_check=False``), no check runs."""
    x, v, z, K = sp.symbols("x v z K")
    s = build_system([x, v, z], [v, -0.1 * v - x, -K * sp.sin(z)], {K: 4000.0}, "stiff_sine")
    starts = np.array([[1.0, 0.0, 0.5], [0.5, 0.0, 0.3]])
    res = attractors(s, None, starts=starts, budget=400.0, window=50.0, section=("v", 0.0, -1, "x"), cvodes_check=True)
    (a,) = res.attractors
    assert a.kind == "undecided" and a.count == 2
    check = res.meta["cvodes"]
    assert check["start"] == 0 and check["settled"] and check["label"].startswith("fixed point (converging at -5.0")
    assert "CVODES from sampled start 0: fixed point" in a.label
    calm = attractors(s, {"K": 100.0}, starts=starts, budget=400.0, window=50.0, section=("v", 0.0, -1, "x"),
                      cvodes_check=True)
    assert calm.meta["cvodes"] is None and calm.attractors[0].kind == "fixed point"
    off = attractors(s, None, starts=starts, budget=400.0, window=50.0, section=("v", 0.0, -1, "x"))
    assert off.meta["cvodes"] is None and "CVODES" not in off.attractors[0].label
