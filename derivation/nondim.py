"""Section 3: non-dimensionalisation -> dimensionless coefficients (eqs. 10-29) and eq. (34).

Scales: tau = t / sqrt(m_I2 / (k_I1x + k_I2x)), every length over l_I1, subsystem II (and
further ones) scaled by subsystem I's references.  The coefficients are *found*: each
equation is divided by the coefficient of its highest derivative, expanded and collected by
state; each collected group is then named by its place in eq. (34) (e.g. the X_I2 term of the
phi_I equation is ``-c_I4 X_I2``).  Groups that simplify to a number get no name; equal
groups share one name (f_g, d_II1).  Groups eq. (34) has no name for (extra forces) are named
``p_<equation state>_<term monomial>`` (``p_X_I2_dX_I2``, ``p_phi_I_phi_I_pow2_phi_II``), unless a
declared group covers them (:func:`declare_groups`).
"""
from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import sympy as sp

from stickslip.errors import ModelError, ParameterError

from .lagrange import EquationsOfMotion
from .model import MechanicalModel, H, t

#: Where eq. (34) puts each named group: (equation role, term role) -> (paper letter, sign).
#: Roles: 0 = X_j1, 1 = Y_j1, 2 = phi_j, 3 = X_j2; "const"; ("phi", m) a neighbour's angle.
PAPER_GROUPS = {
    (0, 0): ("a", 1, 1), (0, 2): ("a", 2, 1), (0, 3): ("a", 3, -1),
    (1, 1): ("b", 1, 1), (1, 2): ("b", 2, -1), (1, "const"): ("f_g", None, 1),
    (2, 0): ("c", 1, 1), (2, 1): ("c", 2, -1), (2, 2): ("c", 3, 1), (2, 3): ("c", 4, -1),
    (3, 0): ("d", 1, -1), (3, 2): ("d", 2, -1), (3, 3): ("d", 1, 1),
}
#: The dimensionless normal force n_j = f_g - (e_j1 Y_j1 - e_j2 phi_j) (eqs. 32-34).
NORMAL_GROUPS = {"const": ("f_g", None, 1), 1: ("e", 1, -1), 2: ("e", 2, 1)}

POSITION_PREFIX = ("X", "Y", "phi", "X")
POSITION_SUFFIX = ("1", "1", "", "2")


def state_names(labels: list[str]) -> list[str]:
    """Positions then velocities in paper order, e.g. X_I1 Y_I1 phi_I X_I2 ... dX_II2."""
    pos = [f"{p}_{lab}{s}" for lab in labels for p, s in zip(POSITION_PREFIX, POSITION_SUFFIX)]
    return pos + ["d" + p for p in pos]


@dataclass
class Coefficient:
    """A named dimensionless group and its definition in physical parameters."""

    name: str
    symbol: sp.Symbol
    definition: sp.Expr


@dataclass
class DimensionlessSystem:
    """x'' = accelerations(x, x') in tau, with named coefficients (eq. 34 / eq. 39)."""

    model: MechanicalModel
    positions: list[sp.Symbol]
    velocities: list[sp.Symbol]
    coefficients: dict[str, Coefficient]
    belt_speeds: dict[str, Coefficient]  # V_j0 = v_j0 / (l_I1 omega_0)
    accelerations: list[sp.Expr]  # in states, coefficient symbols, f_jk(.) and H(.)
    normal_forces: list[sp.Expr]  # n_j, dimensionless (eqs. 32-33)
    friction_functions: list[sp.Function]
    scaled: list[sp.Expr] = field(repr=False)  # directly scaled equations, divided by lead

    @property
    def states(self) -> list[sp.Symbol]:
        return self.positions + self.velocities

    @property
    def state_names(self) -> list[str]:
        return [s.name for s in self.states]

    def definitions(self) -> dict[sp.Symbol, sp.Expr]:
        """Coefficient symbol -> its definition in physical parameters (eqs. 10-29)."""
        out = {c.symbol: c.definition for c in self.coefficients.values()}
        out.update({c.symbol: c.definition for c in self.belt_speeds.values()})
        return out

    def energy(self) -> sp.Expr:
        """(T + V) / ((k_I1x + k_I2x) l_I1^2) in dimensionless states, physical parameters."""
        return _scale(self.model, self.model.kinetic_energy() + self.model.potential_energy(),
                      self.states) / (_stiffness_ref(self.model) * self.model.subsystems[0].l[0] ** 2)


