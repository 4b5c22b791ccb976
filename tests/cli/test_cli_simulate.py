"""`stickslip simulate` end to end: file, JSON, step check, clear errors."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np

from stickslip.trajectory import Trajectory


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "stickslip.cli", "simulate", *args],
                          capture_output=True, text=True)


def test_simulate_writes_a_trajectory_and_checks_the_step(tmp_path):
    out = tmp_path / "run.npz"
    proc = run("--V0", "0.05", "--k", "0.1", "--t-end", "60", "--t-transient", "50", "--record-every", "5",
               "--x0", "X_I1=0.01,dX_II2=0.002", "-o", str(out), "--check-step", "--json", "--quiet",
               "--plot", str(tmp_path / "fig"))
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    traj = Trajectory.load(out)
    assert report["samples"] == len(traj) == 2001
    assert traj.meta["x0"][0] == 0.01 and traj.meta["parameters"]["k_II"] == 0.1
    assert report["step_check"]["mode"] == "pointwise" and report["step_check"]["agree"]
    assert np.isclose(report["final_state"]["X_I1"], traj["X_I1"][-1])
    image = plt.imread(report["figure"])
    assert image.shape[0] > 300 and image[..., :3].std() > 0.05  # a figure with something drawn on it


def test_simulate_bad_input_is_a_clear_error(tmp_path):
    for args, needle in ((["--h", "-0.001"], "step h=-0.001"), (["--set", "mu9=1"], "unknown parameter 'mu9'"),
                         (["--x0", "X_I7=1"], "unknown state 'X_I7'"), (["--record-every", "0"], "record_every=0"),
                         (["--set", "V0=nan"], "V0=nan is invalid; allowed: a finite number")):
        proc = run("--t-end", "1", *args)
        assert proc.returncode == 2 and needle in proc.stderr, (args, proc.stderr)
        assert "Traceback" not in proc.stderr


def test_more_bad_input_is_a_clear_error(tmp_path):
    for args, needle in ((["--x0", "X_I1=abc"], "'abc' is not a number"), (["--x0", "X_I1=1,X_I1=2"], "X_I1 twice"),
                         (["--set", "eps=0"], "eps=0.0 is invalid"), (["--set", "mu0"], "NAME=VALUE"),
                         (["-o", str(tmp_path / "no" / "run.npz")], "does not exist"),
                         (["--t-end", "1e12"], "GiB"), (["--t", "5"], "unrecognized arguments")):
        proc = run("--t-end", "1", *args) if "--t-end" not in args else run(*args)
        assert proc.returncode == 2 and needle in proc.stderr, (args, proc.stderr)
        assert "Traceback" not in proc.stderr


def test_output_files_get_normal_permissions(tmp_path):
    out = tmp_path / "run.npz"
    old = os.umask(0o022)
    try:
        assert run("--t-end", "1", "-o", str(out)).returncode == 0
    finally:
        os.umask(old)
    assert out.stat().st_mode & 0o777 == 0o644  # 0666 less the umask, not mkstemp's 0600
