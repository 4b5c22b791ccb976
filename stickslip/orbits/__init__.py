"""Periodic orbits: shooting, Floquet multipliers, Hopf seeds and limit-cycle continuation."""
from .shooting import PeriodicOrbit, periodic_orbit

__all__ = ["PeriodicOrbit", "periodic_orbit"]