def _stiffness_ref(model: MechanicalModel) -> sp.Expr:
    ref = model.subsystems[0]
    return ref.k["1x"] + ref.k["2x"]


def time_scale(model: MechanicalModel) -> sp.Expr:
    """sqrt(m_I2 / (k_I1x + k_I2x)): t = time_scale * tau."""
    return sp.sqrt(model.subsystems[0].m2 / _stiffness_ref(model))


def _scale(model: MechanicalModel, expr: sp.Expr, states: list[sp.Symbol],
           accelerations: list[sp.Symbol] | None = None) -> sp.Expr:
    """Substitute q = L Q (lengths), dq/dt = L Q'/T0, d2q/dt2 = L Q''/T0^2 into expr."""
    L = model.subsystems[0].l[0]
    T0 = time_scale(model)
    n = len(model.q)
    subs = {}
    for i, c in enumerate(model.q):
        scale = 1 if i % 4 == 2 else L
        if accelerations is not None:
            subs[c.diff(t, 2)] = scale * accelerations[i] / T0**2
        subs[c.diff(t)] = scale * states[n + i] / T0
    out = expr.subs(subs)
    return out.subs({c: (1 if i % 4 == 2 else L) * states[i] for i, c in enumerate(model.q)})


def _collect(expr: sp.Expr, states: list[sp.Symbol]) -> dict[sp.Expr, sp.Expr]:
    """Split an expanded expression into {state monomial (1 for constants): coefficient}."""
    groups: dict[sp.Expr, sp.Expr] = {}
    for term in sp.Add.make_args(sp.expand(expr)):
        coeff, mono = term.as_independent(*states, as_Add=False)
        groups[mono] = groups.get(mono, 0) + coeff
    return {m: c for m, c in groups.items() if c != 0}


class _Namer:
    """Gives each collected group a name, re-using one name for equal groups."""

    def __init__(self) -> None:
        self.coefficients: dict[str, Coefficient] = {}

    def name(self, wanted: str, definition: sp.Expr) -> sp.Expr:
        definition = sp.factor(definition)
        if definition.is_number:
            return definition
        for c in self.coefficients.values():
            if (c.name.split("_")[0] == wanted.split("_")[0]
                    and c.definition.free_symbols == definition.free_symbols
                    and sp.cancel(c.definition - definition) == 0):
                return c.symbol
        name, k = wanted, 1
        while name in self.coefficients:
            k += 1
            name = f"{wanted}_{k}"
        sym = sp.Symbol(name, real=True)
        self.coefficients[name] = Coefficient(name, sym, definition)
        return sym


def _paper_name(spec: tuple, label: str) -> str:
    letter, index, _ = spec
    return letter if index is None else f"{letter}_{label}{index}"


def _coupling_name(model: MechanicalModel, j: int, m: int) -> str:
    a, b = model.subsystems[j].label, model.subsystems[m].label
    return f"k_{a}" if model.n == 2 else f"k_{a}_{b}"


