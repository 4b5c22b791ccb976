"""``stickslip derive --n 3`` then the synchronisation tools on it (issue 22's acceptance)."""
from __future__ import annotations

import json

import numpy as np
from stickslip.cli import main


def test_derive_n3_then_lyapunov_prints_transverse_exponents(tmp_path, capsys):
    """Three subsystems in a chain: 16 transverse exponents (2 per state role), the synchronous
    equilibrium's in-phase / anti-phase split; ~13 s (derivation, compilation, a short run)."""
    out = tmp_path / "three"
    assert main(["derive", "--n", "3", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["lyapunov", "--model", str(out), "--V0", "0.05", "--t-transient", "10", "--t-end", "60",
                 "--n", "2", "--quiet", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["note"] is None and len(res["transverse_exponents"]) == 16
    assert np.all(np.isfinite(res["transverse_exponents"])) and len(res["tangential_exponents"]) == 8
    assert main(["equilibria", "--model", str(out), "--V0", "0.05", "--random", "0"]) == 0
    text = capsys.readouterr().out
    assert "in-phase" in text and "anti-phase" in text
