/* The fast route's C API (rimless_hybrid.h): its gait against the closed forms of rimless.h for
   the linearised model, scalar against batch, threaded against serial, and the argument checks.
   Run plain, under ASan/UBSan and under ThreadSanitizer (tests/test_hybrid_c.py). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rimless_hybrid.h"

/* Three threads' chunks of at least RIMLESS_HYBRID_MIN_POINTS_PER_THREAD (256) points, uneven. */
#define BIG (3 * 997 + 5)

static double big_u0[BIG], big_t_set[BIG], serial[RIMLESS_GAIT_N * BIG], threaded[RIMLESS_GAIT_N * BIG];
static int serial_status[BIG], threaded_status[BIG];

static int same_bits(const double *a, const double *b, size_t n) {
  return memcmp(a, b, n * sizeof(double)) == 0;
}

int main(void) {
  /* The paper's walker: alpha = 2 pi / 8. */
  rimless_params p = {1.0, 1.0, 9.81, 0.78539816339744830962, 0.1, 0.0};  /* d = 0: the paper's model */
  double gait[RIMLESS_GAIT_N], again[RIMLESS_GAIT_N], qbar, period, velocity;
  double u0[6] = {1.0, 0.5, -0.3, 2.0, NAN, 1.0}, t_set[6] = {0.1, 0.05, 0.1, 0.2, 0.1, 1.8};
  double rows[6 * RIMLESS_GAIT_N];
  int status[6], k, m, failed, mismatches = 0;

  /* The linearised model against its closed forms (47), T* and (41). */
  k = rimless_hybrid_gait(&p, RIMLESS_MODEL_LINEAR, 1.0, 0.1, gait);
  rimless_qbar(&p, 1.0, 0.1, &qbar);
  rimless_linear_period(&p, 1.0, 0.1, &period);
  rimless_steady_velocity(&p, 1.0, 0.1, &velocity);
  printf("linear status %d\n", k);
  printf("linear multiplier - qbar %.3e\n", gait[RIMLESS_GAIT_MULTIPLIER] - qbar);
  printf("linear period - T* %.3e\n", gait[RIMLESS_GAIT_PERIOD] - period);
  printf("linear thd_minus - steady_velocity %.3e\n", gait[RIMLESS_GAIT_THD_MINUS] - velocity);
  k = rimless_hybrid_gait(&p, RIMLESS_MODEL_NONLINEAR, 1.0, 0.1, gait);
  printf("nonlinear status %d multiplier %.17g\n", k, gait[RIMLESS_GAIT_MULTIPLIER]);
  /* Newton from a far start finds the same gait. */
  k = rimless_hybrid_gait_guess(&p, RIMLESS_MODEL_NONLINEAR, 1.0, 0.1, 2.0 * gait[RIMLESS_GAIT_THD_PLUS], again);
  printf("far guess status %d thd_plus difference %.3e\n", k, again[RIMLESS_GAIT_THD_PLUS] - gait[RIMLESS_GAIT_THD_PLUS]);

  /* A gait in a narrow window next to the barrier that Newton misses from the linear closed form
     and finds from the nonlinear one. */
  k = rimless_hybrid_gait(&p, RIMLESS_MODEL_NONLINEAR, -2.5042968, 0.07366003408779061, gait);
  printf("narrow window status %d thd_plus %.17g multiplier %.17g\n", k, gait[RIMLESS_GAIT_THD_PLUS],
         gait[RIMLESS_GAIT_MULTIPLIER]);

  /* Scalar against batch, with a NaN input and a torque phase beyond the route's bound. */
  for (m = 0; m < 2; ++m) {
    failed = rimless_hybrid_gait_batch(&p, (rimless_model)m, u0, t_set, 6, rows, status);
    printf("model %d batch failed %d statuses", m, failed);
    for (k = 0; k < 6; ++k) {
      int s = rimless_hybrid_gait(&p, (rimless_model)m, u0[k], t_set[k], gait);
      printf(" %d", status[k]);
      /* A gait by bits; a failed point is an all-NaN row of the batch (the scalar call keeps
         its numbers, so that a caller sees which check failed). */
      if (s != status[k]) ++mismatches;
      if (s == RIMLESS_OK && !same_bits(gait, rows + RIMLESS_GAIT_N * k, RIMLESS_GAIT_N)) ++mismatches;
      if (s != RIMLESS_OK) {
        int c;
        for (c = 0; c < RIMLESS_GAIT_N; ++c) mismatches += !isnan(rows[RIMLESS_GAIT_N * k + c]);
      }
    }
    printf("\n");
  }
  printf("scalar-batch mismatches %d\n", mismatches);
  printf("nan input %d", status[4] == RIMLESS_ERR_NONFINITE_INPUT);
  /* omega t_set = 5.64, beyond the Taylor pieces' reach: the route declines, naming its bound. */
  k = rimless_hybrid_gait(&p, RIMLESS_MODEL_NONLINEAR, -0.3, 1.8, gait);
  printf(" step too long %d\n", k == RIMLESS_ERR_STEP_TOO_LONG
         && gait[RIMLESS_GAIT_TORQUE_ANGLE] > RIMLESS_HYBRID_MAX_TORQUE_ANGLE);

  /* Argument checks. */
  printf("null %d overlap %d unknown model %d\n",
         rimless_hybrid_gait_batch(&p, RIMLESS_MODEL_NONLINEAR, NULL, t_set, 6, rows, status) == -RIMLESS_ERR_NULL_POINTER,
         rimless_hybrid_gait_batch(&p, RIMLESS_MODEL_NONLINEAR, u0, t_set, 6, rows, (int *)(void *)u0)
             == -RIMLESS_ERR_OVERLAPPING_BUFFERS,
         rimless_hybrid_gait(&p, (rimless_model)7, 1.0, 0.1, gait) == RIMLESS_ERR_UNKNOWN_MODEL);

  /* Threaded against serial: the same bits, and the same statuses, on 1 and 3 threads. */
  for (k = 0; k < BIG; ++k) {
    big_u0[k] = -1.0 + 5.0 * (double)(k % 991) / 990.0;   /* gaits, failures and no start */
    big_t_set[k] = 1.8 * (double)(k % 1013) / 1012.0;     /* across the piece counts, and beyond */
  }
  rimless_set_num_threads(1);
  rimless_hybrid_gait_batch(&p, RIMLESS_MODEL_NONLINEAR, big_u0, big_t_set, BIG, serial, serial_status);
  rimless_set_num_threads(3);
  failed = rimless_hybrid_gait_batch(&p, RIMLESS_MODEL_NONLINEAR, big_u0, big_t_set, BIG, threaded, threaded_status);
  printf("threads %d threaded batch matches serial: %d\n", rimless_get_num_threads(),
         same_bits(serial, threaded, (size_t)RIMLESS_GAIT_N * BIG)
             && memcmp(serial_status, threaded_status, sizeof serial_status) == 0);
  printf("big batch failed %d of %d\n", failed, BIG);
  return 0;
}
