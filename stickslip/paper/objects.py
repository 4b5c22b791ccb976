"""Tasks for the computed invariant objects of ``stickslip reproduce``: the complete V0 bifurcation
diagram of eq. 39 (equilibrium branch and every cycle branch born at its Hopf points), the periodic
orbits at the paper's cases and probes, and the eps -> 0 convergence study of each case.

They run in the pool like :mod:`.tasks` and return plain data.
"""
from __future__ import annotations

import time
from pathlib import Path

from .. import plots
from ..convergence import convergence_study
from ..orbit_plots import complete_bifurcation_diagram
from ..orbits import bifurcation_branches, json_ready, orbit_at, orbit_entry
from ..params import Parameters
from ..system import System
from .settings import Settings

DIAGRAM_FIGURE = "fig_bifurcation_complete"  # the stem: Settings.figure_name adds the format
#: the complete diagram is a paper figure: 7.3 in at 220 dpi, 1606 px wide
PAPER_DPI = 220


def task_orbits(s: dict) -> dict:
    """The complete bifurcation diagram in V0 at the settings' k (its figure: :func:`draw_diagram`) and
    the periodic orbits on its cycle branches at the cases and probes, with their periods and
    Floquet multipliers (the orbits of the runs themselves come from the case and probe tasks:
    :func:`join_orbits`)."""
    st = Settings(**s)
    t0 = time.perf_counter()
    system = System.load()
    p = Parameters.defaults(system, k=st.k)
    a, b, n = st.continuation
    diagram = bifurcation_branches(system, p, "V0", a, b, n=int(n), h=st.h)
    on = {f"{v:g}": orbit_at(system, p, "V0", v, diagram["objects"]) for v in sorted({*st.cases, *st.probes})}
    return {"diagram": json_ready(diagram), "on_branches": on, "figure": st.figure_name(DIAGRAM_FIGURE),
            "seconds": time.perf_counter() - t0}


def join_orbits(task: dict, runs: list[dict]) -> dict:
    """The orbits at each case and probe: the orbit its paper-protocol run settles on (the
    ``"orbit"`` a case or probe task found on its own record, :func:`stickslip.orbits.run_orbit`)
    with the cycles of the orbits task's branches at that V0 (:func:`stickslip.orbits.orbit_entry`)."""
    by_value = {f"{r['V0']:g}": r["orbit"] for r in runs}
    return {key: orbit_entry("V0", float(key), *by_value[key], on) for key, on in task["on_branches"].items()}


def draw_diagram(task: dict, runs: list[dict], k: float, out: Path) -> None:
    """The complete bifurcation diagram over the zero-start runs of the cases and probes (half
    range of X_I2 over each record, grey), the figure ``reproduce`` shows (file: ``task["figure"]``)."""
    points = ([r["V0"] for r in runs], [r["half_range_X_I2"] for r in runs])
    title = f"Equilibria and periodic orbits of eq. 39 along $V_0$ (k = {k:g})\ngrey: the paper-protocol runs"
    plots.save(complete_bifurcation_diagram(task["diagram"], state="X_I2", sweep=points, title=title),
               out / task["figure"], dpi=PAPER_DPI)


def task_convergence(V0: float, k: float, s: dict, folder: str) -> dict:
    """The eps -> 0 study (:func:`stickslip.convergence.convergence_study`: eps = 1e-4, 1e-5, 1e-6
    by CVODES, RK4 at h and h/2 where stable, against the event-driven eps = 0 flow) of the zero
    start, which is synchronous: on the synchronisation manifold's own model (one subsystem,
    ``folder``: :func:`derivation.variants.derive_manifold`; the coupling k does not act there), over
    the study's windows up to its budget (quick runs: shorter ones)."""
    st = Settings(**s)
    system = System.load(folder)
    span = {} if not st.quick else {"t_transient": 200.0, "t_end": 600.0, "budget": 1400.0}
    out = convergence_study(system, Parameters.defaults(system, V0=V0), quiet=True, **span)
    return {**out, "model": "the synchronisation manifold (one subsystem, derive(n=1))", "k": k}