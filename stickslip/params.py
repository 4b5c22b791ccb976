"""Dimensionless parameters (section 4 defaults) and physical parameters (SI, eq. 8 names)."""
from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from .errors import ParameterError
from .paths import packaged_folder
from .support import check_number


class Model(Protocol):
    """What parameters need of a :class:`stickslip.system.System` (names, defaults, functions)."""

    parameter_names: list[str]
    defaults: dict[str, float]
    manifest: dict[str, Any]

    def function(self, name: str) -> Any: ...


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
    return {k: list(dict.fromkeys(v)) for k, v in groups.items() if v and k not in names}


@dataclass(frozen=True)
class Parameters:
    """An ordered, named parameter vector for one System."""

    names: tuple[str, ...]
    values: tuple[float, ...]

    @classmethod
    def defaults(cls, system: Model, **overrides: float) -> Parameters:
        """The system's default values (the paper's section 4 for the packaged model)."""
        return cls._from_manifest(system.parameter_names, system.defaults, overrides)

    @classmethod
    def of(cls, system: Model, params: Parameters | Mapping[str, float] | None) -> Parameters:
        """``params`` as Parameters of ``system``: Parameters, a mapping of overrides over the defaults
        (``{"V0": 0.05}``) or None (the defaults); anything else is a ParameterError."""
        if params is None or isinstance(params, Mapping):
            return cls.defaults(system, **(params or {}))
        if isinstance(params, Parameters):
            return params
        raise ParameterError(f"params={params!r} is invalid; allowed: Parameters, a dict of parameter values "
                             f"such as {{'V0': 0.05}}, or None (the defaults)")

    @classmethod
    def paper(cls, **overrides: float) -> Parameters:
        """Section 4's values for the packaged model; e.g. ``Parameters.paper(V0=0.05, k=0.1)``.

        The coupling ``k`` is not given in the paper; the default 0.1 is ours.
        """
        manifest = json.loads((packaged_folder() / "manifest.json").read_text())
        return cls._from_manifest(manifest["parameters"], manifest["defaults"], overrides)

    @classmethod
    def _from_manifest(cls, names, defaults: Mapping[str, float], overrides: Mapping[str, float]) -> Parameters:
        return cls(tuple(names), tuple(float(defaults[n]) for n in names)).replace(**overrides)

    def replace(self, **overrides: float) -> Parameters:
        """A copy with some values changed; group names (``V0``, ``k``, ``a1``) set several."""
        values = dict(zip(self.names, self.values))
        for key, v in overrides.items():
            targets = self.targets(key)
            v = _number(key, v)
            for t in targets:
                values[t] = v
        return Parameters(self.names, tuple(values[n] for n in self.names))

    def targets(self, key: str) -> list[str]:
        """The parameters a name or group name sets (``"V0"`` -> ``["V_I0", "V_II0"]``)."""
        targets = [key] if key in self.names else _aliases(self.names).get(key)
        if targets is None:
            raise ParameterError(f"unknown parameter {key!r}; allowed: {list(self.names)} "
                                 f"or group names {sorted(_aliases(self.names))}")
        return targets

    def vector(self) -> np.ndarray:
        """The values in the system's order (a new array)."""
        return np.array(self.values, dtype=float)

    def __getitem__(self, name: str) -> float:
        """A value by name, or by group name when all its members agree (``p["V0"]``)."""
        if name in self.names:
            return self.values[self.names.index(name)]
        members = _aliases(self.names).get(name)
        if members is None:
            raise ParameterError(f"unknown parameter {name!r}; allowed: {list(self.names)} "
                                 f"or group names {sorted(_aliases(self.names))}")
        values = {self[m] for m in members}
        if len(values) > 1:
            raise ParameterError(f"group {name!r} has different values {dict((m, self[m]) for m in members)}; "
                                 f"ask for one of {members}")
        return values.pop()

    def __repr__(self) -> str:
        shown = ", ".join(f"{n}={v:g}" for n, v in list(zip(self.names, self.values))[:6])
        return f"Parameters({len(self.names)} values: {shown}{', ...' if len(self.names) > 6 else ''})"

    def to_dict(self) -> dict[str, float]:
        return dict(zip(self.names, self.values))


@dataclass(frozen=True)
class PhysicalParameters:
    """Physical parameters in SI with eq. (8)'s names (m_I1, k_I3y, l_II7, k_s, g, v_I0, ...)."""

    values: Mapping[str, float]

    def to_dimensionless(self, system: Model, **friction: float) -> Parameters:
        """Eqs. (10)-(29) and V_j0 = v_j0 sqrt(m_I2/(k_I1x+k_I2x))/l_I1 via the generated
        ``from_physical``; friction parameters (mu0, alpha, beta, eps) are dimensionless already."""
        names = system.manifest.get("physical_parameters")
        if not names:
            raise ParameterError("this system has no physical parameterisation (from_physical)")
        unknown = sorted(set(self.values) - set(names))
        missing = [n for n in names if n not in self.values]
        if unknown or missing:
            raise ParameterError(f"physical parameters: unknown {unknown}, missing {missing}; "
                                 f"allowed: {names}")
        for n in names:
            check_number(f"physical parameter {n}", self.values[n], low=0, low_open=True)
        out = system.function("from_physical")(np.array([self.values[n] for n in names], float))
        vals = dict(zip(system.manifest["from_physical_outputs"], np.asarray(out).ravel()))
        return Parameters.defaults(system, **vals, **friction)

    @property
    def time_scale(self) -> float:
        """T0 = sqrt(m_I2 / (k_I1x + k_I2x)) in s: t = T0 tau (section 3's scaling)."""
        v = {n: check_number(f"physical parameter {n}", self.values.get(n), low=0, low_open=True)
             for n in ("m_I2", "k_I1x", "k_I2x")}
        return math.sqrt(v["m_I2"] / (v["k_I1x"] + v["k_I2x"]))

    def seconds(self, tau: float | np.ndarray) -> float | np.ndarray:
        """Dimensionless time tau in seconds."""
        return np.asarray(tau) * self.time_scale

    def hertz(self, frequency: float | np.ndarray) -> float | np.ndarray:
        """A frequency in cycles per unit tau (spectra) or a rate in 1/tau (exponents) in 1/s."""
        return np.asarray(frequency) / self.time_scale


def _number(key: str, v) -> float:
    """A parameter value: a real number (Python or NumPy, or a numeric string from the CLI)."""
    if isinstance(v, str):
        try:
            v = float(v)
        except ValueError:
            raise ParameterError(f"parameter {key}={v!r} is not a number") from None
    return check_number(f"parameter {key}", v)
