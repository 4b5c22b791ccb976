"""The README's section on changing the model: its derivation examples run as written, and do
what the text says (the README's other snippets run in tests/test_docs.py)."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build
from derivation.model import t
from stickslip.errors import ModelError
from stickslip.params import Parameters

DOC = Path(__file__).resolve().parents[2] / "README.md"


def _blocks() -> list[str]:
    """The README's Python blocks that derive a model (``from derivation...``)."""
    return [b for b in re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S) if "from derivation" in b]


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    """Each block executed in its own namespace, in a fresh working directory."""
    import os

    cwd = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("user_models"))
    try:
        spaces = []
        for code in _blocks():
            ns: dict = {"__name__": "user_models_doc"}
            exec(compile(code, str(DOC), "exec"), ns)
            spaces.append(ns)
        return spaces
    finally:
        os.chdir(cwd)


def test_the_document_has_the_two_examples():
    assert len(_blocks()) == 2


def test_damping_example_has_the_chosen_names_and_damps(ran, system):
    ns = ran[0]
    damped = ns["damped"]
    assert {"zeta_I", "zeta_II"} <= set(damped.parameter_names)
    assert not any(n.startswith("p_") for n in damped.parameter_names)
    assert sp.simplify(sp.sympify(damped.manifest["definitions"]["zeta_I"])
                       - sp.sympify("c_I*sqrt(m_I2)/(m_I2*sqrt(k_I1x + k_I2x))")) == 0
    x = np.linspace(-0.01, 0.01, 16)
    p = Parameters.defaults(damped, zeta_I=0.05, zeta_II=0.07)
    expected = system.rhs(x, Parameters.paper())
    expected[system.index("dX_I2")] -= 0.05 * x[system.index("dX_I2")]
    expected[system.index("dX_II2")] -= 0.07 * x[system.index("dX_II2")]
    np.testing.assert_allclose(damped.rhs(x, p), expected, rtol=1e-12, atol=1e-15)
    assert np.all(np.isfinite(ns["traj"].x)) and ns["traj"].t[-1] == pytest.approx(500.0)


def test_stribeck_example_uses_the_new_law(ran, system):
    ns = ran[1]
    other = ns["other"]
    names = other.parameter_names
    assert {"mu_s", "mu_c", "v_s"} <= set(names) and "alpha" not in names and "beta" not in names
    x = np.zeros(16)
    x[system.index("dX_I2")] = 0.03  # slip velocity V_I0 - 0.03
    V, eps = 0.002, 1e-4
    p = Parameters.defaults(other, V0=V)
    w = V - 0.03
    f = np.tanh(w / eps) * (0.5 + 0.3 * np.exp(-(w / 0.02) ** 2))
    # at the zero position X_I2'' = X_I1 - X_I2 + phi_I + f(w) n c(n) (eq. 34): only friction remains
    n = p["f_g"]
    contact = np.tanh(n / eps) ** 3
    assert other.rhs(x, p)[system.index("dX_I2")] == pytest.approx(f * n * contact, rel=1e-12)
    assert "v_s" in other.manifest["positive"]


def _damping(model):
    c = sp.Symbol("c_I", positive=True)
    return {model.subsystems[0].q[3]: -c * model.subsystems[0].q[3].diff(t)}


@pytest.mark.parametrize("names, match", [
    ({"p_X_I9_dX_I9": "zeta"}, r"no coefficient \['p_X_I9_dX_I9'\]"),
    ({"p_X_I2_dX_I2": "a_I1"}, "'a_I1' is already used"),
    ({"p_X_I2_dX_I2": "X_I1"}, "'X_I1' is already used"),
    ({"p_X_I2_dX_I2": "2zeta"}, "'2zeta' is invalid"),
])
def test_bad_chosen_names_are_refused(names, match):
    with pytest.raises(ModelError, match=match):
        build(1, extra_forces=_damping, extra_parameters=(sp.Symbol("c_I", positive=True),), names=names,
              defaults={"p_X_I2_dX_I2": 0.1})


def test_a_renamed_coefficient_without_a_default_is_named():
    with pytest.raises(ModelError, match=r"have no default: zeta = .*defaults=\{.zeta.: \.\.\.\}"):
        build(1, extra_forces=_damping, extra_parameters=(sp.Symbol("c_I", positive=True),),
              names={"p_X_I2_dX_I2": "zeta"})
