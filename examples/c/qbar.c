/* Print the analytic Qbar (Eq. 47), the steady gait, and the exact multiplier of the nonlinear
 * walker for given parameters (SI units: kg, m, m/s^2, rad, rad, N m, s).
 *
 *   qbar M l g alpha phi u0 t_set
 *
 * Build it against an installed library with
 *   cc qbar.c $(pkg-config --cflags --libs rimless) -lm
 * or through CMake's find_package(rimless) (target rimless::rimless); in a checkout,
 * `make build/qbar` builds it against the package's own library.
 */
#include <stdio.h>
#include <stdlib.h>

#include "rimless.h"
#include "rimless_hybrid.h"

int main(int argc, char **argv) {
  rimless_params p;
  double u0, t_set, qbar, velocity, period, gait[RIMLESS_GAIT_N];
  int status;
  if (argc != 8) {
    fprintf(stderr, "usage: %s M l g alpha phi u0 t_set\n", argv[0]);
    return 2;
  }
  p.M = atof(argv[1]);
  p.l = atof(argv[2]);
  p.g = atof(argv[3]);
  p.alpha = atof(argv[4]);
  p.phi = atof(argv[5]);
  u0 = atof(argv[6]);
  t_set = atof(argv[7]);

  status = rimless_qbar(&p, u0, t_set, &qbar);
  if (status != RIMLESS_OK) {
    fprintf(stderr, "qbar: %s (%s)\n", rimless_status_message(status), rimless_status_name(status));
    return 1;
  }
  rimless_steady_velocity(&p, u0, t_set, &velocity);
  rimless_linear_period(&p, u0, t_set, &period);
  printf("qbar %.17g\nsteady_velocity %.17g\nlinear_period %.17g\n", qbar, velocity, period);

  /* The simulated nonlinear walker: fixed point and Floquet multiplier, every check applied. */
  status = rimless_hybrid_fixed_point(&p, RIMLESS_MODEL_NONLINEAR, u0, t_set, NULL, gait);
  if (status != RIMLESS_OK) {
    fprintf(stderr, "nonlinear gait: %s (%s)\n", rimless_status_message(status), rimless_status_name(status));
    return 1;
  }
  printf("floquet_nonlinear %.17g\nperiod_nonlinear %.17g\n", gait[RIMLESS_GAIT_MULTIPLIER],
         t_set + gait[RIMLESS_GAIT_TAU]);
  return 0;
}
