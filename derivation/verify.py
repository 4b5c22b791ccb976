"""Derived vs printed: findings, numeric consistency of section 4, a physical parameter set.

``verify()`` returns one JSON-serialisable report:

``coefficients``
    one entry per derived coefficient (eqs. 10-29): derived and printed formula and a verdict
    ``ok`` (the printed formula, read as printed, is the derived one), ``ambiguous`` (an OCR'd
    token has several readings and at least one combination gives the derived formula -- the
    ``readings`` field says which the derivation supports), ``wrong`` (no reading of the
    printed text gives the derived formula; ``readings`` gives the correction that does) or
    ``missing`` (not printed).
``findings``
    every discrepancy between what the paper prints and the derivation, with ``kind`` (typo,
    error, missing, notation) and ``changes_math``: True when no reading of the printed text
    gives the derived mathematics (a reader using it as printed gets different equations or
    values); False when a reading of it does (OCR ambiguity, notation) or nothing is printed.
``items``
    every printed expression that was compared (eqs. 5-9, 30-34, 39, text after eq. 3) and
    its status.
``consistency``
    identities and inequalities the coefficient definitions imply, checked on the section-4
    numbers with a tolerance propagated from half a unit in the last printed digit.
``physical_parameters``
    positive SI parameters (g = 9.81) reproducing every section-4 value to its printed digits.
"""
from __future__ import annotations

import copy
import json
import math
import re
import sys
from functools import lru_cache
from itertools import product
from tokenize import TokenError

import sympy as sp
from sympy.parsing.sympy_parser import parse_expr, standard_transformations

from . import paper
from .codegen import DEFAULT_COUPLING
from .lagrange import lagrange_equations
from .laws import Indicator, eps, stribeck_tanh
from .model import SPRINGS, H, build_model, t
from .nondim import physical_to_dimensionless, nondimensionalise

G = 9.81
#: The coupling k = k_I = k_II is not printed (paper.UNPRINTED_VALUES); k_s is chosen to give
#: the project's default coupling.
DEFAULT_K = DEFAULT_COUPLING
_SLOT = re.compile(r"\$(\w+)")


# ============================================================================ context
@lru_cache(maxsize=1)
def _context():
    model = build_model(2)
    eom = lagrange_equations(model)
    system = nondimensionalise(eom)
    return model, eom, system


def _physical_namespace(model) -> dict:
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


def _dimensionless_namespace(system) -> dict:
    ns = {s.name: s for s in system.states}
    ns.update({"dd" + p.name: sp.Symbol("dd" + p.name, real=True) for p in system.positions})
    ns.update({c.name: c.symbol for c in system.coefficients.values()})
    ns.update({c.name: c.symbol for c in system.belt_speeds.values()})
    ns.update({f.__name__: f for f in system.friction_functions})
    ns["One"] = H
    return ns


def _section4_symbol(name: str) -> sp.Symbol:
    return sp.Symbol(name, real=True)


def _identical_map(system) -> dict:
    """Paper coefficient symbol -> section-4 symbol (a_I1, a_II1 -> a_1; d_II* -> 1; k_I, k_II -> k)."""
    out = {}
    for c in system.coefficients.values():
        letter, _, rest = c.name.partition("_")
        if c.name == "f_g":
            out[c.symbol] = c.symbol
        elif letter == "d":
            out[c.symbol] = sp.S.One
        elif letter == "k":
            out[c.symbol] = _section4_symbol("k")
        else:
            out[c.symbol] = _section4_symbol(f"{letter}_{rest.lstrip('I')}")
    for b in system.belt_speeds.values():
        out[b.symbol] = _section4_symbol("V_0")
    return out


def _smoothed_contact(n):
    return sp.tanh(n / eps) ** 3 * Indicator(n)


def _eq39_namespace(system) -> dict:
    ns = _dimensionless_namespace(system)
    for sym in set(_identical_map(system).values()):
        if isinstance(sym, sp.Symbol):
            ns[sym.name] = sym
    ns["One"] = Indicator
    x = sp.Symbol("x_", real=True)
    for s in system.model.subsystems:
        ns[f"f_{s.label}n"] = sp.Lambda(x, _smoothed_contact(x))
    ns["eps"] = eps
    return ns


# ============================================================================ comparing
def _fill(template: str, choice: dict) -> str:
    return _SLOT.sub(lambda m: choice[m.group(1)], template)


