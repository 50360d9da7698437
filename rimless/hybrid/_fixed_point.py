"""The steady gait: the fixed point of the step map, by the generated route or by CVODES."""
from __future__ import annotations

import ctypes
import dataclasses
import functools
from typing import Any

import numpy as np

from rimless import _library
from rimless._binding import cparams
from rimless._inputs import real
from rimless._limits import MAX_TORQUE_ANGLE
from rimless.errors import GaitError
from rimless.hybrid._flow import casadi_errors, check_model, impact, machinery, param_vector
from rimless.hybrid._step import checked_impact_guess, fail, gait_failure, step, validate_inputs
from rimless.params import Params, resolve_params


@dataclasses.dataclass(frozen=True)
class FixedPoint:
    """The steady gait: thd_minus and thd_plus [rad/s], period [s], the Floquet multiplier
    dθ̇⁻_{i+1}/dθ̇⁻_i [1] (the exact Q̄), and the route that found it ("rk" or "cvodes")."""

    thd_minus: float
    thd_plus: float
    period: float
    multiplier: float     # dθ̇⁻_{i+1}/dθ̇⁺_i at the fixed point: the exact Floquet Q̄
    integrator: str = "cvodes"  # the route that found it: "rk" (generated C) or "cvodes"


def _initial_guess(u0, t_set, params, model) -> float:
    """θ̇⁺ to start Newton from: the analytic linear gait where it exists, else a scan.

    The guess only starts the iteration; the answer is the hybrid map's own fixed point.
    """
    from rimless import analytic
    try:
        return impact(params)[2] * analytic.steady_velocity(u0, t_set, params)
    except GaitError:
        return _scan_guess(u0, t_set, params, model)


@casadi_errors
def _scan_guess(u0, t_set, params, model, samples: int = 33, max_steps: int = 300,
                at_guess: GaitError | None = None) -> float:
    """Find a fixed point of P(θ̇⁺) = cos α θ̇⁻(θ̇⁺) without the analytic solution.

    Where no sampled velocity completes a step, the verdict is `at_guess` (how the step from the
    linear gait's velocity failed) when given, else the failure most samples meet.

    Sample P on a geometric grid of post-impact velocities. A sign change of P(v) - v brackets a
    fixed point. Otherwise walk: from the defined sample nearest to where P pushes the gait,
    iterate v ← P(v), as the walker itself would, until it settles (a fixed point: returned as
    the Newton guess) or a step fails (that failure, raised as GaitError, is the verdict).
    """
    candidates = params.omega * np.geomspace(*SCAN_RANGE, samples)
    values: list[tuple[float, float]] = []
    failures: list[str] = []
    prev = None
    for v in candidates:
        try:
            h = step(v, u0, t_set, params, model).thd_plus - v
        except GaitError as exc:
            failures.append(exc.reason)
            prev = None
            continue
        if prev is not None and np.sign(h) != np.sign(prev[1]):
            v0, h0 = prev
            return float(v0 - h0 * (v - v0) / (h - h0))
        prev = (v, h)
        values.append((v, h))
    if not values:
        reason = at_guess.reason if at_guess is not None else max(set(failures), key=failures.count)
        raise fail(reason, "no fixed point: no post-impact velocity gives a complete step",
                    u0, t_set, params, model)
    v = values[-1][0] if values[-1][1] > 0 else values[0][0]
    for _ in range(max_steps):
        try:
            nxt = step(v, u0, t_set, params, model).thd_plus
        except GaitError as exc:
            raise fail(exc.reason, f"no fixed point: walking from the defined velocities, the gait "
                        f"reaches a failed step at thd_plus={v:.4g} rad/s ({exc})", u0, t_set, params, model) from None
        if abs(nxt - v) < SCAN_SETTLED * max(1.0, v):
            return float(nxt)
        v = nxt
    raise fail("NO_FIXED_POINT", f"no fixed point: the step map did not settle in {max_steps} steps",
                u0, t_set, params, model)


# The post-impact velocities _scan_guess samples, in units of ω: from a crawl (10⁻³ ω) to ten
# times the velocity at which a step lasts about one time constant, beyond every gait of (12).
SCAN_RANGE = (1e-3, 10.0)
# The walk of _scan_guess has settled when a step changes θ̇⁺ by less than this (relative): it only
# starts Newton, which then converges to 1e-14, so a loose test saves steps near a slow gait.
SCAN_SETTLED = 1e-9
# The CVODES route re-simulates the gait Newton found with `step`, an independent integration of
# the same flow: both sit near 1e-13, so a gap above 1e-9 (relative) means Newton stopped at a
# point that is not a fixed point (a converged-looking iterate at the edge of the basin).
FIXED_POINT_CHECK = 1e-9

