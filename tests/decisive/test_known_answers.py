"""Acceptance tests of the decisive labeller (issue 19, :func:`stickslip.regime`) on systems whose
answer is known: each label is checked against a closed form or a published value, never against
the labeller itself."""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.motion import decide_starts, regime


@pytest.fixture(scope="module")
def stuart_landau():
    """Two uncoupled Stuart-Landau oscillators z' = (1 + i w - |z|^2) z: unit circles, frequencies w1, w2."""
    x1, y1, x2, y2, w1, w2 = sp.symbols("x1 y1 x2 y2 w1 w2")
    r1, r2 = x1**2 + y1**2, x2**2 + y2**2
    return build_system([x1, y1, x2, y2], [(1 - r1) * x1 - w1 * y1, (1 - r1) * y1 + w1 * x1,
                                           (1 - r2) * x2 - w2 * y2, (1 - r2) * y2 + w2 * x2],
                        {w1: 1.0, w2: 31 / 30}, "two Stuart-Landau oscillators")


def test_lorenz_r28_is_chaotic(lorenz):
    """Lorenz at r = 28: lambda1 = 0.9056 (Sprott, Chaos and Time-Series Analysis, 2003, Table A.1:
    0.9056, 0, -14.5723)."""
    res = regime(lorenz, {"r": 28.0}, x0=[1.0, 1.0, 1.0], budget=2000.0, window=100.0, h=0.005,
                 section=("z", 27.0, -1, "x"), tol=0.01)
    assert res.regime == "chaotic", res
    assert res.exponents["values"][0] == pytest.approx(0.9056, abs=4 * res.exponents["stderr"][0] + 0.01)
    assert res.exponents["values"][2] == pytest.approx(-14.5723, abs=0.05)


def test_lorenz_r23_transient_chaos_ends_on_the_fixed_points(lorenz):
    """Lorenz at r = 23 (below r = 24.06, where the chaotic attractor is born): chaos is transient and
    every start ends on C+ or C- = (+-sqrt(b (r - 1)), +-sqrt(b (r - 1)), r - 1)."""
    res = regime(lorenz, {"r": 23.0}, x0=[10.0, -10.0, 10.0], budget=2000.0, window=20.0, h=0.005,
                 section=("z", 22.0, -1, "x"), tol=0.01, perturbation=1e-3)
    assert res.regime == "transient" and res.label.attractor == "fixed point", res
    c = math.sqrt(8 / 3 * 22)
    ends = [m for m in res.members if m["settled"]]
    assert len(ends) >= 5
    for m in ends:
        assert m["attractor"] == "fixed point", m
        assert min(np.max(np.abs(np.asarray(m["place"]) - [s * c, s * c, 22.0])) for s in (1, -1)) < 1e-8
    assert "chaotic transient, not a chaotic attractor" in res.label.basis


def test_commensurate_oscillators_are_periodic_with_30_crossings(stuart_landau):
    """w2 / w1 = 31 / 30: the motion on the torus closes after 30 turns of oscillator 1 (T = 60 pi),
    i.e. 30 crossings of its section per period."""
    res = regime(stuart_landau, {"w1": 1.0, "w2": 31 / 30}, x0=[1.0, 0.0, 0.0, 1.0], budget=20000.0, window=2000.0,
                 h=0.01, section=("y1", 0.0, +1, "x2"), tol=1e-3, members=4)
    assert res.regime == "periodic", res
    assert res.groups[0]["period"] == pytest.approx(60 * math.pi, rel=1e-6)
    assert "period-30" in res.label.text


