/* Calls every generated function, scalar and batch, on edge inputs, and compares threaded
   batches with serial ones; run under ASan/UBSan and under ThreadSanitizer. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rimless.h"

#define N 13
/* Three chunks of RIMLESS_MIN_POINTS_PER_THREAD (16384) and a remainder. */
#define BIG (3 * 16384 + 7)

static double big_u0[BIG], big_t_set[BIG], serial[2 * BIG], threaded[2 * BIG], unrecorded[2 * BIG];
static int serial_status[BIG], threaded_status[BIG];

/* 1 if a batch on 3 threads gives the bits of a serial one, with and without status. */
static int threaded_matches_serial(const rimless_params *p) {
  int i, same;
  for (i = 0; i < BIG; ++i) {
    big_u0[i] = -3.0 + 5.0 * (double)(i % 997) / 996.0;  /* valid, falling back and beyond */
    big_t_set[i] = (double)(i % 1009) / 1008.0;          /* up to past T* */
  }
  big_u0[17] = NAN;
  big_t_set[40000] = INFINITY;
  rimless_set_num_threads(1);
  rimless_qbar_gradient_batch(p, big_u0, big_t_set, BIG, serial, serial_status);
  rimless_set_num_threads(3);
  same = rimless_get_num_threads() == 3;
  rimless_qbar_gradient_batch(p, big_u0, big_t_set, BIG, threaded, threaded_status);
  rimless_qbar_gradient_batch(p, big_u0, big_t_set, BIG, unrecorded, NULL);
  rimless_set_num_threads(0);
  same = same && memcmp(serial, threaded, sizeof serial) == 0 && memcmp(serial, unrecorded, sizeof serial) == 0;
  return same && memcmp(serial_status, threaded_status, sizeof serial_status) == 0;
}

int main(void) {
  const double values[N] = {0.0, -0.0, 1e-300, 1e-8, 0.1, 1.0, -2.0, 1e300, -1e300, NAN, INFINITY, -INFINITY, 0.7};
  rimless_params params[4] = {
    {1.0, 1.0, 9.81, 0.7853981633974483, 0.1, 0.0},
    {NAN, 1.0, 9.81, 0.7853981633974483, 0.1, 0.0},
    {1.0, -1.0, 9.81, 0.7853981633974483, 0.1, 0.0},
    {1.0, 1.0, 9.81, 3.0, 0.1, 0.0},
  };
  double out[4 * N * N], u0[N * N], t_set[N * N], single[4];
  int status[N * N], i, j, k, failures = 0;
  for (i = 0; i < N; ++i)
    for (j = 0; j < N; ++j) {
      u0[i * N + j] = values[i];
      t_set[i * N + j] = values[j];
    }
  for (k = 0; k < 4; ++k) {
    const rimless_params *p = &params[k];
    for (i = 0; i < N * N; ++i) {
      failures += rimless_eta(p, u0[i], t_set[i], single) != 0;
      failures += rimless_theta_star_tset(p, u0[i], t_set[i], single) != 0;
      failures += rimless_steady_velocity(p, u0[i], t_set[i], single) != 0;
      failures += rimless_F(p, u0[i], t_set[i], single) != 0;
      failures += rimless_qbar(p, u0[i], t_set[i], single) != 0;
      failures += rimless_qbar_gradient(p, u0[i], t_set[i], single) != 0;
      failures += rimless_linear_period(p, u0[i], t_set[i], single) != 0;
      failures += rimless_validity(p, u0[i], t_set[i], single) != 0;
      failures += rimless_F_coefficients(p, t_set[i], single) != 0;
      failures += rimless_F_min(p, t_set[i], single) != 0;
      failures += rimless_G(p, t_set[i], single) != 0;
      failures += rimless_dG_dtset(p, t_set[i], single) != 0;
      failures += rimless_deadbeat_u0(p, t_set[i], single) != 0;
      /* The step map and its relatives: the edge values as thd_plus, and as d0 and n_steps. */
      failures += rimless_step_map(p, u0[i], 1.0, t_set[i], single) != 0;
      failures += rimless_step_map(p, 1.2, u0[i], t_set[i], single) != 0;
      failures += rimless_pre_impact_velocity(p, u0[i], 1.0, t_set[i], single) != 0;
      failures += rimless_step_multiplier(p, u0[i], 1.0, t_set[i], single) != 0;
      failures += rimless_steady_post_impact_velocity(p, u0[i], t_set[i], single) != 0;
      failures += rimless_qbar_second_order(p, u0[i], t_set[i], single) != 0;
      failures += rimless_paper_qbar_second_order(p, 1.0, 0.1, u0[i], t_set[i], single) != 0;
      failures += rimless_basin(p, u0[i], t_set[i], single) != 0;
    }
    failures += rimless_barrier_bounds(p, single) != 0;
    rimless_qbar_batch(p, u0, t_set, N * N, out, status);
    rimless_qbar_gradient_batch(p, u0, t_set, N * N, out, status);
    rimless_F_coefficients_batch(p, t_set, N * N, out, status);
    rimless_deadbeat_u0_batch(p, t_set, N * N, out, status);
    rimless_step_map_batch(p, u0, u0, t_set, N * N, out, status);
    rimless_paper_qbar_second_order_batch(p, u0, t_set, u0, t_set, N * N, out, NULL);
    rimless_basin_batch(p, u0, t_set, N * N, out, status);
  }
  failures += rimless_qbar(NULL, 1.0, 0.1, single) != RIMLESS_ERR_NULL_POINTER;
  printf("calls with a non-zero status: %d\n", failures);
  printf("threaded batches match serial: %d\n", threaded_matches_serial(&params[0]));
  (void)rimless_status_message(12345);
  return 0;
}
