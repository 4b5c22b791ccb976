"""From task results to the entries of ``summary.json``: one per paper case, its k scan, the whole."""
from __future__ import annotations

import numpy as np

from .. import __version__
from ..regimes import (AMPLITUDE_TOL, STABLE, Label, decide, full_space_label, orbit_text, regime_of, sync_stability,
                       union)
from .claims import claim_comparison, claimed_regime, evidence, paper_cases, verdict
from .settings import Settings


def equilibrium_entry(equilibria: list[dict]) -> dict | None:
    """The first equilibrium with the largest real parts of its in-phase and transverse blocks."""
    if not equilibria:
        return None
    e = equilibria[0]
    sym, anti = e.get("in_phase_eigenvalues"), e.get("anti_phase_eigenvalues")
    top = lambda ev: None if ev is None else max(r for r, _ in ev)  # noqa: E731
    return {"point": e["state"], "stable": e["stable"], "max_real_part": e["max_real_part"],
            "stable_in_phase": None if sym is None else bool(top(sym) < 0), "max_real_part_in_phase": top(sym),
            "stable_transverse": None if anti is None else bool(top(anti) < 0),
            "max_real_part_transverse": top(anti),
            "normal_forces": e.get("normal_forces"), "contact": e.get("contact"), "count": len(equilibria)}


def measured(label: Label) -> str:
    """The regime a verdict compares with the claim: what a converging transient converges to,
    else the label's category."""
    return label.attractor if label.regime == "transient" else label.regime


def decided_label(d: dict) -> Label:
    """The :class:`Label` of a :func:`stickslip.paper.tasks.task_decide` result."""
    return Label(d["regime"], d["label"], d["attractor"], d["basis"], d["flagged"])


def decided_entry(d: dict) -> dict:
    """One row of the decided motions: start, label, full-space label, evidence, span, members, cost."""
    ex = d.get("exponents") or {}
    return {"V0": d["V0"], "k": d["k"], "start": "zero" if not d["perturbation"] else
            f"{d['perturb_state']} = {d['perturbation']:g}", "regime": measured(decided_label(d)), "label": d["label"],
            "full_space": d.get("full_space"), "synchronisation": d.get("synchronisation"), "basis": d["basis"],
            "span": d["span"], "budget": d["budget"],
            "members": len(d["members"]), "stopped": d["stopped"], "flagged": d["flagged"],
            "exponents": ex.get("values"), "stderr": ex.get("stderr"), "cpu_seconds": d["cpu_seconds"],
            "seconds": d["seconds"]}


def synchronisation_of(dec: dict | None, tr, amp: float, eq: dict | None) -> tuple[str, str]:
    """("stable" | "unstable" | "undecided", basis) of a zero start's synchronisation at one k: the
    decided ensemble's (``dec``, :func:`stickslip.regime`: eigenvalues, multipliers or transverse
    exponents run until resolved) where there is one, else the paper-protocol window's exponents
    ``tr`` (or the equilibrium's eigenvalues at rest, :func:`~stickslip.regimes.sync_stability`)."""
    if dec is not None and dec.get("synchronisation"):
        return dec["synchronisation"], f"{dec['synchronisation_basis']}; decided over {dec['span']:,.0f} tau"
    return sync_stability(tr, amp, eq)


def _perturbed_label(pr: dict) -> Label:
    return Label(pr["regime"], pr["label"], pr["attractor"], pr["basis"], pr["flagged"])


