"""``stickslip reproduce``: the whole story of the paper, with embedded defaults.

Stages: (1) the tasks are queued on a process pool -- the transients tau in [0, 10,000] of every
paper-protocol start in one SIMD batch, which unlocks the runs from there: the two paper cases
(section 5: V0 = 0.002 and 0.05, zero start, RK4 h = 0.001, tau in [10,000, 12,000]), perturbed
starts for a few k, probe belt speeds; ``derivation.verify``, the orbits and the eps study;
(2) meanwhile, here: the equilibrium branch along V0 and the k-independence of the zero start;
(3) each finished case unlocks its Lyapunov spectrum and transverse exponents; (4) each figure
of the pool's results is drawn here as soon as they are in; at the end ``summary.json`` and
``report.md`` are written (atomically).
"""
from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .. import plots
from ..attractor_plots import fractions_plot
from ..equilibria import continuation, fixed_points
from ..params import Parameters
from ..runs import simulate
from ..support import dumps, progress, to_jsonable, write_text
from ..symmetry import partner_positions
from ..system import System
from .folder import results_folder
from .report import report_markdown
from .schedule import Scheduler
from .settings import FULL, K_CHECK_SPAN, QUICK, Settings
from .summary import build_summary, equilibrium_entry, transverse_table
from .objects import draw_diagram, join_orbits, task_convergence, task_orbits
from .tasks import task_along, task_attractors, task_case, task_chart, task_decide, task_exponents, task_regime, task_transients, task_variant, task_verify


def _starts(st: Settings) -> list[tuple[tuple, tuple]]:
    """(tag, (V0, k, perturbation)) of every paper-protocol start of the transients batch: the cases,
    their perturbed starts at each k, the probes, and the probes' perturbed starts (run only when
    the probe is transversally unstable: in the batch's padding lanes, for free with the defaults)."""
    out = [(("case", i), (V0, st.k, 0.0)) for i, V0 in enumerate(st.cases)]
    out += [(("perturbed", i, k), (V0, k, st.perturbation)) for i, V0 in enumerate(st.cases) for k in st.k_values]
    out += [(("probe", V0), (V0, st.k, 0.0)) for V0 in st.probes]
    return out + [(("probe perturbed", V0), (V0, st.k, st.perturbation)) for V0 in st.probes]


def decided_starts(st: Settings) -> list[tuple[float, float, float]]:
    """(V0, k, perturbation) of the starts whose label :func:`stickslip.regime` decides: each case and
    probe from zero and perturbed at k = st.k, and each case from zero (its synchronisation at that
    k) and perturbed at the other k of the scan."""
    out = [(V0, st.k, d) for V0 in (*st.cases, *st.probes) for d in (0.0, st.perturbation)]
    return out + [(V0, k, d) for V0 in st.cases for k in st.k_values if k != st.k for d in (0.0, st.perturbation)]


def _queue_first(sched: Scheduler, st: Settings, out: Path) -> None:
    """The transients of every start (one batch) first; then verify, the orbits and the eps study."""
    sd = st.to_dict()
    if st.t_transient > st.h:
        sched.push(0, len(_starts(st)) * st.t_transient, ("transients",), task_transients,
                   [m for _, m in _starts(st)], sd)
    else:
        _queue_runs(sched, st, out, {})
    for V0, k, d in decided_starts(st):  # the longest tasks: first
        sched.push(0, 4 * st.decide_budget / 10, ("decided", V0, k, d), task_decide, V0, k, sd, d)
    for V0 in (*st.cases, *st.probes):
        for sym in ("symmetric", None):
            sched.push(1, st.atlas_n * st.atlas_budget / 20, ("attractors", V0, sym or "generic"), task_attractors,
                       V0, st.k, sd, sym)
    sched.push(1, st.along[2] * st.along_n * st.atlas_budget / 20, ("along",), task_along, sd)
    sched.push(2, 1500.0, ("verify",), task_verify)
    sched.push(2, 4000.0, ("chart",), task_chart, sd, str(out))
    sched.push(2, 15000.0, ("orbits",), task_orbits, sd)  # costs: ~tau of RK4 work (orbits: ~3.5 s measured)


def _queue_runs(sched: Scheduler, st: Settings, out: Path, states: dict) -> None:
    """The paper-protocol runs, each from its state at t_transient in ``states`` (by tag) when there."""
    sd, T = st.to_dict(), st.t_end - st.t_transient
    for tag, (V0, k, d) in _starts(st):
        if tag[0] == "probe perturbed":
            continue  # unlocked by its probe
        if tag[0] == "case":
            sched.push(0, T, tag, task_case, tag[1], V0, k, sd, str(out), states.get(tag))
        else:  # a flagged run repeats at h/n and h/2n (~3x on average)
            sched.push(2, 3 * (T + 4 * st.lyapunov_span_scan), tag, task_regime, V0, k, sd, d, states.get(tag))


