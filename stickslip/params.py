"""Dimensionless parameters (section 4 defaults) and physical parameters (SI, eq. 8 names)."""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .errors import ParameterError

if TYPE_CHECKING:
    from .system import System


def _aliases(names: tuple[str, ...]) -> dict[str, list[str]]:
    """Group names that set several parameters at once (identical subsystems, eq. 39).

    ``V0`` sets every belt speed V_j0, ``k`` every coupling k_j, and a paper symbol without
    its subsystem label (``a1``, ``c4``, ``e2``) sets it in every subsystem.
    """
    groups: dict[str, list[str]] = {"V0": [n for n in names if n.startswith("V_") and n.endswith("0")],
                                    "k": [n for n in names if n.startswith("k_")]}
    for n in names:
        letter, sep, rest = n.partition("_")
        if sep and len(letter) == 1 and rest[:1] in "IVX" and rest[-1:].isdigit():
            groups.setdefault(letter + rest.lstrip("IVX"), []).append(n)
    return {k: v for k, v in groups.items() if v and k not in names}


@dataclass(frozen=True)
class Parameters:
    """An ordered, named parameter vector for one System."""

    names: tuple[str, ...]
    values: tuple[float, ...]

    @classmethod
    def defaults(cls, system: System, **overrides: float) -> Parameters:
        """The system's default values (the paper's section 4 for the packaged model)."""
        p = cls(tuple(system.parameter_names), tuple(system.defaults[n] for n in system.parameter_names))
        return p.replace(**overrides)

    @classmethod
    def paper(cls, **overrides: float) -> Parameters:
        """Section 4's values for the packaged model; e.g. ``Parameters.paper(V0=0.05, k=0.1)``.

        The coupling ``k`` is not given in the paper; the default 0.1 is ours.
        """
        from .system import System

        return cls.defaults(System.load(), **overrides)

    def replace(self, **overrides: float) -> Parameters:
        """A copy with some values changed; group names (``V0``, ``k``, ``a1``) set several."""
        values = dict(zip(self.names, self.values))
        aliases = _aliases(self.names)
        for key, v in overrides.items():
            targets = [key] if key in values else aliases.get(key)
            if targets is None:
                raise ParameterError(f"unknown parameter {key!r}; allowed: {list(self.names)} "
                                     f"or group names {sorted(aliases)}")
            try:
                v = float(v)
            except (TypeError, ValueError):
                raise ParameterError(f"parameter {key}={v!r} is not a number") from None
            if not math.isfinite(v):
                raise ParameterError(f"parameter {key}={v!r} is not finite; allowed: a finite number")
            for t in targets:
                values[t] = v
        return Parameters(self.names, tuple(values[n] for n in self.names))

    def vector(self) -> np.ndarray:
        return np.array(self.values, dtype=float)

    def __getitem__(self, name: str) -> float:
        try:
            return self.values[self.names.index(name)]
        except ValueError:
            raise ParameterError(f"unknown parameter {name!r}; allowed: {list(self.names)}") from None

    def to_dict(self) -> dict[str, float]:
        return dict(zip(self.names, self.values))


@dataclass(frozen=True)
class PhysicalParameters:
    """Physical parameters in SI with eq. (8)'s names (m_I1, k_I3y, l_II7, k_s, g, v_I0, ...)."""

    values: Mapping[str, float]

    def to_dimensionless(self, system: System | None = None, **friction: float) -> Parameters:
        """Eqs. (10)-(29) and V_j0 = v_j0 sqrt(m_I2/(k_I1x+k_I2x))/l_I1 via the generated
        ``from_physical``; friction parameters (mu0, alpha, beta, eps) are dimensionless already."""
        from .system import System

        system = system or System.load()
        names = system.manifest.get("physical_parameters")
        if not names:
            raise ParameterError("this system has no physical parameterisation (from_physical)")
        unknown = sorted(set(self.values) - set(names))
        missing = [n for n in names if n not in self.values]
        if unknown or missing:
            raise ParameterError(f"physical parameters: unknown {unknown}, missing {missing}; "
                                 f"allowed: {names}")
        for n in names:
            v = self.values[n]
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ParameterError(f"physical parameter {n}={v!r} is invalid; allowed: a finite number > 0")
        out = system.function("from_physical")(np.array([self.values[n] for n in names], float))
        vals = dict(zip(system.manifest["from_physical_outputs"], np.asarray(out).ravel()))
        return Parameters.defaults(system, **vals, **friction)
