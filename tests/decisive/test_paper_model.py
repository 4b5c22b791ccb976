"""The decisive labeller on the paper model (issue 19): labels checked against objects computed by
other means (the equilibrium's eigenvalues from ``fixed_points``, the orbit's multipliers from
shooting), never against the labeller itself."""
from __future__ import annotations

import numpy as np
import pytest

from stickslip import System, convergence_study, fixed_points, regime
from stickslip.params import Parameters


@pytest.fixture(scope="module")
def system():
    return System.load()


def test_v0_005_zero_start_rests_on_the_equilibrium_and_the_full_space_label_follows_its_eigenvalues(system):
    """V0 = 0.05: the in-phase block's leading eigenvalue (-2.37e-3) sets the approach, the anti-phase
    block's (+8.2e-4) makes the synchronous rest transversally unstable."""
    res = regime(system, {"V0": 0.05, "k": 0.1}, budget=8000.0)
    fp = fixed_points(system, {"V0": 0.05, "k": 0.1})[0]
    re_in, re_anti = np.max(fp.in_phase_eigenvalues.real), np.max(fp.anti_phase_eigenvalues.real)
    assert res.regime == "fixed point" and res.synchronous, res
    rate = float(res.label.text.split("converging at ")[1].split(" per")[0])
    assert rate == pytest.approx(re_in, rel=0.3)
    assert re_anti > 0 and res.full_space.startswith("transversally unstable synchronous fixed point"), res.full_space
    for m in res.members:
        assert np.max(np.abs(np.asarray(m["place"]) - fp.x)) < 1e-9


def test_eps_study_at_v0_005_decides_by_the_equilibrium(system):
    """Every eps and eps = 0 converge to the same equilibrium at its in-phase eigenvalue's rate."""
    p = Parameters.defaults(system, V0=0.05, k=0.1)
    out = convergence_study(system, p, t_transient=500.0, t_end=2000.0, eps_values=(1e-4, 1e-6))
    assert out["verdict"] == "holds for dry friction", out["why"]
    fp = fixed_points(system, {"V0": 0.05, "k": 0.1})[0]
    for row in out["rows"]:
        if "object" in row:
            assert row["object"]["rate"] == pytest.approx(np.max(fp.in_phase_eigenvalues.real), rel=0.05)