def _queue_variants(sched: Scheduler, st: Settings) -> dict:
    """Derive the erratum variants and the synchronisation manifold's model here (once; cached),
    queue the paper protocol on each variant and the eps -> 0 study of each case on the manifold."""
    from derivation.variants import VARIANTS, derive_manifold, derive_variant  # SymPy: only for these

    manifold = str(derive_manifold())
    for V0 in st.cases:
        sched.push(2, 40000.0, ("convergence", V0), task_convergence, V0, st.k, st.to_dict(), manifold)
    folders = {name: str(derive_variant(name)) for name in VARIANTS}
    for name, folder in folders.items():
        for V0 in st.cases:
            # decided like the cases (an ensemble within the budget): among the longest tasks
            sched.push(1, 4 * st.decide_budget / 10, ("variant", name, V0), task_variant, name, folder, V0,
                       st.to_dict())
    return folders


def _unlock(sched: Scheduler, st: Settings, out: Path, tag: tuple, result) -> None:
    """The transients unlock the runs; a finished case its Lyapunov spectrum and transverse
    exponents (from x(t_transient)); a probe whose synchronous motion is transversally unstable,
    the perturbed start at that V0."""
    states = dict(zip([t for t, _ in _starts(st)], sched.results.get(("transients",), [])))
    if tag == ("transients",):
        _queue_runs(sched, st, out, states)
    if tag[0] == "probe" and result.get("synchronisation") == "unstable":
        T = st.t_end - st.t_transient
        sched.push(1, 3 * (T + 4 * st.lyapunov_span_scan), ("probe perturbed", tag[1]), task_regime, tag[1], st.k,
                   st.to_dict(), st.perturbation, states.get(("probe perturbed", tag[1])))
    if tag[0] != "case":
        return
    i = tag[1]
    x_T, V0 = result["x_T"], st.cases[i]
    sched.push(1, 4 * st.lyapunov_span, ("lyapunov", i), task_exponents, V0, st.k, x_T, st.lyapunov_span, st.h, "full")
    sched.push(1, 4 * st.lyapunov_span, ("transverse", i, st.k), task_exponents, V0, st.k, x_T,
               st.lyapunov_span, st.h, "transverse")
    for k in st.k_values:
        if k != st.k:
            sched.push(1, 4 * st.lyapunov_span_scan, ("transverse", i, k), task_exponents, V0, k, x_T,
                       st.lyapunov_span_scan, st.h, "transverse")


def _main_stage(system: System, st: Settings, out: Path) -> dict:
    """Here, while the pool works: the equilibrium branch, the zero start's k-independence, and
    the equilibrium at each (case, k)."""
    a, b, n = st.continuation
    cont = continuation(system, Parameters.defaults(system, k=st.k), "V0", start=a, stop=b, n=int(n))
    plots.save(plots.equilibrium_stability(cont, cases=st.cases), out / st.figure_name("fig_equilibria"))
    kk = sorted({*st.k_values, st.k})
    same = [simulate(system, {"V0": st.cases[0], "k": k_}, t_end=K_CHECK_SPAN, record_every=100, quiet=True).x
            for k_ in kk]
    swap = partner_positions(system.state_names, system.groups, system.n_positions)
    npos = system.n_positions
    k_check = {"span": K_CHECK_SPAN, "k_values": kk,
               "max_difference": float(max(np.max(np.abs(same[0] - x)) for x in same)),
               "sync_error": float(max(np.max(np.abs(x[:, :npos] - x[:, swap])) for x in same))}
    equilibria_k = {(i, k): equilibrium_entry([f.to_dict() for f in fixed_points(system, {"V0": V0, "k": k})])
                    for i, V0 in enumerate(st.cases) for k in kk}
    return {"continuation": cont, "k_check": k_check, "equilibria_k": equilibria_k,
            "parameters": Parameters.defaults(system, k=st.k).to_dict()}


def _run_tags(st: Settings) -> list[tuple]:
    """The zero-start runs the diagram shows: the cases and the probes."""
    return [("case", i) for i in range(len(st.cases))] + [("probe", V0) for V0 in st.probes]


