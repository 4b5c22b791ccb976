"""A positive SI parameter set (eq. 8's names) that reproduces section 4's printed numbers.

Least squares over the logarithms of subsystem I's 19 parameters (so they stay positive), with
residuals scaled by half a unit in the last printed digit; subsystem II copies subsystem I and
k_s is chosen to give the (unprinted) coupling k.
"""
from __future__ import annotations

import math

import numpy as np
import sympy as sp
from scipy.optimize import least_squares

from .. import paper
from ..model import SPRINGS
from ..nondim import DimensionlessSystem, physical_to_dimensionless
from .context import G, section4_numbers

#: The coefficients fitted (subsystem I; section 4 gives II the same values).
FIT = ("a_I1", "a_I2", "a_I3", "b_I1", "b_I2", "c_I1", "c_I2", "c_I3", "c_I4", "f_g", "e_I1", "e_I2")


def _section4_name(name: str) -> str:
    """a_I1 / a_II1 -> a_1; f_g -> f_g."""
    return "f_g" if name == "f_g" else f"{name.split('_')[0]}_{name.split('_')[1].lstrip('I')}"


def _initial_guess(system: DimensionlessSystem, target: np.ndarray) -> dict[sp.Symbol, float]:
    """Subsystem I's parameters solved from the printed values for m_I1 = 1, k_I1x + k_I2x = 1000."""
    I = system.model.subsystems[0]
    v = dict(zip(("a1", "a2", "a3", "b1", "b2", "c1", "c2", "c3", "c4", "f_g", "e1", "e2"), target))
    m1, K = 1.0, 1000.0
    m2 = v["a3"] * m1
    l1 = m2 * G / (K * v["f_g"])
    guess = {I.m1: m1, I.m2: m2, I.inertia: m2 * l1**2 / v["c4"],
             I.k["1x"]: K / 2, I.k["2x"]: K / 2, I.k["3y"]: v["e1"] * K,
             **{I.k[s]: (v["a1"] / v["a3"] - 1) * K / 3 for s in ("4x", "5x", "6x")},
             **{I.k[s]: (v["b1"] / v["a3"] - v["e1"]) * K / 3 for s in ("4y", "5y", "6y")},
             **{lj: l1 for lj in I.l}}
    guess[I.l[2]] = v["e2"] / v["e1"] * l1
    return guess


def _fit(system: DimensionlessSystem, numbers: dict) -> dict[str, float]:
    """Subsystem I's parameters by least squares (then a high power norm if a residual is >= 1)."""
    model = system.model
    I = model.subsystems[0]
    g = next(p for p in model.parameters if p.name == "g")
    unknowns = [I.m1, I.m2, I.inertia, *I.k.values(), *I.l]
    defs = {c.name: c.definition for c in system.coefficients.values()}
    target = np.array([numbers[_section4_name(n)][0] for n in FIT])
    half = np.array([numbers[_section4_name(n)][1] for n in FIT])
    f = sp.lambdify(unknowns + [g], [defs[n] for n in FIT], "numpy")

    def residual(z):
        return (np.array(f(*np.exp(z), G)) - target) / half

    guess = _initial_guess(system, target)
    z0 = np.log([guess[u] for u in unknowns])
    sol = least_squares(residual, z0, method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=20000)
    if np.max(np.abs(sol.fun)) >= 1.0:  # squeeze the worst residual: minimise a high power norm
        sol = least_squares(lambda z: residual(z) ** 4, sol.x, method="trf", xtol=1e-15, ftol=1e-15,
                            max_nfev=20000)
    return {u.name: float(x) for u, x in zip(unknowns, np.exp(sol.x))}


def _both_subsystems(system: DimensionlessSystem, values_I: dict[str, float], k: float) -> tuple[dict, dict]:
    """Subsystem II = subsystem I; k_s from k = k_s m_I2 / (I_I (k_I1x + k_I2x)); g; belt speeds
    v = V l_I1 / T0 for each section-5 case, the first one set.  Returns (values, belt speeds)."""
    I, II = system.model.subsystems
    values = dict(values_I)
    values.update({b.name: values_I[a.name] for a, b in
                   ((I.m1, II.m1), (I.m2, II.m2), (I.inertia, II.inertia))})
    values.update({II.k[s].name: values_I[I.k[s].name] for s in SPRINGS})
    values.update({lb.name: values_I[la.name] for la, lb in zip(I.l, II.l)})
    K_I = values["k_I1x"] + values["k_I2x"]
    values["k_s"] = k * K_I * values["I_I"] / values["m_I2"]
    values["g"] = G
    omega_l = values["l_I1"] / math.sqrt(values["m_I2"] / K_I)
    belt = {str(V0): V0 * omega_l for V0 in paper.CASES}
    values["v_I0"] = values["v_II0"] = min(paper.CASES) * omega_l
    return values, belt


def _reproduction(system: DimensionlessSystem, achieved: dict, numbers: dict) -> tuple[dict, dict, dict]:
    """(printed, scaled residuals, reproduced to the printed digits) per coefficient but k_I, k_II."""
    printed, scaled, reproduced = {}, {}, {}
    for name in system.coefficients:
        if name in ("k_I", "k_II"):
            continue
        value, hu, decimals = numbers[_section4_name(name)]
        printed[name] = value
        scaled[name] = abs(achieved[name] - value) / hu if hu else abs(achieved[name] - value)
        reproduced[name] = f"{achieved[name]:.{decimals}f}" == f"{value:.{decimals}f}"
    return printed, scaled, reproduced


def physical_parameters(system: DimensionlessSystem, k: float) -> dict:
    """The report's ``physical_parameters``: values (SI), what they give, whether all are reproduced."""
    numbers = section4_numbers()
    values, belt = _both_subsystems(system, _fit(system, numbers), k)
    achieved = physical_to_dimensionless(system, values)
    printed, scaled, reproduced = _reproduction(system, achieved, numbers)
    found = all(reproduced.values()) and all(x > 0 for x in values.values())
    return {
        "found": bool(found),
        "method": "scipy.optimize.least_squares (trf) over the logarithms of subsystem I's 19 parameters "
                  "(positivity), residuals = (derived - printed) / (half a unit in the last printed digit); "
                  "subsystem II = subsystem I; g = 9.81",
        "values": values,
        "units": {"m": "kg", "I": "kg m^2", "k_*x/y": "N/m", "k_s": "N m/rad", "l": "m", "v": "m/s", "g": "m/s^2"},
        "belt_speeds": belt,
        "achieved": {n: achieved[n] for n in printed},
        "printed": printed,
        "reproduced": reproduced,
        "scaled_residuals": scaled,
        "max_scaled_residual": max(scaled.values()),
        "coupling_note": f"k (= k_I = k_II) is not printed; k_s is chosen to give k = {k}",
        "proof_if_none": None if found else (
            "no positive parameter set found; see the 'consistency' checks for violated necessary conditions"),
    }