def test_golden_ratio_oscillators_are_quasi_periodic(stuart_landau):
    """w2 / w1 = golden ratio: no recurrence, two zero exponents, lines at w1 / 2 pi and w2 / 2 pi."""
    phi = (1 + math.sqrt(5)) / 2
    res = regime(stuart_landau, {"w1": 1.0, "w2": phi}, x0=[1.0, 0.0, 0.0, 1.0], budget=20000.0, window=2000.0,
                 h=0.01, section=("y1", 0.0, +1, "x2"), tol=1e-3, members=4)
    assert res.regime == "quasi-periodic", res
    pair = sorted(float(f) for f in res.label.basis.split("f1, f2 = [")[1].split("]")[0].split(","))
    assert pair == pytest.approx([1 / (2 * math.pi), phi / (2 * math.pi)], rel=2e-3)


def test_growing_oscillation_is_unbounded():
    """x' = 0.01 x - y, y' = x + 0.01 y: r(t) = r0 e^(0.01 t) leaves the box |x_i| <= 1e3 at t = ln(1e3)/0.01 ~ 691
    (the growth is an escape from the origin at its eigenvalue's rate, which rule 1 reads first)."""
    x, y, a = sp.symbols("x y a")
    sysm = build_system([x, y], [a * x - y, x + a * y], {a: 0.01}, "growing oscillation")
    res = regime(sysm, {"a": 0.01}, x0=[1.0, 0.0], budget=5000.0, window=200.0, h=0.01, section=("y", 0.0, +1, "x"),
                 members=4)
    assert res.regime == "unbounded", res
    for m in res.members:
        assert 691 * 0.9 < m["settled_at"] <= 691 * 2 + 200  # left the box in the window holding t ~ 691


def test_a_models_stated_box_decides_where_growth_is_unbounded():
    """The same growing oscillation built with ``box=20``: r0 e^(0.01 t) = 20 at t = ln(20)/0.01 ~ 300, so
    every member leaves the model's own box by the window holding t ~ 300 (the default box), and the
    label gives the peaks per window that grew there; an explicit ``box=`` still overrides it."""
    x, y, a = sp.symbols("x y a")
    sysm = build_system([x, y], [a * x - y, x + a * y], {a: 0.01}, "growing oscillation, box 20", box=20.0)
    assert sysm.box == 20.0
    res = regime(sysm, {"a": 0.01}, x0=[1.0, 0.0], budget=5000.0, window=100.0, h=0.01, section=("y", 0.0, +1, "x"),
                 members=4)
    assert res.regime == "unbounded" and "max abs(x_i) <= 20 by" in res.label.text, res
    peaks = [float(v) for v in res.label.basis.split("per window ")[1].split(";")[0].split(" -> ")]
    assert peaks == sorted(peaks) and peaks[-1] > 20 >= peaks[-2], peaks  # grew window by window, past the box
    assert res.meta["box"] == 20.0
    for m in res.members:
        assert 300 * 0.9 < m["settled_at"] <= 300 * 2 + 100
    wide = regime(sysm, {"a": 0.01}, x0=[1.0, 0.0], budget=5000.0, window=100.0, h=0.01,
                  section=("y", 0.0, +1, "x"), members=4, box=1e3)
    assert wide.regime == "unbounded" and "max abs(x_i) <= 1000 by" in wide.label.text and wide.meta["box"] == 1e3
    assert all(691 * 0.9 < m["settled_at"] for m in wide.members)


def test_the_paper_models_box_is_stated_in_its_manifest(system):
    """The paper model states its scale (derivation.codegen.PAPER_BOX = 10): its manifest carries it and
    the labeller's default box is it; a bad box is refused by name before any generation."""
    from derivation.codegen import PAPER_BOX
    from stickslip.errors import ModelError

    assert system.box == PAPER_BOX == system.manifest["box"] == 10.0
    ctx = decide_starts(system, {"V0": 0.02}, [np.zeros(system.n_states)], budget=1.0, window=1.0)[0]
    assert ctx.box == 10.0  # the labeller's default is the model's box
    x, a = sp.symbols("x a")
    for bad in (0.0, -1.0, float("nan"), "10"):
        with pytest.raises(ModelError, match=f"box={bad!r} is invalid"):
            build_system([x], [-a * x], {a: 1.0}, "bad box", box=bad)


