"""The complete bifurcation diagram: equilibrium and cycle branches of
:func:`stickslip.orbits.bifurcation_branches` (amplitude of one state against the parameter).

Line styles: stable solid; stable within the synchronisation manifold but transversally unstable
(anti-phase multipliers or eigenvalues outside) solid in orange; unstable dashed.  Special points
carry the usual labels: H (Hopf), DH (degenerate Hopf, several pairs at once), LPC (fold of
cycles), LP (fold of equilibria), PD (period doubling), NS (Neimark-Sacker), BP (symmetry-breaking
branch point of cycles).  Built on an Agg canvas like :mod:`stickslip.plots`.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from matplotlib.lines import Line2D

from .plots import _label_points, _new, symbol

STYLES = {"stable": ("black", "-"), "in-phase only": ("tab:orange", "-"), "unstable": ("tab:gray", "--")}
KEY = {"stable": "stable", "in-phase only": "stable in-phase only (transversally unstable)", "unstable": "unstable"}
LABELS = {"hopf": "H", "fold": "LPC", "period_doubling": "PD", "neimark_sacker": "NS", "branch_point": "BP"}
NAMES = {"H": "Hopf", "DH": "degenerate Hopf", "LP": "fold", "LPC": "fold of cycles", "PD": "period doubling",
         "NS": "Neimark-Sacker", "BP": "branch point"}


def _eq_status(q: Mapping) -> str:
    if q["stable"]:
        return "stable"
    sym = q.get("in_phase_eigenvalues")
    if sym is not None and max(e[0] for e in sym) < 0:
        return "in-phase only"
    return "unstable"


def _cycle_status(q: Mapping) -> str:
    if q["stable"]:
        return "stable"
    ip = q.get("in_phase_multipliers")
    if ip is not None:
        mods = sorted(abs(complex(*m)) for m in ip)
        if len(mods) < 2 or mods[-2] < 1:  # all but the trivial one inside
            return "in-phase only"
    return "unstable"


def _runs(x, y, status):
    """Consecutive pieces of one status (each piece shares its end point with the next)."""
    start = 0
    for i in range(1, len(x) + 1):
        if i == len(x) or status[i] != status[start]:
            yield status[start], x[start:min(i + 1, len(x))], y[start:min(i + 1, len(y))]
            start = i


def _amplitude(q: Mapping, state: str) -> float:
    return 0.5 * (q["max"][state] - q["min"][state]) if "max" in q else 0.0


def complete_bifurcation_diagram(result: Mapping, state: str = "X_I2", sweep: tuple | None = None,
                                 title: str | None = None):
    """Amplitude (max - min) / 2 of ``state`` over each orbit (0 on equilibria) against the
    parameter, for every branch of ``result`` (:func:`stickslip.orbits.bifurcation_branches`);
    ``sweep``: optional (values, amplitudes) of a brute-force sweep, drawn as grey dots under it."""
    param = result["param"]
    fig, axes = _new(1, 1, w=7.3, h=4.2)
    ax = axes[0, 0]
    handles = []
    if sweep is not None:
        handles += ax.plot(np.asarray(sweep[0]), np.asarray(sweep[1]), "o", ms=4, color="0.6",
                           label="runs (half range)")
    seen = set()
    for b in result["branches"]:
        pts = b["points"]
        x = np.array([q[param] for q in pts])
        y = np.array([_amplitude(q, state) for q in pts])
        status = [(_eq_status if b["kind"] == "equilibrium" else _cycle_status)(q) for q in pts]
        for st, xs, ys in _runs(x, y, status):
            colour, ls = STYLES[st]
            ax.plot(xs, ys, ls, color=colour, lw=1.4)
            seen.add(st)
    marks = [_mark(bif, result["branches"], param, state) for bif in result["bifurcations"]]
    _draw_marks(ax, marks)
    # the whole key of line styles, a style that no branch has said so
    handles += [Line2D([], [], color=c, ls=ls, lw=1.4, label=KEY[st] + ("" if st in seen else " (none here)"))
                for st, (c, ls) in STYLES.items()]
    if marks:
        handles.append(Line2D([], [], ls="", marker="o", ms=4, mfc="white", mec="tab:red",
                              label="\n".join(f"{m}: {NAMES.get(m, m)}" for m in sorted({m[2] for m in marks}))))
    ax.set_xlabel(symbol(param) if param != "V0" else "$V_0$ [-]")
    ax.set_ylabel(f"amplitude of {symbol(state)}")
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.set_title(title or f"Equilibrium and cycle branches in {param}", fontsize=10)
    return fig


def _mark(bif: Mapping, branches: Sequence[Mapping], param: str, state: str) -> tuple[float, float, str]:
    """(parameter value, amplitude, label) of one special point."""
    v = bif[param]
    if bif["type"] == "hopf":
        return v, 0.0, "DH" if bif.get("criticality") == "degenerate" and bif.get("crossing", 2) > 2 else "H"
    label = "LP" if branches[bif["branch"]]["kind"] == "equilibrium" else LABELS.get(bif["type"], bif["type"])
    return v, _amplitude(bif, state), label  # cycle bifurcations carry their orbit's min / max; equilibria: 0


def _draw_marks(ax, marks: Sequence[tuple[float, float, str]]) -> None:
    """Open red circles at the special points, nearby ones sharing one label (``"H, LPC"``:
    :func:`stickslip.plots._label_points`), so that labels never overprint."""
    if not marks:
        return
    ax.plot([m[0] for m in marks], [m[1] for m in marks], "o", ls="", ms=4, mfc="white", mec="tab:red")
    _label_points(ax, [m[:2] for m in marks], [m[2] for m in marks], fontsize=7, color="tab:red",
                  bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 0.5})
