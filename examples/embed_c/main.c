/* Integrate the paper model with the generated RK4, using only the generated C source.
 *
 *   make && ./embed PARAMS_FILE NSTEPS H
 *
 * PARAMS_FILE holds the parameter vector in manifest order (one number per line; the names are
 * stickslip_parameter_names[]); the initial state is zero (section 4).  Prints one line per
 * state: its name, its final value and its derivative there (from stickslip_rhs). */
#include <stdio.h>
#include <stdlib.h>

#include "stickslip_model.h"

/* Every generated symbol is prefixed, so a program may have its own rhs() or jacobian(). */
static int rhs(const casadi_real* x, const casadi_real* p, casadi_real* dx) {
  const casadi_real* arg[stickslip_rhs_SZ_ARG] = {x, p};
  casadi_real* res[stickslip_rhs_SZ_RES] = {dx};
  casadi_int iw[stickslip_rhs_SZ_IW + 1];
  casadi_real w[stickslip_rhs_SZ_W + 1];
  return stickslip_rhs(arg, res, iw, w, 0);
}

int main(int argc, char** argv) {
  casadi_real p[STICKSLIP_N_PARAMETERS], x[STICKSLIP_N_STATES] = {0}, dx[STICKSLIP_N_STATES];
  long long nsteps, status;
  double h;
  FILE* f;
  int i;
  if (argc != 4) {
    fprintf(stderr, "usage: %s PARAMS_FILE NSTEPS H\n", argv[0]);
    return 2;
  }
  /* the sizes compiled into the model agree with the header this program was built with */
  if (stickslip_n_states() != STICKSLIP_N_STATES || stickslip_n_parameters() != STICKSLIP_N_PARAMETERS) {
    fprintf(stderr, "stickslip_model.c and stickslip_model.h disagree on the model's sizes\n");
    return 2;
  }
  f = fopen(argv[1], "r");
  if (!f) { perror(argv[1]); return 2; }
  for (i = 0; i < STICKSLIP_N_PARAMETERS; ++i) {
    if (fscanf(f, "%lf", &p[i]) != 1) {
      fprintf(stderr, "%s: need %d numbers (%s is missing)\n", argv[1], STICKSLIP_N_PARAMETERS,
              stickslip_parameter_names[i]);
      return 2;
    }
  }
  fclose(f);
  nsteps = atoll(argv[2]);
  h = atof(argv[3]);
  status = stickslip_run(x, p, h, nsteps, nsteps + 1, 1, NULL);
  if (status) { fprintf(stderr, "diverged at step %lld\n", status); return 1; }
  if (rhs(x, p, dx)) { fprintf(stderr, "stickslip_rhs failed\n"); return 1; }
  for (i = 0; i < STICKSLIP_N_STATES; ++i) printf("%s %.17g %.17g\n", stickslip_state_names[i], x[i], dx[i]);
  return 0;
}
