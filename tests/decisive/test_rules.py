"""The ensemble's overall label (stickslip.motion._overall): nothing decided within the budget is
"undecided", whatever the unsettled members' provisional labels say (the V0 = 0.02 perturbed start of
the paper model showed period-1 recurrences that never settled)."""
from __future__ import annotations

import numpy as np

from stickslip.motion import group_members, Member, _overall
from stickslip.regimes import Label

NAMES = ["x", "y"]


def _member(i: int, label: Label, settled: bool, mean) -> Member:
    m = Member(i, np.zeros(2), t=100.0, label=label, settled=settled, settled_at=100.0 if settled else None)
    m.mean = np.asarray(mean, float)
    return m


def test_nothing_settled_is_undecided_even_when_provisionally_periodic():
    lab = Label("periodic", "periodic (period-1)", "periodic", "section recurs")
    ms = [_member(0, lab, False, [0.0, 0.0]), _member(1, lab, False, [1.0, 0.0])]
    out = _overall(ms, group_members(ms), NAMES)
    assert out.regime == "undecided" and "at the budget" in out.text


def test_escaping_at_the_eigenvalue_rate_is_decided_at_the_budget():
    lab = Label("escaping", "escaping (from the equilibrium at rate +1e-4 per tau, matching its eigenvalue)", "none",
                "distance grows")
    ms = [_member(i, lab, False, [0.0, 0.0]) for i in range(3)]
    assert _overall(ms, group_members(ms), NAMES).regime == "escaping"


def test_the_largest_settled_group_speaks_and_the_rest_is_listed():
    fp = Label("fixed point", "fixed point", "fixed point", "at rest")
    und = Label("undecided", "undecided (exponents not resolved)", "undecided", "")
    ms = [_member(0, fp, True, [0.0, 0.0]), _member(1, und, False, [0.0, 0.0]), _member(2, und, False, [0.0, 0.0])]
    for m in ms[:1]:
        m.place = np.zeros(2)
    out = _overall(ms, group_members(ms), NAMES)
    assert out.regime == "fixed point" and "still" in out.text and "at the budget" in out.text


def test_a_zero_start_of_unequal_subsystems_is_not_treated_as_synchronous(system):
    """V_I0 != V_II0: the zero start is I/II-symmetric but the flow is not (f(Px) != P f(x)), so the
    motion leaves the manifold; regime() runs it in the full space (no transverse exponents, which
    would be refused) -- the erratum variants of eq. 8 are such models."""
    from stickslip.motion import regime

    res = regime(system, {"V_I0": 0.05, "V_II0": 0.051}, budget=400.0, window=200.0, members=2)
    assert res.synchronous is False and res.full_space is None
