"""Issue 20, shared folders: ``reproduce --out`` holds a lock and never overwrites a file it did not
write (its own outputs are listed with their sha256 in .stickslip-reproduce.json)."""
from __future__ import annotations

import subprocess
import sys

import pytest

from stickslip.cli import main
from stickslip.errors import OutputError
from stickslip.paper import reproduce
from stickslip.paper.folder import LISTING, LOCK, results_folder


@pytest.mark.parametrize("name", ["report.md", "summary.json", "fig2_phase_V0-0.002.png"])
def test_a_users_file_is_refused_before_any_work(tmp_path, name, capsys):
    (tmp_path / name).write_text("my own notes\n")
    assert main(["reproduce", "--quick", "--out", str(tmp_path), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert name in err and "does not overwrite" in err and "Traceback" not in err, err
    assert (tmp_path / name).read_text() == "my own notes\n"
    assert sorted(p.name for p in tmp_path.iterdir() if not p.name.startswith(".")) == [name]


def test_its_own_outputs_may_be_replaced_and_an_edited_one_is_refused(tmp_path):
    with results_folder(tmp_path) as out:
        (out / "report.md").write_text("first run\n")
        (out / "notes.txt").write_text("not one of its names: never touched\n")
    with results_folder(tmp_path) as out:  # a re-run: its own file, unchanged
        (out / "report.md").write_text("second run\n")
    (tmp_path / "report.md").write_text("edited by the user\n")
    with pytest.raises(OutputError, match="report.md"):
        with results_folder(tmp_path):
            pass
    assert (tmp_path / "report.md").read_text() == "edited by the user\n"


def test_an_interrupted_run_lists_what_it_wrote_so_a_rerun_may_replace_it(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        with results_folder(tmp_path) as out:
            (out / "fig5_phase_V0-0.05.png").write_bytes(b"half a run")
            raise KeyboardInterrupt
    assert "fig5_phase_V0-0.05.png" in (tmp_path / LISTING).read_text()
    with results_folder(tmp_path):
        pass


def test_a_damaged_listing_lists_nothing(tmp_path):
    with results_folder(tmp_path) as out:
        (out / "summary.json").write_text("{}")
    (tmp_path / LISTING).write_text("not json")
    with pytest.raises(OutputError, match="summary.json"):
        with results_folder(tmp_path):
            pass


def test_a_second_run_into_the_same_folder_is_refused(tmp_path):
    code = ("import sys, time; from stickslip.paper.folder import results_folder\n"
            f"with results_folder({str(tmp_path)!r}):\n    print('locked', flush=True); time.sleep(30)\n")
    holder = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(OutputError, match=f"another `stickslip reproduce` is writing into .*{LOCK}"):
            reproduce(tmp_path, quick=True, quiet=True)
    finally:
        holder.kill()
        holder.wait()
    with results_folder(tmp_path):  # released with its holder
        pass
