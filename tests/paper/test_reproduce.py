"""``stickslip reproduce --quick``: files, summary keys, figures with data, computed verdicts."""
from __future__ import annotations

import json

import pytest

from stickslip.paper.claims import claimed_regime, paper_cases, verdict

CASE_KEYS = {"V0", "k", "regime", "exponents", "transverse_exponents", "synchronisation_error",
             "equilibrium", "claim", "claimed_regime", "verdict", "evidence", "coupling_scan", "figures",
             "label", "label_basis", "flagged", "evidence_numbers", "stiffness"}
FIGURES = ["fig2_phase_V0-0.002.png", "fig3_poincare_V0-0.002.png", "fig4_spectra_V0-0.002.png",
           "fig5_phase_V0-0.05.png", "fig5b_autoscaled_V0-0.05.png", "fig6_poincare_V0-0.05.png",
           "fig7_spectra_V0-0.05.png",
           "fig_equilibria.png", "fig_lyapunov.png", "fig_transverse_vs_k.png", "fig_bifurcation_complete.png",
           "fig_convergence.png", "fig_sync_chart.png", "fig_attractors_V0.png"]


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    from stickslip.cli import main

    out = tmp_path_factory.mktemp("results")
    assert main(["reproduce", "--quick", "--out", str(out), "--quiet"]) == 0
    return out, json.loads((out / "summary.json").read_text())


def _png_has_data(path) -> bool:
    import matplotlib.image as mpimg

    img = mpimg.imread(str(path))[..., :3]
    # not blank: some contrast, and a visible fraction of the pixels is not background white
    return img.std() > 0.02 and (img < 0.9).mean() > 0.005


def test_reproduce_writes_every_file(quick_run):
    out, _ = quick_run
    for name in FIGURES + ["summary.json", "report.md"]:
        assert (out / name).is_file(), name
    assert not list(out.glob(".tmp-*"))  # atomic writes leave no temporary files


@pytest.mark.parametrize("name", FIGURES)
def test_every_figure_has_data(quick_run, name):
    out, _ = quick_run
    assert _png_has_data(out / name), f"{name} looks blank"


def test_summary_has_one_entry_per_case_with_the_keys(quick_run):
    _, s = quick_run
    assert [c["V0"] for c in s["cases"]] == [0.002, 0.05]
    for c in s["cases"]:
        assert CASE_KEYS <= set(c), CASE_KEYS - set(c)
        assert c["k"] == s["coupling"]["k"] == 0.1
        assert len(c["exponents"]) == 16 and len(c["transverse_exponents"]) == 8
        assert c["equilibrium"]["point"].keys() >= {"X_I1", "X_II2"}
        assert isinstance(c["equilibrium"]["stable"], bool)
        assert c["verdict"] in ("reproduced", "not reproduced", "partly", "undecided")
        assert c["decided"], "the verdict reads the decided label (stickslip.regime)"
        row = next(d for d in s["decided"] if d["V0"] == c["V0"] and d["start"] == "zero")
        assert row["label"] == c["label"] and row["span"] <= row["budget"]
        # the verdict is computed from the measured regime against the claim
        assert c["verdict"] == verdict(claimed_regime(c["claim"]), c["regime"])
        assert c["regime"] in c["evidence"] and c["claimed_regime"] in c["evidence"]
        assert {e["k"] for e in c["coupling_scan"]} == set(s["coupling"]["k_values"])
        for e in c["coupling_scan"]:  # the Coupling table reads the decided zero-start label at every k
            assert row["label"].split(" (")[0] in e["zero_start_regime_full_space"], (e, row["label"])
            # and its synchronisation at that k from a decided zero start at that k
            dk = next(d for d in s["decided"] if d["V0"] == c["V0"] and d["k"] == e["k"] and d["start"] == "zero")
            assert "decided over" in e["synchronisation_basis"] and dk["full_space"], (e, dk)
            assert e["synchronisation"] == dk["synchronisation"] in ("stable", "unstable", "undecided")
    for p in s["probes"]:  # the probe table's label and full-space columns read the decided labels too
        zero = next(d for d in s["decided"] if d["V0"] == p["V0"] and d["start"] == "zero")
        pert = next(d for d in s["decided"] if d["V0"] == p["V0"] and d["k"] == s["coupling"]["k"] and d["start"] != "zero")
        assert p["label"] == zero["label"] and p["perturbed_label"] == pert["label"], (p["label"], zero["label"])
        assert p["regime_full_space"] == zero["full_space"] or zero["full_space"] is None
    assert s["cases"][0]["claimed_regime"] == "chaotic" and s["cases"][1]["claimed_regime"] == "periodic"
    assert {c["claim"] for c in s["claims"]} == {"chaos", "periodicity", "quasi-periodicity", "hyperchaos",
                                                "fixed points", "synchronisation"}
    assert "no value" in s["coupling"]["note"]
    assert s["coupling"]["zero_start_check"]["sync_error"] == 0.0
    assert s["quick"] is True
    assert s["bifurcations"], "the continuation should find the Hopf points"


