"""Lagrange's equations of the second kind (eq. 1) -> equations of motion (eq. 9)."""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.physics.mechanics import LagrangesMethod, Point, ReferenceFrame

from .model import MechanicalModel, t


@dataclass
class EquationsOfMotion:
    """M(q) q'' = forcing(q, q', t), one row per generalised coordinate (eq. 9)."""

    model: MechanicalModel
    mass_matrix: sp.Matrix
    forcing: sp.Matrix

    def residuals(self) -> list[sp.Expr]:
        """Each equation as ``M q'' - forcing`` (= 0), the paper's form of eq. (9)."""
        qdd = sp.Matrix([c.diff(t, 2) for c in self.model.q])
        return list((self.mass_matrix * qdd - self.forcing).expand())


def lagrange_equations(model: MechanicalModel) -> EquationsOfMotion:
    """Apply eq. (1) with sympy.physics.mechanics.LagrangesMethod.

    Each non-conservative generalised force Q_i (eq. 3) is applied as a force along a fixed
    axis at a point moving with velocity dq_i/dt along that axis, so its virtual power is
    exactly Q_i dq_i.
    """
    frame = ReferenceFrame("N")
    origin = Point("O")
    origin.set_vel(frame, 0)
    forcelist = []
    for c, Q in zip(model.q, model.generalised_forces()):
        if Q != 0:
            p = origin.locatenew(f"P_{c.name}", c * frame.x)
            p.set_vel(frame, c.diff(t) * frame.x)
            forcelist.append((p, Q * frame.x))
    L = model.kinetic_energy() - model.potential_energy()
    lm = LagrangesMethod(L, model.q, forcelist=forcelist, frame=frame)
    lm.form_lagranges_equations()
    return EquationsOfMotion(model, sp.Matrix(lm.mass_matrix), sp.Matrix(lm.forcing).expand())
