"""Every printed expression (eqs. 5-9, 30-39, text after eq. 3) against the derivation."""
from __future__ import annotations

import sympy as sp

from .. import paper
from ..lagrange import EquationsOfMotion
from ..laws import Indicator, eps, stribeck_tanh
from ..model import SPRINGS, H, MechanicalModel
from ..nondim import DimensionlessSystem
from .compare import compare, fill, parse, slot_findings
from .context import (dimensionless_namespace, eq39_namespace, identical_map, physical_namespace,
                      smoothed_contact)


class _Items:
    """Collects compared items in the order they are checked."""

    def __init__(self) -> None:
        self.results: list[dict] = []

    def add(self, item: paper.Printed, expected: sp.Expr, ns: dict) -> None:
        self.results.append(compare(item, expected, ns))


def _eq8(items: _Items, model: MechanicalModel, phys: dict) -> dict:
    """Eq. (8) term by term, keyed by each term's spring (or m g) symbol; returns the facts
    about terms the paper leaves out and the eq. (9) rows the printed eq. (8) would change."""
    springs = {s.k[k] for s in model.subsystems for k in SPRINGS} | set(model.couplings)
    masses = {s.m1 for s in model.subsystems}

    def key(term):
        ks = term.free_symbols & springs
        return next(iter(ks)) if ks else next(iter(term.free_symbols & masses))

    V = model.potential_energy()
    derived_terms = {key(term): term for term in sp.Add.make_args(V)}
    seen = set()
    printed_V = sp.S.Zero
    for item in paper.EQ8:
        lit = parse(fill(item.lhs, {n: s.readings[0] for n, s in item.slots.items()}), phys)
        printed_V += lit
        seen.add(key(lit))
        items.add(item, derived_terms[key(lit)], phys)
    plain = {c: sp.Symbol(c.func.__name__) for c in model.q}
    pV, dV = printed_V.xreplace(plain), V.xreplace(plain)
    return {
        "eq8_missing_terms": [str(derived_terms[k]) for k in derived_terms if k not in seen],
        "eq8_printed_vs_derived_rows": [c.func.__name__ for c in model.q
                                        if sp.expand(pV.diff(plain[c]) - dV.diff(plain[c])) != 0],
    }


def _eq9_and_forces(items: _Items, model: MechanicalModel, eom: EquationsOfMotion,
                    system: DimensionlessSystem, phys: dict) -> None:
    """Eq. (9) with the friction forces substituted; eqs. (3)-(6) and (30)-(33) per subsystem."""
    friction = model.friction_forces()
    for c, r in zip(model.q, eom.residuals()):
        items.add(paper.EQ9[c.func.__name__], r.subs(friction), phys)
    for s in model.subsystems:
        items.add(paper.RELATIVE_VELOCITIES[s.label], s.relative_velocity, phys)
        items.add(paper.NORMAL_FORCES[s.label], s.normal_force, phys)
        F = next(F for F in model.friction_placeholders if F.name == f"F_fr{s.label}")
        items.add(paper.FRICTION_FORCES[s.label], friction[F], phys)
    for name, b in system.belt_speeds.items():
        items.add(paper.BELT_SPEEDS[name], b.definition, phys)
    dimless = dimensionless_namespace(system)
    for s, n in zip(model.subsystems, system.normal_forces):
        items.add(paper.DIMENSIONLESS_NORMAL_FORCES[s.label], n, dimless)


def _eq34_eq39(items: _Items, system: DimensionlessSystem) -> None:
    """Eqs. (34) and (39) against x'' - accelerations (eq. 39: identical subsystems, eq. 37's contact)."""
    dimless = dimensionless_namespace(system)
    dd = [dimless["dd" + p.name] for p in system.positions]
    rows = [a - acc for a, acc in zip(dd, system.accelerations)]
    for p, r in zip(system.positions, rows):
        items.add(paper.EQ34[p.name], r, dimless)
    ident = identical_map(system)
    ns39 = eq39_namespace(system)
    for p, r in zip(system.positions, rows):
        items.add(paper.EQ39[p.name], r.subs(ident).replace(H, smoothed_contact), ns39)


def _laws(items: _Items) -> None:
    """Eqs. (35)-(38) against the laws the code uses (derivation/laws.py)."""
    law = stribeck_tanh()
    v, n = sp.Symbol("v", real=True), sp.Symbol("n", real=True)
    law_ns = {"v": v, "n": n, "eps": eps, "One": Indicator, **{p.name: p for p in law.parameters}}
    items.add(paper.FRICTION_LAW, law.friction(v), law_ns)
    items.add(paper.CONTACT_LAW, law.contact(n), law_ns)


def check_items(model: MechanicalModel, eom: EquationsOfMotion,
                system: DimensionlessSystem) -> tuple[list[dict], list[dict], dict]:
    """All printed expressions vs the derivation -> (item results, findings, extra facts)."""
    phys = physical_namespace(model)
    items = _Items()
    items.add(paper.EQ7, model.kinetic_energy(), phys)
    facts = _eq8(items, model, phys)
    _eq9_and_forces(items, model, eom, system, phys)
    _eq34_eq39(items, system)
    _laws(items)
    findings = [f for res in items.results for f in slot_findings(res)]
    for f in findings:
        if f["location"] == "eq. 8, term k_II1x":
            f["eq9_rows_not_given_by_printed_eq8"] = facts["eq8_printed_vs_derived_rows"]
    for term in facts["eq8_missing_terms"]:
        findings.append({"location": "eq. 8", "printed": "(no term)", "derived": term, "kind": "missing",
                         "changes_math": True, "note": "a term of the derived potential is not printed"})
    return items.results, findings, facts
