"""Mechanical model of n coupled 4-DOF sliding systems (paper eqs. 2-8).

Each subsystem ``j`` (Roman label I, II, ...) has the generalised coordinates
``x_j1, y_j1, phi_j, x_j2`` (eq. 2), its own masses, springs and lengths (eq. 8) and a
belt speed ``v_j0``.  Neighbouring subsystems are coupled by torsional springs ``k_s``
(paper, n = 2) or ``k_s1 ... k_s{n-1}`` (chains).  Friction (eqs. 3-6) is kept symbolic:
``mu_jk(v_j0 - dx_j2/dt) * N_j * H(N_j)`` with ``H`` the contact indicator of eq. (4).
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import sympy as sp
from sympy.physics.mechanics import dynamicsymbols

from stickslip.errors import ModelError

ROMAN = ("I", "II", "III", "IV", "V", "VI", "VII", "VIII", "IX", "X")

#: Per-subsystem physical parameters, named as in eq. (8) with the subsystem label after "_".
SPRINGS = ("1x", "2x", "3y", "4x", "4y", "5x", "5y", "6x", "6y")
N_LENGTHS = 7

t = dynamicsymbols._t  # the time symbol LagrangesMethod differentiates by
g = sp.Symbol("g", positive=True)
H = sp.Function("H")  # contact indicator 1(N) of eq. (4)


def _pos(name: str) -> sp.Symbol:
    return sp.Symbol(name, positive=True)


@dataclass(frozen=True)
class Subsystem:
    """One 4-DOF sliding system: coordinates, parameters, friction placeholder."""

    label: str
    q: tuple  # x1, y1, phi, x2 as functions of t
    m1: sp.Symbol
    m2: sp.Symbol
    inertia: sp.Symbol
    k: dict  # spring id ("1x", ...) -> stiffness symbol
    l: tuple  # l_1 ... l_7
    v0: sp.Symbol
    mu: sp.Function  # kinetic friction coefficient mu_jk

    @property
    def normal_force(self) -> sp.Expr:
        """N_j = m_j2 g - (k_j3y y_j1 - k_j3y l_j3 phi_j) (text after eq. 3)."""
        _, y1, phi, _ = self.q
        return self.m2 * g - (self.k["3y"] * y1 - self.k["3y"] * self.l[2] * phi)

    @property
    def relative_velocity(self) -> sp.Expr:
        return self.v0 - self.q[3].diff(t)

    def potential(self) -> sp.Expr:
        """This subsystem's part of eq. (8) (coupling spring excluded)."""
        x1, y1, phi, x2 = self.q
        k, l = self.k, self.l
        return (
            sp.Rational(1, 2) * k["1x"] * (x1 + l[0] * phi - x2) ** 2
            + sp.Rational(1, 2) * k["2x"] * (x1 + l[0] * phi - x2) ** 2
            + sp.Rational(1, 2) * k["3y"] * (y1 - l[2] * phi) ** 2
            + sp.Rational(1, 2) * k["4x"] * (x1 - l[1] * phi) ** 2
            + sp.Rational(1, 2) * k["4y"] * (y1 - l[3] * phi) ** 2
            + sp.Rational(1, 2) * k["5x"] * (x1 + l[4] * phi) ** 2
            + sp.Rational(1, 2) * k["5y"] * (y1 - l[5] * phi) ** 2
            + sp.Rational(1, 2) * k["6x"] * (x1 - l[1] * phi) ** 2
            + sp.Rational(1, 2) * k["6y"] * (y1 + l[6] * phi) ** 2
            + self.m1 * g * y1
        )

    def kinetic(self) -> sp.Expr:
        """This subsystem's part of eq. (7)."""
        x1, y1, phi, x2 = (c.diff(t) for c in self.q)
        return (
            sp.Rational(1, 2) * self.m1 * (x1**2 + y1**2)
            + sp.Rational(1, 2) * self.inertia * phi**2
            + sp.Rational(1, 2) * self.m2 * x2**2
        )


