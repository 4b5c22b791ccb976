"""Periodic orbits: shooting, Floquet multipliers, Hopf seeds and limit-cycle continuation."""
from .branches import (CycleBranch, continue_orbit, cycles_from_hopf, cycles_from_period_doubling,
                       parameter_mask, refine_hopf)
from .diagram import bifurcation_branches, json_ready, orbit_at, orbit_entry, paper_orbit_summary, run_orbit
from .seeds import first_lyapunov_coefficient, orbit_from_run
from .shooting import PeriodicOrbit, periodic_orbit

__all__ = ["PeriodicOrbit", "periodic_orbit", "orbit_from_run", "first_lyapunov_coefficient", "CycleBranch",
           "continue_orbit", "cycles_from_hopf", "cycles_from_period_doubling", "parameter_mask", "refine_hopf",
           "bifurcation_branches", "json_ready", "orbit_at", "orbit_entry", "paper_orbit_summary",
           "run_orbit"]
