"""The paper-protocol runs of ``reproduce`` continued from a batched transient."""
from __future__ import annotations

import numpy as np

from stickslip.paper.settings import Settings
from stickslip.paper.tasks import BATCH_TRANSIENT, _model, _run, task_transients


def test_a_batched_transient_continues_like_the_single_run():
    """Against an independent path, the single scalar run of the whole protocol: the window
    recorded from the batch's state at t_transient has the same sample times (exactly) and states
    (to round-off: short, non-chaotic spans), and metadata of the whole run from its start."""
    st = Settings(t_transient=40.0, t_end=50.0, perturbation=1e-3)
    members = [(0.05, 0.1, 0.0), (0.02, 1.0, st.perturbation), (0.075, 0.01, 0.0)]
    states = task_transients(members, st.to_dict())
    assert len(states) == len(members)
    for (V0, k, d), x_T in zip(members, states):
        system, p = _model(V0, k)
        x0 = {st.perturb_state: d} if d else None
        ref, got = _run(system, p, st, x0), _run(system, p, st, x0, transient=x_T)
        assert np.array_equal(ref.t, got.t) and got.t[0] == st.t_transient and got.t[-1] == st.t_end
        assert np.max(np.abs(ref.x - got.x)) < 1e-10 * max(1.0, float(np.max(np.abs(ref.x))))
        assert got.meta["x0"] == ref.meta["x0"] and got.meta["x0"][system.index(st.perturb_state)] == d
        assert (got.meta["t_end"], got.meta["t_transient"]) == (st.t_end, st.t_transient)
        assert got.meta["transient"]["method"] == BATCH_TRANSIENT and got.meta["transient"]["tau"] == st.t_transient
    # a different start gives a different state: the members are not mixed up
    assert not np.allclose(states[0], states[1])


def test_a_smaller_step_runs_the_whole_protocol():
    """The re-runs at h / n of the stiffness monitor do not use the batch's state (it is at h)."""
    st = Settings(t_transient=4.0, t_end=5.0)
    system, p = _model(0.05, 0.1)
    got = _run(system, p, st, None, st.h / 2, transient=np.full(system.n_states, 7.0))
    assert "transient" not in got.meta and got.meta["h"] == st.h / 2 and abs(got.x[0, 0]) < 1.0
