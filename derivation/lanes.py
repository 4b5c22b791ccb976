"""SIMD-friendly batched RK4 in C: W trajectories advance in lock-step, lane index innermost.

CasADi generates scalar code (``map`` loops over calls), which compilers do not vectorise
across a batch; this emitter prints the SymPy right-hand side once (common subexpressions
shared) inside a ``#pragma omp simd`` loop over the lanes, so that with ``-fopenmp-simd`` every
operation, ``tanh`` included (glibc's libmvec), runs on a vector register of W trajectories.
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


def lanes_source(states: list[sp.Symbol], rhs: list[sp.Expr], parameters: list[sp.Symbol],
                 prefix: str = "stickslip_") -> str:
    """C text of ``<prefix>run_lanes``: RK4 of LANES trajectories stored as x[state][lane]."""
    names = {s: f"y[{i}][b]" for i, s in enumerate(states)}
    names.update({q: f"p[{j}][b]" for j, q in enumerate(parameters)})
    temps, reduced = sp.cse(rhs, symbols=sp.numbered_symbols("w"), optimizations=None)
    printer = _LanePrinter(names)
    body = [f"    const casadi_real {printer._print(t)} = {printer._print(e)};" for t, e in temps]
    body += [f"    dy[{i}][b] = {printer._print(e)};" for i, e in enumerate(reduced)]
    return _TEMPLATE % {"w": LANES, "nx": len(states), "np": len(parameters), "prefix": prefix,
                        "body": "\n".join(body)}


_TEMPLATE = r"""
/* ---- batched RK4 across %(w)d lanes (emitted by derivation/lanes.py) ------------------------ */
#if defined(SS_SIMD) && defined(__GNUC__) && defined(__x86_64__)
__attribute__((__simd__("notinbranch"))) extern double tanh(double);
#endif
#define SS_W %(w)d
#define SS_NP %(np)d
static inline casadi_real ss_pow2(casadi_real a) { return a * a; }
static inline casadi_real ss_pow3(casadi_real a) { return a * a * a; }
static inline casadi_real ss_pow4(casadi_real a) { return (a * a) * (a * a); }

static void ss_lanes_rhs(casadi_real (*y)[SS_W], const casadi_real (*p)[SS_W], casadi_real (*dy)[SS_W]) {
  int b;
#if defined(SS_SIMD) || defined(SS_SIMD_LOOP)
#pragma omp simd
#endif
  for (b = 0; b < SS_W; ++b) {
%(body)s
  }
}

/* RK4 of SS_W trajectories: x[SS_NX][SS_W] (updated in place), p[SS_NP][SS_W]; the states after
 * steps first, first + every, ... go to out[k][SS_NX][SS_W].  status[b] is 0 or the first step at
 * which lane b became non-finite; returns the largest status. */
CASADI_SYMBOL_EXPORT long long %(prefix)srun_lanes(casadi_real* x, const casadi_real* p, casadi_real h,
    long long nsteps, long long first, long long every, casadi_real* out, long long* status) {
  casadi_real (*y)[SS_W] = (casadi_real (*)[SS_W]) x;
  const casadi_real (*pp)[SS_W] = (const casadi_real (*)[SS_W]) p;
  static const long long block = SS_NX * SS_W;
  casadi_real k1[SS_NX][SS_W], k2[SS_NX][SS_W], k3[SS_NX][SS_W], k4[SS_NX][SS_W], z[SS_NX][SS_W];
  long long s, k = 0, worst = 0;
  int i, b;
  for (b = 0; b < SS_W; ++b) status[b] = 0;
  if (first == 0 && out) { memcpy(out, x, sizeof(casadi_real) * block); k = 1; }
  for (s = 1; s <= nsteps; ++s) {
    ss_lanes_rhs(y, pp, k1);
    for (i = 0; i < SS_NX; ++i) for (b = 0; b < SS_W; ++b) z[i][b] = y[i][b] + h / 2 * k1[i][b];
    ss_lanes_rhs(z, pp, k2);
    for (i = 0; i < SS_NX; ++i) for (b = 0; b < SS_W; ++b) z[i][b] = y[i][b] + h / 2 * k2[i][b];
    ss_lanes_rhs(z, pp, k3);
    for (i = 0; i < SS_NX; ++i) for (b = 0; b < SS_W; ++b) z[i][b] = y[i][b] + h * k3[i][b];
    ss_lanes_rhs(z, pp, k4);
    for (i = 0; i < SS_NX; ++i)
      for (b = 0; b < SS_W; ++b) y[i][b] += h / 6 * (k1[i][b] + 2 * k2[i][b] + 2 * k3[i][b] + k4[i][b]);
    for (b = 0; b < SS_W; ++b) {
      casadi_real sum = 0;
      for (i = 0; i < SS_NX; ++i) sum += y[i][b];
      if (!isfinite(sum) && !status[b]) { status[b] = s; worst = s; }
    }
    if (worst) break;
    if (out && s >= first && (s - first) %% every == 0) {
      memcpy(out + k * block, x, sizeof(casadi_real) * block); ++k;
    }
  }
  return worst;
}
"""