def _parse(text: str, ns: dict):
    """Parse a template filled with readings; None if the printed text is not well formed."""
    try:
        expr = parse_expr(text, local_dict=dict(ns), transformations=standard_transformations)
    except (SyntaxError, TokenError, TypeError, sp.SympifyError):
        return None
    known = {v for v in ns.values() if isinstance(v, sp.Symbol)} | {t, eps}
    stray = {s for s in expr.free_symbols if s not in known and not s.name.startswith("x_")}
    if stray:
        raise RuntimeError(f"transcription uses unknown symbol(s) {sorted(map(str, stray))} in {text!r}")
    return expr


def _numerically_different(a, b) -> bool:
    """Quick screen at a random positive point (only for expressions without functions)."""
    d = a - b
    if d.atoms(sp.Function) or d.atoms(sp.Derivative):
        return False
    import random

    rng = random.Random(12345)
    point = {x: sp.Float(rng.uniform(0.5, 2.0), 30) for x in sorted(d.free_symbols, key=lambda x: x.name)}
    try:
        va, vb = complex(a.xreplace(point)), complex(b.xreplace(point))
    except (TypeError, ValueError):
        return False
    return abs(va - vb) > 1e-12 * (1.0 + abs(va) + abs(vb))


def _equal(a, b) -> bool:
    if _numerically_different(a, b):
        return False
    d = sp.expand(a - b)
    if d == 0:
        return True
    return sp.cancel(sp.together(d)) == 0


def _compare(item: paper.Printed, expected, ns: dict) -> dict:
    """Try every reading of the item's slots (and, failing that, the corrections) against expected."""
    names = list(item.slots)

    def run(options):
        rows = []
        for combo in product(*options):
            choice = dict(zip(names, combo))
            lhs, rhs = _parse(_fill(item.lhs, choice), ns), _parse(_fill(item.rhs, choice), ns)
            expr = None if lhs is None or rhs is None else lhs - rhs
            rows.append((choice, expr, expr is not None and _equal(expr, expected)))
        return rows

    literal = run([item.slots[n].readings for n in names])
    matches = [r for r in literal if r[2]]
    corrected = False
    if not matches and any(item.slots[n].correction for n in names):
        extended = run([item.slots[n].readings + ((item.slots[n].correction,) if item.slots[n].correction
                                                  else ()) for n in names])
        matches = [r for r in extended if r[2]]
        corrected = True
    ambiguous = any(len(item.slots[n].readings) > 1 for n in names)
    if matches and not corrected:
        status = "ambiguous" if ambiguous else "ok"
    else:
        status = "wrong"
    best = (matches[0] if matches else literal[0])
    printed_expr = next((r[1] for r in literal if r[1] is not None), None)
    slots = []
    for n in names:
        sl = item.slots[n]
        supported = sorted({r[0][n] for r in matches})
        slots.append({
            "slot": n, "printed": sl.printed, "kind": sl.kind, "note": sl.note,
            "candidates": {r: (r in supported) for r in sl.readings},
            "correction": sl.correction,
            "supported": supported,
            "changes_math": not any(r in sl.readings for r in supported),
        })
    return {
        "location": item.location,
        "status": status,
        "explained": bool(matches),
        "printed": item.latex,
        "printed_expr": None if printed_expr is None else str(printed_expr),
        "supported_expr": None if best[1] is None or not best[2] else str(best[1]),
        "derived": str(expected),
        "slots": slots,
        "note": item.note,
    }


def _slot_findings(result: dict) -> list[dict]:
    out = []
    for s in result["slots"]:
        out.append({
            "location": result["location"],
            "printed": s["printed"],
            "derived": " or ".join(r if r.isidentifier() else repr(r) for r in s["supported"])
                       if s["supported"] else "(no reading explains it)",
            "kind": s["kind"],
            "changes_math": bool(s["changes_math"]),
            "readings": s["candidates"],
            "note": s["note"],
        })
    if not result["explained"]:
        out.append({
            "location": result["location"], "printed": result["printed_expr"] or result["printed"],
            "derived": result["derived"], "kind": "error", "changes_math": True, "readings": {},
            "note": "printed and derived differ beyond every recorded reading and correction",
        })
    return out


