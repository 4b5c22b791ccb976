"""One printed expression against its derived counterpart, over every reading of its OCR'd slots."""
from __future__ import annotations

import random
import re
from itertools import product
from tokenize import TokenError

import sympy as sp
from sympy.parsing.sympy_parser import parse_expr, standard_transformations

from .. import paper
from ..laws import eps
from ..model import t

_SLOT = re.compile(r"\$(\w+)")


def fill(template: str, choice: dict) -> str:
    """The template with each ``$slot`` replaced by the chosen reading."""
    return _SLOT.sub(lambda m: choice[m.group(1)], template)


def parse(text: str, ns: dict) -> sp.Expr | None:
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


def _numerically_different(a: sp.Expr, b: sp.Expr) -> bool:
    """Quick screen at a random positive point (only for expressions without functions)."""
    d = a - b
    if d.atoms(sp.Function) or d.atoms(sp.Derivative):
        return False
    rng = random.Random(12345)
    point = {x: sp.Float(rng.uniform(0.5, 2.0), 30) for x in sorted(d.free_symbols, key=lambda x: x.name)}
    try:
        va, vb = complex(a.xreplace(point)), complex(b.xreplace(point))
    except (TypeError, ValueError):
        return False
    return abs(va - vb) > 1e-12 * (1.0 + abs(va) + abs(vb))


def equal(a: sp.Expr, b: sp.Expr) -> bool:
    """Symbolic equality (after a numeric screen that rejects most differing pairs quickly)."""
    if _numerically_different(a, b):
        return False
    d = sp.expand(a - b)
    if d == 0:
        return True
    return sp.cancel(sp.together(d)) == 0


def _readings(item: paper.Printed, options: list, expected: sp.Expr, ns: dict) -> list[tuple]:
    """(choice, lhs - rhs or None, equals expected) for every combination of the options."""
    names = list(item.slots)
    rows = []
    for combo in product(*options):
        choice = dict(zip(names, combo))
        lhs, rhs = parse(fill(item.lhs, choice), ns), parse(fill(item.rhs, choice), ns)
        expr = None if lhs is None or rhs is None else lhs - rhs
        rows.append((choice, expr, expr is not None and equal(expr, expected)))
    return rows


def _slot_rows(item: paper.Printed, matches: list[tuple]) -> list[dict]:
    out = []
    for n, sl in item.slots.items():
        supported = sorted({r[0][n] for r in matches})
        out.append({
            "slot": n, "printed": sl.printed, "kind": sl.kind, "note": sl.note,
            "candidates": {r: (r in supported) for r in sl.readings},
            "correction": sl.correction,
            "supported": supported,
            "changes_math": not any(r in sl.readings for r in supported),
        })
    return out


def compare(item: paper.Printed, expected: sp.Expr, ns: dict) -> dict:
    """Try every reading of the item's slots (and, failing that, the corrections) against expected.

    Returns the item's result: ``status`` ``ok`` (the text as printed is the derived
    expression), ``ambiguous`` (some reading of an ambiguous token is) or ``wrong`` (only a
    correction, or nothing, is); ``explained`` says whether any reading or correction matched.
    """
    slots = item.slots.values()
    literal = _readings(item, [s.readings for s in slots], expected, ns)
    matches = [r for r in literal if r[2]]
    corrected = False
    if not matches and any(s.correction for s in slots):
        extended = _readings(item, [s.readings + ((s.correction,) if s.correction else ()) for s in slots],
                             expected, ns)
        matches = [r for r in extended if r[2]]
        corrected = True
    ambiguous = any(len(s.readings) > 1 for s in slots)
    status = ("ambiguous" if ambiguous else "ok") if matches and not corrected else "wrong"
    best = matches[0] if matches else literal[0]
    printed_expr = next((r[1] for r in literal if r[1] is not None), None)
    return {
        "location": item.location,
        "status": status,
        "explained": bool(matches),
        "printed": item.latex,
        "printed_expr": None if printed_expr is None else str(printed_expr),
        "supported_expr": None if best[1] is None or not best[2] else str(best[1]),
        "derived": str(expected),
        "slots": _slot_rows(item, matches),
        "note": item.note,
    }


def slot_findings(result: dict) -> list[dict]:
    """One finding per slot of a compared item, plus one if nothing explains the item."""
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
