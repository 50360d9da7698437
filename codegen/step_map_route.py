"""The generated C step map of a two-legged walker (capability ``generated_route``): one step from
a post-heelstrike state to the next, and a threaded batch of them (issue #29: the engine of the
basins, the bifurcation diagram and the cascade's independent checks).

A step from x⁺ takes the route's first-heelstrike search (codegen/two_legged_route.py and
rimless._nstate share it): SEARCH_SAMPLES samples over the walker's search_horizon, the guard h at
each, and the first sign change where the heelstrike condition holds brackets the heelstrike.
Here the flow is integrated by DOP853's 8th-order formula in steps of `stride` samples (the
walker's spec.py STEP_MAP), accurate to rounding, and the samples between are read off each
step's cubic Hermite interpolant (from the states and the flow at its ends: no further flow
evaluation; it only brackets, as the route's RK4 samples do). Newton on the length τ of the
last piece from the step's start x_c,

    h(Φ_τ(x_c)) = 0,   Φ_τ one DOP853 step of size τ, dh/dτ by CasADi's forward AD,

gives the impact, the reset R the next post-heelstrike state, and the step time is t_c + τ.

A fall ends the search before any heelstrike: where the stance leg's angle (STEP_MAP's
"stance", with the sign "forward_sign" it has when the walker falls forward) passes ±π/2 at a
sample, the hip is at the height of the stance foot, and the step is FALLS_FORWARD or
FALLS_BACKWARD. (The CVODES step map, rimless._nstate, has no such check: it searches on, so it
reports NO_HEELSTRIKE for these states, or a heelstrike of a walker gone through the ground.)

Written per walker into generated/<walker>/c/: <c_prefix>_step_map.{c,h} (the C API, from
codegen/templates/step_map.{c,h}.j2) and <c_prefix>_step_map_casadi.{c,h} (CasADi's Functions,
hidden). Its record in the walker's manifest is `step_map_route` (what rimless._batch binds).
"""
from __future__ import annotations

from pathlib import Path
from types import ModuleType

import casadi as ca
import jinja2

from codegen.c_files import casadi_c, status_table
from codegen.two_legged_route import (
    DOP853_A,
    DOP853_B,
    ROUTE_CONDITIONS,
    SEARCH_SAMPLES,
    dop853_step,
    route_functions,
    sign_checks,
    sign_words,
)

TEMPLATES = Path(__file__).resolve().parent / "templates"

# Newton on the last piece's length τ stops where |h| or the Newton step falls below this (the
# CVODES step map's impact-time rootfinder stops at |h| <= 1e-15, rimless._nstate).
GUARD_TOLERANCE = 1e-15
# From the bracket's linear interpolation (an error of order Δt² h'') Newton needs 3 or 4 steps.
GUARD_MAX_ITERATIONS = 12
# The stance leg passes the horizontal through the hip at this angle from the normal [rad].
FALL_ANGLE = 1.5707963267948966
# A batch gives each thread at least this many states (a step costs tens of microseconds, a
# thread's start tens), in interleaved blocks of BATCH_BLOCK states, so that the threads share
# every region of a basin (its falls are quick, its walks long).
MIN_STATES_PER_THREAD = 16
BATCH_BLOCK = 8
RIMLESS_MAX_THREADS = 64

# The step map's statuses: the route's NO_HEELSTRIKE (its code and meaning, the one table), its own
# conditions, then the C wrapper's codes of the same names as every walker's.
STEP_CONDITIONS = (
    next(c for c in ROUTE_CONDITIONS if c[0] == "NO_HEELSTRIKE"),
    ("FALLS_FORWARD", 3, "the walker falls forward: the stance leg passes the horizontal ahead before any heelstrike"),
    ("FALLS_BACKWARD", 4, "the walker falls backward: the stance leg passes the horizontal behind before any heelstrike"),
    ("BAD_STEP_COUNT", 5, "a batch's step count is below 1"),
    # The route's PARAMETER_SIGN (its meaning, the one table), appended so that the codes before keep their values.
    ("PARAMETER_SIGN", 6, next(c for c in ROUTE_CONDITIONS if c[0] == "PARAMETER_SIGN")[2]),
)
STEP_WRAPPER_STATUSES = ("NONFINITE_INPUT", "NONFINITE_RESULT", "NULL_POINTER", "OVERLAPPING_BUFFERS",
                         "INTEGRATOR_FAILED")
