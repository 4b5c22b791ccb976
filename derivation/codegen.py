"""DimensionlessSystem (or any SymPy ODE) -> CasADi Functions -> ``generated/``.

Writes the serialised CasADi functions (``*.casadi``), one C source and header
(``c/stickslip_model.{c,h}``: the CasADi-generated functions plus fixed-step RK4 time loops,
compiled with a plain C compiler and no CasADi), ``manifest.json`` and ``equations.md``.
Regeneration is deterministic: the same inputs give the same bytes.

Every exported C symbol starts with :data:`PREFIX` (``stickslip_rhs``, ``stickslip_run``,
``stickslip_n_states``, ...); the ``*.casadi`` files and ``manifest["functions"]`` keep the
short names (``rhs``).  The manifest records ``format`` (:data:`derivation.output.FORMAT`),
the sha256 of every other file (``files``) and the options the folder was built with
(``build``), so ``stickslip derive --check`` rebuilds it the same way.
"""
from __future__ import annotations

import filecmp
import hashlib
import json
import os
import re
import sys
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np
import sympy as sp

from stickslip.errors import ModelError
from stickslip.manifest import DEFAULT_BOX
from stickslip.support import check_number
from stickslip.trust import is_trusted, private_cache, record

from .build import validate_ode
from .c_api import DENSE, dense_source, document_header, info_source
from .lanes import LANES, lanes_source, tangent_source
from .tangent_lanes import tangent_lanes_source
from .laws import Laws, stribeck_tanh
from .model import ROMAN, ExtraForces, H
from .nondim import DimensionlessSystem, rename_coefficients
from .nonsmooth import nonsmooth_functions
from .output import FORMAT, MANIFEST, check_target, clear_cache_entry, file_hashes, install_folder, read_manifest

C_NAME = "stickslip_model"
#: Prefix of every exported C symbol.
PREFIX = "stickslip_"
CASADI_MODULES = [{"tanh": ca.tanh, "Indicator": lambda n: ca.if_else(n > 0, 1, 0),
                   "sqrt": ca.sqrt, "exp": ca.exp, "sin": ca.sin, "cos": ca.cos,
                   "Abs": ca.fabs, "sign": ca.sign, "log": ca.log}, "math"]
#: the paper model's box (dimensionless states and velocities): every bounded motion found at k = 0.1
#: stays within |x_i| < 1.5 (RK4 at h = 5e-4 to 1e5 tau, V0 = 0.002 ... 0.08, zero and perturbed
#: starts; the largest, 1.49, on the transient at V0 = 0.002), while a perturbed start's runaway at
#: V0 = 0.02 grows linearly past it under CVODES (the range of Y_I1: 10 over tau in [3e4, 4e4], then
#: ~18 more every 1e4 tau, 117 over [9e4, 1e5])
PAPER_BOX = 10.0
NUMPY_MODULES = [{"Indicator": lambda n: np.where(np.asarray(n) > 0, 1.0, 0.0)}, "numpy"]


@dataclass
class OdeSpec:
    """A first-order ODE x' = f(x, p) in SymPy, ready for code generation."""

    states: list[sp.Symbol]
    rhs: list[sp.Expr]
    parameters: list[sp.Symbol]
    defaults: dict[str, float]
    n_positions: int = 0  # > 0: x = [q, q'] and the equilibria are solved in q only
    description: str = ""
    groups: list[list[str]] | None = None  # equivalent states of identical subsystems
    positive: tuple[str, ...] = ()  # parameters that must be > 0
    box: float = DEFAULT_BOX  # a state component beyond +-box is "unbounded" (the model's stated scale)


def paper_spec(system: DimensionlessSystem, laws: Laws | None = None,
               defaults: dict[str, float] | None = None, box: float = PAPER_BOX) -> OdeSpec:
    """First-order form of eq. (34) with the regularised laws of eqs. (35)-(38); ``box``: the
    model's scale (see :func:`build`)."""
    box = check_number("box", box, low=0, low_open=True, error=ModelError)
    laws = laws or stribeck_tanh()
    acc = []
    for a in system.accelerations:
        a = a.replace(H, lambda n: laws.contact(n))
        for f in system.friction_functions:
            a = a.replace(f, lambda v: laws.friction(v))
        acc.append(a)
    coeffs = sorted((c.symbol for c in system.coefficients.values()), key=_paper_order)
    params = coeffs + list(laws.parameters) + [c.symbol for c in system.belt_speeds.values()]
    free = set().union(*(a.free_symbols for a in acc)) - set(system.states)
    missing = free - set(params)
    if missing:
        raise ModelError(f"accelerations contain unknown symbols {sorted(map(str, missing))}")
    vals = {s.name: v for s, v in laws.parameters.items()}
    vals.update(defaults or {})
    unknown = [p.name for p in params if p.name not in vals]
    if unknown:
        raise ModelError(f"no default value for parameter(s) {unknown}")
    labels = [s.label for s in system.model.subsystems]
    rhs = system.velocities + acc
    return OdeSpec(system.states, rhs, params,
                   {p.name: float(vals[p.name]) for p in params}, len(system.positions),
                   f"{len(labels)} coupled 4-DOF stick-slip systems (paper eq. 34, laws eqs. 35-38)",
                   synchronous_groups(system, rhs), tuple(p.name for p in laws.positive), box)


