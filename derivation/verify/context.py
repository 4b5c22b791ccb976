"""The derived paper model (n = 2) and the SymPy namespaces the printed text is parsed in."""
from __future__ import annotations

import re
from functools import lru_cache

import sympy as sp

from .. import paper
from ..lagrange import EquationsOfMotion, lagrange_equations
from ..laws import Indicator, eps
from ..model import H, MechanicalModel, build_model, t
from ..nondim import DimensionlessSystem, nondimensionalise

#: Gravity (m/s^2) of the physical parameter set.
G = 9.81


@lru_cache(maxsize=1)
def context() -> tuple[MechanicalModel, EquationsOfMotion, DimensionlessSystem]:
    """The paper model: mechanical model (eqs. 2-8), eq. (9) and its scaled form (eq. 34)."""
    model = build_model(2)
    eom = lagrange_equations(model)
    system = nondimensionalise(eom)
    return model, eom, system


def physical_namespace(model: MechanicalModel) -> dict:
    """Names of eqs. (2)-(9): parameters, q, dq (= dq/dt), ddq, mu_jk and ``One`` (eq. 4)."""
    ns = {p.name: p for p in model.parameters}
    for c in model.q:
        name = c.func.__name__
        ns[name] = c
        ns["d" + name] = c.diff(t)
        ns["dd" + name] = c.diff(t, 2)
    for s in model.subsystems:
        ns[s.mu.__name__] = s.mu
    ns["One"] = H
    return ns


def dimensionless_namespace(system: DimensionlessSystem) -> dict:
    """Names of eqs. (30)-(34): states, ddX, coefficients, belt speeds, f_jk and ``One``."""
    ns = {s.name: s for s in system.states}
    ns.update({"dd" + p.name: sp.Symbol("dd" + p.name, real=True) for p in system.positions})
    ns.update({c.name: c.symbol for c in system.coefficients.values()})
    ns.update({c.name: c.symbol for c in system.belt_speeds.values()})
    ns.update({f.__name__: f for f in system.friction_functions})
    ns["One"] = H
    return ns


def section4_symbol(name: str) -> sp.Symbol:
    """A collective section-4 symbol (a_1, ..., e_2, k, V_0) of eq. (39)."""
    return sp.Symbol(name, real=True)


def identical_map(system: DimensionlessSystem) -> dict:
    """Paper coefficient symbol -> section-4 symbol (a_I1, a_II1 -> a_1; d_II* -> 1; k_I, k_II -> k)."""
    out = {}
    for c in system.coefficients.values():
        letter, _, rest = c.name.partition("_")
        if c.name == "f_g":
            out[c.symbol] = c.symbol
        elif letter == "d":
            out[c.symbol] = sp.S.One
        elif letter == "k":
            out[c.symbol] = section4_symbol("k")
        else:
            out[c.symbol] = section4_symbol(f"{letter}_{rest.lstrip('I')}")
    for b in system.belt_speeds.values():
        out[b.symbol] = section4_symbol("V_0")
    return out


def smoothed_contact(n: sp.Expr) -> sp.Expr:
    """The regularised contact indicator tanh^3(n/eps) 1(n) of eqs. (37)-(38)."""
    return sp.tanh(n / eps) ** 3 * Indicator(n)


def eq39_namespace(system: DimensionlessSystem) -> dict:
    """Names of eq. (39): the dimensionless ones plus a_1 ... e_2, k, V_0 and f_jn."""
    ns = dimensionless_namespace(system)
    for sym in set(identical_map(system).values()):
        if isinstance(sym, sp.Symbol):
            ns[sym.name] = sym
    ns["One"] = Indicator
    x = sp.Symbol("x_", real=True)
    for s in system.model.subsystems:
        ns[f"f_{s.label}n"] = sp.Lambda(x, smoothed_contact(x))
    ns["eps"] = eps
    return ns


def _half_unit(text: str) -> tuple[float, int]:
    number = text.split("=")[-1].strip()
    decimals = len(number.split(",")[1]) if "," in number else 0
    return 0.5 * 10.0 ** (-decimals), decimals


def section4_numbers() -> dict[str, tuple[float, float, int]]:
    """Section-4 symbol name (a_1, ..., f_g) -> (value, half unit, decimals); d's exact."""
    out = {}
    for key, (value, text) in paper.SECTION4.items():
        m = re.fullmatch(r"([a-z]+)(\d)", key)
        if key.startswith("d"):
            out[f"d_{key[1]}"] = (value, 0.0, 0)  # "d_II1 = d_II2 = 1": identical subsystems, exact
        elif m:
            out[f"{m.group(1)}_{m.group(2)}"] = (value, *_half_unit(text))
        elif key == "f_g":
            out["f_g"] = (value, *_half_unit(text))
    return out


def evaluate(expr: sp.Expr, numbers: dict) -> tuple[float, float]:
    """Value of ``expr`` at the section-4 numbers and its tolerance: half a unit in the last
    printed digit of each value, propagated linearly."""
    syms = sorted(expr.free_symbols, key=lambda s: s.name)
    subs = {s: numbers[s.name][0] for s in syms}
    value = float(expr.subs(subs))
    tol = sum(abs(float(expr.diff(s).subs(subs))) * numbers[s.name][1] for s in syms)
    return value, tol
