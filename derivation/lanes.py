"""RK4 kernels printed from SymPy: one trajectory, and W in lock-step (SIMD, lane innermost).

CasADi generates scalar code (``map`` loops over calls), which compilers do not vectorise
across a batch; this emitter prints the SymPy right-hand side once (common subexpressions
shared) inside a ``#pragma omp simd`` loop over the lanes, so that with ``-fopenmp-simd`` every
operation, ``tanh`` included (``ss_tanh``: one expm1 from glibc's libmvec), runs on a vector
register of W trajectories.  The same printed body with W = 1 is the single run, its tanh
arguments gathered into one vector call (:func:`body_lines`): it equals its lane of the batch bit
for bit (measured on AVX2; not for a tanh nested in another's argument, which the single run
evaluates with the scalar expm1), and CasADi's ``rk4_step`` to round-off.
"""
from __future__ import annotations

import sympy as sp
from sympy.printing.c import C99CodePrinter

from .laws import Indicator

LANES = 8


class _LanePrinter(C99CodePrinter):
    """C99 with states/parameters as lane arrays, small integer powers as products."""

    def __init__(self, names: dict[sp.Symbol, str]) -> None:
        super().__init__()
        self._names = names

    def _print_Symbol(self, expr):
        return self._names.get(expr) or super()._print_Symbol(expr)

    def _print_Pow(self, expr):
        base, exp = expr.as_base_exp()
        if exp.is_Integer and 2 <= exp <= 4:
            return f"ss_pow{int(exp)}({self._print(base)})"  # the base is evaluated once
        if exp == -1:
            return f"(1.0/{self.parenthesize(base, 1000)})"
        return super()._print_Pow(expr)

    def _print_Function(self, expr):
        if isinstance(expr, Indicator):
            return f"(({self._print(expr.args[0])}) > 0 ? 1.0 : 0.0)"
        return super()._print_Function(expr)

    def _print_tanh(self, expr):
        return f"ss_tanh({self._print(expr.args[0])})"


def body_lines(printer: _LanePrinter, exprs: list[sp.Expr], targets: list[str], indent: str = "    ",
               hoist: bool = False) -> list[str]:
    """C statements ``target = expr;`` with common subexpressions as local constants.

    With ``hoist`` (one trajectory), every tanh whose argument holds no tanh is computed in one
    SIMD loop over an array of its arguments, zero-padded to whole vectors of the lanes kernel
    (``SS_TANH_PAD``: 8 with AVX-512, else 4), so that a single trajectory calls the vector
    function the lanes kernel calls, once per evaluation instead of once per tanh."""
    parts = _tanh_split(printer, exprs, targets, indent, "tv[{j}]") if hoist else None
    if parts is None:
        temps, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("w"), optimizations=None)
        return ([f"{indent}const casadi_real {printer._print(t)} = {printer._print(e)};" for t, e in temps]
                + [f"{indent}{t} = {printer._print(e)};" for t, e in zip(targets, reduced)])
    before, args, after = parts
    n = len(args)
    return (before
            + [f"{indent}casadi_real ta[SS_TANH_PAD({n})] = {{{', '.join(args)}}}, tv[SS_TANH_PAD({n})];",
               f"{indent}int j;", _SIMD_PRAGMA.rstrip("\n"),
               f"{indent}for (j = 0; j < SS_TANH_PAD({n}); ++j) tv[j] = ss_tanh(ta[j]);"]
            + after)