def synchronous_groups(system: DimensionlessSystem, rhs: list[sp.Expr]) -> list[list[str]] | None:
    """The synchronisation groups of n >= 2 subsystems: one per state role, its members one per
    subsystem (``[X_I1, X_II1, X_III1]``, ...), so the synchronous manifold is x_I = x_II = ...

    Checked symbolically: with every subsystem's states set to subsystem I's and subsystem j's
    coefficients to I's (identical subsystems, :func:`derivation.nondim.to_first_subsystem`),
    dx_j/dtau equals dx_I/dtau, i.e. the manifold is invariant (the couplings k_j (phi_m - phi_j)
    of eq. (34) vanish on it, whatever the chain's k).  None for n = 1 or when the check fails
    (extra forces that are not the same on every subsystem)."""
    from .nondim import to_first_subsystem

    n = len(system.model.subsystems)
    if n < 2:
        return None
    per = len(system.positions) // n
    npos = len(system.positions)
    index = [[part + j * per + i for j in range(n)] for part in (0, npos) for i in range(per)]
    on_manifold = {}
    for j in range(1, n):
        on_manifold.update({s: t for s, t in to_first_subsystem(system, j).items() if s in system.states})
    for j in range(1, n):
        same = {**to_first_subsystem(system, j), **on_manifold}
        for g in index:
            if sp.expand(rhs[g[j]].xreplace(same) - rhs[g[0]].xreplace(on_manifold)) != 0:
                return None
    names = system.state_names
    return [[names[i] for i in g] for g in index]


_PAPER_NAME = re.compile(r"[a-e]_[IVX]+\d|k_[IVX]+(_[IVX]+)?")


def _paper_order(sym: sp.Symbol) -> tuple:
    """Subsystem by subsystem a1 a2 a3 b1 b2 c1 .. c4 d1 d2 e1 e2 k, then f_g, then the extras
    (found ``p_*`` groups and user-chosen names) by name."""
    name = sym.name
    if name == "f_g":
        return (len(ROMAN), "", name)
    if not _PAPER_NAME.fullmatch(name):
        return (len(ROMAN) + 1, "", name)
    letter, _, rest = name.partition("_")
    label = rest.rstrip("0123456789").split("_")[0]
    return (ROMAN.index(label) if label in ROMAN else len(ROMAN), letter, name)


def casadi_functions(spec: OdeSpec) -> dict[str, ca.Function]:
    """rhs, jacobian, rk4_step, tangent_step and the equilibrium residual/Jacobian."""
    nx, npar = len(spec.states), len(spec.parameters)
    if len(spec.rhs) != nx:
        raise ModelError(f"{len(spec.rhs)} right-hand sides for {nx} states")
    x, p, h = ca.SX.sym("x", nx), ca.SX.sym("p", npar), ca.SX.sym("h")
    f_sym = sp.lambdify([spec.states, spec.parameters], spec.rhs, modules=CASADI_MODULES)
    f = ca.vertcat(*[ca.SX(e) for e in f_sym(ca.vertsplit(x), ca.vertsplit(p))])
    rhs = ca.Function("rhs", [x, p], [f], ["x", "p"], ["dx"])
    jac = ca.Function("jacobian", [x, p], [ca.jacobian(f, x)], ["x", "p"], ["J"])

    def rk4(fun, y):
        k1 = fun(y)
        k2 = fun(y + h / 2 * k1)
        k3 = fun(y + h / 2 * k2)
        k4 = fun(y + h * k3)
        return y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    step = ca.Function("rk4_step", [x, p, h], [rk4(lambda y: rhs(y, p), x)],
                       ["x", "p", "h"], ["x_next"])
    Q = ca.SX.sym("Q", nx, nx)
    z = ca.vertcat(x, ca.vec(Q))

    def tangent(y):
        xs, Qs = y[:nx], ca.reshape(y[nx:], nx, nx)
        return ca.vertcat(rhs(xs, p), ca.vec(ca.mtimes(jac(xs, p), Qs)))

    zn = rk4(tangent, z)
    tan = ca.Function("tangent_step", [x, Q, p, h], [zn[:nx], ca.reshape(zn[nx:], nx, nx)],
                      ["x", "Q", "p", "h"], ["x_next", "Q_next"])
    nq = spec.n_positions or nx
    q = ca.SX.sym("q", nq)
    full = ca.vertcat(q, ca.DM.zeros(nx - nq)) if spec.n_positions else q
    r = rhs(full, p)[nx - nq:] if spec.n_positions else rhs(full, p)
    res = ca.Function("equilibrium_residual", [q, p], [r], ["q", "p"], ["r"])
    eqj = ca.Function("equilibrium_jacobian", [q, p], [ca.jacobian(r, q)], ["q", "p"], ["J"])
    return {"rhs": rhs, "jacobian": jac, "rk4_step": step, "tangent_step": tan,
            "equilibrium_residual": res, "equilibrium_jacobian": eqj}


