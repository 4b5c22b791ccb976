"""The verify report: its summary, the readable text form, and NaN-free JSON.

``to_jsonable`` is private to this package until the runtime's ``stickslip.support.to_jsonable``
lands (the same contract: NumPy and other numbers -> plain Python, non-finite -> None).
"""
from __future__ import annotations

import json
import math
from numbers import Integral


def summary(items: list[dict], coefficients: list[dict], findings: list[dict], consistency: list[dict],
            physical: dict) -> dict:
    """Counts of findings by kind, coefficient verdicts, unexplained items and the two overall checks."""
    counts: dict[str, int] = {}
    for f in findings:
        counts[f["kind"]] = counts.get(f["kind"], 0) + 1
    verdicts: dict[str, int] = {}
    for c in coefficients:
        verdicts[c["verdict"]] = verdicts.get(c["verdict"], 0) + 1
    return {
        "findings": len(findings),
        "findings_by_kind": counts,
        "findings_changing_math": sum(bool(f["changes_math"]) for f in findings),
        "coefficient_verdicts": verdicts,
        "items_checked": len(items),
        "items_unexplained": [i["location"] for i in items if not i["explained"]],
        "consistency_ok": all(c["ok"] for c in consistency),
        "physical_parameters_found": physical["found"],
    }


def _coefficient_lines(report: dict) -> list[str]:
    s = report["summary"]
    lines = ["Coefficients (eqs. 10-29): "
             + ", ".join(f"{v} {k}" for k, v in sorted(s["coefficient_verdicts"].items()))]
    for c in report["coefficients"]:
        if c["verdict"] != "ok":
            detail = "; ".join(f"{r['printed']} -> {' or '.join(r['supported']) or '?'}"
                               for r in c["readings"] if len(r["candidates"]) > 1 or r["changes_math"])
            lines.append(f"  {c['name']:6s} {c['verdict']:9s} ({c['location']}) {detail}")
    return lines


def _finding_lines(report: dict) -> list[str]:
    s = report["summary"]
    lines = [f"Findings: {s['findings']} ("
             + ", ".join(f"{v} {k}" for k, v in sorted(s["findings_by_kind"].items()))
             + f"; {s['findings_changing_math']} change the mathematics)"]
    for f in report["findings"]:
        mark = "!" if f["changes_math"] else " "
        lines.append(f" {mark} [{f['kind']}] {f['location']}: printed {f['printed']!s:.60} -> {f['derived']!s:.60}")
    return lines


def _physical_lines(report: dict) -> list[str]:
    p = report["physical_parameters"]
    lines = [f"Physical parameters reproducing section 4: {'found' if p['found'] else 'NOT found'} "
             f"(max scaled residual {p['max_scaled_residual']:.3g}; < 1 means within half a last digit)"]
    lines += [f"  {name:6s} = {value:.6g}" for name, value in p["values"].items() if "_II" not in name]
    lines.append(f"  ({p['coupling_note']}; subsystem II = subsystem I)")
    return lines


def text_report(report: dict) -> str:
    """The report as readable text (what ``stickslip verify`` prints)."""
    s = report["summary"]
    lines = [f"stickslip verify: {report['paper']}", ""]
    lines.append(f"Printed items checked: {s['items_checked']}"
                 + (f"; unexplained: {', '.join(s['items_unexplained'])}" if s["items_unexplained"] else ""))
    lines += _coefficient_lines(report) + [""] + _finding_lines(report) + [""]
    lines.append("Consistency of the section-4 numbers:")
    for c in report["consistency"]:
        lines.append(f"  {'ok  ' if c['ok'] else 'FAIL'} {c['check']}: value {c['value']:.6g} "
                     f"(tolerance {c['tolerance']:.2g})")
    lines += [""] + _physical_lines(report)
    return "\n".join(lines)


def to_jsonable(obj):
    """Plain JSON types: dict keys as str, tuples as lists, integers as int, other numbers as float, non-finite -> None,
    anything else as its str."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, bool) or obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, Integral):
        return int(obj)
    try:
        value = float(obj)
    except (TypeError, ValueError):
        return str(obj)
    return value if math.isfinite(value) else None


def to_json(report: dict) -> str:
    """One JSON object (strict: no NaN), indented, keys in report order."""
    return json.dumps(to_jsonable(report), indent=1, sort_keys=False, allow_nan=False) + "\n"