def lane_loops(printer: _LanePrinter, exprs: list[sp.Expr], targets: list[str], w: int) -> str:
    """The body of a lanes function: ``target = expr;`` for each lane b < w in SIMD loops.  With
    tanh in ``exprs``, three loops: the tanh arguments of every lane, then every tanh in vector
    calls back to back, then the rest (the common subexpressions the arguments need computed again
    there: cheaper than keeping them across the calls, which clobber every vector register).
    The arithmetic is the same as in one loop, bit for bit; ~11 % less time per batch step (AVX2: 73 -> 65 ns)."""
    loop = f"{_SIMD_PRAGMA}  for (b = 0; b < {w}; ++b) {{\n%s\n  }}\n"
    parts = _tanh_split(printer, exprs, targets, "    ", "tv[{j}][b]", again=True)
    if parts is None:
        return "  int b;\n" + loop % "\n".join(body_lines(printer, exprs, targets))
    first, args, second = parts
    n = len(args)
    return (f"  int b, j;\n  casadi_real ta[{n}][{w}], tv[{n}][{w}];\n"
            + loop % "\n".join(first + [f"    ta[{j}][b] = {a};" for j, a in enumerate(args)])
            + f"  for (j = 0; j < {n}; ++j) {{\n"
            + f"    if (ss_saturated(ta[j], {w})) {{ for (b = 0; b < {w}; ++b) tv[j][b] = copysign(1.0, ta[j][b]); "
            "continue; }\n" + _SIMD_PRAGMA
            + f"    for (b = 0; b < {w}; ++b) tv[j][b] = ss_tanh(ta[j][b]);\n  }}\n"
            + loop % "\n".join(second))


def _tanh_split(printer: _LanePrinter, exprs: list[sp.Expr], targets: list[str], indent: str, slot: str,
                again: bool = False):
    """(statements before the tanh calls, the tanh arguments, statements after them ending with
    the targets), the tanh values named ``slot.format(j=...)``; each block declares only the
    common subexpressions it uses, the second also those of the first when ``again`` (it is in
    another loop).  None without tanh."""
    inner = sorted({t for e in exprs for t in e.atoms(sp.tanh) if not t.args[0].has(sp.tanh)},
                   key=sp.default_sort_key)
    if not inner:
        return None
    slots = [sp.Symbol(f"ss_tv{j}") for j in range(len(inner))]
    printer._names.update({s: slot.format(j=j) for j, s in enumerate(slots)})
    temps, reduced = sp.cse([t.args[0] for t in inner] + [e.xreplace(dict(zip(inner, slots))) for e in exprs],
                            symbols=sp.numbered_symbols("w"), optimizations=None)
    args, rest = reduced[:len(inner)], reduced[len(inner):]

    def used(uses: list[sp.Expr]) -> set:
        need = set().union(*(e.free_symbols for e in uses))
        for t, e in reversed(temps):
            if t in need:
                need |= e.free_symbols
        return need

    first = used(args)
    second = used(rest) - (set() if again else first)

    def lines(need: set) -> list[str]:
        return [f"{indent}const casadi_real {printer._print(t)} = {printer._print(e)};" for t, e in temps if t in need]

    return lines(first), [printer._print(e) for e in args], lines(second) + [
        f"{indent}{t} = {printer._print(e)};" for t, e in zip(targets, rest)]


def lanes_source(states: list[sp.Symbol], rhs: list[sp.Expr], parameters: list[sp.Symbol],
                 prefix: str = "stickslip_") -> str:
    """C text of ``<prefix>run`` (one trajectory) and ``<prefix>run_lanes`` (LANES trajectories
    stored x[state][lane]): RK4 around the SymPy right-hand side printed once."""
    names = {s: f"y[{i}][b]" for i, s in enumerate(states)}
    names.update({q: f"p[{j}][b]" for j, q in enumerate(parameters)})
    targets = [f"dy[{i}][b]" for i in range(len(states))]
    one = "  int b;\n  for (b = 0; b < 1; ++b) {\n%s\n  }\n" % "\n".join(
        body_lines(_LanePrinter(dict(names)), list(rhs), targets, hoist=True))
    kernels = "".join(_KERNEL % {"w": w, "nx": len(states), "body": body}
                      for w, body in ((1, one), (LANES, lane_loops(_LanePrinter(dict(names)), list(rhs), targets, LANES))))
    return _HEADER % {"prefix": prefix} + kernels + _EXPORTS % {"w": LANES, "prefix": prefix}


def jacobian_parts(states: list[sp.Symbol], rhs: list[sp.Expr]) -> tuple[sp.Matrix, list, list, list, list]:
    """J = df/dx and its non-zero entries (i, k), split by what they depend on: numbers (printed
    into J Q as literals), the parameters alone (evaluated once per call) and the states (printed
    with f, sharing its common subexpressions)."""
    n = len(states)
    J = sp.Matrix(rhs).jacobian(states)
    entries = [(i, k) for i in range(n) for k in range(n) if J[i, k] != 0]
    numeric = [ik for ik in entries if J[ik].is_number]
    const = [ik for ik in entries if ik not in numeric and not J[ik].free_symbols & set(states)]
    varying = [ik for ik in entries if ik not in numeric and ik not in const]
    return J, entries, numeric, const, varying


