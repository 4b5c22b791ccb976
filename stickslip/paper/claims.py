"""The paper's claims (section 5, abstract, conclusions) and the verdicts computed against them."""
from __future__ import annotations

from derivation.paper import CASES

from ..regimes import MAX_PERIOD, n_significant

REGIME_WORDS = ("hyperchaotic", "quasi-periodic", "fixed point", "chaotic", "periodic", "transient", "escaping",
                "unbounded / drifting", "unbounded", "multistable", "undecided")


def paper_cases() -> dict[float, str]:
    """The paper's two cases: belt speed V0 -> the regime it claims (section 5)."""
    return {float(k): str(v) for k, v in CASES.items()}


def claimed_regime(text: str) -> str:
    """The regime word a claim names first (``"chaotic (Figs. 2-4 ...)"`` -> ``"chaotic"``)."""
    low = text.lower()
    hits = [(low.find(w), -len(w), w) for w in REGIME_WORDS if w in low]
    if not hits:
        return "unknown"
    return min(hits)[2]


#: (claimed, measured) -> verdict; everything else is "not reproduced"
_VERDICTS = {("chaotic", "chaotic"): "reproduced", ("chaotic", "hyperchaotic"): "reproduced",
             ("hyperchaotic", "hyperchaotic"): "reproduced", ("hyperchaotic", "chaotic"): "partly",
             ("periodic", "periodic"): "reproduced", ("periodic", "quasi-periodic"): "partly",
             ("quasi-periodic", "quasi-periodic"): "reproduced", ("quasi-periodic", "periodic"): "partly",
             ("fixed point", "fixed point"): "reproduced"}


def verdict(claimed: str, measured: str) -> str:
    """``reproduced`` / ``partly`` / ``not reproduced`` / ``undecided`` from the claimed and measured
    regimes: "not reproduced" only for a decided mismatch.  Hyperchaos counts as chaos;
    quasi-periodic and periodic are 'partly' each other."""
    if measured.startswith("undecided"):
        return "undecided"
    return _VERDICTS.get((claimed, measured), "not reproduced")


def evidence(case: dict) -> str:
    """The verdict's evidence in words: the label, what it rests on, span, step and the stiffness
    monitor, the exponents with standard errors."""
    span, st = case["span"], case.get("stiffness") or {}
    sp = (f"over tau in [{span[0]:,.0f}, {span[1]:,.0f}] from the paper's zero initial state, RK4 h = {case['h']:g} "
          f"(max h|lambda| = {st.get('max_h_lambda', float('nan')):.2f}, "
          f"{'inside' if st.get('inside', True) else 'OUTSIDE'} RK4's stability region |h lambda| <= 2.785)")
    if case.get("in_manifold_exponents") is not None:
        ex, se, which = case["in_manifold_exponents"], case["in_manifold_stderr"], "in-manifold (synchronous)"
    else:
        ex, se, which = case["exponents"], case["exponent_stderr"], "full-space"
    n = n_significant(ex, se)
    eq = case.get("equilibrium") or {}
    stab = ""
    if eq.get("max_real_part_in_phase") is not None:
        stab = (f"; the equilibrium's in-phase eigenvalues have max Re {eq['max_real_part_in_phase']:+.1e}, its "
                f"transverse ones {eq['max_real_part_transverse']:+.1e}")
    flag = " THE RUN IS FLAGGED BY THE STIFFNESS MONITOR: the label is not trustworthy." if case.get("flagged") else ""
    return (f"**{case['label']}** {sp}: {case['label_basis']}{stab}. Largest {which} Lyapunov exponent "
            f"{ex[0]:+.4f} ± {se[0]:.4f} ({n} resolved positive: beyond 4 standard errors and 0.001); largest excursion of a position "
            f"{case['amplitude']:.1e}. The paper claims {case['claimed_regime']} motion; measured: "
            f"{case['regime']}.{flag}")