def nondimensionalise(eom: EquationsOfMotion) -> DimensionlessSystem:
    """Scale eq. (9) as section 3 does and name the coefficients (eqs. 10-29, 34)."""
    model = eom.model
    labels = [s.label for s in model.subsystems]
    names = state_names(labels)
    states = [sp.Symbol(nm, real=True) for nm in names]
    npos = len(model.q)
    positions, velocities = states[:npos], states[npos:]
    acc = [sp.Symbol("dd" + nm, real=True) for nm in names[:npos]]
    L = model.subsystems[0].l[0]
    T0 = time_scale(model)
    namer = _Namer()
    friction = {F: s for F, s in zip(model.friction_placeholders, model.subsystems)}
    f_funcs = [sp.Function(f"f_{s.label}k") for s in model.subsystems]
    belt = {}
    for s in model.subsystems:
        nm = f"V_{s.label}0"
        belt[nm] = Coefficient(nm, sp.Symbol(nm, real=True), s.v0 * T0 / L)

    accelerations, normals, scaled = [], [], []
    for i, (res, a_i) in enumerate(zip(eom.residuals(), acc)):
        j, role = divmod(i, 4)
        expr = sp.expand(_scale(model, res, states, acc))
        lead = expr.coeff(a_i)
        divided = sp.expand(expr / lead)
        scaled.append(divided)
        rest = divided - a_i
        placeholders = [F for F in model.friction_placeholders if rest.has(F)]
        terms = []
        for mono, coeff in _collect(rest.subs({F: 0 for F in placeholders}), states).items():
            terms.append(_name_term(model, namer, j, role, mono, coeff, states, names) * mono)
        for F in placeholders:
            s = friction[F]
            k = model.subsystems.index(s)
            n_j = _normal_force(model, namer, s, lead, states)
            gain = sp.simplify(-rest.coeff(F) * lead)  # coefficient of F in "lead * rest"
            if gain != 1:
                raise ParameterError(f"friction force {F} enters equation {names[i]} with gain {gain}")
            v = belt[f"V_{s.label}0"].symbol - velocities[4 * k + 3]
            terms.append(-f_funcs[k](v) * n_j * H(n_j))
            normals.append(n_j)
        accelerations.append(_coupling_form(-sp.Add(*terms), namer))
    return DimensionlessSystem(model, positions, velocities, namer.coefficients, belt,
                               accelerations, normals, f_funcs, scaled)


def _name_term(model, namer, j, role, mono, coeff, states, names) -> sp.Expr:
    label = model.subsystems[j].label
    pos = states[: len(model.q)]
    if mono in pos:
        k, term_role = divmod(pos.index(mono), 4)
        if k == j and (role, term_role) in PAPER_GROUPS:
            spec = PAPER_GROUPS[(role, term_role)]
            if (role, term_role) == (2, 2):  # phi_j: c_j3 plus the coupling stiffnesses
                coeff = sp.expand(coeff)
                coupling = sum(coeff.coeff(ks) * ks for ks in model.couplings)
                c3 = namer.name(_paper_name(spec, label), coeff - coupling)
                return c3 + _coupling_sum(model, namer, j, coeff)
            return spec[2] * namer.name(_paper_name(spec, label), spec[2] * coeff)
        if term_role == 2 and role == 2 and k != j:  # -k_j (phi_m): coupling to a neighbour
            return -namer.name(_coupling_name(model, j, k), -coeff)
    if mono == 1 and (role, "const") in PAPER_GROUPS:
        spec = PAPER_GROUPS[(role, "const")]
        return spec[2] * namer.name("f_g", spec[2] * coeff)
    return namer.name(f"p_{names[4 * j + role]}_{monomial_name(mono)}", coeff)


def monomial_name(mono: sp.Expr) -> str:
    """An identifier for a state monomial: ``dX_I2``, ``phi_I_pow2_phi_II`` (phi_I**2*phi_II),
    ``tanh_dX_I2``; ``1`` for the constant."""
    return re.sub(r"\W+", "_", str(mono).replace("**", "_pow")).strip("_")


