"""Issue 20: no name from a file reaches dlsym; native code is loaded only from folders this user
generated or trusted; derive --out never deletes what the toolkit did not write."""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from derivation.output import FORMAT, check_target, file_hashes, install_folder
from stickslip.errors import FileFormatError, OutputError, UntrustedError
from stickslip.paths import packaged_folder
from stickslip.runs import simulate
from stickslip.system import System
from stickslip.trust import is_trusted


@pytest.fixture
def model(tmp_path) -> Path:
    """A copy of the packaged model folder (trusted: the same bytes)."""
    folder = tmp_path / "model"
    shutil.copytree(packaged_folder(), folder, ignore=shutil.ignore_patterns("__pycache__"))
    return folder


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    """An empty private cache (no trust records, no compiled libraries), as on a fresh machine."""
    monkeypatch.setenv("STICKSLIP_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _edit_manifest(folder: Path, change) -> None:
    m = json.loads((folder / "manifest.json").read_text())
    change(m)
    (folder / "manifest.json").write_text(json.dumps(m))


def _rehashed_rk4(folder: Path) -> None:
    """The RK4 weights changed from h / 6 to h / 7, with the hashes in the manifest updated."""
    src = folder / "c" / "stickslip_model.c"
    src.write_text(src.read_text().replace("h / 6", "h / 7"))
    digest = hashlib.sha256(src.read_bytes()).hexdigest()

    def rehash(m):
        m["files"]["c/stickslip_model.c"] = m["source_hash"] = digest
    _edit_manifest(folder, rehash)


def _cli(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "stickslip.cli", *args], capture_output=True, text=True,
                          timeout=600, env={**os.environ, **(env or {})})


# ---- no name from a file reaches dlsym --------------------------------------------------------
@pytest.mark.parametrize("symbol", ["abort", "exit"])
def test_a_manifest_naming_a_libc_function_as_a_size_cannot_call_it(model, cache, symbol):
    """Before: getattr(lib, "abort")() killed the process (SIGABRT); "exit" ended it with rc 0."""
    def point_at_libc(m):
        m["c"]["sizes"]["n_states"] = symbol
    _edit_manifest(model, point_at_libc)
    code = ("from stickslip.system import System\nimport sys\ntry:\n    System(sys.argv[1], trust=True)\n"
            "except Exception as exc:\n    print(type(exc).__name__, exc)\nprint('survived')\n")
    proc = subprocess.run([sys.executable, "-c", code, str(model)], capture_output=True, text=True, timeout=300,
                          env={**os.environ, "STICKSLIP_CACHE": str(cache)})
    assert proc.returncode == 0 and "survived" in proc.stdout, proc.stderr
    assert "FileFormatError" in proc.stdout and "c.sizes" in proc.stdout


@pytest.mark.parametrize("field, value, needle", [
    (("c", "prefix"), "", "c.prefix"),
    (("defaults", "mu0"), "0.3", "defaults.mu0"),
    (("defaults", "mu0"), None, "defaults.mu0"),
    (("states",), ["X I1;"] + [f"s{i}" for i in range(15)], "identifiers"),
    (("positive",), ["no_such_parameter"], "positive"),
    (("source_hash",), "0" * 64, "source_hash"),
    (("n_positions",), True, "n_positions"),
    (("files", "../outside"), "0" * 64, "files key"),
])
def test_every_manifest_field_is_checked_before_use(model, cache, field, value, needle):
    """Defaults, positive and source_hash were editable without any hash noticing."""
    def change(m):
        target = m
        for key in field[:-1]:
            target = target[key]
        target[field[-1]] = value
    _edit_manifest(model, change)
    with pytest.raises(FileFormatError, match=needle):
        System(model, trust=True)
    assert not list(cache.rglob("*.so"))  # nothing compiled


# ---- trust ------------------------------------------------------------------------------------
def test_an_edited_and_rehashed_c_file_is_refused_before_compiling(model, cache):
    """Before: h / 7 instead of h / 6, its hash updated in the manifest: wrong numbers, rc 0."""
    _rehashed_rk4(model)
    with pytest.raises(UntrustedError, match=f"stickslip trust {model}"):
        System.load(model)
    assert not list(cache.rglob("*.so"))
    proc = _cli("simulate", "--model", str(model), "--t-end", "1", "--json", env={"STICKSLIP_CACHE": str(cache)})
    assert proc.returncode == 2 and "stickslip trust" in proc.stderr and "Traceback" not in proc.stderr


def test_after_stickslip_trust_the_folder_loads_and_runs_its_own_code(model, cache):
    _rehashed_rk4(model)
    proc = _cli("trust", str(model), env={"STICKSLIP_CACHE": str(cache)})
    assert proc.returncode == 0 and "trusted" in proc.stdout, proc.stderr
    system = System.load(model)
    edited = simulate(system, {"V0": 0.05}, x0={"X_I1": 0.01}, t_end=1.0, record_every=100)
    genuine = simulate(System.load(), {"V0": 0.05}, x0={"X_I1": 0.01}, t_end=1.0, record_every=100)
    assert not np.allclose(edited.x[-1], genuine.x[-1])  # the edited weights ran
    assert edited.meta["manifest_hash"] == hashlib.sha256((model / "manifest.json").read_bytes()).hexdigest()
    assert edited.meta["manifest_hash"] != genuine.meta["manifest_hash"]


