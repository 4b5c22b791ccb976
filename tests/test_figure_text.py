"""Every figure is readable with its defaults: no two visible texts (tick labels, offset texts,
axis labels, titles, legends, annotations) overlap, and none leaves the canvas.

Each public plot function of stickslip.plots, orbit_plots, attractor_plots and chart_plots, and
every figure ``reproduce`` draws (stickslip/paper: the case figures, the complete diagram, the
equilibria, Lyapunov, transverse, convergence and chart figures), is rendered on small inputs built
here (a 200-tau run 1e-6 from the stable equilibrium at V0 = 0.05, a 200-tau window of the
stick-slip oscillation at V0 = 0.002, synthetic results with the shapes the analyses return).  The check is independent of the plotting code: it draws the
figure (``fig.canvas.draw()``) and compares the window extents Matplotlib's renderer reports
for every visible text pairwise, and against the figure's own extent.
"""
from __future__ import annotations

import inspect
import itertools

import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.text import Annotation, Text

from stickslip import attractor_plots, chart_plots, orbit_plots, plots
from stickslip.basins import Attractor, AttractorSet
from stickslip.attractor_continuation import AttractorContinuation
from stickslip.equilibria import continuation, fixed_points
from stickslip.lyapunov import LyapunovResult
from stickslip.params import Parameters
from stickslip.runs import simulate
from stickslip.sections import poincare_section
from stickslip.spectra import power_spectrum
from stickslip.sweeps.spec import SweepSpec
from stickslip.sweeps.store import SweepResult
from stickslip.system import System

NOT_FIGURES = {"symbol", "subsystem", "coordinates", "save"}  # the public helpers of plots.py


