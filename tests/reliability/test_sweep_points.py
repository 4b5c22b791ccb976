"""Issue 20, sweep points: each point file carries the sha256 of its content under the spec key; an
edited point file is reported and computed again, never returned as a computed result."""
from __future__ import annotations

import numpy as np
import pytest

from stickslip.sweeps import SweepSpec, load_sweep, run_sweep
from stickslip.sweeps.store import read_point

FAST = dict(t_transient=10.0, t_end=20.0, record_every=10, budget=20.0, members=2)


def _edit(path, **arrays) -> None:
    """Rewrite a point file with some arrays changed and the rest (metadata, stored hash) kept."""
    with np.load(path, allow_pickle=False) as data:
        content = {k: np.array(data[k]) for k in data.files}
    content.update(arrays)
    with open(path, "wb") as fh:
        np.savez(fh, **content)


def test_an_edited_point_file_is_reported_and_computed_again(tmp_path):
    spec = SweepSpec(values=(0.01, 0.02), **FAST)
    first = run_sweep(spec, tmp_path / "s", workers=1, quiet=True)
    victim = sorted((tmp_path / "s" / "points").glob("*.npz"))[0]
    original = read_point(victim)["points"].copy()
    _edit(victim, points=original + 1.0)
    with pytest.warns(UserWarning, match="does not match its hash"):
        again = run_sweep(spec, tmp_path / "s", workers=1, quiet=True)
    assert again.computed == 1 and again.complete and not again.failed
    assert np.array_equal(read_point(victim)["points"], original)
    assert [p["id"] for p in again.points] == [p["id"] for p in first.points]


def test_an_edited_metadata_entry_is_refused_too(tmp_path):
    spec = SweepSpec(values=(0.01,), **FAST)
    run_sweep(spec, tmp_path / "s", workers=1, quiet=True)
    victim = next((tmp_path / "s" / "points").glob("*.npz"))
    with np.load(victim, allow_pickle=False) as data:
        text = str(data["meta"])
    _edit(victim, meta=np.array(text.replace('"error": null', '"error": "made up"')))
    with pytest.warns(UserWarning, match="does not match its hash"):
        loaded = load_sweep(tmp_path / "s")
    assert loaded.missing and not loaded.points
