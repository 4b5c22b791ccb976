"""Identities and inequalities the coefficient definitions (eqs. 10-29) imply, on section 4's numbers.

The checks are data: :data:`CHECKS` lists ``(text, rule, expression)`` rows and
:func:`check_consistency` runs each row's rule.  A rule gets the :class:`Numbers` context and
the row's expression (a function of the coefficient symbols, or of section 4's collective
symbols for :func:`_bound`) and returns the row's result fields.  Tolerances are half a unit in
the last printed digit of each value, propagated linearly.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import sympy as sp

from .. import paper
from ..laws import stribeck_tanh
from ..model import SPRINGS
from ..nondim import DimensionlessSystem
from .context import evaluate, identical_map, section4_numbers, section4_symbol

_PROPAGATED = "half a unit in the last printed digit of each value, propagated linearly"


@dataclass
class Numbers:
    """What the rules need: coefficient symbols by name, their definitions, section 4's numbers."""

    system: DimensionlessSystem
    C: dict[str, sp.Symbol]
    defs: dict[sp.Symbol, sp.Expr]
    numbers: dict[str, tuple[float, float, int]]

    @classmethod
    def of(cls, system: DimensionlessSystem) -> Numbers:
        return cls(system, {c.name: c.symbol for c in system.coefficients.values()},
                   {c.symbol: c.definition for c in system.coefficients.values()}, section4_numbers())

    def printed(self, expr: sp.Expr) -> tuple[float, float]:
        """Value and tolerance of a coefficient expression at section 4's (identical) values."""
        return evaluate(expr.subs(identical_map(self.system)), self.numbers)


def _identity(ctx: Numbers, expr: sp.Expr) -> dict:
    """expr = 0 symbolically, and |value| <= tolerance at section 4's numbers."""
    proved = sp.simplify(expr.subs(ctx.defs)) == 0
    value, tol = ctx.printed(expr)
    return {"kind": "identity", "proved_from_definitions": bool(proved), "value": value, "tolerance": tol,
            "ok": bool(proved and abs(value) <= tol), "tolerance_basis": _PROPAGATED}


def _inequality(ctx: Numbers, expr: sp.Expr) -> dict:
    """expr >= 0 from the definitions (physical form shown), and value >= -tolerance."""
    physical = sp.simplify(expr.subs(ctx.defs))
    proved = bool(physical.is_nonnegative)
    value, tol = ctx.printed(expr)
    return {"kind": "inequality", "proved_from_definitions": proved, "physical_form": str(physical),
            "value": value, "tolerance": tol, "ok": bool(proved and value >= -tol),
            "tolerance_basis": "value must be >= -tolerance (half a unit in the last digit, propagated)"}


def _bound(ctx: Numbers, expr: sp.Expr) -> dict:
    """A necessary condition in section 4's symbols (not proved symbolically): value >= -tolerance."""
    value, tol = evaluate(expr, ctx.numbers)
    return {"kind": "inequality", "proved_from_definitions": False, "value": value, "tolerance": tol,
            "ok": bool(value >= -tol),
            "tolerance_basis": "value must be >= -tolerance; sufficiency is shown by physical_parameters"}


def _d_ratio(ctx: Numbers, expr: None) -> dict:
    """d_II2/d_II1 = l_II1/l_I1, and the printed d's are equal."""
    d_ratio = sp.simplify((ctx.C["d_II2"] / ctx.C["d_II1"]).subs(ctx.defs))
    l_I1, l_II1 = (s.l[0] for s in ctx.system.model.subsystems)
    value = ctx.numbers["d_2"][0] / ctx.numbers["d_1"][0] - 1.0
    return {"kind": "identity", "proved_from_definitions": bool(sp.simplify(d_ratio - l_II1 / l_I1) == 0),
            "value": value, "tolerance": 0.0, "ok": bool(value == 0.0 and d_ratio == l_II1 / l_I1),
            "tolerance_basis": "d_II1 = d_II2 = 1 are exact for identical subsystems"}


def _positive(ctx: Numbers, names: tuple[str, ...]) -> dict:
    """Coefficients positive by definition have positive printed values."""
    proved = all(bool(ctx.defs[ctx.C[n if n == "f_g" else n.replace("_", "_I")]].is_positive) for n in names)
    return {"kind": "inequality", "proved_from_definitions": proved,
            "value": min(ctx.numbers[n][0] for n in names), "tolerance": 0.0,
            "ok": all(ctx.numbers[n][0] > 0 for n in names), "tolerance_basis": "sign only"}


def _law_defaults(ctx: Numbers, expr: None) -> dict:
    """The law defaults of derivation/laws.py are section 4's values."""
    law = stribeck_tanh()
    differ = {p.name: (d, paper.SECTION4[p.name][0]) for p, d in law.parameters.items()
              if d != paper.SECTION4[p.name][0]}
    return {"kind": "identity", "proved_from_definitions": True, "value": float(len(differ)),
            "tolerance": 0.0, "ok": not differ, "mismatches": differ, "tolerance_basis": "exact"}