def _prefixed(f: ca.Function, prefix: str) -> ca.Function:
    """The same SX function under the name ``prefix + f.name()`` (its C symbols are prefixed)."""
    args = f.sx_in()
    return ca.Function(prefix + f.name(), args, f.call(args), f.name_in(), f.name_out())


#: The CasADi functions behind a guard: the native library of the time loops (lanes, tangent) is
#: built with -DSS_KERNELS_ONLY and needs only what follows them (a fifth of the compile time).
_KERNELS_ONLY = """#ifndef SS_KERNELS_ONLY  /* the CasADi-generated functions (casadi.external, embedding) */
%s
#else  /* SS_KERNELS_ONLY: what the printed time loops below need of CasADi's preamble */
#include <math.h>
#ifndef casadi_real
#define casadi_real double
#endif
#ifndef CASADI_SYMBOL_EXPORT
#define CASADI_SYMBOL_EXPORT
#endif
#endif  /* SS_KERNELS_ONLY */
"""


def c_source(funcs: dict[str, ca.Function], spec: OdeSpec, prefix: str = PREFIX) -> tuple[str, str]:
    """One C source and header: the CasADi-generated functions (named ``prefix + name``), the RK4
    time loops of :mod:`derivation.lanes` (scalar, lanes, tangent) and :mod:`derivation.tangent_lanes`,
    and from :mod:`derivation.c_api` the dense Jacobians, the model's sizes, names and defaults
    (``prefix + n_states()`` ..., ``PREFIX_N_STATES`` ...) and the header's comments and guard."""
    prefixed = {name: _prefixed(f, prefix) for name, f in funcs.items()}
    with tempfile.TemporaryDirectory() as tmp:
        cwd = os.getcwd()
        os.chdir(tmp)
        try:
            cg = ca.CodeGenerator(f"{C_NAME}.c", {"with_header": True, "casadi_int": "long long int"})
            for f in prefixed.values():
                cg.add(f)
            cg.generate()
            src = Path(f"{C_NAME}.c").read_text()
            hdr = Path(f"{C_NAME}.h").read_text()
        finally:
            os.chdir(cwd)
    src = _KERNELS_ONLY % src + "\n#include <string.h>\n"
    src += lanes_source(spec.states, spec.rhs, spec.parameters, prefix)
    src += tangent_source(spec.states, spec.rhs, spec.parameters, prefix)
    src += tangent_lanes_source(spec.states, spec.rhs, spec.parameters, prefix)
    src += info_source(spec.states, spec.parameters, spec.defaults, prefix, LANES)
    src += dense_source(prefixed, hdr, prefix)
    hdr = document_header(hdr, prefixed, spec.states, spec.parameters, spec.defaults, prefix, LANES)
    return src, hdr


def _signature(f: ca.Function) -> dict:
    return {"inputs": [[f.name_in(i), list(f.size_in(i))] for i in range(f.n_in())],
            "outputs": [[f.name_out(i), list(f.size_out(i))] for i in range(f.n_out())]}


def equations_markdown(spec: OdeSpec) -> str:
    """``equations.md``: the first-order right-hand side in LaTeX and the parameter defaults."""
    lines = [f"# Generated equations\n\n{spec.description}\n",
             "First-order form $x' = f(x, p)$, dimensionless time $\\tau$. Written by "
             "`stickslip derive`; do not edit.\n"]
    for s, e in zip(spec.states, spec.rhs):
        lines.append(f"$$ {sp.latex(s)}' = {sp.latex(e)} $$\n")
    lines.append("\n## Parameters (defaults)\n")
    lines += [f"- ${sp.latex(p)}$ = {spec.defaults[p.name]!r}" for p in spec.parameters]
    return "\n".join(lines) + "\n"


