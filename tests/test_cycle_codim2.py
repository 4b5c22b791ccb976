"""Two-parameter continuation of cycle bifurcations (stickslip.cycle_codim2) against closed forms
of small systems built with build_system."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.codim2 import CurveOptions
from stickslip.cycle_codim2 import continue_cycle_bifurcation
from stickslip.errors import ParameterError
from stickslip.orbits import continue_orbit, cycles_from_hopf, periodic_orbit
from stickslip.params import Parameters
from stickslip.support import dumps

GROUPS = [["x1", "x2"], ["y1", "y2"]]


@pytest.fixture(scope="module")
def bautin():
    """r' = r (b1 + b2 r^2 - r^4), theta' = 1 in x, y, and its cycle branch in b1 at b2 = 2 (from
    the subcritical Hopf point b1 = 0 through the fold of cycles at b1 = -1)."""
    x, y, b1, b2 = sp.symbols("x y b1 b2")
    r2 = x**2 + y**2
    g = b1 + b2 * r2 - r2**2
    s = build_system([x, y], [g * x - y, g * y + x], {b1: 0.0, b2: 2.0})
    P = Parameters.defaults(s)
    br = cycles_from_hopf(s, P, "b1", 0.0, bounds=(-1.5, 0.5), h=1e-2, ds=0.01, ds_max=0.1, max_points=100)
    return s, P, br


def _stuart_landau_pair(K: float):
    """z_j' = (1 + i w) z_j - (1 + i c) |z_j|^2 z_j + K (1 + i a) (z_other - z_j), j = 1, 2, in x, y."""
    x1, y1, x2, y2, w, c, k, a = sp.symbols("x1 y1 x2 y2 omega c K a", real=True)

    def osc(x, y, xo, yo):
        z, zo = x + sp.I * y, xo + sp.I * yo
        f = sp.expand((1 + sp.I * w) * z - (1 + sp.I * c) * (x**2 + y**2) * z + k * (1 + sp.I * a) * (zo - z))
        return [sp.re(f), sp.im(f)]

    return build_system([x1, y1, x2, y2], osc(x1, y1, x2, y2) + osc(x2, y2, x1, y1),
                        {w: 1.0, c: -1.2, k: K, a: 0.5})


def test_bautin_fold_of_cycles_is_b1_equals_minus_b2_squared_over_4(bautin):
    """Closed form: the cycles are r^2 = (b2 +- sqrt(b2^2 + 4 b1)) / 2, so they fold where
    b2^2 + 4 b1 = 0, at r^2 = b2 / 2 (b2 > 0), period 2 pi; the fold of the branch at b2 = 2 is
    continued in (b1, b2) both ways to the box."""
    s, P, br = bautin
    i = [q["type"] for q in br.bifurcations].index("fold")
    c = continue_cycle_bifurcation(s, P, (br, i), ("b1", "b2"), kind="fold",
                                   options=CurveOptions(bounds={"b1": (-3, 0), "b2": (0.5, 3)}, ds=0.05, ds_max=0.2))
    b1, b2 = c.values.T
    assert c.kind == "fold" and c.subspace is None and len(b1) >= 8
    assert b2.min() < 0.5 and b2.max() > 3 and all(w.startswith("left the box") for w in c.stopped)
    assert np.max(np.abs(b1 + b2**2 / 4)) < 1e-7
    assert np.max(np.abs(c.period - 2 * math.pi)) < 1e-6
    r2 = np.array([o.x0 @ o.x0 for o in c.orbits])
    assert np.max(np.abs(r2 - b2 / 2)) < 1e-3  # a double root: r^2 to the square root of the location error
    assert np.max(np.abs(c.multiplier - 1)) < 1e-3 and np.max(np.abs(c.test)) < 1e-8
    d = json.loads(dumps(c.to_dict()))
    assert d["kind"] == "fold" and len(d["b1"]) == len(b1) and len(d["multiplier"]) == len(b1)
    assert "fold of cycles in (b1, b2)" in repr(c) and "end: left the box" in repr(c)


