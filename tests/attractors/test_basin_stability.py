"""Basin stability of synchronisation (issue 23, :func:`stickslip.basins.sync_basin_stability`) on
two identical diffusively coupled Stuart-Landau oscillators z' = (1 + i w - |z|^2) z + c (z' - z),
whose answer is known in closed form: the in-phase orbit z1 = z2 (|z| = 1, T = 2 pi / w) is
transversally stable for c > 0 (transverse Floquet exponent -2c) and globally attracting off a
null set, and unstable for c < 0, where the anti-phase orbit z2 = -z1 (|z|^2 = 1 - 2c) attracts."""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.basins import attractors, sync_basin_stability
from stickslip.errors import ModelError, StickSlipError

OPTS = dict(budget=2000.0, window=100.0, h=0.01, section=("y1", 0.0, +1, "x1"), tol=1e-3)


def _field(c):
    x1, y1, x2, y2, w = sp.symbols("x1 y1 x2 y2 w")
    r1, r2 = x1**2 + y1**2, x2**2 + y2**2
    return [x1, y1, x2, y2], [(1 - r1) * x1 - w * y1 + c * (x2 - x1), (1 - r1) * y1 + w * x1 + c * (y2 - y1),
                              (1 - r2) * x2 - w * y2 + c * (x1 - x2), (1 - r2) * y2 + w * x2 + c * (y1 - y2)], w


@pytest.fixture(scope="module")
def pair():
    c = sp.Symbol("c")
    states, f, w = _field(c)
    return build_system(states, f, {c: 0.1, w: 1.0}, "coupled Stuart-Landau", groups=[("x1", "x2"), ("y1", "y2")])


def test_in_phase_orbit_has_basin_stability_one_for_attractive_coupling(pair):
    res = sync_basin_stability(pair, {"c": 0.1}, size=[0.1, 1.0], n=16, around=[1.0, 0.0, 1.0, 0.0], **OPTS)
    assert res.reference.kind == "periodic" and res.reference.period == pytest.approx(2 * math.pi, rel=1e-8)
    assert res.reference.synchronous and res.reference.transverse == "stable", res
    assert [r["returned"] for r in res.rows] == [16, 16], res


def test_repulsive_coupling_sends_every_perturbation_to_the_anti_phase_orbit(pair):
    res = sync_basin_stability(pair, {"c": -0.1}, size=0.1, n=16, around=[1.0, 0.0, 1.0, 0.0], **OPTS)
    assert res.reference.transverse == "unstable" and res.rows[0]["returned"] == 0, res
    assert res.rows[0]["interval"][1] < 0.25
    anti = attractors(pair, {"c": -0.1}, starts=np.array([[1.0, 0.0, 0.9, 0.1]]), **OPTS).attractors[0]
    assert anti.kind == "periodic" and anti.synchronous is False
    x = anti.point
    assert x[2:] == pytest.approx(-x[:2], abs=1e-5) and float(x[:2] @ x[:2]) == pytest.approx(1.2, abs=1e-5)


def test_groups_must_describe_identical_subsystems():
    """A swap that does not commute with the field (unequal frequencies) is refused at build time."""
    c, w2 = sp.symbols("c w2")
    states, f, w = _field(c)
    f[3] = f[3].subs(w, w2)
    f[2] = f[2].subs(w, w2)
    with pytest.raises(ModelError, match="not identical"):
        build_system(states, f, {c: 0.1, w: 1.0, w2: 1.1}, "detuned", groups=[("x1", "x2"), ("y1", "y2")])
    with pytest.raises(ModelError, match="disjoint lists"):
        build_system(states, f, {c: 0.1, w: 1.0, w2: 1.1}, "bad", groups=[("x1", "zz")])


def test_basin_stability_needs_a_synchronous_start(pair):
    with pytest.raises(StickSlipError, match="exactly synchronous"):
        sync_basin_stability(pair, {"c": 0.1}, around=[1.0, 0.0, 0.5, 0.0], **OPTS)