def physical_function(system: DimensionlessSystem, spec: OdeSpec) -> tuple[ca.Function, list[str], list[str]]:
    """``from_physical``: SI parameters of eq. (8) -> the model's coefficients and belt speeds."""
    phys = system.model.parameters
    defs = system.definitions()
    targets = [p for p in spec.parameters if p in defs]
    f = sp.lambdify([phys], [defs[p] for p in targets], modules=CASADI_MODULES)
    x = ca.SX.sym("physical", len(phys))
    out = ca.vertcat(*[ca.SX(e) for e in f(ca.vertsplit(x))])
    fun = ca.Function("from_physical", [x], [out], ["physical"], ["dimensionless"])
    return fun, [p.name for p in phys], [p.name for p in targets]


def _manifest(spec: OdeSpec, funcs: dict[str, ca.Function], src: str, inputs_hash: str, build: dict,
              definitions: dict[str, str] | None, manifest_extra: dict | None) -> dict:
    """The manifest without ``files`` (added once every other file is written)."""
    return {
        "format": FORMAT,
        "description": spec.description,
        "states": [s.name for s in spec.states],
        "n_positions": spec.n_positions,
        "parameters": [p.name for p in spec.parameters],
        "defaults": {p.name: spec.defaults[p.name] for p in spec.parameters},
        "definitions": definitions or {},
        "groups": spec.groups,
        "positive": list(spec.positive),
        "box": spec.box,
        "functions": {name: _signature(f) for name, f in funcs.items()},
        "c": {"source": f"c/{C_NAME}.c", "header": f"c/{C_NAME}.h", "prefix": PREFIX,
              "loops": [f"{PREFIX}run", f"{PREFIX}run_lanes", f"{PREFIX}tangent_run", f"{PREFIX}tangent_run_qr",
                        f"{PREFIX}tangent_run_qr_lanes"],
              "lanes": LANES,
              "sizes": {"n_states": f"{PREFIX}n_states", "n_parameters": f"{PREFIX}n_parameters",
                        "lanes": f"{PREFIX}n_lanes"},
              "names": {"states": f"{PREFIX}state_names", "parameters": f"{PREFIX}parameter_names"},
              "defaults": f"{PREFIX}parameter_defaults",
              "dense": {name: f"{PREFIX}{name}_dense" for name in DENSE if name in funcs}},
        **(manifest_extra or {}),
        "build": build,
        "inputs_hash": inputs_hash,
        "source_hash": hashlib.sha256(src.encode()).hexdigest(),
        "tools": {"casadi": ca.__version__, "sympy": sp.__version__,
                  "python": ".".join(map(str, sys.version_info[:2]))},
    }


def write(spec: OdeSpec, out: Path, inputs_hash: str, definitions: dict[str, str] | None = None,
          extra: dict[str, ca.Function] | None = None, manifest_extra: dict | None = None,
          build: dict | None = None) -> Path:
    """Write the whole generated folder for ``spec`` into ``out``; returns its absolute path.

    ``out`` may be new, empty or a generated model folder (replaced atomically); anything else
    raises :class:`stickslip.errors.OutputError` (see :mod:`derivation.output`).  ``build``
    records how the folder was made (``manifest["build"]``).  The folder is recorded as this
    user's own (:mod:`stickslip.trust`), so its native code may be loaded.
    """
    funcs = casadi_functions(spec)
    funcs.update(extra or {})

    def fill(tmp: Path) -> None:
        (tmp / "c").mkdir()
        for name, f in funcs.items():
            f.save(str(tmp / f"{name}.casadi"))
        src, hdr = c_source(funcs, spec)
        (tmp / "c" / f"{C_NAME}.c").write_text(src)
        (tmp / "c" / f"{C_NAME}.h").write_text(hdr)
        (tmp / "equations.md").write_text(equations_markdown(spec))
        (tmp / "__init__.py").write_text('"""Generated by `stickslip derive`; do not edit."""\n')
        manifest = _manifest(spec, funcs, src, inputs_hash, build or {"generator": "write", "rebuildable": False},
                             definitions, manifest_extra)
        manifest["files"] = file_hashes(tmp)
        (tmp / MANIFEST).write_text(json.dumps(manifest, indent=1, sort_keys=False) + "\n")

    written = install_folder(Path(out), fill)
    record(written, (build or {}).get("generator", "write"))
    return written


