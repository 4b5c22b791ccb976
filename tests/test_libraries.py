"""The library-backed leaves (issue 22): the cache folder (platformdirs), the folder and cache
locks (filelock) and the version string (importlib.metadata), each against an independent
statement of what it must be: the XDG rule, a second process, pyproject.toml."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

import stickslip
from stickslip.errors import OutputError
from stickslip.paths import cache_dir
from stickslip.support import exclusive_lock

ROOT = Path(__file__).resolve().parent.parent

# holds the lock, forks a worker that says "worker" (so its after-fork handlers, which close the
# lock in it, have run: on a loaded machine the child may not run at all before the test goes on)
# and lives on 10 s, says "locked" and sleeps
HOLDER = ("import os, sys, time; from stickslip.support import exclusive_lock\n"
          "with exclusive_lock(sys.argv[1], 'busy'):\n"
          "    if os.fork() == 0:\n        print('worker', flush=True); time.sleep(10); os._exit(0)\n"
          "    print('locked', flush=True); time.sleep(30)\n")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the XDG rule is Linux's")
def test_cache_dir_follows_the_xdg_rule_and_the_override(monkeypatch, tmp_path):
    monkeypatch.delenv("STICKSLIP_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "stickslip"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert cache_dir() == Path.home() / ".cache" / "stickslip"
    monkeypatch.setenv("STICKSLIP_CACHE", str(tmp_path / "mine"))
    assert cache_dir() == tmp_path / "mine"


def test_version_is_the_installed_distributions_and_pyprojects():
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert stickslip.__version__ == declared


def test_a_lock_held_elsewhere_is_refused_and_dies_with_its_holder(tmp_path):
    """A second process refuses at once with the busy message; once the holder is killed (its
    forked worker still alive) the lock is free, so a lock is never kept by a worker."""
    path = tmp_path / ".lock"
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(path)], stdout=subprocess.PIPE, text=True)
    try:
        assert sorted(holder.stdout.readline().strip() for _ in range(2)) == ["locked", "worker"]
        t0 = time.perf_counter()
        with pytest.raises(OutputError, match="^busy here$"):
            with exclusive_lock(path, "busy here"):
                pass
        assert time.perf_counter() - t0 < 1.0  # refused at once, not after a wait
    finally:
        os.kill(holder.pid, signal.SIGKILL)
        holder.wait()
    with exclusive_lock(path, "still busy"):  # its forked worker sleeps on
        pass


def test_a_lock_in_the_same_process_is_refused_too(tmp_path):
    with exclusive_lock(tmp_path / ".lock", "first"):
        with pytest.raises(OutputError, match="second"):
            with exclusive_lock(tmp_path / ".lock", "second"):
                pass


def test_lock_file_mode_and_a_missing_folder(tmp_path):
    with exclusive_lock(tmp_path / "k.lock", mode=0o600):
        assert (tmp_path / "k.lock").stat().st_mode & 0o777 == 0o600
    with pytest.raises(OutputError, match="folder .*nowhere does not exist"):
        with exclusive_lock(tmp_path / "nowhere" / "k.lock", "busy"):
            pass
    assert not (tmp_path / "nowhere").exists()