def _coupling_form(expr: sp.Expr, namer: _Namer) -> sp.Expr:
    """Write the coupling terms as k_j (phi_m - phi_j), the form of eq. (34): on the synchronous
    manifold the difference is exactly zero in floating point, whatever k is.  Only the terms
    holding a coupling are rewritten; the rest keeps its form."""
    for c in namer.coefficients.values():
        if not (c.name.startswith("k_") and expr.has(c.symbol)):
            continue
        args = sp.Add.make_args(expr)
        coupled = sp.expand(sp.Add(*(a for a in args if a.has(c.symbol))))
        part = coupled.coeff(c.symbol)
        rest = sp.Add(*(a for a in args if not a.has(c.symbol)))
        expr = rest + sp.expand(coupled - c.symbol * part) + c.symbol * sp.factor(part)
    return expr


def _coupling_sum(model: MechanicalModel, namer: _Namer, j: int, coeff: sp.Expr) -> sp.Expr:
    """The k_s parts of phi_j's own coefficient, named like the neighbour terms (-k_j phi_m)."""
    out = sp.S.Zero
    for i, ks in enumerate(model.couplings):  # spring i joins subsystems i and i + 1
        if j in (i, i + 1):
            m = i + 1 if j == i else i
            out += namer.name(_coupling_name(model, j, m), coeff.coeff(ks) * ks)
    return out


def _normal_force(model: MechanicalModel, namer: _Namer, s, lead: sp.Expr,
                  states: list[sp.Symbol]) -> sp.Expr:
    """n_j = N_j / lead_j = f_g - (e_j1 Y_j1 - e_j2 phi_j), collected and named (eqs. 28-33)."""
    j = model.subsystems.index(s)
    n_j = sp.expand(_scale(model, s.normal_force, states) / lead)
    out = sp.S.Zero
    for mono, coeff in _collect(n_j, states).items():
        role = "const" if mono == 1 else states.index(mono) - 4 * j
        spec = NORMAL_GROUPS[role]
        out += spec[2] * namer.name(_paper_name(spec, s.label), spec[2] * coeff) * mono
    return out


def physical_to_dimensionless(system: DimensionlessSystem, values: dict[str, float]) -> dict[str, float]:
    """Evaluate eqs. (10)-(29) (and V_j0 when the v_j0 are given) for physical parameters in SI,
    named as in eq. (8)."""
    import math
    from numbers import Real

    known = {p.name: p for p in system.model.parameters}
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise ParameterError(f"unknown physical parameter(s) {unknown}; allowed: {sorted(known)}")
    for name, v in values.items():
        if isinstance(v, bool) or not (isinstance(v, Real) and math.isfinite(v) and v > 0):
            raise ParameterError(f"physical parameter {name}={v!r} is invalid; allowed: a finite number > 0")
    out = {}
    for c in list(system.coefficients.values()) + list(system.belt_speeds.values()):
        needed = sorted(c.definition.free_symbols, key=lambda s: s.name)
        missing = [p.name for p in needed if p.name not in values]
        if missing:
            if c.name.startswith("V_"):
                continue
            raise ParameterError(f"coefficient {c.name} needs physical parameter(s) {missing}")
        f = sp.lambdify(needed, c.definition, modules="math")
        out[c.name] = float(f(*(float(values[p.name]) for p in needed)))
    return out