def generator_hash() -> str:
    """sha256 of the derivation modules that build a generated folder."""
    h = hashlib.sha256()
    for name in ("model", "lagrange", "nondim", "laws", "lanes", "tangent_lanes", "codegen", "c_api", "output",
                 "nonsmooth"):
        h.update(name.encode() + (Path(__file__).parent / f"{name}.py").read_bytes())
    return h.hexdigest()


def _inputs_hash(build: dict) -> str:
    """sha256 of what generated/ depends on: the generator, section 4's values (the defaults)
    and the build options."""
    from .paper import SECTION4

    h = hashlib.sha256(generator_hash().encode())
    h.update(json.dumps({k: v[0] for k, v in SECTION4.items()}, sort_keys=True).encode())
    h.update(json.dumps(build, sort_keys=True).encode())
    return h.hexdigest()


def build(n: int = 2, *, laws: Laws | None = None, extra_forces: ExtraForces | None = None,
          extra_parameters: tuple = (), defaults: Mapping[str, float] | None = None,
          names: Mapping[str, str] | None = None, groups: Mapping[str, object] | None = None,
          box: float | None = None) -> tuple[DimensionlessSystem, OdeSpec]:
    """Build the model (``build_model``), derive it (eqs. 1, 34) and make its OdeSpec.

    Parameters
    ----------
    n : int
        Number of subsystems in the chain (2: the paper; 1: its ref. [4]).
    laws : derivation.laws.Laws, optional
        Friction and contact laws (default: eqs. 35-38, :func:`derivation.laws.stribeck_tanh`).
    extra_forces : callable, optional
        ``extra_forces(model) -> {coordinate: generalised force}`` added to eq. (3)'s Q, e.g.
        viscous damping ``-c_j dx_j2/dt`` on ``x_j2``; its physical symbols go in
        ``extra_parameters``.  The dimensionless groups they create are found as
        ``p_<equation state>_<term monomial>`` (``p_X_I2_dX_I2``, ``p_phi_I_phi_I_pow3``) unless
        ``groups`` declares them.
    extra_parameters : tuple of sympy.Symbol
        The physical parameters of ``extra_forces`` (inputs of ``from_physical``).
    defaults : mapping str -> float, optional
        Default values by (chosen) name: coefficients section 4 does not give, law parameters.
    names : mapping str -> str, optional
        Readable names for found coefficients, ``{"p_X_I2_dX_I2": "zeta_I"}``
        (:func:`derivation.nondim.rename_coefficients`).
    groups : mapping str -> sympy.Expr or str, optional
        Declared dimensionless groups in physical parameters, ``{"kappa": "k_c/k_s"}``: found
        groups that are rational multiples of one (alone or times a named group such as k_I) are
        written with it (:func:`derivation.nondim.declare_groups`); give its value in ``defaults``.
    box : float, optional
        The model's scale (dimensionless): a state component beyond +-box is "unbounded" (default
        :data:`PAPER_BOX`, 10, measured on the paper's parameters; state another for other laws,
        forces or parameters whose bounded motions reach farther).

    Returns
    -------
    (DimensionlessSystem, OdeSpec)
        Defaults otherwise: section 4's values, k = 0.1 (ours), V0 = 0.002.

    Raises
    ------
    stickslip.errors.ModelError
        Listing at once every coefficient with no default (and its definition).
    """
    from .lagrange import lagrange_equations
    from .model import build_model
    from .nondim import declare_groups, nondimensionalise

    box = PAPER_BOX if box is None else check_number("box", box, low=0, low_open=True, error=ModelError)
    system = nondimensionalise(lagrange_equations(
        build_model(n, extra_forces=extra_forces, extra_parameters=tuple(extra_parameters))))
    reserved = tuple(q.name for q in (laws or stribeck_tanh()).parameters)
    system = rename_coefficients(declare_groups(system, groups or {}, reserved), names or {})
    declared = {(names or {}).get(g, g) for g in (groups or {})}
    return system, paper_spec(system, laws, defaults=_coefficient_defaults(system, defaults, declared), box=box)


def _coefficient_defaults(system: DimensionlessSystem, defaults: Mapping[str, float] | None,
                          declared: set[str] = frozenset()) -> dict:
    """Given defaults first, then section 4's value, k = 0.1, V0 = 0.002 (never for a
    ``declared`` group: its value must be given); the rest of ``defaults`` (friction-law
    parameters) is passed on."""
    from .paper import section4_value

    given = dict(defaults or {})
    values, missing = {}, []
    for name in list(system.coefficients) + list(system.belt_speeds):
        if name in given:
            values[name] = given.pop(name)
        elif name in declared:
            missing.append(name)
        elif name.startswith("k_"):
            values[name] = DEFAULT_COUPLING
        elif name.startswith("V_"):
            values[name] = DEFAULT_BELT_SPEED
        else:
            try:
                values[name] = section4_value(name)
            except KeyError:
                missing.append(name)
    if missing:
        what = "; ".join(f"{m} = {system.coefficients[m].definition}" for m in missing)
        raise ModelError(f"{len(missing)} coefficient(s) have no default: {what}. Pass defaults={{"
                         + ", ".join(f"{m!r}: ..." for m in missing) + "} (or declare the groups they share: "
                         "groups={'kappa': <expression in physical parameters>})")
    values.update(given)
    return values


