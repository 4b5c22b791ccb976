"""The Benettin loop of W trajectories in lock-step, printed from SymPy (issue 13).

``<prefix>tangent_run_qr_lanes`` does per lane what ``<prefix>tangent_run_qr``
(:func:`derivation.lanes.tangent_source`) does for one trajectory: RK4 of x' = f(x) and
Q' = J(x) Q, Gram-Schmidt re-orthonormalisation (in two column groups, a column projected twice
when the first pass left it at most 1/sqrt(2) of its norm), the
optional projection on the synchronisation manifold, log|R_cc| sums and the adaptive interval.
The state is stored x[state][lane], the tangent vectors Q[column][state][lane] (the first ``ncol``
columns contiguous, ``ncol`` chosen at run time), so every operation, J's entries and the dot
products of the Gram-Schmidt included, is a loop over the W lanes (one AVX-512 register).

Every lane keeps its own interval ``mk[b]`` and re-orthonormalisation times, and only the
columns marked ``used`` decide its interval and its failure: a lane's numbers do not depend on
the other lanes of its block, nor on extra columns it carries for them.
"""
from __future__ import annotations

import sympy as sp

from .lanes import LANES, _LanePrinter, body_lines, jacobian_parts, jq_factors, lane_loops


def tangent_lanes_source(states: list[sp.Symbol], rhs: list[sp.Expr], parameters: list[sp.Symbol],
                         prefix: str = "stickslip_") -> str:
    """C text of ``<prefix>tangent_run_qr_lanes`` for LANES trajectories.

    J = df/dx is split by what its non-zero entries depend on (:func:`derivation.lanes.jacobian_parts`):
    numbers are printed into J Q as literals, entries of the parameters alone (``jc``) are evaluated
    once per call, and the state-dependent ones (``jv``, the friction terms) are printed with f
    (shared common subexpressions) inside a SIMD loop over the lanes.  J Q is then computed two columns per SIMD
    loop over the lanes (J's entries loaded once for both), each entry going straight into the
    RK4 stage sums (no K array)."""
    n = len(states)
    J, entries, numeric, const, varying = jacobian_parts(states, rhs)
    names = {s: f"y[{i}][b]" for i, s in enumerate(states)}
    names.update({q: f"p[{j}][b]" for j, q in enumerate(parameters)})
    printer = _LanePrinter(names)
    body = lane_loops(printer, list(rhs) + [J[ik] for ik in varying],
                      [f"dy[{i}][b]" for i in range(n)] + [f"jv[{e}][b]" for e in range(len(varying))], LANES)
    jc = "\n".join(body_lines(printer, [J[ik] for ik in const], [f"jc[{e}][b]" for e in range(len(const))]))
    factor = jq_factors(J, numeric, const, varying, printer, "[b]")
    sizes = {"w": LANES, "nx": n, "nc": max(1, len(const)), "nv": max(1, len(varying))}
    stages = "".join(_STAGE % dict(sizes, mode=mode, pair=_jq_rows(n, entries, factor, ("c", "c + 1"), out),
                                   one=_jq_rows(n, entries, factor, ("c",), out))
                     for mode, out in enumerate(_STAGE_OUT))
    return _SOURCE % dict(sizes, prefix=prefix, body=body, jc=jc, stages=stages)


#: what stage mode 0 (the first), 1 (the middle two) and 2 (the last) of RK4 do with v, an entry
#: (c, i) of J Q: S accumulates K1 + 2 K2 + 2 K3 (left to right, as ss_tangent_step adds), Z is the
#: next stage's tangent matrix, and the last stage adds h/6 (S + K4) to Q.
_STAGE_OUT = ("S[{c}][{i}][b] = v; Z[{c}][{i}][b] = Zin[{c}][{i}][b] + a * v;",  # Zin is Q
              "S[{c}][{i}][b] += 2 * v; Z[{c}][{i}][b] = Q[{c}][{i}][b] + a * v;",
              "Q[{c}][{i}][b] += a * (S[{c}][{i}][b] + v);")


def _jq_rows(n: int, entries: list[tuple[int, int]], factor: dict, cols: tuple[str, ...], out: str) -> str:
    """C lines computing v = (J Q)[i][c] for every row i and column c in ``cols`` (J's entry
    (i, k) is the C text ``factor[i, k]``), each followed by the stage's use of it (``out``)."""
    lines = []
    for c in cols:
        for i in range(n):
            terms = [f"Zin[{c}][{k}][b]" if factor[r, k] == "1" else f"{factor[r, k]} * Zin[{c}][{k}][b]"
                     for r, k in entries if r == i]
            lines.append(f"      {{ const casadi_real v = {' + '.join(terms) if terms else '0'}; "
                         + out.format(c=c, i=i) + " }")
    return "\n".join(lines)