def test_transverse_loss_of_coupled_stuart_landau_is_1_plus_ac_plus_K_1_plus_a2():
    """Closed form: on the in-phase cycle |z| = 1, z = exp(i (w - c) t), the difference u = z1 - z2
    in the co-rotating frame, u = (p + i q) exp(i (w - c) t), obeys (p, q)' = A (p, q) with
    A = [[-2 - 2K, 2 K a], [-2 c - 2 K a, -2 K]] (constant), trace -2 - 4K < 0 and det
    4 K (1 + a c + K (1 + a^2)): a real eigenvalue crosses 0, an anti-phase multiplier crosses +1,
    on 1 + a c + K (1 + a^2) = 0 (the Benjamin-Feir-Newell line 1 + a c = 0 as K -> 0), with
    period 2 pi / (w - c).  The crossing located by continue_orbit in a at c = -1.2 (a = 1 for
    K = 0.1) is continued in (a, c)."""
    K = 0.1
    s = _stuart_landau_pair(K)
    P = Parameters.defaults(s)
    o = periodic_orbit(s, P, [1.0, 0.0, 1.0, 0.0], 2 * math.pi / 2.2, groups=GROUPS, h=1e-2)
    br = continue_orbit(s, P, o, "a", stop=1.5, ds=0.05, groups=GROUPS)
    i = [q["transverse"] for q in br.bifurcations].index(True)
    c = continue_cycle_bifurcation(s, P, (br, i), ("a", "c"), groups=GROUPS,
                                   options=CurveOptions(bounds={"a": (0.5, 2.5), "c": (-3, -0.6)}, ds=0.05, ds_max=0.2))
    a, cc = c.values.T
    assert c.kind == "branch_point" and c.transverse and len(a) >= 8
    assert a.min() < 0.5 and a.max() > 2.5
    assert np.max(np.abs(1 + a * cc + K * (1 + a**2))) < 1e-7
    assert np.max(np.abs(c.period - 2 * math.pi / (1 - cc))) < 1e-6  # RK4, h = 1e-2: O(h^4)
    assert np.max(np.abs(c.multiplier - 1)) < 1e-8
    assert np.max(np.abs(cc + 1 / a)) > 0.1  # the K -> 0 line is not this curve



def _three_stuart_landau(nb: dict, K: float):
    """Three of the oscillators of _stuart_landau_pair, z_j coupled to its neighbours ``nb[j]``; the
    system, its defaults, the synchronous cycle and its branch in a (to 1.5) at c = -1.2."""
    x, y = sp.symbols("x1:4", real=True), sp.symbols("y1:4", real=True)
    w, c, k, a = sp.symbols("omega c K a", real=True)
    rhs = []
    for j in range(3):
        z = x[j] + sp.I * y[j]
        f = sp.expand((1 + sp.I * w) * z - (1 + sp.I * c) * (x[j]**2 + y[j]**2) * z
                      + k * (1 + sp.I * a) * sum(x[m] + sp.I * y[m] - z for m in nb[j]))
        rhs.append((sp.re(f), sp.im(f)))
    groups = [("x1", "x2", "x3"), ("y1", "y2", "y3")]
    s = build_system([*x, *y], [f[0] for f in rhs] + [f[1] for f in rhs], {w: 1.0, c: -1.2, k: K, a: 0.5},
                     "three Stuart-Landau oscillators", groups=groups)
    P = Parameters.defaults(s)
    o = periodic_orbit(s, P, [1.0, 1.0, 1.0, 0.0, 0.0, 0.0], 2 * math.pi / 2.2, h=1e-2)
    return s, P, o, continue_orbit(s, P, o, "a", stop=1.5, ds=0.05)