INTEGRATORS = ("rk", "cvodes")

# The generated route takes a fixed number of steps per phase, so its error grows with the step's
# length in units of 1/ω, about as (ωT)⁶; its bound lives in codegen/hybrid.py (MAX_STEP_ANGLE),
# and the generated check (rimless_hybrid_check_gait) applies it to the gait found. Here it routes
# a step predicted longer (by the linear T*) to CVODES before calling the generated route.
RK_MAX_STEP_ANGLE: float = _library.manifest()["hybrid"]["route_step_angle"]


def fixed_point(u0: float, t_set: float, params: Params | None = None, model: str = "nonlinear",
                guess: float | None = None, integrator: str = "rk") -> FixedPoint:
    """The steady gait: a fixed point of the step map, found by Newton with exact derivatives.

    integrator="rk" (default) solves it in one call of generated C (codegen/hybrid.py: CasADi's
    RK4 with Richardson extrapolation and its fast_newton rootfinder; within 2e-11 of the CVODES
    answer in `make verify`) and checks every failure mode at the gait found. It serves steps up
    to RK_MAX_STEP_ANGLE/ω long (FixedPoint.integrator says which route ran). Where that route does not
    give a checked gait, or with integrator="cvodes", CasADi's Newton rootfinder on (θ̇⁺, τ)
    over CVODES decides (tolerance 1e-14), and the result is re-simulated with `step`.

    Parameters
    ----------
    u0 : float
        Torque held after each impact [N·m].
    t_set : float
        Settling time: how long the torque is held [s].
    params : Params, optional
        The walker (default: the paper's).
    model : {"nonlinear", "linear"}
        The stance dynamics: (13), or its linearisation (14).
    guess : float, optional
        θ̇⁺ to start Newton from [rad/s] (default: the analytic linear gait, else a scan).
    integrator : {"rk", "cvodes"}
        The route (see above).

    Returns
    -------
    FixedPoint
        θ̇⁻ and θ̇⁺ [rad/s], the period [s], the Floquet multiplier [1] and the route taken.

    Raises
    ------
    GaitError
        Where the walker has no gait; `.reason` names the condition.
    """
    check_model(model)
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
    params = resolve_params(params)
    u0, t_set = validate_inputs(u0, t_set)
    if params.omega * t_set > MAX_TORQUE_ANGLE:
        raise GaitError("SETTLING_TIME", f"no resolvable gait holds the torque for omega T_set = {params.omega * t_set:.4g} "
                        f"time constants (at most {MAX_TORQUE_ANGLE:g}): the step would have to start within "
                        f"e^-{MAX_TORQUE_ANGLE:g} of the unstable equilibrium's manifold (u0={u0:g}, t_set={t_set:g})")
    try:
        v0 = _initial_guess(u0, t_set, params, model) if guess is None else real("guess", guess)
        if integrator == "rk":
            found = _fixed_point_generated(u0, t_set, params, model, v0)
            if found is not None:
                return found
        return _fixed_point_cvodes(u0, t_set, params, model, v0, retry=guess is None)
    except GaitError as exc:
        # The routes step the walker from trial velocities; where every trial fails, or the gait
        # found fails a check, the step's reason is this gait's (the names of rimless.analytic).
        raise gait_failure(exc) from None


@functools.cache
def _generated_api() -> tuple[Any, dict[str, int]]:
    """rimless_hybrid_fixed_point of the library (ctypes) and the gait vector's field indices."""
    fn = _library.load().rimless_hybrid_fixed_point
    fn.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                   ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_double)]
    fn.restype = ctypes.c_int
    return fn, {name: k for k, name in enumerate(_library.manifest()["hybrid"]["gait_fields"])}


