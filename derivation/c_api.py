"""The C interface around CasADi's generated code: documented header, dense Jacobians, defaults.

:func:`derivation.codegen.c_source` asks CasADi for the functions and their header, and this
module adds what an embedding program needs to use them without reading CasADi's manual:

- an include guard and a comment on every exported function's arguments (CasADi's calling
  convention, each input's and output's shape and storage, the time loops' arguments);
- ``<prefix>jacobian_dense`` and ``<prefix>equilibrium_jacobian_dense``: the Jacobians as dense
  row-major arrays (CasADi's own outputs are compressed-column non-zeros, 38 of 256 for the paper
  model, whose pattern ``<prefix>jacobian_sparsity_out(0)`` returns);
- the parameter defaults as an array and the state and parameter names and indices as macros.
"""
from __future__ import annotations

import re

import casadi as ca
import sympy as sp

#: The CasADi functions that get a dense row-major counterpart ``<prefix><name>_dense``.
DENSE = ("jacobian", "equilibrium_jacobian")

_CASADI_CONVENTION = """
/* ---- how to call the CasADi-generated functions below ---------------------------------------
 * int F(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem):
 *   arg[i]  pointer to input i's non-zeros (F_SZ_ARG entries; set unused ones to NULL),
 *   res[i]  pointer to where output i's non-zeros go (F_SZ_RES entries; NULL skips an output),
 *   iw, w   integer and real work arrays of F_SZ_IW and F_SZ_W entries (NULL when 0),
 *   mem     0 (the functions keep no state); returns 0 on success.
 * Dense vectors and matrices are stored column-major (CasADi's order: entry (i, j) of an
 * n-row matrix at [i + j * n]); a sparse output stores only its non-zeros, column by column, in the
 * pattern F_sparsity_out(i) = {nrow, ncol, colind[0..ncol], row[0..nnz-1]} (the non-zeros of
 * column j are entries colind[j] .. colind[j+1]-1, in rows row[k]); {nrow, ncol, 1} means dense.
 * F_n_in(), F_n_out(), F_name_in(i), F_name_out(i), F_sparsity_in(i), F_default_in(i), F_work(...)
 * and F_checkout/release/incref/decref are CasADi's standard helpers (same meaning for every F). */
"""

