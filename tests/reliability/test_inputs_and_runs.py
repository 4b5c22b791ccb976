"""Issue 10, inputs and long work: clear errors instead of tracebacks, nothing silent or
misleading, locked and collision-free sweep folders, workers that die with their parent."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from stickslip.cli import main
from stickslip.errors import FileFormatError, OutputError, ParameterError, StateError
from stickslip.lyapunov import lyapunov_spectrum
from stickslip.runs import simulate
from stickslip.sweeps import SweepSpec, load_sweep, run_sweep
from stickslip.sweeps.store import folder_lock
from stickslip.system import System
from stickslip.trajectory import Trajectory

FAST = dict(t_transient=10.0, t_end=20.0, record_every=10, budget=20.0, members=2)


def _strict(text: str):
    """json.loads that refuses NaN / Infinity (Python's default accepts them; JSON does not)."""
    def bad(c):
        raise ValueError(f"not JSON: {c}")
    return json.loads(text, parse_constant=bad)


@pytest.mark.parametrize("argv, needle", [
    (["equilibria", "--box", "nan"], "--box=nan is invalid"),
    (["equilibria", "--box", "-1"], "--box=-1.0 is invalid"),
    (["equilibria", "--random", "-3"], "--random=-3 is invalid"),
    (["regime", "--budget", "10", "--box", "0"], "box=0.0 is invalid"),
    (["attractors", "--n", "2", "--budget", "10", "--box", "nan"], "box=nan is invalid"),
    (["simulate", "--t-end", "1", "--V0", "0.01", "--set", "V_I0=0.02"], "V_I0 is set twice"),
    (["simulate", "--t-end", "1", "--set", "V0=0.01", "--set", "V0=0.02"], "set twice"),
    (["simulate", "--t-end", "1.005", "--record-every", "10"], "does not divide"),
    (["simulate", "--t-end", "0.001", "--h", "0.01"], "longer than the run"),
    (["lyapunov", "--t-end", "0.0001", "--t-transient", "0"], "shorter than"),
    (["simulate", "--t-end", "1", "--model", __file__], "is not a folder"),
])
def test_bad_command_lines_are_clear_errors(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err, err


def test_json_output_is_strict_json_with_null_for_what_is_undefined(capsys):
    """One block: no standard error exists; it is null in the JSON, never NaN."""
    assert main(["lyapunov", "--V0", "0.05", "--n", "2", "--t-transient", "0", "--t-end", "0.2",
                 "--renorm-every", "0.2", "--no-transverse", "--json"]) == 0
    out = _strict(capsys.readouterr().out)
    assert out["stderr"] == [None, None]


def test_numpy_scalars_are_accepted_everywhere():
    system = System.load()
    traj = simulate(system, {"V0": np.float32(0.05)}, t_end=np.float64(1.0), h=np.float64(1e-3),
                    record_every=np.int64(10))
    assert traj.meta["record_every"] == 10 and len(traj) == 101


@pytest.mark.parametrize("x0, needle", [
    (np.zeros(16, complex), "complex"), ([None] * 16, "invalid"), ({"X_I9": 1.0}, "unknown state"),
    ({"X_I1": float("inf")}, "invalid"), ("zeros", "invalid"),
])
def test_bad_initial_states_are_clear_errors(x0, needle):
    with pytest.raises(StateError, match=needle):
        simulate(System.load(), None, t_end=1.0, x0=x0)


def test_the_last_record_is_the_end_state():
    """record_every must divide the recorded steps: the final sample is the state at t_end."""
    system = System.load()
    traj = simulate(system, {"V0": 0.05}, t_end=1.0, record_every=100)
    ref = simulate(system, {"V0": 0.05}, t_end=1.0, record_every=1)
    assert traj.t[-1] == pytest.approx(1.0) and np.array_equal(traj.final_state, ref.x[-1])


def test_metadata_describes_the_parameters_that_ran():
    system = System.load()
    p = system.check_parameters({"V0": 0.05}).copy()
    traj = simulate(system, p, t_end=0.1, record_every=10)
    p[:] = 99.0  # changed after the call: the record keeps what ran
    assert traj.meta["parameters"]["V_I0"] == 0.05


def test_trajectory_files_with_broken_metadata_are_format_errors(tmp_path):
    path = tmp_path / "t.npz"
    np.savez(path, t=np.zeros(2), x=np.zeros((2, 1)), meta=np.array(json.dumps({"format": "stickslip-trajectory-1"})))
    with pytest.raises(FileFormatError, match="names"):
        Trajectory.load(path)


def test_sweep_specs_with_unknown_keys_or_edited_by_hand_are_refused(tmp_path):
    spec = SweepSpec(values=(0.05,), **FAST)
    run_sweep(spec, tmp_path / "s", workers=1, quiet=True)
    d = json.loads((tmp_path / "s" / "sweep.json").read_text())
    d["t_end"] = 40.0  # edited, key kept
    (tmp_path / "s" / "sweep.json").write_text(json.dumps(d))
    with pytest.raises(FileFormatError, match="does not match its key"):
        load_sweep(tmp_path / "s")
    with pytest.raises(ParameterError, match="unknown sweep spec keys"):
        SweepSpec.from_dict({**spec.to_dict(), "t_record": 5.0})


def test_point_files_carry_the_spec_key(tmp_path):
    """The key of the spec as it ran: with the model's manifest hash (``validate`` pins it)."""
    spec = SweepSpec(values=(0.05,), **FAST)
    ran = run_sweep(spec, tmp_path / "s", workers=1, quiet=True).spec
    assert ran.model_hash is not None and ran.key() != spec.key()
    assert [p.name for p in (tmp_path / "s" / "points").glob("*.npz")] == [f"{ran.key()}-p00000.npz"]


def test_a_second_sweep_into_a_running_folder_is_refused(tmp_path):
    """Item 5: the lock is held by another process (a POSIX lock, so a subprocess holds it)."""
    folder = tmp_path / "busy"
    code = ("import sys, time; from pathlib import Path; from stickslip.sweeps.store import folder_lock\n"
            f"with folder_lock(Path({str(folder)!r})):\n    print('locked', flush=True); time.sleep(30)\n")
    holder = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(OutputError, match="another sweep is running"):
            run_sweep(SweepSpec(values=(0.05,), **FAST), folder, workers=1, quiet=True)
    finally:
        holder.kill()
        holder.wait()
    with folder_lock(folder):  # released with its holder
        pass


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if int((d / "stat").read_text().rsplit(")", 1)[1].split()[1]) == pid:
                    out.append(int(d.name))
            except (OSError, IndexError, ValueError):
                pass
    return out


def _alive(pid: int) -> bool:
    try:
        state = (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0]
        return state != "Z"
    except OSError:
        return False


def test_sweep_workers_die_with_a_killed_parent(tmp_path):
    """Item 6: kill -9 of `stickslip sweep --workers 2` leaves no worker behind."""
    proc = subprocess.Popen([sys.executable, "-m", "stickslip.cli", "sweep", "--n", "4", "--t-transient", "1000",
                             "--t-end", "1200", "--workers", "2", "--batch", "1", "-o", str(tmp_path / "w"),
                             "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    workers: list[int] = []
    while time.time() < deadline and len(workers) < 2:
        time.sleep(0.2)
        workers = [c for c in _children(proc.pid) if "python" in (Path("/proc") / str(c) / "cmdline").read_bytes().decode(errors="ignore")]
    assert len(workers) >= 2, "the sweep started no workers"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.time() + 10
    while time.time() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.2)
    assert not [w for w in workers if _alive(w)]


def test_huge_requests_are_refused_before_allocating():
    with pytest.raises(ParameterError, match="GiB"):
        simulate(System.load(), [None] * 64, t_end=1e6, record_every=1)
    with pytest.raises(ParameterError, match="n="):
        lyapunov_spectrum(System.load(), None, n=17, t_transient=0.0, t_end=1.0)


def test_pool_workers_run_blas_on_one_thread_without_huge_page_advice():
    """The pool initializer, in a fresh interpreter (as a worker): every BLAS pool threadpoolctl
    finds is limited to one thread, and NumPy's huge-page advice is off."""
    code = ("import numpy; from threadpoolctl import threadpool_info; "
            "from stickslip.support import pool_worker; pool_worker(); "
            "from numpy._core.multiarray import _get_madvise_hugepage as g; "
            "print(g(), sorted({i['num_threads'] for i in threadpool_info() if i['user_api'] == 'blas'}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False [1]"