# ============================================================================ printed items
def _check_items(model, eom, system) -> tuple[list[dict], list[dict], dict]:
    """All printed expressions vs the derivation -> (item results, findings, extra facts)."""
    phys = _physical_namespace(model)
    dimless = _dimensionless_namespace(system)
    friction = model.friction_forces()
    items: list[dict] = []
    facts: dict = {}

    def add(item, expected, ns):
        items.append(_compare(item, expected, ns))
        return items[-1]

    add(paper.EQ7, model.kinetic_energy(), phys)

    # eq. 8, term by term: derived terms keyed by their spring (or m g) symbol.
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
        lit = _parse(_fill(item.lhs, {n: s.readings[0] for n, s in item.slots.items()}), phys)
        printed_V += lit
        k = key(lit)
        seen.add(k)
        add(item, derived_terms[k], phys)
    missing_terms = [str(derived_terms[k]) for k in derived_terms if k not in seen]
    facts["eq8_missing_terms"] = missing_terms
    # which printed eq. 9 rows the printed eq. 8 (as printed) would not give
    plain = {c: sp.Symbol(c.func.__name__) for c in model.q}
    pV, dV = printed_V.xreplace(plain), V.xreplace(plain)
    facts["eq8_printed_vs_derived_rows"] = [
        c.func.__name__ for c in model.q if sp.expand(pV.diff(plain[c]) - dV.diff(plain[c])) != 0]

    # eq. 9 against M q'' - forcing with the friction forces substituted.
    residuals = [r.subs(friction) for r in eom.residuals()]
    for c, r in zip(model.q, residuals):
        add(paper.EQ9[c.func.__name__], r, phys)

    for s in model.subsystems:
        add(paper.RELATIVE_VELOCITIES[s.label], s.relative_velocity, phys)
        add(paper.NORMAL_FORCES[s.label], s.normal_force, phys)
        F = next(F for F in model.friction_placeholders if F.name == f"F_fr{s.label}")
        add(paper.FRICTION_FORCES[s.label], friction[F], phys)
    for name, b in system.belt_speeds.items():
        add(paper.BELT_SPEEDS[name], b.definition, phys)
    for s, n in zip(model.subsystems, system.normal_forces):
        add(paper.DIMENSIONLESS_NORMAL_FORCES[s.label], n, dimless)

    # eq. 34 and eq. 39 against x'' - accelerations.
    dd = [dimless["dd" + p.name] for p in system.positions]
    rows = [a - acc for a, acc in zip(dd, system.accelerations)]
    for p, r in zip(system.positions, rows):
        add(paper.EQ34[p.name], r, dimless)
    ident = _identical_map(system)
    ns39 = _eq39_namespace(system)
    for p, r in zip(system.positions, rows):
        expected = r.subs(ident).replace(H, _smoothed_contact)
        add(paper.EQ39[p.name], expected, ns39)

    # eqs. 35-38 against the laws the code uses.
    law = stribeck_tanh()
    v, n = sp.Symbol("v", real=True), sp.Symbol("n", real=True)
    law_ns = {"v": v, "n": n, "eps": eps, "One": Indicator, **{p.name: p for p in law.parameters}}
    add(paper.FRICTION_LAW, law.friction(v), law_ns)
    add(paper.CONTACT_LAW, law.contact(n), law_ns)

    findings = [f for res in items for f in _slot_findings(res)]
    for f in findings:
        if f["location"] == "eq. 8, term k_II1x":
            f["eq9_rows_not_given_by_printed_eq8"] = facts["eq8_printed_vs_derived_rows"]
    for term in missing_terms:
        findings.append({"location": "eq. 8", "printed": "(no term)", "derived": term, "kind": "missing",
                         "changes_math": True, "note": "a term of the derived potential is not printed"})
    return items, findings, facts


