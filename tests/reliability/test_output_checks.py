"""Issue 20: one set of output checks for RK4, CVODES and the event-driven runs; time axes and
state names checked when a trajectory is loaded."""
from __future__ import annotations

import json

import numpy as np
import pytest

from stickslip.errors import FileFormatError, ParameterError
from stickslip.nonsmooth import simulate_dry
from stickslip.runs import simulate
from stickslip.trajectory import FORMAT, Trajectory


def _rk4(system, **kw):
    return simulate(system, {"V0": 0.05}, **kw)


def _cvodes(system, **kw):
    return simulate(system, {"V0": 0.05}, method="cvodes", **kw)


def _dry(system, **kw):
    return simulate_dry(system, {"V0": 0.05}, **kw)


RUNS = [_rk4, _cvodes, _dry]


@pytest.mark.parametrize("run", RUNS, ids=["rk4", "cvodes", "event-driven"])
@pytest.mark.parametrize("kw, needle", [
    ({"t_end": 1.0, "record_every": 7}, "record_every=7 does not divide the 1000 recorded steps"),
    ({"t_end": 1.0, "record_every": 10_000}, "record_every=10000 does not divide"),  # one sample at tau = 0
    ({"t_end": 1.0005, "h": 1e-3}, "not a whole number of steps"),
    ({"t_end": 1.0, "record_every": 0}, "record_every=0"),
])
def test_every_integrator_refuses_a_record_that_does_not_end_on_t_end(system, run, kw, needle):
    """Before: CVODES and the event-driven run recorded up to 0.994 for t_end = 1 (record_every=7)."""
    with pytest.raises(ParameterError, match=needle):
        run(system, **kw)


@pytest.mark.parametrize("run", [_cvodes, _dry], ids=["cvodes", "event-driven"])
@pytest.mark.parametrize("kw, needle", [({"rtol": 10.0}, "rtol=10.0"), ({"atol": 1.0}, "atol=1.0"),
                                        ({"rtol": 0.0}, "rtol=0.0")])
def test_absurd_tolerances_are_refused(system, run, kw, needle):
    """Before: rtol=10 ran and differed from RK4 by 7 on states of size 0.1."""
    with pytest.raises(ParameterError, match=f"{needle} is invalid; allowed: .*<= 0.01"):
        run(system, t_end=1.0, **kw)


def test_cvodes_ends_on_t_end_like_rk4(system):
    a = _rk4(system, t_end=1.0, record_every=100, x0={"X_I1": 0.01})
    b = _cvodes(system, t_end=1.0, record_every=100, x0={"X_I1": 0.01})
    np.testing.assert_allclose(b.t, a.t, rtol=0, atol=1e-12)
    assert b.t[-1] == pytest.approx(1.0, abs=1e-12)


def _saved(path, t, names=("a", "b")):
    meta = {"format": FORMAT, "names": list(names)}
    np.savez(path, t=t, x=np.zeros((len(t), len(names))), meta=np.array(json.dumps(meta)))
    return path


@pytest.mark.parametrize("t, needle", [
    (np.array([0.0, 2.0, 1.0]), r"t\[2\] = 1.0 does not follow t\[1\] = 2.0"),
    (np.array([0.0, 1.0, 1.0]), "strictly increasing"),
    (np.array([0.0, np.nan, 2.0]), r"t\[1\] = nan; allowed: finite"),
    (np.array([0.0, np.inf, 2.0]), "finite times"),
    (np.array(["0", "1", "2"]), "dtype <U1"),
    (np.array([0, 1, 2]) + 0j, "dtype complex128"),
])
def test_a_trajectory_with_a_bad_time_axis_is_refused(tmp_path, t, needle):
    """Before: reversed, NaN, string and complex times were accepted."""
    with pytest.raises(FileFormatError, match=needle):
        Trajectory.load(_saved(tmp_path / "bad.npz", t))


def test_a_trajectory_with_duplicate_state_names_is_refused(tmp_path):
    with pytest.raises(FileFormatError, match="distinct state names"):
        Trajectory.load(_saved(tmp_path / "dup.npz", np.arange(3.0), names=("a", "a")))
    assert len(Trajectory.load(_saved(tmp_path / "ok.npz", np.arange(3.0)))) == 3
