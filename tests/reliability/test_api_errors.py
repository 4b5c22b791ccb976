"""Issue 20, clear errors: the API counterpart of every CLI check raises a StickSlipError naming
the bad value and what is allowed, before any work (no raw traceback, no folder written)."""
from __future__ import annotations

import numpy as np
import pytest

from stickslip.cli import main
from stickslip.convergence import convergence_study
from stickslip.equilibria import fixed_points
from stickslip.errors import ParameterError, StickSlipError
from stickslip.lyapunov import largest_exponents_batch, lyapunov_spectrum
from stickslip.motion import regime
from stickslip.nonsmooth import simulate_dry
from stickslip.orbits import bifurcation_branches, orbit_from_run, periodic_orbit
from stickslip.params import Parameters
from stickslip.sweeps import SweepSpec, run_sweep
from stickslip.system import System


@pytest.fixture(scope="module")
def system():
    return System.load()


@pytest.mark.parametrize("call, needle", [
    (lambda s: fixed_points(s, None, box=-1), "box=-1 is invalid"),
    (lambda s: fixed_points(s, None, n_random=10**7), "n_random=10000000 is invalid"),
    (lambda s: periodic_orbit(s, None, np.full(16, 0.01), 3.0, n_segments=0), "n_segments=0 is invalid"),
    (lambda s: orbit_from_run(s, None, n_segments=0), "n_segments=0 is invalid"),
    (lambda s: simulate_dry(s, None, t_end=1.0, mu_s=[1, 2, 3]), "mu_s=[1, 2, 3] is invalid"),
    (lambda s: simulate_dry(s, None, t_end=1.0, mu_s="a"), "one per contact"),
    (lambda s: convergence_study(s, None, t_end=1.0, t_transient=0.0, mu_s=[1, 2, 3]), "mu_s=[1, 2, 3]"),
    (lambda s: convergence_study(s, None, t_end=1.0, t_transient=0.0, renorm_every=0), "renorm_every=0"),
    (lambda s: convergence_study(s, [0.05], t_end=1.0, t_transient=0.0), "params=[0.05] is invalid"),
    # second round: bad inputs of the newer APIs that gave a raw traceback or were silently accepted
    (lambda s: regime(s, None, section="garbage"), "section='garbage' is invalid"),
    (lambda s: regime(s, None, section=("dX_I2", 0.0, 2, "X_I2")), "direction=2 is invalid"),
    (lambda s: regime(s, None, seed=-1), "seed=-1 is invalid"),
    (lambda s: regime(s, None, seed="a"), "seed='a' is invalid"),
    (lambda s: largest_exponents_batch(s, None), "params_list=None is invalid"),
    (lambda s: largest_exponents_batch(s, [None], blocks=0, t_transient=0.0, t_end=1.0), "blocks=0 is invalid"),
    (lambda s: lyapunov_spectrum(s, None, 2, blocks=0, t_transient=0.0, t_end=1.0), "blocks=0 is invalid"),
    (lambda s: bifurcation_branches(s, Parameters.paper(), "V0", 0.01, 0.02, n=3, bogus=1),
     "unknown option(s) ['bogus']"),
])
def test_bad_api_arguments_are_clear_errors(system, call, needle):
    with pytest.raises(StickSlipError) as info:
        call(system)
    assert needle in str(info.value)


def test_convergence_study_takes_a_dict_like_the_other_functions():
    assert Parameters.of(System.load(), {"V0": 0.05})["V_I0"] == 0.05


@pytest.mark.parametrize("options, needle", [
    (dict(batch=0), "batch=0 is invalid"), (dict(limit=0), "limit=0 is invalid"),
    (dict(batch=1.5), "batch=1.5 is invalid"), (dict(scheduler="garbage"), "not a Dask scheduler address"),
])
def test_bad_sweep_run_options_fail_before_any_work(tmp_path, options, needle):
    spec = SweepSpec(param="V0", values=[0.05], t_transient=1.0, t_end=2.0)
    with pytest.raises(ParameterError, match=needle):
        run_sweep(spec, tmp_path / "out", quiet=True, **options)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("argv, needle", [
    (["orbit", "--segments", "0"], "n_segments=0 is invalid"),
    (["sweep", "--batch", "0"], "batch=0 is invalid"),
    (["sweep", "--limit", "0"], "limit=0 is invalid"),
    (["sweep", "--scheduler", "garbage"], "not a Dask scheduler address"),
])
def test_bad_command_lines_fail_at_once(tmp_path, argv, needle, capsys):
    out = ["-o", str(tmp_path / "sweep")] if argv[0] == "sweep" else []
    assert main(argv + out) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err, err
    assert not (tmp_path / "sweep").exists()