def _figure_plan(main: dict, st: Settings, out: Path) -> list[tuple[list[tuple], Callable[[dict], None]]]:
    """(the result tags it needs, draw(results)) of each figure drawn from the pool's results: drawn
    here as soon as those are in, while the pool works on."""
    cases = range(len(st.cases))

    def lyapunov(r: dict) -> None:
        lyap = {f"$V_0$ = {V0:g}": r[("lyapunov", i)] for i, V0 in enumerate(st.cases)}
        title = (f"Lyapunov spectra (k = {st.k:g}; averaged over tau in [{st.t_transient:,.0f}, "
                 f"{st.t_transient + st.lyapunov_span:,.0f}])")
        plots.save(plots.lyapunov_running(lyap, offset=st.t_transient, title=title),
                   out / st.figure_name("fig_lyapunov"))

    def transverse(r: dict) -> None:
        tv, err, exact = transverse_table(r, st, main["equilibria_k"])
        plots.save(plots.transverse_vs_k(list(st.k_values), tv, errors=err, exact=exact),
                   out / st.figure_name("fig_transverse_vs_k"))

    def diagram(r: dict) -> None:
        draw_diagram(r[("orbits",)], [r[t] for t in _run_tags(st)], st.k, out)

    def along(r: dict) -> None:
        plots.save(fractions_plot(r[("along",)]), out / st.figure_name("fig_attractors_V0"))

    def convergence(r: dict) -> None:
        studies = {f"$V_0$ = {V0:g}": r[("convergence", V0)] for V0 in st.cases}
        title = f"Regularised (eps > 0) against dry friction (eps = 0), k = {st.k:g}"
        plots.save(plots.convergence(studies, title=title), out / st.figure_name("fig_convergence"))

    return [([("lyapunov", i) for i in cases], lyapunov),
            ([("case", i) for i in cases] + [("transverse", i, k) for i in cases for k in st.k_values], transverse),
            ([("orbits",), *_run_tags(st)], diagram), ([("convergence", V0) for V0 in st.cases], convergence),
            ([("along",)], along)]


def _draw_ready(plan: list, results: dict) -> None:
    """Draw (and drop from ``plan``) every figure whose results are all in."""
    for item in [it for it in plan if all(t in results for t in it[0])]:
        item[1](results)
        plan.remove(item)


def _on_result(sched: Scheduler, st: Settings, out: Path, plan: list, tag: tuple, result) -> None:
    _unlock(sched, st, out, tag, result)
    _draw_ready(plan, sched.results)


def reproduce(out: str | Path = "results", *, quick: bool = False, workers: int | None = None,
              executor=None, quiet: bool | None = None, settings: Settings | None = None,
              figure_format: str | None = None) -> dict:
    """Reproduce the paper: run every stage and write figures, ``summary.json`` and ``report.md``.

    Parameters
    ----------
    out : path
        Output folder (created and locked; files in it are replaced atomically, and only those an
        earlier reproduce wrote: :func:`~stickslip.paper.folder.results_folder`).
    quick : bool
        Shortened spans (:data:`QUICK`): verdicts are indicative only.
    workers : int, optional
        Size of the own process pool (default: up to 2); ``executor``: any Executor instead.
    quiet : bool, optional
        No progress bar.
    settings : Settings, optional
        Spans and choices (default :data:`FULL`, the paper's protocol).
    figure_format : str, optional
        "png" (the default), "pdf" or "svg" (vector) for every figure, over the settings' own;
        the report links the files written.

    Returns
    -------
    dict
        The summary (as written to ``summary.json``).
    """
    st = settings or (QUICK if quick else FULL)
    if figure_format is not None:
        st = dataclasses.replace(st, figure_format=figure_format)  # checked by Settings
    with results_folder(out) as folder:
        return _reproduce_into(folder, st, workers, executor, quiet)


def _reproduce_into(out: Path, st: Settings, workers: int | None, executor, quiet: bool | None) -> dict:
    """The body of :func:`reproduce`, into the locked folder ``out``."""
    t_start, c_start = time.perf_counter(), time.process_time()
    system = System.load()
    with Scheduler(executor, workers) as sched:
        _queue_first(sched, st, out)
        runs_later = len(_starts(st)) - len(st.probes) if st.t_transient > st.h else 0  # unlocked by the transients
        bar = progress(len(sched.queue) + runs_later + len(st.cases) * (1 + len(st.k_values)), quiet, 1, "task",
                       "reproduce")
        sched.start()
        main = _main_stage(system, st, out)
        sched.mark("main: continuation, k check, equilibria")
        main["variants"] = _queue_variants(sched, st)
        sched.mark("main: erratum variants and the manifold model derived")
        if bar is not None:
            bar.total += (len(main["variants"]) + 1) * len(st.cases)  # and the eps studies
        plan = _figure_plan(main, st, out)
        try:
            results = sched.drain(lambda tag, r: _on_result(sched, st, out, plan, tag, r), bar)
        finally:
            if bar is not None:
                bar.close()
    if plan:  # every figure's results are in once the pool is drained
        raise RuntimeError(f"figures left undrawn: {[tags for tags, _ in plan]} (results missing)")
    results[("orbits",)]["orbits"] = join_orbits(results[("orbits",)], [results[t] for t in _run_tags(st)])
    summary = build_summary(system, st, results, main)
    summary["seconds"] = time.perf_counter() - t_start
    summary["timeline"] = sched.timeline
    summary["task_cpu"] = sched.cpu
    summary["main_cpu_seconds"] = time.process_time() - c_start  # this process: the main stage, figures
    summary = to_jsonable(summary)
    write_text(out / "summary.json", dumps(summary, indent=1))
    write_text(out / "report.md", report_markdown(summary))
    return summary
