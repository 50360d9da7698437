"""The generated C route of a two-legged walker (capability ``generated_route``): its period-one
gait and the return map's Jacobian in C, with no integrator library.

The stance flow ẋ = f(x) is integrated in scaled time s = t/T over [0, 1] (x' = T f(x)) by
Hairer's DOP853 Runge–Kutta pair's 8th-order formula at a fixed number of steps, so that the end
state Φ(x⁺, T) is straight-line code: CasADi generates it, and its derivatives by forward AD. The
gait solves, by Newton on z = (x⁺, T) in C,

    G(z) = [R(Φ(x⁺, T)) - x⁺; h(Φ(x⁺, T))] = 0,

and the return map's Jacobian follows from G's own Jacobian at the root by implicit
differentiation of the guard (the saltation term): with G_z = [[A, a], [c, d]],

    dP/dx⁺ = (A + I) - a c / d,    i.e.  R_x (Φ_x - Φ_T h_x Φ_x / (h_x Φ_T)),

the exact derivative of the discrete map, equal to the flow's to the integration error.

Every fixed-point call checks its own integration a posteriori: the residual at the root again
with twice the steps (the 8th-order error falls 256-fold) must stay within ROUTE_TOLERANCE,
else STEP_TOO_LONG. The gait must be a step to the *first* heelstrike, found by the same
sampled search as rimless._nstate's (SEARCH_SAMPLES fixed steps over the walker's
search_horizon, a sign change of the guard where the heelstrike condition holds; here classical
RK4 steps, as it only brackets the heelstrike: Newton's period must lie within a sample of it).

Written per walker into generated/<walker>/c/: <c_prefix>_route.{c,h} (the C API, from the
templates below) and <c_prefix>_route_casadi.{c,h} (CasADi's generated Functions, hidden). The
eigenvalues are not computed in C: the header says why.

A variant whose flow has a closed form (walker.toml [variant.<model>]: functions with a
flow_closed_form role, and a c_prefix of its own) gets a route of its own, the same C with the
closed form in place of the integration: Φ(x⁺, T) is the closed form at T (the search's steps
too, exact for an autonomous flow), G_z its AD Jacobian, and the check at twice the steps is the
residual itself (no step error). Its record is the walker's route record's `variants`[model].
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import casadi as ca
import jinja2

from codegen.c_files import casadi_c, status_table

# Hairer & Wanner's DOP853 (Hairer's dop853.f; the same numbers as SciPy's
# scipy/integrate/_ivp/dop853_coefficients.py, to the double): the 12 stages of its 8th-order
# formula, as (node c_i, {j: a_ij}) and the weights b_i. The embedded error estimators are unused:
# the step count is fixed, and checked at the answer by doubling it.
DOP853_C = (0.0, 0.05260015195876773, 0.0789002279381516, 0.1183503419072274, 0.2816496580927726,
            0.3333333333333333, 0.25, 0.3076923076923077, 0.6512820512820513, 0.6, 0.8571428571428571, 1.0)
DOP853_A: tuple[dict[int, float], ...] = (
    {},
    {0: 0.05260015195876773},
    {0: 0.0197250569845379, 1: 0.0591751709536137},
    {0: 0.02958758547680685, 2: 0.08876275643042054},
    {0: 0.2413651341592667, 2: -0.8845494793282861, 3: 0.924834003261792},
    {0: 0.037037037037037035, 3: 0.17082860872947386, 4: 0.12546768756682242},
    {0: 0.037109375, 3: 0.17025221101954405, 4: 0.06021653898045596, 5: -0.017578125},
    {0: 0.03709200011850479, 3: 0.17038392571223998, 4: 0.10726203044637328, 5: -0.015319437748624402,
     6: 0.008273789163814023},
    {0: 0.6241109587160757, 3: -3.3608926294469414, 4: -0.868219346841726, 5: 27.59209969944671,
     6: 20.154067550477894, 7: -43.48988418106996},
    {0: 0.47766253643826434, 3: -2.4881146199716677, 4: -0.590290826836843, 5: 21.230051448181193,
     6: 15.279233632882423, 7: -33.28821096898486, 8: -0.020331201708508627},
    {0: -0.9371424300859873, 3: 5.186372428844064, 4: 1.0914373489967295, 5: -8.149787010746927,
     6: -18.52006565999696, 7: 22.739487099350505, 8: 2.4936055526796523, 9: -3.0467644718982196},
    {0: 2.273310147516538, 3: -10.53449546673725, 4: -2.0008720582248625, 5: -17.9589318631188,
     6: 27.94888452941996, 7: -2.8589982771350235, 8: -8.87285693353063, 9: 12.360567175794303,
     10: 0.6433927460157636},
)
DOP853_B = (0.054293734116568765, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003, -5.801203960010585,
            0.3111643669578199, -0.1521609496625161, 0.20136540080403034, 0.04471061572777259)

# Samples of the first-heelstrike search over the walker's search_horizon (rimless._nstate's
# SEARCH_SAMPLES, so that both routes take the same heelstrike for the first).
SEARCH_SAMPLES = 400
# Newton stops where the residual's largest entry is below this (rimless._nstate's NEWTON_TOLERANCE).
NEWTON_TOLERANCE = 1e-13
# A Newton started near a gait converges in 2 to 4 steps; 40 leaves room for a poor start.
NEWTON_MAX_ITERATIONS = 40
# The integration check: |G_2N - G_N| at the root, an estimate of the N-step error of the end
# state (the 2N-step error is 256 times smaller). At each walker's declared steps (32) it is at
# most 1e-14 at the benchmark gaits (the walkers' tables give the figures); 1e-11 keeps the
# eigenvalues within about 1e-10 where a gait is well conditioned.
ROUTE_TOLERANCE = 1e-11

# The route's statuses: its own two conditions, with the library's codes (rimless.errors' reasons),
# then the C wrapper's codes of the same names as every walker's (codegen.c_files.WRAPPER_STATUSES).
ROUTE_CONDITIONS = (
    ("NO_HEELSTRIKE", 1, "the step reaches no heelstrike within the search horizon (the walker falls or stalls)"),
    ("NO_FIXED_POINT", 2, "Newton on (state, period) did not converge, or converged to a step past the first heelstrike"),
    # Appended, so that the codes before it keep their values; the name is rimless.errors' reason.
    ("PARAMETER_SIGN", 3, "a parameter is not of the sign the walker's table gives (positive, non-negative)"),
)
# The C test of each sign of the walker's parameter table ([[parameters]] sign), with rimless's
# Params's meaning (rimless._walkers._SIGNS); "real" asks nothing.
PARAMETER_SIGNS = {"positive": "> 0", "nonnegative": ">= 0", "real": None}
# (STEP_TOO_LONG is the wheel's route's reason of the same meaning; its message here is this route's.)
ROUTE_WRAPPER_STATUSES = ("NONFINITE_INPUT", "NONFINITE_RESULT", "NULL_POINTER", "STEP_TOO_LONG")
ROUTE_MESSAGES = {"STEP_TOO_LONG": "the step is longer than the route's fixed steps resolve (its residual moves "
                                   "by more than ROUTE_TOLERANCE at twice the steps)"}


def dop853_step(f: ca.Function, x: ca.SX, scale: ca.SX, h: float, p: ca.SX) -> ca.SX:
    """One DOP853 (8th-order) step of size h of x' = scale f(x, p), as SX."""
    stages: list[ca.SX] = []
    for a in DOP853_A:
        y = x
        for j, a_ij in a.items():
            y = y + (h * a_ij) * stages[j]
        stages.append(scale * f(y, p))
    out = x
    for b, k in zip(DOP853_B, stages):
        if b != 0.0:
            out = out + (h * b) * k
    return out