def test_a_trusted_folder_edited_afterwards_is_untrusted_again(model, cache):
    System.load(model, trust=True)
    (model / "equations.md").write_text("edited\n")  # any file, even one the manifest does not list
    assert not is_trusted(model)


def test_a_copy_of_the_packaged_model_is_trusted_until_it_changes(model, cache):
    assert is_trusted(packaged_folder()) and is_trusted(model)
    (model / "extra.txt").write_text("x")
    assert not is_trusted(model)


def test_trust_refuses_a_folder_that_is_not_a_consistent_model(model, cache, tmp_path):
    (model / "c" / "stickslip_model.c").write_text("int x;\n")  # hash not updated
    proc = _cli("trust", str(model), env={"STICKSLIP_CACHE": str(cache)})
    assert proc.returncode == 2 and "differ from what generated them" in proc.stderr
    proc = _cli("trust", str(tmp_path / "nowhere"), env={"STICKSLIP_CACHE": str(cache)})
    assert proc.returncode == 2 and "does not exist" in proc.stderr
    assert not (cache / "trust").exists() or not list((cache / "trust").iterdir())


def test_caches_and_model_folders_are_private_whatever_the_umask(cache):
    import sympy as sp

    from derivation.codegen import build_system

    x, y, a = sp.symbols("x y a")
    old = os.umask(0)
    try:
        system = build_system([x, y], [y, -a * x], {a: 2.0}, description="umask 0 oscillator")
    finally:
        os.umask(old)
    for folder in (cache, cache / "models", cache / "trust", system.folder):
        assert folder.stat().st_mode & 0o777 == 0o700, folder
    assert simulate(system, None, x0=[1.0, 0.0], t_end=1.0, record_every=100).x.shape == (11, 2)


# ---- derive --out never deletes what the toolkit did not write --------------------------------
def _legacy_model(folder: Path) -> None:
    """A model folder as an older stickslip wrote it (no format, no file hashes)."""
    folder.mkdir()
    (folder / "manifest.json").write_text(json.dumps({"states": ["x"], "parameters": ["a"], "functions": {},
                                                      "c": {}, "source_hash": "0" * 64}))
    (folder / "rhs.casadi").write_text("old")


@pytest.mark.parametrize("mine", ["notes.txt", "notes.md", "analysis.py"])
def test_an_old_format_model_folder_with_user_files_is_refused_and_kept(tmp_path, mine):
    """Before: .md and .py files looked generated in a legacy folder and were deleted (rc 0)."""
    out = tmp_path / "old"
    _legacy_model(out)
    (out / mine).write_text("my notes\n")
    with pytest.raises(OutputError, match=f"not a generated stickslip model.*{mine}"):
        install_folder(out, lambda tmp: (tmp / "equations.md").write_text("new"))
    assert (out / mine).read_text() == "my notes\n" and (out / "rhs.casadi").read_text() == "old"


def test_cli_derive_refuses_an_old_model_folder_and_keeps_it(tmp_path):
    out = tmp_path / "old"
    _legacy_model(out)
    (out / "notes.txt").write_text("keep\n")
    proc = _cli("derive", "--out", str(out))
    assert proc.returncode == 2 and "notes.txt" in proc.stderr
    assert (out / "notes.txt").read_text() == "keep\n"


def _model(folder: Path) -> None:
    folder.mkdir()
    (folder / "equations.md").write_text("one")
    (folder / "manifest.json").write_text(json.dumps({"format": FORMAT, "files": file_hashes(folder)}))


@pytest.mark.parametrize("change, needle", [
    (lambda f: (f / "equations.md").write_text("my edit"), "equations.md (edited)"),
    (lambda f: (f / "data").mkdir(), "data/"),
    (lambda f: (f / "link").symlink_to(f / "equations.md"), "link (symbolic link)"),
    (lambda f: (f / "equations.md").unlink(), "equations.md (missing)"),
])
def test_a_generated_folder_with_edits_or_other_entries_is_refused(tmp_path, change, needle):
    out = tmp_path / "m"
    _model(out)
    change(out)
    with pytest.raises(OutputError, match=needle.replace("(", r"\(").replace(")", r"\)")):
        check_target(out)


def test_the_replaced_folder_is_kept_when_a_file_arrives_during_the_write(tmp_path):
    out = tmp_path / "m"
    _model(out)

    def fill(tmp: Path) -> None:
        (tmp / "equations.md").write_text("two")
        (tmp / "manifest.json").write_text(json.dumps({"format": FORMAT, "files": file_hashes(tmp)}))
        (out / "late.txt").write_text("arrived meanwhile")

    with pytest.raises(OutputError, match="late.txt"):
        install_folder(out, fill)
    assert (out / "late.txt").exists() and (out / "equations.md").read_text() == "one"