def test_transverse_loss_of_a_chain_of_three_stuart_landau_is_each_laplacian_mode():
    """Three of the oscillators above in a chain (z_1 - z_2 - z_3, each coupled to its neighbours):
    the transverse perturbations split into the path Laplacian's modes, eigenvalues sigma = 1
    ((1, 0, -1)) and 3 ((-1, 2, -1)); mode sigma obeys the pair's A with 2K replaced by sigma K, det
    sigma K (2 (1 + a c) + sigma K (1 + a^2)), so its multiplier crosses +1 on 1 + a c + sigma K (1 + a^2) / 2
    = 0 (the pair: sigma = 2).  Both crossings are located on the branch in a at c = -1.2 and
    continued in (a, c); the synchronous cycle's monodromy is split in the Helmert bases.  Each curve
    follows one mode's multiplier (picked by its pattern across the subsystems): followed by value
    alone, the sigma = 3 curve jumped onto the sigma = 1 curve near a = 1.02, where both sit near +1."""
    K = 0.1
    s, P, o, br = _three_stuart_landau({0: [1], 1: [0, 2], 2: [1]}, K)
    assert o.synchronous and len(o.anti_phase_multipliers) == 4
    found = [q for q in br.bifurcations if q["transverse"]]
    assert [q["type"] for q in found] == ["branch_point", "branch_point"], br.bifurcations
    for q, sigma in zip(found, (1, 3)):  # 1 + a c + sigma K (1 + a^2) / 2 = 0 at c = -1.2
        assert q["a"] == pytest.approx((1.2 - math.sqrt(1.44 - 4 * (sigma * K / 2) * (1 + sigma * K / 2)))
                                       / (sigma * K), abs=1e-6)
    for i, sigma in ((br.bifurcations.index(found[0]), 1), (br.bifurcations.index(found[1]), 3)):
        cur = continue_cycle_bifurcation(s, P, (br, i), ("a", "c"),
                                         options=CurveOptions(bounds={"a": (0.5, 2.5), "c": (-3, -0.6)}, ds=0.05,
                                                              ds_max=0.2))
        aa, cc = cur.values.T
        assert cur.transverse and len(aa) >= 6
        assert np.max(np.abs(1 + aa * cc + sigma * K * (1 + aa**2) / 2)) < 1e-7, sigma
        assert np.max(np.abs(cur.multiplier - 1)) < 1e-8 and not cur.special
        if sigma == 1:  # (1, 0, -1) / sqrt 2: its two largest entries are equal, so its sign is either
            assert abs(cur.mode @ np.array([1, 0, -1])) / math.sqrt(2) > 1 - 1e-6, cur.mode
        else:  # largest entry positive: (-1, 2, -1) / sqrt 6
            assert cur.mode @ np.array([-1, 2, -1]) / math.sqrt(6) > 1 - 1e-6, cur.mode
        assert "mode (" in repr(cur) and json.loads(dumps(cur.to_dict()))["mode"] == pytest.approx(cur.mode.tolist())


def test_a_repeated_transverse_multiplier_is_refused():
    """Three oscillators in a ring (each coupled to both others): the Laplacian's eigenvalue 3 is
    double, so the transverse multipliers come in equal pairs whose eigenvectors have no one
    pattern; following one mode is refused by name (and groups=False for a transverse point too)."""
    s, P, o, br = _three_stuart_landau({0: [1, 2], 1: [0, 2], 2: [0, 1]}, 0.1)
    i = next(j for j, q in enumerate(br.bifurcations) if q["transverse"])
    opts = CurveOptions(bounds={"a": (0.5, 2.5), "c": (-3, -0.6)})
    with pytest.raises(ParameterError, match="is repeated .*allowed: a simple"):
        continue_cycle_bifurcation(s, P, (br, i), ("a", "c"), options=opts)
    with pytest.raises(ParameterError, match="groups=False"):
        continue_cycle_bifurcation(s, P, (br, i), ("a", "c"), options=opts, groups=False)


def _cycle_times_focus(u_part: str):
    """The unit circle r' = r (1 - r^2), theta' = omega (x, y) times u = (z, w) with u = 0 invariant.
    "twist": u' = R(theta/2) diag(L, -1) R(-theta/2) u + (omega/2) J u - |u|^2 u, i.e. v = R(-theta/2) u
    obeys v' = diag(L, -1) v - |v|^2 v, and R(pi) = -I: multipliers -exp(2 pi L / omega) and
    -exp(-2 pi / omega) (the half-twist period doubling, Kuznetsov 3rd ed. sec. 7.3).  "focus":
    u' = [[L, -beta], [beta, L]] u - |u|^2 u (beta = 0.35): a pair exp((L +- i beta) 2 pi / omega).
    "resonant": u' = [[L, -1], [1.5 - omega, L]] u - |u|^2 u: the pair exp((L +- i sqrt(1.5 - omega)) T)
    meets the real axis at +1 at omega = 1.5 (1:1 resonance) and splits into two real ones beyond.
    L = lam - omega + 1, so each crosses the circle on lam = omega - 1, period 2 pi / omega; "disc": the
    focus with L = 1/4 - lam^2 - (omega - 1)^2, an NS curve that is the circle of radius 1/2 about (0, 1)."""
    x, y, z, w, lam, om = sp.symbols("x y z w lam omega")
    r2, u2 = x**2 + y**2, z**2 + w**2
    L = lam - om + 1
    if u_part == "twist":
        a, b = (L - 1) / 2, (L + 1) / 2
        fu = [a * z + b * (x * z + y * w) - om * w / 2 - u2 * z, a * w + b * (y * z - x * w) + om * z / 2 - u2 * w]
    elif u_part == "focus":
        fu = [L * z - 0.35 * w - u2 * z, 0.35 * z + L * w - u2 * w]
    elif u_part == "disc":
        L = sp.Rational(1, 4) - lam**2 - (om - 1) ** 2
        fu = [L * z - 0.35 * w - u2 * z, 0.35 * z + L * w - u2 * w]
    else:
        fu = [L * z - w - u2 * z, (1.5 - om) * z + L * w - u2 * w]
    return build_system([x, y, z, w], [x - om * y - x * r2, om * x + y - y * r2, *fu], {lam: -0.3, om: 1.0})