# ---- the check --------------------------------------------------------------------------------
def _drawn_texts(fig: Figure) -> list[Text]:
    """Every visible, non-empty text the renderer draws: tick labels only of the ticks drawn, no
    axis texts of an axes turned off (``ax.axis("off")``), annotations only where Matplotlib draws
    them (their point inside the axes, unless unclipped)."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    skip, drawn = set(), []
    for ax in fig.axes:
        for axis in ax._axis_map.values():
            skip.update(id(t) for t in axis.findobj(Text))  # tick labels, axis label, offset text
            if not ax.axison:
                continue
            for t in axis._update_ticks():
                drawn += [lab for lab in (t.label1, t.label2) if lab.get_visible()]
            drawn += [t for t in (axis.label, axis.offsetText) if t.get_visible()]
    others = [t for t in fig.findobj(Text) if id(t) not in skip and t.get_visible()
              and (not isinstance(t, Annotation) or t._check_xy(r))]
    return [t for t in drawn + others if t.get_text().strip()]


def text_problems(fig: Figure, tol: float = 0.5) -> list[str]:
    """Texts leaving the canvas and pairs of texts whose boxes overlap by more than ``tol`` px."""
    texts = _drawn_texts(fig)
    r = fig.canvas.get_renderer()
    boxes = [(t, t.get_window_extent(r)) for t in texts]
    W, H = fig.bbox.width, fig.bbox.height
    out = [f"outside the {W:.0f}x{H:.0f} canvas: {t.get_text()!r} at {b.bounds}" for t, b in boxes
           if b.x0 < -tol or b.y0 < -tol or b.x1 > W + tol or b.y1 > H + tol]
    for (s, a), (t, b) in itertools.combinations(boxes, 2):
        dx = min(a.x1, b.x1) - max(a.x0, b.x0)
        dy = min(a.y1, b.y1) - max(a.y0, b.y0)
        if dx > tol and dy > tol:
            out.append(f"overlap: {s.get_text()!r} and {t.get_text()!r}")
    return out


def test_the_check_finds_overlap_and_clipping():
    """The check itself: two texts at one place and a text past the edge are reported."""
    fig, axes = plots._new(1, 1)
    ax = axes[0, 0]
    ax.text(0.5, 0.5, "one text", transform=ax.transAxes)
    ax.text(0.5, 0.5, "another text", transform=ax.transAxes)
    fig.text(0.99, 0.5, "leaves the canvas")
    problems = text_problems(fig)
    assert any("overlap: 'one text' and 'another text'" in p for p in problems)
    assert any("outside" in p and "leaves the canvas" in p for p in problems)
    fig, axes = plots._new(1, 2)
    axes[0, 0].set_xticks(range(20), [f"label {i}" for i in range(20)])  # tick labels running together
    axes[0, 1].set_xlabel("not drawn: the axes is off")
    axes[0, 1].set_title("drawn")
    axes[0, 1].axis("off")
    problems = text_problems(fig)
    assert "overlap: 'label 0' and 'label 1'" in problems
    assert not any("not drawn" in p for p in problems)


# ---- inputs -------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def system() -> System:
    return System.load()


@pytest.fixture(scope="module")
def near_rest(system):
    """A short run 1e-6 from the stable equilibrium at V0 = 0.05 (tick labels of the absolute
    values would run together) and that equilibrium."""
    eq = fixed_points(system, {"V0": 0.05})[0].x
    x0 = eq + 1e-6 * (np.arange(eq.size) == system.index("X_I2"))
    return simulate(system, {"V0": 0.05}, t_end=200.0, x0=x0, quiet=True), eq


@pytest.fixture(scope="module")
def cycling(system):
    """A short run of the stick-slip oscillation at V0 = 0.002."""
    return simulate(system, {"V0": 0.002}, t_end=400.0, t_transient=200.0, quiet=True)


def _lyapunov(exponents, stderr, regime="quasi-periodic", n=50):
    t = np.linspace(1, 100, n)
    ex = np.asarray(exponents, float)
    running = ex[None, :] + 0.05 * ex[None, :] / np.sqrt(t)[:, None]
    return LyapunovResult(exponents=ex, times=t, running=running, stderr=np.asarray(stderr, float),
                          kaplan_yorke=np.nan, regime=regime)


def _diagram() -> dict:
    """A diagram with the shape of orbits.bifurcation_branches: an equilibrium branch losing
    stability at a degenerate Hopf point, a cycle branch with a fold and a Neimark-Sacker point
    close together (their labels must not overprint), stable, in-phase-only and unstable parts."""
    eq = [{"V0": v, "stable": v > 0.035, "in_phase_eigenvalues": [[0.035 - v, 0.3]]}
          for v in np.linspace(0.001, 0.08, 30)]
    cyc = []
    for v in np.linspace(0.03, 0.075, 20):
        a = 0.2 * np.sqrt(0.075 - v) + 0.01
        cyc.append({"V0": v, "stable": v < 0.05, "max": {"X_I2": a}, "min": {"X_I2": -a},
                    "in_phase_multipliers": [[1.0, 0.0], [0.5 if v < 0.06 else 1.5, 0.0]]})
    fold = {"type": "fold", "V0": 0.05, "branch": 1, "max": {"X_I2": 0.04}, "min": {"X_I2": -0.04}}
    ns = dict(fold, type="neimark_sacker", V0=0.0502)
    return {"param": "V0", "branches": [{"kind": "equilibrium", "points": eq}, {"kind": "cycle", "points": cyc}],
            "bifurcations": [{"type": "hopf", "V0": 0.035, "branch": 0, "criticality": "degenerate", "crossing": 8},
                             {"type": "hopf", "V0": 0.0699, "branch": 0}, fold, ns]}


def _study(lam: float) -> dict:
    rows = [{"eps": e, "integrator": i, "largest_exponent": lam + 1e-4 * j, "stderr": 1e-4, "regime": "chaotic",
             "stick_fraction": [0.3 + 0.01 * j, 0.3]}
            for j, (e, i) in enumerate([(1e-4, "rk4"), (1e-4, "cvodes"), (1e-5, "cvodes"), (1e-6, "cvodes"),
                                        (0.0, "event-driven")])]
    return {"rows": rows}


def _sweep(kind="bifurcation") -> SweepResult:
    values = tuple(np.round(np.linspace(0.02, 0.06, 9), 4))
    values2 = (0.05, 0.1, 0.2) if kind == "map" else ()
    spec = SweepSpec(values=values, kind=kind, param2="k" if kind == "map" else None, values2=values2,
                     t_transient=100.0, t_end=200.0)
    rng = np.random.default_rng(1)
    points = []
    for i, v in enumerate(values):
        for j, v2 in enumerate(values2 or (None,)):
            reg = "fixed point" if v < 0.035 else "periodic" if v < 0.05 else "chaotic"
            n = {"fixed point": 0, "periodic": 1}.get(reg, 40)
            pts = list(0.05 + 0.01 * rng.standard_normal(n)) if n else [0.01]
            vals = {"V0": v, **({"k": v2} if v2 is not None else {})}
            points.append({"index": i * max(len(values2), 1) + j, "values": vals, "branch": "fresh", "points": pts,
                           "regime": reg,
                           "lambda1": {"fixed point": -0.01, "periodic": 0.0, "chaotic": 0.02}[reg],
                           "lambda_t": -0.005, "error": None})
    return SweepResult(spec=spec, points=points, missing=[])


def _continuation_of_attractors() -> AttractorContinuation:
    def att(kind, frac, period=None, sync=None, lam=-0.01):
        return Attractor(kind=kind, label=kind, count=int(100 * frac), fraction=frac,
                         interval=(frac - 0.05, frac + 0.05), members=[], synchronous=sync, period=period,
                         exponents=np.array([lam]))
    sets, ids = [], []
    for v in (0.03, 0.04, 0.05):
        a = [att("fixed point", 0.6, sync=True), att("periodic", 0.3, period=21.3, lam=0.0), att("undecided", 0.1)]
        sets.append(AttractorSet(attractors=a, n=100, n_seeds=0, sampler="box", budget=1e3, span=1e3, stopped="",
                                 cpu=1.0))
        ids.append([0, 1, 2])
    return AttractorContinuation(name="V0", values=[0.03, 0.04, 0.05], sets=sets, ids=ids, births=[], deaths=[],
                                 cpu=3.0)


def _chart() -> dict:
    V0 = np.linspace(0.01, 0.06, 6)
    k = np.geomspace(0.01, 1.0, 5)
    codes = np.where(V0[None, :] > 0.035, 0, 3) * np.ones((5, 1))
    hh = [{"type": "double_hopf", "V0": v, "k": 0.1} for v in (0.0005, 0.035, 0.0351, 0.05)]  # one outside
    curve = {"kind": "hopf", "block": "in-phase", "V0": [0.035] * 5, "k": list(k), "special": hh[1:2]}
    anti = {"kind": "hopf", "block": "anti-phase", "V0": list(V0[:5]), "k": [0.1] * 5,  # where curves meet both list it
            "special": hh + [{"type": "bautin", "V0": 0.0352, "k": 0.105}]}
    return {"names": ["V0", "k"], "V0": list(V0), "k": list(k), "log": True, "codes": codes.tolist(),
            "labels": {"0": "stable in both blocks", "1": "stable in-phase only", "2": "stable anti-phase only",
                       "3": "unstable in both"}, "curves": [curve, anti]}


# ---- every public plot function -------------------------------------------------------------------
def _public(module) -> set[str]:
    return {n for n, f in vars(module).items() if inspect.isfunction(f) and f.__module__ == module.__name__
            and not n.startswith("_") and n not in NOT_FIGURES}


@pytest.fixture(scope="module")
def figures(system, near_rest, cycling) -> dict:
    """Every public plot function with its defaults (only the inputs it draws given)."""
    traj, eq = near_rest
    sec = poincare_section(cycling, "dX_I2", 0.0, direction=-1, system=system)
    spectra = {n: power_spectrum(cycling, n) for n in system.state_names[:system.n_positions]}
    cont = continuation(system, Parameters.defaults(system, k=0.1), "V0", start=0.01, stop=0.06, n=11)
    att = _continuation_of_attractors()
    return {
        "plots.phase_portraits": lambda: plots.phase_portraits(traj),
        "plots.phase_portraits (reference)": lambda: plots.phase_portraits(traj, reference=eq),
        "plots.autoscale_comparison": lambda: plots.autoscale_comparison(traj, eq, "X_I2"),
        "plots.poincare_map": lambda: plots.poincare_map(sec),
        "plots.poincare_map (near rest)": lambda: plots.poincare_map(
            poincare_section(traj, "dX_I2", 0.0, direction=-1, system=system)),
        "plots.power_spectra": lambda: plots.power_spectra(spectra),
        "plots.bifurcation_diagram": lambda: plots.bifurcation_diagram(_sweep()),
        "plots.regime_map": lambda: plots.regime_map(_sweep("map")),
        "plots.equilibrium_stability": lambda: plots.equilibrium_stability(cont),
        "plots.lyapunov_running": lambda: plots.lyapunov_running(
            {"a": _lyapunov([0.02, 0.01, 0.005, 0.001], [0.03] * 4),
             "b": _lyapunov([0.05, 0.0, -0.01, -0.3], [1e-5] * 4)}),
        "plots.transverse_vs_k": lambda: plots.transverse_vs_k([0.01, 0.1, 1.0], {"a": [0.01, -0.02, -0.1]},
                                                              exact={"a": [0.011, -0.021, -0.09]}),
        "plots.time_series": lambda: plots.time_series(traj, ["X_I2", "phi_I"]),
        "plots.convergence": lambda: plots.convergence({"$V_0$ = 0.002": _study(-0.002), "$V_0$ = 0.05": _study(0.01)}),
        "orbit_plots.complete_bifurcation_diagram": lambda: orbit_plots.complete_bifurcation_diagram(_diagram()),
        "attractor_plots.fractions_plot": lambda: attractor_plots.fractions_plot(att),
        "attractor_plots.attractor_values_plot": lambda: attractor_plots.attractor_values_plot(att),
        "chart_plots.sync_chart_figure": lambda: chart_plots.sync_chart_figure(_chart()),
    }


def test_every_public_plot_function_is_rendered_here(figures):
    """A new plot function must be added to the ``figures`` fixture (and so to the check)."""
    public = {f"{m.__name__.rpartition('.')[2]}.{n}" for m in (plots, orbit_plots, attractor_plots, chart_plots)
              for n in _public(m)}
    covered = {k.partition(" ")[0] for k in figures}
    assert public == covered


@pytest.mark.parametrize("name", [
    "plots.phase_portraits", "plots.phase_portraits (reference)", "plots.autoscale_comparison", "plots.poincare_map",
    "plots.poincare_map (near rest)", "plots.power_spectra", "plots.bifurcation_diagram", "plots.regime_map",
    "plots.equilibrium_stability", "plots.lyapunov_running", "plots.transverse_vs_k", "plots.time_series",
    "plots.convergence", "orbit_plots.complete_bifurcation_diagram", "attractor_plots.fractions_plot",
    "attractor_plots.attractor_values_plot", "chart_plots.sync_chart_figure"])
def test_default_figure_has_no_overlapping_or_clipped_text(figures, name):
    assert text_problems(figures[name]()) == []


def test_lyapunov_titles_say_what_the_signs_resolve_to():
    """Four positive running estimates within their errors of zero are not titled with the
    stored regime ("quasi-periodic") but with regimes.exponent_verdict of the resolved signs."""
    fig = plots.lyapunov_running({"a": _lyapunov([0.02, 0.01, 0.005, 0.001], [0.03] * 4),
                                  "b": _lyapunov([0.05, 0.0, -0.01, -0.3], [1e-5] * 4)})
    titles = [ax.get_title() for ax in fig.axes]
    assert titles == ["a: signs not resolved (4 standard errors)", "b: chaotic"]


def test_readable_values_keep_the_reference_and_the_scale_in_the_label():
    """Values 0.0519068 +- 1e-7 become deviations in units of 1e-9 from a reference the label
    states; the drawn values times the scale plus the reference give the data back."""
    v = 0.0519068 + 1e-7 * np.sin(np.linspace(0, 6, 50))
    drawn, label = plots._readable(v, "$X$")
    ref = float(label.split("$-$ ")[1].split(")")[0])
    assert "/ $10^{-9}$" in label and abs(ref - 0.0519068) < 1e-7
    assert np.allclose(drawn * 1e-9 + ref, v, rtol=0, atol=1e-15)
    assert np.max(np.abs(drawn)) < 1e3
    plain, same = plots._readable([0.1, 0.5, -0.3], "$X$")
    assert same == "$X$ [-]" and np.array_equal(plain, [0.1, 0.5, -0.3])


# ---- the figures reproduce draws ------------------------------------------------------------------
def _png_width(path) -> int:
    with open(path, "rb") as f:
        return int.from_bytes(f.read(24)[16:20], "big")  # IHDR width (PNG specification)


@pytest.fixture(scope="module")
def reproduce_figures(system, near_rest, cycling, tmp_path_factory) -> dict:
    """Every figure of ``reproduce`` (file name -> Figure), drawn by the functions reproduce calls,
    on the short runs and synthetic results of the shapes the tasks return."""
    from stickslip.paper import objects, run, tasks
    from stickslip.paper.settings import QUICK
    from stickslip.regimes import amplitude

    out = tmp_path_factory.mktemp("reproduce")
    drawn, save = {}, plots.save

    def keep(fig, path, **kw):
        drawn[path.name] = fig
        return save(fig, path, **kw)

    plots.save = keep
    try:
        st = QUICK
        for index, (V0, traj, ref) in enumerate(((0.002, cycling, None), (0.05, *near_rest))):
            sec = poincare_section(traj, "dX_I2", 0.0, direction=-1, system=system)
            spectra = {n: power_spectrum(traj, n) for n in system.state_names[:system.n_positions]}
            amp = amplitude(traj.x, system.n_positions)
            tasks._draw_case(index, V0, st.k, traj, sec, spectra, ref is not None, amp, st, out, ref)
        cont = continuation(system, Parameters.defaults(system, k=st.k), "V0", start=0.001, stop=0.08, n=17)
        plots.save(plots.equilibrium_stability(cont, cases=st.cases), out / "fig_equilibria.png")  # as run._main_stage
        tasks.draw_chart(_chart(), st, out)
        cases = range(len(st.cases))
        r = {("orbits",): {"diagram": _diagram(), "figure": st.figure_name(objects.DIAGRAM_FIGURE)},
             ("case", 0): {"amplitude": 0.1}, ("case", 1): {"amplitude": 0.0}}
        for j, (t, V0) in enumerate(zip(run._run_tags(st), (*st.cases, *st.probes))):
            r.setdefault(t, {}).update(V0=V0, half_range_X_I2=0.02 * j)
        r.update({("lyapunov", i): _lyapunov([0.01, 0.0, -0.01, -0.2], [1e-4] * 4) for i in cases})
        r.update({("transverse", i, k): _lyapunov([0.01 - k, -0.1], [1e-4] * 2) for i in cases for k in st.k_values})
        r.update({("convergence", V0): _study(0.01 * i) for i, V0 in enumerate(st.cases)})
        r[("along",)] = _continuation_of_attractors()
        main = {"equilibria_k": {(i, k): {"max_real_part_transverse": -k} for i in cases for k in st.k_values}}
        for _, draw in run._figure_plan(main, st, out):
            draw(r)
    finally:
        plots.save = save
    return {"figures": drawn, "out": out}


def test_reproduce_draws_every_figure_here(reproduce_figures):
    names = set(reproduce_figures["figures"])
    assert {"fig2_phase_V0-0.002.png", "fig3_poincare_V0-0.002.png", "fig4_spectra_V0-0.002.png",
            "fig5_phase_V0-0.05.png", "fig5b_autoscaled_V0-0.05.png", "fig6_poincare_V0-0.05.png",
            "fig7_spectra_V0-0.05.png", "fig_equilibria.png", "fig_lyapunov.png", "fig_transverse_vs_k.png",
            "fig_bifurcation_complete.png", "fig_convergence.png", "fig_sync_chart.png", "fig_attractors_V0.png"} == names


def test_reproduce_figures_have_no_overlapping_or_clipped_text(reproduce_figures):
    problems = {name: text_problems(fig) for name, fig in reproduce_figures["figures"].items()}
    assert {name: p for name, p in problems.items() if p} == {}


def test_the_complete_diagram_is_paper_size(reproduce_figures):
    """>= 1600 px wide, read from the written PNG's header."""
    assert _png_width(reproduce_figures["out"] / "fig_bifurcation_complete.png") >= 1600


