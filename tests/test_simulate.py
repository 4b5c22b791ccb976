"""RK4 runs: convergence order, energy conservation, symmetry, reference agreement, bad input."""
from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from stickslip import runs as simulate_module
from stickslip.errors import FileFormatError, ParameterError, SimulationError, StateError
from stickslip.params import Parameters, PhysicalParameters
from stickslip.runs import simulate
from stickslip.trajectory import Trajectory


def test_rk4_convergence_order_is_four(system):
    """Smooth regime (slip velocity and normal force stay away from zero): error ~ h^4."""
    p = Parameters.paper(V0=0.05)
    T = 20.0
    ref = simulate(system, p, t_end=T, h=T / 2**14, record_every=2**14).x[-1]
    errors = [np.abs(simulate(system, p, t_end=T, h=T / 2**k, record_every=2**k).x[-1] - ref).max()
              for k in (6, 7, 8, 9)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 3.8) & (orders < 4.2)), orders


def physical_set(seed: int = 1) -> dict[str, float]:
    """A positive SI parameter set, identical subsystems scattered a little apart."""
    rng = np.random.default_rng(seed)
    vals = {}
    for lab in ("I", "II"):
        vals.update({f"m_{lab}1": 2.0, f"m_{lab}2": 1.0, f"I_{lab}": 0.05, f"v_{lab}0": 0.1})
        vals.update({f"k_{lab}{s}": 100.0 * rng.uniform(0.5, 1.5)
                     for s in ("1x", "2x", "3y", "4x", "4y", "5x", "5y", "6x", "6y")})
        vals.update({f"l_{lab}{i}": 0.1 * rng.uniform(0.5, 1.5) for i in range(1, 8)})
    vals.update({"k_s": 5.0, "g": 9.81})
    return vals


def test_energy_is_conserved_without_friction(system, sympy_model):
    dimless, _ = sympy_model
    phys = physical_set()
    params = PhysicalParameters(phys).to_dimensionless(system, mu0=0.0, alpha=0.0, beta=0.0)
    x0 = np.zeros(16)
    x0[[0, 1, 2, 3, 8, 13]] = [0.05, -0.02, 0.01, 0.03, 0.01, -0.02]
    traj = simulate(system, params, t_end=1000.0, h=1e-3, x0=x0, record_every=1000)
    energy = sp.lambdify([dimless.states], dimless.energy().subs(
        {s: phys[s.name] for s in dimless.model.parameters}))
    E = np.array([energy(x) for x in traj.x])
    assert np.ptp(E) / np.abs(E).max() < 1e-9, np.ptp(E) / np.abs(E).max()


def test_physical_parameters_give_the_derived_coefficients(system, sympy_model):
    from derivation.nondim import physical_to_dimensionless

    dimless, _ = sympy_model
    phys = physical_set(2)
    via_c = PhysicalParameters(phys).to_dimensionless(system)
    for name, value in physical_to_dimensionless(dimless, phys).items():
        assert via_c[name] == pytest.approx(value, rel=1e-13), name
    with pytest.raises(ParameterError, match="k_I3y"):
        PhysicalParameters({**phys, "k_I3y": -1.0}).to_dimensionless(system)
    with pytest.raises(ParameterError, match="m_I9"):
        PhysicalParameters({**phys, "m_I9": 1.0}).to_dimensionless(system)


def test_symmetric_subsystems_stay_bit_identical(system):
    p = Parameters.paper(V0=0.002)
    traj = simulate(system, p, t_end=500.0, record_every=100)
    assert np.array_equal(traj.x[:, 0:4], traj.x[:, 4:8])
    assert np.array_equal(traj.x[:, 8:12], traj.x[:, 12:16])
    x0 = np.zeros(16)
    x0[system.index("X_II1")] = 1e-9
    asym = simulate(system, p, t_end=500.0, x0=x0, record_every=100)
    assert not np.array_equal(asym.x[:, 0:4], asym.x[:, 4:8])


def test_compiled_run_matches_numpy_reference_rk4(system, sympy_rhs, paper_params):
    f, _ = sympy_rhs
    p = paper_params.vector()
    h, n = 1e-3, 10_000
    x = np.zeros(16)
    x[system.index("dX_I2")] = 0.001
    traj = simulate(system, paper_params, t_end=n * h, h=h, x0=x, record_every=n)
    for _ in range(n):
        k1 = f(x, p)
        k2 = f(x + h / 2 * k1, p)
        k3 = f(x + h / 2 * k2, p)
        k4 = f(x + h * k3, p)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert np.abs(traj.x[-1] - x).max() <= 1e-12 * max(1.0, np.abs(x).max())


def test_recording_is_independent_of_chunking(system, monkeypatch):
    p = Parameters.paper(V0=0.05)
    a = simulate(system, p, t_end=28.0, t_transient=7.0, record_every=7)
    monkeypatch.setattr(simulate_module, "CHUNK_STEPS", 997)
    b = simulate(system, p, t_end=28.0, t_transient=7.0, record_every=7)
    assert np.array_equal(a.t, b.t) and np.array_equal(a.x, b.x)
    assert a.t[0] == pytest.approx(7.0) and a.t[-1] <= 30.0 and np.allclose(np.diff(a.t), 0.007)