_STAGE = r"""
/* RK4 stage %(mode)d of the tangent matrix: v = (J Zin)[c][i] for the first ncol columns, then
 * (see _STAGE_OUT in derivation/tangent_lanes.py) %(mode)d = 0: S = v, Z = Zin + a v (Zin is Q, Q
 * unused); 1: S += 2 v, Z = Q + a v; 2: Q += a (S + v). */
static void ss_tangent_stage%(mode)d_lanes(const casadi_real (*restrict jc)[%(w)d],
    const casadi_real (*restrict jv)[%(w)d], const casadi_real (*restrict Zin)[%(nx)d][%(w)d], int ncol, casadi_real a, casadi_real (*restrict Q)[%(nx)d][%(w)d],
    casadi_real (*restrict S)[%(nx)d][%(w)d], casadi_real (*restrict Z)[%(nx)d][%(w)d]) {
  int b, c;
  (void) Q; (void) Z; (void) jc; (void) jv;
  for (c = 0; c + 1 < ncol; c += 2) {
    SS_LANE_LOOP
    for (b = 0; b < %(w)d; ++b) {
%(pair)s
    }
  }
  if (c < ncol) {
    SS_LANE_LOOP
    for (b = 0; b < %(w)d; ++b) {
%(one)s
    }
  }
}
"""


