"""Shared fixtures: the packaged System, the SymPy-side spec of the paper model, the Lorenz system."""
from __future__ import annotations

import numpy as np
import pytest

from stickslip.params import Parameters
from stickslip.system import System


@pytest.fixture(scope="session")
def system() -> System:
    return System.load()


@pytest.fixture(scope="session")
def lorenz() -> System:
    """The Lorenz system x' = sigma (y - x), y' = x (r - z) - y, z' = x y - b z (sigma 10, r 28, b 8/3)."""
    import sympy as sp

    from derivation.codegen import build_system

    x, y, z, s, r, b = sp.symbols("x y z sigma r b")
    return build_system([x, y, z], [s * (y - x), x * (r - z) - y, x * y - b * z], {s: 10.0, r: 28.0, b: 8 / 3},
                        "Lorenz")


@pytest.fixture(scope="session")
def paper_params() -> Parameters:
    return Parameters.paper(V0=0.002, k=0.1)


@pytest.fixture(scope="session")
def sympy_model():
    """(DimensionlessSystem, OdeSpec) of the paper model, derived afresh by SymPy."""
    from derivation.codegen import build

    return build(2)


@pytest.fixture(scope="session")
def sympy_rhs(sympy_model):
    """NumPy functions f(x, p) and J(x, p) lambdified from the SymPy right-hand side."""
    import sympy as sp

    from derivation.codegen import NUMPY_MODULES

    _, spec = sympy_model
    f = sp.lambdify([spec.states, spec.parameters], spec.rhs, modules=NUMPY_MODULES)
    J = sp.lambdify([spec.states, spec.parameters], sp.Matrix(spec.rhs).jacobian(spec.states),
                    modules=NUMPY_MODULES)
    return (lambda x, p: np.array(f(x, p), dtype=float),
            lambda x, p: np.array(J(x, p), dtype=float))
