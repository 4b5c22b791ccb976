/* Integrate the paper model with the generated RK4, using only the generated C source.
 *
 *   make && ./embed PARAMS_FILE NSTEPS H
 *
 * PARAMS_FILE holds the parameter vector in manifest order (one number per line); the
 * initial state is zero (section 4).  Prints the final state, one number per line. */
#include <stdio.h>
#include <stdlib.h>

#include "stickslip_model.h"

int main(int argc, char** argv) {
  casadi_real p[64], x[64] = {0};
  casadi_int n_in = rk4_step_n_in(), nx = rk4_step_sparsity_in(0)[0], np = rk4_step_sparsity_in(1)[0];
  long long nsteps, status;
  double h;
  FILE* f;
  int i;
  if (argc != 4 || n_in != 3 || nx > 64 || np > 64) {
    fprintf(stderr, "usage: %s PARAMS_FILE NSTEPS H\n", argv[0]);
    return 2;
  }
  f = fopen(argv[1], "r");
  if (!f) { perror(argv[1]); return 2; }
  for (i = 0; i < np; ++i) {
    if (fscanf(f, "%lf", &p[i]) != 1) { fprintf(stderr, "%s: need %lld numbers\n", argv[1], np); return 2; }
  }
  fclose(f);
  nsteps = atoll(argv[2]);
  h = atof(argv[3]);
  status = stickslip_run(x, p, h, nsteps, nsteps + 1, 1, NULL);
  if (status) { fprintf(stderr, "diverged at step %lld\n", status); return 1; }
  for (i = 0; i < nx; ++i) printf("%.17g\n", x[i]);
  return 0;
}
