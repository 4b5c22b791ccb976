"""derive(..., groups=...): a declared dimensionless group in place of the found ones; every missing
default in one error; identifier names for found groups; synchronisation groups for n subsystems."""
from __future__ import annotations

import re

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build, casadi_functions
from derivation.lagrange import lagrange_equations
from derivation.model import build_model, t
from derivation.nondim import declare_groups, nondimensionalise
from stickslip.errors import ModelError

K_C = sp.Symbol("k_c", positive=True)


def _cubic(model):
    """A cubic torsional coupling spring: torque -k_c (phi_I - phi_II)^3 on I, the opposite on II."""
    a, b = model.subsystems[0].q[2], model.subsystems[1].q[2]
    return {a: -K_C * (a - b) ** 3, b: K_C * (a - b) ** 3}


@pytest.fixture(scope="module")
def found():
    """The cubic-coupling model, scaled, with its found groups."""
    return nondimensionalise(lagrange_equations(build_model(2, extra_forces=_cubic, extra_parameters=(K_C,))))


@pytest.fixture(scope="module")
def cubic():
    return build(extra_forces=_cubic, extra_parameters=(K_C,), groups={"kappa": "k_c/k_s"}, defaults={"kappa": 0.5})


def test_cubic_coupling_derives_with_one_group_and_one_default(cubic):
    system, spec = cubic
    names = [p.name for p in spec.parameters]
    assert "kappa" in names and not [n for n in names if n.startswith("p_")]
    assert spec.defaults["kappa"] == 0.5
    assert spec.groups is not None  # the two subsystems are still identical


def test_cubic_rhs_is_the_hand_written_term(cubic, system):
    """Independent check: the paper's generated rhs plus the cubic torque written by hand,
    -k_c T0^2 / I_j (phi_I - phi_II)^3 with T0^2 = m_I2 / (k_I1x + k_I2x) (section 3), i.e.
    -kappa k_I (phi_I - phi_II)^3, against the CasADi rhs derived with the declared group."""
    dsys, spec = cubic
    defs = {c.name: c.definition for c in dsys.coefficients.values()}
    m, inertia, k1, k2 = sp.symbols("m_I2 I_I k_I1x k_I2x", positive=True)
    assert sp.simplify(defs["kappa"] * defs["k_I"] - K_C * m / (inertia * (k1 + k2))) == 0
    rhs = casadi_functions(spec)["rhs"]
    p = np.array([spec.defaults[q.name] for q in spec.parameters])
    paper = np.array([spec.defaults[n] for n in system.parameter_names])
    x = np.random.default_rng(3).normal(scale=0.05, size=16)
    expected = system.rhs(x, paper)
    d = x[system.index("phi_I")] - x[system.index("phi_II")]
    expected[system.index("dphi_I")] -= 0.5 * spec.defaults["k_I"] * d ** 3
    expected[system.index("dphi_II")] += 0.5 * spec.defaults["k_II"] * d ** 3
    np.testing.assert_allclose(np.array(rhs(x, p)).ravel(), expected, rtol=1e-12, atol=1e-15)
    synchronous = x.copy()
    synchronous[4:8], synchronous[12:16] = x[0:4], x[8:12]
    out = np.array(rhs(synchronous, p)).ravel()
    assert np.array_equal(out[8:12], out[12:16])  # the coupling vanishes exactly on x_I = x_II


def test_all_missing_defaults_in_one_error_with_identifier_names():
    with pytest.raises(ModelError) as err:
        build(extra_forces=_cubic, extra_parameters=(K_C,))
    msg = str(err.value)
    missing = re.findall(r"'(p_\w+)': \.\.\.", msg)
    assert len(missing) == 8 and all(n.isidentifier() for n in missing)
    assert "p_phi_I_phi_I_pow2_phi_II" in missing and "groups=" in msg


@pytest.mark.parametrize("groups, match", [
    ({"kappa": "k_q/k_s"}, r"unknown symbol\(s\) \['k_q'\]"),
    ({"2k": "k_c/k_s"}, "'2k' is invalid"),
    ({"a_I1": "k_c/k_s"}, "'a_I1' is already"),
    ({"kappa": "k_c/k_s", "lam": "m_I1/m_I2"}, r"groups \['lam'\] cover none"),
    ({"k_c": "k_c/k_s"}, "'k_c' is already"),  # a physical parameter's name
    ({"\u03ba": "k_c/k_s"}, "is invalid; allowed: an ASCII identifier"),
])
def test_bad_declared_groups_are_refused(found, groups, match):
    with pytest.raises(ModelError, match=match):
        declare_groups(found, groups)


def test_a_group_named_like_a_law_parameter_is_refused_and_a_declared_group_gets_no_guessed_default():
    """Found in review: ``alpha`` (the Stribeck law's) merged with the law's symbol, and a group
    named ``k_*`` silently took the coupling's default 0.1."""
    with pytest.raises(ModelError, match="'alpha' is already"):
        build(extra_forces=_cubic, extra_parameters=(K_C,), groups={"alpha": "k_c/k_s"})
    with pytest.raises(ModelError, match=r"have no default: k_cubic"):
        build(extra_forces=_cubic, extra_parameters=(K_C,), groups={"k_cubic": "k_c/k_s"})


def test_synchronisation_groups_for_three_and_none_for_unequal_subsystems():
    _, spec = build(3)
    assert spec.groups[2] == ["phi_I", "phi_II", "phi_III"] and len(spec.groups) == 8
    c = sp.Symbol("c_I", positive=True)

    def damp_first(model):  # damping on subsystem I only: not identical any more
        return {model.subsystems[0].q[3]: -c * model.subsystems[0].q[3].diff(t)}

    _, spec = build(2, extra_forces=damp_first, extra_parameters=(c,), defaults={"p_X_I2_dX_I2": 0.1})
    assert spec.groups is None