STEP_MESSAGES = {"INTEGRATOR_FAILED": "Newton on the impact time failed (no convergence, or a non-finite step)"}


def _statuses() -> list[dict]:
    return status_table(STEP_CONDITIONS, STEP_WRAPPER_STATUSES, STEP_MESSAGES)


def hermite(x0: ca.SX, f0: ca.SX, x1: ca.SX, f1: ca.SX, h: float, s: float) -> ca.SX:
    """The cubic Hermite interpolant of a step of size h from (x0, f0) to (x1, f1), at s in [0, 1]."""
    return ((2 * s**3 - 3 * s**2 + 1) * x0 + (s**3 - 2 * s**2 + s) * h * f0
            + (-2 * s**3 + 3 * s**2) * x1 + (s**3 - s**2) * h * f1)


def step_functions(dynamics: dict[str, ca.Function], n_state: int, n_param: int, search_horizon: float,
                   stride: int, stance: int, stem: str) -> list[ca.Function]:
    """The step map's CasADi Functions, named stem_*: coarse(x, f, p) -> (x_next, f_next), one DOP853
    step of `stride` samples from x with f = f(x) (its first stage), f_next = f(x_next) the next
    one's; samples(x, f, x_next, f_next, p) -> (h, hc, stance), the guard, the heelstrike condition
    and the stance angle at the step's `stride` samples (the Hermite interpolant's, the last one
    x_next itself); tail(x, tau, p) -> (h, h_tau, after), one DOP853 step of size tau, its guard, the
    guard's derivative in tau by forward AD and the reset of its end."""
    x, p, tau = ca.SX.sym("x", n_state), ca.SX.sym("p", n_param), ca.SX.sym("tau")
    fx, x1, f1 = ca.SX.sym("f", n_state), ca.SX.sym("x_next", n_state), ca.SX.sym("f_next", n_state)

    def call(name: str, at: ca.SX) -> ca.SX:
        return dynamics[name](*ca.vertsplit(at), *ca.vertsplit(p))

    flow = ca.Function("flow", [x, p], [call("flow", x)])
    h = stride * search_horizon / SEARCH_SAMPLES
    # DOP853 (codegen/two_legged_route.py's tableau), its first stage f(x) given, not computed:
    # the last step's f_next.
    stages: list[ca.SX] = []
    for i, a in enumerate(DOP853_A):
        y = x
        for j, a_ij in a.items():
            y = y + (h * a_ij) * stages[j]
        stages.append(fx if i == 0 else flow(y, p))
    x_next = x
    for b, k in zip(DOP853_B, stages):
        if b != 0.0:
            x_next = x_next + (h * b) * k
    coarse = ca.Function(f"{stem}_coarse", [x, fx, p], [x_next, flow(x_next, p)], ["x", "f", "p"],
                         ["x_next", "f_next"], {"cse": True})
    at = [hermite(x, fx, x1, f1, h, j / stride) for j in range(1, stride)] + [x1]
    samples = ca.Function(f"{stem}_samples", [x, fx, x1, f1, p],
                          [ca.vertcat(*(call("guard", y) for y in at)),
                           ca.vertcat(*(call("heelstrike_condition", y) for y in at)),
                           ca.vertcat(*(y[stance] for y in at))],
                          ["x", "f", "x_next", "f_next", "p"], ["h", "hc", "stance"], {"cse": True})
    end = dop853_step(flow, x, tau, 1.0, p)
    h_end = call("guard", end)
    tail = ca.Function(f"{stem}_tail", [x, tau, p], [h_end, ca.jacobian(h_end, tau), call("reset", end)],
                       ["x", "tau", "p"], ["h", "h_tau", "after"], {"cse": True})
    flow_fn = ca.Function(f"{stem}_flow", [x, p], [flow(x, p)], ["x", "p"], ["f"], {"cse": True})
    return [coarse, samples, tail, flow_fn]


def header_name(prefix: str) -> str:
    """The public header of the step map of C prefix `prefix` (its one spelling)."""
    return f"{prefix}_step_map.h"


def headers(walker: dict) -> list[str]:
    """The public header `write` gives the walker: none without the capability generated_route."""
    return [header_name(walker["c_prefix"])] if walker["capabilities"].get("generated_route") else []