def claim_comparison(summary: dict) -> list[dict]:
    """One computed statement per claim of the paper (abstract and conclusions)."""
    cases = summary["cases"]
    runs = [(f"V0 = {c['V0']:g} (paper case, zero start)", c["regime"]) for c in cases]
    runs += [(f"V0 = {p['V0']:g} (probe, zero start)", p.get("measured", p["regime"])) for p in summary["probes"]]
    for c in cases:
        runs += [(f"V0 = {c['V0']:g}, k = {s['k']:g}, perturbed start", s["perturbed_regime"])
                 for s in c["coupling_scan"]]

    def where(*regimes):
        return [name for name, r in runs if r in regimes]

    out = []
    along = summary.get("along_V0")
    for claim, regimes in (("chaos", ("chaotic", "hyperchaotic")), ("periodicity", ("periodic",)),
                           ("quasi-periodicity", ("quasi-periodic",)), ("hyperchaos", ("hyperchaotic",))):
        found, (atlas, text) = where(*regimes), along_V0(along, regimes)
        out.append({"claim": claim, "found": bool(found) or bool(atlas), "where": found, "along_V0": atlas,
                    "statement": (("found at " + "; ".join(found)) if found else
                                  f"not found in the {len(runs)} single-start runs") + text})
    eq_rest = [f"V0 = {c['V0']:g}" for c in cases if c["regime"] == "fixed point"]
    stable_ranges = _stable_ranges(summary)
    atlas, text = along_V0(along, ("fixed point",))
    out.append({"claim": "fixed points", "found": bool(eq_rest) or bool(stable_ranges) or bool(atlas),
                "where": eq_rest, "along_V0": atlas,
                "statement": "one equilibrium at every V0 on the branch; "
                + ("in-phase stable for V0 in " + ", ".join(f"[{a:g}, {b:g}]" for a, b in stable_ranges)
                   if stable_ranges else "never in-phase stable")
                + (f"; the paper-protocol run comes to rest at {', '.join(eq_rest)}" if eq_rest else "") + text})
    sync_parts = []
    for c in cases:
        scan = c["coupling_scan"]
        by = {state: [e["k"] for e in scan if e["synchronisation"] == state]
              for state in ("stable", "unstable", "undecided")}
        desc = "; ".join(f"{state} for k in {ks}" for state, ks in by.items() if ks)
        rms = ", ".join(f"{e['perturbed_sync_rms']:.1e}" for e in scan)
        basis = "; ".join(f"k = {e['k']:g}: {e['synchronisation_basis']}" for e in scan)
        sync_parts.append(f"V0 = {c['V0']:g}: the zero start stays exactly synchronous (error "
                          f"{c['synchronisation_error']['rms']:.1e}, by symmetry); the synchronous motion is "
                          f"transversally {desc} ({basis}); a perturbation of "
                          f"{summary['settings']['perturbation']:g} grows to a synchronisation error (rms) of "
                          f"{rms} at k = {[e['k'] for e in scan]}")
    out.append({"claim": "synchronisation", "found": True, "where": [], "statement": "; ".join(sync_parts)})
    return out


#: how a torus is searched for (the rules of stickslip.motion), said where none is found
TORUS_SEARCH = ("a torus needs two exponents resolved zero, two incommensurate spectral lines and no section "
                f"recurrence within {MAX_PERIOD} crossings")


def along_V0(along: dict | None, kinds: tuple) -> tuple[list[dict], str]:
    """Where along V0 (the attractor continuation of ``reproduce``) attractors of ``kinds`` were
    found: [{V0, label, fraction, interval}], and a clause saying so, with the search made."""
    if not along:
        return [], ""
    hits = [{"V0": r["V0"], "label": a["label"], "fraction": a["fraction"], "interval": a["interval"]}
            for r in along["rows"] for a in r["attractors"] if a["kind"] in kinds]
    vals = along["values"]
    search = (f"along V0 ({len(vals)} values in [{min(vals):g}, {max(vals):g}], k = {along['k']:g}, {along['n']} "
              f"generic starts within {along['size']:g} of the zero state each, within {along['budget']:,.0f} tau)")
    if not hits:
        torus = f"; {TORUS_SEARCH}" if "quasi-periodic" in kinds else ""
        return [], f"; {search}: at none of the values{torus}"
    cells = [f"V0 = {h['V0']:g} ({h['label']}, {h['fraction']:.0%} of the starts)" for h in hits]
    return hits, f"; {search}: " + ", ".join(cells)


def _stable_ranges(summary: dict) -> list[list[float]]:
    """V0 intervals where the in-phase block is stable, from the bifurcation list."""
    bifs = [b for b in summary["bifurcations"] if b.get("subspace") in ("in-phase", None)]
    a, b, _ = summary["settings"]["continuation"]
    edges = [a] + sorted(x["V0"] for x in bifs) + [b]
    ranges = []
    after = {round(x["V0"], 12): x.get("unstable_after", 1) for x in bifs}
    before0 = bifs[0].get("unstable_before", 1) if bifs else None
    for lo, hi in zip(edges, edges[1:]):
        n_unstable = before0 if lo == a else after.get(round(lo, 12), 1)
        if n_unstable == 0:
            ranges.append([round(lo, 5), round(hi, 5)])
    return ranges


