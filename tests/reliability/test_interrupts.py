"""Issue 20, Ctrl-C: any command prints one line saying what was kept (no traceback), exit 130;
the sweep's workers leave the interrupt to the parent."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from stickslip import cli


def _interrupt(args):
    raise KeyboardInterrupt


@pytest.mark.parametrize("argv, kept", [
    (["sweep", "-o", "DIR"], "finished sweep points are kept in DIR; run the same command to resume"),
    (["reproduce", "--out", "DIR"], "the figures finished so far are kept in DIR"),
    (["derive", "--out", "DIR"], "DIR holds the old model or the complete new one"),
    (["simulate", "--t-end", "1"], "nothing was written"),
])
def test_ctrl_c_in_any_command_is_one_line_and_exit_130(monkeypatch, capsys, argv, kept):
    parse = cli.build_parser

    def parser():
        p = parse()
        original = p.parse_args
        p.parse_args = lambda a=None: (lambda ns: (setattr(ns, "func", _interrupt), ns)[1])(original(a))
        return p
    monkeypatch.setattr(cli, "build_parser", parser)
    assert cli.main(argv) == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and kept in err and "Traceback" not in err, err


def _terminal_sigint() -> None:
    """SIGINT as a terminal's foreground job has it (a background job of a non-interactive shell,
    e.g. a CI runner's, inherits it ignored)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_during_a_sweep_on_a_pool_keeps_the_points(tmp_path):
    out = tmp_path / "sweep"
    p = subprocess.Popen([sys.executable, "-m", "stickslip.cli", "sweep", "--n", "4", "--t-transient", "1000",
                          "--t-end", "2000", "--workers", "2", "--quiet", "-o", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                         preexec_fn=_terminal_sigint)
    deadline = time.time() + 60
    while not out.exists() and time.time() < deadline:
        time.sleep(0.2)
    time.sleep(2.0)
    os.killpg(p.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole process group
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "Traceback" not in err and err.strip().count("\n") == 0, err
    assert f"interrupted: finished sweep points are kept in {out}" in err


def test_ctrl_c_while_a_pool_starts_reaches_the_parent_and_spares_the_workers():
    """A Ctrl-C that lands while the pool's workers are forked (the race that made a sweep end with
    rc 0, its points failed by a killed worker) is held: the workers start with it blocked and ignore
    it; the parent gets KeyboardInterrupt on leaving the held block."""
    import concurrent.futures as cf

    from stickslip.support import pool_worker, sigint_held

    pool = cf.ProcessPoolExecutor(max_workers=2, initializer=pool_worker)
    old = signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a foreground interpreter
    try:
        with pytest.raises(KeyboardInterrupt):
            with sigint_held():
                pool.submit(int)  # the workers are forked here
                os.kill(os.getpid(), signal.SIGINT)
                for child in __import__("multiprocessing").active_children():
                    os.kill(child.pid, signal.SIGINT)  # what a terminal's Ctrl-C sends them too
        assert pool.submit(os.getpid).result(timeout=60) != os.getpid()  # the workers survived it
    finally:
        signal.signal(signal.SIGINT, old)
        pool.shutdown(cancel_futures=True)
