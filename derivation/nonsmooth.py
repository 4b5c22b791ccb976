"""The dry-friction limit eps -> 0 of the derived model: mode fields and event data (eqs. 34-38).

From the :class:`~derivation.nondim.DimensionlessSystem` this module reads, per frictional
contact j (the coordinate X_j2 on belt j): the relative velocity v_j = V_j0 - dX_j2 (the argument
of f_jk in eq. 34), the normal force n_j (eqs. 32-33) and how the friction coefficient enters the
accelerations.  Replacing f_jk(v_j) by a free coefficient phi_j and the contact indicator by the
limit of the contact law for n > 0, the accelerations are affine in phi:

    x_pos'' = a0(x) + G(x) phi,     G[:, j] = d(x_pos'')/d(phi_j)  (load n_j c(n_j) in row X_j2).

The runtime (:mod:`stickslip.nonsmooth`) builds every mode from this: slip (phi_j = f_+(v_j) for
v_j > 0, f_-(v_j) for v_j < 0), stick (v_j = 0 held; phi_j solved so that v_j' = 0) and free
flight (n_j <= 0: phi_j = 0).  The kinetic laws f_+ and f_- are the limits eps -> 0+ of the
regularised law (eqs. 35-36) at fixed v > 0 and v < 0, taken by SymPy for any
:class:`~derivation.laws.Laws`; for the paper's law f_+(0+) = mu0, the default static coefficient.
"""
from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import sympy as sp

from stickslip.errors import ModelError

from .laws import Indicator, Laws
from .model import H
from .nondim import DimensionlessSystem


def dry_limit(law, widths: Sequence[sp.Symbol], sign: int) -> sp.Expr:
    """lim_{w -> 0+} law(v) for every regularisation width w, at fixed v of the given sign
    (+1: v > 0, -1: v < 0), as an expression in a real symbol ``v``."""
    fixed = sp.Symbol("v", positive=True)
    expr = law(sign * fixed).replace(Indicator, lambda a: sp.S.One)
    for w in widths:
        expr = sp.limit(expr, w, 0, "+")
    if expr.has(sp.Limit) or any(expr.has(w) for w in widths) or expr.is_finite is False:
        raise ModelError(f"the limit of law {law(sign * fixed)} as {list(widths)} -> 0+ is not a finite "
                         f"expression (got {expr}); the event-driven model needs one")
    return sp.simplify(expr.subs(fixed, sign * sp.Symbol("v", real=True)))


def _contacts(system: DimensionlessSystem) -> list[tuple[sp.Expr, sp.Expr, sp.Symbol]]:
    """(relative velocity, normal force, held velocity state) per friction function f_jk."""
    out = []
    for f, n_j in zip(system.friction_functions, system.normal_forces):
        args = {a.args[0] for acc in system.accelerations for a in acc.atoms(f)}
        if len(args) != 1:
            raise ModelError(f"friction function {f} appears with arguments {sorted(map(str, args))}; "
                             f"expected one relative velocity")
        v = args.pop()
        held = [s for s in system.velocities if v.has(s)]
        if len(held) != 1 or not sp.diff(v, held[0]).is_number or sp.diff(v, held[0]) == 0:
            raise ModelError(f"relative velocity {v} of {f} is not affine in one velocity state")
        out.append((v, n_j, held[0]))
    return out


def nonsmooth_functions(system: DimensionlessSystem, laws: Laws, parameters: Sequence[sp.Symbol],
                        modules) -> tuple[dict[str, ca.Function], dict]:
    """CasADi functions ``nonsmooth_parts(x, p) -> (a0, G, n, v)`` and ``nonsmooth_friction(v, p)
    -> (f_plus, f_minus)`` and the manifest entry describing the contacts.

    ``parameters`` is the generated model's parameter order, ``modules`` the SymPy -> CasADi
    mapping of :mod:`derivation.codegen`.  Raises ModelError when the model has no friction."""
    contacts = _contacts(system)
    if not contacts:
        raise ModelError("the model has no frictional contact (no friction function f_jk)")
    widths = list(laws.positive)
    f_plus, f_minus = dry_limit(laws.friction, widths, 1), dry_limit(laws.friction, widths, -1)
    c_dry = dry_limit(laws.contact, widths, 1)
    vsym = sp.Symbol("v", real=True)
    phi = [sp.Symbol(f"phi_{k}", real=True) for k in range(len(contacts))]
    acc = []
    for a in system.accelerations:
        a = a.replace(H, lambda n: c_dry.subs(vsym, n))
        for k, f in enumerate(system.friction_functions):
            a = a.replace(f, lambda _arg, k=k: phi[k])
        acc.append(sp.expand(a))
    a0 = [a.subs({s: 0 for s in phi}) for a in acc]
    G = [[sp.diff(a, s) for s in phi] for a in acc]
    v = [c[0] for c in contacts]
    n = [c[1] for c in contacts]
    states = system.states
    free = set().union(*(e.free_symbols for e in a0 + sum(G, []) + v + n + [f_plus, f_minus])) - set(states)
    missing = free - set(parameters) - {vsym}
    if missing:
        raise ModelError(f"dry-friction limit contains unknown symbols {sorted(map(str, missing))}")
    nx, npos, nc, npar = len(states), len(system.positions), len(contacts), len(parameters)
    x, p, vv = ca.SX.sym("x", nx), ca.SX.sym("p", npar), ca.SX.sym("v", nc)
    lam = sp.lambdify([states, parameters], [a0, G, n, v], modules=modules)
    A0, GG, N, V = lam(ca.vertsplit(x), ca.vertsplit(p))
    parts = ca.Function("nonsmooth_parts", [x, p],
                        [ca.vertcat(*map(ca.SX, A0)), ca.vertcat(*[ca.horzcat(*map(ca.SX, r)) for r in GG]),
                         ca.vertcat(*map(ca.SX, N)), ca.vertcat(*map(ca.SX, V))],
                        ["x", "p"], ["a0", "G", "n", "v"])
    kin = sp.lambdify([vsym, parameters], [f_plus, f_minus], modules=modules)
    fp = [kin(vv[k], ca.vertsplit(p)) for k in range(nc)]
    friction = ca.Function("nonsmooth_friction", [vv, p],
                           [ca.vertcat(*[ca.SX(a) for a, _ in fp]), ca.vertcat(*[ca.SX(b) for _, b in fp])],
                           ["v", "p"], ["f_plus", "f_minus"])
    names = system.state_names
    info = {"contacts": [{"label": s.label, "held_state": names.index(h.name),
                          "velocity_gain": float(sp.diff(vr, h)), "relative_velocity": str(vr),
                          "normal_force": str(nj)}
                         for s, (vr, nj, h) in zip(system.model.subsystems, contacts)],
            "n_positions": npos, "regularisation": [str(w) for w in widths],
            "kinetic_plus": str(f_plus), "kinetic_minus": str(f_minus), "contact_limit": str(c_dry),
            "static_default": str(sp.limit(f_plus, vsym, 0, "+"))}
    return {"nonsmooth_parts": parts, "nonsmooth_friction": friction}, info
