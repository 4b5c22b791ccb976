"""`verify()`: the report's structure, known findings, consistency, the physical parameter set, the CLI."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from derivation import paper
from derivation.verify import DEFAULT_K, cli, verify
from derivation.verify.compare import compare
from derivation.verify.consistency import CHECKS, Numbers, _identity, check_consistency
from derivation.verify.context import context, physical_namespace
from derivation.verify.report import to_json, to_jsonable
from derivation.nondim import physical_to_dimensionless

KINDS = {"typo", "error", "missing", "notation"}
VERDICTS = {"ok", "wrong", "missing", "ambiguous"}


@pytest.fixture(scope="module")
def report():
    return verify()


def _findings(report, location, printed=None):
    return [f for f in report["findings"] if f["location"] == location
            and (printed is None or f["printed"] == printed)]


def test_report_is_json_with_the_required_structure(report):
    assert json.loads(json.dumps(report)) == report
    for key in ("coefficients", "findings", "consistency", "physical_parameters"):
        assert key in report
    system = context()[2]
    assert {c["name"] for c in report["coefficients"]} == set(system.coefficients)
    for c in report["coefficients"]:
        assert {"name", "derived", "printed", "verdict", "readings"} <= set(c)
        assert c["verdict"] in VERDICTS
        assert c["derived"] == str(system.coefficients[c["name"]].definition)
    for f in report["findings"]:
        assert {"location", "printed", "derived", "kind", "changes_math"} <= set(f)
        assert f["kind"] in KINDS and isinstance(f["changes_math"], bool)
    for c in report["consistency"]:
        assert {"check", "value", "tolerance", "ok"} <= set(c)


def test_every_printed_item_is_explained(report):
    """Each printed expression matches the derivation under some reading or recorded correction."""
    assert report["summary"]["items_unexplained"] == []
    assert all(i["explained"] for i in report["items"])
    assert report["summary"]["items_checked"] >= 50


def test_comparison_detects_a_planted_error():
    model, eom, system = context()
    planted = paper.Printed("planted", "", "m_I2/m_I1*(k_I1x + k_I4x)/(k_I1x + k_I2x)")
    res = compare(planted, system.coefficients["a_I1"].definition, physical_namespace(model))
    assert res["status"] == "wrong" and not res["explained"]


def test_eq8_phi_typo_changes_the_math(report):
    (f,) = _findings(report, "eq. 8, term k_II1x")
    assert f["printed"] == r"\varphi_{I}" and f["derived"] == "phi_II"
    assert f["kind"] == "typo" and f["changes_math"] is True
    assert set(f["eq9_rows_not_given_by_printed_eq8"]) == {"phi_I", "x_II1", "phi_II", "x_II2"}


def test_c_II3_is_missing(report):
    (c,) = [c for c in report["coefficients"] if c["name"] == "c_II3"]
    assert c["verdict"] == "missing" and c["printed"] is None
    assert any(f["kind"] == "missing" and "c_II3" in f["derived"] for f in report["findings"])


def test_eq13_k_I4x_is_an_error(report):
    (f,) = _findings(report, "eq. 13", r"k_{I 4 x}")
    assert f["kind"] == "error" and f["changes_math"] is True and f["derived"] == "k_II4x"
    (c,) = [c for c in report["coefficients"] if c["name"] == "a_II2"]
    assert c["verdict"] == "wrong"


def test_coefficient_verdicts(report):
    verdict = {c["name"]: c["verdict"] for c in report["coefficients"]}
    assert {n for n, v in verdict.items() if v == "wrong"} == {"a_II2", "c_II2", "c_I3"}
    assert verdict["a_I1"] == verdict["f_g"] == verdict["e_II2"] == "ok"
    assert verdict["c_II4"] == verdict["a_I2"] == "ambiguous"


def test_ambiguous_readings_are_decided_by_the_derivation(report):
    (c,) = [c for c in report["coefficients"] if c["name"] == "c_II4"]
    by_slot = {r["slot"]: r for r in c["readings"]}
    # the same OCR token k_{I I x} means k_II1x in the numerator and k_I1x in the denominator
    assert by_slot["kn"]["candidates"] == {"k_I1x": False, "k_II1x": True}
    assert by_slot["kd"]["candidates"] == {"k_I1x": True, "k_II1x": False}
    assert by_slot["l"]["candidates"] == {"l_I1": True, "l_II1": False}
    (b,) = [c for c in report["coefficients"] if c["name"] == "b_II2"]
    assert {r["slot"]: r["supported"] for r in b["readings"]} == {"k4": ["k_II4y"], "k5": ["k_II5y"]}


@pytest.mark.parametrize("location, printed, derived, kind, changes_math", [
    ("text after eq. 3 (mu_k argument, subsystem II)", r"\dot{x}_{I 2}", "dx_II2", "typo", True),
    ("eq. 34, X_I1 equation", r"\ddot{X}_{I I}", "ddX_I1", "typo", False),
    ("eq. 39, X_I1 equation", r"\ddot{X}_{I I}", "ddX_I1", "typo", False),
    ("eq. 39, Y_II1 equation", "Y_{I I}", "Y_II1", "typo", False),
    ("eq. 39, X_I2 equation", r"\boldsymbol{l}", "f_In", "error", True),
    ("eq. 39, X_II2 equation", r"\boldsymbol{l}", "f_IIn", "error", True),
    ("eq. 9, x_I2 equation", r"\mu_{k}", "mu_Ik", "notation", False),
    ("eq. 9, x_II2 equation", r"\mu_{k}", "mu_IIk", "notation", False),
    ("eq. 22", r"l_{I 4}", "l_II4", "error", True),
    ("eq. 23", "c_{13}", "c_{I 3}", "typo", False),
])
def test_known_findings(report, location, printed, derived, kind, changes_math):
    (f,) = _findings(report, location, printed)
    assert (f["derived"], f["kind"], f["changes_math"]) == (derived, kind, changes_math)


def test_phi_II_bracket_is_a_typo_whose_repairs_match(report):
    (f,) = _findings(report, "eq. 9, phi_II equation")
    assert f["kind"] == "typo" and f["changes_math"] is False
    assert f["readings"] == {")*phi_II + +": False, ")*phi_II + (": True, " + ": True}


def test_text_findings(report):
    locations = {f["location"]: f for f in report["findings"]}
    assert "Fig. 6 caption" in locations and "0.05" in locations["Fig. 6 caption"]["derived"]
    assert "Fig. 5 caption" not in locations and "Fig. 7 caption" not in locations
    lengths = locations["section 2, text before eq. 1 (lengths)"]
    assert "7" in lengths["derived"] and lengths["changes_math"] is False
    section4 = [f for f in report["findings"] if f["location"] == "section 4"]
    assert any("c_{3}=0,03264" in f["printed"] and "c_{4}" in f["derived"] for f in section4)
    assert any(f["kind"] == "missing" and f["derived"].startswith("k =") for f in report["findings"])
    assert any(f["location"] == "section 2, text before eq. 9" and f["derived"] == "dV/dq"
               for f in report["findings"])


def test_consistency_checks_all_pass(report):
    checks = report["consistency"]
    assert len(checks) >= 8
    for c in checks:
        assert c["ok"], c
        assert c["tolerance"] >= 0
    identities = [c for c in checks if c["check"].startswith(("a_I2/a_I3", "b_I2/a_I3"))]
    assert len(identities) == 2
    for c in identities:
        assert c["proved_from_definitions"] and 0 < abs(c["value"]) <= c["tolerance"] < 1e-3


def test_physical_parameters_reproduce_section_4(report):
    p = report["physical_parameters"]
    assert p["found"] and p["max_scaled_residual"] < 1.0
    values = p["values"]
    assert all(v > 0 for v in values.values()) and values["g"] == 9.81
    system = context()[2]
    assert set(values) == {s.name for s in system.model.parameters}
    for name, v in values.items():  # identical subsystems
        if "_II" in name:
            assert v == values[name.replace("_II", "_I")], name
    out = physical_to_dimensionless(system, values)
    for name in system.coefficients:
        if name in ("k_I", "k_II"):
            assert out[name] == pytest.approx(DEFAULT_K, rel=1e-12)
            continue
        printed = paper.section4_value(name)
        text = paper.SECTION4["f_g" if name == "f_g" else f"{name[0]}{name[-1]}"][1].split("=")[-1]
        decimals = len(text.split(",")[1]) if "," in text else 0
        assert round(out[name], decimals) == pytest.approx(printed, abs=1e-12), (name, out[name], printed)
    v0 = min(paper.CASES)
    assert out["V_I0"] == pytest.approx(v0) and out["V_II0"] == pytest.approx(v0)


def test_cli_text_report(capsys):
    assert cli(as_json=False) == 0
    out = capsys.readouterr().out
    assert "Findings:" in out and "Consistency" in out and "Physical parameters" in out


def test_cli_json_subprocess():
    proc = subprocess.run([sys.executable, "-m", "stickslip.cli", "verify", "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)  # exactly one JSON object
    assert isinstance(data, dict)
    assert {"coefficients", "findings", "consistency", "physical_parameters"} <= set(data)
    assert data["summary"]["consistency_ok"] is True


def test_consistency_rows_are_the_table_in_order(report):
    assert [c["check"] for c in report["consistency"]] == [text for text, _, _ in CHECKS]


def test_consistency_identity_rule_fails_on_a_false_identity():
    system = context()[2]
    ctx = Numbers.of(system)
    C = ctx.C
    row = _identity(ctx, C["a_I2"] / C["a_I3"] - C["c_I2"] / C["c_I4"])  # a2/a3 = c2/c4 is not implied
    assert row["proved_from_definitions"] is False and row["ok"] is False


def test_consistency_loop_reports_a_failing_row(monkeypatch):
    from derivation.verify import consistency

    system = context()[2]
    bad = ("planted: a1/a3 >= 2", consistency._bound,
           lambda C: consistency.section4_symbol("a_1") / consistency.section4_symbol("a_3") - 2)
    monkeypatch.setattr(consistency, "CHECKS", consistency.CHECKS + (bad,))
    rows = check_consistency(system)
    assert rows[-1]["check"] == "planted: a1/a3 >= 2" and rows[-1]["ok"] is False
    assert all(r["ok"] for r in rows[:-1])


def test_json_encoder_is_strict_and_maps_non_finite_to_null():
    import numpy as np

    data = {"a": np.float64("nan"), "b": [np.int64(3), float("inf"), (1.5, None)], 2: np.float32(0.5), "s": "x"}
    assert to_jsonable(data) == {"a": None, "b": [3, None, [1.5, None]], "2": 0.5, "s": "x"}
    assert type(to_jsonable(np.int64(3))) is int and type(to_jsonable(np.float32(0.5))) is float
    assert json.loads(to_json(data)) == {"a": None, "b": [3, None, [1.5, None]], "2": 0.5, "s": "x"}
