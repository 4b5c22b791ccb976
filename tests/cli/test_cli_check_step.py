"""`stickslip simulate --check-step` is a verdict check (issue 12): same label and exponents at h and h/2."""
from __future__ import annotations

import json
import subprocess
import sys


def test_check_step_reports_the_label_and_exponents_at_h_and_h_half():
    """Checked against a second run at h/2 of the same protocol: a regular, well-resolved motion must get the
    same label and the same largest exponent within 3 standard errors, and the stiffness stays inside."""
    proc = subprocess.run([sys.executable, "-m", "stickslip.cli", "simulate", "--V0", "0.05", "--t-end", "400",
                           "--t-transient", "200", "--check-step", "--json", "--quiet"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    vc = json.loads(proc.stdout)["verdict_check"]
    assert vc["h"]["h"] == 2 * vc["h/2"]["h"] == 1e-3
    assert vc["same_label"] and vc["agree"] and vc["z"] <= 3
    assert vc["h"]["label"] == vc["h/2"]["label"] and vc["h"]["max_h_lambda"] < 2.785
