"""Issue 10, native code: sizes from the compiled code, provenance of every generated file, a
private compile cache, compiler failures that fall back, stale models in a running program."""
from __future__ import annotations

import json
import os
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

from stickslip import compiler
from stickslip.errors import CompileError, FileFormatError
from stickslip.paths import packaged_folder
from stickslip.runs import simulate
from stickslip.system import System


@pytest.fixture
def model(tmp_path) -> Path:
    """A private copy of the packaged model folder."""
    folder = tmp_path / "model"
    shutil.copytree(packaged_folder(), folder, ignore=shutil.ignore_patterns("__pycache__"))
    return folder


def _edit_manifest(folder: Path, change) -> None:
    m = json.loads((folder / "manifest.json").read_text())
    change(m)
    (folder / "manifest.json").write_text(json.dumps(m))


def test_a_manifest_with_states_removed_is_refused_before_any_call(model):
    """Item 2: the buffers would be two states short; even trusted, the compiled code's own size
    says so (issue 20: an edited manifest is untrusted anyway)."""
    def drop(m):
        m["states"] = [s for s in m["states"] if s not in ("X_II2", "dX_II2")]
        m["n_positions"] = 7
        del m["groups"], m["nonsmooth"]
    _edit_manifest(model, drop)
    with pytest.raises(FileFormatError, match="n_states = 16 but manifest.json says 14"):
        System(model, trust=True)


def test_a_manifest_with_a_parameter_removed_is_refused(model):
    def drop(m):
        gone = m["parameters"].pop()
        m["defaults"].pop(gone)
        m["from_physical_outputs"].remove(gone)
    _edit_manifest(model, drop)
    with pytest.raises(FileFormatError, match="n_parameters"):
        System(model, trust=True)


def test_an_edited_c_source_is_never_compiled(model):
    """Item 3: one changed character in the generated C is caught by its sha256."""
    src = model / "c" / "stickslip_model.c"
    text = src.read_text()
    assert "double" in text
    src.write_text(text.replace("double", "double ", 1))  # one character more
    with pytest.raises(FileFormatError, match="differ from what generated them"):
        System(model)


def test_a_c_source_outside_the_folder_is_refused(model, tmp_path):
    outside = tmp_path / "elsewhere.c"
    outside.write_text("int x;\n")

    def point_away(m):
        m["c"]["source"] = str(outside)
    _edit_manifest(model, point_away)
    with pytest.raises(FileFormatError, match="c.source .* a relative path inside the model folder"):
        System(model)


def test_trajectories_record_the_hash_of_the_code_that_ran():
    system = System.load()
    traj = simulate(system, None, t_end=1.0, record_every=100)
    assert traj.meta["native_hash"] == system.manifest["files"][system.manifest["c"]["source"]]


def test_the_compile_cache_is_private_and_foreign_entries_are_refused(tmp_path, monkeypatch):
    monkeypatch.setenv("STICKSLIP_CACHE", str(tmp_path / "cache"))
    lib = compiler.build_library(packaged_folder() / "c" / "stickslip_model.c")
    assert (lib.parent.stat().st_mode & 0o777) == 0o700 and (tmp_path / "cache").stat().st_mode & 0o077 == 0
    os.chmod(lib.parent, 0o777)  # now writable by anyone: it could hold someone else's library
    with pytest.raises(CompileError, match="writable by others"):
        compiler.build_library(packaged_folder() / "c" / "stickslip_model.c")


