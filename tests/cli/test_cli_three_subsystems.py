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


def test_a_chain_of_three_has_the_pairs_transverse_points_at_scaled_coupling(tmp_path):
    """Two derivations against each other: in a chain of three identical subsystems a transverse
    perturbation in the path Laplacian's mode sigma obeys the pair's anti-phase equation with its 2 k
    replaced by sigma k.  So the chain's synchronous cycles at k = 0.025 lose transverse stability in
    the sigma = 1 mode (1, 0, -1) where the pair's do at k = 0.0125, and in sigma = 3 (-1, 2, -1) where
    they do at k = 0.0375 (V0 of each anti-phase Neimark-Sacker or branch point, to 1e-6)."""
    import stickslip as ss
    from stickslip.orbits import cycles_from_hopf

    out = tmp_path / "three"
    assert main(["derive", "--n", "3", "--out", str(out)]) == 0
    three, pair = ss.System.load(out), ss.System.load()

    def transverse(system, k):
        p = ss.Parameters.defaults(system, V0=0.0728536, k=k)
        br = cycles_from_hopf(system, p, "V0", 0.0728536, bounds=(0.06, 0.09), n_segments=4)
        return sorted(b["V0"] for b in br.bifurcations if b["subspace"] == "anti_phase")

    chain = transverse(three, 0.025)
    halves = transverse(pair, 0.0125) + transverse(pair, 0.0375)
    assert len(chain) >= 2 and len(halves) >= 2, (chain, halves)
    for v in chain:
        assert min(abs(v - w) for w in halves) < 1e-6, (v, chain, halves)