def generated_gait(u0: float, t_set: float, params: Params, model: str,
                   guess: tuple[float, float]) -> tuple[int, dict[str, float]]:
    """One call of the generated route (rimless_hybrid_fixed_point, C): its acceptance status and the
    gait vector by field name (rimless_hybrid.h). Thread-safe: the buffers are this call's own.

    Parameters
    ----------
    u0 : float
        Torque [N·m].
    t_set : float
        Settling time [s].
    params : Params
        The walker.
    model : {"nonlinear", "linear"}
        The stance model.
    guess : (float, float)
        Newton's start: the post-impact velocity [rad/s] and the passive duration [s].

    Returns
    -------
    (int, dict)
        The status code (0: every check passed) and the gait's fields.
    """
    fn, fields = _generated_api()
    gait = (ctypes.c_double * len(fields))()
    start = (ctypes.c_double * 2)(*guess)
    status = fn(cparams(params), _library.manifest()["hybrid"]["models"].index(model),
                u0, t_set, start, gait)
    return status, {name: gait[k] for name, k in fields.items()}


def _fixed_point_generated(u0: float, t_set: float, params: Params, model: str, v0: float) -> FixedPoint | None:
    """The generated route, or None where it does not end at a gait that passes every check."""
    from rimless import analytic
    try:
        period = analytic.linear_period(u0, t_set, params)
    except GaitError:
        return None  # no linear period to start τ from: the CVODES route searches instead
    if params.omega * period > RK_MAX_STEP_ANGLE:
        return None  # a long step for the fixed resolution: CVODES chooses its own steps
    status, gait = generated_gait(u0, t_set, params, model, (v0, period - t_set))
    if status:
        return None
    return FixedPoint(gait["thd_minus"], gait["thd_plus"], t_set + gait["tau"], gait["multiplier"], "rk")


@casadi_errors
def _fixed_point_cvodes(u0: float, t_set: float, params: Params, model: str, v0: float,
                        retry: bool) -> FixedPoint:
    m = machinery(model)

    def newton(v_start: float) -> np.ndarray:
        # τ is guessed from this model's own flow (by angle), never from the linear closed form:
        # the nonlinear period can differ from T* by tens of percent near the barrier.
        tau_start = checked_impact_guess(v_start, u0, t_set, params, model)
        p = param_vector(params)
        om = float(m.omega(p))      # Newton works on (θ̇⁺/ω, ωτ): see _machinery
        scaled = np.array(m.fixed_point_scaled([v_start / om, tau_start * om], [u0, t_set, *p])).ravel()
        return np.array([scaled[0] * om, scaled[1] / om])

    try:
        sol = newton(v0)
    except (RuntimeError, GaitError) as first:
        if not retry:
            raise fail("NO_FIXED_POINT", f"Newton on the step map failed from the given guess: "
                        f"{str(first).splitlines()[0]}", u0, t_set, params, model) from None
        # The linear guess can lie outside this model's basin: search the model's own step map.
        try:
            sol = newton(_scan_guess(u0, t_set, params, model,
                                     at_guess=first if isinstance(first, GaitError) else None))
        except RuntimeError as exc:
            raise fail("NO_FIXED_POINT", f"Newton on the step map failed: {str(exc).splitlines()[0]}",
                        u0, t_set, params, model) from None
    s = step(sol[0], u0, t_set, params, model, multiplier=True)
    if abs(s.thd_plus - sol[0]) > FIXED_POINT_CHECK * max(1.0, sol[0]):
        raise fail("NO_FIXED_POINT", f"Newton converged to a point that is not a fixed point "
                    f"(residual {s.thd_plus - sol[0]:.3g})", u0, t_set, params, model)
    return FixedPoint(s.thd_minus, float(sol[0]), s.period, s.multiplier)


def floquet_qbar(u0: float, t_set: float, params: Params | None = None, model: str = "nonlinear",
                 integrator: str = "rk") -> float:
    """The exact Floquet multiplier dθ̇⁻_{i+1}/dθ̇⁺_i at the fixed point, the simulated walker's Q̄.

    CasADi sensitivities through the impact (no finite differences), including the event-time
    correction; see `fixed_point` for the two routes.

    Parameters
    ----------
    u0 : float
        Torque held after each impact [N·m].
    t_set : float
        Settling time: how long the torque is held [s].
    params : Params, optional
        The walker (default: the paper's).
    model : {"nonlinear", "linear"}
        The stance dynamics: (13), or its linearisation (14).
    integrator : {"rk", "cvodes"}
        "rk": the generated C route, with CVODES where it does not apply; "cvodes": CVODES only.

    Returns
    -------
    float
        The multiplier [1] (dimensionless); |Q̄| < 1 is a stable gait.

    Raises
    ------
    GaitError
        Where the walker has no gait; `.reason` names the condition.
    """
    return fixed_point(u0, t_set, params, model, integrator=integrator).multiplier
