"""derivation.output: a model folder is written only over a generated model, and atomically."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from derivation.output import FORMAT, check_target, file_hashes, install_folder
from stickslip.errors import OutputError


def _model(folder: Path, text: str = "one") -> None:
    """A minimal generated-model folder: one file and a manifest listing it."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "equations.md").write_text(text)
    manifest = {"format": FORMAT, "files": file_hashes(folder)}
    (folder / "manifest.json").write_text(json.dumps(manifest))


def _fill(text: str):
    def fill(tmp: Path) -> None:
        (tmp / "equations.md").write_text(text)
        (tmp / "manifest.json").write_text(json.dumps({"format": FORMAT, "files": file_hashes(tmp)}))
    return fill


def _derive(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "stickslip.cli", "derive", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def test_cli_refuses_a_folder_with_user_files_and_keeps_them(tmp_path):
    proj = tmp_path / "proj"
    proj.mkdir()
    (proj / "notes.txt").write_text("x\n")
    proc = _derive(["--out", "proj"], tmp_path)
    assert proc.returncode == 2 and str(proj) in proc.stderr and "not a generated stickslip model" in proc.stderr
    assert (proj / "notes.txt").read_text() == "x\n" and sorted(p.name for p in proj.iterdir()) == ["notes.txt"]


def test_cli_refuses_the_working_directory(tmp_path):
    (tmp_path / "mine.txt").write_text("keep")
    proc = _derive(["--out", "."], tmp_path)
    assert proc.returncode == 2 and "current working directory" in proc.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["mine.txt"]


def test_the_working_directory_is_refused_even_when_it_is_a_model(tmp_path, monkeypatch):
    _model(tmp_path / "m")
    monkeypatch.chdir(tmp_path / "m")
    with pytest.raises(OutputError, match="current working directory"):
        check_target(Path("."))
    with pytest.raises(OutputError, match="current working directory"):
        check_target(tmp_path)  # a folder above the working directory


def test_a_file_and_a_symlink_are_refused(tmp_path):
    f = tmp_path / "model"
    f.write_text("data")
    with pytest.raises(OutputError, match=f"{f} is a file"):
        install_folder(f, _fill("new"))
    assert f.read_text() == "data"
    _model(tmp_path / "real")
    (tmp_path / "link").symlink_to(tmp_path / "real")
    with pytest.raises(OutputError, match="symbolic link"):
        check_target(tmp_path / "link")


def test_a_model_with_a_foreign_file_is_refused(tmp_path):
    _model(tmp_path / "m")
    (tmp_path / "m" / "notes.txt").write_text("mine")
    with pytest.raises(OutputError, match="notes.txt"):
        install_folder(tmp_path / "m", _fill("new"))
    assert (tmp_path / "m" / "equations.md").read_text() == "one"


def test_a_folder_with_a_foreign_manifest_is_refused(tmp_path):
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "manifest.json").write_text(json.dumps({"name": "some other tool"}))
    with pytest.raises(OutputError, match="not a generated stickslip model"):
        check_target(tmp_path / "m")


@pytest.mark.parametrize("exists", ["missing", "empty", "model"])
def test_new_empty_and_model_folders_are_replaced_leaving_nothing_beside(tmp_path, exists):
    out = tmp_path / "m"
    if exists == "empty":
        out.mkdir()
    elif exists == "model":
        _model(out)
    assert install_folder(out, _fill("two")) == out
    assert (out / "equations.md").read_text() == "two"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m"]  # no .new-/.old- folders left


def test_a_failed_write_leaves_the_old_model_in_place(tmp_path):
    out = tmp_path / "m"
    _model(out)

    def broken(tmp: Path) -> None:
        (tmp / "equations.md").write_text("half")
        raise RuntimeError("interrupted")

    with pytest.raises(RuntimeError, match="interrupted"):
        install_folder(out, broken)
    assert (out / "equations.md").read_text() == "one"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m"]
