"""Results on disk: every result object and a trajectory round-trip through save/load, bit for
bit (NaN kept, complex arrays kept); trajectories are compressed and readable by plain NumPy and
as netCDF through xarray (the test extra installs it)."""
from __future__ import annotations

import dataclasses
import json
import zipfile

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.equilibria import Continuation, FixedPoint, continuation, fixed_points
from stickslip.errors import FileFormatError
from stickslip.lyapunov import LyapunovResult, lyapunov_spectrum
from stickslip.orbits import PeriodicOrbit, periodic_orbit
from stickslip.params import Parameters
from stickslip.runs import simulate
from stickslip.trajectory import Trajectory


def _same(a, b) -> bool:
    """Equal values: arrays bit for bit with NaN equal to NaN, lists element-wise, floats NaN-aware."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.dtype == b.dtype
                and np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"))
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float) and np.isnan(a):
        return np.isnan(b)
    return a == b


def _round_trip(obj, path):
    back = type(obj).load(obj.save(path))
    assert type(back) is type(obj)
    for f in dataclasses.fields(obj):
        assert _same(getattr(obj, f.name), getattr(back, f.name)), f.name
    return back


def test_fixed_point_and_continuation_round_trip(tmp_path, system):
    p = Parameters.paper(V0=0.03)
    fp = fixed_points(system, p)[0]
    assert fp.eigenvalues.dtype.kind == "c" and fp.in_phase_eigenvalues is not None
    _round_trip(fp, tmp_path / "fp.npz")
    c = continuation(system, p, "V0", 0.03, 0.035, n=3)
    back = _round_trip(c, tmp_path / "c.npz")
    assert json.dumps(back.to_dict()) == json.dumps(c.to_dict())


def test_lyapunov_result_round_trips_with_nan_fields(tmp_path, system):
    res = lyapunov_spectrum(system, Parameters.paper(V0=0.05), 2, t_transient=5.0, t_end=15.0, quiet=True)
    assert np.isnan(res.kaplan_yorke)  # a truncated spectrum has no dimension: NaN must survive
    _round_trip(res, tmp_path / "ly.npz")


def test_periodic_orbit_round_trips_with_its_segment_monodromies(tmp_path):
    x, y, mu = sp.symbols("x y mu")
    vdp = build_system([x, y], [y, mu * (1 - x**2) * y - x], {mu: 1.0})
    o = periodic_orbit(vdp, [1.0], [2.0, 0.0], 6.6, h=1e-3, n_segments=3)
    assert len(o.segment_monodromies) == 3 and o.in_phase_multipliers is None
    assert isinstance(_round_trip(o, tmp_path / "o.npz"), PeriodicOrbit)


def test_a_result_file_of_another_type_or_format_is_refused(tmp_path, system):
    fp = fixed_points(system, Parameters.paper(V0=0.03))[0]
    path = fp.save(tmp_path / "fp.npz")
    with pytest.raises(FileFormatError, match="expected.*LyapunovResult"):
        LyapunovResult.load(path)
    (tmp_path / "bad.npz").write_bytes(path.read_bytes()[:100])
    with pytest.raises(FileFormatError, match="not a stickslip result file"):
        FixedPoint.load(tmp_path / "bad.npz")
    with pytest.raises(FileFormatError, match="no result file"):
        Continuation.load(tmp_path / "none.npz")


def test_trajectory_files_are_compressed_and_read_by_numpy_and_xarray(tmp_path, system):
    tr = simulate(system, Parameters.paper(V0=0.05), t_end=20.0, h=1e-3, record_every=1)
    path = tr.save(tmp_path / "tr.npz")
    with zipfile.ZipFile(path) as z:
        assert {i.compress_type for i in z.infolist()} == {zipfile.ZIP_DEFLATED}
        assert sum(i.compress_size for i in z.infolist()) < sum(i.file_size for i in z.infolist())
    with np.load(path) as data:  # the documented layout, with NumPy alone
        assert np.array_equal(data["x"], tr.x) and np.array_equal(data["t"], tr.t)
        assert json.loads(str(data["meta"]))["names"] == system.state_names
    back = Trajectory.load(path)
    assert np.array_equal(back.x, tr.x) and back.meta == tr.meta
    import xarray as xr  # the test extra installs it
    da = tr.to_xarray()
    assert da.t.attrs == {"units": "1", "long_name": "dimensionless time tau"} and da.attrs["units"] == "1"
    assert list(da.long_name.values[[0, 2, 8]]) == ["position X_I1", "angle phi_I", "velocity dX_I1/dtau"]
    with xr.open_dataarray(tr.to_netcdf(tmp_path / "tr.nc")) as nc:
        assert np.array_equal(nc.values, tr.x) and list(nc.state.values) == system.state_names
        assert json.loads(nc.attrs["meta"])["parameters"]["V_I0"] == 0.05