def _render(name: str, context: dict) -> str:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(TEMPLATES), undefined=jinja2.StrictUndefined,
                             trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)
    return env.get_template(name).render(**context)


def write(c_dir: Path, dynamics: dict[str, ca.Function], walker: dict, wiring: ModuleType,
          parameters: tuple[str, ...], header: str) -> dict:
    """Write the walker's step map into c_dir (<c_prefix>_step_map.{c,h} and
    <c_prefix>_step_map_casadi.{c,h}); return its record for the walker's manifest."""
    state = tuple(walker["state"])
    spec = getattr(wiring, "STEP_MAP", None)
    if not (isinstance(spec, dict) and spec.get("stance") in state and spec.get("forward_sign") in (-1, 1)
            and isinstance(spec.get("stride"), int) and spec["stride"] >= 1 and SEARCH_SAMPLES % spec["stride"] == 0):
        raise SystemExit(f"walker {walker['name']!r}: spec.py must declare STEP_MAP = {{'stance': a stance angle of "
                         f"{state}, 'forward_sign': +1 or -1, its sign when the walker falls forward, 'stride': "
                         f"samples per DOP853 step, a divisor of {SEARCH_SAMPLES}}} for the step map, got {spec!r}")
    prefix = walker["c_prefix"]
    horizon = float(walker["search_horizon"])
    stem = f"{prefix}_step_cg"
    stride, stance = spec["stride"], state.index(spec["stance"])
    functions = step_functions(dynamics, len(state), len(parameters), horizon, stride, stance, stem)
    casadi_c(f"{prefix}_step_map_casadi", functions, c_dir, header)
    statuses = _statuses()
    checks = sign_checks(walker, parameters)
    context = {
        "sign_checks": checks, "sign_words": sign_words(checks),
        "header": header, "title": walker["title"], "walker": walker["name"], "prefix": prefix,
        "macro": f"{prefix.upper()}_STEP", "guard_macro": f"{prefix.upper()}_STEP_MAP_H", "stem": stem,
        "state": state, "parameters": parameters, "n_state": len(state), "n_param": len(parameters),
        "statuses": statuses, "search_samples": SEARCH_SAMPLES, "search_horizon": f"{horizon:g}",
        "search_step": repr(horizon / SEARCH_SAMPLES), "stride": stride,
        "guard_tolerance": repr(GUARD_TOLERANCE), "max_iterations": GUARD_MAX_ITERATIONS,
        "stance_index": stance, "stance_name": spec["stance"], "forward_sign": spec["forward_sign"],
        "fall_angle": repr(FALL_ANGLE), "min_states": MIN_STATES_PER_THREAD, "block": BATCH_BLOCK,
        "max_threads": RIMLESS_MAX_THREADS,
        "sz_arg": max(f.sz_arg() for f in functions), "sz_res": max(f.sz_res() for f in functions),
        "sz_iw": max(1, *(f.sz_iw() for f in functions)), "sz_w": max(1, *(f.sz_w() for f in functions)),
    }
    # The generated route's residual G(x, T) = [R(Phi(x, T)) - x; h(Phi(x, T))] with its Jacobian
    # G_z (codegen/two_legged_route.py, the same Function), serialised for rimless.chaos: Newton on
    # a period-2^k orbit and its multiplier, as the route's fixed point and Jacobian are.
    residual = route_functions(dynamics, len(state), len(parameters), int(walker["generated_route"]["steps"]),
                               horizon, f"{prefix}_orbit")[1]
    residual.save(str(c_dir.parent / "casadi" / f"{residual.name()}.casadi"))
    (c_dir / header_name(prefix)).write_text(_render("step_map.h.j2", context))
    (c_dir / f"{prefix}_step_map.c").write_text(_render("step_map.c.j2", context))
    return {"step_map": f"{prefix}_step_map", "step_map_batch": f"{prefix}_step_map_batch",
            "header": header_name(prefix), "search_samples": SEARCH_SAMPLES, "search_horizon": horizon,
            "stride": stride, "guard_tolerance": GUARD_TOLERANCE,
            "fall_angle": FALL_ANGLE, "stance": spec["stance"], "forward_sign": spec["forward_sign"], "statuses": statuses,
            "orbit_residual": residual.name(), "orbit_steps": int(walker["generated_route"]["steps"])}