def test_rossler_hyperchaos_has_two_positive_exponents():
    """Roessler's hyperchaos (1979): x' = -y - z, y' = x + 0.25 y + w, z' = 3 + x z, w' = -0.5 z + 0.05 w,
    lambda = 0.112, 0.019, 0, -25.188 (Wolf, Swift, Swinney, Vastano, Physica D 16 (1985) 285, Table 1)."""
    x, y, z, w, a, b, c, d = sp.symbols("x y z w a b c d")
    ros = build_system([x, y, z, w], [-y - z, x + a * y + w, b + x * z, -c * z + d * w],
                       {a: 0.25, b: 3.0, c: 0.5, d: 0.05}, "Roessler hyperchaos")
    res = regime(ros, None, x0=[-10.0, -6.0, 0.0, 10.0], budget=20000.0, window=1000.0, h=0.01,
                 section=("x", 0.0, +1, "y"), tol=2e-3)
    assert res.regime == "hyperchaotic", res
    lam, se = res.exponents["values"], res.exponents["stderr"]
    assert lam[0] == pytest.approx(0.112, abs=max(4 * se[0], 0.01))
    assert lam[1] == pytest.approx(0.019, abs=max(4 * se[1], 0.005))
    assert lam[1] > 4 * se[1]


def test_batch_and_single_paths_agree_within_their_errors(lorenz):
    """The same chaotic case through two paths that differ by round-off (an 8-member ensemble and a
    4-member one with other perturbations): the same label, exponents within the stated errors."""
    kw = dict(x0=[1.0, 1.0, 1.0], budget=2000.0, window=100.0, h=0.005, section=("z", 27.0, -1, "x"), tol=0.01)
    a = regime(lorenz, {"r": 28.0}, **kw)
    b = regime(lorenz, {"r": 28.0}, members=4, seed=7, **kw)
    assert a.regime == b.regime == "chaotic"
    da, db = a.exponents, b.exponents
    assert abs(da["values"][0] - db["values"][0]) <= 4 * math.hypot(da["stderr"][0], db["stderr"][0])


def test_a_step_outside_rk4s_stability_region_is_refined_not_labelled():
    """x'' + 0.1 x' + x = 0 beside z' = -K sin z with K = 4000: at h = 1e-3, h K = 4 is outside RK4's
    real stability interval (2.785), and the RK4 map keeps z bouncing (a bounded numerical motion,
    flagged: not decided).  regime() starts again at h / 2 (h K = 2: inside), where the motion is the
    closed form's: at rest at the origin, converging at Re lambda = -0.05; max_refine=1 keeps h and
    flags the label, unless CVODES (adaptive BDF: its own steps) checks it from the start: then the
    closed form's rest is the label, by CVODES, unflagged."""
    x, v, z, K = sp.symbols("x v z K")
    s = build_system([x, v, z], [v, -0.1 * v - x, -K * sp.sin(z)], {K: 4000.0}, "stiff_sine")
    kw = dict(x0=[1.0, 0.0, 0.5], budget=400.0, window=50.0, members=4, section=("v", 0.0, -1, "x"))
    kept = regime(s, None, max_refine=1, cvodes_check=False, **kw)
    assert kept.label.flagged and kept.regime != "fixed point" and kept.meta["step"] is None
    assert "cvodes" not in kept.meta
    checked = regime(s, None, max_refine=1, **kw)
    assert checked.regime == "fixed point" and not checked.label.flagged, checked.label
    assert checked.label.text.endswith("by CVODES") and "-5.0" in checked.label.text
    assert checked.meta["cvodes"]["decided"] and "left RK4's stability region" in checked.label.basis
    r = regime(s, None, **kw)
    assert r.regime == "fixed point" and not r.label.flagged, r.label
    assert r.meta["step"]["h"] == 5e-4 and "left RK4's stability region" in r.label.basis
    assert "-5.0" in r.label.text  # converging at -5.0e-02 per tau, the closed form's rate