def test_report_embeds_the_figures_and_compares_the_claims(quick_run):
    out, s = quick_run
    text = (out / "report.md").read_text()
    for name in FIGURES:
        assert f"]({name})" in text
    for c in s["cases"]:
        assert c["verdict"] in text
    for word in ("chaos", "periodicity", "quasi-periodicity", "hyperchaos", "fixed points", "synchronisation",
                 "Coupling", "Errata"):
        assert word in text
    assert "change the mathematics" in text


def test_every_label_names_its_evidence_span_and_step(quick_run):
    """Checked against the issue's acceptance list: labels carry their numbers; no label rests on a flagged run
    unless the report says so; the probe and perturbed tables carry the span and the step."""
    out, s = quick_run
    text = (out / "report.md").read_text()
    for c in s["cases"]:
        assert c["label"] in c["evidence"] and "max h|lambda|" in c["evidence"]
        assert {"span", "stiffness", "section", "spectrum"} <= set(c["evidence_numbers"])
        assert c["flagged"] == (not c["stiffness"]["inside"])
        for e in c["coupling_scan"]:
            assert e["perturbed_span"][1] > e["perturbed_span"][0] and e["perturbed_h"] > 0
            assert e["perturbed_flagged"] is False or "could not" in e["perturbed_step"]["note"] \
                or "RUN FLAGGED" in e["perturbed_basis"]  # a decided label says it rests on a flagged window
    for p in s["probes"]:
        assert p["span"][1] > p["span"][0] and p["h"] > 0 and "evidence" in p and "basis" in p
    v = s["errata_variants"]
    assert {r["variant"] for r in v["runs"]} == {"eq8_as_printed", "exact_indicator", "printed_coefficients"}
    st = s["settings"]
    for r in v["runs"]:  # decided like the cases: an ensemble within the budget
        assert len(r["members"]) == st["decide_members"] and 0 < r["span"] <= st["decide_budget"]
    decided = {(d["V0"], d["k"], d["start"] != "zero") for d in s["decided"]}
    assert {(V0, k, True) for V0 in st["cases"] for k in st["k_values"]} <= decided  # every coupling row
    assert "Could an erratum explain the paper?" in text and v["conclusion"] in text


def test_claims_are_answered_along_V0(quick_run):
    """The attractor continuation along V0 (issue 23): one set per value with fractions that add up to
    1 and the starts counted, each claim saying where along V0 its kind was found (or at none of the
    values, with the torus search made), and consistent with the rows: a claim lists exactly the
    values whose rows hold an attractor of its kind."""
    out, s = quick_run
    a, st = s["along_V0"], s["settings"]
    assert [r["V0"] for r in a["rows"]] == a["values"] and len(a["values"]) == st["along"][2]
    for r in a["rows"]:
        assert sum(x["count"] for x in r["attractors"]) == st["along_n"] == r["n"]
        assert sum(x["fraction"] for x in r["attractors"]) == pytest.approx(1.0)
    kinds = {"chaos": ("chaotic", "hyperchaotic"), "periodicity": ("periodic",), "quasi-periodicity":
             ("quasi-periodic",), "hyperchaos": ("hyperchaotic",), "fixed points": ("fixed point",)}
    text = (out / "report.md").read_text()
    assert "## Which motions exist along V0" in text
    for c in s["claims"]:
        if c["claim"] in kinds:
            rows = [r["V0"] for r in a["rows"] for x in r["attractors"] if x["kind"] in kinds[c["claim"]]]
            assert [h["V0"] for h in c["along_V0"]] == rows, c
            assert ("at none of the values" in c["statement"]) == (not rows)
            assert f"- **{c['claim']}** — {c['statement']}." in text


