"""Checks of a user's SymPy model x' = rhs(x, p) before code generation (``build_system``).

Every problem raises :class:`stickslip.errors.ModelError` naming the bad item and what is allowed.
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from numbers import Real

import sympy as sp
from sympy.core.relational import Relational

from stickslip.errors import ModelError

from .laws import Indicator

#: Functions the code generators (CasADi and the SymPy C printer) translate.
#: Powers (``x**n``, ``sqrt``) and arithmetic are always allowed.
SUPPORTED_FUNCTIONS = (sp.tanh, sp.exp, sp.log, sp.sin, sp.cos, sp.Abs, sp.sign, Indicator)


def _symbols(items: Sequence, what: str) -> list[sp.Symbol]:
    out = list(items)
    for s in out:
        if not isinstance(s, sp.Symbol):
            raise ModelError(f"{what} {s!r} is a {type(s).__name__}; allowed: sympy.Symbol")
    names = [s.name for s in out]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise ModelError(f"duplicate {what}(s) {dupes}; each name must appear once")
    return out


def _check_expression(i: int, state: sp.Symbol, expr) -> sp.Expr:
    try:
        expr = sp.sympify(expr)
    except (sp.SympifyError, TypeError) as exc:
        raise ModelError(f"rhs[{i}] (d{state.name}/dtau) = {expr!r} is not a SymPy expression: {exc}") from None
    if not isinstance(expr, sp.Expr) or isinstance(expr, sp.MatrixBase):
        raise ModelError(f"rhs[{i}] (d{state.name}/dtau) is a {type(expr).__name__}; allowed: a scalar expression")
    if expr.has(sp.Piecewise) or expr.atoms(Relational):
        raise ModelError(f"rhs[{i}] (d{state.name}/dtau) = {expr} contains Piecewise or a comparison; allowed: "
                         f"smooth functions and the contact indicator derivation.laws.Indicator")
    for f in expr.atoms(sp.Function):
        if not isinstance(f, SUPPORTED_FUNCTIONS):
            raise ModelError(f"rhs[{i}] (d{state.name}/dtau) uses unsupported function {f.func}; allowed: "
                             f"{', '.join(getattr(g, '__name__', str(g)) for g in SUPPORTED_FUNCTIONS)}")
    for a in expr.atoms(sp.Derivative, sp.Integral, sp.Dummy, sp.Wild):
        raise ModelError(f"rhs[{i}] (d{state.name}/dtau) contains {a}; allowed: expressions in states and parameters")
    if expr.has(sp.I, sp.zoo, sp.oo, -sp.oo, sp.nan):
        raise ModelError(f"rhs[{i}] (d{state.name}/dtau) = {expr} contains I, oo or nan; allowed: real finite terms")
    return expr


def _default(p: sp.Symbol, v) -> float:
    if isinstance(v, bool) or not isinstance(v, (Real, sp.Number)):
        raise ModelError(f"default of parameter {p.name} = {v!r} is invalid; allowed: a finite real number")
    value = float(v)
    if not math.isfinite(value):
        raise ModelError(f"default of parameter {p.name} = {v!r} is invalid; allowed: a finite real number")
    return value


def validate_ode(states: Sequence, rhs: Sequence, parameters: Mapping) -> tuple[list, list, dict]:
    """Check a model for :func:`derivation.codegen.build_system`; return (states, rhs, {symbol: float}).

    Parameters
    ----------
    states : sequence of sympy.Symbol
        Distinct state symbols, in order.
    rhs : sequence of sympy.Expr
        One right-hand side per state, in the states and parameters only, with
        :data:`SUPPORTED_FUNCTIONS` (no Piecewise, comparisons or derivatives).
    parameters : mapping sympy.Symbol -> real
        Distinct parameter symbols (none also a state) with finite real defaults.

    Raises
    ------
    stickslip.errors.ModelError
        Naming the bad state, parameter, default or right-hand side and what is allowed.
    """
    if not isinstance(parameters, Mapping):
        raise ModelError(f"parameters must map sympy.Symbol -> default value; got {type(parameters).__name__}")
    states = _symbols(states, "state")
    params = _symbols(parameters, "parameter")
    both = sorted({s.name for s in states} & {p.name for p in params})
    if both:
        raise ModelError(f"{both} declared both as state(s) and as parameter(s); a name can be only one")
    rhs = list(rhs)
    if len(rhs) != len(states):
        raise ModelError(f"{len(rhs)} right-hand side(s) for {len(states)} state(s) {[s.name for s in states]}; "
                         f"allowed: one per state")
    rhs = [_check_expression(i, s, e) for i, (s, e) in enumerate(zip(states, rhs))]
    declared = {x.name for x in states} | {p.name for p in params}
    for i, (s, e) in enumerate(zip(states, rhs)):
        unknown = sorted({x.name for x in e.free_symbols} - declared)
        if unknown:
            raise ModelError(f"rhs[{i}] (d{s.name}/dtau) uses undeclared symbol(s) {unknown}; allowed: the states "
                             f"{[x.name for x in states]} and parameters {[p.name for p in params]}")
    return states, rhs, {p: _default(p, parameters[p]) for p in params}