def _curve(u_part: str, kind: str, omega=(0.8, 1.8), stop: float = 0.3):
    s = _cycle_times_focus(u_part)
    P = Parameters.defaults(s)
    o = periodic_orbit(s, P, [1.0, 0.0, 0.0, 0.0], 2 * math.pi, h=1e-2)
    br = continue_orbit(s, P, o, "lam", stop=stop, ds=0.05)
    i = [q["type"] for q in br.bifurcations].index(kind)
    return continue_cycle_bifurcation(s, P, (br, i), ("lam", "omega"), kind=kind,
                                      options=CurveOptions(bounds={"lam": (-1, 1), "omega": omega}, ds=0.05,
                                                           ds_max=0.2))


@pytest.mark.parametrize("twist, kind", [(True, "period_doubling"), (False, "neimark_sacker")])
def test_period_doubling_and_neimark_sacker_curves_are_lam_equals_omega_minus_1(twist, kind):
    """Closed form (see _cycle_times_focus): the multipliers of the cycle u = 0 cross the unit
    circle at -1 (twist) or as a pair of angle 0.35 T (no twist, no resonance for omega in
    [0.8, 1.8]) on lam = omega - 1, where the period is 2 pi / omega; located on the branch in lam
    at omega = 1, continued in (lam, omega)."""
    c = _curve("twist" if twist else "focus", kind)
    lam, om = c.values.T
    assert c.kind == kind and om.min() < 0.8 and om.max() > 1.8 and len(lam) >= 8
    assert np.max(np.abs(lam - om + 1)) < 1e-8
    assert np.max(np.abs(c.period - 2 * math.pi / om)) < 1e-6  # RK4, h = 1e-2: O(h^4)
    assert np.max(np.abs(np.abs(c.multiplier) - 1)) < 1e-8
    if twist:
        assert np.max(np.abs(c.multiplier + 1)) < 1e-8
    else:
        assert np.max(np.abs(np.angle(c.multiplier) - 0.35 * c.period)) < 1e-6


def test_a_neimark_sacker_curve_stops_where_its_pair_turns_real():
    """The "resonant" factor (see _cycle_times_focus): the NS curve lam = omega - 1 ends at the 1:1
    resonance omega = 1.5, where the critical pair meets the real axis; the continuation says so."""
    c = _curve("resonant", "neimark_sacker")
    lam, om = c.values.T
    assert np.max(np.abs(lam - om + 1)) < 1e-8 and om.min() < 0.8
    assert 1.5 - 1e-3 < om.max() <= 1.5
    assert "no longer there" in c.stopped[-1] and "omega = 1.5" in c.stopped[-1]
    assert abs(np.angle(c.multiplier[np.argmax(om)])) < 0.2  # the pair near +1


