"""`stickslip attractors` and `stickslip basin-stability` (issue 23): the JSON is the Python API's
result; bad options fail with one line before any work."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "stickslip.cli", *args], capture_output=True, text=True)


def test_attractors_json_at_v0_005_symmetric_starts():
    """Symmetric starts within 1e-3 of zero at V0 = 0.05 all reach steady sliding, the synchronous
    equilibrium whose anti-phase eigenvalue (+8.2e-4, `stickslip equilibria`) makes its
    synchronisation unstable."""
    proc = _cli("attractors", "--V0", "0.05", "--n", "8", "--symmetry", "symmetric", "--budget", "4000", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    (a,) = out["attractors"]
    assert a["kind"] == "fixed point" and a["count"] == 8 and a["fraction"] == 1.0
    assert a["synchronous"] is True and a["transverse"] == "unstable"
    assert out["parameters"]["V_I0"] == 0.05


@pytest.mark.parametrize("args, word", [
    (("attractors", "--n", "0"), "n=0"), (("attractors", "--workers", "2"), "--workers"), (("attractors", "--param", "V0"), "--from"),
    (("attractors", "--size", "-1"), "size"), (("attractors", "--plot", "x.txt"), ".png"),
    (("attractors", "--param", "V0", "--from", "0.01", "--to", "0.02", "--param2", "k"), "--values2"),
    (("basin-stability", "--around", "X_I1=0.1"), "synchronous")])
def test_bad_options_one_line(args, word):
    proc = _cli(*args)
    assert proc.returncode != 0 and word in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr
