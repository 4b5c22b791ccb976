"""Model variants implied by the math-changing findings of ``stickslip verify``: could an erratum
explain the paper's V0 = 0.05 "periodic" claim?

Each variant goes through the normal pipeline (model -> Lagrange -> section 3 scaling -> code
generation -> a System), generated into the cache folder under a hash of its inputs:

- ``eq8_as_printed``: eq. (8)'s k_II1x term with phi_I, as printed, instead of phi_II (a second
  coupling between the subsystems).  Every coefficient, the new ones included, is computed from
  the physical parameter set that reproduces section 4 (``verify``'s least-squares fit).
- ``exact_indicator``: eq. (39) with the exact contact indicator 1(n) instead of the smoothed
  tanh^3(n/eps) 1(n) of eqs. (37)-(38).
- ``printed_coefficients``: a_II2, c_II2 and c_I3 computed with the printed formulas of eqs. (13),
  (22) and (23) (each doubtful token read as printed: the first reading of its slot) from the same
  physical set; every other coefficient as in section 4.

Beside them, :func:`derive_manifold` gives the dynamics of the pair on its synchronisation
manifold as a model of its own: one subsystem (``derive(n=1)``), since the coupling spring is
unstretched where x_I = x_II.  A synchronous start's eps -> 0 study runs on it, where no
integrator can drift off the manifold.
"""
from __future__ import annotations

import hashlib
import json
from functools import lru_cache
from pathlib import Path

import sympy as sp

from stickslip.errors import ModelError

from . import paper
from .codegen import build, derive, generator_hash, paper_spec, write
from .lagrange import lagrange_equations
from .laws import Indicator, Laws, stribeck_tanh
from .model import MechanicalModel, build_model
from .nondim import nondimensionalise, physical_to_dimensionless
from .output import clear_cache_entry
from .verify import DEFAULT_K
from .verify.compare import fill, parse
from .verify.context import physical_namespace
from .verify.physical import physical_parameters

VARIANTS = ("eq8_as_printed", "exact_indicator", "printed_coefficients")
#: the printed coefficient formulas the third variant evaluates
PRINTED = ("a_II2", "c_II2", "c_I3")


class PrintedEq8Model(MechanicalModel):
    """Eq. (8) as printed: the k_II1x spring stretched by x_II1 + l_II1 phi_I - x_II2."""

    def potential_energy(self) -> sp.Expr:
        I, II = self.subsystems
        x1, _, phi, x2 = II.q
        k, l1 = II.k["1x"], II.l[0]
        return super().potential_energy() + sp.Rational(1, 2) * k * (
            (x1 + l1 * I.q[2] - x2) ** 2 - (x1 + l1 * phi - x2) ** 2)


@lru_cache(maxsize=1)
def physical_set() -> dict[str, float]:
    """The positive SI parameter set that reproduces section 4 (``verify``'s fit; II = I, k = 0.1)."""
    return dict(physical_parameters(nondimensionalise(lagrange_equations(build_model(2))), DEFAULT_K)["values"])


def printed_coefficient_values(values: dict[str, float] | None = None) -> dict[str, dict]:
    """a_II2, c_II2, c_I3 from their printed formulas (eqs. 13, 22, 23), each slot read as printed
    (its first reading), at the physical set: ``{name: {"printed": value, "derived": value, "text"}}``."""
    values = values or physical_set()
    system = nondimensionalise(lagrange_equations(build_model(2)))
    ns = physical_namespace(system.model)
    derived = physical_to_dimensionless(system, values)
    out = {}
    for name in PRINTED:
        item = paper.COEFFICIENTS[name]
        text = fill(item.lhs, {k: s.readings[0] for k, s in item.slots.items()})
        expr = parse(text, ns)
        val = float(expr.subs({s: values[s.name] for s in expr.free_symbols}))
        out[name] = {"printed": val, "derived": float(derived[name]), "text": text}
    return out


def _spec(name: str):
    """(DimensionlessSystem, OdeSpec, notes) of a variant."""
    if name == "exact_indicator":
        tanh = stribeck_tanh()
        laws = Laws(tanh.friction, lambda n: Indicator(n), tanh.parameters, tanh.positive)
        system, spec = build(laws=laws)
        return system, spec, {"contact": "exact indicator 1(n) (eq. 39 as printed)"}
    if name == "printed_coefficients":
        vals = printed_coefficient_values()
        system, spec = build(defaults={k: v["printed"] for k, v in vals.items()})
        return system, spec, {"coefficients": vals}
    if name == "eq8_as_printed":
        base = build_model(2)
        system = nondimensionalise(lagrange_equations(PrintedEq8Model(base.subsystems, base.couplings)))
        values = physical_to_dimensionless(system, physical_set())
        defaults = {n: float(values[n]) for n in system.coefficients}
        defaults.update({n: 0.002 for n in system.belt_speeds})
        spec = paper_spec(system, defaults=defaults)
        new = sorted(set(system.coefficients) - set(build()[0].coefficients))
        return system, spec, {"new_coefficients": {n: defaults[n] for n in new}}
    raise ModelError(f"unknown variant {name!r}; allowed: {list(VARIANTS)}")


def derive_variant(name: str, root: Path | None = None) -> Path:
    """Generate a variant (once, cached under a hash of its inputs) and return its folder."""
    if name not in VARIANTS:
        raise ModelError(f"unknown variant {name!r}; allowed: {list(VARIANTS)}")

    def make(folder: Path, key: str) -> None:
        _, spec, notes = _spec(name)
        spec.description = f"paper model, variant {name}"
        write(spec, folder, key, manifest_extra={"variant": {"name": name, "notes": json.loads(
            json.dumps(notes, default=float))}})

    return _cached(name, name + generator_hash() + Path(__file__).read_text(), make, root)


def _cached(name: str, inputs: str, make, root: Path | None) -> Path:
    """The cache folder ``name-<hash of inputs>`` (under ``root``, default the private cache's
    "variants"), made by ``make(folder, key)`` unless it holds a trusted model already."""
    from stickslip.trust import is_trusted, private_cache

    key = hashlib.sha256(inputs.encode()).hexdigest()[:20]
    folder = (root or private_cache("variants")) / f"{name}-{key}"
    if not (folder / "manifest.json").exists() or not is_trusted(folder):
        clear_cache_entry(folder)
        make(folder, key)
    return folder


def derive_manifold(root: Path | None = None) -> Path:
    """The paper's model with one subsystem (``derive(n=1)``, cached like the variants under a hash
    of the generator): the motion of the two identical subsystems on their synchronisation
    manifold, bit for bit under RK4 (the I/II coupling torque vanishes there)."""
    return _cached("one_subsystem", "one subsystem" + generator_hash(), lambda folder, _key: derive(folder, n=1), root)


def load_variant(name: str):
    """The variant as a :class:`stickslip.System`."""
    from stickslip.system import System

    return System.load(derive_variant(name))