def test_strong_resonances_on_neimark_sacker_curves_are_located():
    """Closed form (see _cycle_times_focus): on the NS curve lam = omega - 1 the critical pair is
    exp(+-i theta) with theta = 0.35 T = 0.7 pi / omega ("focus"): 1:3 (theta = 2 pi / 3) at omega = 1.05,
    1:4 (theta = pi / 2) at omega = 1.4.  "resonant": theta = sqrt(1.5 - omega) 2 pi / omega, so mu^3 = 1
    at omega = (-9 + sqrt 135) / 2 and (theta = 4 pi / 3) (-9 + sqrt 297) / 8, mu^4 = 1 at -8 + sqrt 88 and
    (theta = 3 pi / 2) (-16 + sqrt 1120) / 18, and the curve ends at the 1:1 resonance omega = 1.5.  Each is
    refined on the curve (regula falsi on the angle) to 1e-6 of the closed form; the 1:1 end is where
    the curve stops (not refined: the last point before the pair turns real), within 1e-3."""
    c = _curve("focus", "neimark_sacker")
    assert sorted(p["type"] for p in c.special) == ["1:3 resonance", "1:4 resonance"], c.special
    assert sorted(p["omega"] for p in c.special) == pytest.approx([1.05, 1.4], abs=1e-6)
    for p in c.special:
        assert abs(p["lam"] - p["omega"] + 1) < 1e-6 and p["type"] in repr(c)
    r = _curve("resonant", "neimark_sacker")
    want = {"1:3 resonance": [(-9 + 135**0.5) / 2, (-9 + 297**0.5) / 8],
            "1:4 resonance": [-8 + 88**0.5, (-16 + 1120**0.5) / 18], "1:1 resonance": [1.5]}
    for kind, omegas in want.items():
        found = sorted(p["omega"] for p in r.special if p["type"] == kind)
        assert found == pytest.approx(sorted(omegas), abs=1e-6 if kind != "1:1 resonance" else 1e-3), (kind, found)
    assert json.loads(dumps(r.to_dict()))["special"][0]["type"] in want


@pytest.mark.parametrize("weak", [False, True])
def test_a_second_multiplier_crossing_a_curve_is_a_codim2_point(weak):
    """The "focus" cycle times q' = (omega - 1.3) q - q^3: q's multiplier exp((omega - 1.3) 2 pi / omega)
    crosses +1 at omega = 1.3, so the NS curve lam = omega - 1 meets a +1 crossing there (a
    fold-Neimark-Sacker point, lam = 0.3); no other multiplier crosses.  ``weak`` adds a decoupled
    pair p' = (-0.01 +- 0.5 i) p, multipliers inside the circle but nearer it than q's outside one:
    the crossing one is still q's (the nearest of those outside, not of all)."""
    x, y, z, w, q, p1, p2, lam, om = sp.symbols("x y z w q p1 p2 lam omega")
    r2, u2, L = x**2 + y**2, z**2 + w**2, lam - om + 1
    states = [x, y, z, w, q] + ([p1, p2] if weak else [])
    rhs = [x - om * y - x * r2, om * x + y - y * r2, L * z - 0.35 * w - u2 * z, 0.35 * z + L * w - u2 * w,
           (om - 1.3) * q - q**3] + ([-0.01 * p1 - 0.5 * p2, 0.5 * p1 - 0.01 * p2] if weak else [])
    s = build_system(states, rhs, {lam: -0.3, om: 1.0})
    P = Parameters.defaults(s)
    start = [1.0] + [0.0] * (len(states) - 1)
    br = continue_orbit(s, P, periodic_orbit(s, P, start, 2 * math.pi, h=1e-2), "lam", stop=0.3, ds=0.05)
    i = [b["type"] for b in br.bifurcations].index("neimark_sacker")
    c = continue_cycle_bifurcation(s, P, (br, i), ("lam", "omega"), kind="neimark_sacker",
                                   options=CurveOptions(bounds={"lam": (-1, 1), "omega": (0.8, 1.8)}, ds=0.05,
                                                        ds_max=0.2))
    meets = [p for p in c.special if "resonance" not in p["type"]]
    assert [p["type"] for p in meets] == ["fold-Neimark-Sacker"], c.special
    assert meets[0]["omega"] == pytest.approx(1.3, abs=1e-7) and meets[0]["lam"] == pytest.approx(0.3, abs=1e-7)
    assert meets[0]["multiplier"][1] == 0 and meets[0]["multiplier"][0] > 0


def test_a_closed_neimark_sacker_curve_is_closed():
    """The "disc" factor: the NS curve lam^2 + (omega - 1)^2 = 1/4 (closed form) is followed once
    round, from lam = 0.5 at omega = 1, and found closed."""
    c = _curve("disc", "neimark_sacker", omega=(0.4, 1.6), stop=0.7)
    lam, om = c.values.T
    assert c.stopped and c.stopped[0].startswith("closed curve") and len(c.stopped) == 1
    assert np.max(np.abs(lam**2 + (om - 1) ** 2 - 0.25)) < 1e-8
    assert lam.min() < -0.49 and om.min() < 0.51 and om.max() > 1.49  # all the way round

