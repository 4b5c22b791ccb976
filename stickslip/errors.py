"""Exceptions raised by stickslip; each message names the bad value and what is allowed."""


class StickSlipError(Exception):
    """Base class of all stickslip errors."""


class ModelError(StickSlipError, ValueError):
    """An invalid model specification (number of subsystems, unknown coordinate, ...)."""


class ParameterError(StickSlipError, ValueError):
    """An unknown, missing, non-finite or out-of-range parameter."""


class StateError(StickSlipError, ValueError):
    """A state vector of the wrong length, non-finite entries or an unknown state name."""


class SimulationError(StickSlipError, RuntimeError):
    """A run that diverged or could not be carried out."""


class FileFormatError(StickSlipError, ValueError):
    """A truncated, foreign or malformed file."""


class OutputError(StickSlipError, OSError):
    """A result file or folder that cannot be written."""


class CompileError(StickSlipError, RuntimeError):
    """Generated C that could not be compiled, or a compiled library that cannot be trusted."""


class ConvergenceError(SimulationError):
    """A Newton iteration (periodic orbit, continuation step) that did not converge;
    ``residual`` is the smallest residual norm it reached."""

    def __init__(self, message: str, residual: float = float("nan")) -> None:
        super().__init__(message)
        self.residual = residual


class UntrustedError(StickSlipError, PermissionError):
    """A model folder whose native code this user neither generated nor trusted
    (``stickslip trust DIR`` trusts it)."""