def _build_record(n: int, laws: Laws | None, extra_forces: ExtraForces | None, extra_parameters: tuple,
                  defaults: Mapping | None, names: Mapping | None, system: DimensionlessSystem,
                  groups: Mapping | None = None, box: float | None = None) -> dict:
    """``manifest["build"]``: the options as data (``groups`` and ``box`` only when given); ``rebuildable``
    when the command line can rebuild them (no Python-defined laws, forces or groups)."""
    v, c = sp.Symbol("v", real=True), sp.Symbol("n", real=True)
    law = None if laws is None else {"friction": str(laws.friction(v)), "contact": str(laws.contact(c)),
                                     "parameters": {p.name: float(x) for p, x in laws.parameters.items()}}
    forces = None if extra_forces is None else {str(q): str(f) for q, f in extra_forces(system.model).items()}
    record = {"generator": "derivation.codegen.derive", "n": n, "laws": law, "extra_forces": forces,
              "extra_parameters": [str(p) for p in extra_parameters],
              "defaults": None if defaults is None else {k: float(x) for k, x in defaults.items()},
              "names": None if names is None else dict(names),
              "rebuildable": laws is None and extra_forces is None and not extra_parameters and not groups}
    if groups:
        record["groups"] = {k: str(v) for k, v in groups.items()}
    if box is not None:
        record["box"] = float(box)
    return record


def derive(out: str | Path, n: int = 2, *, laws: Laws | None = None, extra_forces: ExtraForces | None = None,
           extra_parameters: tuple = (), defaults: Mapping[str, float] | None = None,
           names: Mapping[str, str] | None = None, groups: Mapping[str, object] | None = None,
           box: float | None = None) -> Path:
    """Derive the model (see :func:`build`, same options) and write it to the folder ``out``.

    ``derive(out)`` is the packaged paper model.  ``out`` may be new, empty or a generated
    model folder, which is replaced atomically; anything else raises OutputError.  Returns the
    folder's absolute path; load it with ``stickslip.system.System.load(out)``.
    """
    check_target(Path(out))  # fail before the derivation's work
    system, spec = build(n, laws=laws, extra_forces=extra_forces, extra_parameters=extra_parameters,
                         defaults=defaults, names=names, groups=groups, box=box)
    definitions = {c.name: str(c.definition) for c in system.coefficients.values()}
    definitions.update({c.name: str(c.definition) for c in system.belt_speeds.values()})
    fun, phys, targets = physical_function(system, spec)
    record = _build_record(n, laws, extra_forces, tuple(extra_parameters), defaults, names, system, groups, box)
    dry, dry_info = nonsmooth_functions(system, laws or stribeck_tanh(), spec.parameters, CASADI_MODULES)
    return write(spec, Path(out), _inputs_hash(record), definitions, {"from_physical": fun, **dry},
                 {"physical_parameters": phys, "from_physical_outputs": targets, "nonsmooth": dry_info},
                 build=record)


#: Not given in the paper: our default dimensionless coupling k_I = k_II (see README).
DEFAULT_COUPLING = 0.1
#: The paper's first case (section 5).
DEFAULT_BELT_SPEED = 0.002


def default_out() -> Path:
    """``./generated`` inside a project checkout, else the installed package data folder."""
    here = Path.cwd()
    if (here / "pyproject.toml").exists() and (here / "derivation").is_dir():
        return here / "generated"
    from stickslip.paths import packaged_folder

    return packaged_folder()