def _coefficients(system) -> tuple[list[dict], list[dict]]:
    model = system.model
    phys = _physical_namespace(model)
    entries, findings = [], []
    for name, c in system.coefficients.items():
        item = paper.COEFFICIENTS.get(name)
        if item is None:
            location, why = paper.MISSING_COEFFICIENTS.get(name, ("eqs. 10-29", "no printed formula"))
            entries.append({"name": name, "location": location, "derived": str(c.definition),
                            "printed": None, "printed_expr": None, "verdict": "missing", "readings": [],
                            "note": why})
            findings.append({"location": location, "printed": "(not printed)",
                             "derived": f"{name} = {c.definition}", "kind": "missing", "changes_math": False,
                             "note": why})
            continue
        res = _compare(item, c.definition, phys)
        entries.append({"name": name, "location": item.location, "derived": str(c.definition),
                        "printed": item.latex, "printed_expr": res["printed_expr"], "verdict": res["status"],
                        "supported_expr": res["supported_expr"], "readings": res["slots"], "note": item.note})
        findings += _slot_findings(res)
        label = item.latex.split("=")[0].strip()
        if label != _latex_label(name):
            findings.append({"location": item.location, "printed": label, "derived": _latex_label(name),
                             "kind": "typo", "changes_math": False, "note": "the coefficient's label is misprinted"})
    extra = sorted(set(paper.COEFFICIENTS) - set(system.coefficients))
    for name in extra:
        findings.append({"location": paper.COEFFICIENTS[name].location if paper.COEFFICIENTS[name] else "?",
                         "printed": name, "derived": "(no such coefficient)", "kind": "error",
                         "changes_math": True, "note": "printed coefficient the derivation does not produce"})
    return entries, findings


def _latex_label(name: str) -> str:
    letter, _, rest = name.partition("_")
    return f"{letter}_{{{' '.join(rest)}}}"


# ============================================================================ text findings
def _text_findings(model) -> list[dict]:
    out = []
    loc, text, n_printed = paper.TEXT_LENGTHS
    used = max(int(m) for item in paper.EQ8 for m in re.findall(r"l_I+(\d)", item.lhs))
    if used != n_printed:
        out.append({"location": loc, "printed": text, "derived": f"i = 1, 2, ..., {used} (eq. 8 uses l_I{used}, "
                    f"l_II{used}; the model has {len(model.subsystems[0].l)} lengths)", "kind": "typo",
                    "changes_math": False, "note": "the length index range stops one short"})

    loc, text, lists = paper.TEXT_SPRINGS
    derived_lists = {ax: tuple(int(s[0]) for s in SPRINGS if s[1] == ax) for ax in "xy"}
    agree = all(tuple(lists[ax]) == derived_lists[ax] for ax in "xy")
    out.append({"location": loc, "printed": text,
                "derived": r"k_{I i x}, k_{I I i x}, k_{I j y}, k_{I I j y} (i = 1,2,4,5,6; j = 3,4,5,6)",
                "kind": "typo", "changes_math": not agree,
                "note": "spring names garbled (k_{I I x} for k_{I i x}, k_{I J j y} for k_{I I j y}); the index "
                        f"lists {'agree' if agree else 'disagree'} with eq. 8"})

    loc, text, printed, meant = paper.TEXT_EQ9_INTRO
    V = model.potential_energy()
    velocity_free = all(V.diff(c.diff(t)) == 0 for c in model.q)
    out.append({"location": loc, "printed": text, "derived": meant, "kind": "typo", "changes_math": False,
                "note": f"{printed} is identically zero (V depends on q only: {velocity_free}); eq. 1 has dV/dq"})

    loc, text, other = paper.TEXT_INDICATOR
    out.append({"location": loc, "printed": text, "derived": other, "kind": "notation", "changes_math": False,
                "note": "the contact indicator is named bold I in eq. 4 and 1 elsewhere"})

    loc, text = paper.UNCLOSED_INDICATOR_BRACKETS
    unclosed = [it.location for it in (*paper.FRICTION_FORCES.values(), paper.EQ9["x_I2"], paper.EQ9["x_II2"])
                if it.latex.count(r"\left(") > it.latex.count(r"\right)")]
    out.append({"location": loc, "printed": text, "derived": "1(m_I2 g - (k_I3y y_I1 - k_I3y l_I3 phi_I))",
                "kind": "typo", "changes_math": False,
                "note": f"the bracket of 1( is closed by an invisible \\right. ({', '.join(unclosed)})"})

    for v0, figs in paper.FIGURE_GROUPS.items():
        for fig in figs:
            cap_v0, caption = paper.FIGURES[fig]
            if cap_v0 != v0:
                out.append({"location": f"Fig. {fig} caption", "printed": caption,
                            "derived": caption.replace(f"{cap_v0}", f"{v0}"), "kind": "typo",
                            "changes_math": False,
                            "note": f"section 5 says Figs. {', '.join(map(str, figs))} show the V0 = {v0} case "
                                    f"(companions of Figs. {', '.join(str(f) for f in figs if f != fig)})"})

    decimal_commas = [k for k, (_, txt) in paper.SECTION4.items() if re.search(r"\d,\d", txt)]
    for key, (_, txt) in paper.SECTION4.items():
        labels = [lab.strip() for lab in txt.split("=")[:-1]]
        m = re.fullmatch(r"([a-z]+)(\d)", key)
        if m and len(labels) >= 3:
            want = f"{m.group(1)}_{{{m.group(2)}}}"
            if labels[-1] != want:
                out.append({"location": "section 4", "printed": txt, "derived": txt.replace(labels[-1], want),
                            "kind": "typo", "changes_math": False,
                            "note": f"the collective symbol is misprinted ({labels[-1]} for {want}; eq. 39 uses "
                                    f"{want})"})
    if decimal_commas:
        out.append({"location": "section 4", "printed": paper.SECTION4[decimal_commas[0]][1],
                    "derived": paper.SECTION4[decimal_commas[0]][1].replace(",", "."), "kind": "notation",
                    "changes_math": False, "note": f"decimal commas ({len(decimal_commas)} values)"})
    shown = {"chaotic" if "chaotic" in what else "periodic" for what in paper.CASES.values()}
    for loc, text, claimed in paper.CLAIMS.values():
        unshown = [c for c in claimed if c not in shown]
        if unshown:
            out.append({"location": loc, "printed": text,
                        "derived": f"section 5 shows {len(paper.CASES)} cases: "
                                   + "; ".join(f"V0 = {v0}: {what}" for v0, what in paper.CASES.items()),
                        "kind": "missing", "changes_math": False,
                        "note": f"claimed but not shown in section 5: {', '.join(unshown)}"})
    for name, (loc, why) in paper.UNPRINTED_VALUES.items():
        if name not in paper.SECTION4:
            out.append({"location": loc, "printed": "(no value)", "derived": f"{name} = ? (free parameter)",
                        "kind": "missing", "changes_math": False, "note": why})
    return out