def rk4_step(f: ca.Function, x: ca.SX, h: float, p: ca.SX) -> ca.SX:
    """One classical Runge–Kutta step of size h of x' = f(x, p), as SX: the first-heelstrike
    search's, which only brackets the heelstrike for Newton (a third of DOP853's stages)."""
    k1 = f(x, p)
    k2 = f(x + (h / 2) * k1, p)
    k3 = f(x + (h / 2) * k2, p)
    k4 = f(x + h * k3, p)
    return x + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4)


def _statuses() -> list[dict]:
    return status_table(ROUTE_CONDITIONS, ROUTE_WRAPPER_STATUSES, ROUTE_MESSAGES)


def closed_form_route_functions(dynamics: dict[str, ca.Function], n_state: int, n_param: int,
                                search_horizon: float, stem: str) -> list[ca.Function]:
    """`route_functions` for a flow with a closed form dynamics["flow_closed_form"] (x, t, p) → x(t):
    search_step the closed form over one sample, residual(z, p) → (G, G_z) the closed form at T with
    its Jacobian by AD, residual_check(z, p) → G itself (a closed form has no step error)."""
    x, p, z = ca.SX.sym("x", n_state), ca.SX.sym("p", n_param), ca.SX.sym("z", n_state + 1)

    def call(name: str, at: ca.SX) -> ca.SX:
        return dynamics[name](*ca.vertsplit(at), *ca.vertsplit(p))

    def closed(at: ca.SX, time: ca.SX | float) -> ca.SX:
        return dynamics["flow_closed_form"](*ca.vertsplit(at), time, *ca.vertsplit(p))

    x_next = closed(x, search_horizon / SEARCH_SAMPLES)
    search_step = ca.Function(f"{stem}_search_step", [x, p],
                              [x_next, call("guard", x_next), call("heelstrike_condition", x_next)],
                              ["x", "p"], ["x_next", "h", "hc"], {"cse": True})
    end = closed(z[:n_state], z[n_state])
    g = ca.vertcat(call("reset", end), call("guard", end)) - ca.vertcat(z[:n_state], 0)
    route = ca.Function(f"{stem}_residual", [z, p], [g, ca.densify(ca.jacobian(g, z))], ["z", "p"], ["G", "G_z"],
                        {"cse": True})
    check = ca.Function(f"{stem}_residual_check", [z, p], [g], ["z", "p"], ["G"], {"cse": True})
    return [search_step, route, check]