_LOOPS = """
/* ---- fixed-step RK4 time loops printed from SymPy (derivation/lanes.py, tangent_lanes.py) ----
 * Plain arrays, no CasADi calling convention; x, p are in the order of the names below; h is the
 * step in dimensionless time; nothing is allocated.  NX = %(PREFIX)sN_STATES, W = %(PREFIX)sN_LANES. */

/* One trajectory: nsteps RK4 steps of x[NX] (updated in place) with parameters p[NP].  When out is
 * not NULL the state after steps first, first + every, first + 2 every, ... (first = 0: the start
 * too) goes to out[k * NX + i], k = 0, 1, ... (room for (nsteps - first) / every + 1 states).
 * Returns 0, or the 1-based step at which the state first became non-finite (it stops there). */
long long %(prefix)srun(casadi_real* x, const casadi_real* p, casadi_real h, long long nsteps,
    long long first, long long every, casadi_real* out);

/* W trajectories in lock-step: x[NX][W] and p[NP][W] (lane b of state i at x[i * W + b]); the
 * records of lanes b < nout go to out[b * stride + k * NX + i] (first, every as for run);
 * status[W] receives 0 or the first non-finite step of each lane; returns the largest status (all
 * lanes stop at the first failure). */
long long %(prefix)srun_lanes(casadi_real* x, const casadi_real* p, casadi_real h, long long nsteps,
    long long first, long long every, casadi_real* out, long long stride, long long nout, long long* status);

/* nsteps RK4 steps of x[NX] and of the tangent matrix Q[NX][NX] (row-major, Q[i * NX + c]:
 * component i of tangent vector c; Q' = J(x) Q), both in place.  Returns 0 or the first
 * non-finite step. */
long long %(prefix)stangent_run(casadi_real* x, casadi_real* Q, const casadi_real* p, casadi_real h,
    long long nsteps);

/* The Benettin loop (Lyapunov exponents) of one trajectory: nsteps RK4 steps of x[NX] and of the
 * first ncol columns of Q[NX][NX] (row-major as for tangent_run), re-orthonormalising the columns
 * [0, split) and [split, ncol) separately (Gram-Schmidt) every *mk steps and after the last one,
 * and adding log|R_cc| to logs[c] (c < ncol; sum / elapsed time = exponent).  perm: NULL, or the
 * permutation of NX states that swaps identical subsystems; then x is projected on the synchronous
 * manifold and the columns below split made antisymmetric (transverse), the others symmetric.
 * *mk (in/out) halves down to 1 while the spread of one re-orthonormalisation's log|R_cc| exceeds
 * spread_max and doubles back towards m below spread_min.  Returns 0, the first non-finite step s,
 * or -s when the tangent vectors degenerated at step s. */
long long %(prefix)stangent_run_qr(casadi_real* x, casadi_real* Q, const casadi_real* p, casadi_real h,
    long long nsteps, long long m, long long* mk, long long ncol, long long split, const long long* perm,
    casadi_real spread_max, casadi_real spread_min, casadi_real* logs);

/* tangent_run_qr for W lanes: x[NX][W], Q[ncol][NX][W] (column c of lane b at Q[(c * NX + i) * W + b]),
 * p[NP][W], logs[ncol][W]; per lane b: mk[b], split[b], project[b] (project when perm is not NULL),
 * and used[c * W + b] (columns that count for the interval and for failure).  status[W]: 0, the
 * first non-finite step, or minus the step at which a used column degenerated.  Returns the number
 * of failed lanes (all stop at the first failure).  With out non-NULL, the states of lanes b < nout
 * after steps first, first + every, ... go to out[b * stride + k * NX + i] (as run_lanes records). */
long long %(prefix)stangent_run_qr_lanes(casadi_real* x, casadi_real* Q, const casadi_real* p, casadi_real h,
    long long nsteps, long long m, long long* mk, long long ncol, const long long* split, const long long* used,
    const long long* perm, const long long* project, casadi_real spread_max, casadi_real spread_min,
    casadi_real* logs, long long* status, long long first, long long every, casadi_real* out, long long stride,
    long long nout);
"""

_INFO = """
/* ---- the model's sizes, names and defaults (derivation/c_api.py) ----------------------------
 * Sizes as macros and as functions (a loader can check the compiled code against its header);
 * names in manifest order, each list NULL-terminated; the index of every name as a macro
 * (%(PREFIX)sX_<state>, %(PREFIX)sP_<parameter>); the defaults in parameter order, also as an
 * initialiser: casadi_real p[%(PREFIX)sN_PARAMETERS] = %(PREFIX)sPARAMETER_DEFAULTS; */
#define %(PREFIX)sN_STATES %(nx)d
#define %(PREFIX)sN_PARAMETERS %(np)d
#define %(PREFIX)sN_LANES %(lanes)d
long long %(prefix)sn_states(void);
long long %(prefix)sn_parameters(void);
long long %(prefix)sn_lanes(void);
extern const char* const %(prefix)sstate_names[%(PREFIX)sN_STATES + 1];
extern const char* const %(prefix)sparameter_names[%(PREFIX)sN_PARAMETERS + 1];
extern const casadi_real %(prefix)sparameter_defaults[%(PREFIX)sN_PARAMETERS];
%(indices)s
#define %(PREFIX)sPARAMETER_DEFAULTS { \\
%(defaults)s}
"""

_INFO_SOURCE = """
/* ---- model sizes, names and defaults (derivation/c_api.py) ---- */
CASADI_SYMBOL_EXPORT long long %(prefix)sn_states(void) { return %(nx)d; }
CASADI_SYMBOL_EXPORT long long %(prefix)sn_parameters(void) { return %(np)d; }
CASADI_SYMBOL_EXPORT long long %(prefix)sn_lanes(void) { return %(lanes)d; }
CASADI_SYMBOL_EXPORT const char* const %(prefix)sstate_names[%(nx)d + 1] = {%(states)s};
CASADI_SYMBOL_EXPORT const char* const %(prefix)sparameter_names[%(np)d + 1] = {%(parameters)s};
CASADI_SYMBOL_EXPORT const casadi_real %(prefix)sparameter_defaults[%(np)d] = {%(values)s};
"""