# ============================================================================ consistency
def _half_unit(text: str) -> tuple[float, int]:
    number = text.split("=")[-1].strip()
    decimals = len(number.split(",")[1]) if "," in number else 0
    return 0.5 * 10.0 ** (-decimals), decimals


def _section4_numbers() -> dict[str, tuple[float, float, int]]:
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


def _evaluate(expr, numbers):
    syms = sorted(expr.free_symbols, key=lambda s: s.name)
    subs = {s: numbers[s.name][0] for s in syms}
    value = float(expr.subs(subs))
    tol = sum(abs(float(expr.diff(s).subs(subs))) * numbers[s.name][1] for s in syms)
    return value, tol


def _consistency(system) -> list[dict]:
    defs = {c.symbol: c.definition for c in system.coefficients.values()}
    C = {c.name: c.symbol for c in system.coefficients.values()}
    ident = _identical_map(system)
    numbers = _section4_numbers()
    out = []

    def as_section4(expr):
        return expr.subs(ident)

    identities = [
        ("a_I2/a_I3 = c_I1/c_I4 (i.e. a2/a3 = c1/c4)", C["a_I2"] / C["a_I3"] - C["c_I1"] / C["c_I4"]),
        ("b_I2/a_I3 = c_I2/c_I4 (i.e. b2/a3 = c2/c4)", C["b_I2"] / C["a_I3"] - C["c_I2"] / C["c_I4"]),
        ("a_II2/a_II3 = (c_II1/c_II4) d_II2/d_II1 (i.e. a2/a3 = c1/c4)",
         C["a_II2"] / C["a_II3"] - C["c_II1"] / C["c_II4"] * C["d_II2"] / C["d_II1"]),
        ("b_II2/a_II3 = (c_II2/c_II4) d_II2/d_II1 (i.e. b2/a3 = c2/c4)",
         C["b_II2"] / C["a_II3"] - C["c_II2"] / C["c_II4"] * C["d_II2"] / C["d_II1"]),
    ]
    for check, expr in identities:
        proved = sp.simplify(expr.subs(defs)) == 0
        value, tol = _evaluate(as_section4(expr), numbers)
        out.append({"check": check, "kind": "identity", "proved_from_definitions": bool(proved),
                    "value": value, "tolerance": tol, "ok": bool(proved and abs(value) <= tol),
                    "tolerance_basis": "half a unit in the last printed digit of each value, propagated linearly"})

    d_ratio = sp.simplify((C["d_II2"] / C["d_II1"]).subs(defs))
    l_I1, l_II1 = (s.l[0] for s in system.model.subsystems)
    value = numbers["d_2"][0] / numbers["d_1"][0] - 1.0
    out.append({"check": "d_II2/d_II1 = l_II1/l_I1, so the printed d_II1 = d_II2 = 1 forces l_II1 = l_I1",
                "kind": "identity", "proved_from_definitions": bool(sp.simplify(d_ratio - l_II1 / l_I1) == 0),
                "value": value, "tolerance": 0.0, "ok": bool(value == 0.0 and d_ratio == l_II1 / l_I1),
                "tolerance_basis": "d_II1 = d_II2 = 1 are exact for identical subsystems"})

    inequalities = [
        ("a1/a3 >= 1  [a_I1/a_I3 - 1 = (k_I4x + k_I5x + k_I6x)/(k_I1x + k_I2x)]", C["a_I1"] / C["a_I3"] - 1),
        ("b1/a3 >= e1  [b_I1/a_I3 - e_I1 = (k_I4y + k_I5y + k_I6y)/(k_I1x + k_I2x)]",
         C["b_I1"] / C["a_I3"] - C["e_I1"]),
        ("c3/c4 >= 1 + e2^2/e1  [the other springs' l^2 terms]",
         C["c_I3"] / C["c_I4"] - 1 - C["e_I2"] ** 2 / C["e_I1"]),
    ]
    for check, expr in inequalities:
        physical = sp.simplify(expr.subs(defs))
        proved = bool(physical.is_nonnegative)
        value, tol = _evaluate(as_section4(expr), numbers)
        out.append({"check": check, "kind": "inequality", "proved_from_definitions": proved,
                    "physical_form": str(physical), "value": value, "tolerance": tol,
                    "ok": bool(proved and value >= -tol),
                    "tolerance_basis": "value must be >= -tolerance (half a unit in the last digit, propagated)"})

    # Cauchy-Schwarz on the x- and (non-3y) y-springs: (sum k s)^2 <= (sum k)(sum k s^2).
    a1, a2, a3, b1, b2, c3, c4, e1, e2 = (_section4_symbol(n) for n in
                                          ("a_1", "a_2", "a_3", "b_1", "b_2", "c_3", "c_4", "e_1", "e_2"))
    cs = (c3 / c4 - 1 - e2**2 / e1) - (a2 / a3 - 1) ** 2 / (a1 / a3 - 1) - (b2 / a3 - e2) ** 2 / (b1 / a3 - e1)
    value, tol = _evaluate(cs, numbers)
    out.append({"check": "c3/c4 - 1 - e2^2/e1 >= (a2/a3 - 1)^2/(a1/a3 - 1) + (b2/a3 - e2)^2/(b1/a3 - e1) "
                         "[Cauchy-Schwarz over springs 4x, 5x, 6x and 4y, 5y, 6y]",
                "kind": "inequality", "proved_from_definitions": False, "value": value, "tolerance": tol,
                "ok": bool(value >= -tol),
                "tolerance_basis": "value must be >= -tolerance; sufficiency is shown by physical_parameters"})

    positive = ["f_g", "e_1", "e_2", "a_1", "a_3", "b_1", "c_3", "c_4"]
    out.append({"check": "positive by definition: " + ", ".join(positive), "kind": "inequality",
                "proved_from_definitions": all(bool(defs[C[n if n == 'f_g' else
                                                         n.replace('_', '_I')]].is_positive) for n in positive),
                "value": min(numbers[n][0] for n in positive), "tolerance": 0.0,
                "ok": all(numbers[n][0] > 0 for n in positive),
                "tolerance_basis": "sign only"})

    law = stribeck_tanh()
    differ = {p.name: (d, paper.SECTION4[p.name][0]) for p, d in law.parameters.items()
              if d != paper.SECTION4[p.name][0]}
    out.append({"check": "friction/contact law defaults (derivation/laws.py) equal section 4's mu0, alpha, beta, eps",
                "kind": "identity", "proved_from_definitions": True, "value": float(len(differ)),
                "tolerance": 0.0, "ok": not differ, "mismatches": differ, "tolerance_basis": "exact"})

    # identical subsystems: every II coefficient becomes the I one (section 4's 'a_I1 = a_II1 = a_1').
    I, II = system.model.subsystems
    swap = {}
    for a, b in ((II.m1, I.m1), (II.m2, I.m2), (II.inertia, I.inertia), (II.v0, I.v0)):
        swap[a] = b
    swap.update({II.k[k]: I.k[k] for k in SPRINGS})
    swap.update({lb: la for la, lb in zip(I.l, II.l)})
    mismatches = []
    for name, c in system.coefficients.items():
        if "II" not in name:
            continue
        letter, _, rest = name.partition("_")
        target = sp.S.One if letter == "d" else defs[C[f"{letter}_I{rest[2:]}"]]
        if sp.simplify(c.definition.subs(swap) - target) != 0:
            mismatches.append(name)
    out.append({"check": "identical subsystems: each II coefficient equals its I counterpart, d_II1 = d_II2 = 1, "
                         "k_I = k_II (so eq. 39's a_1 ... e_2, k are well defined)",
                "kind": "identity", "proved_from_definitions": not mismatches, "value": float(len(mismatches)),
                "tolerance": 0.0, "ok": not mismatches, "mismatches": mismatches,
                "tolerance_basis": "symbolic"})
    return out


