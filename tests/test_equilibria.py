"""Fixed points, eigenvalues, the in-phase / anti-phase split and continuation."""
from __future__ import annotations

import json

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.cli import main
from stickslip.equilibria import continuation, fixed_points
from stickslip.errors import ParameterError, StateError
from stickslip.params import Parameters


@pytest.fixture(scope="module")
def lorenz():
    x, y, z = sp.symbols("x y z")
    s, r, b = sp.symbols("sigma rho beta")
    return build_system([x, y, z], [s * (y - x), x * (r - z) - y, x * y - b * z],
                             {s: 10.0, r: 28.0, b: sp.Rational(8, 3)})


def _pairs(system):
    a = [system.index(u) for u, _ in system.groups]
    b = [system.index(v) for _, v in system.groups]
    return a, b


@pytest.mark.parametrize("V0", [0.05, 0.002])
def test_paper_fixed_point_is_a_symmetric_root(system, V0):
    p = Parameters.paper(V0=V0, k=0.1)
    fps = fixed_points(system, p)
    assert len(fps) >= 1
    fp = fps[0]
    assert np.abs(system.rhs(fp.x, p)).max() < 1e-12
    assert np.all(fp.x[system.n_positions:] == 0)
    a, b = _pairs(system)
    np.testing.assert_allclose(fp.x[a], fp.x[b], rtol=0, atol=1e-12)
    assert set(fp.normal_forces) == {"n_I", "n_II"}
    assert fp.normal_forces["n_I"] > 0 and fp.normal_forces["n_I"] == pytest.approx(fp.normal_forces["n_II"])
    # n_j = f_g - (e_j1 Y_j1 - e_j2 phi_j)
    n_i = p["f_g"] - (p["e_I1"] * fp.x[system.index("Y_I1")] - p["e_I2"] * fp.x[system.index("phi_I")])
    assert fp.normal_forces["n_I"] == pytest.approx(n_i, abs=1e-15)
    # the blocks together are the whole spectrum
    both = np.concatenate([fp.in_phase_eigenvalues, fp.anti_phase_eigenvalues])
    np.testing.assert_allclose(np.sort_complex(both), np.sort_complex(fp.eigenvalues), atol=1e-10)
    np.testing.assert_allclose(np.sort_complex(fp.eigenvalues), np.sort_complex(np.linalg.eigvals(fp.jacobian)),
                               atol=1e-10)
    assert fp.stable == bool(np.max(fp.eigenvalues.real) < 0)
    d = json.loads(json.dumps(fp.to_dict()))
    assert len(d["eigenvalues"]) == 16 and all(len(e) == 2 for e in d["eigenvalues"])


def test_paper_v0_002_is_unstable_and_in_phase_stable_at_005(system):
    fp = fixed_points(system, Parameters.paper(V0=0.002, k=0.1))[0]
    assert not fp.stable and fp.in_phase_eigenvalues.real.max() > 0.1
    fp = fixed_points(system, Parameters.paper(V0=0.05, k=0.1))[0]
    assert fp.in_phase_eigenvalues.real.max() < 0          # stable within x_I = x_II
    assert fp.anti_phase_eigenvalues.real.max() > 0      # a weak transverse (anti-phase) instability


def test_lorenz_fixed_points_and_eigenvalues(lorenz):
    fps = fixed_points(lorenz, [10.0, 28.0, 8 / 3], box=20.0, n_random=30)
    c = np.sqrt(8 / 3 * 27)
    found = sorted(tuple(np.round(f.x, 8)) for f in fps)
    expected = sorted([(0.0, 0.0, 0.0), (round(c, 8), round(c, 8), 27.0), (round(-c, 8), round(-c, 8), 27.0)])
    assert found == expected
    origin = [f for f in fps if np.allclose(f.x, 0)][0]
    lam = sorted([-8 / 3, (-11 + np.sqrt(121 + 40 * 27)) / 2, (-11 - np.sqrt(121 + 40 * 27)) / 2])
    np.testing.assert_allclose(sorted(origin.eigenvalues.real), lam, atol=1e-10)
    assert origin.in_phase_eigenvalues is None and origin.normal_forces is None
    assert not any(f.stable for f in fps)  # rho = 28 > the Hopf value 24.74


def test_fixed_points_bad_guess(lorenz):
    with pytest.raises(StateError, match="guess has shape"):
        fixed_points(lorenz, [10.0, 28.0, 8 / 3], guesses=[np.zeros(4)])


