"""Issue 20: degenerate Newton solutions (T -> 0, an equilibrium) are not returned as periodic
orbits; the tolerance is bounded; an orbit is continued only from its own parameters."""
from __future__ import annotations

import pytest

from stickslip.equilibria import fixed_points
from stickslip.errors import ConvergenceError, ParameterError
from stickslip.orbits import continue_orbit, orbit_from_run, periodic_orbit
from stickslip.params import Parameters

P = Parameters.paper(V0=0.075, k=0.1)


@pytest.fixture(scope="module")
def orbit(system):
    """The synchronous V0 = 0.075 orbit (period 21.8056, README)."""
    return orbit_from_run(system, P)


@pytest.mark.parametrize("period, segments", [(3.0, 1), (3.0, 4), (1.0, 1), (0.3, 4)])
def test_a_seed_on_the_orbit_with_a_poor_period_guess_does_not_return_t_near_zero(system, orbit, period,
                                                                                   segments):
    """Before: T = 1e-7 .. 1e-8 returned with rc 0 and a passing trivial-multiplier check."""
    with pytest.raises(ConvergenceError, match="degenerate solution of period T = .* below the floor"):
        periodic_orbit(system, P, orbit.x0, period, n_segments=segments)


def test_a_period_guess_of_three_periods_gives_the_orbit_three_times(system, orbit):
    o = periodic_orbit(system, P, orbit.x0, 3 * orbit.period)
    assert o.period == pytest.approx(3 * orbit.period, rel=1e-6)


def test_an_equilibrium_seed_is_refused(system):
    """Before: the equilibrium (plus 1e-12) came back as a 'periodic orbit' of the guessed period."""
    x = fixed_points(system, P)[0].x + 1e-12
    with pytest.raises(ConvergenceError, match="converged to an equilibrium"):
        periodic_orbit(system, P, x, 20.0)


@pytest.mark.parametrize("option, value, needle", [("tol", 1.0, "tol=1.0"), ("tol", 0.0, "tol=0.0"),
                                                   ("tol", float("nan"), "tol=nan"), ("maxiter", 0, "maxiter=0")])
def test_a_tolerance_or_iteration_count_out_of_bounds_is_refused(system, orbit, option, value, needle):
    """Before: tol=1 returned the unconverged seed (residual 0.018)."""
    with pytest.raises(ParameterError, match=needle):
        periodic_orbit(system, P, orbit.x0, orbit.period, **{option: value})


def test_continue_orbit_refuses_an_orbit_of_other_parameters(system, orbit):
    """Before: the branch started at the orbit's state but was labelled with the given V0."""
    with pytest.raises(ParameterError, match=r"other parameters: V_I0=0.075 \(asked 0.05\)"):
        continue_orbit(system, P.replace(V0=0.05), orbit, "V0", stop=0.08)
    with pytest.raises(ParameterError, match="PeriodicOrbit of this system"):
        continue_orbit(system, P, orbit.x0, "V0", stop=0.08)
