"""The synchronisation chart as a figure: regions of steady-sliding stability per block (shaded
cells) and the Hopf and fold curves that bound them, second axis logarithmic when the chart's is.

Colours: stable in both blocks green, stable in-phase only orange, stable anti-phase only blue,
unstable in both grey; curves: in-phase solid, anti-phase dashed, plain (no symmetry) dash-dot;
Hopf black, fold red; codim-2 points marked BT, GH (Bautin), ZH (zero-Hopf), HH (double Hopf).
Built on an Agg canvas like :mod:`stickslip.plots`.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.colors import ListedColormap

from .plots import _label_points, _new

COLOURS = ["#cfe8cf", "#f7dcb4", "#c9dcf0", "#dddddd"]  # codes 0..3
LINES = {"in-phase": "-", "anti-phase": "--", None: "-."}
MARKS = {"bogdanov_takens": "BT", "bautin": "GH", "zero_hopf": "ZH", "double_hopf": "HH", "double_zero": "ZZ"}


def sync_chart_figure(chart: Mapping, title: str | None = None, cycles: Sequence[Mapping] = ()):
    """The figure of ``chart`` (``SyncChart.to_dict()`` or its JSON); returns the Figure.

    ``cycles``: optional entries ``{"branch": CycleBranch.to_dict(), "transverse":
    TransverseChart.to_dict()}`` (:func:`stickslip.cycle_chart.cycle_charts`): the branch's in-phase
    folds and Neimark-Sacker points are drawn as dotted vertical lines (they do not depend on the
    second parameter when ``in_phase_change`` is round-off), the sampled transverse crossings
    as markers (x: multiplier +1, triangle: -1, diamond: complex pair)."""
    a, b = chart["names"]
    fig, axes = _new(1, 1, w=7.0, h=4.8)
    ax = axes[0, 0]
    codes = np.ma.masked_less(np.asarray(chart["codes"], float), 0)
    ax.pcolormesh(np.asarray(chart[a]), np.asarray(chart[b]), codes, cmap=ListedColormap(COLOURS), vmin=-0.5,
                  vmax=3.5, shading="nearest")
    seen, special = set(), []
    for c in chart["curves"]:
        label = f"{c['kind']} ({c['block'] or 'whole system'})"
        ax.plot(c[a], c[b], LINES[c["block"]], color="black" if c["kind"] == "hopf" else "tab:red", lw=1.2,
                label=None if label in seen else label)
        seen.add(label)
        special += c["special"]  # a point where curves meet is listed by each of them: labelled once
    for s in special:
        ax.plot(s[a], s[b], "o", ms=3, color="tab:purple")
    for entry in cycles:
        _cycles(ax, entry, a, b)
    for code, colour in enumerate(COLOURS):
        if np.any(codes == code):
            ax.fill_between([], [], color=colour, label=chart["labels"][str(code)])
    if chart["log"]:
        ax.set_yscale("log")
    lo_a, hi_a = min(chart[a]), max(chart[a])
    lo_b, hi_b = min(chart[b]), max(chart[b])
    ax.set_xlim(lo_a, hi_a)
    ax.set_ylim(lo_b, hi_b)
    _label_points(ax, [(s[a], s[b]) for s in special], [MARKS.get(s["type"], s["type"]) for s in special],
                  fontsize=6)
    ax.set_xlabel("$V_0$ [-]" if a == "V0" else a)
    ax.set_ylabel("coupling $k$ [-]" if b == "k" else b)
    ax.legend(fontsize=6, loc="upper left", framealpha=0.85)
    ax.set_title(title or f"Stability of the equilibrium in ({a}, {b})")
    return fig


CROSSING_MARKS = {"branch_point": "x", "period_doubling": "v", "neimark_sacker": "D"}


def _cycles(ax, entry: Mapping, a: str, b: str) -> None:
    seen = {t.get_label() for t in ax.lines}
    for q in entry["branch"]["bifurcations"]:
        if q["type"] in ("fold", "neimark_sacker") and not q.get("transverse"):
            label = "synchronous cycles: LPC / NS (in-phase)"
            ax.axvline(q[a], color="tab:green", ls=":", lw=1.0, label=None if label in seen else label)
            seen.add(label)
            ax.annotate("LPC" if q["type"] == "fold" else "NS", (q[a], 1.0), xycoords=("data", "axes fraction"),
                        fontsize=6, rotation=90, va="top", ha="right")
    for q in entry["transverse"]["crossings"]:
        label = f"synchronous cycles: transverse {q['type'].replace('_', ' ')} (sampled)"
        ax.plot(q[a], q[b], CROSSING_MARKS[q["type"]], ms=3.5, color="tab:green", mfc="none",
                label=None if label in seen else label)
        seen.add(label)


__all__ = ["sync_chart_figure"]