def rename_coefficients(system: DimensionlessSystem, names: Mapping[str, str]) -> DimensionlessSystem:
    """The same system with some coefficients renamed: ``{found name: chosen name}``.

    Groups eq. (34) has no name for (from extra forces, e.g. viscous damping) are found as
    ``p_<equation state>_<term state>`` (``p_X_I2_dX_I2``); this gives them readable names
    (``{"p_X_I2_dX_I2": "zeta_I"}``).  Paper names can be renamed too.

    Raises
    ------
    stickslip.errors.ModelError
        For an unknown found name, a chosen name that is not an identifier, or one that is
        already a coefficient, belt speed or state name (or chosen twice).
    """
    if not names:
        return system
    if not isinstance(names, Mapping):
        raise ModelError(f"names must map found coefficient names to chosen ones; got {type(names).__name__}")
    unknown = sorted(set(names) - set(system.coefficients))
    if unknown:
        raise ModelError(f"names: no coefficient {unknown} to rename; allowed: {list(system.coefficients)}")
    taken = (set(system.coefficients) - set(names)) | set(system.belt_speeds) | set(system.state_names)
    chosen = list(names.values())
    for new in chosen:
        if not (isinstance(new, str) and new.isidentifier()):
            raise ModelError(f"names: chosen name {new!r} is invalid; allowed: a Python identifier such as 'zeta_I'")
        if new in taken or chosen.count(new) > 1:
            raise ModelError(f"names: chosen name {new!r} is already used (or chosen twice); allowed: a new name")
    subs, coefficients = {}, {}
    for name, c in system.coefficients.items():
        new = names.get(name, name)
        sym = sp.Symbol(new, real=True) if new != name else c.symbol
        subs[c.symbol] = sym
        coefficients[new] = Coefficient(new, sym, c.definition)
    return replace(system, coefficients=coefficients,
                   accelerations=[a.xreplace(subs) for a in system.accelerations],
                   normal_forces=[n.xreplace(subs) for n in system.normal_forces],
                   scaled=[e.xreplace(subs) for e in system.scaled])


def _group_definition(model: MechanicalModel, name, expression) -> sp.Expr:
    """A declared group's definition in the model's physical parameters (matched by name)."""
    known = {p.name: p for p in model.parameters}
    if not (isinstance(name, str) and re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name)):
        raise ModelError(f"groups: name {name!r} is invalid; allowed: an ASCII identifier such as 'kappa'")
    try:
        expr = sp.sympify(expression, locals=known)
    except (sp.SympifyError, TypeError, SyntaxError) as e:
        raise ModelError(f"groups: {name} = {expression!r} is not an expression ({e})") from None
    if not isinstance(expr, sp.Expr):
        raise ModelError(f"groups: {name} = {expression!r} is not an expression; allowed: physical parameters such as 'k_c/k_s'")
    unknown = sorted(s.name for s in expr.free_symbols if s.name not in known)
    if unknown or expr.is_number:
        raise ModelError(f"groups: {name} = {expr} uses unknown symbol(s) {unknown} (or none); allowed: the physical "
                         f"parameters {sorted(known)}")
    return expr.xreplace({s: known[s.name] for s in expr.free_symbols})


def _express(c: Coefficient, declared: list[Coefficient], named: list[Coefficient]) -> sp.Expr | None:
    """A found group as r * g or r * g * k (r a number, g declared, k an already named group), or None."""
    for g in declared:
        ratio = sp.cancel(c.definition / g.definition)
        if ratio.is_number:
            return ratio * g.symbol
        for k in named:
            r = sp.cancel(ratio / k.definition)
            if r.is_number:
                return r * g.symbol * k.symbol
    return None


