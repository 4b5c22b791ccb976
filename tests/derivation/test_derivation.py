"""The symbolic derivation: eq. (9) against hand-written equations, Lagrange vs plain Euler-Lagrange,
coefficient definitions vs the directly scaled equations, other chain lengths, bad input."""
from __future__ import annotations

import math
import subprocess
import sys
import time

import pytest
import sympy as sp

from derivation.lagrange import lagrange_equations
from derivation.model import H, build_model, t
from derivation.nondim import nondimensionalise, physical_to_dimensionless
from stickslip.errors import ModelError, ParameterError


@pytest.fixture(scope="module")
def derived():
    start = time.perf_counter()
    model = build_model(2)
    eom = lagrange_equations(model)
    system = nondimensionalise(eom)
    return model, eom, system, time.perf_counter() - start


def test_derivation_of_the_paper_model_is_fast(derived):
    assert derived[3] < 30.0


def _sym(name: str) -> sp.Symbol:
    return sp.Symbol(name, positive=True)


def _expected_rows(j: str, other: str, F: sp.Symbol) -> dict[str, sp.Expr]:
    """Eq. (9) for subsystem j, written out by hand (correct version: phi_j in every j spring)."""
    x1, y1, phi, x2 = (sp.Function(n)(t) for n in (f"x_{j}1", f"y_{j}1", f"phi_{j}", f"x_{j}2"))
    phi_other = sp.Function(f"phi_{other}")(t)
    m1, m2, inertia, g, ks = _sym(f"m_{j}1"), _sym(f"m_{j}2"), _sym(f"I_{j}"), _sym("g"), _sym("k_s")
    k = {s: _sym(f"k_{j}{s}") for s in ("1x", "2x", "3y", "4x", "4y", "5x", "5y", "6x", "6y")}
    l1, l2, l3, l4, l5, l6, l7 = (_sym(f"l_{j}{i}") for i in range(1, 8))
    kx = k["1x"] + k["2x"]
    coupling_x = k["1x"] * l1 + k["2x"] * l1 - k["4x"] * l2 + k["5x"] * l5 - k["6x"] * l2
    coupling_y = -k["3y"] * l3 - k["4y"] * l4 - k["5y"] * l6 + k["6y"] * l7
    return {
        f"x_{j}1": m1 * x1.diff(t, 2) + (kx + k["4x"] + k["5x"] + k["6x"]) * x1 + coupling_x * phi - kx * x2,
        f"y_{j}1": m1 * y1.diff(t, 2) + (k["3y"] + k["4y"] + k["5y"] + k["6y"]) * y1 + coupling_y * phi + m1 * g,
        f"phi_{j}": (inertia * phi.diff(t, 2) + coupling_x * x1 + coupling_y * y1
                     + (kx * l1**2 + k["3y"] * l3**2 + k["4x"] * l2**2 + k["4y"] * l4**2 + k["5x"] * l5**2
                        + k["5y"] * l6**2 + k["6x"] * l2**2 + k["6y"] * l7**2) * phi
                     - kx * l1 * x2 + ks * (phi - phi_other)),
        f"x_{j}2": m2 * x2.diff(t, 2) - kx * x1 - kx * l1 * phi + kx * x2 - F,
    }


def _terms(expr, q) -> dict:
    """Split an equation into its coefficients of q, q'' and the rest (constants, forces)."""
    expr = sp.expand(expr)
    out = {}
    for c in q:
        for var in (c.diff(t, 2), c):
            coeff = expr.coeff(var)
            out[var] = coeff
            expr = sp.expand(expr - coeff * var)
    out["rest"] = expr
    return out


def test_equations_of_motion_term_by_term(derived):
    model, eom, _, _ = derived
    F_I, F_II = model.friction_placeholders
    expected = {**_expected_rows("I", "II", F_I), **_expected_rows("II", "I", F_II)}
    assert len(eom.residuals()) == 8
    for c, residual in zip(model.q, eom.residuals()):
        want = _terms(expected[c.func.__name__], model.q)
        got = _terms(residual, model.q)
        for term in want:
            assert sp.simplify(got[term] - want[term]) == 0, (c.func.__name__, term, got[term], want[term])


def test_mass_matrix_is_diagonal_with_the_inertias(derived):
    model, eom, _, _ = derived
    I, II = model.subsystems
    diagonal = [I.m1, I.m1, I.inertia, I.m2, II.m1, II.m1, II.inertia, II.m2]
    assert eom.mass_matrix == sp.diag(*diagonal)


def test_lagranges_method_matches_plain_euler_lagrange(derived):
    model, eom, _, _ = derived
    L = model.kinetic_energy() - model.potential_energy()
    Q = model.generalised_forces()
    for c, Qc, residual in zip(model.q, Q, eom.residuals()):
        plain = L.diff(c.diff(t)).diff(t) - L.diff(c) - Qc
        assert sp.expand(plain - residual) == 0, c


