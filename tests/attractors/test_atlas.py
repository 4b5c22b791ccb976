"""The attractor atlas over a two-parameter grid (issue 23, :func:`stickslip.sweeps.atlas.attractor_atlas`):
rows computed on a process pool agree with the closed form and resume without recomputing."""
from __future__ import annotations

import math

import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.errors import ParameterError
from stickslip.sweeps.atlas import attractor_atlas

OPTS = dict(n=12, budget=300.0, window=30.0, h=0.01, section=("y", 0.0, +1, "x"), tol=1e-3,
            starts={"x": (-2, 2), "y": (-1, 1)})


@pytest.fixture(scope="module")
def saddle_node():
    """x' = mu - a x^2, y' = -y: the stable equilibrium x = sqrt(mu / a) for mu > 0, none for mu < 0."""
    x, y, mu, a = sp.symbols("x y mu a")
    return build_system([x, y], [mu - a * x**2, -y], {mu: 0.1, a: 1.0}, "scaled saddle-node")


def test_rows_on_a_pool_match_the_closed_form_and_resume(saddle_node, tmp_path):
    rows = attractor_atlas(saddle_node, None, "mu", [-0.1, 0.1], "a", [1.0, 4.0], tmp_path / "atlas", workers=2,
                           **OPTS)
    for a, row in zip((1.0, 4.0), rows):
        assert [x.kind for x in row.sets[0].attractors] == ["unbounded"]
        fp = next(x for x in row.sets[1].attractors if x.kind == "fixed point")
        assert fp.place[0] == pytest.approx(math.sqrt(0.1 / a), abs=1e-8)
    files = sorted((tmp_path / "atlas").rglob("value_*.json"))
    assert len(files) == 4
    stamp = [f.stat().st_mtime_ns for f in files]
    attractor_atlas(saddle_node, None, "mu", [-0.1, 0.1], "a", [1.0, 4.0], tmp_path / "atlas", workers=1, **OPTS)
    assert [f.stat().st_mtime_ns for f in files] == stamp


@pytest.mark.parametrize("kw, word", [(dict(workers=0), "workers"), (dict(scheduler="garbage"), "scheduler")])
def test_bad_run_options_fail_before_any_work(saddle_node, tmp_path, kw, word):
    with pytest.raises(ParameterError, match=word):
        attractor_atlas(saddle_node, None, "mu", [0.1], "a", [1.0], tmp_path / "x", **kw, **OPTS)
    assert not (tmp_path / "x").exists()
