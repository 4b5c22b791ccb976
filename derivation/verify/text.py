"""Findings in the paper's prose, captions and section-4 listing (not in its equations).

Each finder takes the mechanical model and returns its findings; :data:`FINDERS` lists them in
report order and :func:`text_findings` runs them.
"""
from __future__ import annotations

import re
from collections.abc import Callable

from .. import paper
from ..model import SPRINGS, MechanicalModel, t


def _finding(location: str, printed: str, derived: str, kind: str, note: str,
             changes_math: bool = False) -> dict:
    return {"location": location, "printed": printed, "derived": derived, "kind": kind,
            "changes_math": changes_math, "note": note}


def _lengths(model: MechanicalModel) -> list[dict]:
    loc, text, n_printed = paper.TEXT_LENGTHS
    used = max(int(m) for item in paper.EQ8 for m in re.findall(r"l_I+(\d)", item.lhs))
    if used == n_printed:
        return []
    return [_finding(loc, text, f"i = 1, 2, ..., {used} (eq. 8 uses l_I{used}, l_II{used}; the model has "
                                f"{len(model.subsystems[0].l)} lengths)", "typo",
                     "the length index range stops one short")]


def _springs(model: MechanicalModel) -> list[dict]:
    loc, text, lists = paper.TEXT_SPRINGS
    derived_lists = {ax: tuple(int(s[0]) for s in SPRINGS if s[1] == ax) for ax in "xy"}
    agree = all(tuple(lists[ax]) == derived_lists[ax] for ax in "xy")
    return [_finding(loc, text, r"k_{I i x}, k_{I I i x}, k_{I j y}, k_{I I j y} (i = 1,2,4,5,6; j = 3,4,5,6)",
                     "typo", "spring names garbled (k_{I I x} for k_{I i x}, k_{I J j y} for k_{I I j y}); the "
                             f"index lists {'agree' if agree else 'disagree'} with eq. 8", not agree)]


def _eq9_intro(model: MechanicalModel) -> list[dict]:
    loc, text, printed, meant = paper.TEXT_EQ9_INTRO
    V = model.potential_energy()
    velocity_free = all(V.diff(c.diff(t)) == 0 for c in model.q)
    return [_finding(loc, text, meant, "typo",
                     f"{printed} is identically zero (V depends on q only: {velocity_free}); eq. 1 has dV/dq")]


def _indicator(model: MechanicalModel) -> list[dict]:
    loc, text, other = paper.TEXT_INDICATOR
    out = [_finding(loc, text, other, "notation", "the contact indicator is named bold I in eq. 4 and 1 elsewhere")]
    loc, text = paper.UNCLOSED_INDICATOR_BRACKETS
    unclosed = [it.location for it in (*paper.FRICTION_FORCES.values(), paper.EQ9["x_I2"], paper.EQ9["x_II2"])
                if it.latex.count(r"\left(") > it.latex.count(r"\right)")]
    out.append(_finding(loc, text, "1(m_I2 g - (k_I3y y_I1 - k_I3y l_I3 phi_I))", "typo",
                        f"the bracket of 1( is closed by an invisible \\right. ({', '.join(unclosed)})"))
    return out


def _captions(model: MechanicalModel) -> list[dict]:
    out = []
    for v0, figs in paper.FIGURE_GROUPS.items():
        for fig in figs:
            cap_v0, caption = paper.FIGURES[fig]
            if cap_v0 != v0:
                out.append(_finding(f"Fig. {fig} caption", caption, caption.replace(f"{cap_v0}", f"{v0}"), "typo",
                                    f"section 5 says Figs. {', '.join(map(str, figs))} show the V0 = {v0} case "
                                    f"(companions of Figs. {', '.join(str(f) for f in figs if f != fig)})"))
    return out


def _section4_labels(model: MechanicalModel) -> list[dict]:
    out = []
    for key, (_, txt) in paper.SECTION4.items():
        labels = [lab.strip() for lab in txt.split("=")[:-1]]
        m = re.fullmatch(r"([a-z]+)(\d)", key)
        if m and len(labels) >= 3:
            want = f"{m.group(1)}_{{{m.group(2)}}}"
            if labels[-1] != want:
                out.append(_finding("section 4", txt, txt.replace(labels[-1], want), "typo",
                                    f"the collective symbol is misprinted ({labels[-1]} for {want}; eq. 39 uses "
                                    f"{want})"))
    decimal_commas = [k for k, (_, txt) in paper.SECTION4.items() if re.search(r"\d,\d", txt)]
    if decimal_commas:
        first = paper.SECTION4[decimal_commas[0]][1]
        out.append(_finding("section 4", first, first.replace(",", "."), "notation",
                            f"decimal commas ({len(decimal_commas)} values)"))
    return out


def _claims(model: MechanicalModel) -> list[dict]:
    shown = {"chaotic" if "chaotic" in what else "periodic" for what in paper.CASES.values()}
    out = []
    for loc, text, claimed in paper.CLAIMS.values():
        unshown = [c for c in claimed if c not in shown]
        if unshown:
            out.append(_finding(loc, text, f"section 5 shows {len(paper.CASES)} cases: "
                                + "; ".join(f"V0 = {v0}: {what}" for v0, what in paper.CASES.items()),
                                "missing", f"claimed but not shown in section 5: {', '.join(unshown)}"))
    return out


def _unprinted_values(model: MechanicalModel) -> list[dict]:
    return [_finding(loc, "(no value)", f"{name} = ? (free parameter)", "missing", why)
            for name, (loc, why) in paper.UNPRINTED_VALUES.items() if name not in paper.SECTION4]


#: The finders, in report order.
FINDERS: tuple[Callable[[MechanicalModel], list[dict]], ...] = (
    _lengths, _springs, _eq9_intro, _indicator, _captions, _section4_labels, _claims, _unprinted_values)


def text_findings(model: MechanicalModel) -> list[dict]:
    """Every finding of :data:`FINDERS`, in order."""
    return [f for finder in FINDERS for f in finder(model)]
