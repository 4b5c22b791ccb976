"""stickslip: verified equations, generated code and dynamics of coupled stick-slip systems."""
__version__ = "0.1.0"
