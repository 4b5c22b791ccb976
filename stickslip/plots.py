"""One function per figure kind; each returns a matplotlib Figure on an Agg canvas.

Figures are built without pyplot (``matplotlib.figure.Figure`` with ``FigureCanvasAgg``), so
they never touch the global backend or open windows, and work in worker processes, threads and
notebooks alike (display one with ``IPython.display.display(fig)``).

All quantities are dimensionless (the paper's section 3 scaling): axis labels carry the
paper's symbols with ``[-]``; time is tau and frequency is per unit tau.  Values that vary by less
than 1 % of their size (a motion near an equilibrium) are drawn as deviations from a reference the
axis label states, with a power of 1000 divided out in the label, so tick labels stay short and no
offset text is needed (:func:`_readable`).  :func:`save` writes a figure atomically (temporary
file, then rename).
"""
from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from .regimes import exponent_verdict, resolved_sign
from .support import atomic_path, make_folder
from .sync import STICK_TOL_DRY, STICK_TOL_EPS

SUBSYSTEM_COLOURS = {"I": "tab:blue", "II": "tab:orange"}
REGIME_COLOURS = {"fixed point": "#4c72b0", "periodic": "#55a868", "quasi-periodic": "#c4ad66",
                  "chaotic": "#dd8452", "hyperchaotic": "#c44e52", "divergent": "#333333",
                  "failed": "#999999", "irregular": "#dd8452", "transient": "#8172b3", "escaping": "#937860",
                  "unbounded / drifting": "#000000", "undecided": "#bbbbbb"}


# ---- names and labels ---------------------------------------------------------------------
def symbol(name: str, dimensionless: bool = True) -> str:
    """Mathtext for a state name: ``X_I1`` -> ``$X_{I1}$ [-]``, ``dphi_II`` -> ``$\\dot{\\varphi}_{II}$ [-]``."""
    dot = name.startswith("d") and name[1:2] in ("X", "Y", "p")
    base = name[1:] if dot else name
    letter, _, sub = base.partition("_")
    letter = {"phi": r"\varphi"}.get(letter, letter)
    core = rf"{letter}_{{{sub}}}" if sub else letter
    if dot:
        core = rf"\dot{{{letter}}}_{{{sub}}}" if sub else rf"\dot{{{letter}}}"
    return f"${core}$" + (" [-]" if dimensionless else "")


def subsystem(name: str) -> str:
    """``X_I1`` -> ``I``, ``phi_II`` -> ``II``, ``dX_II2`` -> ``II``."""
    sub = name.partition("_")[2]
    return re.sub(r"\d+$", "", sub)


def coordinates(names: Sequence[str]) -> dict[str, list[str]]:
    """Position names per subsystem, in order: ``{"I": [X_I1, Y_I1, phi_I, X_I2], "II": [...]}``."""
    out: dict[str, list[str]] = {}
    for n in names:
        if n.startswith("d") and n[1:] in names:
            continue
        out.setdefault(subsystem(n), []).append(n)
    return out


def _velocity(name: str) -> str:
    return "d" + name


class StickslipFigure(Figure):
    """A Figure on its own Agg canvas (no pyplot state, no GUI, safe in threads) that
    ``fig.show()`` displays in a notebook (IPython's rich display); elsewhere save it with :func:`save`."""

    def show(self, warn: bool = True) -> None:
        """Display in a Jupyter notebook; outside one, Matplotlib's own Figure.show."""
        try:
            from IPython import get_ipython  # optional: only present where a notebook can show it
            from IPython.display import display
        except ImportError:
            get_ipython = None
        if get_ipython is not None and get_ipython() is not None:
            display(self)
        else:
            super().show(warn)


DPI = 110  # of the figures and their files: text is laid out once, at the resolution it is drawn


def _new(nrows: int, ncols: int, w: float = 3.4, h: float = 2.9, **kw):
    """A :class:`StickslipFigure` on its own Agg canvas and its axes (nrows x ncols, never squeezed),
    laid out by Matplotlib's tight layout engine when it is drawn."""
    fig = StickslipFigure(figsize=(w * ncols, h * nrows), dpi=DPI, layout="tight")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    return fig, axes


def save(fig, path: str | Path, dpi: int = DPI) -> Path:
    """Write ``fig`` to ``path`` atomically (temporary file in the same folder, then rename); a
    figure without a layout engine is cropped to its contents (``bbox_inches="tight"``)."""
    path = Path(path)
    make_folder(path.parent)
    bbox = None if fig.get_layout_engine() is not None else "tight"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, bbox_inches=bbox, format=(path.suffix[1:] or "png"))
    return path