def test_batch_agrees_with_single_runs(system):
    """The SIMD kernel (vectorised tanh) agrees with the scalar runs to round-off over 10^4
    steps, for a batch that is not a multiple of the lane count."""
    ps = [Parameters.paper(V0=v) for v in np.linspace(0.002, 0.06, system.lanes + 3)]
    x0 = np.zeros((len(ps), 16))
    x0[:, system.index("X_II1")] = np.linspace(0, 1e-3, len(ps))
    batch = simulate(system, ps, t_end=10.0, x0=x0, record_every=50)
    assert len(batch) == len(ps)
    for p, x, tr in zip(ps, x0, batch):
        single = simulate(system, p, t_end=10.0, x0=x, record_every=50)
        assert np.array_equal(tr.t, single.t)
        assert np.abs(tr.x - single.x).max() <= 1e-12 * np.abs(single.x).max()
        assert tr.meta["parameters"]["V_I0"] == p["V_I0"]


def test_batch_records_each_member_contiguously_across_chunks(system, monkeypatch):
    """Records that start mid-run and span many compiled chunks (CHUNK_STEPS = 777) land in each
    member's own C-contiguous array, at the same samples as single runs (to round-off), for a
    partial block of lanes."""
    monkeypatch.setattr(simulate_module, "CHUNK_STEPS", 777)
    ps = [Parameters.paper(V0=v) for v in np.linspace(0.01, 0.07, system.lanes + 2)]
    batch = simulate(system, ps, t_end=10.0, t_transient=3.3, record_every=67)
    assert all(tr.x.flags.c_contiguous and tr.x.shape == (101, 16) for tr in batch)
    for p, tr in zip(ps, batch):
        single = simulate(system, p, t_end=10.0, t_transient=3.3, record_every=67)
        assert np.array_equal(tr.t, single.t)
        assert np.abs(tr.x - single.x).max() <= 1e-12 * np.abs(single.x).max()


def test_batch_divergence_names_the_member(system):
    ps = [Parameters.paper(V0=0.05), Parameters.paper(V0=0.05, a1=-50.0)]
    with pytest.raises(SimulationError, match="batch member 1 diverged"):
        simulate(system, ps, t_end=200.0)


def test_divergence_names_time_and_state(system):
    p = Parameters.paper(V0=0.05)
    with pytest.raises(SimulationError, match=r"diverged at tau = .*smaller step"):
        simulate(system, p, t_end=2000.0, h=2.5)


@pytest.mark.parametrize("kwargs, match", [
    ({"h": 0.0}, "step h"), ({"h": -1e-3}, "step h"), ({"h": float("nan")}, "step h"),
    ({"t_end": 10.0, "t_transient": 10.0}, "t_transient"), ({"record_every": 0}, "record_every"),
    ({"x0": np.zeros(15)}, r"x0 has shape \(15,\)"),
])
def test_bad_run_arguments(system, kwargs, match):
    args = {"t_end": 10.0, **kwargs}
    with pytest.raises((ParameterError, StateError), match=match):
        simulate(system, Parameters.paper(), **args)


def test_trajectory_roundtrip_and_bad_files(tmp_path, system):
    traj = simulate(system, Parameters.paper(V0=0.05), t_end=10.0, record_every=100)
    path = traj.save(tmp_path / "run.npz")
    back = Trajectory.load(path)
    assert np.array_equal(back.x, traj.x) and back.names == traj.names
    assert back.meta["parameters"]["V_I0"] == 0.05 and back.meta["h"] == 1e-3
    assert back.meta["generated_hash"] == system.generated_hash
    assert [p.name for p in tmp_path.iterdir()] == ["run.npz"]  # no temporary left behind
    (tmp_path / "cut.npz").write_bytes(path.read_bytes()[:200])
    with pytest.raises(FileFormatError, match="cut.npz"):
        Trajectory.load(tmp_path / "cut.npz")
    np.savez(tmp_path / "foreign.npz", a=np.zeros(3))
    with pytest.raises(FileFormatError, match="foreign.npz"):
        Trajectory.load(tmp_path / "foreign.npz")
    with pytest.raises(StateError, match="dX_I9"):
        traj["dX_I9"]


def test_shifted_trajectory_moves_the_clock_and_the_monitor_time(system):
    """A continued run on the earlier run's clock: times and the stiffness monitor's at_tau move by
    t0 (closed form), states and the rest of the metadata stay; the original is unchanged."""
    run = simulate(system, {"V0": 0.002}, t_end=2.0, record_every=100, quiet=True)
    later = run.shifted(10.0, restart_tau=10.0)
    assert np.array_equal(later.t, run.t + 10.0) and later.x is run.x and later.meta["restart_tau"] == 10.0
    assert later.meta["stiffness"]["at_tau"] == run.meta["stiffness"]["at_tau"] + 10.0
    assert later.meta["stiffness"]["max_h_lambda"] == run.meta["stiffness"]["max_h_lambda"]
    assert "restart_tau" not in run.meta and run.t[0] == 0.0
    with pytest.raises(ParameterError, match="t0=nan"):
        run.shifted(float("nan"))
    with pytest.raises(ValueError, match="t has shape"):
        run.shifted(1.0, run.t[:-1])