def test_claims_and_verdicts():
    assert claimed_regime("chaotic (Figs. 2-4)") == "chaotic"
    assert claimed_regime("periodic (Figs. 5-7)") == "periodic"
    assert claimed_regime("quasi-periodic orbits") == "quasi-periodic"
    assert claimed_regime("hyperchaotic") == "hyperchaotic"
    assert verdict("chaotic", "hyperchaotic") == "reproduced"
    assert verdict("periodic", "quasi-periodic") == "partly"
    assert verdict("periodic", "fixed point") == "not reproduced"
    assert verdict("chaotic", "periodic") == "not reproduced"
    for undecided in ("undecided", "undecided: exponents unresolved within the budget"):  # never "not reproduced"
        assert verdict("chaotic", undecided) == verdict("periodic", undecided) == "undecided"
    assert set(paper_cases()) == {0.002, 0.05}


def test_reproduce_reports_the_computed_objects_and_the_smoothing_study(quick_run):
    """The complete bifurcation diagram (with the degenerate Hopf point at sqrt(alpha/(3 beta))),
    a computed-object line for every case and probe, and the eps -> 0 table with a verdict per case."""
    out, s = quick_run
    obj = s["invariant_objects"]
    hopf = [b for b in obj["bifurcations"] if b["type"] == "hopf"]
    p = s["parameters"]
    assert any(abs(b["V0"] - (p["alpha"] / (3 * p["beta"])) ** 0.5) < 1e-5 and b["criticality"] == "degenerate"
               for b in hopf)
    assert all(e["computed_orbit"] and e["computed_orbit"]["label"] for e in s["cases"] + s["probes"])
    for v in ("0.002", "0.05"):
        study = s["convergence"][v]
        assert study["verdict"] in ("holds for dry friction", "an artefact of the regularisation", "undecided")
        assert any(r["eps"] == 0.0 and r["integrator"] == "event-driven" for r in study["rows"])
    text = (out / "report.md").read_text()
    assert "Computed invariant objects" in text and "Smoothing" in text and "fig_convergence.png" in text


def test_coexisting_motions_for_every_case_and_probe(quick_run):
    """Which motions coexist: per V0 (cases and probes) and sampler one attractor set whose classes
    account for every start, each with a fraction inside its interval; the report shows them."""
    out, s = quick_run
    st = s["settings"]
    rows = s["coexisting"]
    assert sorted((r["V0"], r["symmetry"]) for r in rows) == sorted(
        (V0, sym) for V0 in (*st["cases"], *st["probes"]) for sym in ("symmetric", "generic"))
    for r in rows:
        assert r["n"] == st["atlas_n"] and sum(a["count"] for a in r["attractors"]) == r["n"]
        for a in r["attractors"]:
            assert a["interval"][0] <= a["fraction"] <= a["interval"][1]
        if r["symmetry"] == "symmetric":  # starts on the manifold stay there
            assert all(a["synchronous"] for a in r["attractors"] if a["kind"] not in ("unbounded", "undecided"))
    assert "## Which motions coexist" in (out / "report.md").read_text()


def test_sync_chart_section(quick_run):
    """Where steady sliding is stable in (V0, k): regions covering every cell of the chart, and among
    its curves an in-phase Hopf line independent of k (in-phase motion leaves the coupling spring
    unstretched) at one of the in-phase Hopf points of the one-parameter branch: V0* =
    sqrt(alpha / (3 beta)) = 0.0349591 (the friction slope's zero), 0.0699461 or 0.0728536."""
    out, s = quick_run
    c = s["sync_chart"]
    assert sum(r["cells"] for r in c["regions"]) == len(c["V0"]) * len(c["k"])
    lines = [cv["V0"][0] for cv in c["curves"] if cv["kind"] == "hopf" and cv["block"] == "in-phase"
             and max(cv["V0"]) - min(cv["V0"]) < 1e-6]
    assert lines and all(min(abs(v - w) for w in (0.0349591, 0.0699461, 0.0728536)) < 1e-5 for v in lines), lines
    assert "## Where steady sliding is stable in (V0, k)" in (out / "report.md").read_text()
