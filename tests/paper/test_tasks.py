"""The paper-protocol runs of ``reproduce`` continued from a batched transient."""
from __future__ import annotations

import numpy as np
import pytest

from stickslip.paper.settings import Settings
from stickslip.paper.tasks import BATCH_TRANSIENT, _model, _run, step_adequate, task_transients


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
        worst = got.meta["stiffness"]["at_tau"]  # the monitor's sample time on the run's clock
        assert st.t_transient <= worst <= st.t_end and worst == pytest.approx(ref.meta["stiffness"]["at_tau"])
        assert got.meta["transient"]["method"] == BATCH_TRANSIENT and got.meta["transient"]["tau"] == st.t_transient
    # a different start gives a different state: the members are not mixed up
    assert not np.allclose(states[0], states[1])


def test_a_smaller_step_runs_the_whole_protocol():
    """The re-runs at h / n of the stiffness monitor do not use the batch's state (it is at h)."""
    st = Settings(t_transient=4.0, t_end=5.0)
    system, p = _model(0.05, 0.1)
    got = _run(system, p, st, None, st.h / 2, transient=np.full(system.n_states, 7.0))
    assert "transient" not in got.meta and got.meta["h"] == st.h / 2 and abs(got.x[0, 0]) < 1.0


def _fake_run(flagged_above: float, calls: list):
    """run(h, restart) -> Motion, flagged while h > flagged_above; records each call's h."""
    from stickslip.evidence import Motion
    from stickslip.regimes import Label

    def run(h, restart):
        calls.append(h)
        flag = h > flagged_above
        return Motion(Label("periodic", f"periodic at {h:g}", "periodic", "fake", flag),
                      {"span": [0.0, 1.0], "stiffness": {"max_h_lambda": h * 1e3}}, start=(0.0, np.zeros(2)))
    return run


@pytest.mark.parametrize("flagged_above, n_first, adopted", [(1.0, 1, 1.0), (0.3, 4, 0.25), (0.2, 4, 0.125),
                                                            (0.05, 4, 0.03125)])
def test_step_adequate_runs_each_step_once(flagged_above, n_first, adopted):
    """The half step computed ahead in a thread is the check or the next try: the steps run are
    exactly h, h/n, h/2n, ... down to the adopted step and its half (closed form of the sequence),
    each once; the check is the adopted step's half."""
    calls: list = []
    m, h, rec = step_adequate(_fake_run(flagged_above, calls), 1.0, lambda: 0.26)
    assert h == adopted and not m.label.flagged
    expected = [1.0] if adopted == 1.0 else [1.0] + [1.0 / n_first / 2 ** i for i in range(10)
                                                    if 1.0 / n_first / 2 ** i >= adopted / 2]
    assert sorted(calls, reverse=True) == expected
    assert [r[0] for r in rec["tried"]] == [c for c in expected if c >= adopted]
    assert rec["verdict_check"] is None if adopted == 1.0 else rec["verdict_check"]["h_half"] == adopted / 2


def test_step_adequate_gives_up_after_max_halvings():
    calls: list = []
    m, h, rec = step_adequate(_fake_run(1e-9, calls), 1.0, lambda: 0.5, max_halvings=2)
    assert m.label.flagged and rec["note"].startswith("could not") and rec["verdict_check"] is None
    assert [r[0] for r in rec["tried"]] == [1.0, 0.5, 0.25]
    assert sorted(calls, reverse=True) == [1.0, 0.5, 0.25]  # nothing run ahead of the last try
