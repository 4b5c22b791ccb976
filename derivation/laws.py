"""Regularised friction and contact laws (eqs. 35-38), the model's extension point.

A law maps the dimensionless friction functions f_jk(v) and the contact indicator 1(n) of
eq. (34) to concrete SymPy expressions with named parameters and defaults.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import sympy as sp


class Indicator(sp.Function):
    """The exact contact indicator 1(n): 1 for n > 0, 0 for n <= 0 (eq. 4)."""

    nargs = 1

    def fdiff(self, argindex: int = 1) -> sp.Expr:
        return sp.S.Zero  # a step: zero derivative wherever it is differentiable


@dataclass
class Laws:
    """Concrete friction f(v) and contact c(n) laws with their parameters and defaults."""

    friction: Callable[[sp.Expr], sp.Expr]
    contact: Callable[[sp.Expr], sp.Expr]
    parameters: dict[sp.Symbol, float] = field(default_factory=dict)
    positive: tuple[sp.Symbol, ...] = ()  # parameters that must be > 0 (regularisation widths)


mu0, alpha, beta, eps = sp.symbols("mu0 alpha beta eps", real=True)


def stribeck_tanh() -> Laws:
    """f(v) = mu0 tanh(v/eps) - alpha v + beta v^3 (eqs. 35-36); c(n) = tanh^3(n/eps) 1(n) (37-38).

    Defaults are section 4's: mu0 = 0.8, alpha = 15.59, beta = 4252.12, eps = 1e-4.
    """
    return Laws(
        friction=lambda v: mu0 * sp.tanh(v / eps) - alpha * v + beta * v**3,
        contact=lambda n: sp.tanh(n / eps) ** 3 * Indicator(n),
        parameters={mu0: 0.8, alpha: 15.59, beta: 4252.12, eps: 1e-4},
        positive=(eps,),
    )