_DENSE_SOURCE = """
#ifndef SS_KERNELS_ONLY
/* ---- dense row-major copies of sparse outputs (derivation/c_api.py) ---- */
/* out[i * ncol + j] = entry (i, j) of the matrix whose non-zeros nz have CasADi pattern sp */
static void ss_row_major(const casadi_int* sp, const casadi_real* nz, casadi_real* out) {
  casadi_int nrow = sp[0], ncol = sp[1], i, j, k;
  for (k = 0; k < nrow * ncol; ++k) out[k] = 0;
  if (sp[2] == 1) {  /* CasADi's dense shorthand {nrow, ncol, 1}: column-major */
    for (j = 0; j < ncol; ++j) for (i = 0; i < nrow; ++i) out[i * ncol + j] = nz[j * nrow + i];
    return;
  }
  for (j = 0; j < ncol; ++j)
    for (k = sp[2 + j]; k < sp[3 + j]; ++k) out[sp[3 + ncol + k] * ncol + j] = nz[k];
}
%s#endif  /* SS_KERNELS_ONLY */
"""

_DENSE_FUNCTION = """
CASADI_SYMBOL_EXPORT int %(f)s_dense(%(params)s, casadi_real* %(out)s) {
  const casadi_real* arg[%(sz_arg)d] = {%(args)s};
  casadi_real nz[%(nnz)d], w[%(sz_w)d];
  casadi_real* res[%(sz_res)d] = {nz};
  casadi_int iw[%(sz_iw)d];
  int status = %(f)s(arg, res, iw, w, 0);
  if (!status) ss_row_major(%(f)s_sparsity_out(0), nz, %(out)s);
  return status;
}
"""


def _c_string(text: str) -> str:
    """A C string literal: printable ASCII kept, everything else (and " \\ ?) as octal escapes."""
    out = []
    for ch in text:
        if ch.isascii() and ch.isprintable() and ch not in '"\\?':
            out.append(ch)
        else:
            out.extend(f"\\{b:03o}" for b in ch.encode())
    return '"' + "".join(out) + '"'


def _c_names(symbols: list[sp.Symbol]) -> str:
    return ", ".join([_c_string(s.name) for s in symbols] + ["0"])


def _sizes(states: list[sp.Symbol], parameters: list[sp.Symbol], defaults: dict[str, float],
           prefix: str, lanes: int) -> dict:
    """The substitutions of the templates above."""
    P = prefix.upper()
    indices = [f"#define {P}X_{s.name} {i}" for i, s in enumerate(states)]
    indices += [f"#define {P}P_{q.name} {j}" for j, q in enumerate(parameters)]
    values = [repr(float(defaults[q.name])) for q in parameters]
    return {"prefix": prefix, "PREFIX": P, "nx": len(states), "np": len(parameters), "lanes": lanes,
            "states": _c_names(states), "parameters": _c_names(parameters), "values": ", ".join(values),
            "indices": "\n".join(indices),
            "defaults": "".join(f"  {v},  /* {q.name} */ \\\n" for v, q in zip(values, parameters))}


def _work_sizes(header: str, name: str) -> dict[str, int]:
    """F_SZ_ARG, _SZ_RES, _SZ_IW, _SZ_W of the CasADi header (at least 1: C has no empty arrays)."""
    found = dict(re.findall(rf"#define {re.escape(name)}_SZ_(ARG|RES|IW|W) (\d+)", header))
    return {f"sz_{k.lower()}": max(1, int(v)) for k, v in found.items()}


def _storage(f: ca.Function, i: int, out: bool) -> str:
    """``name [n] `` / ``name [n x m] dense column-major`` / ``... sparse: k non-zeros``."""
    sp_ = f.sparsity_out(i) if out else f.sparsity_in(i)
    name = f.name_out(i) if out else f.name_in(i)
    shape = f"[{sp_.size1()}]" if sp_.size2() == 1 else f"[{sp_.size1()} x {sp_.size2()}]"
    if sp_.is_dense():
        return f"{name} {shape}" + ("" if sp_.size2() == 1 else " dense, column-major")
    return f"{name} {shape} sparse: {sp_.nnz()} non-zeros, compressed-column"