def _subsystem(label: str) -> Subsystem:
    q = tuple(dynamicsymbols(f"{name}_{label}{suffix}") for name, suffix in
              (("x", "1"), ("y", "1"), ("phi", ""), ("x", "2")))
    return Subsystem(
        label=label,
        q=q,
        m1=_pos(f"m_{label}1"),
        m2=_pos(f"m_{label}2"),
        inertia=_pos(f"I_{label}"),
        k={s: _pos(f"k_{label}{s}") for s in SPRINGS},
        l=tuple(_pos(f"l_{label}{i}") for i in range(1, N_LENGTHS + 1)),
        v0=_pos(f"v_{label}0"),
        mu=sp.Function(f"mu_{label}k"),
    )


#: Extra generalised forces: a function of the model returning {coordinate: force expression}.
ExtraForces = Callable[["MechanicalModel"], Mapping[sp.Function, sp.Expr]]


@dataclass
class MechanicalModel:
    """T (eq. 7), V (eq. 8) and the non-conservative generalised forces Q_n (eqs. 3-6)."""

    subsystems: tuple[Subsystem, ...]
    couplings: tuple[sp.Symbol, ...]
    extra_forces: ExtraForces | None = None
    extra_parameters: tuple[sp.Symbol, ...] = ()
    friction_placeholders: tuple[sp.Symbol, ...] = field(init=False)

    def __post_init__(self) -> None:
        self.friction_placeholders = tuple(sp.Symbol(f"F_fr{s.label}") for s in self.subsystems)

    @property
    def n(self) -> int:
        return len(self.subsystems)

    @property
    def q(self) -> list:
        """Generalised coordinates in paper order (eq. 2)."""
        return [c for s in self.subsystems for c in s.q]

    @property
    def parameters(self) -> list[sp.Symbol]:
        """Physical parameters, subsystem by subsystem, then couplings, g and extras."""
        out: list[sp.Symbol] = []
        for s in self.subsystems:
            out += [s.m1, s.m2, s.inertia, *s.k.values(), *s.l, s.v0]
        return out + list(self.couplings) + [g] + list(self.extra_parameters)

    def kinetic_energy(self) -> sp.Expr:
        return sp.Add(*(s.kinetic() for s in self.subsystems))

    def potential_energy(self) -> sp.Expr:
        coupling = sp.Add(*(
            sp.Rational(1, 2) * ks * (a.q[2] - b.q[2]) ** 2
            for ks, a, b in zip(self.couplings, self.subsystems, self.subsystems[1:])
        ))
        return sp.Add(*(s.potential() for s in self.subsystems)) + coupling

    def friction_forces(self) -> dict[sp.Symbol, sp.Expr]:
        """Placeholder symbol F_frj -> mu_jk(v_j0 - dx_j2/dt) N_j H(N_j) (eqs. 5-6)."""
        return {F: s.mu(s.relative_velocity) * s.normal_force * H(s.normal_force)
                for F, s in zip(self.friction_placeholders, self.subsystems)}

    def generalised_forces(self) -> list[sp.Expr]:
        """Q_n of eq. (3) with the friction forces as placeholders, plus any extra forces."""
        Q = {c: sp.S.Zero for c in self.q}
        for F, s in zip(self.friction_placeholders, self.subsystems):
            Q[s.q[3]] += F
        if self.extra_forces is not None:
            for c, f in self.extra_forces(self).items():
                if c not in Q:
                    raise ModelError(f"extra force on unknown coordinate {c!r}; allowed: {self.q}")
                Q[c] += f
        return [Q[c] for c in self.q]


def build_model(n: int = 2, *, extra_forces: ExtraForces | None = None,
                extra_parameters: tuple[sp.Symbol, ...] = ()) -> MechanicalModel:
    """Chain of ``n`` subsystems coupled by torsional springs (n = 2 is the paper, n = 1 ref. [4])."""
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ModelError(f"number of subsystems n={n!r} is invalid; allowed: an integer n >= 1")
    if n > len(ROMAN):
        raise ModelError(f"number of subsystems n={n} is too large; allowed: 1 <= n <= {len(ROMAN)}")
    subs = tuple(_subsystem(ROMAN[i]) for i in range(n))
    couplings = (_pos("k_s"),) if n == 2 else tuple(_pos(f"k_s{i}") for i in range(1, n))
    return MechanicalModel(subs, couplings, extra_forces, tuple(extra_parameters))
