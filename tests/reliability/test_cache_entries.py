"""Issue 20, the cache: a tampered entry (a compiled library, a ``build_system`` model folder, the
verify summary) is moved aside -- renamed, never deleted -- and rebuilt, with a warning naming
both paths; caches and model folders are created 0700 whatever the umask (nothing in them
writable, or readable, by group or others)."""
from __future__ import annotations

import hashlib
import json
import math
import os
import subprocess
import sys
import warnings
from pathlib import Path

import pytest
import sympy as sp

from derivation.codegen import OdeSpec, build_system, write
from stickslip import compiler
from stickslip.runs import simulate

@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    """An empty private cache, as on a fresh machine."""
    monkeypatch.setenv("STICKSLIP_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(compiler, "_warned", set())
    return tmp_path / "cache"


def _aside(folder: Path) -> list[Path]:
    return sorted(p for p in folder.parent.iterdir() if p.name.startswith(folder.name + ".tampered-"))


def _c_file(tmp_path: Path, n_states: int = 2) -> Path:
    """A small library source exporting the size functions (fast to compile)."""
    src = tmp_path / f"sizes{n_states}.c"
    src.write_text(f"long long stickslip_n_states(void){{return {n_states};}}\n"
                   "long long stickslip_n_parameters(void){return 1;}\n"
                   "long long stickslip_n_lanes(void){return 8;}\n")
    return src


def _replace(path: Path, data: bytes) -> None:
    """Tamper by rename (a loaded library edited in place would crash the process that maps it)."""
    tmp = path.with_name(path.name + ".edit")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def test_an_edited_library_is_moved_aside_and_rebuilt(cache, tmp_path):
    """Before: the edited bytes were overwritten by the rebuild without a word (deleted)."""
    src = _c_file(tmp_path)
    lib = compiler.build_library(src)
    edited = lib.read_bytes() + b"tampered"
    lib.write_bytes(edited)
    with pytest.warns(RuntimeWarning, match="moved aside") as rec:
        again = compiler.build_library(src)
    [aside] = _aside(lib.parent)
    message = str(rec[0].message)
    assert str(lib.parent) in message and str(aside) in message and "differ from the sha256" in message
    assert (aside / lib.name).read_bytes() == edited  # kept, renamed
    assert again == lib and lib.read_bytes() != edited
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert compiler.build_library(src) == lib  # the rebuilt entry is accepted as it is


def _load_in_a_new_process(folder: Path, cache: Path) -> subprocess.CompletedProcess:
    """System.load(folder) and an RK4 run of x'' = -x from (1, 0) to t = 1, in a fresh process."""
    code = ("import stickslip as ss; from stickslip.runs import simulate; s = ss.System.load(%r); "
            "t = simulate(s, None, t_end=1.0, h=1e-3, record_every=1000, x0=[1.0, 0.0]); "
            "print(s.compiled, repr(float(t.x[-1, 0])))" % str(folder))
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**os.environ, "STICKSLIP_CACHE": str(cache)})


def test_another_entrys_library_copied_in_is_rebuilt_not_blamed_on_the_manifest(cache, tmp_path):
    """Another entry's library and stamp copied over a model's.  Before: every later run failed
    with "the compiled code has n_states = 3 ...; the manifest was edited: re-derive", which
    cannot help (the cache entry is wrong, not the model).  After: moved aside, rebuilt; the run
    ends at cos(1) (closed form; RK4 at h = 1e-3 is within 1e-12 of it)."""
    system = build_system(*_tiny())
    other = compiler.build_library(_c_file(tmp_path, 3))
    lib = system.library
    _replace(lib.with_name(lib.name + ".sha256"), other.with_name(other.name + ".sha256").read_bytes())
    _replace(lib, other.read_bytes())
    proc = _load_in_a_new_process(system.folder, cache)
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr
    assert "moved aside" in proc.stderr and "built for another cache entry" in proc.stderr
    compiled, x_end = proc.stdout.split()
    assert compiled == "True" and abs(float(x_end) - math.cos(1.0)) < 1e-12
    [aside] = _aside(lib.parent)
    assert (aside / lib.name).read_bytes() == other.read_bytes()


