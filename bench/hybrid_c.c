#define _POSIX_C_SOURCE 199309L
/* us per scalar rimless_hybrid_gait call (the fast route, both models) at each point (u0, t_set)
   given as arguments, default the paper's (1, 0.1): median of 7 runs of n calls, each run on a
   torque that moves a little, so no call repeats. Prints, per point, the nonlinear and the linear
   model's median and status, then a checksum. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "rimless_hybrid.h"

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

int main(int argc, char **argv) {
  rimless_params p = {1.0, 1.0, 9.81, 0.7853981633974483, 0.1, 0.0};
  const long n = 5000;
  double runs[7], gait[RIMLESS_GAIT_N], sink = 0;
  int r, m, k, points = argc > 2 ? (argc - 1) / 2 : 1;
  long i;
  for (k = 0; k < points; ++k) {
    double u0 = argc > 2 ? atof(argv[1 + 2 * k]) : 1.0, t_set = argc > 2 ? atof(argv[2 + 2 * k]) : 0.1;
    for (m = 0; m < 2; ++m) {
      int status = rimless_hybrid_gait(&p, (rimless_model)m, u0, t_set, gait);
      for (r = 0; r < 7; ++r) {
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        for (i = 0; i < n; ++i) {
          rimless_hybrid_gait(&p, (rimless_model)m, u0 + 1e-7 * (double)(i & 1023), t_set, gait);
          if (status == RIMLESS_OK) sink += gait[RIMLESS_GAIT_MULTIPLIER];
        }
        clock_gettime(CLOCK_MONOTONIC, &b);
        runs[r] = ((double)(b.tv_sec - a.tv_sec) * 1e6 + (double)(b.tv_nsec - a.tv_nsec) * 1e-3) / (double)n;
      }
      qsort(runs, 7, sizeof runs[0], cmp);
      printf("%.4f %d ", runs[3], status);
    }
  }
  printf("%.17g\n", sink);
  return 0;
}