def test_an_orbit_at_rest_has_no_spectral_peaks_marked(reproduce_figures):
    """fig7 at rest: the summary reports no peaks (round-off), so the figure marks none; fig4 does."""
    def peak_lines(fig):
        return [ln for ax in fig.axes for ln in ax.lines if ln.get_label().startswith("peaks:")]
    figs = reproduce_figures["figures"]
    assert peak_lines(figs["fig7_spectra_V0-0.05.png"]) == []
    assert peak_lines(figs["fig4_spectra_V0-0.002.png"])


def test_reproduce_writes_its_figures_in_the_format_asked_and_links_them(cycling, system, tmp_path):
    """--format svg: the case figures are SVG files (their own header, not PNG bytes), the
    names the summary and report use carry the suffix; another format is refused, named."""
    from stickslip.cli import build_parser
    from stickslip.errors import ParameterError
    from stickslip.paper import report, tasks
    from stickslip.paper.settings import QUICK, Settings

    st = Settings(**{**QUICK.to_dict(), "figure_format": "svg"})
    sec = poincare_section(cycling, "dX_I2", 0.0, direction=-1, system=system)
    spectra = {n: power_spectrum(cycling, n) for n in ("X_I1", "X_II1")}
    names = tasks._draw_case(0, 0.002, 0.1, cycling, sec, spectra, False, 0.1, st, tmp_path)
    assert sorted(names.values()) == ["fig2_phase_V0-0.002.svg", "fig3_poincare_V0-0.002.svg",
                                      "fig4_spectra_V0-0.002.svg"]
    for n in names.values():
        head = (tmp_path / n).read_text()[:400]
        assert "<svg" in head
    lines = report._lyapunov({"figures": {"lyapunov": st.figure_name("fig_lyapunov")}}, {})
    assert "(fig_lyapunov.svg)" in "\n".join(lines)
    with pytest.raises(ParameterError, match="figure_format='jpg' is invalid; allowed: one of 'png', 'pdf', 'svg'"):
        Settings(figure_format="jpg")
    assert build_parser().parse_args(["reproduce", "--format", "pdf"]).format == "pdf"