def scan_entry(results: dict, i: int, k: float, st: Settings, equilibria_k: dict) -> dict:
    """For one k: transverse exponents of the zero-start (synchronous) orbit, its regime in the
    full phase space (its decided label, the same at every k within the manifold, with this k's
    synchronisation; on the manifold the spectrum is the union of the in-manifold and the
    transverse exponents), and the regime of a slightly asymmetric start (decided)."""
    tr, pr = results[("transverse", i, k)], results[("perturbed", i, k)]
    dp = results.get(("decided", st.cases[i], k, st.perturbation))
    if dp is not None:  # the decided label of the perturbed start, where there is one
        pr = dict(pr, regime=dp["regime"], label=dp["label"], attractor=dp["attractor"], basis=dp["basis"],
                  flagged=dp["flagged"])
    amp, mx = results[("case", i)]["amplitude"], results[("case", i)]["maxima"]
    main = results[("transverse", i, st.k)].tangential  # the in-manifold motion is the same for every k
    if k == st.k:  # the case's own full spectrum (a longer run)
        zero = regime_of(results[("lyapunov", i)], amp, mx)
    else:
        zero = regime_of(union(tr, main) if main is not None else tr, amp, mx)
    eq = equilibria_k.get((i, k))
    c = results[("case", i)]
    dz = results.get(("decided", st.cases[i], st.k, 0.0))  # the zero start's motion, decided (any k: in-manifold)
    label = (decided_label(dz) if dz is not None
             else decide(c["evidence"], main if main is not None else results[("lyapunov", i)]))
    sync_state, basis = synchronisation_of(results.get(("decided", st.cases[i], k, 0.0)), tr,
                                           0.0 if label.attractor == "fixed point" else amp, eq)
    return {"k": k, "zero_start_regime_full_space": full_space_label(label, sync_state, _perturbed_label(pr)),
            "zero_start_exponent_regime_full_space": zero,
            "zero_start_regime_in_manifold": regime_of(main, amp, mx) if main else None,
            "transverse_max": float(np.max(tr.exponents)), "transverse_stderr": float(tr.stderr[0]),
            "equilibrium_transverse_max_real": eq.get("max_real_part_transverse") if eq else None,
            "synchronisation": sync_state, "synchronisation_basis": basis,
            "synchronisation_stable": STABLE[sync_state],
            "perturbed_regime": measured(_perturbed_label(pr)), "perturbed_label": pr["label"],
            "perturbed_basis": pr["basis"], "perturbed_flagged": pr["flagged"], "perturbed_step": pr["step"],
            "perturbed_max_h_lambda": pr["max_h_lambda"], "perturbed_lambda1": pr["lambda1"],
            "perturbed_stderr1": pr["stderr1"],
            "perturbed_sync_rms": pr["sync_rms"], "perturbed_amplitude": pr["amplitude"],
            "perturbed_span": pr["span"], "perturbed_h": pr["h"]}


def case_entry(results: dict, i: int, V0: float, st: Settings, equilibria_k: dict) -> dict:
    """One paper case: claim, measured regime (in-manifold and full space), exponents,
    synchronisation, equilibrium, section, spectra, stick-slip, k scan, verdict and evidence."""
    c, ly, tr = results[("case", i)], results[("lyapunov", i)], results[("transverse", i, st.k)]
    amp, tg = c["amplitude"], tr.tangential
    claims = paper_cases()
    claim = claims.get(V0, claims.get(round(V0, 6), "no claim"))
    eq = equilibrium_entry(c["equilibria"])
    window = decide(c["evidence"], tg if tg else ly)  # the paper protocol's window alone
    dec = results.get(("decided", V0, st.k, 0.0))
    label = decided_label(dec) if dec else window
    # at (or converging to) the equilibrium its transverse eigenvalues decide synchronisation exactly
    sync_state, basis = synchronisation_of(dec, tr, 0.0 if label.attractor == "fixed point" else amp, eq)
    # the zero start stays exactly on the synchronisation manifold: the label of the motion reads
    # the in-manifold exponents; the full-space one says whether the synchronous motion is stable
    pr = results[("perturbed", i, st.k)] if ("perturbed", i, st.k) in results else None
    entry = {
        "V0": V0, "k": st.k, "claim": claim, "claimed_regime": claimed_regime(claim),
        "regime": measured(label), "label": label.text, "label_basis": label.basis, "flagged": label.flagged,
        "regime_full_space": dec["full_space"] if dec and dec.get("full_space") else
        full_space_label(label, sync_state, _perturbed_label(pr) if pr else None),
        "window_label": window.text, "decided": dec is not None,
        "exponent_regime_full_space": regime_of(ly, amp, c["maxima"]),
        "evidence_numbers": c["evidence"], "stiffness": c["evidence"].get("stiffness"),
        "maxima_X_I2": c["maxima_class"], "lyapunov_regime": ly.regime,
        "in_manifold_exponents": tg.exponents if tg else None, "in_manifold_stderr": tg.stderr if tg else None,
        "in_manifold_kaplan_yorke": tg.kaplan_yorke if tg else None,
        "exponents": ly.exponents, "exponent_stderr": ly.stderr, "kaplan_yorke": ly.kaplan_yorke,
        "transverse_exponents": tr.exponents, "transverse_stderr": tr.stderr,
        "synchronisation": sync_state, "synchronisation_basis": basis,
        "synchronisation_stable": STABLE[sync_state],
        "synchronisation_error": {key: c["synchronisation"][key] for key in ("rms", "max", "phase_locking")},
        "amplitude": amp, "span": c["span"], "h": st.h, "equilibrium": eq,
        "section": c["section"], "spectral_peaks": c["spectra"], "stick_slip": c["stick_slip"],
        "coupling_scan": [scan_entry(results, i, k, st, equilibria_k) for k in st.k_values],
        "figures": c["figures"],
    }
    entry["verdict"] = verdict(entry["claimed_regime"], entry["regime"])
    entry["evidence"] = evidence(entry)
    entry["claim_matched_by_perturbed_start"] = [
        e["k"] for e in entry["coupling_scan"] if verdict(entry["claimed_regime"], e["perturbed_regime"]) == "reproduced"]
    return entry