def test_codim2_points_are_named_by_the_two_multipliers_on_the_circle():
    """The names of :func:`_meeting`: the curve's own bifurcation and the second multiplier's, a +1
    of the anti-phase block being a branch point (Kuznetsov 3rd ed. sec. 10.3's codim-2 cycle points)."""
    from stickslip.cycle_codim2 import _meeting

    assert _meeting("fold", "-1", "in_phase") == "fold-flip"
    assert _meeting("neimark_sacker", "+1", None) == "fold-Neimark-Sacker"
    assert _meeting("neimark_sacker", "+1", "anti_phase") == "branch point-Neimark-Sacker"
    assert _meeting("branch_point", "+1", "in_phase") == "fold-branch point"
    assert _meeting("neimark_sacker", "pair", "in_phase") == "double Neimark-Sacker"
    assert _meeting("period_doubling", "pair", None) == "flip-Neimark-Sacker"
    assert _meeting("branch_point", "+1", "anti_phase") == "double branch point"


def test_bad_input(bautin):
    s, P, br = bautin
    i = [q["type"] for q in br.bifurcations].index("fold")
    with pytest.raises(ParameterError, match="branch_point="):
        continue_cycle_bifurcation(s, P, br, ("b1", "b2"))
    with pytest.raises(ParameterError, match="index=7"):
        continue_cycle_bifurcation(s, P, (br, 7), ("b1", "b2"))
    with pytest.raises(ParameterError, match="kind='neimark_sacker'"):
        continue_cycle_bifurcation(s, P, (br, i), ("b1", "b2"), kind="neimark_sacker")
    with pytest.raises(ParameterError, match="names="):
        continue_cycle_bifurcation(s, P, (br, i), ("b1", "b1"))


@pytest.mark.slow
def test_paper_neimark_sacker_curves(system):
    """The paper model: the synchronous cycles born at V0 = 0.0728536 (k = 0.025) have a transverse
    (anti-phase) Neimark-Sacker point; its curve in (V0, k) is checked at three of its points by
    plain shooting at k (1 -+ 1e-4) (an independent solve: the anti-phase pair must be inside on one
    side and outside on the other) and at h / 2 (|mu| = 1 to 1e-5).  The in-phase NS point is on a line
    V0 = const, because the in-phase block does not contain k (the coupling spring is not stretched
    in phase)."""
    p = Parameters.paper(V0=0.0728536, k=0.025)
    br = cycles_from_hopf(system, p, "V0", 0.0728536, bounds=(0.06, 0.08), n_segments=4)
    kinds = [(b["type"], b["subspace"]) for b in br.bifurcations]
    i = kinds.index(("neimark_sacker", "anti_phase"))
    opts = CurveOptions(bounds={"V0": (0.0728, 0.08), "k": (0.018, 0.032)}, log=("k",), ds=0.05, ds_max=0.15,
                        tol=1e-9)
    c = continue_cycle_bifurcation(system, p, (br, i), ("V0", "k"), options=opts)
    assert c.transverse and c.kind == "neimark_sacker" and len(c.values) >= 6
    assert c.values[:, 1].min() < 0.018 and c.values[:, 0].max() > 0.08  # through the box's bottom and right side
    assert all(w.startswith("left the box") for w in c.stopped)
    for j in (1, len(c.values) // 2, len(c.values) - 2):
        v, k = c.values[j]
        o = c.orbits[j]
        outside = []
        for f in (1 - 1e-4, 1 + 1e-4):
            q = periodic_orbit(system, p.replace(V0=v, k=k * f), o.segments, o.period, n_segments=4, h=o.h, tol=1e-9)
            outside.append(int(np.sum(np.abs(q.anti_phase_multipliers) > 1)))
        assert sorted(outside) == [0, 2], (v, k, outside)
        half = periodic_orbit(system, p.replace(V0=v, k=k), o.segments, o.period, n_segments=4, h=o.h / 2, tol=1e-9)
        assert abs(np.max(np.abs(half.anti_phase_multipliers)) - 1) < 1e-5
    j = kinds.index(("neimark_sacker", "in_phase"))
    line = continue_cycle_bifurcation(system, p, (br, j), ("V0", "k"),
                                      options=CurveOptions(bounds={"V0": (0.07, 0.08), "k": (0.02, 0.03)}, tol=1e-9))
    assert line.subspace == "in_phase" and len(line.values) >= 3
    assert np.ptp(line.values[:, 0]) < 1e-12 and np.ptp(line.values[:, 1]) > 0.01
