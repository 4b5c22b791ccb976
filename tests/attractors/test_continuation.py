"""Global continuation of attractors along a parameter (issue 23,
:func:`stickslip.attractor_continuation.continue_attractors`) on normal forms whose bifurcation
parameter is known in closed form."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
import sympy as sp

from derivation.codegen import build_system
from stickslip.attractor_continuation import continue_attractors, match
from stickslip.basins import Attractor
from stickslip.errors import OutputError, StickSlipError

OPTS = dict(n=24, budget=300.0, window=30.0, h=0.01, section=("y", 0.0, +1, "x"), tol=1e-3)


@pytest.fixture(scope="module")
def saddle_node():
    """x' = mu - x^2, y' = -y: for mu > 0 the stable x = sqrt(mu) (starts below -sqrt(mu) diverge);
    for mu < 0 every start diverges.  The attractor is born at mu = 0."""
    x, y, mu = sp.symbols("x y mu")
    return build_system([x, y], [mu - x**2, -y], {mu: 0.1}, "saddle-node")


def test_saddle_node_birth_at_zero(saddle_node):
    values = [-0.2, -0.1, 0.05, 0.1, 0.2]
    res = continue_attractors(saddle_node, None, "mu", values, starts={"x": (-2, 2), "y": (-1, 1)}, **OPTS)
    kinds = [[a.kind for a in s.attractors] for s in res.sets]
    assert kinds[:2] == [["unbounded"], ["unbounded"]], res
    fp = [s for s in res.sets[2:]]
    for v, s in zip(values[2:], fp):
        a = next(a for a in s.attractors if a.kind == "fixed point")
        assert a.place[0] == pytest.approx(math.sqrt(v), abs=1e-8)
        assert a.interval[0] <= (2 + math.sqrt(v)) / 4 <= a.interval[1]  # the basin x0 > -sqrt(mu) of [-2, 2]
    born = [(i, v) for i, v in res.births if res.entry(i).kind == "fixed point"]
    assert born == [(born[0][0], 0.05)] and not [d for d in res.deaths if res.entry(d[0]).kind == "fixed point"]
    ids = {i for s, ids in zip(res.sets[2:], res.ids[2:]) for a, i in zip(s.attractors, ids) if a.kind == "fixed point"}
    assert len(ids) == 1  # one attractor continued, not a new one at each value


def test_pitchfork_continues_both_branches():
    """x' = mu x - x^3, y' = -y: for mu < 0 one attractor x = 0; for mu > 0 two, x = +-sqrt(mu).
    Births (and the origin's death, when the distance does not match it to a branch) happen at the
    first value past mu = 0, and the two branches are continued from 0.1 to 0.3."""
    x, y, mu = sp.symbols("x y mu")
    sysm = build_system([x, y], [mu * x - x**3, -y], {mu: 0.1}, "pitchfork")
    res = continue_attractors(sysm, None, "mu", [-0.3, -0.1, 0.1, 0.3], starts={"x": (-1, 1), "y": (-1, 1)}, **OPTS)
    places = [sorted(round(float(a.place[0]), 6) for a in s.attractors if a.kind == "fixed point") for s in res.sets]
    assert places[:2] == [[0.0], [0.0]]
    assert places[2:] == [[round(-math.sqrt(0.1), 6), round(math.sqrt(0.1), 6)],
                          [round(-math.sqrt(0.3), 6), round(math.sqrt(0.3), 6)]]
    # every change at the bifurcation's side (between -0.1 and 0.1), none after: both branches continue
    assert {v for _, v in res.births} == {0.1} and {v for _, v in res.deaths} <= {0.1}
    assert len(res.ids[3]) == 2 and set(res.ids[3]) == set(res.ids[2])


def test_folder_resumes_and_refuses_foreign_folders(saddle_node, tmp_path):
    """A rerun reads the finished values (their files are not rewritten); other options or a
    folder the toolkit did not make are refused."""
    kw = dict(starts={"x": (-2, 2), "y": (-1, 1)}, **OPTS)
    first = continue_attractors(saddle_node, None, "mu", [0.1, 0.2], folder=tmp_path / "a", **kw)
    stamp = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "a").iterdir()}
    again = continue_attractors(saddle_node, None, "mu", [0.1, 0.2], folder=tmp_path / "a", **kw)
    assert {p.name: p.stat().st_mtime_ns for p in (tmp_path / "a").iterdir()} == stamp
    assert json.dumps(again.to_dict()["sets"], sort_keys=True) == json.dumps(first.to_dict()["sets"], sort_keys=True)
    with pytest.raises(OutputError, match="other options"):
        continue_attractors(saddle_node, None, "mu", [0.1, 0.3], folder=tmp_path / "a", **kw)
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "notes.txt").write_text("mine")
    with pytest.raises(OutputError, match="not empty"):
        continue_attractors(saddle_node, None, "mu", [0.1], folder=tmp_path / "b", **kw)
    assert (tmp_path / "b" / "notes.txt").read_text() == "mine"


@pytest.mark.parametrize("name, values, word", [("nu", [0.1], "nu"), ("mu", [], "at least one"),
                                                ("mu", [np.nan], "finite")])
def test_bad_parameter_or_values(saddle_node, name, values, word):
    with pytest.raises(StickSlipError, match=word):
        continue_attractors(saddle_node, None, name, values, **OPTS)


def test_an_exit_class_keeps_its_id_across_values_without_it():
    """"unbounded" at the first and third value, absent at the second: one id at both (an exit class
    is one class per kind along the whole continuation), while the fixed point keeps its own."""
    def a(kind, place=None):
        return Attractor(kind, kind, 1, 0.5, (0.1, 0.9), [0], place=None if place is None else np.array(place))

    exits: dict = {}
    ids0, nxt = match([], [a("unbounded")], [], 0, exits=exits)
    ids1, nxt = match([a("unbounded")], [a("fixed point", [1.0])], ids0, nxt, exits=exits)
    ids2, nxt = match([a("fixed point", [1.0])], [a("fixed point", [1.01]), a("unbounded")], ids1, nxt, exits=exits)
    assert ids2 == [ids1[0], ids0[0]] and ids1[0] != ids0[0] and nxt == 2
