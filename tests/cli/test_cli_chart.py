"""`stickslip chart`: the synchronisation chart of steady sliding (issue 24)."""
from __future__ import annotations

import json

import numpy as np

from stickslip.cli import main


def test_chart_json_and_plot(tmp_path, capsys):
    """A small window of (V0, k) inside the region the full chart finds stable in both blocks
    (V0* = sqrt(alpha / (3 beta)) < V0 < the anti-phase curve, k above the anti-phase line
    k = 0.01406): the in-phase line V0* and the horizontal anti-phase Hopf line bound it; each
    cell's code is checked against the eigenvalues of a fresh fixed-point solve."""
    import stickslip as ss

    png = tmp_path / "chart.png"
    rc = main(["chart", "--V0", "0.03", "0.045", "--k", "0.01", "0.03", "--grid", "4", "3", "--json",
               "--plot", str(png)])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert png.stat().st_size > 10_000 and d["names"] == ["V0", "k"] and not d["log"]
    s = ss.System.load()
    P = ss.Parameters.defaults(s)
    for i, k in enumerate(d["k"]):
        for j, v in enumerate(d["V0"]):
            fp = ss.fixed_points(s, P.replace(V0=v, k=k), n_random=0)[0]
            want = 2 * (fp.in_phase_eigenvalues.real.max() > 0) + (fp.anti_phase_eigenvalues.real.max() > 0)
            assert d["codes"][i][j] == want
    vstar = np.sqrt(P["alpha"] / (3 * P["beta"]))
    lines = [c for c in d["curves"] if c["block"] == "in-phase"]
    assert lines and all(abs(v - vstar) < 1e-6 for c in lines for v in c["V0"])
    flat = [c for c in d["curves"] if c["block"] == "anti-phase" and np.ptp(c["k"]) < 1e-9]
    assert flat and abs(flat[0]["k"][0] - 0.0140563) < 1e-6
    assert d["stable_everywhere"] and d["stable_everywhere"][0]["V0"][0] > vstar


def test_chart_bad_range_is_an_error(capsys):
    assert main(["chart", "--V0", "0.08", "0.001", "--grid", "3", "3"]) == 2
    assert "range of V0" in capsys.readouterr().err
