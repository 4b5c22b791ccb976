"""The erratum variants of ``derivation.variants`` are derived through the pipeline and simulated."""
from __future__ import annotations

import numpy as np
import pytest

from derivation.variants import VARIANTS, derive_manifold, load_variant, printed_coefficient_values
from stickslip.params import Parameters
from stickslip.runs import simulate
from stickslip.system import System


def test_printed_formulas_differ_from_the_derived_ones_where_verify_says_so():
    """Checked against the derived definitions at the same physical set: eq. 23 reads l_I1 for the arms
    l_I2, l_I4 of k_I4x, k_I4y, so c_I3 must differ; with subsystem II = I, eq. 13's k_I4x is harmless."""
    vals = printed_coefficient_values()
    assert vals["c_I3"]["derived"] == pytest.approx(0.06181, abs=5e-6)  # section 4's c3
    assert abs(vals["c_I3"]["printed"] - vals["c_I3"]["derived"]) > 1e-3
    assert vals["a_II2"]["printed"] == pytest.approx(vals["a_II2"]["derived"], rel=1e-12)


@pytest.mark.parametrize("name", VARIANTS)
def test_each_variant_is_derived_and_runs(name):
    """Checked against the packaged model: the coefficient variants differ from it over a short
    paper-protocol run; the exact indicator agrees with the smoothed one to round-off while the normal
    force n stays far above eps (tanh^3(n/eps) = 1 in double precision), and only that symmetric
    variant keeps the zero start synchronous."""
    system = load_variant(name)
    base = System.load()
    assert system.state_names == base.state_names
    traj = simulate(system, Parameters.defaults(system, V0=0.002), t_end=200.0, record_every=100, quiet=True)
    ref = simulate(base, {"V0": 0.002}, t_end=200.0, record_every=100, quiet=True)
    assert np.all(np.isfinite(traj.x)) and traj.meta["stiffness"]["inside"]
    diff = np.max(np.abs(traj.x - ref.x))
    assert (diff < 1e-9) if name == "exact_indicator" else (diff > 1e-9)
    sync = np.max(np.abs(traj["X_I2"] - traj["X_II2"]))
    assert (sync == 0.0) == (name == "exact_indicator")


def test_the_manifold_model_is_the_pairs_synchronous_motion():
    """derive_manifold (one subsystem) against the packaged pair from the synchronous zero start at
    V0 = 0.002, where the motion is chaotic: RK4 gives the same states bit for bit over 1,000 tau (the
    coupling torque vanishes on the manifold), so an eps study on it studies the pair's motion."""
    one = System.load(derive_manifold())
    pair = System.load()
    assert len(one.state_names) == 8 and not one.groups
    a = simulate(one, Parameters.defaults(one, V0=0.002), t_end=1000.0, record_every=100, quiet=True)
    b = simulate(pair, {"V0": 0.002, "k": 0.1}, t_end=1000.0, record_every=100, quiet=True)
    np.testing.assert_array_equal(a.x, b.x[:, [pair.state_names.index(s) for s in one.state_names]])
    assert np.ptp(a["X_I1"][-1000:]) > 0.01  # not at rest: a motion worth comparing