# ============================================================================ physical parameters
_FIT = ("a_I1", "a_I2", "a_I3", "b_I1", "b_I2", "c_I1", "c_I2", "c_I3", "c_I4", "f_g", "e_I1", "e_I2")


def _physical_parameters(system, k: float = DEFAULT_K) -> dict:
    """Least squares over log-parameters of subsystem I; subsystem II copies subsystem I."""
    import numpy as np
    from scipy.optimize import least_squares

    model = system.model
    I, II = model.subsystems
    g = next(p for p in model.parameters if p.name == "g")
    unknowns = [I.m1, I.m2, I.inertia, *I.k.values(), *I.l]
    defs = {c.name: c.definition for c in system.coefficients.values()}
    numbers = _section4_numbers()

    def s4(name):
        return "f_g" if name == "f_g" else name.replace("_I", "_")

    target = np.array([numbers[s4(n)][0] for n in _FIT])
    half = np.array([numbers[s4(n)][1] for n in _FIT])
    f = sp.lambdify(unknowns + [g], [defs[n] for n in _FIT], "numpy")

    def residual(z):
        return (np.array(f(*np.exp(z), G)) - target) / half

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
    z0 = np.log([guess[u] for u in unknowns])
    sol = least_squares(residual, z0, method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=20000)
    if np.max(np.abs(sol.fun)) >= 1.0:  # squeeze the worst residual: minimise a high power norm
        sol = least_squares(lambda z: residual(z) ** 4, sol.x, method="trf", xtol=1e-15, ftol=1e-15,
                            max_nfev=20000)
    values_I = {u.name: float(x) for u, x in zip(unknowns, np.exp(sol.x))}
    # subsystem II = subsystem I; k_s from the unprinted coupling k = k_I = k_II.
    values = dict(values_I)
    values.update({b.name: values_I[a.name] for a, b in
                   ((I.m1, II.m1), (I.m2, II.m2), (I.inertia, II.inertia))})
    values.update({II.k[s].name: values_I[I.k[s].name] for s in SPRINGS})
    values.update({lb.name: values_I[la.name] for la, lb in zip(I.l, II.l)})
    K_I = values["k_I1x"] + values["k_I2x"]
    values["k_s"] = k * K_I * values["I_I"] / values["m_I2"]
    values["g"] = G
    omega_l = values["l_I1"] / math.sqrt(values["m_I2"] / K_I)  # v = V * l_I1 / T0
    belt = {str(V0): V0 * omega_l for V0 in paper.CASES}
    first = min(paper.CASES)
    values["v_I0"] = values["v_II0"] = first * omega_l

    achieved = physical_to_dimensionless(system, values)
    printed = {}
    scaled = {}
    reproduced = {}
    for name in system.coefficients:
        if name in ("k_I", "k_II"):
            continue
        value, hu, decimals = numbers["f_g" if name == "f_g" else
                                      f"{name.split('_')[0]}_{name.split('_')[1].lstrip('I')}"]
        printed[name] = value
        scaled[name] = abs(achieved[name] - value) / hu if hu else abs(achieved[name] - value)
        reproduced[name] = f"{achieved[name]:.{decimals}f}" == f"{value:.{decimals}f}"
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


