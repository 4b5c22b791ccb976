"""Every sweep point carries the decision behind its label (issues 12, 19), and the diagram is coloured by regime."""
from __future__ import annotations

import json

import numpy as np

from stickslip import plots
from stickslip.regimes import LABELS
from stickslip.sweeps import SweepSpec
from stickslip.sweeps.run import run_sweep
from stickslip.sweeps.store import load_sweep


def test_points_store_the_decision_and_what_users_read_of_it(tmp_path):
    """Checked against the stored files themselves: what the worker decided is what a later reader loads --
    the label, basis, full-space label, span, CPU seconds and exponents are the stored RegimeResult's,
    with one entry per member; max h|lambda| is the diagram run's."""
    spec = SweepSpec(values=(0.002, 0.05), t_transient=50.0, t_end=150.0, record_every=10, budget=30.0, members=3)
    run_sweep(spec, tmp_path / "s", workers=1, batch=2, quiet=True)
    res = load_sweep(tmp_path / "s")
    for p in res.points:
        d = p["decision"]
        assert p["regime"] in LABELS and p["label"] == d["label"] and p["label_basis"] == d["basis"]
        assert p["regime"] == d["regime"] and p["full_space"] == d["full_space"] and p["flagged"] is d["flagged"]
        assert p["span"] == d["span"] == 30.0 and d["budget"] == 30.0 and p["cpu"] == d["cpu_seconds"] > 0
        assert len(d["members"]) == 3 and d["synchronous"] is True  # the zero start: symmetric members
        assert (p["lambda1"] is None) == (d["exponents"] is None)
        assert np.isfinite(p["max_h_lambda"]) and p["max_h_lambda"] > 0
        json.dumps(d)  # JSON-ready as stored
    fig = plots.bifurcation_diagram(res)
    labels = {t.get_text() for t in fig.axes[0].get_legend().get_texts()}
    assert labels == {p["regime"] for p in res.points}  # one legend entry per regime present
