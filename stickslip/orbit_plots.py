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

from .plots import _new, symbol

STYLES = {"stable": ("black", "-"), "in-phase only": ("tab:orange", "-"), "unstable": ("tab:gray", "--")}
LABELS = {"hopf": "H", "fold": "LPC", "period_doubling": "PD", "neimark_sacker": "NS", "branch_point": "BP"}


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
    fig, axes = _new(1, 1, w=7.0, h=4.2)
    ax = axes[0, 0]
    if sweep is not None:
        ax.plot(np.asarray(sweep[0]), np.asarray(sweep[1]), "o", ms=4, color="0.6", label="runs (half range)")
    seen = set()
    for b in result["branches"]:
        pts = b["points"]
        x = np.array([q[param] for q in pts])
        y = np.array([_amplitude(q, state) for q in pts])
        status = [(_eq_status if b["kind"] == "equilibrium" else _cycle_status)(q) for q in pts]
        for st, xs, ys in _runs(x, y, status):
            colour, ls = STYLES[st]
            ax.plot(xs, ys, ls, color=colour, lw=1.4, label=None if st in seen else st)
            seen.add(st)
    for bif in result["bifurcations"]:
        _mark(ax, bif, result["branches"], param, state)
    ax.set_xlabel(symbol(param) if param != "V0" else "$V_0$ [-]")
    ax.set_ylabel(f"amplitude of {symbol(state)}")
    ax.legend(fontsize=7, loc="upper center")
    ax.set_title(title or f"Equilibrium and cycle branches in {param}")
    return fig


def _mark(ax, bif: Mapping, branches: Sequence[Mapping], param: str, state: str) -> None:
    v = bif[param]
    if bif["type"] == "hopf":
        label, y = ("DH" if bif.get("criticality") == "degenerate" and bif.get("crossing", 2) > 2 else "H"), 0.0
    else:
        label = "LP" if branches[bif["branch"]]["kind"] == "equilibrium" else LABELS.get(bif["type"], bif["type"])
        y = _amplitude(bif, state)  # cycle bifurcations carry their orbit's min / max; equilibria: 0
    ax.plot([v], [y], "o", ms=4, mfc="white", mec="tab:red")
    ax.annotate(label, (v, y), textcoords="offset points", xytext=(3, 4), fontsize=7, color="tab:red")