_SOURCE = r"""
/* ---- the Benettin loop of %(w)d trajectories in lock-step (derivation/tangent_lanes.py) ----
 * x[NX][W], Q[ncol][NX][W] (column c of lane b is Q[c][.][b]), p[NP][W]. */
#if defined(SS_SIMD) || defined(SS_SIMD_LOOP)
#define SS_LANE_LOOP _Pragma("omp simd")
#else
#define SS_LANE_LOOP
#endif

/* jc = the entries of J that depend on the parameters alone, per lane */
static void ss_tangent_jc_lanes(const casadi_real (*restrict p)[%(w)d], casadi_real (*restrict jc)[%(w)d]) {
  int b;
  SS_LANE_LOOP
  for (b = 0; b < %(w)d; ++b) {
%(jc)s
  }
}

/* dy = f(y) and jv = the state-dependent entries of J(y), per lane, in ss_rhs_8's three loops */
static void ss_tangent_f_lanes(const casadi_real (*restrict y)[%(w)d], const casadi_real (*restrict p)[%(w)d],
    casadi_real (*restrict dy)[%(w)d], casadi_real (*restrict jv)[%(w)d]) {
%(body)s}
%(stages)s
/* One RK4 step of x and the first ncol columns of Q in place, in the order of ss_tangent_step
 * (K1 + 2 K2 + 2 K3 + K4 summed left to right).  bad[b]: lane b's state is not finite; returns
 * whether any is. */
static int ss_tangent_step_lanes(casadi_real (*x)[%(w)d], casadi_real (*Q)[%(nx)d][%(w)d],
    const casadi_real (*p)[%(w)d], const casadi_real (*jc)[%(w)d], casadi_real h, int ncol, int* bad) {
  casadi_real k1[%(nx)d][%(w)d], k2[%(nx)d][%(w)d], k3[%(nx)d][%(w)d], k4[%(nx)d][%(w)d], z[%(nx)d][%(w)d];
  casadi_real jv[%(nv)d][%(w)d], Z1[%(nx)d][%(nx)d][%(w)d], Z2[%(nx)d][%(nx)d][%(w)d], S[%(nx)d][%(nx)d][%(w)d];
  int i, b, any = 0;
  ss_tangent_f_lanes(x, p, k1, jv);
  ss_tangent_stage0_lanes(jc, jv, Q, ncol, h / 2, NULL, S, Z1);
  for (i = 0; i < %(nx)d; ++i) for (b = 0; b < %(w)d; ++b) z[i][b] = x[i][b] + h / 2 * k1[i][b];
  ss_tangent_f_lanes(z, p, k2, jv);
  ss_tangent_stage1_lanes(jc, jv, Z1, ncol, h / 2, Q, S, Z2);
  for (i = 0; i < %(nx)d; ++i) for (b = 0; b < %(w)d; ++b) z[i][b] = x[i][b] + h / 2 * k2[i][b];
  ss_tangent_f_lanes(z, p, k3, jv);
  ss_tangent_stage1_lanes(jc, jv, Z2, ncol, h, Q, S, Z1);
  for (i = 0; i < %(nx)d; ++i) for (b = 0; b < %(w)d; ++b) z[i][b] = x[i][b] + h * k3[i][b];
  ss_tangent_f_lanes(z, p, k4, jv);
  ss_tangent_stage2_lanes(jc, jv, Z1, ncol, h / 6, Q, S, Z2);
  for (i = 0; i < %(nx)d; ++i)
    for (b = 0; b < %(w)d; ++b) x[i][b] += h / 6 * (k1[i][b] + 2 * k2[i][b] + 2 * k3[i][b] + k4[i][b]);
  for (b = 0; b < %(w)d; ++b) {
    casadi_real sum = 0;
    for (i = 0; i < %(nx)d; ++i) sum += x[i][b];
    bad[b] = !isfinite(sum);
    any |= bad[b];
  }
  return any;
}

/* d[b] = a[.][b] . v[.][b], in ss_dot's order (8 partial sums over i mod 8, summed as a tree). */
static inline void ss_dot_lanes(casadi_real (*a)[%(w)d], casadi_real (*v)[%(w)d], casadi_real* d) {
  casadi_real acc[8][%(w)d];
  int i, k, b;
  for (k = 0; k < 8; ++k) for (b = 0; b < %(w)d; ++b) acc[k][b] = 0;
  for (i = 0; i < %(nx)d; ++i) for (b = 0; b < %(w)d; ++b) acc[i & 7][b] += a[i][b] * v[i][b];
  for (b = 0; b < %(w)d; ++b)
    d[b] = ((acc[0][b] + acc[4][b]) + (acc[1][b] + acc[5][b])) + ((acc[2][b] + acc[6][b]) + (acc[3][b] + acc[7][b]));
}

/* ss_gram_schmidt for the lanes with due[b]: the columns [0, split[b]) and [split[b], ncol)
 * orthonormalised separately (classical Gram-Schmidt, a second pass for a lane's column that
 * kept at most 1/sqrt(2) of its norm), other lanes untouched;
 * inc[c][b] = log|R_cc|.  bad[b]: a used column of lane b had a zero or non-finite norm. */
static void ss_gram_schmidt_lanes(casadi_real (*Q)[%(nx)d][%(w)d], int ncol, const long long* split,
    const long long* used, const int* due, casadi_real (*inc)[%(w)d], int* bad) {
  casadi_real d[%(nx)d][%(w)d], norm[%(w)d], before[%(w)d];
  int act[%(w)d], again[%(w)d];
  int i, j, c, b, pass, any;
  for (c = 0; c < ncol; ++c) {
    ss_dot_lanes(Q[c], Q[c], norm);
    for (b = 0, any = 0; b < %(w)d; ++b) { again[b] = due[b] && c > 0 && c != split[b]; any |= again[b]; }
    for (pass = 0; pass < 2 && any; ++pass) {
      for (j = 0; j < c; ++j) ss_dot_lanes(Q[j], Q[c], d[j]);
      for (j = 0; j < c; ++j) {
        for (b = 0; b < %(w)d; ++b) act[b] = again[b] && ((j < split[b]) == (c < split[b]));
        for (i = 0; i < %(nx)d; ++i)
          for (b = 0; b < %(w)d; ++b) Q[c][i][b] = act[b] ? Q[c][i][b] - d[j][b] * Q[j][i][b] : Q[c][i][b];
      }
      for (b = 0; b < %(w)d; ++b) before[b] = norm[b];
      ss_dot_lanes(Q[c], Q[c], norm);
      for (b = 0, any = 0; b < %(w)d; ++b) { again[b] = again[b] && !(norm[b] > before[b] / 2); any |= again[b]; }
    }
    for (b = 0; b < %(w)d; ++b) {
      norm[b] = sqrt(norm[b]);
      act[b] = due[b] && norm[b] > 0 && isfinite(norm[b]);
      if (due[b] && !act[b] && used[c * %(w)d + b]) bad[b] = 1;
    }
    for (i = 0; i < %(nx)d; ++i)
      for (b = 0; b < %(w)d; ++b) Q[c][i][b] = act[b] ? Q[c][i][b] / norm[b] : Q[c][i][b];
    for (b = 0; b < %(w)d; ++b) inc[c][b] = act[b] ? log(norm[b]) : 0;
  }
}

/* x <- (x + Px) / 2 and the columns below split[b] antisymmetric, the others symmetric, for the
 * lanes with due[b] and project[b] (ss_tangent_run_qr's projection; perm = the I/II swap). */
static void ss_project_lanes(casadi_real (*x)[%(w)d], casadi_real (*Q)[%(nx)d][%(w)d], int ncol,
    const long long* perm, const long long* split, const long long* project, const int* due) {
  casadi_real y[%(nx)d][%(w)d], P[%(nx)d][%(nx)d][%(w)d];
  int i, c, b;
  for (i = 0; i < %(nx)d; ++i) {
    for (b = 0; b < %(w)d; ++b) y[i][b] = (x[i][b] + x[perm[i]][b]) / 2;
    for (c = 0; c < ncol; ++c)
      for (b = 0; b < %(w)d; ++b)
        P[c][i][b] = c < split[b] ? (Q[c][i][b] - Q[c][perm[i]][b]) / 2 : (Q[c][i][b] + Q[c][perm[i]][b]) / 2;
  }
  for (i = 0; i < %(nx)d; ++i)
    for (b = 0; b < %(w)d; ++b) {
      if (!(due[b] && project[b])) continue;
      x[i][b] = y[i][b];
      for (c = 0; c < ncol; ++c) Q[c][i][b] = P[c][i][b];
    }
}

/* The Benettin loop of %(w)d lanes: nsteps RK4 steps of x[NX][W] and Q[ncol][NX][W] in place; lane b
 * is re-orthonormalised every mk[b] steps and after the last one, exactly as tangent_run_qr does
 * for one trajectory: projection (perm non-NULL and project[b]), Gram-Schmidt of the groups
 * [0, split[b]) and [split[b], ncol), logs[c][b] += log|R_cc| for the columns with used[c][b],
 * mk[b] halved (down to 1) while the spread of those log|R_cc| exceeds spread_max, doubled back
 * towards m below spread_min.  Stops at the first failure: status[b] = the first non-finite
 * step of lane b, or minus the step at which its used tangent vectors degenerated (else 0).
 * With out non-NULL, the states of lanes b < nout after steps first, first + every, ... (after their
 * projection) go to out[b * stride + k * NX + i], k = 0, 1, ..., as ss_run_%(w)d records them.
 * Returns the number of failed lanes. */
CASADI_SYMBOL_EXPORT long long %(prefix)stangent_run_qr_lanes(casadi_real* xflat, casadi_real* Qflat,
    const casadi_real* pflat, casadi_real h, long long nsteps, long long m, long long* mk, long long ncol,
    const long long* split, const long long* used, const long long* perm, const long long* project,
    casadi_real spread_max, casadi_real spread_min, casadi_real* logsflat, long long* status, long long first,
    long long every, casadi_real* out, long long stride, long long nout) {
  casadi_real (*x)[%(w)d] = (casadi_real (*)[%(w)d]) xflat;
  casadi_real (*Q)[%(nx)d][%(w)d] = (casadi_real (*)[%(nx)d][%(w)d]) Qflat;
  const casadi_real (*p)[%(w)d] = (const casadi_real (*)[%(w)d]) pflat;
  casadi_real (*logs)[%(w)d] = (casadi_real (*)[%(w)d]) logsflat;
  casadi_real inc[%(nx)d][%(w)d];
  long long next[%(w)d], s = 0, failed = 0, k = 0;
  casadi_real jc[%(nc)d][%(w)d];
  int due[%(w)d], bad[%(w)d], b, c, any;
  ss_tangent_jc_lanes(p, jc);
  for (b = 0; b < %(w)d; ++b) { status[b] = 0; bad[b] = 0; next[b] = mk[b] < nsteps ? mk[b] : nsteps; }
  if (first == 0 && out) { ss_record_%(w)d(x, out, 0, stride, nout); k = 1; }
  while (s < nsteps) {
    ++s;
    if (ss_tangent_step_lanes(x, Q, p, jc, h, (int) ncol, bad)) {
      for (b = 0; b < %(w)d; ++b) if (bad[b]) { status[b] = s; ++failed; }
      return failed;
    }
    any = 0;
    for (b = 0; b < %(w)d; ++b) { due[b] = s == next[b]; any |= due[b]; }
    if (any) {
      if (perm) ss_project_lanes(x, Q, (int) ncol, perm, split, project, due);
      ss_gram_schmidt_lanes(Q, (int) ncol, split, used, due, inc, bad);
      for (b = 0; b < %(w)d; ++b) {
        casadi_real lo = INFINITY, hi = -INFINITY;
        if (!due[b]) continue;
        if (bad[b]) { status[b] = -s; ++failed; continue; }
        for (c = 0; c < ncol; ++c) {
          if (!used[c * %(w)d + b]) continue;
          logs[c][b] += inc[c][b];
          lo = inc[c][b] < lo ? inc[c][b] : lo;
          hi = inc[c][b] > hi ? inc[c][b] : hi;
        }
        if (hi - lo > spread_max && mk[b] > 1) mk[b] /= 2;
        else if (hi - lo < spread_min && mk[b] < m) mk[b] = 2 * mk[b] < m ? 2 * mk[b] : m;
        next[b] = s + mk[b] < nsteps ? s + mk[b] : nsteps;
      }
      if (failed) return failed;
    }
    if (out && s >= first && (s - first) %% every == 0) { ss_record_%(w)d(x, out, k, stride, nout); ++k; }
  }
  return 0;
}
"""
