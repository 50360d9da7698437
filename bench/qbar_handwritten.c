/* The printed formula (47) written by hand, the practical speed limit for the generated code.
   No validity checks: it computes a number for any input. */
#include <math.h>
#include <stddef.h>

void qbar_handwritten(const double *par, const double *u0, const double *t_set, size_t n, double *out) {
  const double M = par[0], l = par[1], g = par[2], alpha = par[3], phi = par[4];
  const double w = sqrt(g / l), ca = cos(alpha), sa2 = sin(alpha) * sin(alpha);
  const double Mgl = M * g * l;
  size_t i;
  for (i = 0; i < n; ++i) {
    const double x = w * t_set[i], S = sinh(x), C = cosh(x), h = sinh(0.5 * x);
    const double C2 = 2.0 * (C - 1.0) * sa2 + ca * ca * S * S;
    const double C1 = -2.0 * Mgl * (alpha - 2.0 * phi) * sa2 * h * h;
    const double C0 = 2.0 * Mgl * Mgl * alpha * phi * sa2;
    const double rF = sqrt(C2 * u0[i] * u0[i] + C1 * u0[i] + C0);
    out[i] = (u0[i] * S + ca * rF) / (u0[i] * ca * S + rF);
  }
}