def transverse_table(results: dict, st: Settings, equilibria_k: dict) -> tuple[dict, dict, dict]:
    """Largest transverse exponent, its standard error and (at rest) the exact transverse
    eigenvalue against k, per case label (for the figure)."""
    lab = {i: f"$V_0$ = {V0:g}" for i, V0 in enumerate(st.cases)}
    tv = {lab[i]: [float(results[("transverse", i, k)].exponents[0]) for k in st.k_values] for i in lab}
    err = {lab[i]: [float(np.nan_to_num(results[("transverse", i, k)].stderr[0])) for k in st.k_values] for i in lab}
    exact = {lab[i]: ([equilibria_k[(i, k)]["max_real_part_transverse"] for k in st.k_values]
                      if results[("case", i)]["amplitude"] < AMPLITUDE_TOL
                      and all(equilibria_k.get((i, k)) for k in st.k_values) else None) for i in lab}
    return tv, err, exact


def build_summary(system, st: Settings, results: dict, main: dict) -> dict:
    """The whole ``summary.json`` (before timing)."""
    cases = [case_entry(results, i, V0, st, main["equilibria_k"]) for i, V0 in enumerate(st.cases)]
    summary = {
        "paper": "Dynamics of two coupled 4-DOF mechanical linear sliding systems with dry friction",
        "version": __version__, "generated_hash": system.generated_hash, "quick": st.quick,
        "settings": st.to_dict(), "parameters": main["parameters"],
        "coupling": {"k": st.k, "note": "The paper gives no value for the coupling k (eq. 39); "
                     f"{st.k:g} is ours", "zero_start_check": main["k_check"], "k_values": list(st.k_values)},
        "cases": cases, "probes": [probe_entry(results, V0, st.k, st.perturbation) for V0 in st.probes],
        "decided": [decided_entry(results[key]) for key in sorted(k for k in results if k[0] == "decided")],
        "coexisting": [results[key] for key in sorted(k for k in results if k[0] == "attractors")],
        "along_V0": along_entry(results[("along",)], st),
        "sync_chart": results.get(("chart",)),
        "bifurcations": main["continuation"].bifurcations, "continuation_stopped": main["continuation"].stopped,
        "verify": results[("verify",)],
        "figures": {"equilibria": st.figure_name("fig_equilibria"), "lyapunov": st.figure_name("fig_lyapunov"),
                    "transverse_vs_k": st.figure_name("fig_transverse_vs_k")},
    }
    summary["figures"].update(bifurcation_complete=results[("orbits",)]["figure"], convergence=st.figure_name("fig_convergence"))
    summary["invariant_objects"] = invariant_objects(results[("orbits",)], summary)
    summary["convergence"] = {f"{V0:g}": results[("convergence", V0)] for V0 in st.cases}
    summary["errata_variants"] = erratum_study(results, st, main.get("variants", {}), cases)
    summary["claims"] = claim_comparison(summary)
    return summary