def _readable(values, label: str) -> tuple[np.ndarray, str]:
    """Values to draw and their axis label (``label`` is mathtext without units), so that tick
    labels stay short: values that vary by less than 1 % of their size are drawn as the deviation
    from a reference near their middle, rounded to the digits that matter (the reference in the
    label: ``X_I2 - 0.0519069``; not a single value); a power of 1000 that takes them into
    [0.01, 1000) is divided out (also in the label: ``(...) / 10^-6``).  Returns (drawn values, label with ``[-]``)."""
    v = np.asarray(values, float)
    fin = v[np.isfinite(v)]
    if not fin.size:
        return v, label + " [-]"
    mid, spread = 0.5 * (fin.min() + fin.max()), float(np.ptp(fin))
    ref, text = 0.0, label
    if 0 < spread < 1e-2 * abs(mid):  # one value (a point at rest) is drawn as it is
        digits = min(10, int(np.ceil(np.log10(abs(mid) / max(spread, 1e-10 * abs(mid))))) + 1)
        ref = float(f"{mid:.{digits}g}")
        text = f"{label} {'$-$' if ref > 0 else '+'} {abs(ref):.{digits}g}"
    top = float(np.max(np.abs(fin - ref)))
    e = int(3 * np.floor(np.log10(top) / 3)) if top > 0 and not 1e-2 <= top < 1e3 else 0
    if e:
        text = f"({text})\n/ $10^{{{e}}}$" if ref else f"{text} / $10^{{{e}}}$"
    return (v - ref) / 10.0 ** e, text + " [-]"


def _plain_ticks(ax, nbins: int = 4) -> None:
    """Tick labels without Matplotlib's offset or multiplier texts (the values drawn are already
    readable, :func:`_readable`), at most ``nbins`` + 1 on the x axis of a small panel."""
    ax.ticklabel_format(style="plain", useOffset=False)
    ax.xaxis.set_major_locator(MaxNLocator(nbins))


#: points closer than this (fractions of the axes in x and in y) share one label (:func:`_label_points`)
LABEL_NEAR = (0.05, 0.06)


def _label_points(ax, xy, labels: Sequence[str], near: tuple[float, float] = LABEL_NEAR, **text) -> None:
    """One annotation per group of points (data coordinates ``xy``) closer than ``near`` on the axes,
    their distinct labels joined (``"H, LPC"``), so that labels of nearby points never overprint.
    Call it once the axes' scales and limits are final; ``text``: Matplotlib text properties."""
    if not len(labels):
        return
    ax.get_xlim(), ax.get_ylim()  # brings the view limits up to date with the data drawn
    xy = np.asarray(xy, float).reshape(-1, 2)
    frac = (ax.transData + ax.transAxes.inverted()).transform(xy)  # any axis scale
    inside = np.all((frac >= 0) & (frac <= 1), axis=1)  # a point outside the axes is not labelled
    xy, frac, labels = xy[inside], frac[inside], [lab for lab, i in zip(labels, inside) if i]
    groups: list[list[int]] = []
    for i in np.argsort(frac[:, 0], kind="stable"):
        g = next((g for g in groups if np.all(np.abs(frac[g[-1]] - frac[i]) < near)), None)
        if g is None:
            groups.append([int(i)])
        else:
            g.append(int(i))
    for g in groups:
        ax.annotate(", ".join(dict.fromkeys(labels[i] for i in g)), tuple(xy[g[0]]), textcoords="offset points",
                    xytext=(3, 4), **text)


def _span(t) -> str:
    t = np.asarray(t)
    return rf"$\tau \in [{t[0]:.0f}, {t[-1]:.0f}]$" if t.size else ""


