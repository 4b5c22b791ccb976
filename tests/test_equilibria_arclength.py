"""Pseudo-arclength continuation of equilibria through a fold (closed form x' = mu - x^2)."""
from __future__ import annotations

import numpy as np
import sympy as sp

from derivation.codegen import build_system
from stickslip.equilibria import continuation, fixed_points
from stickslip.params import Parameters


def test_equilibrium_branch_turns_at_the_fold():
    """x* = +-sqrt(mu): natural steps from mu = 1 down fail past the fold mu = 0; pseudo-arclength
    turns there and comes back on x* = -sqrt(mu) (unstable: eigenvalue -2 x* > 0)."""
    x, mu = sp.symbols("x mu")
    s = build_system([x], [mu - x**2], {mu: 1.0})
    c = continuation(s, Parameters.defaults(s), "mu", 1.0, -1.0, n=11, guess=[1.0])
    folds = [b for b in c.bifurcations if b["type"] == "fold"]
    assert len(folds) == 1 and abs(folds[0]["mu"]) < 1e-9 and folds[0]["method"] == "pseudo-arclength"
    back = [b for b in c.branch if b["x"][0] < -1e-3]
    assert len(back) >= 3 and c.stopped is None
    for b in back:
        assert b["x"][0] == -np.sqrt(b["mu"]) or abs(b["x"][0] + np.sqrt(b["mu"])) < 1e-10
        assert not b["stable"]
    assert "Continuation in mu" in repr(c) and "fold" in repr(c)
    assert "FixedPoint: stable" in repr(fixed_points(s, [1.0], guesses=[np.array([1.0])])[0])


def test_the_fold_is_located_by_few_corrections(monkeypatch):
    """The fold of x' = mu - x^2 - x^3/3 (closed form: d mu/dx = 2x + x^2 = 0 at x = 0, mu = 0),
    reached from mu = 1: brentq on d lambda / ds needs at most 8 corrector runs (bisection to the
    same 1e-10 in arclength took 33), and the fold's mu is exact to round-off (mu is quadratic in
    the arclength there)."""
    from stickslip import equilibria

    x, mu = sp.symbols("x mu")
    s = build_system([x], [mu - x**2 - x**3 / 3], {mu: 1.0})
    calls, inside = [0], [False]
    correct, fold = equilibria._Arclength.correct, equilibria._fold

    def counting(self, *a, **k):
        calls[0] += inside[0]
        return correct(self, *a, **k)

    def counted_fold(*a, **k):
        inside[0] = True
        try:
            return fold(*a, **k)
        finally:
            inside[0] = False

    monkeypatch.setattr(equilibria._Arclength, "correct", counting)
    monkeypatch.setattr(equilibria, "_fold", counted_fold)
    c = continuation(s, Parameters.defaults(s), "mu", 1.0, -1.0, n=11, guess=[1.0])
    folds = [b for b in c.bifurcations if b["type"] == "fold"]
    assert len(folds) == 1 and folds[0]["converged"]
    assert abs(folds[0]["mu"]) < 1e-15
    assert 0 < calls[0] <= 8