@pytest.mark.parametrize("cc, needle", [("false", "failed"), ("true", "empty library")])
def test_a_failing_compiler_warns_falls_back_and_leaves_no_stamped_entry(cc, needle, tmp_path, monkeypatch):
    """CC=false exits 1; CC=true exits 0 without writing a library: both warn and run in the VM."""
    monkeypatch.setenv("STICKSLIP_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("CC", cc)
    monkeypatch.setattr(compiler, "_warned", set())
    with pytest.warns(RuntimeWarning, match=needle):
        system = System(packaged_folder())
    assert not system.compiled
    assert not list((tmp_path / "cache").rglob("*.sha256"))
    vm = simulate(system, None, t_end=0.05, record_every=5)
    assert np.all(np.isfinite(vm.x))


def test_a_cc_that_does_not_exist_is_reported_and_cc_is_used(tmp_path, monkeypatch):
    monkeypatch.setenv("STICKSLIP_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("CC", "/no/such/compiler")
    monkeypatch.setattr(compiler, "_warned", set())
    with pytest.warns(RuntimeWarning, match="not an executable"):
        assert compiler.find_compiler() is not None


def test_a_cache_that_cannot_be_created_falls_back(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("STICKSLIP_CACHE", str(blocker / "cache"))
    monkeypatch.setattr(compiler, "_warned", set())
    with pytest.warns(RuntimeWarning, match="cannot use the cache folder"):
        assert compiler.compiled_library(packaged_folder() / "c" / "stickslip_model.c") is None


def test_batches_without_a_compiler_run_member_by_member(monkeypatch, tmp_path):
    """Item 7: no compiler -> the batch falls back like single runs, same numbers as the VM run."""
    monkeypatch.setenv("STICKSLIP_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(compiler, "find_compiler", lambda: None)
    monkeypatch.setattr(compiler, "_warned", set())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        system = System(packaged_folder())
        batch = simulate(system, [{"V0": 0.05}, {"V0": 0.02}], t_end=0.05, record_every=5)
    single = simulate(system, {"V0": 0.02}, t_end=0.05, record_every=5)
    assert not system.batched and len(batch) == 2
    np.testing.assert_array_equal(batch[1].x, single.x)


def test_a_reloaded_folder_with_a_new_manifest_gives_the_new_model(model):
    """Item 4: System.load is cached per folder *and* manifest content."""
    first = System.load(model)
    assert System.load(model) is first

    def change(m):
        m["defaults"]["mu0"] = 0.25
    _edit_manifest(model, change)
    second = System.load(model, trust=True)
    assert second is not first and second.defaults["mu0"] == 0.25


def test_a_malformed_manifest_is_a_clear_error(model):
    def breakit(m):
        m["c"] = "not a mapping"
    _edit_manifest(model, breakit)
    with pytest.raises(FileFormatError, match="manifest.json"):
        System(model)


def test_time_loops_refuse_buffers_the_c_code_would_overrun():
    """run_steps / run_lanes count the records a call writes and refuse, before any pointer goes
    to C, an out (or x, p, status) too small or of another shape, a negative offset and every < 1:
    a call that would write 80 doubles past a view (found in review) is a ValueError."""
    system = System.load()
    n, W = system.n_states, system.lanes
    p = system.check_parameters({"V0": 0.01})
    with pytest.raises(TypeError, match="out has shape"):
        system.run_steps(np.zeros(n), p, 1e-3, 9, 0, 1, np.empty((5, n)))
    with pytest.raises(ValueError, match="every=0"):
        system.run_steps(np.zeros(n), p, 1e-3, 9, 0, 0, np.empty((10, n)))
    with pytest.raises(TypeError, match="x has shape"):
        system.run_steps(np.zeros(n - 1), p, 1e-3, 9, 10, 1, None)
    if not system.batched:
        return
    X, P, st = np.zeros((n, W)), np.ascontiguousarray(np.repeat(p[:, None], W, axis=1)), np.zeros(W, np.int64)
    block = np.zeros((2, 5, n))
    with pytest.raises(ValueError, match="cannot take 10 records from offset 3"):
        system.run_lanes(X, P, 1e-3, 9, 0, 1, block[:1], 3, st)
    with pytest.raises(ValueError, match="offset -1"):
        system.run_lanes(X, P, 1e-3, 3, 0, 1, block, -1, st)
    with pytest.raises(TypeError, match="status has shape"):
        system.run_lanes(X, P, 1e-3, 3, 0, 1, block, 0, np.zeros(W - 1, np.int64))
    assert not block.any()  # nothing was written
    assert system.run_lanes(X, P, 1e-3, 3, 0, 1, block, 0, st) == 0 and block[:, 3].any() and not block[:, 4:].any()


@pytest.mark.parametrize("key, value", [("dense", {"jacobian": "abort", "equilibrium_jacobian": "exit"}),
                                        ("defaults", "abort")])
def test_manifest_c_names_are_the_generators(key, value):
    """The C names a manifest lists for a reader (dense Jacobians, defaults) must be the fixed ones:
    an edited name is refused by the schema before anything is used."""
    from stickslip.manifest import validate

    m = json.loads((packaged_folder() / "manifest.json").read_text())
    validate(json.loads(json.dumps(m)))  # the packaged one passes
    m["c"][key] = value
    with pytest.raises(FileFormatError, match=f"c.{key}"):
        validate(m)
