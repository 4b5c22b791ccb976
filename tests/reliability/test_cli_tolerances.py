"""Issue 20: ``stickslip continuation --cycles`` takes ``--tol`` (before: ignored with --cycles)."""
from __future__ import annotations

import json

import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.cli import main
from stickslip.errors import ParameterError
from stickslip.orbits import bifurcation_branches, branches
from stickslip.params import Parameters


@pytest.fixture(scope="module")
def bautin():
    """r' = r (mu + 2 r^2 - r^4), theta' = 1: subcritical Hopf at mu = 0, fold of cycles at mu = -1."""
    x, y, mu = sp.symbols("x y mu")
    r2 = x**2 + y**2
    g = mu + 2 * r2 - r2**2
    return build_system([x, y], [g * x - y, g * y + x], {mu: 0.0})


def _argv(system, *extra):
    return ["continuation", "--model", str(system.folder), "--param", "mu", "--from", "-1.5", "--to", "0.5",
            "--n", "9", "--cycles", "--json", *extra]


def test_continuation_cycles_passes_tol_to_every_branch(bautin, monkeypatch, capsys):
    """The tolerance reaches the equilibrium branch and the cycle branch (spied on), and the fold of
    cycles is where the closed form puts it (mu = -1, to the tolerance's order)."""
    seen = []
    follow = branches._follow
    monkeypatch.setattr(branches, "_follow", lambda *a, **kw: seen.append(kw) or follow(*a, **kw))
    assert main(_argv(bautin, "--tol", "1e-5")) == 0
    out = json.loads(capsys.readouterr().out)
    assert seen and all(kw["tol_param"] == 1e-5 and kw["tol_s"] == 1e-5 for kw in seen)
    [fold] = [b for b in out["bifurcations"] if b["type"] == "fold"]
    assert abs(fold["mu"] + 1) < 1e-4


def test_without_tol_the_cycle_defaults_are_kept(bautin, monkeypatch, capsys):
    seen = []
    follow = branches._follow
    monkeypatch.setattr(branches, "_follow", lambda *a, **kw: seen.append(kw) or follow(*a, **kw))
    assert main(_argv(bautin)) == 0
    assert seen and all(kw["tol_param"] == 1e-7 and kw["tol_s"] == 1e-9 for kw in seen)


@pytest.mark.parametrize("tol", [0.0, -1.0, float("nan")])
def test_a_bad_tol_is_a_clear_error(bautin, tol, capsys):
    with pytest.raises(ParameterError, match=f"location_tol={tol!r} is invalid"):
        bifurcation_branches(bautin, Parameters.defaults(bautin), "mu", -1.5, 0.5, n=9, location_tol=tol)
    assert main(_argv(bautin, "--tol", str(tol))) == 2
    assert "tol=" in capsys.readouterr().err