# ============================================================================ report
def verify(k: float = DEFAULT_K) -> dict:
    """Compare everything the paper prints with the derivation; return the JSON report."""
    return copy.deepcopy(_verify(float(k)))


@lru_cache(maxsize=4)
def _verify(k: float) -> dict:
    model, eom, system = _context()
    items, item_findings, facts = _check_items(model, eom, system)
    coefficients, coef_findings = _coefficients(system)
    findings = item_findings + coef_findings + _text_findings(model)
    consistency = _consistency(system)
    physical = _physical_parameters(system, k)
    counts: dict[str, int] = {}
    for f in findings:
        counts[f["kind"]] = counts.get(f["kind"], 0) + 1
    verdicts: dict[str, int] = {}
    for c in coefficients:
        verdicts[c["verdict"]] = verdicts.get(c["verdict"], 0) + 1
    return {
        "paper": "Dynamics of two coupled 4-DOF mechanical linear sliding systems with dry friction",
        "summary": {
            "findings": len(findings),
            "findings_by_kind": counts,
            "findings_changing_math": sum(bool(f["changes_math"]) for f in findings),
            "coefficient_verdicts": verdicts,
            "items_checked": len(items),
            "items_unexplained": [i["location"] for i in items if not i["explained"]],
            "consistency_ok": all(c["ok"] for c in consistency),
            "physical_parameters_found": physical["found"],
        },
        "coefficients": coefficients,
        "findings": findings,
        "items": items,
        "consistency": consistency,
        "physical_parameters": physical,
        "facts": facts,
    }