def _function_comment(f: ca.Function, dense: bool) -> str:
    lines = [f"/* {f.name()}: CasADi's calling convention (above)."]
    lines += [f" *   arg[{i}] {_storage(f, i, False)}" for i in range(f.n_in())]
    lines += [f" *   res[{i}] {_storage(f, i, True)}" for i in range(f.n_out())]
    if dense:
        lines.append(f" *   a dense row-major copy: {f.name()}_dense (below)")
    return "\n".join(lines) + " */\n"


def _dense_declaration(f: ca.Function) -> str:
    n, m = f.size1_out(0), f.size2_out(0)
    ins = ", ".join(f"{f.name_in(i)}[{f.size1_in(i)}]" for i in range(f.n_in()))
    return (f"/* {f.name()}_dense({ins}, {f.name_out(0)}[{n * m}]): output 0 of {f.name()} as a dense\n"
            f" * row-major {n} x {m} array, {f.name_out(0)}[i * {m} + j] = entry (i, j) (zeros included).\n"
            f" * Returns {f.name()}'s status (0 on success). */\n"
            f"int {f.name()}_dense({_dense_params(f)}, casadi_real* {f.name_out(0)});\n")


def _dense_params(f: ca.Function) -> str:
    return ", ".join(f"const casadi_real* {f.name_in(i)}" for i in range(f.n_in()))


def dense_source(funcs: dict[str, ca.Function], header: str, prefix: str) -> str:
    """C text of ``<f>_dense`` for the functions of :data:`DENSE` in ``funcs`` (already prefixed)."""
    body = ""
    for f in funcs.values():
        if _is_dense_target(f, prefix):
            sizes = _work_sizes(header, f.name())
            args = ", ".join([f.name_in(i) for i in range(f.n_in())] + ["0"] * (sizes["sz_arg"] - f.n_in()))
            body += _DENSE_FUNCTION % dict(sizes, f=f.name(), params=_dense_params(f), out=f.name_out(0),
                                           args=args, nnz=max(1, f.nnz_out(0)))
    return _DENSE_SOURCE % body


def _is_dense_target(f: ca.Function, prefix: str) -> bool:
    return f.name() in [prefix + name for name in DENSE]


def info_source(states: list[sp.Symbol], parameters: list[sp.Symbol], defaults: dict[str, float],
                prefix: str, lanes: int) -> str:
    """C text defining the sizes, names and defaults declared by :func:`document_header`."""
    return _INFO_SOURCE % _sizes(states, parameters, defaults, prefix, lanes)


def document_header(header: str, funcs: dict[str, ca.Function], states: list[sp.Symbol],
                    parameters: list[sp.Symbol], defaults: dict[str, float], prefix: str, lanes: int) -> str:
    """CasADi's header with an include guard, a comment before every CasADi function (its inputs'
    and outputs' shapes and storage), the dense Jacobians, the time loops and the model's sizes,
    names and defaults.  ``funcs`` are the prefixed functions CasADi generated."""
    guard = f"{prefix.upper()}MODEL_H"
    for f in funcs.values():
        decl = f"int {f.name()}(const casadi_real** arg"
        comment = _function_comment(f, _is_dense_target(f, prefix))
        header = header.replace(decl, comment + decl, 1)
    dense = "".join(_dense_declaration(f) for f in funcs.values() if _is_dense_target(f, prefix))
    extra = (("\n/* ---- dense row-major Jacobians (derivation/c_api.py) ---- */\n" + dense if dense else "")
             + _LOOPS % _sizes(states, parameters, defaults, prefix, lanes)
             + _INFO % _sizes(states, parameters, defaults, prefix, lanes))
    close = "#ifdef __cplusplus\n} /* extern \"C\" */"
    header = header.replace(close, extra + "\n" + close) if close in header else header + extra
    first = header.find(f"int {next(iter(funcs.values())).name()}(const casadi_real** arg") if funcs else -1
    if first >= 0:
        start = header.rfind("\n/* ", 0, first)
        header = header[:start] + "\n" + _CASADI_CONVENTION + header[start:]
    return f"#ifndef {guard}\n#define {guard}\n\n{header}\n#endif  /* {guard} */\n"