# ---- figures 2 and 5: phase trajectories --------------------------------------------------
def phase_portraits(traj, title: str | None = None, max_points: int = 40000, reference=None):
    """Phase trajectories (q, dq/dtau) of every coordinate, one row per subsystem (Figs. 2, 5).

    ``reference``: a state (e.g. the equilibrium) subtracted from every sample, so that a motion
    close to it is drawn as its deviation (axes labelled so, amplitude stated per panel)."""
    if reference is not None:
        ref = np.asarray(reference, float)
        traj = type(traj)(traj.t, traj.x - ref, traj.names, traj.meta)
    groups = coordinates(traj.names)
    ncols = max(len(v) for v in groups.values())
    fig, axes = _new(len(groups), ncols)
    step = max(1, len(traj.t) // max_points)
    for r, (sub, names) in enumerate(groups.items()):
        for c, n in enumerate(names):
            ax = axes[r, c]
            q, dq = traj[n][::step], traj[_velocity(n)][::step]
            dev = r"$\Delta$" if reference is not None else ""
            x, xlabel = _readable(q, dev + symbol(n, False))
            y, ylabel = _readable(dq, dev + symbol(_velocity(n), False))
            ax.plot(x, y, lw=0.4, color=SUBSYSTEM_COLOURS.get(sub, "k"))
            ax.plot(x[-1:], y[-1:], "o", ms=3, color="k")
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
            ax.set_title(f"subsystem {sub}" + (f": amplitude {np.ptp(q):.1e}" if reference is not None else ""),
                         fontsize=9)
            _plain_ticks(ax)
            _flat_note(ax, q, dq)
        for c in range(len(names), ncols):
            axes[r, c].axis("off")
    what = "deviation from the equilibrium" if reference is not None else "dimensionless"
    fig.suptitle((title or "Phase trajectories") + f"  ({_span(traj.t)}, {what})")
    return fig


def autoscale_comparison(traj, reference, state: str, title: str | None = None):
    """The same phase curve twice: as an autoscaled plot draws it (offset axes: a decaying
    oscillation of any size fills the panel like a closed orbit) and as the deviation from the
    ``reference`` state (the equilibrium) on axes that state the amplitude."""
    fig, axes = _new(1, 2, w=4.6, h=3.8)
    i, j = traj.names.index(state), traj.names.index(_velocity(state))
    q, dq = traj.x[:, i], traj.x[:, j]
    ax = axes[0, 0]
    ax.plot(q, dq, lw=0.4, color="tab:blue")
    ax.set_xlabel(symbol(state))
    ax.set_ylabel(symbol(_velocity(state)))
    ax.set_title("as an autoscaled plot draws it\n(note the axis offset)", fontsize=9)
    ax.xaxis.set_label_coords(0.5, -0.16)  # below matplotlib's offset text
    ax = axes[0, 1]
    dq0, q0 = dq - reference[j], q - reference[i]
    x, xlabel = _readable(np.append(q0, 0.0), r"$\Delta$" + symbol(state, False))
    y, ylabel = _readable(np.append(dq0, 0.0), r"$\Delta$" + symbol(_velocity(state), False))
    ax.plot(x[:-1], y[:-1], lw=0.4, color="tab:red")
    ax.plot(x[-1:], y[-1:], "+", ms=10, color="k")
    _plain_ticks(ax)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(f"deviation from the equilibrium (+)\namplitude {np.ptp(q0):.1e}, at the end "
                 f"{abs(q0[-1]):.1e}", fontsize=9)
    fig.suptitle((title or "Autoscaled versus honest") + f"  ({_span(traj.t)})")
    return fig


def _flat_note(ax, q, dq) -> None:
    amp = max(np.ptp(q), np.ptp(dq)) if len(q) else 0.0
    if amp < 1e-8 * max(1.0, float(np.max(np.abs(q))) if len(q) else 1.0):
        ax.text(0.5, 0.85, f"at rest (amplitude {amp:.1e})", transform=ax.transAxes,
                ha="center", fontsize=8, color="tab:red")


# ---- figures 3 and 6: Poincare maps --------------------------------------------------------
def poincare_map(points, names: Sequence[str] | None = None, title: str | None = None,
                 section_label: str = "", rest_state: np.ndarray | None = None):
    """Poincare-section points in the (q, dq/dtau) plane of every coordinate, one row per subsystem
    (Figs. 3, 6): a :class:`~stickslip.sections.Section`, or an array (rows: crossings, columns: the
    states ``names``).  With no crossings (an orbit at rest) the ``rest_state`` is one marked point."""
    if names is None:  # a Section
        points, names = points.points, points.names
    pts = np.asarray(points, float).reshape(-1, len(names))
    names = list(names)
    groups = coordinates(names)
    ncols = max(len(v) for v in groups.values())
    fig, axes = _new(len(groups), ncols)
    for r, (sub, coords) in enumerate(groups.items()):
        for c, n in enumerate(coords):
            ax = axes[r, c]
            i, j = names.index(n), names.index(_velocity(n))
            col = SUBSYSTEM_COLOURS.get(sub, "k")
            _plain_ticks(ax)
            if len(pts) and np.ptp(pts[:, j]) <= 1e-12 * (1 + np.max(np.abs(pts[:, j]))):
                # the section is on this velocity: draw the first-return map of the coordinate
                x, xlabel = _readable(pts[:, i], symbol(n, False))
                ax.plot(x[:-1], x[1:], ".", ms=3, color=col)
                ax.set_xlabel(xlabel.replace(" [-]", " at crossing $n$ [-]"))
                ax.set_ylabel(xlabel.replace(" [-]", " at crossing $n+1$ [-]"))
                ax.set_title(f"subsystem {sub}: first-return map", fontsize=9)
                continue
            drawn = pts if len(pts) else np.asarray(rest_state, float).reshape(-1, len(names)) \
                if rest_state is not None else np.empty((0, len(names)))
            x, xlabel = _readable(drawn[:, i], symbol(n, False))
            y, ylabel = _readable(drawn[:, j], symbol(_velocity(n), False))
            if len(pts):
                ax.plot(x, y, ".", ms=3, color=col)
            elif rest_state is not None:
                ax.plot(x, y, "x", ms=9, mew=2, color="tab:red")
                ax.text(0.5, 0.85, "no crossings: fixed point", transform=ax.transAxes,
                        ha="center", fontsize=8, color="tab:red")
            else:
                ax.text(0.5, 0.5, "no crossings", transform=ax.transAxes, ha="center")
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
            ax.set_title(f"subsystem {sub}", fontsize=9)
        for c in range(len(coords), ncols):
            axes[r, c].axis("off")
    extra = f"; section {section_label}" if section_label else ""
    fig.suptitle((title or "Poincaré map") + f"  ({len(pts)} crossings{extra})")
    return fig


# ---- figures 4 and 7: power spectra --------------------------------------------------------
def power_spectra(spectra: Mapping[str, object], title: str | None = None, fmax: float | None = None):
    """Power spectra (``{state: Spectrum}``, each with ``freq``, ``power``, optional ``peaks``),
    one panel per coordinate with subsystems I and II overlaid (Figs. 4, 7); the first three peaks
    of subsystem I as dotted lines, their frequencies in the legend."""
    names = list(spectra)
    groups = coordinates(names) if all(not n.startswith("d") for n in names) else {"": names}
    first = next(iter(groups.values()))
    n_panels = len(first)
    ncols = min(2, n_panels)
    nrows = int(np.ceil(n_panels / ncols))
    fig, axes = _new(nrows, ncols, w=5.2, h=3.2)
    if fmax is None:
        fmax = _auto_fmax(spectra.values())
    for c in range(n_panels):
        ax = axes.flat[c]
        top = 0.0
        for sub, coords in groups.items():
            if c >= len(coords):
                continue
            s = spectra[coords[c]]
            f, pw = np.asarray(s.freq), np.asarray(s.power)
            keep = (f > 0) & (f <= fmax)
            top = max(top, float(np.max(pw[keep])) if keep.any() else 0.0)
            style = "-" if sub in ("I", "") else "--"
            ax.semilogy(f[keep], np.maximum(pw[keep], 1e-300), style, lw=0.8,
                        color=SUBSYSTEM_COLOURS.get(sub, "k"), label=f"{symbol(coords[c], False)}")
            peaks = getattr(s, "peaks", None)
            if peaks is not None and sub in ("I", ""):
                pk = [fp for fp in (pp[0] if np.ndim(pp) else pp for pp in list(peaks)[:3])
                      if np.isfinite(fp) and 0 < fp <= fmax]
                for fp in pk:  # the frequencies in the legend: labels at the lines would overprint
                    ax.axvline(fp, color="0.6", lw=0.6, ls=":",
                               label="peaks: " + ", ".join(f"{v:.4f}" for v in pk) if fp == pk[0] else None)
        ax.set_xlabel(r"frequency $f$ [1/$\tau$]")
        ax.set_ylabel(r"PSD [$\tau$] (state$^2$ per unit $f$)")
        ax.set_xlim(0, fmax)
        if top > 0:
            ax.set_ylim(top * 1e-12, top * 10)
        ax.legend(fontsize=7, loc="upper right")
    for c in range(n_panels, nrows * ncols):
        axes.flat[c].axis("off")
    fig.suptitle(title or "Power spectra")
    return fig


def _auto_fmax(spectra) -> float:
    """1.5 x the frequency below which 99.9 % of the power lies (at least 3 x the top peak): the
    panel shows where the power is."""
    best = 0.0
    for s in spectra:
        f, pw = np.asarray(s.freq), np.asarray(s.power)
        if f.size < 2 or not np.any(pw > 0):
            continue
        c = np.cumsum(pw) / np.sum(pw)
        f99 = float(f[min(np.searchsorted(c, 0.999), f.size - 1)])
        peaks = getattr(s, "peaks", None) or []
        fp = float(peaks[0][0]) if peaks and np.ndim(peaks[0]) else 0.0
        best = max(best, 1.5 * f99, 3 * fp)
    return best if best > 0 else 1.0


# ---- sweeps ---------------------------------------------------------------------------------
def bifurcation_diagram(result, title: str | None = None, show_exponents: bool = True):
    """Section points (or maxima) against the swept parameter; follow-mode branches up and
    down in two colours; the largest and transverse exponents below when measured."""
    spec = result.spec
    has_l = show_exponents and any(p.get("lambda1") is not None or p.get("lambda_t") is not None
                                   for p in result.points)
    fig, axes = _new(2 if has_l else 1, 1, w=9, h=4.2 if has_l else 5,
                     gridspec_kw={"height_ratios": [3, 1.3]} if has_l else None, sharex=True)
    ax = axes[0, 0]
    _regime_scatter(ax, result.points, spec.param)
    what = "local maxima of" if spec.method == "maxima" else "section points of"
    ax.set_ylabel(f"{what} {symbol(spec.state)}")
    pname = symbol(spec.param) if "_" in spec.param else f"${spec.param}$ [-]"
    failed = result.failed
    for p in failed:
        ax.axvline(p["values"][spec.param], color="tab:red", lw=0.5, alpha=0.5)
    if has_l:
        ax2 = axes[1, 0]
        for key, lab, col in (("lambda1", r"$\lambda_1$", "k"), ("lambda_t", r"$\lambda_\perp$", "tab:green")):
            xs = [p["values"][spec.param] for p in result.points if p.get(key) is not None]
            ys = [p[key] for p in result.points if p.get(key) is not None]
            if xs:
                ax2.plot(xs, ys, ".-", ms=3, lw=0.6, color=col, label=lab)
        ax2.axhline(0, color="0.5", lw=0.6)
        ax2.set_ylabel("exponent [1/$\\tau$]")
        ax2.legend(fontsize=8)
        ax2.set_xlabel(pname)
    else:
        ax.set_xlabel(pname)
    span = f"$\\tau \\in [{spec.t_transient:,.0f}, {spec.t_end:,.0f}]$"
    ax.set_title(title or f"Bifurcation diagram over {pname} ({spec.mode} start; {span}; "
                 f"{len(result.points)} points{'; ' + str(len(failed)) + ' failed' if failed else ''})",
                 fontsize=10)
    return fig


def _regime_scatter(ax, points, param: str) -> None:
    """Section points of each sweep point coloured by its regime label (marker by branch; a
    point whose run was flagged by the stiffness monitor is circled in red)."""
    marks = {"fresh": "o", "up": "o", "down": "+"}
    seen: set = set()
    branches, flagged = set(), False
    for p in points:
        y = np.asarray(p.get("points", []), float).ravel()
        if not y.size:
            continue
        reg = str(p.get("regime", "?"))
        x = np.full(y.size, p["values"][param])
        ax.plot(x, y, marks.get(p.get("branch"), "o"), ms=3, mew=0.8, color=REGIME_COLOURS.get(reg, "k"),
                rasterized=True, label=None if reg in seen else reg)
        seen.add(reg)
        branches.add(p.get("branch"))
        if p.get("flagged"):
            flagged = True
            ax.plot(x[:1], y[:1], "o", mfc="none", ms=8, color="tab:red")
    notes = ["circles: up, +: down"] if {"up", "down"} <= branches else []
    notes += ["red ring: step flagged"] if flagged else []
    if seen:
        ax.legend(markerscale=1.5, fontsize=7, loc="best", title_fontsize=7,
                  title="regime" + (f" ({'; '.join(notes)})" if notes else ""))


def regime_map(result, title: str | None = None):
    """The regime and the largest Lyapunov exponent over a 2-D parameter grid."""
    spec = result.spec
    v1, v2 = np.asarray(spec.values), np.asarray(spec.values2)
    reg = result.grid("regime")
    lam = result.grid("lambda1")
    names = sorted({str(r) for r in reg.ravel() if r is not None})
    code = np.full(reg.shape, np.nan)
    for i, n in enumerate(names):
        code[reg == n] = i
    lam_t = result.grid("lambda_t")
    has_t = bool(np.isfinite(lam_t).any())
    fig, axes = _new(1, 3 if has_t else 2, w=5.5, h=4.5)
    from matplotlib.colors import ListedColormap

    cmap = ListedColormap([REGIME_COLOURS.get(n, f"C{i}") for i, n in enumerate(names)] or ["w"])
    ext = _extent(v1, v2)
    log2 = _is_log(v2)
    ax = axes[0, 0]
    ax.imshow(code.T, origin="lower", aspect="auto", extent=ext, cmap=cmap, vmin=-0.5,
              vmax=max(len(names) - 0.5, 0.5), interpolation="nearest")
    from matplotlib.patches import Patch

    ax.legend(handles=[Patch(color=cmap(i), label=n) for i, n in enumerate(names)], fontsize=7,
              loc="upper right")
    ax.set_title("regime", fontsize=10)
    ax = axes[0, 1]
    im = ax.imshow(lam.T, origin="lower", aspect="auto", extent=ext, cmap="RdBu_r",
                   vmin=-np.nanmax(np.abs(lam)) if np.isfinite(lam).any() else -1,
                   vmax=np.nanmax(np.abs(lam)) if np.isfinite(lam).any() else 1, interpolation="nearest")
    fig.colorbar(im, ax=ax, label=r"$\lambda_1$ [1/$\tau$]")
    ax.set_title(r"largest Lyapunov exponent $\lambda_1$", fontsize=10)
    if has_t:
        ax = axes[0, 2]
        vt = float(np.nanmax(np.abs(lam_t)))
        im = ax.imshow(lam_t.T, origin="lower", aspect="auto", extent=ext, cmap="RdBu_r", vmin=-vt, vmax=vt,
                       interpolation="nearest")
        fig.colorbar(im, ax=ax, label=r"$\lambda_\perp$ [1/$\tau$]")
        ax.set_title(r"largest transverse exponent $\lambda_\perp$ (> 0: synchrony unstable)", fontsize=9)
    log1 = _is_log(v1)
    for a in axes.flat:
        a.set_xlabel(f"${spec.param}$ [-]" + (" (log grid)" if log1 else ""))
        a.set_ylabel(f"${spec.param2}$ [-]" + (" (log grid)" if log2 else ""))
        for vals, is_log, axis in ((v1, log1, a.xaxis), (v2, log2, a.yaxis)):
            if is_log:  # the image is drawn on the grid index: label the ticks with the values
                idx = np.unique(np.linspace(0, len(vals) - 1, min(len(vals), 6)).round().astype(int))
                axis.set_ticks(idx)
                axis.set_ticklabels([f"{vals[i]:.3g}" for i in idx])
    fig.suptitle(title or f"Regime map over (${spec.param}$, ${spec.param2}$)")
    return fig


def _is_log(v) -> bool:
    v = np.asarray(v, float)
    return v.size > 2 and np.all(v > 0) and not np.allclose(np.diff(v), np.diff(v)[0]) and \
        np.allclose(np.diff(np.log(v)), np.log(v[1] / v[0]))


def _extent(v1, v2):
    def edges(v):
        v = np.asarray(v, float)
        if _is_log(v):
            return -0.5, len(v) - 0.5
        d = (v[1] - v[0]) / 2 if v.size > 1 else 0.5
        return v[0] - d, v[-1] + d
    a, b = edges(v1)
    c, d = edges(v2)
    return (a, b, c, d)


# ---- equilibria -----------------------------------------------------------------------------
def _max_real(ev) -> float:
    if ev is None:
        return np.nan
    ev = np.asarray(ev)
    if ev.size == 0:
        return np.nan
    if ev.dtype.kind != "c" and ev.ndim == 2 and ev.shape[-1] == 2:
        return float(np.max(ev[:, 0]))
    return float(np.max(np.real(ev)))


def _branch_columns(branch: Sequence[Mapping], param: str):
    """Columns of a continuation branch (a list of dicts): parameter values, X_I2 of the
    equilibrium, and the largest real part of the eigenvalues (all / in-phase / transverse)."""
    p = np.array([b.get(param, np.nan) for b in branch], float)
    coord, full, sym, anti = [], [], [], []
    for b in branch:
        full.append(_max_real(b.get("eigenvalues")) if b.get("eigenvalues") is not None
                    else float(b.get("max_real_part", np.nan)))
        sym.append(_max_real(b.get("in_phase_eigenvalues")))
        anti.append(_max_real(b.get("anti_phase_eigenvalues")))
        x = b.get("state") or b.get("x")
        if isinstance(x, Mapping):
            coord.append(float(x.get("X_I2", next(iter(x.values())))))
        elif x is not None:
            coord.append(float(np.asarray(x, float).ravel()[3]))
        else:
            coord.append(np.nan)
    return p, np.array(coord), np.array(full), np.array(sym), np.array(anti)


def equilibrium_stability(continuation, param: str = "V0", title: str | None = None,
                          cases: Sequence[float] = ()):
    """The equilibrium (its X_I2) along the parameter, marked stable / stable only within the
    synchronisation manifold / unstable, and the largest real part of the in-phase and the
    transverse eigenvalues (symlog axis); bifurcation points as dotted lines."""
    branch = list(getattr(continuation, "branch", continuation))
    bifs = list(getattr(continuation, "bifurcations", []) or [])
    p, coord, full, sym, anti = _branch_columns(branch, param)
    fig, axes = _new(2, 1, w=8.5, h=3.4, sharex=True)
    ax = axes[0, 0]
    ax.plot(p, coord, "-", color="0.75", lw=1, zorder=1)
    insym = np.where(np.isfinite(sym), sym, full)
    cats = [(full < 0, "stable", "tab:blue", "o"),
            ((full >= 0) & (insym < 0), "stable in-phase only (transversally unstable)", "tab:purple", "s"),
            (insym >= 0, "unstable", "tab:red", "x")]
    for mask, lab, col, mk in cats:
        if mask.any():
            ax.plot(p[mask], coord[mask], mk, ms=3.5, color=col, label=lab, zorder=2)
    ax.set_ylabel(symbol("X_I2") + " at the equilibrium")
    ax.legend(fontsize=8, loc="best")
    ax2 = axes[1, 0]
    if np.isfinite(sym).any():
        ax2.plot(p, sym, "-", color="tab:blue", label="in-phase block (x_I = x_II)")
        ax2.plot(p, anti, "--", color="tab:orange", label="transverse block (x_I = -x_II)")
    else:
        ax2.plot(p, full, "-", color="k", label="all eigenvalues")
    ax2.set_yscale("symlog", linthresh=1e-3)
    ax2.axhline(0, color="0.4", lw=0.7)
    ax2.set_ylabel(r"max Re $\lambda(J)$ [1/$\tau$]")
    ax2.legend(fontsize=8, loc="best")
    ax2.set_xlabel(f"${param}$ [-]")
    for a in (ax, ax2):
        for b in bifs:
            v = b.get(param, b.get("value"))
            if v is not None:
                a.axvline(v, color="k", lw=0.7, ls=":")
        for c in cases:
            a.axvline(c, color="tab:green", lw=1.0, alpha=0.6)
    notes = []
    for j, b in enumerate(bifs):  # numbered lines, the list in one box: no labels over each other
        v = b.get(param, b.get("value"))
        if v is None:
            continue
        ax.annotate(str(j + 1), (v, 1.0), xycoords=("data", "axes fraction"), fontsize=7, ha="center",
                    va="bottom", xytext=(0, 1 + 7 * (j % 2)), textcoords="offset points")
        notes.append(f"{j + 1}: {b.get('type', 'bifurcation')} {v:.4f}"
                     + (f" ({b['subspace']})" if b.get("subspace") else ""))
    if notes:
        ax2.text(1.01, 1.0, "\n".join(notes), transform=ax2.transAxes, fontsize=7, va="top", ha="left")
    fig.suptitle(title or f"Equilibrium and its stability along ${param}$"
                 + (" (green lines: the paper's cases)" if len(cases) else ""))
    return fig


# ---- Lyapunov ---------------------------------------------------------------------------------
def lyapunov_running(results: Mapping[str, object], title: str | None = None, n_show: int = 6,
                     offset: float = 0.0):
    """Running Lyapunov estimates against time, one panel per result (``{label: LyapunovResult}``
    with ``times``, ``running`` (times x exponents), ``exponents`` and ``stderr``), each titled
    with what the signs resolved at 4 standard errors say (:func:`stickslip.regimes.resolved_sign`,
    :func:`~stickslip.regimes.exponent_verdict`), not with a stored regime."""
    fig, axes = _new(1, len(results), w=5.2, h=3.8)
    for ax, (label, r) in zip(axes.flat, results.items()):
        t = np.asarray(r.times, float) + offset
        run = np.asarray(r.running, float).reshape(len(t), -1)
        ex = np.asarray(r.exponents, float)
        se = np.asarray(getattr(r, "stderr", np.full(ex.size, np.nan)), float).ravel()
        for i in range(min(n_show, run.shape[1])):
            ax.plot(t, run[:, i], lw=1, label=f"$\\lambda_{{{i + 1}}}$ = {ex[i]:+.2e} ± {se[i]:.1e}")
        ax.axhline(0, color="0.4", lw=0.6)
        ax.set_xlabel(r"$\tau$ [-]")
        ax.set_ylabel(r"running estimate [1/$\tau$]")
        verdict = exponent_verdict(resolved_sign(ex, se))  # the toolkit's one rule (regimes.py)
        ax.set_title(f"{label}: " + (verdict or "signs not resolved (4 standard errors)"), fontsize=10)
        lim = max(5 * np.nanmax(np.abs(ex[: min(n_show, ex.size)])), 1e-4) if ex.size else 1
        ax.set_ylim(-lim, lim)
        ax.legend(fontsize=7, loc="lower right")
    fig.suptitle(title or "Lyapunov exponents (running estimates)")
    return fig


def transverse_vs_k(ks: Sequence[float], exps: Mapping[str, Sequence[float]], title: str | None = None,
                    errors: Mapping[str, Sequence[float]] | None = None,
                    exact: Mapping[str, Sequence[float]] | None = None):
    """Largest transverse (desynchronising) exponent against the coupling k, one line per case,
    with standard errors (``errors``) and, where known, the exact value at an equilibrium
    (``exact``: the largest real part of its transverse eigenvalues) as open markers."""
    fig, axes = _new(1, 1, w=6.5, h=4.2)
    ax = axes[0, 0]
    for i, (label, ys) in enumerate(exps.items()):
        col = f"C{i}"
        err = None if errors is None else errors.get(label)
        ax.errorbar(ks, ys, yerr=err, fmt="o-", color=col, capsize=3, label=f"{label}: transverse exponent")
        if exact is not None and exact.get(label) is not None:
            ax.plot(ks, exact[label], "s", mfc="none", ms=8, color=col,
                    label=f"{label}: equilibrium, max Re of transverse eigenvalues")
    ax.set_xscale("log")
    ax.axhline(0, color="0.4", lw=0.6)
    ax.set_xlabel("coupling $k$ [-]")
    ax.set_ylabel(r"largest transverse exponent $\lambda_\perp$ [1/$\tau$]")
    ax.legend(fontsize=7)
    ax.set_title(title or r"Stability of synchronisation against the coupling ($\lambda_\perp > 0$: unstable)",
                 fontsize=10)
    return fig


def time_series(traj, states: Sequence[str], title: str | None = None):
    """Time series of some states (e.g. the synchronisation error)."""
    fig, axes = _new(len(states), 1, w=8, h=2.2, sharex=True)
    for ax, n in zip(axes[:, 0], states):
        y, ylabel = _readable(traj[n], symbol(n, False))
        ax.plot(traj.t, y, lw=0.6)
        ax.set_ylabel(ylabel)
        ax.ticklabel_format(style="plain", useOffset=False)
    axes[-1, 0].set_xlabel(r"$\tau$ [-]")
    fig.suptitle(title or "Time series")
    return fig


# ---- the eps -> 0 study ----------------------------------------------------------------------
def convergence(studies: Mapping[str, Mapping], title: str | None = None):
    """Largest exponent (with 1-sigma bars) and stick fraction of subsystem I against the
    regularisation width eps, per case (``{label: convergence_study result}``); eps = 0 (the
    event-driven dry-friction flow) is drawn at the left edge of the log axis, at a tick labelled
    "0" 1.5 decades below the smallest eps (never at a tick of a finite eps), past a dashed break."""
    fig, axes = _new(1, 2, w=4.2, h=3.2)
    ax_l, ax_s = axes[0]
    markers = {"rk4": "s", "cvodes": "o", "event-driven": "*"}
    every = [r for study in studies.values() for r in study["rows"] if "regime" in r]
    finite = [r["eps"] for r in every if r["eps"] > 0]
    lo, hi = (min(finite), max(finite)) if finite else (1e-6, 1e-4)
    zero_at = lo / 10 ** 1.5  # off the decades: never at a tick of a finite eps
    for c, (label, study) in enumerate(studies.items()):
        rows = [r for r in study["rows"] if "regime" in r]
        for r in rows:
            e = r["eps"] or zero_at
            m = markers.get(r["integrator"], "x")
            ax_l.errorbar([e], [r["largest_exponent"]], yerr=[r["stderr"] or 0.0], fmt=m, color=f"C{c}", ms=5,
                          label=label if r is rows[0] else None)
            ax_s.plot([e], [r["stick_fraction"][0]], m, color=f"C{c}", ms=5)
    decades = 10.0 ** np.arange(np.floor(np.log10(lo)), np.ceil(np.log10(hi)) + 1)
    for ax, lab in ((ax_l, r"largest exponent $\lambda_1$ [1/$\tau$]"), (ax_s, f"stick fraction, subsystem I\n(|v_rel| < {STICK_TOL_EPS:g} eps; "
                                                                   f"{STICK_TOL_DRY:.0e} at eps = 0)")):
        ax.set_xscale("log")
        ax.set_xticks([zero_at, *decades], ["0", *(f"$10^{{{int(np.log10(d))}}}$" for d in decades)])
        ax.minorticks_off()
        ax.axvline(np.sqrt(zero_at * decades[0]), color="0.5", lw=0.6, ls=(0, (2, 2)))  # the axis break
        ax.set_xlim(zero_at / 3, decades[-1] * 3)
        ax.set_xlabel(r"$\varepsilon$ [-] (0: event-driven dry friction)")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    ax_l.axhline(0, color="0.5", lw=0.6)
    ax_l.legend(fontsize=8, title="squares RK4, circles CVODES, star dry", title_fontsize=7)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig
