/* The dense Jacobians of the generated model at a given state, with the default parameters.
 *
 *   make jacobian && ./jacobian STATE_FILE
 *
 * STATE_FILE holds the state in manifest order (one number per line; the names are
 * stickslip_state_names[]).  Prints the STICKSLIP_N_STATES rows of df/dx (stickslip_jacobian_dense,
 * row-major: row i is d(dx_i/dtau)/dx), then the rows of the equilibrium residual's Jacobian with
 * respect to the positions (stickslip_equilibrium_jacobian_dense at the state's positions), each
 * row on one line. */
#include <stdio.h>

#include "stickslip_model.h"

#define NX STICKSLIP_N_STATES
#define NQ (STICKSLIP_N_STATES / 2)

static void print_rows(const casadi_real* J, int n) {
  int i, j;
  for (i = 0; i < n; ++i)
    for (j = 0; j < n; ++j) printf("%.17g%c", J[i * n + j], j + 1 < n ? ' ' : '\n');
}

int main(int argc, char** argv) {
  const casadi_real p[STICKSLIP_N_PARAMETERS] = STICKSLIP_PARAMETER_DEFAULTS;
  casadi_real x[NX], J[NX * NX], Jq[NQ * NQ];
  FILE* f;
  int i;
  if (argc != 2) {
    fprintf(stderr, "usage: %s STATE_FILE\n", argv[0]);
    return 2;
  }
  f = fopen(argv[1], "r");
  if (!f) { perror(argv[1]); return 2; }
  for (i = 0; i < NX; ++i) {
    if (fscanf(f, "%lf", &x[i]) != 1) {
      fprintf(stderr, "%s: need %d numbers (%s is missing)\n", argv[1], NX, stickslip_state_names[i]);
      return 2;
    }
  }
  fclose(f);
  if (stickslip_jacobian_dense(x, p, J) || stickslip_equilibrium_jacobian_dense(x, p, Jq)) {
    fprintf(stderr, "the generated Jacobian failed\n");
    return 1;
  }
  print_rows(J, NX);
  print_rows(Jq, NQ);
  return 0;
}
