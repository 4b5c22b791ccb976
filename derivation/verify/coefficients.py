"""The printed coefficient formulas (eqs. 10-29) against the coefficients the derivation finds."""
from __future__ import annotations

from .. import paper
from ..nondim import Coefficient, DimensionlessSystem
from .compare import compare, slot_findings
from .context import physical_namespace


def latex_label(name: str) -> str:
    """The paper's LaTeX label of a coefficient: ``c_II4`` -> ``c_{I I 4}``."""
    letter, _, rest = name.partition("_")
    return f"{letter}_{{{' '.join(rest)}}}"


def _missing(name: str, c: Coefficient) -> tuple[dict, list[dict]]:
    location, why = paper.MISSING_COEFFICIENTS.get(name, ("eqs. 10-29", "no printed formula"))
    entry = {"name": name, "location": location, "derived": str(c.definition), "printed": None,
             "printed_expr": None, "verdict": "missing", "readings": [], "note": why}
    finding = {"location": location, "printed": "(not printed)", "derived": f"{name} = {c.definition}",
               "kind": "missing", "changes_math": False, "note": why}
    return entry, [finding]


def _printed(name: str, c: Coefficient, item: paper.Printed, phys: dict) -> tuple[dict, list[dict]]:
    res = compare(item, c.definition, phys)
    entry = {"name": name, "location": item.location, "derived": str(c.definition),
             "printed": item.latex, "printed_expr": res["printed_expr"], "verdict": res["status"],
             "supported_expr": res["supported_expr"], "readings": res["slots"], "note": item.note}
    findings = slot_findings(res)
    label = item.latex.split("=")[0].strip()
    if label != latex_label(name):
        findings.append({"location": item.location, "printed": label, "derived": latex_label(name),
                         "kind": "typo", "changes_math": False, "note": "the coefficient's label is misprinted"})
    return entry, findings


def check_coefficients(system: DimensionlessSystem) -> tuple[list[dict], list[dict]]:
    """One entry per derived coefficient (verdict ok / ambiguous / wrong / missing) and the findings."""
    phys = physical_namespace(system.model)
    entries, findings = [], []
    for name, c in system.coefficients.items():
        item = paper.COEFFICIENTS.get(name)
        entry, found = _missing(name, c) if item is None else _printed(name, c, item, phys)
        entries.append(entry)
        findings += found
    for name in sorted(set(paper.COEFFICIENTS) - set(system.coefficients)):
        findings.append({"location": paper.COEFFICIENTS[name].location if paper.COEFFICIENTS[name] else "?",
                         "printed": name, "derived": "(no such coefficient)", "kind": "error",
                         "changes_math": True, "note": "printed coefficient the derivation does not produce"})
    return entries, findings
