"""Figures: plot functions take the result objects they draw; fig.show() displays in a notebook."""
from __future__ import annotations

import IPython
import IPython.display
import pytest

from stickslip import plots
from stickslip.runs import simulate
from stickslip.sections import poincare_section
from stickslip.system import System


@pytest.fixture(scope="module")
def section():
    system = System.load()
    traj = simulate(system, {"V0": 0.002}, t_end=300.0, t_transient=100.0)
    return poincare_section(traj, "dX_I2", 0.0, direction=-1, system=system)


def test_poincare_map_takes_the_section_it_draws(section):
    fig = plots.poincare_map(section, title="from a Section")
    same = plots.poincare_map(section.points, section.names, title="from arrays")
    a, b = (sum(len(ax.lines) + len(ax.collections) for ax in f.axes) for f in (fig, same))
    assert a == b > 0


def test_fig_show_displays_in_a_notebook_and_is_matplotlibs_elsewhere(section, monkeypatch):
    shown = []
    monkeypatch.setattr(IPython, "get_ipython", lambda: object())
    monkeypatch.setattr(IPython.display, "display", lambda obj: shown.append(obj))
    fig = plots.poincare_map(section)
    fig.show()
    assert shown == [fig]
    monkeypatch.setattr(IPython, "get_ipython", lambda: None)
    with pytest.raises(AttributeError, match="pyplot"):  # no notebook, no pyplot manager: save() it instead
        fig.show()