def build_system(states, rhs, parameters, description: str = "user model", groups=None,
                 box: float = DEFAULT_BOX):
    """Build a System from any ODE x' = rhs(x, p) given in SymPy, via the same code generator.

    Parameters
    ----------
    states : sequence of sympy.Symbol
        The state variables, in order (distinct).
    rhs : sequence of sympy.Expr
        dx/dtau for each state, in the states and parameters only (no Piecewise).
    parameters : mapping sympy.Symbol -> float
        The parameters (none also a state) with their finite default values.
    description : str
        Shown in the System's repr and manifest.
    groups : sequence of sequences of names, optional
        Equivalent states of identical subsystems, one per subsystem: pairs the swap exchanges (e.g.
        ``[("x1", "x2"), ("y1", "y2")]``; the right-hand side must commute with the swap), or
        n-tuples (``[("x1", "x2", "x3"), ...]``; the synchronous manifold and its transverse subspace
        must be invariant), checked symbolically.  Enables the synchronisation tools (sync error,
        in-/anti-phase splits, transverse exponents).
    box : float
        The model's scale: a state component beyond ±box is "unbounded" (the default ``box`` of
        :func:`stickslip.regime` and :func:`stickslip.attractors`); finite, > 0.

    Returns
    -------
    stickslip.System
        Generated into the cache folder under a hash of the model (once), then loaded.

    Raises
    ------
    stickslip.errors.ModelError
        Naming the bad state, parameter, default or right-hand side (:func:`derivation.build.validate_ode`).
    """
    from stickslip.system import System

    states, rhs, values = validate_ode(states, rhs, parameters)
    params = list(values)
    spec = OdeSpec(states, rhs, params, {p.name: v for p, v in values.items()}, description=str(description),
                   groups=_swap_groups(states, rhs, groups), box=check_number("box", box, low=0, low_open=True, error=ModelError))
    model = repr((spec.states, spec.rhs, params, spec.defaults, spec.description, spec.groups, spec.box))
    key = hashlib.sha256((model + generator_hash()).encode()).hexdigest()[:24]
    folder = private_cache("models") / key
    if not (folder / MANIFEST).is_file() or not is_trusted(folder):
        clear_cache_entry(folder)
        write(spec, folder, key, build={"generator": "derivation.codegen.build_system", "rebuildable": False})
    return System.load(folder)


def _swap_groups(states, rhs, groups) -> list[list[str]] | None:
    """``groups`` as lists of state names, checked: known, disjoint, the same size (one state per
    subsystem), and for pairs f(P x) = P f(x) for the swap P they define (identical subsystems);
    for more members the synchronous manifold (all members equal) is invariant and so is its
    transverse subspace under the Jacobian there (J block-diagonal in the in-phase / transverse
    split, as the swap makes it for two; a chain's ends have one neighbour, so no permutation of
    all subsystems commutes with f)."""
    if groups is None:
        return None
    names = [s.name for s in states]
    lists = [[str(a) for a in g] for g in groups]
    flat = [n for g in lists for n in g]
    if (not lists or any(len(g) < 2 or len(g) != len(lists[0]) for g in lists) or any(n not in names for n in flat)
            or len(set(flat)) != len(flat)):
        raise ModelError(f"groups must be disjoint lists of state names from {names}, one per subsystem and the "
                         f"same number (>= 2) in each; got {groups!r}")
    index = [[names.index(n) for n in g] for g in lists]
    if len(lists[0]) == 2:
        _check_swap(states, rhs, index, lists)
    else:
        _check_manifold(states, rhs, index, lists)
    return lists


def _check_swap(states, rhs, index, pairs) -> None:
    """f(P x) = P f(x) symbolically for the swap P of the pairs ``index``."""
    names = [s.name for s in states]
    perm = list(range(len(states)))
    for a, b in index:
        perm[a], perm[b] = b, a
    swap = {states[i]: states[perm[i]] for i in range(len(states))}
    for i, f in enumerate(rhs):
        if sp.expand(f.subs(swap, simultaneous=True) - rhs[perm[i]]) != 0:
            raise ModelError(f"groups {pairs}: the right-hand side does not commute with the swap (d{names[i]}/dt "
                             f"swapped is not d{names[perm[i]]}/dt); the subsystems are not identical")


def _check_manifold(states, rhs, index, lists) -> None:
    """On x_member = x_first (every group): f_member = f_first, and the Jacobian maps each Helmert
    contrast (1, .., 1, -k, 0, ..) of a group's members to a vector whose members sum to zero and
    which is zero in the ungrouped states (B_s^T J B_a = 0, as ``symmetry.is_equivariant`` checks)."""
    on = {states[i]: states[g[0]] for g in index for i in g[1:]}
    f = [e.xreplace(on) for e in rhs]
    for g, names in zip(index, lists):
        for i, name in zip(g[1:], names[1:]):
            if sp.expand(f[i] - f[g[0]]) != 0:
                raise ModelError(f"groups {lists}: d{name}/dt is not d{names[0]}/dt on the synchronous manifold "
                                 f"(all members equal); the subsystems are not identical")
    J = sp.Matrix(rhs).jacobian(states).xreplace(on)
    alone = [i for i in range(len(states)) if not any(i in g for g in index)]  # ungrouped states
    for g in index:
        for k in range(1, len(g)):
            w = sp.zeros(len(states), 1)
            for i in g[:k]:
                w[i] = 1
            w[g[k]] = -k
            Jw = J * w
            if (any(sp.expand(sum(Jw[i] for i in h)) != 0 for h in index)
                    or any(sp.expand(Jw[i]) != 0 for i in alone)):
                raise ModelError(f"groups {lists}: the Jacobian on the synchronous manifold does not keep its "
                                 f"transverse subspace (the couplings are not symmetric)")