def along_entry(cont, st: Settings) -> dict:
    """The attractor continuation along V0 (an :class:`~stickslip.AttractorContinuation`): per value
    its classes (matched id, kind, label, fraction with interval, synchronous), births and deaths,
    the starts, budget and CPU."""
    rows = [{"V0": v, "n": s.n, "cpu": s.cpu, "stopped": s.stopped,
             "attractors": [{"id": i, "kind": a.kind, "label": a.label, "fraction": a.fraction,
                             "interval": list(a.interval), "count": a.count, "synchronous": a.synchronous,
                             "transverse": a.transverse, "period": a.period, "after_chaos": a.after_chaos}
                            for a, i in zip(s.attractors, ids)]}
            for v, s, ids in zip(cont.values, cont.sets, cont.ids)]
    return {"k": st.k, "n": st.along_n, "size": st.atlas_size, "budget": st.atlas_budget, "values": cont.values,
            "rows": rows, "births": cont.births, "deaths": cont.deaths, "cpu": cont.cpu,
            "figure": st.figure_name("fig_attractors_V0")}


def invariant_objects(task: dict, summary: dict) -> dict:
    """The complete bifurcation diagram's special points and, per case and probe, the periodic
    orbit computed there (if any) with the label it supports (:func:`stickslip.regimes.orbit_text`);
    each case and probe entry gets it as ``computed_orbit``."""
    diagram = task["diagram"]
    for entry in summary["cases"] + summary["probes"]:
        o = task["orbits"].get(f"{entry['V0']:g}")
        entry["computed_orbit"] = None if o is None else {**o, "label": orbit_text(o)}
        if o is not None and isinstance(entry.get("evidence"), str):  # a case (a probe keeps its numbers there)
            entry["evidence"] += f" Periodic orbits computed at V0 = {entry['V0']:g}: {entry['computed_orbit']['label']}."
    return {"bifurcations": diagram["bifurcations"], "figure": task["figure"], "seconds": task["seconds"],
            "branches": [{k: b.get(k) for k in ("kind", "origin", "stopped", "start")} | {"points": len(b["points"])}
                         for b in diagram["branches"]]}


def probe_entry(results: dict, V0: float, k: float, perturbation: float) -> dict:
    """A probe's task result with its decided labels (zero start and the start perturbed by
    ``perturbation``; the paper-protocol window's own label kept as ``window_label``) and its
    full-space label: the decided one, or from the perturbed start when synchronisation is unstable."""
    p = results[("probe", V0)]
    dec = results.get(("decided", V0, k, 0.0))
    dp = results.get(("decided", V0, k, perturbation))
    label = decided_label(dec) if dec else _perturbed_label(p)
    out = dict(p, measured=measured(label), label=label.text, flagged=label.flagged, basis=label.basis,
               window_label=p["label"], window_basis=p["basis"], decided_label=dec["label"] if dec else None)
    pert = results.get(("probe perturbed", V0))
    pert_label = decided_label(dp) if dp else _perturbed_label(pert) if pert is not None else None
    if pert_label is not None:
        out["perturbed_label"] = pert_label.text
    if dec and dec.get("full_space"):
        out["regime_full_space"] = dec["full_space"]
    elif pert_label is not None:
        out["regime_full_space"] = full_space_label(label, p["synchronisation"], pert_label)
    return out


def erratum_study(results: dict, st: Settings, variants: dict, cases: list[dict]) -> dict:
    """The paper protocol on each erratum variant: does any make V0 = 0.05 periodic, or change the
    measured regime of a paper case (``cases``: the entries of the packaged model)?"""
    runs = [results[("variant", name, V0)] for name in variants for V0 in st.cases]
    for r in runs:
        r["measured"] = measured(_perturbed_label(r))
    periodic = [r["variant"] for r in runs if r["V0"] == 0.05 and r["measured"] == "periodic"]
    base = {c["V0"]: c["regime"] for c in cases}
    name = lambda r: f"{r['variant']} at V0 = {r['V0']:g}"  # noqa: E731
    undecided = [name(r) for r in runs if r["measured"] == "undecided"]
    changed = [f"{name(r)} ({base.get(r['V0'])} -> {r['measured']})" for r in runs
               if r["measured"] not in ("undecided", base.get(r["V0"]))]
    return {"runs": runs, "makes_V0_0.05_periodic": periodic, "changes_a_case": changed, "undecided": undecided,
            "conclusion": ("the variant(s) " + ", ".join(periodic) + " make V0 = 0.05 periodic" if periodic else
                           "no variant makes V0 = 0.05 periodic") + "; " +
                          ("the measured regime changes for " + "; ".join(changed) if changed else
                           "no variant changes the measured regime of either case where it is decided")
                          + (f"; undecided within the budget of {st.decide_budget:,.0f} tau: "
                             + ", ".join(undecided) if undecided else "")}
