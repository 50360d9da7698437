/* Print the analytic Qbar (Eq. 47) and the steady gait for given parameters.
 *
 *   build/qbar M l g alpha phi u0 t_set
 *
 * `make build/qbar` builds it against build/librimless.so; the test suite runs it with the
 * values of params/paper.toml.
 */
#include <stdio.h>
#include <stdlib.h>

#include "rimless.h"

int main(int argc, char **argv) {
  rimless_params p;
  double u0, t_set, qbar, velocity, period;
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
  return 0;
}
