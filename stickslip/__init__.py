"""stickslip: verified equations, generated code and dynamics of coupled stick-slip oscillators.

``import stickslip as ss`` gives the main objects, loaded on first use (the import stays light
and never loads SymPy)::

    system = ss.System.load()                               # the paper's model (eq. 39)
    traj = ss.simulate(system, {"V0": 0.05}, t_end=12000, t_transient=10000)
    ss.lyapunov_spectrum(system, {"V0": 0.002}, t_transient=10000, t_end=12000)

Times are dimensionless tau; ``t_transient`` and ``t_end`` are times from the start of a run.
"""
from __future__ import annotations

import importlib

#: public name -> module that defines it
_API = {
    "System": "system", "Parameters": "params", "PhysicalParameters": "params", "Trajectory": "trajectory",
    "simulate": "runs", "check_step": "stepcheck", "simulate_dry": "nonsmooth", "convergence_study": "convergence",
    "dry_lyapunov_spectrum": "nonsmooth_analysis", "dry_poincare_section": "nonsmooth_analysis",
    "DryLyapunovResult": "nonsmooth_analysis",
    "fixed_points": "equilibria", "continuation": "equilibria", "FixedPoint": "equilibria",
    "Continuation": "equilibria",
    "lyapunov_spectrum": "lyapunov", "transverse_exponents": "lyapunov", "LyapunovResult": "lyapunov",
    "kaplan_yorke": "lyapunov", "largest_exponents_batch": "lyapunov",
    "classify": "regimes", "regime_of": "regimes", "regime": "motion", "RegimeResult": "motion",
    "poincare_section": "sections", "Section": "sections", "local_maxima": "sections",
    "power_spectrum": "spectra", "Spectrum": "spectra",
    "synchronisation": "sync", "stick_slip_statistics": "sync", "stick_fraction": "sync",
    "sweep": "sweeps", "bifurcation": "sweeps", "regime_map": "sweeps", "load_sweep": "sweeps",
    "SweepSpec": "sweeps", "SweepResult": "sweeps",
    "reproduce": "paper",
    "periodic_orbit": "orbits", "orbit_from_run": "orbits", "PeriodicOrbit": "orbits", "continue_orbit": "orbits",
    "cycles_from_hopf": "orbits", "cycles_from_period_doubling": "orbits", "CycleBranch": "orbits",
    "first_lyapunov_coefficient": "orbits", "bifurcation_branches": "orbits",
    "continue_hopf": "codim2", "continue_fold": "codim2", "CurveOptions": "codim2", "Codim2Curve": "codim2",
    "sync_chart": "chart", "SyncChart": "chart", "transverse_chart": "cycle_chart",
    "TransverseChart": "cycle_chart", "continue_cycle_bifurcation": "cycle_codim2", "CycleCurve": "cycle_codim2",
    "attractors": "basins", "AttractorSet": "basins", "Attractor": "basins",
    "sync_basin_stability": "basins", "BasinStability": "basins",
    "continue_attractors": "attractor_continuation", "AttractorContinuation": "attractor_continuation",
    "plots": None, "errors": None, "attractor_plots": None,
}

__all__ = sorted(_API) + ["__version__"]


def _version() -> str:
    """The installed distribution's version (``pyproject.toml``'s, through importlib.metadata);
    ``"unknown"`` when ``stickslip`` is imported from a source tree that was never installed."""
    from importlib import metadata  # here, not at the top: it costs ~30 ms, the package import ~2 ms

    try:
        return metadata.version("stickslip")
    except metadata.PackageNotFoundError:
        return "unknown"


def __getattr__(name: str):
    if name == "__version__":
        globals()[name] = _version()
        return globals()[name]
    if name not in _API:
        raise AttributeError(f"module 'stickslip' has no attribute {name!r}")
    module = importlib.import_module(f".{_API[name] or name}", __name__)
    value = module if _API[name] is None else getattr(module, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
