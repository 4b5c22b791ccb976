"""The command line as a whole: defaults in --help, a closed pipe, the API's names for the options."""
from __future__ import annotations

import subprocess
import sys

import pytest

from stickslip.cli import build_parser

CMD = [sys.executable, "-m", "stickslip.cli"]


@pytest.mark.parametrize("command, shown", [
    ("simulate", ["--t-end T_END", "(default: 12000.0)", "--t-transient", "(default: 0.0)", "--record-every"]),
    ("lyapunov", ["--t-end T_END", "(default: 11000.0)", "--t-transient"]),
    ("sweep", ["--t-end T_END", "(default: 12000.0)", "--budget BUDGET", "(default: 20000.0)", "--members"]),
])
def test_help_shows_defaults_and_the_python_names(command, shown):
    text = subprocess.run([*CMD, command, "--help"], capture_output=True, text=True, check=True).stdout
    for s in shown:
        assert s in " ".join(text.split()), s


def test_a_closed_pipe_ends_quietly():
    """`stickslip verify | head -1`: no BrokenPipeError traceback, exit status 0."""
    proc = subprocess.run(f"{sys.executable} -m stickslip.cli verify | head -1", shell=True,
                          capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.strip() and "Traceback" not in proc.stderr, proc.stderr


def test_old_option_names_are_gone():
    parser = build_parser()
    for argv in (["simulate", "--record-from", "1"], ["simulate", "--every", "5"], ["lyapunov", "--t", "5"]):
        with pytest.raises(SystemExit):
            parser.parse_args(argv)
