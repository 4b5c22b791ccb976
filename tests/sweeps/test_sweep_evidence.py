"""Every sweep point carries the numbers behind its label (issue 12), and the diagram is coloured by regime."""
from __future__ import annotations

import json

import numpy as np

from stickslip import plots
from stickslip.regimes import LABELS
from stickslip.sweeps import SweepSpec
from stickslip.sweeps.run import run_sweep
from stickslip.sweeps.store import load_sweep


def test_points_store_label_evidence_and_stiffness(tmp_path):
    """Checked against the stored files themselves: what the worker decided is what a later reader loads,
    with the exponents' standard errors, section spread, spectral peaks, max h|lambda| and span."""
    spec = SweepSpec(values=(0.002, 0.05), lyapunov=True, lyapunov_span=20.0, t_transient=50.0, t_end=150.0,
                     record_every=10)
    run_sweep(spec, tmp_path / "s", workers=1, batch=2, quiet=True)
    res = load_sweep(tmp_path / "s")
    for p in res.points:
        assert p["regime"] in LABELS and p["label"].startswith(p["regime"].split(" ")[0]) and p["label_basis"]
        ev = p["evidence"]
        assert ev["span"] == p["span"] == [50.0, 150.0]
        assert {"section", "spectrum", "stiffness"} <= set(ev) and "peaks" in ev["spectrum"]
        assert p["max_h_lambda"] == ev["stiffness"]["max_h_lambda"] and p["flagged"] is False
        assert len(p["stderr"]) == len(p["exponents"]) and np.all(np.isfinite(p["stderr"]))
        json.dumps(ev)  # JSON-ready as stored
    fig = plots.bifurcation_diagram(res)
    labels = {t.get_text() for t in fig.axes[0].get_legend().get_texts()}
    assert labels == {p["regime"] for p in res.points}  # one legend entry per regime present
