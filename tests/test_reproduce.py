"""``stickslip reproduce --quick``: files, summary keys, figures with data, computed verdicts."""
from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from stickslip import reproduce as rp

CASE_KEYS = {"V0", "k", "regime", "exponents", "transverse_exponents", "synchronisation_error",
             "equilibrium", "claim", "claimed_regime", "verdict", "evidence", "coupling_scan", "figures"}
FIGURES = ["fig2_phase_V0-0.002.png", "fig3_poincare_V0-0.002.png", "fig4_spectra_V0-0.002.png",
           "fig5_phase_V0-0.05.png", "fig6_poincare_V0-0.05.png", "fig7_spectra_V0-0.05.png",
           "fig_equilibria.png", "fig_lyapunov.png", "fig_transverse_vs_k.png"]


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
        assert c["verdict"] in ("reproduced", "not reproduced", "partly")
        # the verdict is computed from the measured regime against the claim
        assert c["verdict"] == rp.verdict(rp.claimed_regime(c["claim"]), c["regime"])
        assert c["regime"] in c["evidence"] and c["claimed_regime"] in c["evidence"]
        assert {e["k"] for e in c["coupling_scan"]} == set(s["coupling"]["k_values"])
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
    if s["verify"].get("available"):
        assert "change the mathematics" in text
    else:
        assert "unavailable" in text


def test_claims_and_verdicts():
    assert rp.claimed_regime("chaotic (Figs. 2-4)") == "chaotic"
    assert rp.claimed_regime("periodic (Figs. 5-7)") == "periodic"
    assert rp.claimed_regime("quasi-periodic orbits") == "quasi-periodic"
    assert rp.claimed_regime("hyperchaotic") == "hyperchaotic"
    assert rp.verdict("chaotic", "hyperchaotic") == "reproduced"
    assert rp.verdict("periodic", "quasi-periodic") == "partly"
    assert rp.verdict("periodic", "fixed point") == "not reproduced"
    assert rp.verdict("chaotic", "periodic") == "not reproduced"
    assert rp.measured_regime(1e-12, "quasi-periodic") == "fixed point"
    assert rp.measured_regime(0.1, "chaotic") == "chaotic"
    assert set(rp.paper_cases()) == {0.002, 0.05}


def test_verify_unavailable_is_reported_not_fatal(monkeypatch, quick_run):
    monkeypatch.setitem(sys.modules, "derivation.verify", None)  # import raises ImportError
    v = rp.task_verify()
    assert v["available"] is False and "not importable" in v["reason"]
    _, s = quick_run
    text = rp.report_markdown(dict(s, verify=v))
    assert "verify summary is unavailable" in text


def test_regime_from_exponents_uses_the_standard_errors():
    class R:
        exponents = np.array([0.02, 0.004, -0.1])
        stderr = np.array([0.002, 0.002, 0.01])
    assert rp.regime_of(R, 0.1) == "chaotic"  # 0.004 is within 3 standard errors of zero
    R.stderr = np.array([0.001, 0.0005, 0.01])
    assert rp.regime_of(R, 0.1) == "hyperchaotic"
    assert rp.regime_of(R, 0.0) == "fixed point"


def test_without_a_positive_exponent_the_section_tells_periodic_from_quasi_periodic():
    class R:
        exponents = np.array([0.0002, -0.002, -0.1])
        stderr = np.array([0.001, 0.001, 0.01])
    assert rp.regime_of(R, 0.1, np.tile([0.11, 0.13], 20)) == "periodic"
    assert rp.regime_of(R, 0.1, np.linspace(0.1, 0.2, 40)) == "quasi-periodic"
    R.exponents = np.array([0.02, -0.002, -0.1])
    assert rp.regime_of(R, 0.1, np.tile([0.11, 0.13], 20)) == "chaotic"  # a positive exponent wins