def test_coefficient_definitions_reproduce_the_directly_scaled_equations(derived):
    model, _, system, _ = derived
    definitions = system.definitions()
    acc_symbols = [sp.Symbol("dd" + p.name, real=True) for p in system.positions]
    L = model.subsystems[0].l[0]
    T0 = sp.sqrt(model.subsystems[0].m2 / (model.subsystems[0].k["1x"] + model.subsystems[0].k["2x"]))
    friction = model.friction_forces()
    # dimensionless friction f_jk(w) is mu_jk(w * l_I1 / T0) (eqs. 30-31)
    f_to_mu = {f: s.mu for f, s in zip(system.friction_functions, model.subsystems)}
    for i, (acc, scaled) in enumerate(zip(system.accelerations, system.scaled)):
        lhs = acc.subs(definitions)
        for f, mu in f_to_mu.items():
            lhs = lhs.replace(f, lambda w, mu=mu: mu(sp.expand(w * L / T0)))
        rhs = acc_symbols[i] - scaled  # scaled = x'' - accelerations
        for F, force in friction.items():
            if rhs.has(F):
                s = model.subsystems[[p.name for p in model.friction_placeholders].index(F.name)]
                states = {c: st for c, st in zip(model.q, system.positions)}
                N_scaled = s.normal_force.subs({c: (1 if k % 4 == 2 else L) * states[c]
                                                for k, c in enumerate(model.q)})
                rel = s.relative_velocity.subs(s.q[3].diff(t), L * system.velocities[model.q.index(s.q[3])] / T0)
                rhs = rhs.subs(F, s.mu(rel) * N_scaled * H(N_scaled))
        # the contact indicator's argument differs by a positive factor (n_j = N_j / lead): check, then drop
        h_lhs, h_rhs = sorted(lhs.atoms(H), key=str), sorted(rhs.atoms(H), key=str)
        assert len(h_lhs) == len(h_rhs)
        for a, b in zip(h_lhs, h_rhs):
            ratio = sp.simplify(a.args[0] / b.args[0])
            assert ratio.free_symbols.isdisjoint(system.states) and ratio.is_positive, ratio
        lhs = lhs.subs({h: 1 for h in h_lhs})
        rhs = rhs.subs({h: 1 for h in h_rhs})
        assert sp.simplify(sp.expand(lhs - rhs)) == 0, system.positions[i]


def test_coefficient_definitions_are_dimensionless(derived):
    """Scaling every mass, length, stiffness and g consistently leaves each coefficient unchanged."""
    model, _, system, _ = derived
    M, Lz, Tz = sp.symbols("M_ L_ T_", positive=True)
    scale = {}
    for p in model.parameters:
        n = p.name
        if n.startswith("m_"):
            scale[p] = M * p
        elif n.startswith("I_"):
            scale[p] = M * Lz**2 * p
        elif n.startswith("l_"):
            scale[p] = Lz * p
        elif n == "k_s":
            scale[p] = M * Lz**2 / Tz**2 * p
        elif n.startswith("k_"):
            scale[p] = M / Tz**2 * p
        elif n == "g" or n.startswith("v_"):
            scale[p] = (Lz / Tz**2 if n == "g" else Lz / Tz) * p
    for c in [*system.coefficients.values(), *system.belt_speeds.values()]:
        assert sp.simplify(c.definition.subs(scale) - c.definition) == 0, c.name


@pytest.mark.parametrize("n", [1, 3])
def test_other_chain_lengths_build(n):
    model = build_model(n)
    eom = lagrange_equations(model)
    assert len(model.q) == 4 * n
    assert len(eom.residuals()) == 4 * n
    system = nondimensionalise(eom)
    assert len(system.accelerations) == 4 * n
    assert len(system.states) == 8 * n
    assert len(model.couplings) == n - 1


@pytest.mark.parametrize("bad", [0, -1, "2", 2.0, True])
def test_bad_number_of_subsystems(bad):
    with pytest.raises(ModelError) as info:
        build_model(bad)
    assert repr(bad) in str(info.value)


def _physical(system) -> dict[str, float]:
    return {p.name: 1.0 + 0.01 * i for i, p in enumerate(system.model.parameters)}


def test_physical_to_dimensionless_evaluates_definitions(derived):
    model, _, system, _ = derived
    values = _physical(system)
    out = physical_to_dimensionless(system, values)
    assert set(system.coefficients) <= set(out)
    subs = {p: values[p.name] for p in model.parameters}
    for name, c in system.coefficients.items():
        assert math.isclose(out[name], float(c.definition.subs(subs)), rel_tol=1e-12)


def test_physical_to_dimensionless_rejects_unknown_names(derived):
    system = derived[2]
    values = _physical(system) | {"m_I9": 1.0}
    with pytest.raises(ParameterError, match="m_I9"):
        physical_to_dimensionless(system, values)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), "1"])
def test_physical_to_dimensionless_rejects_non_positive_values(derived, bad):
    system = derived[2]
    values = _physical(system) | {"k_I3y": bad}
    with pytest.raises(ParameterError) as info:
        physical_to_dimensionless(system, values)
    assert "k_I3y" in str(info.value) and repr(bad) in str(info.value)


def test_physical_to_dimensionless_names_a_missing_parameter(derived):
    system = derived[2]
    values = _physical(system)
    del values["l_I3"]
    with pytest.raises(ParameterError, match="l_I3"):
        physical_to_dimensionless(system, values)


def test_importing_stickslip_does_not_import_sympy():
    code = "import sys, stickslip; print('sympy' in sys.modules, 'derivation' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]