def _identical_subsystems(ctx: Numbers, expr: None) -> dict:
    """With subsystem II's parameters set to subsystem I's, every II coefficient is its I one."""
    I, II = ctx.system.model.subsystems
    swap = {II.m1: I.m1, II.m2: I.m2, II.inertia: I.inertia, II.v0: I.v0}
    swap.update({II.k[k]: I.k[k] for k in SPRINGS})
    swap.update({lb: la for la, lb in zip(I.l, II.l)})
    mismatches = []
    for name, c in ctx.system.coefficients.items():
        if "II" not in name:
            continue
        letter, _, rest = name.partition("_")
        target = sp.S.One if letter == "d" else ctx.defs[ctx.C[f"{letter}_I{rest[2:]}"]]
        if sp.simplify(c.definition.subs(swap) - target) != 0:
            mismatches.append(name)
    return {"kind": "identity", "proved_from_definitions": not mismatches, "value": float(len(mismatches)),
            "tolerance": 0.0, "ok": not mismatches, "mismatches": mismatches, "tolerance_basis": "symbolic"}


def _cauchy_schwarz() -> sp.Expr:
    """(sum k s)^2 <= (sum k)(sum k s^2) over the x- and (non-3y) y-springs, in section 4's symbols."""
    a1, a2, a3, b1, b2, c3, c4, e1, e2 = (section4_symbol(n) for n in
                                          ("a_1", "a_2", "a_3", "b_1", "b_2", "c_3", "c_4", "e_1", "e_2"))
    return (c3 / c4 - 1 - e2**2 / e1) - (a2 / a3 - 1) ** 2 / (a1 / a3 - 1) - (b2 / a3 - e2) ** 2 / (b1 / a3 - e1)


Rule = Callable[[Numbers, object], dict]
_POSITIVE = ("f_g", "e_1", "e_2", "a_1", "a_3", "b_1", "c_3", "c_4")

#: (check text, rule, expression: a function of the coefficient symbols C, a value, or None).
CHECKS: tuple[tuple[str, Rule, object], ...] = (
    ("a_I2/a_I3 = c_I1/c_I4 (i.e. a2/a3 = c1/c4)", _identity,
     lambda C: C["a_I2"] / C["a_I3"] - C["c_I1"] / C["c_I4"]),
    ("b_I2/a_I3 = c_I2/c_I4 (i.e. b2/a3 = c2/c4)", _identity,
     lambda C: C["b_I2"] / C["a_I3"] - C["c_I2"] / C["c_I4"]),
    ("a_II2/a_II3 = (c_II1/c_II4) d_II2/d_II1 (i.e. a2/a3 = c1/c4)", _identity,
     lambda C: C["a_II2"] / C["a_II3"] - C["c_II1"] / C["c_II4"] * C["d_II2"] / C["d_II1"]),
    ("b_II2/a_II3 = (c_II2/c_II4) d_II2/d_II1 (i.e. b2/a3 = c2/c4)", _identity,
     lambda C: C["b_II2"] / C["a_II3"] - C["c_II2"] / C["c_II4"] * C["d_II2"] / C["d_II1"]),
    ("d_II2/d_II1 = l_II1/l_I1, so the printed d_II1 = d_II2 = 1 forces l_II1 = l_I1", _d_ratio, None),
    ("a1/a3 >= 1  [a_I1/a_I3 - 1 = (k_I4x + k_I5x + k_I6x)/(k_I1x + k_I2x)]", _inequality,
     lambda C: C["a_I1"] / C["a_I3"] - 1),
    ("b1/a3 >= e1  [b_I1/a_I3 - e_I1 = (k_I4y + k_I5y + k_I6y)/(k_I1x + k_I2x)]", _inequality,
     lambda C: C["b_I1"] / C["a_I3"] - C["e_I1"]),
    ("c3/c4 >= 1 + e2^2/e1  [the other springs' l^2 terms]", _inequality,
     lambda C: C["c_I3"] / C["c_I4"] - 1 - C["e_I2"] ** 2 / C["e_I1"]),
    ("c3/c4 - 1 - e2^2/e1 >= (a2/a3 - 1)^2/(a1/a3 - 1) + (b2/a3 - e2)^2/(b1/a3 - e1) "
     "[Cauchy-Schwarz over springs 4x, 5x, 6x and 4y, 5y, 6y]", _bound, lambda C: _cauchy_schwarz()),
    ("positive by definition: " + ", ".join(_POSITIVE), _positive, _POSITIVE),
    ("friction/contact law defaults (derivation/laws.py) equal section 4's mu0, alpha, beta, eps",
     _law_defaults, None),
    ("identical subsystems: each II coefficient equals its I counterpart, d_II1 = d_II2 = 1, "
     "k_I = k_II (so eq. 39's a_1 ... e_2, k are well defined)", _identical_subsystems, None),
)


def check_consistency(system: DimensionlessSystem) -> list[dict]:
    """Run every row of :data:`CHECKS`: ``{"check": text, "kind", "value", "tolerance", "ok", ...}``."""
    ctx = Numbers.of(system)
    out = []
    for text, rule, expr in CHECKS:
        arg = expr(ctx.C) if callable(expr) else expr
        out.append({"check": text, **rule(ctx, arg)})
    return out