def route_functions(dynamics: dict[str, ca.Function], n_state: int, n_param: int, steps: int,
                    search_horizon: float, stem: str) -> list[ca.Function]:
    """The route's CasADi Functions, named stem_*: search_step(x, p) → (x_next, h, hc), one fixed
    (RK4) step of the search in physical time; residual(z, p) → (G, G_z), `steps` steps in scaled time;
    residual_check(z, p) → G at 2 × `steps`."""
    x, p, scale = ca.SX.sym("x", n_state), ca.SX.sym("p", n_param), ca.SX.sym("T")

    def call(name: str, at: ca.SX) -> ca.SX:
        return dynamics[name](*ca.vertsplit(at), *ca.vertsplit(p))

    flow = ca.Function("flow", [x, p], [call("flow", x)])
    guard = ca.Function("guard", [x, p], [call("guard", x)])
    reset = ca.Function("reset", [x, p], [call("reset", x)])
    dt = search_horizon / SEARCH_SAMPLES
    x_next = rk4_step(flow, x, dt, p)
    search_step = ca.Function(f"{stem}_search_step", [x, p],
                              [x_next, call("guard", x_next), call("heelstrike_condition", x_next)],
                              ["x", "p"], ["x_next", "h", "hc"], {"cse": True})

    z, pm = ca.MX.sym("z", n_state + 1), ca.MX.sym("p", n_param)

    def chained(step: ca.Function, n_steps: int, start: list[ca.MX]) -> list[ca.MX]:
        """`step` n_steps times (a loop in C: CasADi's mapaccum), its first outputs fed back."""
        chain = step.mapaccum("chain", n_steps, len(start))
        fixed = [ca.repmat(z[n_state], 1, n_steps), ca.repmat(pm, 1, n_steps)]
        outs = chain(*start, *fixed)
        outs = [outs] if isinstance(outs, ca.MX) else list(outs)
        return [out[:, out.size2() - out.size2() // n_steps:] for out in outs]

    # The end state with its sensitivity S = d(state)/dz carried through each step (forward
    # variational equations of the discrete map: S' = step_x S + step_T e_T), the step's own
    # Jacobian by AD in SX, so that the C loops over one straight-line step of 4 + 4 x 5 values.
    h = 1.0 / steps
    x_next = dop853_step(flow, x, scale, h, p)
    sens = ca.SX.sym("S", n_state, n_state + 1)
    step_z = ca.jacobian(x_next, ca.vertcat(x, scale))
    sens_next = step_z[:, :n_state] @ sens + ca.horzcat(ca.SX.zeros(n_state, n_state), step_z[:, n_state])
    step = ca.Function("step", [x, sens, scale, p], [x_next, sens_next], {"cse": True})
    end, end_sens = chained(step, steps, [z[:n_state], ca.horzcat(ca.MX.eye(n_state), ca.MX.zeros(n_state, 1))])
    xe = ca.SX.sym("x_end", n_state)
    ends = ca.Function("ends", [xe, p], [ca.vertcat(reset(xe, p), guard(xe, p)),
                                         ca.jacobian(ca.vertcat(reset(xe, p), guard(xe, p)), xe)], {"cse": True})
    g_end, g_end_x = ends(end, pm)
    g = g_end - ca.vertcat(z[:n_state], 0)
    g_z = g_end_x @ end_sens - ca.horzcat(ca.vertcat(ca.MX.eye(n_state), ca.MX.zeros(1, n_state)),
                                          ca.MX.zeros(n_state + 1, 1))
    route = ca.Function(f"{stem}_residual", [z, pm], [g, ca.densify(g_z)], ["z", "p"], ["G", "G_z"])
    # The same residual at twice the steps, without its Jacobian: the integration check.
    plain = ca.Function("plain", [x, scale, p], [dop853_step(flow, x, scale, 0.5 * h, p)], {"cse": True})
    (end2,) = chained(plain, 2 * steps, [z[:n_state]])
    g2 = ends(end2, pm)[0] - ca.vertcat(z[:n_state], 0)
    check = ca.Function(f"{stem}_residual_check", [z, pm], [g2], ["z", "p"], ["G"])
    return [search_step, route, check]


_C_HEADER = r"""/* {{ header }} */
{% if closed_form %}
/* The generated route of the {{ title }} ({{ walker }}), its variant {{ model }}: its period-one gait and the return map's
{% else %}
/* The generated route of the {{ title }} ({{ walker }}): its period-one gait and the return map's
{% endif %}
{% if closed_form %}
   Jacobian in C (codegen/two_legged_route.py). The stance flow is its closed form
   ({{ closed_form }}: no integration, the search's steps and the residual's check exact), Newton solves
{% else %}
   Jacobian in C (codegen/two_legged_route.py). The stance flow is integrated in scaled time by
   DOP853's 8th-order formula at {{ steps }} fixed steps, Newton solves
{% endif %}
   G(x+, T) = [R(Phi(x+, T)) - x+; h(Phi(x+, T))] = 0, and the Jacobian of the return map follows
   from G's at the root by implicit differentiation of the guard (the saltation term).

   State ({{ n_state }}): {{ state | join(", ") }}. Parameters ({{ n_param }}), in this order: {{ parameters | join(", ") }}.

   No eigenvalues here: the eigenvalues of a general (non-symmetric) {{ n_state }} x {{ n_state }} matrix need
   an iterative QR algorithm (LAPACK's dgeev), not straight-line code, and this library links no
   LAPACK. Pass the Jacobian to your eigenvalue routine; rimless (Python) uses numpy.linalg.eigvals. */
#ifndef {{ guard_macro }}
#define {{ guard_macro }}

#ifndef RIMLESS_API
#if defined(__GNUC__) && __GNUC__ >= 4
#define RIMLESS_API __attribute__((visibility("default")))
#else
#define RIMLESS_API
#endif
#endif

#ifdef __cplusplus
extern "C" {
#endif

#define {{ macro }}_N_STATE {{ n_state }}
#define {{ macro }}_N_PARAMETERS {{ n_param }}

/* The route's statuses (0: success). */
typedef enum {
  {{ macro }}_OK = 0,
{% for s in statuses %}
  {{ macro }}_ERR_{{ s.name }} = {{ s.code }}{{ "," if not loop.last }} /* {{ s.message }} */
{% endfor %}
} {{ prefix }}_status;

/* The period-one gait near the post-heelstrike state guess[{{ macro }}_N_STATE] of the walker
   p[{{ macro }}_N_PARAMETERS]: the post-heelstrike state, the step period and the return map's
   Jacobian dP/dx+ (row-major, jacobian[i * {{ macro }}_N_STATE + j] = dP_i/dx+_j).

   Newton on (state, period) from guess and the time of its first heelstrike (a search of
   {{ search_samples }} fixed RK4 steps over {{ search_horizon }} time units), to a residual below {{ newton_tolerance }}. Returns 0, or
   NULL_POINTER; NONFINITE_INPUT (a NaN or infinite guess or parameter); PARAMETER_SIGN (a
   parameter not of its sign: {{ sign_words }}); NO_HEELSTRIKE (none
   within the search from guess); NO_FIXED_POINT (no convergence in {{ max_iterations }} steps, a singular
   Newton matrix, or a gait whose step is not the first heelstrike from its state);
   STEP_TOO_LONG (the residual recomputed at twice the steps moves by more than {{ route_tolerance }}: the
   fixed steps do not resolve this step); NONFINITE_RESULT. The outputs are written only on 0. */
RIMLESS_API int {{ prefix }}_fixed_point(const double *guess, const double *p, double *state, double *period,
{{ " " * (prefix | length + 28) }}double *jacobian);

#ifdef __cplusplus
}
#endif

#endif
"""

_C_SOURCE = r"""/* {{ header }} */
#include "{{ prefix }}_route.h"

#include <math.h>
#include <string.h>

/* Hidden: the library exports only what {{ prefix }}_route.h declares RIMLESS_API. */
#if defined(__GNUC__)
#pragma GCC visibility push(hidden)
#endif
#include "{{ prefix }}_route_casadi.h"

#define N_STATE {{ n_state }}
#define N_Z {{ n_state + 1 }}
#define N_PARAMETERS {{ n_param }}
#define SEARCH_SAMPLES {{ search_samples }}
#define SEARCH_STEP {{ search_step }}
#define NEWTON_TOLERANCE {{ newton_tolerance }}
#define NEWTON_MAX_ITERATIONS {{ max_iterations }}
#define ROUTE_TOLERANCE {{ route_tolerance }}
/* CasADi's work arrays, the largest any of the route's Functions needs. */
#define SZ_ARG {{ sz_arg }}
#define SZ_RES {{ sz_res }}
#define SZ_IW {{ sz_iw }}
#define SZ_W {{ sz_w }}

typedef struct {
  const casadi_real *arg[SZ_ARG];
  casadi_real *res[SZ_RES];
  casadi_int iw[SZ_IW];
  casadi_real w[SZ_W];
} work;

static int all_finite(const double *v, int n) {
  int k;
  for (k = 0; k < n; ++k) {
    if (!isfinite(v[k])) return 0;
  }
  return 1;
}

static int sign(double v) { return (v > 0) - (v < 0); }

/* The one check of the parameters every entry point of this route makes: finite, then the sign
   each has in the walker's table, in its order. */
static int check_params(const double *p) {
  if (!all_finite(p, N_PARAMETERS)) return {{ macro }}_ERR_NONFINITE_INPUT;
{% for i, name, test in sign_checks %}
  if (!(p[{{ i }}] {{ test }})) return {{ macro }}_ERR_PARAMETER_SIGN;  /* {{ name }} */
{% endfor %}
  return 0;
}

/* The first heelstrike from x0: the sampled times just before and after it. */
static int first_heelstrike(work *wk, const double *x0, const double *p, double *t_low, double *t_high,
                            double *t_guess) {
  double x[N_STATE], x_next[N_STATE], h = 0, h_prev = 0, hc = 0;
  int k;
  memcpy(x, x0, sizeof x);
  for (k = 1; k <= SEARCH_SAMPLES; ++k) {
    wk->arg[0] = x;
    wk->arg[1] = p;
    wk->res[0] = x_next;
    wk->res[1] = &h;
    wk->res[2] = &hc;
    if ({{ stem }}_search_step(wk->arg, wk->res, wk->iw, wk->w, 0) != 0) return {{ macro }}_ERR_NO_HEELSTRIKE;
    if (!all_finite(x_next, N_STATE) || !isfinite(h) || !isfinite(hc)) return {{ macro }}_ERR_NO_HEELSTRIKE;
    if (k > 1 && sign(h) != sign(h_prev) && hc > 0) {
      *t_low = (k - 1) * SEARCH_STEP;
      *t_high = k * SEARCH_STEP;
      *t_guess = *t_low + SEARCH_STEP * h_prev / (h_prev - h);
      return 0;
    }
    h_prev = h;
    memcpy(x, x_next, sizeof x);
  }
  return {{ macro }}_ERR_NO_HEELSTRIKE;
}

/* Solves a z = b in place (a column-major N_Z x N_Z, destroyed; b becomes z) by Gaussian
   elimination with partial pivoting. Returns 0, or 1 where a is singular. */
static int solve(double *a, double *b) {
  int i, j, k, pivot;
  double t;
  for (k = 0; k < N_Z; ++k) {
    pivot = k;
    for (i = k + 1; i < N_Z; ++i) {
      if (fabs(a[k * N_Z + i]) > fabs(a[k * N_Z + pivot])) pivot = i;
    }
    if (!(a[k * N_Z + pivot] != 0)) return 1;
    if (pivot != k) {
      for (j = 0; j < N_Z; ++j) {
        t = a[j * N_Z + k];
        a[j * N_Z + k] = a[j * N_Z + pivot];
        a[j * N_Z + pivot] = t;
      }
      t = b[k];
      b[k] = b[pivot];
      b[pivot] = t;
    }
    for (i = k + 1; i < N_Z; ++i) {
      t = a[k * N_Z + i] / a[k * N_Z + k];
      for (j = k; j < N_Z; ++j) a[j * N_Z + i] -= t * a[j * N_Z + k];
      b[i] -= t * b[k];
    }
  }
  for (k = N_Z - 1; k >= 0; --k) {
    for (j = k + 1; j < N_Z; ++j) b[k] -= a[j * N_Z + k] * b[j];
    b[k] /= a[k * N_Z + k];
  }
  return 0;
}

static double max_abs(const double *v, int n) {
  double m = 0;
  int k;
  for (k = 0; k < n; ++k) m = fabs(v[k]) > m ? fabs(v[k]) : m;
  return m;
}

int {{ prefix }}_fixed_point(const double *guess, const double *p, double *state, double *period,
{{ " " * (prefix | length + 16) }}double *jacobian) {
  work wk;
  double z[N_Z], g[N_Z], g_z[N_Z * N_Z], a[N_Z * N_Z], dz[N_Z], g_check[N_Z];
  double t_low, t_high, t_guess, j_out[N_STATE * N_STATE];
  int status, it, i, k, converged = 0;
  if (!guess || !p || !state || !period || !jacobian) return {{ macro }}_ERR_NULL_POINTER;
  if (!all_finite(guess, N_STATE)) return {{ macro }}_ERR_NONFINITE_INPUT;
  status = check_params(p);
  if (status) return status;
  status = first_heelstrike(&wk, guess, p, &t_low, &t_high, &t_guess);
  if (status) return status;
  memcpy(z, guess, N_STATE * sizeof(double));
  z[N_STATE] = t_guess;
  for (it = 0; it <= NEWTON_MAX_ITERATIONS; ++it) {
    wk.arg[0] = z;
    wk.arg[1] = p;
    wk.res[0] = g;
    wk.res[1] = g_z;
    if ({{ stem }}_residual(wk.arg, wk.res, wk.iw, wk.w, 0) != 0) return {{ macro }}_ERR_NO_FIXED_POINT;
    if (!all_finite(g, N_Z) || !all_finite(g_z, N_Z * N_Z)) return {{ macro }}_ERR_NO_FIXED_POINT;
    if (max_abs(g, N_Z) < NEWTON_TOLERANCE) {
      converged = 1;
      break;
    }
    if (it == NEWTON_MAX_ITERATIONS) break;
    memcpy(a, g_z, sizeof a);
    for (k = 0; k < N_Z; ++k) dz[k] = -g[k];
    if (solve(a, dz)) return {{ macro }}_ERR_NO_FIXED_POINT;
    for (k = 0; k < N_Z; ++k) z[k] += dz[k];
    if (!all_finite(z, N_Z) || !(z[N_STATE] > 0)) return {{ macro }}_ERR_NO_FIXED_POINT;
  }
  if (!converged) return {{ macro }}_ERR_NO_FIXED_POINT;
  /* The integration at twice the steps: the N-step error of the end state. */
  wk.arg[0] = z;
  wk.arg[1] = p;
  wk.res[0] = g_check;
  if ({{ stem }}_residual_check(wk.arg, wk.res, wk.iw, wk.w, 0) != 0) return {{ macro }}_ERR_NONFINITE_RESULT;
  for (k = 0; k < N_Z; ++k) g_check[k] -= g[k];
  if (!all_finite(g_check, N_Z)) return {{ macro }}_ERR_NONFINITE_RESULT;
  if (max_abs(g_check, N_Z) > ROUTE_TOLERANCE) return {{ macro }}_ERR_STEP_TOO_LONG;
  /* The step must end at the first heelstrike from the gait's own state. */
  status = first_heelstrike(&wk, z, p, &t_low, &t_high, &t_guess);
  if (status) return {{ macro }}_ERR_NO_FIXED_POINT;
  if (z[N_STATE] < t_low - SEARCH_STEP || z[N_STATE] > t_high + SEARCH_STEP) return {{ macro }}_ERR_NO_FIXED_POINT;
  /* dP/dx+ = (A + I) - a c / d from G_z = [[A, a], [c, d]] (column-major). */
  if (!(g_z[N_STATE * N_Z + N_STATE] != 0)) return {{ macro }}_ERR_NO_FIXED_POINT;
  for (i = 0; i < N_STATE; ++i) {
    for (k = 0; k < N_STATE; ++k) {
      j_out[i * N_STATE + k] = g_z[k * N_Z + i] + (i == k ? 1.0 : 0.0)
                               - g_z[N_STATE * N_Z + i] * g_z[k * N_Z + N_STATE] / g_z[N_STATE * N_Z + N_STATE];
    }
  }
  if (!all_finite(j_out, N_STATE * N_STATE) || !all_finite(z, N_Z)) return {{ macro }}_ERR_NONFINITE_RESULT;
  memcpy(state, z, N_STATE * sizeof(double));
  *period = z[N_STATE];
  memcpy(jacobian, j_out, sizeof j_out);
  return 0;
}
"""


def _render(template: str, context: dict) -> str:
    env = jinja2.Environment(undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                             keep_trailing_newline=True)
    return env.from_string(template).render(**context)


def header_name(prefix: str) -> str:
    """The public header of the route of C prefix `prefix` (its one spelling)."""
    return f"{prefix}_route.h"


def _closed_form_variants(walker: dict) -> list[tuple[str, dict]]:
    """The walker's variants that get a route of their own (`write`): those with a closed-form
    flow (functions.flow_closed_form) and a c_prefix of their own, in walker.toml's order."""
    return [(model, table) for model, table in walker.get("variant", {}).items()
            if "flow_closed_form" in table.get("functions", {}) and "c_prefix" in table]


def headers(walker: dict) -> list[str]:
    """The public headers `write` gives the walker (walker.toml's table): <c_prefix>_route.h, then
    one per variant with a route of its own; none without the capability generated_route."""
    if not walker["capabilities"].get("generated_route"):
        return []
    return [header_name(prefix) for prefix in
            (walker["c_prefix"], *(table["c_prefix"] for _, table in _closed_form_variants(walker)))]


def write(c_dir: Path, dynamics: dict[str, ca.Function], walker: dict, parameters: tuple[str, ...],
          header: str) -> dict:
    """Write the walker's generated route into c_dir (<c_prefix>_route.{c,h} and
    <c_prefix>_route_casadi.{c,h}), and one for each variant with a closed-form flow and a
    c_prefix of its own; return its record for the walker's manifest (what
    rimless._two_legged_route binds), the variants' under `variants`."""
    record = _write_one(c_dir, dynamics, walker, parameters, header, walker["c_prefix"], None, None)
    variants = {}
    for model, table in _closed_form_variants(walker):
        roles = table["functions"]
        mapped = {**{role: dynamics[role] for role in ("guard", "heelstrike_condition", "reset")},
                  **{role: dynamics[name] for role, name in roles.items()}}
        variants[model] = _write_one(c_dir, mapped, walker, parameters, header, table["c_prefix"],
                                     roles["flow_closed_form"], model)
    if variants:
        record["variants"] = variants
    return record


def sign_checks(walker: dict, parameters: Sequence[str]) -> list[tuple[int, str, str]]:
    """The C test of each parameter's sign (its index, name and test, e.g. ``> 0``), from the
    walker's table ([[parameters]] sign, PARAMETER_SIGNS), in the order of `parameters`: every
    generated C entry point of a two-legged walker checks its parameter vector by these (the route
    here, the step map in codegen/step_map_route.py)."""
    signs = {row["name"]: row.get("sign", "real") for row in walker["parameters"]}
    if sorted(signs) != sorted(parameters) or not set(signs.values()) <= set(PARAMETER_SIGNS):
        raise SystemExit(f"walker {walker['name']!r}: [[parameters]] {signs} must give each of {list(parameters)} "
                         f"one of the signs {list(PARAMETER_SIGNS)}")
    return [(i, name, PARAMETER_SIGNS[signs[name]]) for i, name in enumerate(parameters)
            if PARAMETER_SIGNS[signs[name]] is not None]


def sign_words(checks: list[tuple[int, str, str]]) -> str:
    """The sign checks in words, for a header's comment."""
    return ", ".join(f"{name} {test}" for _, name, test in checks) or "none here, every parameter is real"


def _write_one(c_dir: Path, dynamics: dict[str, ca.Function], walker: dict, parameters: tuple[str, ...],
               header: str, prefix: str, closed_form: str | None, model: str | None) -> dict:
    """One route (`write`): by DOP853 over the walker's flow, or by the closed form `closed_form`."""

    table = walker["generated_route"]
    steps, horizon = int(table["steps"]), float(walker["search_horizon"])
    state = tuple(walker["state"])
    stem = f"{prefix}_route_cg"
    functions = (closed_form_route_functions(dynamics, len(state), len(parameters), horizon, stem) if closed_form
                 else route_functions(dynamics, len(state), len(parameters), steps, horizon, stem))
    casadi_c(f"{prefix}_route_casadi", functions, c_dir, header)
    statuses = _statuses()
    checks = sign_checks(walker, parameters)
    context = {
        "sign_checks": checks,
        "sign_words": sign_words(checks),
        "header": header, "title": walker["title"], "walker": walker["name"], "prefix": prefix,
        "macro": prefix.upper(), "guard_macro": f"{prefix.upper()}_ROUTE_H", "stem": stem, "steps": steps,
        "closed_form": closed_form, "model": model,
        "state": state, "parameters": parameters, "n_state": len(state), "n_param": len(parameters),
        "statuses": statuses, "search_samples": SEARCH_SAMPLES, "search_horizon": f"{horizon:g}",
        "search_step": repr(horizon / SEARCH_SAMPLES), "newton_tolerance": repr(NEWTON_TOLERANCE),
        "max_iterations": NEWTON_MAX_ITERATIONS, "route_tolerance": repr(ROUTE_TOLERANCE),
        "sz_arg": max(f.sz_arg() for f in functions), "sz_res": max(f.sz_res() for f in functions),
        "sz_iw": max(1, *(f.sz_iw() for f in functions)), "sz_w": max(1, *(f.sz_w() for f in functions)),
    }
    (c_dir / header_name(prefix)).write_text(_render(_C_HEADER, context))
    (c_dir / f"{prefix}_route.c").write_text(_render(_C_SOURCE, context))
    return {"fixed_point": f"{prefix}_fixed_point", "header": header_name(prefix), "steps": 0 if closed_form else steps,
            "search_samples": SEARCH_SAMPLES, "search_horizon": horizon, "newton_tolerance": NEWTON_TOLERANCE,
            "route_tolerance": ROUTE_TOLERANCE, "statuses": statuses}
