"""Figures of attractor continuations (:mod:`stickslip.attractor_continuation`): the basin
fractions stacked against the parameter (one colour per matched attractor, synchronous ones
hatched, the exit classes grey), and the attractors' periods and largest exponents against it.
Built on an Agg canvas like :mod:`stickslip.plots`."""
from __future__ import annotations

import numpy as np

from .plots import _new

EXIT_COLOURS = {"unbounded": "0.35", "undecided": "0.8"}


def _param_symbol(name: str) -> str:
    return {"V0": "$V_0$ [-]", "k": "$k$ [-]"}.get(name, name)


def fractions_plot(cont, ax=None):
    """Stacked basin fractions against the continued parameter (bars, one per value): a colour per
    attractor id, hatching where the attractor is synchronous, grey for "unbounded" / "undecided".
    Returns the figure."""
    if ax is None:
        fig, axes = _new(1, 1, w=6.4, h=3.8)
        ax = axes[0, 0]
    else:
        fig = ax.figure
    f = cont.fractions()
    vals = np.asarray(cont.values, float)
    width = 0.8 * (np.min(np.diff(vals)) if len(vals) > 1 else max(abs(vals[0]), 1.0) * 0.1)
    bottom = np.zeros(len(vals))
    for i in range(f.shape[1]):
        a = cont.entry(i)
        colour = EXIT_COLOURS.get(a.kind) or f"C{i % 10}"  # as in attractor_values_plot
        ax.bar(vals, f[:, i], width, bottom=bottom, color=colour, edgecolor="white", linewidth=0.3,
               hatch="//" if a.synchronous else None,
               label=f"#{i} {_short(a)}" if f[:, i].max() > 0 else None)  # seeds only (never counted): no entry
        bottom += f[:, i]
    ax.set_xlabel(_param_symbol(cont.name))
    ax.set_ylabel("basin fraction")
    ax.set_ylim(0, 1)
    ax.set_title(f"Attractors along {cont.name} ({cont.sets[0].n} starts per value; hatched: synchronous)",
                 fontsize="medium")
    shown = int(np.count_nonzero(f.max(axis=0) > 0))
    ncol = 1 + shown // 16
    ax.legend(fontsize="x-small", loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False, ncol=ncol)
    if ncol > 1:  # room for the extra legend columns beside the axes
        fig.set_size_inches(fig.get_size_inches()[0] + 1.8 * (ncol - 1), fig.get_size_inches()[1])
    return fig


def _short(a) -> str:
    if a.kind == "periodic" and a.period:
        return f"periodic T = {a.period:.4g}"
    if a.kind == "fixed point":
        return "fixed point"
    return a.kind


def attractor_values_plot(cont):
    """Periods (top) and largest exponents (bottom) of the matched attractors against the
    parameter, one colour per id as in :func:`fractions_plot`.  Returns the figure."""
    fig, axes = _new(2, 1, w=6.4, h=2.6, sharex=True)
    top, bottom = axes[0, 0], axes[1, 0]
    for i in range(cont.fractions().shape[1]):
        pts = [(v, a) for v, s, ids in zip(cont.values, cont.sets, cont.ids)
               for a, j in zip(s.attractors, ids) if j == i and a.is_attractor]
        if not pts:
            continue
        v = [p[0] for p in pts]
        per = [p[1].period if p[1].period else np.nan for p in pts]
        lam = [p[1].exponents[0] if p[1].exponents is not None else np.nan for p in pts]
        top.plot(v, per, "o-", ms=4, color=f"C{i % 10}", label=f"#{i}")
        bottom.plot(v, lam, "o-", ms=4, color=f"C{i % 10}")
    top.set_ylabel("period [-]")
    bottom.set_ylabel(r"$\lambda_1$ [1/$\tau$]")
    bottom.axhline(0.0, color="0.6", lw=0.6)
    bottom.set_xlabel(_param_symbol(cont.name))
    if top.get_legend_handles_labels()[0]:
        top.legend(fontsize="x-small", ncol=4, frameon=False)
    return fig
