"""Issue 20: an .npz whose array header claims far more data than the file holds (119 GiB in a
few kB) is a clear FileFormatError before anything is allocated (before: MemoryError traceback)."""
from __future__ import annotations

import io
import zipfile

import numpy as np
import pytest

from stickslip.errors import FileFormatError
from stickslip.runs import simulate
from stickslip.support import read_npz
from stickslip.sweeps import store
from stickslip.trajectory import Trajectory

HUGE = (119 * 2**30 // 8,)  # 119 GiB of float64


def _npy(shape, dtype, data: bytes) -> bytes:
    """An .npy member with the header of ``shape``/``dtype`` but only ``data`` behind it."""
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": np.dtype(dtype).str, "fortran_order": False,
                                               "shape": shape})
    return buf.getvalue() + data


def _forge(src, dst, member: str, shape, dtype="<f8") -> None:
    """Copy the archive ``src`` to ``dst`` with ``member`` replaced by a header claiming ``shape``."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == member:
                data = _npy(shape, dtype, np.zeros(10).tobytes())
            zout.writestr(info.filename, data)


def _no_read(*args, **kwargs):
    raise AssertionError("an array was read (allocated) before the header check")


@pytest.fixture(scope="module")
def saved(system, tmp_path_factory):
    path = tmp_path_factory.mktemp("npz") / "run.npz"
    simulate(system, None, t_end=0.1, record_every=10).save(path)
    return path


@pytest.mark.parametrize("member", ["t.npy", "x.npy"])
def test_a_trajectory_header_claiming_119_gib_is_refused_before_allocating(saved, tmp_path, member,
                                                                            monkeypatch):
    bad = tmp_path / "bad.npz"
    _forge(saved, bad, member, HUGE if member == "t.npy" else (HUGE[0] // 16, 16))
    monkeypatch.setattr(np.lib.format, "read_array", _no_read)  # the check must come before any read
    with pytest.raises(FileFormatError, match=r"claims .*119(\.0)? GiB.* holds 80 bytes"):
        Trajectory.load(bad)


def test_a_header_claiming_a_little_more_is_refused_too(saved, tmp_path):
    bad = tmp_path / "bad.npz"
    _forge(saved, bad, "t.npy", (11,))
    with pytest.raises(FileFormatError, match=r"t.npy claims an array of shape \(11,\)"):
        Trajectory.load(bad)


def test_a_single_npy_with_a_huge_header_is_refused(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(_npy(HUGE, "<f8", b"\0" * 80))
    with pytest.raises(FileFormatError, match="not an .npz archive"):
        Trajectory.load(bad)


def test_an_intact_trajectory_loads_as_saved(saved, system):
    traj = Trajectory.load(saved)
    again = simulate(system, None, t_end=0.1, record_every=10)
    assert np.array_equal(traj.x, again.x) and np.array_equal(traj.t, again.t)
    arrays = read_npz(saved)
    assert sorted(arrays) == ["meta", "t", "x"] and np.array_equal(arrays["x"], again.x)


def test_a_sweep_point_with_a_huge_header_is_a_format_error(tmp_path):
    """A point file is then recomputed like any unreadable one (a FileFormatError, not MemoryError)."""
    (tmp_path / "points").mkdir()
    good = store.write_point(tmp_path, {"id": 0, "points": np.zeros((3, 2)), "times": np.zeros(3)}, "key")
    assert store.read_point(good)["id"] == 0
    bad = tmp_path / "bad.npz"
    _forge(good, bad, "times.npy", HUGE)
    with pytest.raises(FileFormatError, match="claims"):
        store.read_point(bad)