def jq_factors(J: sp.Matrix, numeric: list, const: list, varying: list, printer: _LanePrinter,
               lane: str = "") -> dict:
    """The C text of each non-zero entry (i, k) of J in J Q (:func:`jacobian_parts`' groups): a
    number's literal, ``jc[e]`` or ``jv[e]`` followed by ``lane`` (e.g. ``"[b]"``)."""
    factor = {ik: printer._print(J[ik]) for ik in numeric}
    factor.update({ik: f"jc[{e}]{lane}" for e, ik in enumerate(const)})
    factor.update({ik: f"jv[{e}]{lane}" for e, ik in enumerate(varying)})
    return factor


def tangent_source(states: list[sp.Symbol], rhs: list[sp.Expr], parameters: list[sp.Symbol],
                   prefix: str = "stickslip_") -> str:
    """C text of ``<prefix>tangent_run``: RK4 of x' = f(x) with the tangent matrix
    Q' = J(x) Q (variational equations), Q stored Q[state][column].  J's entries (see
    :func:`jacobian_parts`) go into J Q, a SIMD loop over the columns that computes every row and
    adds each entry straight into the RK4 stage sums (no K arrays: the order of
    ``Q + h/6 (K1 + 2 K2 + 2 K3 + K4)``, left to right).  ``<prefix>tangent_run_qr`` is the whole
    Benettin loop: the same steps with Gram-Schmidt re-orthonormalisation and the log-norm sums in
    C, so Python is called once per record, not once per renormalisation."""
    n = len(states)
    J, entries, numeric, const, varying = jacobian_parts(states, rhs)
    names = {s: f"y[{i}]" for i, s in enumerate(states)}
    names.update({q: f"p[{j}]" for j, q in enumerate(parameters)})
    printer = _LanePrinter(names)
    body = body_lines(printer, list(rhs) + [J[ik] for ik in varying],
                      [f"dy[{i}]" for i in range(n)] + [f"jv[{e}]" for e in range(len(varying))], "  ", hoist=True)
    jc = body_lines(printer, [J[ik] for ik in const], [f"jc[{e}]" for e in range(len(const))], "  ")
    factor = jq_factors(J, numeric, const, varying, printer)
    sizes = {"nx": n, "nc": max(1, len(const)), "nv": max(1, len(varying))}
    stages = "".join(_TANGENT_STAGE % dict(sizes, mode=mode, rows=_jq_columns(n, entries, factor, out))
                     for mode, out in enumerate(_TANGENT_STAGE_OUT))
    return _TANGENT % dict(sizes, nxp=-(-n // 8) * 8, prefix=prefix, body="\n".join(body), jc="\n".join(jc),
                           stages=stages)


#: what stage mode 0 (the first), 1 (the middle two) and 2 (the last) of RK4 do with v, the entry
#: (i, c) of J Zin: S accumulates K1 + 2 K2 + 2 K3, Z is the next stage's tangent matrix, and the
#: last stage adds h/6 (S + K4) to Q.
_TANGENT_STAGE_OUT = ("S[{i}][c] = v; Z[{i}][c] = Zin[{i}][c] + a * v;",  # Zin is Q
                      "S[{i}][c] += 2 * v; Z[{i}][c] = Q[{i}][c] + a * v;",
                      "Q[{i}][c] += a * (S[{i}][c] + v);")


def _jq_columns(n: int, entries: list[tuple[int, int]], factor: dict, out: str) -> str:
    """C lines computing v = (J Zin)[i][c] for every row i of column c (J's entry (i, k) is the C
    text ``factor[i, k]``), each followed by the stage's use of it (``out``)."""
    lines = []
    for i in range(n):
        terms = [f"Zin[{k}][c]" if factor[r, k] == "1" else f"{factor[r, k]} * Zin[{k}][c]"
                 for r, k in entries if r == i]
        lines.append(f"    {{ const casadi_real v = {' + '.join(terms) if terms else '0'}; " + out.format(i=i) + " }")
    return "\n".join(lines)


_TANGENT_STAGE = r"""
/* RK4 stage %(mode)d of the first nc columns of the tangent matrix (see _TANGENT_STAGE_OUT in
 * derivation/lanes.py): v = (J Zin)[i][c]; 0: S = v, Z = Zin + a v (Zin is Q); 1: S += 2 v,
 * Z = Q + a v; 2: Q += a (S + v). */
static inline void ss_tangent_stage%(mode)d(const casadi_real* restrict jc, const casadi_real* restrict jv,
    casadi_real (*restrict Zin)[%(nx)d], int nc, casadi_real a, casadi_real (*restrict Q)[%(nx)d],
    casadi_real (*restrict S)[%(nx)d], casadi_real (*restrict Z)[%(nx)d]) {
  int c;
  (void) Q; (void) Z; (void) jc; (void) jv;
#if defined(SS_SIMD) || defined(SS_SIMD_LOOP)
#pragma omp simd
#endif
  for (c = 0; c < nc; ++c) {
%(rows)s
  }
}
"""

_TANGENT = r"""
/* jc = the entries of J that depend on the parameters alone */
static void ss_tangent_jc(const casadi_real* p, casadi_real* jc) {
%(jc)s
}

/* dy = f(y) and jv = the state-dependent entries of J(y) */
static void ss_tangent_f(const casadi_real* y, const casadi_real* p, casadi_real* dy, casadi_real* jv) {
%(body)s
}
%(stages)s
/* One RK4 step of the state x[NX] and the first nc columns of the tangent matrix Q[NX][NX] (row =
 * state component, column = tangent vector; each column's arithmetic is the same whatever nc), both
 * in place; jc from ss_tangent_jc.  Returns whether x stayed finite. */
static inline int ss_tangent_step(casadi_real* x, casadi_real (*Q)[%(nx)d], const casadi_real* p,
    const casadi_real* jc, casadi_real h, int nc) {
  casadi_real k1[%(nx)d], k2[%(nx)d], k3[%(nx)d], k4[%(nx)d], z[%(nx)d], jv[%(nv)d];
  casadi_real S[%(nx)d][%(nx)d], Z1[%(nx)d][%(nx)d], Z2[%(nx)d][%(nx)d];
  casadi_real sum = 0;
  int i;
  ss_tangent_f(x, p, k1, jv);
  ss_tangent_stage0(jc, jv, Q, nc, h / 2, NULL, S, Z1);
  for (i = 0; i < %(nx)d; ++i) z[i] = x[i] + h / 2 * k1[i];
  ss_tangent_f(z, p, k2, jv);
  ss_tangent_stage1(jc, jv, Z1, nc, h / 2, Q, S, Z2);
  for (i = 0; i < %(nx)d; ++i) z[i] = x[i] + h / 2 * k2[i];
  ss_tangent_f(z, p, k3, jv);
  ss_tangent_stage1(jc, jv, Z2, nc, h, Q, S, Z1);
  for (i = 0; i < %(nx)d; ++i) z[i] = x[i] + h * k3[i];
  ss_tangent_f(z, p, k4, jv);
  ss_tangent_stage2(jc, jv, Z1, nc, h / 6, Q, S, Z2);
  for (i = 0; i < %(nx)d; ++i) {
    x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    sum += x[i];
  }
  return isfinite(sum);
}

/* nsteps RK4 steps of x[NX] and Q[NX][NX] in place (see ss_tangent_step).  Returns 0 or the
 * first non-finite step. */
CASADI_SYMBOL_EXPORT long long %(prefix)stangent_run(casadi_real* x, casadi_real* Qflat,
    const casadi_real* p, casadi_real h, long long nsteps) {
  casadi_real (*Q)[%(nx)d] = (casadi_real (*)[%(nx)d]) Qflat;
  casadi_real jc[%(nc)d];
  long long s;
  ss_tangent_jc(p, jc);
  for (s = 1; s <= nsteps; ++s)
    if (!ss_tangent_step(x, Q, p, jc, h, %(nx)d)) return s;
  return 0;
}

/* a . b over the padded length, in 8 independent partial sums (vectorised, in a fixed order:
 * no fast-math needed) */
static inline casadi_real ss_dot(const casadi_real* a, const casadi_real* b) {
  casadi_real acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int i, k;
  for (i = 0; i < %(nxp)d; i += 8)
    for (k = 0; k < 8; ++k) acc[k] += a[i + k] * b[i + k];
  return ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
}

/* Orthonormalise the columns [c0, c1) of Q by classical Gram-Schmidt, applied to a column a second
 * time when the first pass left it at most 1/sqrt(2) of its norm (Kahan-Parlett's "twice is
 * enough" criterion: orthogonal to round-off however ill-conditioned, like Householder),
 * on a transposed copy padded to %(nxp)d so that every dot product and update is a vector loop;
 * inc[c] = log of the norm column c had after removing the earlier ones (log|R_cc| of Q = Q' R,
 * R_cc > 0).  Returns 0, or 1 when a column had a zero or non-finite norm. */
static int ss_gram_schmidt(casadi_real (*Q)[%(nx)d], int c0, int c1, casadi_real* inc) {
  casadi_real T[%(nx)d][%(nxp)d], d[%(nx)d], norm;
  int i, j, c, pass;
  for (c = c0; c < c1; ++c)
    for (i = 0; i < %(nxp)d; ++i) T[c][i] = i < %(nx)d ? Q[i][c] : 0;
  for (c = c0; c < c1; ++c) {
    casadi_real before = ss_dot(T[c], T[c]), after = before;
    for (pass = 0; pass < 2 && c > c0; ++pass) {
      for (j = c0; j < c; ++j) d[j] = ss_dot(T[j], T[c]);
      for (j = c0; j < c; ++j)
        for (i = 0; i < %(nxp)d; ++i) T[c][i] -= d[j] * T[j][i];
      after = ss_dot(T[c], T[c]);
      if (after > before / 2) break;  /* kept more than 1/sqrt(2) of its norm: orthogonal to round-off */
      before = after;
    }
    norm = sqrt(after);
    if (!(norm > 0) || !isfinite(norm)) return 1;
    for (i = 0; i < %(nxp)d; ++i) T[c][i] /= norm;
    inc[c] = log(norm);
  }
  for (c = c0; c < c1; ++c)
    for (i = 0; i < %(nx)d; ++i) Q[i][c] = T[c][i];
  return 0;
}

/* The Benettin loop in C: nsteps RK4 steps of x[NX] and Q[NX][NX] (row-major, columns = tangent
 * vectors), re-orthonormalising (ss_gram_schmidt) the columns [0, split) and [split, ncol) separately every *mk
 * steps and after the last one, adding log|R_cc| to logs[c].  With perm (the I/II swap of the
 * states, or NULL), x and Q are first projected on the synchronisation manifold:
 * x <- (x + Px) / 2, columns below split antisymmetric (Pv = -v), the others symmetric.  *mk
 * halves (down to 1) while the spread of log|R_cc| of one re-orthonormalisation exceeds
 * spread_max (strongly contracted directions stay resolved in double precision) and doubles back
 * towards m below spread_min.  Returns 0, the first non-finite step s, or -s when the tangent
 * vectors degenerated at step s. */
CASADI_SYMBOL_EXPORT long long %(prefix)stangent_run_qr(casadi_real* x, casadi_real* Qflat,
    const casadi_real* p, casadi_real h, long long nsteps, long long m, long long* mk, long long ncol,
    long long split, const long long* perm, casadi_real spread_max, casadi_real spread_min, casadi_real* logs) {
  casadi_real (*Q)[%(nx)d] = (casadi_real (*)[%(nx)d]) Qflat;
  casadi_real inc[%(nx)d], y[%(nx)d], P[%(nx)d][%(nx)d];
  casadi_real jc[%(nc)d];
  long long s = 0, k, j;
  int i, c;
  ss_tangent_jc(p, jc);
  while (s < nsteps) {
    casadi_real lo = INFINITY, hi = -INFINITY;
    k = nsteps - s < *mk ? nsteps - s : *mk;
    for (j = 1; j <= k; ++j)  /* the whole spectrum with a constant column count (unrolled loops) */
      if (!(ncol == %(nx)d ? ss_tangent_step(x, Q, p, jc, h, %(nx)d) : ss_tangent_step(x, Q, p, jc, h, (int) ncol)))
        return s + j;
    s += k;
    if (perm) {
      for (i = 0; i < %(nx)d; ++i) {
        y[i] = (x[i] + x[perm[i]]) / 2;
        for (c = 0; c < ncol; ++c) P[i][c] = c < split ? (Q[i][c] - Q[perm[i]][c]) / 2 : (Q[i][c] + Q[perm[i]][c]) / 2;
      }
      for (i = 0; i < %(nx)d; ++i) { x[i] = y[i]; for (c = 0; c < ncol; ++c) Q[i][c] = P[i][c]; }
    }
    if (ss_gram_schmidt(Q, 0, (int) split, inc) || ss_gram_schmidt(Q, (int) split, (int) ncol, inc)) return -s;
    for (c = 0; c < ncol; ++c) {
      logs[c] += inc[c];
      lo = inc[c] < lo ? inc[c] : lo;
      hi = inc[c] > hi ? inc[c] : hi;
    }
    if (hi - lo > spread_max && *mk > 1) *mk /= 2;
    else if (hi - lo < spread_min && *mk < m) *mk = 2 * *mk < m ? 2 * *mk : m;
  }
  return 0;
}
"""


_HEADER = r"""
/* ---- RK4 kernels printed from SymPy (emitted by derivation/lanes.py) ------------------------
 * W trajectories advance in lock-step, stored x[state][lane]; W = 1 is the scalar run. */
#if defined(SS_SIMD) && defined(__GNUC__) && defined(__x86_64__)
__attribute__((__simd__("notinbranch"))) extern double expm1(double);
#endif
/* tanh(a) = -t / (t + 2) with t = expm1(-2 min(|a|, 20)), sign of a: within 4 ulp of tanh (4.5e-16
 * relative, where tanh is near +-1; libmvec's own vector tanh: 2 ulp), exactly +-1 for |a| >= 20
 * (tanh rounds to 1 in double from 19.07), NaN for NaN.  Inside a SIMD loop that is one call of
 * libmvec's vector expm1, about half the cost of its vector tanh on AVX2.  The clamp keeps expm1 off its scalar path
 * (|a| > ~354); its bound is a variable so that GCC cannot fold expm1(-40) and move the clamp
 * after the call. */
casadi_real %(prefix)stanh_bound = 20;
static inline casadi_real ss_tanh(casadi_real a) {
  const casadi_real m = fabs(a) > %(prefix)stanh_bound ? %(prefix)stanh_bound : fabs(a);
  const casadi_real t = expm1(-2 * m);
  return copysign(-t / (t + 2), a);
}
/* Whether every one of a[0..n) has |a| >= the clamp: then each ss_tanh is exactly +-1 = copysign(1, a)
 * and the lanes kernels skip the vector call (the same bits; NaN is never saturated).  The contact
 * laws' arguments are, nearly always, and the friction laws' while every lane slips.  The
 * one-trajectory loops do not test (their four arguments rarely all are: the branch cost more). */
static inline int ss_saturated(const casadi_real* a, int n) {
  int j, all = %(prefix)stanh_bound >= 19.1;  /* a smaller clamp would not give exactly +-1 */
  for (j = 0; j < n; ++j) all &= fabs(a[j]) >= %(prefix)stanh_bound;
  return all;
}
/* the one-trajectory loops pad their array of tanh arguments to whole vectors of the lanes kernel */
#if defined(__AVX512F__)
#define SS_TANH_PAD(n) (((n) + 7) / 8 * 8)
#else
#define SS_TANH_PAD(n) (((n) + 3) / 4 * 4)
#endif
static inline casadi_real ss_pow2(casadi_real a) { return a * a; }
static inline casadi_real ss_pow3(casadi_real a) { return a * a * a; }
static inline casadi_real ss_pow4(casadi_real a) { return (a * a) * (a * a); }
"""

_SIMD_PRAGMA = "#if defined(SS_SIMD) || defined(SS_SIMD_LOOP)\n#pragma omp simd\n#endif\n"

_KERNEL = r"""
static void ss_rhs_%(w)d(casadi_real (*y)[%(w)d], const casadi_real (*p)[%(w)d], casadi_real (*dy)[%(w)d]) {
%(body)s}

/* Record the first nout lanes of y[NX][%(w)d] as out[b * stride + k * NX + i] (each lane's record
 * contiguous, the padding lanes of a partial batch not at all). */
static inline void ss_record_%(w)d(casadi_real (*y)[%(w)d], casadi_real* out, long long k, long long stride,
    long long nout) {
  long long b;
  int i;
  for (b = 0; b < nout; ++b)
    for (i = 0; i < %(nx)d; ++i) out[b * stride + k * %(nx)d + i] = y[i][b];
}

/* RK4 of %(w)d trajectories: x[NX][%(w)d] (updated in place), p[NP][%(w)d]; the states of lanes
 * b < nout after steps first, first + every, ... go to out[b * stride + k * NX + i], k = 0, 1, ...
 * status[b] is 0 or the first step at which lane b became non-finite; returns the largest status. */
static long long ss_run_%(w)d(casadi_real* x, const casadi_real* p, casadi_real h, long long nsteps,
    long long first, long long every, casadi_real* out, long long stride, long long nout, long long* status) {
  casadi_real (*y)[%(w)d] = (casadi_real (*)[%(w)d]) x;
  const casadi_real (*pp)[%(w)d] = (const casadi_real (*)[%(w)d]) p;
  casadi_real k1[%(nx)d][%(w)d], k2[%(nx)d][%(w)d], k3[%(nx)d][%(w)d], k4[%(nx)d][%(w)d], z[%(nx)d][%(w)d];
  long long s, k = 0, worst = 0;
  int i, b;
  for (b = 0; b < %(w)d; ++b) status[b] = 0;
  if (first == 0 && out) { ss_record_%(w)d(y, out, 0, stride, nout); k = 1; }
  for (s = 1; s <= nsteps; ++s) {
    ss_rhs_%(w)d(y, pp, k1);
    for (i = 0; i < %(nx)d; ++i) for (b = 0; b < %(w)d; ++b) z[i][b] = y[i][b] + h / 2 * k1[i][b];
    ss_rhs_%(w)d(z, pp, k2);
    for (i = 0; i < %(nx)d; ++i) for (b = 0; b < %(w)d; ++b) z[i][b] = y[i][b] + h / 2 * k2[i][b];
    ss_rhs_%(w)d(z, pp, k3);
    for (i = 0; i < %(nx)d; ++i) for (b = 0; b < %(w)d; ++b) z[i][b] = y[i][b] + h * k3[i][b];
    ss_rhs_%(w)d(z, pp, k4);
    for (i = 0; i < %(nx)d; ++i)
      for (b = 0; b < %(w)d; ++b) y[i][b] += h / 6 * (k1[i][b] + 2 * k2[i][b] + 2 * k3[i][b] + k4[i][b]);
    for (b = 0; b < %(w)d; ++b) {
      casadi_real sum = 0;
      for (i = 0; i < %(nx)d; ++i) sum += y[i][b];
      if (!isfinite(sum) && !status[b]) { status[b] = s; worst = s; }
    }
    if (worst) break;
    if (out && s >= first && (s - first) %% every == 0) { ss_record_%(w)d(y, out, k, stride, nout); ++k; }
  }
  return worst;
}
"""

_EXPORTS = r"""
/* One trajectory: x[NX] in place; states after steps first, first + every, ... to out[k][NX].
 * Returns 0 or the 1-based step at which the state first became non-finite. */
CASADI_SYMBOL_EXPORT long long %(prefix)srun(casadi_real* x, const casadi_real* p, casadi_real h,
    long long nsteps, long long first, long long every, casadi_real* out) {
  long long status;
  return ss_run_1(x, p, h, nsteps, first, every, out, 0, 1, &status);
}

/* LANES trajectories at once (see ss_run_%(w)d): lane b < nout records to out[b * stride + ...]. */
CASADI_SYMBOL_EXPORT long long %(prefix)srun_lanes(casadi_real* x, const casadi_real* p, casadi_real h,
    long long nsteps, long long first, long long every, casadi_real* out, long long stride, long long nout,
    long long* status) {
  return ss_run_%(w)d(x, p, h, nsteps, first, every, out, stride, nout, status);
}
"""
