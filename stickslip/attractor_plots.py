"""Figures of attractor continuations (:mod:`stickslip.attractor_continuation`): the basin
fractions stacked against the parameter (a colour family per kind, a shade per matched attractor,
synchronous ones hatched, the exit classes grey), and the attractors' periods and largest exponents against it.
Built on an Agg canvas like :mod:`stickslip.plots`."""
from __future__ import annotations

import numpy as np
from matplotlib import colormaps

from .plots import _new

EXIT_COLOURS = {"unbounded": "0.3", "undecided": "0.82"}
#: one colour family per kind of attractor; the ids of one kind take its shades in turn
KIND_MAPS = {"fixed point": "Greens", "periodic": "Blues", "quasi-periodic": "YlOrBr", "chaotic": "Purples",
             "hyperchaotic": "Reds"}
SHADES = (0.75, 0.5, 0.9, 0.62, 0.38)


def _param_symbol(name: str) -> str:
    return {"V0": "$V_0$ [-]", "k": "$k$ [-]"}.get(name, name)


def _colours(cont) -> dict:
    """A colour per attractor id of ``cont``: its kind's family (:data:`KIND_MAPS`), a shade per id
    in order of appearance; the exit classes grey."""
    out, seen = {}, {}
    for i in range(cont.fractions().shape[1]):
        a = cont.entry(i)
        if a.kind in EXIT_COLOURS or a.kind not in KIND_MAPS:
            out[i] = EXIT_COLOURS.get(a.kind, "0.6")
            continue
        k = seen.setdefault(a.kind, 0)
        seen[a.kind] += 1
        out[i] = colormaps[KIND_MAPS[a.kind]](SHADES[k % len(SHADES)])
    return out


def _legend_entries(cont, f: np.ndarray) -> dict:
    """The id that carries each legend entry: one per kind ("hyperchaotic, 23 sets"), and each
    periodic orbit by its period when there are at most six."""
    by_kind: dict = {}
    for i in range(f.shape[1]):
        if f[:, i].max() > 0:  # seeds only (never counted): no entry
            by_kind.setdefault(cont.entry(i).kind, []).append(i)
    entries = {}
    for kind, idx in by_kind.items():
        if kind == "periodic" and len(idx) <= 6:
            entries.update({i: _short(cont.entry(i)) for i in idx})
        else:
            entries[idx[0]] = kind if len(idx) == 1 else f"{kind} ({len(idx)} sets)"
    return entries


def fractions_plot(cont, ax=None):
    """Stacked basin fractions against the continued parameter (bars, one per value): a colour
    family per kind and a shade per matched attractor (:func:`_colours`), hatching where the
    attractor is synchronous, grey for "unbounded" / "undecided".  Returns the figure."""
    if ax is None:
        fig, axes = _new(1, 1, w=6.4, h=3.8)
        ax = axes[0, 0]
    else:
        fig = ax.figure
    f = cont.fractions()
    vals = np.asarray(cont.values, float)
    width = 0.8 * (np.min(np.diff(vals)) if len(vals) > 1 else max(abs(vals[0]), 1.0) * 0.1)
    bottom, colour, entries = np.zeros(len(vals)), _colours(cont), _legend_entries(cont, f)
    for i in range(f.shape[1]):
        ax.bar(vals, f[:, i], width, bottom=bottom, color=colour[i], edgecolor="white", linewidth=0.3,
               hatch="//" if cont.entry(i).synchronous else None, label=entries.get(i))
        bottom += f[:, i]
    ax.set_xlabel(_param_symbol(cont.name))
    ax.set_ylabel("basin fraction")
    ax.set_ylim(0, 1)
    ax.set_title(f"Attractors along {cont.name} ({cont.sets[0].n} starts per value; hatched: synchronous)",
                 fontsize="medium")
    ax.legend(fontsize="x-small", loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
    return fig


def _short(a) -> str:
    if a.kind == "periodic" and a.period:
        return f"periodic T = {a.period:.4g}"
    if a.kind == "fixed point":
        return "fixed point"
    return a.kind


def attractor_values_plot(cont):
    """Periods (top) and largest exponents (bottom) of the matched attractors against the
    parameter, coloured as in :func:`fractions_plot`.  Returns the figure."""
    fig, axes = _new(2, 1, w=6.4, h=2.6, sharex=True)
    top, bottom, colour = axes[0, 0], axes[1, 0], _colours(cont)
    for i in range(cont.fractions().shape[1]):
        pts = [(v, a) for v, s, ids in zip(cont.values, cont.sets, cont.ids)
               for a, j in zip(s.attractors, ids) if j == i and a.is_attractor]
        if not pts:
            continue
        v = [p[0] for p in pts]
        per = [p[1].period if p[1].period else np.nan for p in pts]
        lam = [p[1].exponents[0] if p[1].exponents is not None else np.nan for p in pts]
        top.plot(v, per, "o-", ms=4, color=colour[i], label=f"#{i}")
        bottom.plot(v, lam, "o-", ms=4, color=colour[i])
    top.set_ylabel("period [-]")
    bottom.set_ylabel(r"$\lambda_1$ [1/$\tau$]")
    bottom.axhline(0.0, color="0.6", lw=0.6)
    bottom.set_xlabel(_param_symbol(cont.name))
    if top.get_legend_handles_labels()[0]:
        top.legend(fontsize="x-small", ncol=4, frameon=False)
    return fig