def _text_report(report: dict) -> str:
    s = report["summary"]
    lines = [f"stickslip verify: {report['paper']}", ""]
    lines.append(f"Printed items checked: {s['items_checked']}"
                 + (f"; unexplained: {', '.join(s['items_unexplained'])}" if s["items_unexplained"] else ""))
    lines.append("Coefficients (eqs. 10-29): " + ", ".join(f"{v} {k}" for k, v in sorted(s["coefficient_verdicts"].items())))
    for c in report["coefficients"]:
        if c["verdict"] != "ok":
            detail = "; ".join(f"{r['printed']} -> {' or '.join(r['supported']) or '?'}"
                               for r in c["readings"] if len(r["candidates"]) > 1 or r["changes_math"])
            lines.append(f"  {c['name']:6s} {c['verdict']:9s} ({c['location']}) {detail}")
    lines.append("")
    lines.append(f"Findings: {s['findings']} (" + ", ".join(f"{v} {k}" for k, v in sorted(s["findings_by_kind"].items()))
                 + f"; {s['findings_changing_math']} change the mathematics)")
    for f in report["findings"]:
        mark = "!" if f["changes_math"] else " "
        lines.append(f" {mark} [{f['kind']}] {f['location']}: printed {f['printed']!s:.60} -> {f['derived']!s:.60}")
    lines.append("")
    lines.append("Consistency of the section-4 numbers:")
    for c in report["consistency"]:
        lines.append(f"  {'ok  ' if c['ok'] else 'FAIL'} {c['check']}: value {c['value']:.6g} "
                     f"(tolerance {c['tolerance']:.2g})")
    p = report["physical_parameters"]
    lines.append("")
    lines.append(f"Physical parameters reproducing section 4: {'found' if p['found'] else 'NOT found'} "
                 f"(max scaled residual {p['max_scaled_residual']:.3g}; < 1 means within half a last digit)")
    for name, value in p["values"].items():
        if "_II" not in name:
            lines.append(f"  {name:6s} = {value:.6g}")
    lines.append(f"  ({p['coupling_note']}; subsystem II = subsystem I)")
    return "\n".join(lines)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, bool) or obj is None or isinstance(obj, (int, str)):
        return obj
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else str(obj)
    try:
        return float(obj)
    except (TypeError, ValueError):
        return str(obj)


def cli(as_json: bool = False) -> int:
    """Print the report (readable, or one JSON object); 0 whenever it ran, whatever it found."""
    try:
        report = _jsonable(verify())
    except Exception as exc:  # could not run
        print(f"stickslip verify: could not run: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    if as_json:
        sys.stdout.write(json.dumps(report, indent=1, sort_keys=False) + "\n")
    else:
        print(_text_report(report))
    return 0