def test_a_library_that_does_not_load_is_moved_aside_and_rebuilt(cache):
    """Garbage bytes with a stamp that matches them (so the stamp check passes).  Before: a raw
    OSError ("invalid ELF header") from System on every later run."""
    system = build_system(*_tiny())
    lib = system.library
    stamp = lib.with_name(lib.name + ".sha256")
    garbage = b"\x7fELF not really"
    digest, text = hashlib.sha256(garbage).hexdigest(), stamp.read_text()
    forged = json.dumps(dict(json.loads(text), sha256=digest)) if text.startswith("{") else digest  # (or bare)
    _replace(stamp, forged.encode())
    _replace(lib, garbage)
    proc = _load_in_a_new_process(system.folder, cache)
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr
    assert "does not load" in proc.stderr and "moved aside" in proc.stderr
    compiled, x_end = proc.stdout.split()
    assert compiled == "True" and abs(float(x_end) - math.cos(1.0)) < 1e-12
    [aside] = _aside(lib.parent)
    assert (aside / lib.name).read_bytes() == garbage


def _tiny(a: float = 1.0):
    x, v, k = sp.symbols("x v k")
    return [x, v], [v, -k * x], {k: a}


def test_an_edited_build_system_folder_is_moved_aside_and_regenerated(cache):
    """Before: every later build_system refused with "move them out or give another folder",
    advice a user of build_system cannot follow (the folder is the cache's)."""
    system = build_system(*_tiny())
    folder = system.folder
    src = folder / "c" / "stickslip_model.c"
    edited = src.read_text() + "/* edited */\n"
    src.write_text(edited)
    with pytest.warns(RuntimeWarning, match="moved aside") as rec:
        again = build_system(*_tiny())
    [aside] = _aside(folder)
    assert str(folder) in str(rec[0].message) and str(aside) in str(rec[0].message)
    assert (aside / "c" / "stickslip_model.c").read_text() == edited
    assert again.folder == folder and again.compiled
    traj = simulate(again, None, t_end=1.0, h=1e-3, record_every=1000, x0=[1.0, 0.0])
    assert abs(traj.x[-1, 0] - math.cos(1.0)) < 1e-12  # closed form: the regenerated model runs


def test_a_damaged_verify_summary_is_moved_aside(cache, monkeypatch):
    """The cached verify summary (keyed by the derivation's source) edited into non-JSON: kept
    aside, computed again (here by a stand-in for verify() to stay fast)."""
    from stickslip.paper import tasks

    path = tasks._verify_cache_path()
    path.parent.mkdir(parents=True)
    path.write_text("{not json")
    monkeypatch.setattr(tasks, "_verify_summary", lambda v: {"available": True, "summary": {"n": 1}})
    import derivation.verify
    monkeypatch.setattr(derivation.verify, "verify", lambda: {})
    with pytest.warns(RuntimeWarning, match="moved aside"):
        out = tasks.task_verify()
    assert out["summary"] == {"n": 1} and out["cached"] is False
    assert [p.read_text() for p in path.parent.iterdir() if ".tampered-" in p.name] == ["{not json"]


def _modes(root: Path) -> dict[str, int]:
    return {str(p): p.lstat().st_mode & 0o777 for p in [root, *root.rglob("*")]}


def test_caches_and_model_folders_are_private_whatever_the_umask(tmp_path, monkeypatch):
    """os.umask(0): the cache root (and the parents it creates), models/, trust/, the compiled
    entries, build_system's folder and a written model folder are 0700, their files 0600 or
    0700.  Before: build_system's files were 0666 and the created parents 0777."""
    monkeypatch.setenv("STICKSLIP_CACHE", str(tmp_path / "a" / "b" / "cache"))
    old = os.umask(0)
    try:
        system = build_system(*_tiny())
        assert system.batched  # the lanes library too
        spec = OdeSpec(*_tiny()[:2], [sp.Symbol("k")], {"k": 1.0}, description="tiny")
        out = write(spec, tmp_path / "c" / "d" / "model", "test")
    finally:
        os.umask(old)
    for root in (tmp_path / "a", out, tmp_path / "c"):
        loose = {p: oct(m) for p, m in _modes(root).items()
                 if m & 0o077 or (Path(p).is_dir() and m != 0o700)}
        assert not loose, loose
    assert (tmp_path / "a" / "b" / "cache" / "trust").is_dir() and (tmp_path / "a" / "b" / "cache" / "models").is_dir()


def test_a_new_cache_root_under_umask_zero_in_a_fresh_process(tmp_path):
    """The umask of a fresh process (not pytest's): the compile cache root and library are 0700."""
    env = {**os.environ, "STICKSLIP_CACHE": str(tmp_path / "cache")}
    code = "import os; os.umask(0); from stickslip import compiler; " \
           f"lib = compiler.build_library(__import__('pathlib').Path({str(_c_file(tmp_path))!r})); " \
           "print(oct(os.stat(os.environ['STICKSLIP_CACHE']).st_mode & 0o777), oct(lib.stat().st_mode & 0o777))"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout.split()
    assert out == ["0o700", "0o700"]