def diff_folders(a: Path, b: Path) -> list[str]:
    """Relative paths that differ, or exist in only one of the two folders."""
    names = lambda root: {p.relative_to(root).as_posix() for p in root.rglob("*")
                          if p.is_file() and "__pycache__" not in p.parts}
    na, nb = names(a), names(b)
    return sorted((na ^ nb) | {n for n in na & nb if not filecmp.cmp(a / n, b / n, shallow=False)})


def build_options(manifest: dict) -> dict:
    """The :func:`derive` options a folder was built with (legacy manifests: n from the states)."""
    record = manifest.get("build")
    if record is None:
        return {"n": len(manifest.get("states", [])) // 8 or 2, "rebuildable": True}
    return record


def modified_files(out: Path, manifest: dict) -> list[str]:
    """Files whose bytes differ from ``manifest["files"]``, are missing, or are not listed."""
    recorded = manifest.get("files")
    if not isinstance(recorded, dict):
        return []
    actual = file_hashes(out)
    return sorted({n for n in recorded if actual.get(n) != recorded[n]} | (set(actual) - set(recorded)))


def check(out: Path) -> list[str]:
    """The files of ``out`` that are stale: edited since written (their sha256 differs from the
    manifest's), or different from a fresh derivation with the options the folder records
    (only when the command line can rebuild them, ``build["rebuildable"]``)."""
    out = Path(out)
    manifest = read_manifest(out)
    if manifest is None:
        raise ModelError(f"{out} holds no generated model (no manifest.json with format {FORMAT!r})")
    stale = set(modified_files(out, manifest))
    options = build_options(manifest)
    if options.get("rebuildable"):
        with tempfile.TemporaryDirectory() as tmp:
            fresh = Path(tmp) / "generated"
            derive(fresh, options.get("n", 2), defaults=options.get("defaults"), names=options.get("names"),
                   box=options.get("box"))
            stale |= set(diff_folders(fresh, out))
    return sorted(stale)


def _derive_command(out: str | None, options: dict) -> str:
    n, box = options.get("n", 2), options.get("box")
    return ("stickslip derive" + (f" --n {n}" if n != 2 else "") + ("" if box is None else f" --box {float(box)!r}")
            + ("" if out is None else f" --out {out}"))


def _cli_check(target: Path, out: str | None) -> int:
    manifest = read_manifest(target)
    if manifest is None:
        print(f"{target} holds no generated model; run `stickslip derive"
              f"{'' if out is None else ' --out ' + str(out)}`", file=sys.stderr)
        return 1
    options = build_options(manifest)
    stale = check(target)
    if stale:
        advice = (f"run `{_derive_command(out, options)}`" if options.get("rebuildable") else
                  "re-run the Python code that derived it (built with Python-defined laws or forces)")
        print(f"{target} is stale: {', '.join(stale)} differ from what was generated; {advice}", file=sys.stderr)
        return 1
    how = ("matches a fresh derivation" if options.get("rebuildable") else
           "files match their recorded hashes (built from Python-defined laws or forces: not rebuilt)")
    print(f"{target}: up to date ({how})")
    return 0


def cli(out: str | None = None, check: bool = False, n: int = 2, box: float | None = None) -> int:
    """``stickslip derive [--check] [--out DIR] [--n N] [--box B]``; 0 on success, 1 when stale."""
    target = Path(out) if out else default_out()
    if box is not None:
        check_number("box", box, low=0, low_open=True, error=ModelError)
    if check:
        if box is not None:
            raise ModelError(f"box={box!r} with --check: the check rebuilds with the folder's recorded options; "
                             f"allowed: --check without --box")
        return _cli_check(target, out)
    differ = [f"{name}={v!r}" for name, v, default in (("n", n, 2), ("box", box, None)) if v != default]
    if differ and out is None:
        raise ModelError(f"{', '.join(differ)} differ(s) from the packaged model (n=2, box {PAPER_BOX:g}): "
                         f"give --out DIR")
    written = derive(target, n, box=box)
    print(f"wrote {written}")
    return 0
