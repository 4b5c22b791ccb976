"""DimensionlessSystem (or any SymPy ODE) -> CasADi Functions -> ``generated/``.

Writes the serialised CasADi functions (``*.casadi``), one C source and header
(``c/stickslip_model.{c,h}``: the CasADi-generated functions plus fixed-step RK4 time loops,
compiled with a plain C compiler and no CasADi), ``manifest.json`` and ``equations.md``.
Regeneration is deterministic: the same inputs give the same bytes.
"""
from __future__ import annotations

import filecmp
import hashlib
import json
import os
import shutil
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np
import sympy as sp

from stickslip.errors import ModelError

from .lanes import LANES, lanes_source, tangent_source
from .laws import Laws, stribeck_tanh
from .nondim import DimensionlessSystem
from .nonsmooth import nonsmooth_functions

C_NAME = "stickslip_model"
CASADI_MODULES = [{"tanh": ca.tanh, "Indicator": lambda n: ca.if_else(n > 0, 1, 0),
                   "sqrt": ca.sqrt, "exp": ca.exp, "sin": ca.sin, "cos": ca.cos,
                   "Abs": ca.fabs, "sign": ca.sign, "log": ca.log}, "math"]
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


def paper_spec(system: DimensionlessSystem, laws: Laws | None = None,
               defaults: dict[str, float] | None = None) -> OdeSpec:
    """First-order form of eq. (34) with the regularised laws of eqs. (35)-(38)."""
    laws = laws or stribeck_tanh()
    from .model import H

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
    per = len(system.states) // len(labels)
    groups = None
    if len(labels) == 2:
        names = system.state_names
        groups = [[names[i], names[i + per // 2]] for i in range(per // 2)]
        groups += [[names[len(names) // 2 + i], names[len(names) // 2 + i + per // 2]]
                   for i in range(per // 2)]
    return OdeSpec(system.states, system.velocities + acc, params,
                   {p.name: float(vals[p.name]) for p in params}, len(system.positions),
                   f"{len(labels)} coupled 4-DOF stick-slip systems (paper eq. 34, laws eqs. 35-38)",
                   groups, tuple(p.name for p in laws.positive))


def _paper_order(sym: sp.Symbol) -> tuple:
    """Subsystem by subsystem a1 a2 a3 b1 b2 c1 .. c4 d1 d2 e1 e2 k, then f_g, then extras."""
    from .model import ROMAN

    name = sym.name
    if name == "f_g":
        return (len(ROMAN), "", name)
    if name.startswith("p_"):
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


_HEADER_EXTRA = """
/* fixed-step RK4 time loops printed from SymPy (derivation/lanes.py) */
long long %(prefix)srun(casadi_real* x, const casadi_real* p, casadi_real h, long long nsteps,
    long long first, long long every, casadi_real* out);
long long %(prefix)srun_lanes(casadi_real* x, const casadi_real* p, casadi_real h, long long nsteps,
    long long first, long long every, casadi_real* out, long long* status);
long long %(prefix)stangent_run(casadi_real* x, casadi_real* Q, const casadi_real* p, casadi_real h,
    long long nsteps);
"""


def c_source(funcs: dict[str, ca.Function], spec: OdeSpec, prefix: str = "stickslip_") -> tuple[str, str]:
    """One C source and header: the CasADi-generated functions and the RK4 time loops of
    :mod:`derivation.lanes` (scalar, lanes, tangent)."""
    with tempfile.TemporaryDirectory() as tmp:
        cwd = os.getcwd()
        os.chdir(tmp)
        try:
            cg = ca.CodeGenerator(f"{C_NAME}.c", {"with_header": True, "casadi_int": "long long int"})
            for name in funcs:
                cg.add(funcs[name])
            cg.generate()
            src = Path(f"{C_NAME}.c").read_text()
            hdr = Path(f"{C_NAME}.h").read_text()
        finally:
            os.chdir(cwd)
    src += "\n#include <string.h>\n"
    src += lanes_source(spec.states, spec.rhs, spec.parameters, prefix)
    src += tangent_source(spec.states, spec.rhs, spec.parameters, prefix)
    guard = "#ifdef __cplusplus\n} /* extern \"C\" */"
    extra = _HEADER_EXTRA % {"prefix": prefix}
    hdr = hdr.replace(guard, extra + "\n" + guard) if guard in hdr else hdr + extra
    return src, hdr


def _signature(f: ca.Function) -> dict:
    return {"inputs": [[f.name_in(i), list(f.size_in(i))] for i in range(f.n_in())],
            "outputs": [[f.name_out(i), list(f.size_out(i))] for i in range(f.n_out())]}


def equations_markdown(spec: OdeSpec) -> str:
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


def write(spec: OdeSpec, out: Path, inputs_hash: str, definitions: dict[str, str] | None = None,
          extra: dict[str, ca.Function] | None = None, manifest_extra: dict | None = None) -> None:
    """Write the whole generated folder for ``spec`` into ``out`` (created or replaced)."""
    funcs = casadi_functions(spec)
    funcs.update(extra or {})
    out = Path(out)
    tmp = Path(tempfile.mkdtemp(prefix=".gen-", dir=out.parent if out.parent.exists() else None))
    try:
        (tmp / "c").mkdir()
        for name, f in funcs.items():
            f.save(str(tmp / f"{name}.casadi"))
        src, hdr = c_source(funcs, spec)
        (tmp / "c" / f"{C_NAME}.c").write_text(src)
        (tmp / "c" / f"{C_NAME}.h").write_text(hdr)
        (tmp / "equations.md").write_text(equations_markdown(spec))
        (tmp / "__init__.py").write_text('"""Generated by `stickslip derive`; do not edit."""\n')
        manifest = {
            "description": spec.description,
            "states": [s.name for s in spec.states],
            "n_positions": spec.n_positions,
            "parameters": [p.name for p in spec.parameters],
            "defaults": {p.name: spec.defaults[p.name] for p in spec.parameters},
            "definitions": definitions or {},
            "groups": spec.groups,
            "positive": list(spec.positive),
            "functions": {name: _signature(f) for name, f in funcs.items()},
            "c": {"source": f"c/{C_NAME}.c", "header": f"c/{C_NAME}.h", "prefix": "stickslip_",
                  "loops": ["stickslip_run", "stickslip_run_lanes", "stickslip_tangent_run"],
                  "lanes": LANES},
            **(manifest_extra or {}),
            "inputs_hash": inputs_hash,
            "source_hash": hashlib.sha256(src.encode()).hexdigest(),
            "tools": {"casadi": ca.__version__, "sympy": sp.__version__,
                      "python": ".".join(map(str, sys.version_info[:2]))},
        }
        (tmp / "manifest.json").write_text(json.dumps(manifest, indent=1, sort_keys=False) + "\n")
        if out.exists():
            shutil.rmtree(out)
        os.chmod(tmp, 0o755)
        os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def generator_hash() -> str:
    """sha256 of the derivation modules that build a generated folder."""
    h = hashlib.sha256()
    for name in ("model", "lagrange", "nondim", "laws", "lanes", "codegen", "nonsmooth"):
        h.update(name.encode() + (Path(__file__).parent / f"{name}.py").read_bytes())
    return h.hexdigest()


def _inputs_hash(**options) -> str:
    """sha256 of what generated/ depends on: the generator, section 4's values (the defaults)
    and the builder options."""
    from .paper import SECTION4

    h = hashlib.sha256(generator_hash().encode())
    h.update(json.dumps({k: v[0] for k, v in SECTION4.items()}, sort_keys=True).encode())
    h.update(json.dumps(options, sort_keys=True).encode())
    return h.hexdigest()


def build(n: int = 2, *, laws: Laws | None = None, extra_forces=None, extra_parameters: tuple = (),
          defaults: dict[str, float] | None = None) -> tuple[DimensionlessSystem, OdeSpec]:
    """Build the model (``build_model``), derive it (eqs. 1, 34) and make its OdeSpec.

    Extension points: ``n`` subsystems, ``laws`` (friction and contact, eqs. 35-38),
    ``extra_forces`` (generalised forces such as viscous damping, with their physical
    ``extra_parameters``) and ``defaults`` for coefficients the paper does not name.
    Defaults otherwise: section 4's values, k = 0.1 (ours), V0 = 0.002.
    """
    from .lagrange import lagrange_equations
    from .model import build_model
    from .nondim import nondimensionalise
    from .paper import section4_value

    system = nondimensionalise(lagrange_equations(
        build_model(n, extra_forces=extra_forces, extra_parameters=tuple(extra_parameters))))
    given = dict(defaults or {})
    values = {}
    for name in list(system.coefficients) + list(system.belt_speeds):
        if name in given:
            values[name] = given.pop(name)
        elif name.startswith("k_"):
            values[name] = DEFAULT_COUPLING
        elif name.startswith("V_"):
            values[name] = DEFAULT_BELT_SPEED
        else:
            try:
                values[name] = section4_value(name)
            except KeyError:
                raise ModelError(f"coefficient {name} has no default: pass defaults={{{name!r}: ...}}") from None
    values.update(given)  # friction-law parameters
    return system, paper_spec(system, laws, defaults=values)


def derive(out: Path, n: int = 2, **options) -> None:
    """Derive the model (see :func:`build`) and write ``out``; ``derive(out)`` is the packaged model."""
    system, spec = build(n, **options)
    definitions = {c.name: str(c.definition) for c in system.coefficients.values()}
    definitions.update({c.name: str(c.definition) for c in system.belt_speeds.values()})
    fun, phys, targets = physical_function(system, spec)
    extra = options.get("extra_forces")
    laws = options.get("laws")
    dry, dry_info = nonsmooth_functions(system, laws or stribeck_tanh(), spec.parameters, CASADI_MODULES)
    key = {"n": n, "laws": None if laws is None else repr(laws.parameters),
           "extra": None if extra is None else repr(extra(system.model)), "defaults": options.get("defaults")}
    write(spec, out, _inputs_hash(**key), definitions, {"from_physical": fun, **dry},
          {"physical_parameters": phys, "from_physical_outputs": targets, "nonsmooth": dry_info})


#: Not given in the paper: our default dimensionless coupling k_I = k_II (see README).
DEFAULT_COUPLING = 0.1
#: The paper's first case (section 5).
DEFAULT_BELT_SPEED = 0.002


def default_out() -> Path:
    """``./generated`` inside a project checkout, else the installed package data folder."""
    here = Path.cwd()
    if (here / "pyproject.toml").exists() and (here / "derivation").is_dir():
        return here / "generated"
    from stickslip.system import packaged_folder

    return packaged_folder()


def diff_folders(a: Path, b: Path) -> list[str]:
    """Relative paths that differ, or exist in only one of the two folders."""
    names = lambda root: {str(p.relative_to(root)) for p in root.rglob("*")
                          if p.is_file() and "__pycache__" not in p.parts}
    na, nb = names(a), names(b)
    return sorted((na ^ nb) | {n for n in na & nb if not filecmp.cmp(a / n, b / n, shallow=False)})


def check(out: Path) -> list[str]:
    """Regenerate into a temporary folder and return the files of ``out`` that are stale."""
    with tempfile.TemporaryDirectory() as tmp:
        fresh = Path(tmp) / "generated"
        derive(fresh)
        return diff_folders(fresh, out)


def cli(out: str | None = None, check: bool = False, n: int = 2) -> int:
    target = Path(out) if out else default_out()
    if check:
        if not (target / "manifest.json").exists():
            print(f"{target} holds no generated model; run `stickslip derive"
                  f"{'' if out is None else ' --out ' + str(out)}`", file=sys.stderr)
            return 1
        stale = globals()["check"](target)
        if stale:
            print(f"{target} is stale: {', '.join(stale)} differ from a fresh derivation; run `stickslip derive"
                  f"{'' if out is None else ' --out ' + str(out)}`", file=sys.stderr)
            return 1
        print(f"{target}: up to date")
        return 0
    if n != 2 and out is None:
        raise ModelError(f"n={n} differs from the packaged model (n=2): give --out DIR")
    derive(target, n)
    print(f"wrote {target}")
    return 0
