"""`stickslip chart`: the synchronisation chart of steady sliding (issue 24)."""
from __future__ import annotations

import json

import numpy as np

from stickslip.cli import main


def test_chart_json_and_plot(tmp_path, capsys):
    """A small window of (V0, k) across the anti-phase Hopf line k = 0.01406 (the full chart finds
    it at every V0) and right of V0* = sqrt(alpha / (3 beta)): each cell's code is checked against
    the eigenvalues of a fresh fixed-point solve, the line against a one-parameter bisection in k."""
    import stickslip as ss

    png = tmp_path / "chart.png"
    rc = main(["chart", "--V0", "0.04", "0.05", "--k", "0.01", "0.02", "--grid", "3", "3", "--json",
               "--plot", str(png)])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert png.stat().st_size > 10_000 and d["names"] == ["V0", "k"] and not d["log"] and d["cycles"] == []
    s = ss.System.load()
    P = ss.Parameters.defaults(s)
    for i, k in enumerate(d["k"]):
        for j, v in enumerate(d["V0"]):
            fp = ss.fixed_points(s, P.replace(V0=v, k=k), n_random=0)[0]
            want = 2 * (fp.in_phase_eigenvalues.real.max() > 0) + (fp.anti_phase_eigenvalues.real.max() > 0)
            assert d["codes"][i][j] == want
    assert [c["block"] for c in d["curves"]] == ["anti-phase"]
    line = d["curves"][0]
    assert np.ptp(line["k"]) < 1e-9 and min(line["V0"]) <= 0.04 and max(line["V0"]) >= 0.05
    one = ss.continuation(s, P.replace(V0=0.045), "k", 0.012, 0.016, n=3, tol=1e-10).bifurcations
    assert len(one) == 1 and abs(one[0]["k"] - line["k"][0]) < 1e-8
    assert d["stable_everywhere"] and d["stable_everywhere"][0]["k"][0] > line["k"][0]


def test_chart_bad_range_is_an_error(capsys):
    assert main(["chart", "--V0", "0.08", "0.001", "--grid", "3", "3"]) == 2
    assert "range of V0" in capsys.readouterr().err


def test_a_bad_plot_name_fails_before_any_work():
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "stickslip.cli", "chart", "--plot", "chart.txt"], capture_output=True,
                          text=True)
    assert proc.returncode == 2 and ".png" in proc.stderr and "Traceback" not in proc.stderr
