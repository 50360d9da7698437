#define _POSIX_C_SOURCE 199309L
/* ns per scalar rimless_qbar call through the shared library: median of 7 runs of 2e6 calls. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "rimless.h"

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

int main(void) {
  rimless_params p = {1.0, 1.0, 9.81, 0.7853981633974483, 0.1, 0.0};
  const long n = 2000000;
  double runs[7], out, sink = 0;
  int r;
  long i;
  for (r = 0; r < 7; ++r) {
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (i = 0; i < n; ++i) {
      rimless_qbar(&p, 0.5 + 1e-7 * (double)(i & 1023), 0.1, &out);
      sink += out;
    }
    clock_gettime(CLOCK_MONOTONIC, &b);
    runs[r] = ((double)(b.tv_sec - a.tv_sec) * 1e9 + (double)(b.tv_nsec - a.tv_nsec)) / (double)n;
  }
  qsort(runs, 7, sizeof runs[0], cmp);
  printf("%.3f %.17g\n", runs[3], sink);
  return 0;
}