def declare_groups(system: DimensionlessSystem, groups: Mapping[str, object],
                   reserved: tuple[str, ...] = ()) -> DimensionlessSystem:
    """The same system with declared dimensionless groups in place of the ``p_*`` groups they cover.

    Each found ``p_*`` group that is a rational multiple of a declared group ``g``, or of ``g``
    times a named group (a coupling ``k_j``, ``c_j3``, ...), is replaced by it: a cubic coupling
    spring ``k_c (phi_I - phi_II)**3`` declared as ``{"kappa": "k_c/k_s"}`` gives
    ``-kappa k_I (phi_I - phi_II)**3`` in the phi_I equation of eq. (34) (the binomial multiples
    1, -3, 3, -1 of its eight found groups collected back into the power) and one parameter.

    Parameters
    ----------
    groups : mapping str -> sympy.Expr or str
        Name -> definition in physical parameters (eq. 8's names and ``extra_parameters``).
    reserved : tuple of str
        Other names the model uses (the friction and contact laws' parameters).

    Raises
    ------
    stickslip.errors.ModelError
        A name that is no identifier or already used, an unknown symbol, or a group that covers
        no found group (the message lists the found ones with their definitions).
    """
    if not groups:
        return system
    if not isinstance(groups, Mapping):
        raise ModelError(f"groups must map names to expressions, e.g. {{'kappa': 'k_c/k_s'}}; got {type(groups).__name__}")
    taken = (set(system.coefficients) | set(system.belt_speeds) | set(system.state_names) | set(reserved)
             | {q.name for q in system.model.parameters})
    declared = []
    for name, expression in groups.items():
        if name in taken:
            raise ModelError(f"groups: name {name!r} is already a coefficient, state, law or physical parameter; "
                             "allowed: a new name")
        declared.append(Coefficient(name, sp.Symbol(name, real=True),
                                    _group_definition(system.model, name, expression)))
    found = [c for n, c in system.coefficients.items() if n.startswith("p_")]
    named = [c for n, c in system.coefficients.items() if not n.startswith("p_")]
    subs = {c.symbol: e for c in found if (e := _express(c, declared, named)) is not None}
    unused = [g.name for g in declared if not any(e.has(g.symbol) for e in subs.values())]
    if unused:
        raise ModelError(f"groups {unused} cover none of the found groups "
                         f"{ {c.name: str(c.definition) for c in found} }; allowed: a group each of them is a "
                         f"rational multiple of (alone or times a named group such as k_I)")
    coefficients = {n: c for n, c in system.coefficients.items() if c.symbol not in subs}
    coefficients.update({g.name: g for g in declared})

    def collect(expr: sp.Expr) -> sp.Expr:
        """Only the terms holding a replaced group change; each declared group's part is factored."""
        args = sp.Add.make_args(expr)
        hit = sp.expand(sp.Add(*(a for a in args if a.has(*subs))).xreplace(subs))
        for g in declared:
            part = hit.coeff(g.symbol)
            hit = sp.expand(hit - g.symbol * part) + g.symbol * sp.factor(part)
        return sp.Add(*(a for a in args if not a.has(*subs))) + hit

    return replace(system, coefficients=coefficients,
                   accelerations=[collect(a) if a.has(*subs) else a for a in system.accelerations],
                   normal_forces=[n.xreplace(subs) for n in system.normal_forces],
                   scaled=[e.xreplace(subs) for e in system.scaled])


def to_first_subsystem(system: DimensionlessSystem, j: int) -> dict[sp.Symbol, sp.Symbol]:
    """Subsystem j's states and coefficients -> subsystem I's, for identical subsystems.

    A coefficient maps to the one of subsystem I whose definition (eqs. 10-29) is its own with
    subsystem j's physical parameters replaced by I's (``m_II1`` -> ``m_I1``; extra parameters
    by their label, ``c_II`` -> ``c_I``), or to the number it then is (``d_II1`` -> 1, eq. 34's
    unit coefficients of subsystem I); coefficients with no such partner (a coupling to a
    neighbour subsystem I lacks) are kept.  Used to check the synchronous manifold symbolically.
    """
    labels = [s.label for s in system.model.subsystems]
    source, target = labels[j], labels[0]
    physical = {p.name: p for p in system.model.parameters}
    pattern = re.compile(rf"(?<=_){source}(?=[\d_]|$)")
    phys = {p: physical[new] for name, p in physical.items()
            if (new := pattern.sub(target, name)) != name and new in physical}
    out = {}
    for k in range(len(system.positions) // len(labels)):
        for part in (system.positions, system.velocities):
            out[part[4 * j + k]] = part[k]
    coefficients = list(system.coefficients.values()) + list(system.belt_speeds.values())
    for c in coefficients:
        if not c.definition.has(*phys):
            continue
        wanted = c.definition.xreplace(phys)
        if sp.cancel(wanted).is_number:  # d_II1 = 1 when II's springs and masses are I's
            out[c.symbol] = sp.cancel(wanted)
            continue
        partner = next((o for o in coefficients if o.definition.free_symbols == wanted.free_symbols
                        and (o.definition == wanted or sp.cancel(o.definition - wanted) == 0)), None)
        if partner is not None:
            out[c.symbol] = partner.symbol
    return out
