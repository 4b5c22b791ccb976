"""Progress off a terminal: a plain line per finished task (``--progress plain``, and ``auto``
when stderr is not a terminal), a bar or nothing on request; bad modes are refused by name."""
from __future__ import annotations

import json
import re

import pytest

from stickslip.cli import main
from stickslip.errors import ParameterError
from stickslip.support import PlainProgress, progress, set_progress_mode


@pytest.fixture(autouse=True)
def _auto_mode():
    set_progress_mode("auto")
    yield
    set_progress_mode("auto")


def test_auto_mode_without_a_terminal_prints_one_line_per_task(capsys):
    bar = progress(3, None, 1, "task", "reproduce")  # pytest's stderr is no terminal
    assert isinstance(bar, PlainProgress)
    for _ in range(3):
        bar.update(1)
    bar.close()
    lines = capsys.readouterr().err.splitlines()
    assert [re.sub(r"\(.*\)", "()", line) for line in lines] == [
        "reproduce: 1/3 tasks ()", "reproduce: 2/3 tasks ()", "reproduce: 3/3 tasks ()"]
    assert progress(3, True, 1, "task") is None  # quiet wins
    assert progress(10**8, None) is None  # a run's steps stay silent off a terminal


def test_modes_choose_the_reporter_and_a_bad_mode_is_named():
    set_progress_mode("none")
    assert progress(3, None, 1, "task") is None
    set_progress_mode("plain")
    assert isinstance(progress(10**8, None), PlainProgress)
    set_progress_mode("bar")
    bar = progress(3, None, 1, "task")
    assert type(bar).__name__ == "tqdm" or "tqdm" in type(bar).__module__
    bar.close()
    with pytest.raises(ParameterError, match="'loud'.*auto, bar, plain, none"):
        set_progress_mode("loud")


def test_sweep_command_prints_plain_lines_per_point(tmp_path, capsys):
    args = ["sweep", "--param", "V0", "--from", "0.002", "--to", "0.06", "--n", "2", "-o", str(tmp_path / "s"),
            "--t-transient", "30", "--t-end", "60", "--workers", "1", "--progress", "plain", "--json"]
    assert main(args) == 0
    err = capsys.readouterr().err.splitlines()
    assert [re.sub(r"\(.*\)", "()", line) for line in err] == ["sweep: 1/2 pts ()", "sweep: 2/2 pts ()"]
    quiet = [a if a != str(tmp_path / "s") else str(tmp_path / "q") for a in args[:-3]] + ["--quiet", "--json"]
    assert main(quiet) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["computed_now"] == 2 and captured.err == ""
    assert main(quiet[:-2] + ["--json"]) == 0  # resumed in auto mode: no point finished, no line
    assert capsys.readouterr().err == ""


def test_the_long_commands_take_progress():
    from stickslip.cli import build_parser

    parser = build_parser()
    for command in (["reproduce"], ["sweep"], ["lyapunov"], ["simulate"], ["chart"], ["attractors"]):
        assert parser.parse_args(command + ["--progress", "plain"]).progress == "plain"
    with pytest.raises(SystemExit):
        parser.parse_args(["reproduce", "--progress", "loud"])