@pytest.fixture(scope="module")
def hopf_normal_form():
    x, y, mu, w = sp.symbols("x y mu omega")
    r2 = x**2 + y**2
    return build_system([x, y], [mu * x - w * y - x * r2, w * x + mu * y - y * r2], {mu: -1.0, w: 2.0})


def test_continuation_finds_hopf_with_frequency(hopf_normal_form):
    p = Parameters.defaults(hopf_normal_form)
    c = continuation(hopf_normal_form, p, "mu", -1.0, 0.93, n=8)
    assert c.stopped is None and len(c.branch) == 8
    assert [b["type"] for b in c.bifurcations] == ["hopf"]
    b = c.bifurcations[0]
    assert abs(b["mu"]) < 1e-6
    assert b["frequency"] == pytest.approx(2.0 / (2 * np.pi), rel=1e-6)
    assert b["subspace"] is None
    assert c.branch[0]["mu"] == -1.0 and c.branch[0]["stable"] and not c.branch[-1]["stable"]


def test_continuation_finds_real_crossing_as_fold():
    """x' = mu x - x^3 on the branch x = 0: a real eigenvalue mu crosses zero at mu = 0."""
    x, mu = sp.symbols("x mu")
    s = build_system([x], [mu * x - x**3], {mu: -1.0})
    c = continuation(s, Parameters.defaults(s), "mu", -0.5, 0.77, n=6)
    assert [b["type"] for b in c.bifurcations] == ["fold"]
    b = c.bifurcations[0]
    assert abs(b["mu"]) < 1e-6 and b["frequency"] == 0.0
    assert (b["unstable_before"], b["unstable_after"]) == (0, 1)


def test_paper_in_phase_hopf_where_the_stribeck_slope_vanishes(system):
    """No viscous damping in the model: the friction slope -alpha + 3 beta V0^2 is the only
    damping, and the in-phase block loses stability where it changes sign."""
    p = Parameters.paper(k=0.1)
    c = continuation(system, p, "V0", 0.03, 0.04, n=6)
    sym = [b for b in c.bifurcations if b["subspace"] == "in-phase"]
    assert sym and all(b["type"] == "hopf" for b in sym)
    v_star = np.sqrt(p["alpha"] / (3 * p["beta"]))
    assert abs(sym[0]["V0"] - v_star) < 2e-6
    assert sym[0]["interval"][1] - sym[0]["interval"][0] <= 1e-6
    assert all(np.isfinite(b["frequency"]) and b["frequency"] > 0 for b in sym)


def test_continuation_bad_input(system):
    p = Parameters.paper()
    with pytest.raises(ParameterError, match="unknown parameter"):
        continuation(system, p, "nope", 0.0, 1.0)
    with pytest.raises(ParameterError, match="stop"):
        continuation(system, p, "V0", 0.01)
    with pytest.raises(ParameterError, match="n="):
        continuation(system, p, "V0", 0.01, 0.02, n=1)


def test_cli_equilibria_and_continuation_json(capsys):
    assert main(["equilibria", "--V0", "0.05", "--k", "0.1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    eq = out["equilibria"][0]
    assert len(eq["x"]) == 16 and isinstance(eq["stable"], bool)
    assert all(len(e) == 2 for e in eq["eigenvalues"]) and len(eq["anti_phase_eigenvalues"]) == 8
    assert main(["continuation", "--param", "V0", "--from", "0.03", "--to", "0.04", "--n", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["branch"]) == 3 and "V0" in out["branch"][0]
    assert {"type", "V0", "frequency", "subspace"} <= set(out["bifurcations"][0])


def test_old_block_names_are_deprecated_aliases(system):
    """symmetric / antisymmetric were the old names of the in-phase / anti-phase blocks (issue 19)."""
    fp = fixed_points(system, {"V0": 0.05, "k": 0.1})[0]
    with pytest.warns(DeprecationWarning, match="in_phase_eigenvalues"):
        assert fp.symmetric_eigenvalues is fp.in_phase_eigenvalues
    with pytest.warns(DeprecationWarning, match="anti_phase_eigenvalues"):
        assert fp.antisymmetric_eigenvalues is fp.anti_phase_eigenvalues
    assert "in_phase_eigenvalues" in fp.to_dict() and "symmetric_eigenvalues" not in fp.to_dict()
