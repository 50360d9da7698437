"""The impacting walker as a hybrid system, integrated by CasADi.

Stance dynamics (13) or (14), torque (16), guard θ = φ + α/2 while moving forward, reset
θ̇⁺ = cos α θ̇⁻. The dynamics are the derivation's own, loaded from generated/casadi/*.casadi;
this module writes no formula of the model.

Each stance phase is integrated in two pieces by CVODES:
  1. the torque phase, time-scaled to [0, 1] with duration T_set;
  2. the passive phase, time-scaled with the unknown duration τ, where τ solves
     θ(τ) = θ⁻ by CasADi's Newton rootfinder.
Derivatives through the rootfinder follow from the implicit-function theorem, so the AD
derivative of θ̇⁻ includes the event-time correction exactly. The Newton iteration is started
from a second CVODES integration with θ as the independent variable (valid while θ̇ > 0, which
the energy check guarantees before it runs); it gives τ to integrator accuracy, and its samples
of θ̇(θ) serve the flight check.

`fixed_point` and `floquet_qbar` take a faster route by default: the same fixed-point problem
solved in one call of generated C (codegen/hybrid.py: CasADi's RK4, Richardson-extrapolated,
and its fast_newton rootfinder), agreeing with this module's CVODES route to about 1e-11. Where
it does not give a gait that passes every check, the CVODES route decides.
"""
from __future__ import annotations

import ctypes
import dataclasses
import functools
import math
import threading
from collections.abc import Callable
from typing import Any, TypeVar, cast

import casadi as ca
import numpy as np

from rimless import _library, _optional
from rimless._inputs import count, real
from rimless._limits import MAX_STEPS, MAX_TORQUE_ANGLE, MIN_RELATIVE_D0
from rimless.errors import GaitError
from rimless.params import Params, resolve_params

MODELS = ("nonlinear", "linear")
# CVODES settings. The stance flow is smooth and not stiff, so Adams (orders up to 12) with
# functional iteration beats the default BDF/Newton at tight tolerances: measured 3x faster, and
# the linear model's fixed point and Floquet multiplier agree with the closed forms to 1.1e-12
# (BDF: 1.4e-11; tolerance 1e-13: 1.4e-10), a hundred times inside the 1e-10 asked for.
# The state is integrated as (θ, θ̇/ω) over time in units of 1/ω (see _machinery), so the
# tolerances hold in any units; abstol 3e-15 on θ̇/ω is the 1e-14 rad/s of the SI state at the
# paper's ω = 3.13 rad/s (measured: the multiplier within 1.1e-12 of (47), the passive walker's
# two routes, u0 = 0 and T_set = 0, within 6.5e-13).
INTEGRATOR_OPTIONS: dict[str, Any] = {"abstol": 3e-15, "reltol": 1e-14, "max_num_steps": 100000,
                      "linear_multistep_method": "adams", "nonlinear_solver_iteration": "functional",
                      # A failed integration raises, and becomes a GaitError naming it; CVODES's and
                      # CasADi's own messages on the way there would only flood stderr.
                      "disable_internal_warnings": True, "show_eval_warnings": False}
ROOTFINDER_OPTIONS: dict[str, Any] = {"abstol": 1e-14, "max_iter": 30, "error_on_fail": True}
TORQUE_SAMPLES = 8      # states sampled in the torque phase (flight check, trajectories)
PASSIVE_SAMPLES = 16    # states sampled along θ in the passive phase
DENSE_SAMPLES = 40      # states per phase in simulate(trajectory=True)


# CasADi Functions keep per-call memory in the Function object, and CVODES's memory is not safe
# to share: calls from several threads at once corrupted the heap (measured: 3 aborts in 5 runs
# of 3 threads). Every CasADi call of this module is serialised by this lock; the generated C
# route (generated_gait) is reentrant and runs outside it, in parallel. Re-entrant, since the
# public functions call one another.
_CASADI_LOCK = threading.RLock()
_F = TypeVar("_F", bound=Callable[..., Any])


def _serialised(fn: _F) -> _F:
    """Run fn under _CASADI_LOCK."""
    @functools.wraps(fn)
    def locked(*args: Any, **kwargs: Any) -> Any:
        with _CASADI_LOCK:
            try:
                return fn(*args, **kwargs)
            except RuntimeError as exc:
                # CVODES or a rootfinder gave up (too many steps, a singular Jacobian, ...): a
                # failure of this point, said in the vocabulary every other failure uses.
                detail = str(exc).strip().splitlines()[-1][:200] if str(exc).strip() else type(exc).__name__
                raise GaitError("INTEGRATOR_FAILED", f"{fn.__name__.lstrip('_')}: the CasADi integrator or "
                                f"rootfinder failed ({detail})") from None
    return cast(_F, locked)


@functools.cache
def _load(name: str) -> ca.Function:
    return ca.Function.load(str(_library.casadi_dir() / f"{name}.casadi"))


def _param_vector(params: Params) -> list[float]:
    return [params.M, params.l, params.g, params.alpha, params.phi]


def _check_model(model: str) -> None:
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")


@_serialised
@functools.cache
def _machinery(model: str) -> dict:
    """CasADi integrators and rootfinders for one model, built once."""
    accel = _load(f"stance_acceleration_{model}")
    posture = _load("impact_posture")
    ratio = _load("impact_velocity_ratio")
    p = ca.SX.sym("p", 5)
    params = ca.vertsplit(p)
    # CVODES and the rootfinders work in the walker's own units: time in 1/ω and velocity in ω,
    # so that their absolute tolerances mean the same in SI as in any other units. ω² is the
    # derivation's own, ∂θ̈/∂θ of the linearised dynamics (14) by AD.
    theta_sym = ca.SX.sym("theta")
    omega_sq = ca.jacobian(_load("stance_acceleration_linear")(theta_sym, 0, 0, *params), theta_sym)
    omega_fn = ca.Function("omega", [p], [ca.sqrt(ca.substitute(omega_sq, theta_sym, 0))])
    omega = omega_fn(p)
    z = ca.SX.sym("z", 2)          # (θ, θ̇/ω)
    duration, torque = ca.SX.sym("duration"), ca.SX.sym("u")

    # Time-scaled stance flow: d/ds x = duration · f(x, u), s ∈ [0, 1], in the scaled state z.
    ode = duration * ca.vertcat(omega * z[1], accel(z[0], omega * z[1], torque, *params) / omega)
    dae = {"x": z, "p": ca.vertcat(duration, torque, p), "ode": ode}

    def physical(name: str, grid) -> ca.Function:
        """The flow over `grid` with the state (θ, θ̇) in and out, in the walker's units."""
        scaled = ca.integrator(f"{name}_scaled", "cvodes", dae, 0, grid, INTEGRATOR_OPTIONS)
        x0, q = ca.MX.sym("x0", 2), ca.MX.sym("p", 7)
        om = omega_fn(q[2:])
        zf = scaled(x0=ca.vertcat(x0[0], x0[1] / om), p=q)["xf"]
        return ca.Function(name, [x0, q], [ca.vertcat(zf[0, :], om * zf[1, :])], ["x0", "p"], ["xf"])

    flow = physical("stance_flow", 1.0)
    flow_grid = physical("stance_flow_grid", np.linspace(0, 1, TORQUE_SAMPLES + 1)[1:].tolist())
    flow_dense = physical("stance_flow_dense", np.linspace(0, 1, DENSE_SAMPLES + 1)[1:].tolist())

    # θ as independent variable (passive): states (ω t, θ̇/ω), θ = θ_a + s (θ⁻ - θ_a).
    theta_a = ca.SX.sym("theta_a")
    theta_m = posture(*params)[1]
    s = ca.SX.sym("s")
    th = theta_a + s * (theta_m - theta_a)
    span = theta_m - theta_a
    rhs = span * ca.vertcat(1 / z[1], accel(th, omega * z[1], 0, *params) / (omega ** 2 * z[1]))
    theta_grid = np.linspace(0, 1, PASSIVE_SAMPLES + 1)[1:].tolist()
    by_angle_scaled = ca.integrator("passive_by_angle_scaled", "cvodes",
                                    {"x": z, "t": s, "p": ca.vertcat(theta_a, p), "ode": rhs}, 0, theta_grid,
                                    INTEGRATOR_OPTIONS)
    a0, aq = ca.MX.sym("x0", 2), ca.MX.sym("p", 6)
    a_om = omega_fn(aq[1:])
    af = by_angle_scaled(x0=ca.vertcat(a0[0] * a_om, a0[1] / a_om), p=aq)["xf"]
    by_angle = ca.Function("passive_by_angle", [a0, aq], [ca.vertcat(af[0, :] / a_om, a_om * af[1, :])],
                           ["x0", "p"], ["xf"])

    # Impact time τ: θ(τ) - θ⁻ = 0 along the passive flow from x1. Newton works on ωτ: its step
    # tolerance is absolute, so in seconds it would mean something else in every unit system (a
    # walker with ω = 0.02 rad/s never met it: its steps stayed at the noise of θ over θ̇).
    tau_scaled = ca.MX.sym("omega_tau")
    x1 = ca.MX.sym("x1", 2)
    pm = ca.MX.sym("p", 5)
    om_m = omega_fn(pm)
    end = flow(x0=x1, p=ca.vertcat(tau_scaled / om_m, 0, pm))["xf"]
    impact_residual = ca.Function("impact_residual", [tau_scaled, ca.vertcat(x1, pm)],
                                  [end[0] - posture(*ca.vertsplit(pm))[1]])
    impact_time_scaled = ca.rootfinder("impact_time", "newton", impact_residual, ROOTFINDER_OPTIONS)

    def impact_time(tau_guess, x_and_p):
        om = omega_fn(x_and_p[2:])
        return impact_time_scaled(tau_guess * om, x_and_p) / om

    # One step as a differentiable Function of the post-impact velocity.
    v, tau_guess, u0, t_set = (ca.MX.sym(n) for n in ("thd_plus", "tau_guess", "u0", "t_set"))
    th_plus, th_minus = ca.vertsplit(posture(*ca.vertsplit(pm)))
    x_T = flow(x0=ca.vertcat(th_plus, v), p=ca.vertcat(t_set, u0, pm))["xf"]
    tau_star = impact_time(tau_guess, ca.vertcat(x_T, pm))
    x_minus = flow(x0=x_T, p=ca.vertcat(tau_star, 0, pm))["xf"]
    names_in = ["thd_plus", "tau_guess", "u0", "t_set", "p"]
    step = ca.Function("step", [v, tau_guess, u0, t_set, pm], [x_minus[1], t_set + tau_star],
                       names_in, ["thd_minus", "period"])
    step_sensitivity = ca.Function("step_sensitivity", [v, tau_guess, u0, t_set, pm],
                                   [x_minus[1], t_set + tau_star, ca.jacobian(x_minus[1], v)],
                                   names_in, ["thd_minus", "period", "dthd_minus_dthd_plus"])

    # Fixed point: unknowns (θ̇⁺, τ), residuals (θ(τ) - θ⁻, cos α θ̇⁻ - θ̇⁺); Newton works on
    # (θ̇⁺/ω, ωτ) and the velocity residual in units of ω, for the reason above.
    w = ca.MX.sym("w", 2)
    v_phys, tau_phys = w[0] * om_m, w[1] / om_m
    xw_T = flow(x0=ca.vertcat(th_plus, v_phys), p=ca.vertcat(t_set, u0, pm))["xf"]
    xw_m = flow(x0=xw_T, p=ca.vertcat(tau_phys, 0, pm))["xf"]
    fp_residual = ca.Function("fixed_point_residual", [w, ca.vertcat(u0, t_set, pm)],
                              [ca.vertcat(xw_m[0] - th_minus, (ratio(*ca.vertsplit(pm)) * xw_m[1] - v_phys) / om_m)])
    # Called directly, not through a wrapping Function: CasADi prints a nested call's inputs to
    # stderr when it fails, and a failed Newton here is an ordinary answer (GaitError).
    fixed_point_scaled = ca.rootfinder("fixed_point", "newton", fp_residual, ROOTFINDER_OPTIONS)

    # The Floquet multiplier as a function of u0 through the fixed point, and its u0-derivative by
    # AD (second-order sensitivities through both rootfinders and CVODES): Newton for deadbeat.
    u0_d, w_guess = ca.MX.sym("u0"), ca.MX.sym("w_guess", 2)
    w_scaled = fixed_point_scaled(ca.vertcat(w_guess[0] / om_m, w_guess[1] * om_m), ca.vertcat(u0_d, t_set, pm))
    w_star = ca.vertcat(w_scaled[0] * om_m, w_scaled[1] / om_m)
    multiplier = step_sensitivity(w_star[0], w_star[1], u0_d, t_set, pm)[2]
    deadbeat_newton = ca.Function("deadbeat_newton", [u0_d, w_guess, t_set, pm],
                                  [multiplier, ca.jacobian(multiplier, u0_d), w_star],
                                  ["u0", "w_guess", "t_set", "p"], ["multiplier", "dmultiplier_du0", "w"])

    return {
        "flow_grid": flow_grid, "flow_dense": flow_dense, "by_angle": by_angle, "step": step, "step_sensitivity": step_sensitivity,
        "fixed_point_scaled": fixed_point_scaled, "omega": omega_fn, "deadbeat_newton": deadbeat_newton,
        "margin": _load(f"passive_barrier_margin_{model}"),
        "normal": _load("normal_reaction"),
    }


@_serialised
@functools.lru_cache(maxsize=64)
def _impact(params: Params) -> tuple[float, float, float]:
    """(θ⁺, θ⁻, cos α) of the impact, from the derivation's Functions; parameter-only, so
    evaluated once per parameter set (a CasADi call from Python costs about 15 µs)."""
    p = _param_vector(params)
    th_plus, th_minus = (float(v) for v in ca.vertsplit(_load("impact_posture")(*p)))
    return th_plus, th_minus, float(_load("impact_velocity_ratio")(*p))


@dataclasses.dataclass(frozen=True)
class Step:
    """One stance phase and its impact.

    Attributes: thd_minus, the pre-impact velocity θ̇⁻ [rad/s]; thd_plus = cos α θ̇⁻ [rad/s];
    period, the step's duration [s]; multiplier, dθ̇⁻/dθ̇⁺ [1] (NaN unless asked).
    """

    thd_minus: float      # pre-impact velocity θ̇⁻ [rad/s]
    thd_plus: float       # post-impact velocity θ̇⁺ = cos α θ̇⁻ [rad/s]
    period: float         # step period T [s]
    multiplier: float     # dθ̇⁻/dθ̇⁺ of this step (CasADi AD through the impact); NaN unless asked


def _fail(reason: str, message: str, u0: float, t_set: float, params: Params, model: str) -> GaitError:
    return GaitError(reason, f"{message} (u0={u0:g}, t_set={t_set:g}, {model} model, "
                             f"alpha={params.alpha:.6g}, phi={params.phi:.6g})")


def _validate_inputs(u0: Any, t_set: Any, thd_plus: float | None = None) -> tuple[float, float]:
    """The control (u0, T_set) as floats (rimless._inputs' rule), checked, and the post-impact
    velocity where there is one (already a float: `real` it first)."""
    u0, t_set = real("u0", u0), real("t_set", t_set)
    for name, value in (("thd_plus", thd_plus), ("u0", u0), ("t_set", t_set)):
        if value is not None and not math.isfinite(value):
            raise GaitError("NONFINITE_INPUT", f"{name} must be finite, got {value}")
    if t_set < 0:
        raise GaitError("T_SET_NONNEGATIVE", f"settling time T_set must be >= 0, got {t_set}")
    if thd_plus is not None and thd_plus <= 0:
        raise GaitError("FALLS_BACK", f"post-impact velocity must be positive to walk forward, got {thd_plus}")
    return u0, t_set


@_serialised
def _checked_impact_guess(thd_plus: float, u0: float, t_set: float, params: Params, model: str) -> float:
    """Integrate the torque phase, check every failure mode, and return the passive duration τ
    from the by-angle integration, to start the impact-time Newton iteration."""
    m = _machinery(model)
    p = _param_vector(params)
    th_plus, th_minus, _ = _impact(params)
    states = np.array(m["flow_grid"](x0=[th_plus, thd_plus], p=[t_set, u0, *p])["xf"])
    x_T = states[:, -1]
    if not np.all(np.isfinite(states)):
        raise _fail("NONFINITE_RESULT", "torque phase did not integrate", u0, t_set, params, model)
    # (14)/(13) with |θ| < π/2: the potential is concave, θ̇ vanishes at most once, so θ̇(T_set) > 0
    # rules out a reversal anywhere in the torque phase.
    if x_T[1] <= 0:
        raise _fail("FALLS_BACK", f"walker falls back during the torque phase (velocity {x_T[1]:.3g} rad/s "
                    "at T_set)", u0, t_set, params, model)
    if x_T[0] >= th_minus:
        raise _fail("SETTLING_TIME", f"impact before T_set: the stance leg reaches the impact posture "
                    f"{th_minus:.4g} rad during the torque phase", u0, t_set, params, model)
    margin = float(m["margin"](x_T[0], x_T[1], *p))
    if margin <= 0:
        raise _fail("FALLS_BACK", f"walker cannot pass the potential barrier after the torque phase "
                    f"(energy margin {margin:.3g})", u0, t_set, params, model)
    along = np.array(m["by_angle"](x0=[0.0, x_T[1]], p=[x_T[0], *p])["xf"])
    theta_samples = x_T[0] + np.linspace(0, 1, PASSIVE_SAMPLES + 1)[1:] * (th_minus - x_T[0])
    passive = np.vstack([theta_samples, along[1]])
    if model == "nonlinear":
        _check_flight(np.hstack([np.array([[th_plus], [thd_plus]]), states]), passive, u0, t_set, params, model)
    return float(along[0, -1])


def _check_flight(torque_states, passive_states, u0, t_set, params, model) -> None:
    """Slope-normal reaction N ≥ 0 at every sampled state of the stance (nonlinear model)."""
    m = _machinery(model)
    p = _param_vector(params)
    normal = m["normal"].map(torque_states.shape[1] + passive_states.shape[1])
    th = np.hstack([torque_states[0], passive_states[0]])
    thd = np.hstack([torque_states[1], passive_states[1]])
    u = np.hstack([np.full(torque_states.shape[1], u0), np.zeros(passive_states.shape[1])])
    n = np.array(normal(th, thd, u, *p)).ravel()
    if np.min(n) < 0:
        k = int(np.argmin(n))
        raise _fail("FLIGHT", f"the stance leg would leave the ground: normal reaction {n[k]:.3g} N at "
                    f"theta={th[k]:.4g} rad, thd={thd[k]:.4g} rad/s", u0, t_set, params, model)


@_serialised
def step(thd_plus: float, u0: float, t_set: float, params: Params | None = None,
         model: str = "nonlinear", multiplier: bool = False) -> Step:
    """One stance phase from the post-impact velocity θ̇⁺, and the impact that ends it (CVODES).

    Parameters
    ----------
    thd_plus : float
        Post-impact angular velocity θ̇⁺ [rad/s].
    u0 : float
        Torque held after each impact [N·m].
    t_set : float
        Settling time: how long the torque is held [s].
    params : Params, optional
        The walker (default: the paper's).
    model : {"nonlinear", "linear"}
        The stance dynamics: (13), or its linearisation (14).
    multiplier : bool
        Also compute dθ̇⁻/dθ̇⁺ of this step, from CasADi's sensitivities.

    Returns
    -------
    Step
        θ̇⁻ and the next θ̇⁺ [rad/s], the step period [s], the multiplier (NaN unless asked).

    Raises
    ------
    GaitError
        Where the step fails (falls back, impact before T_set, flight, ...); `.reason` names it.
    """
    _check_model(model)
    params = resolve_params(params)
    thd_plus = real("thd_plus", thd_plus)
    u0, t_set = _validate_inputs(u0, t_set, thd_plus)
    tau_guess = _checked_impact_guess(thd_plus, u0, t_set, params, model)
    m = _machinery(model)
    fn = m["step_sensitivity"] if multiplier else m["step"]
    try:
        out = fn(thd_plus, tau_guess, u0, t_set, _param_vector(params))
    except RuntimeError as exc:
        raise _fail("NONFINITE_RESULT", f"impact time not found: {str(exc).splitlines()[0]}",
                    u0, t_set, params, model) from None
    thd_minus, period = float(out[0]), float(out[1])
    slope = float(out[2]) if multiplier else math.nan
    return Step(thd_minus, _impact(params)[2] * thd_minus, period, slope)


@dataclasses.dataclass(frozen=True)
class Simulation:
    """Per-step results: entry i is step i (θ̇⁺_i → θ̇⁻_{i+1}).

    Attributes: thd_plus and thd_minus [rad/s], period [s]; with trajectory=True also t [s],
    theta [rad] and thd [rad/s] on a dense grid.
    """

    thd_plus: np.ndarray       # θ̇⁺_0 … θ̇⁺_{n}: after each impact (index 0 is the initial state)
    thd_minus: np.ndarray      # θ̇⁻_1 … θ̇⁻_n: before each impact
    period: np.ndarray         # T_0 … T_{n-1}
    t: np.ndarray | None = None        # dense trajectory (trajectory=True)
    theta: np.ndarray | None = None
    thd: np.ndarray | None = None


@_serialised
def simulate(thd0_plus: float, u0: float, t_set: float, steps: int, params: Params | None = None,
             model: str = "nonlinear", trajectory: bool = False) -> Simulation:
    """Walk `steps` steps from θ̇⁺_0 (CVODES). u0 = 0 or t_set = 0 is the passive walker.

    Parameters
    ----------
    thd0_plus : float
        The first post-impact velocity θ̇⁺_0 [rad/s].
    u0 : float
        Torque held after each impact [N·m].
    t_set : float
        Settling time: how long the torque is held [s].
    params : Params, optional
        The walker (default: the paper's).
    model : {"nonlinear", "linear"}
        The stance dynamics: (13), or its linearisation (14).
    steps : int
        Steps to walk (≥ 1).
    trajectory : bool
        Also return the dense states (t [s], θ [rad], θ̇ [rad/s]).

    Returns
    -------
    Simulation
        θ̇⁺_0…θ̇⁺_n and θ̇⁻_1…θ̇⁻_n [rad/s], the periods [s], and the trajectory if asked.

    Raises
    ------
    GaitError
        Where a step fails; `.reason` names the condition.
    """
    _check_model(model)
    steps = count("steps", steps, 1, MAX_STEPS)
    params = resolve_params(params)
    v = real("thd0_plus", thd0_plus)
    plus, minus, periods = [v], [], []
    ts, ths, thds, t0 = [], [], [], 0.0
    for _ in range(int(steps)):
        s = step(v, u0, t_set, params, model)
        if trajectory:
            tt, th, thd = _dense(v, u0, t_set, s.period, params, model)
            ts.append(t0 + tt)
            ths.append(th)
            thds.append(thd)
            t0 += s.period
        minus.append(s.thd_minus)
        periods.append(s.period)
        plus.append(s.thd_plus)
        v = s.thd_plus
    if trajectory:
        return Simulation(np.array(plus), np.array(minus), np.array(periods),
                          np.concatenate(ts), np.concatenate(ths), np.concatenate(thds))
    return Simulation(np.array(plus), np.array(minus), np.array(periods))


@_serialised
def _dense(thd_plus, u0, t_set, period, params, model):
    """States on a fine time grid through one step (for plots)."""
    m = _machinery(model)
    p = _param_vector(params)
    th_plus = _impact(params)[0]
    a = np.array(m["flow_dense"](x0=[th_plus, thd_plus], p=[t_set, u0, *p])["xf"])
    b = np.array(m["flow_dense"](x0=a[:, -1], p=[period - t_set, 0.0, *p])["xf"])
    grid = np.linspace(0, 1, DENSE_SAMPLES + 1)[1:]
    t = np.concatenate([[0.0], grid * t_set, t_set + grid * (period - t_set)])
    theta = np.concatenate([[th_plus], a[0], b[0]])
    thd = np.concatenate([[thd_plus], a[1], b[1]])
    return t, theta, thd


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
        return _impact(params)[2] * analytic.steady_velocity(u0, t_set, params)
    except GaitError:
        return _scan_guess(u0, t_set, params, model)


@_serialised
def _scan_guess(u0, t_set, params, model, samples: int = 33, max_steps: int = 300) -> float:
    """Find a fixed point of P(θ̇⁺) = cos α θ̇⁻(θ̇⁺) without the analytic solution.

    Sample P on a geometric grid of post-impact velocities. A sign change of P(v) - v brackets a
    fixed point. Otherwise walk: from the defined sample nearest to where P pushes the gait,
    iterate v ← P(v), as the walker itself would, until it settles (a fixed point: returned as
    the Newton guess) or a step fails (that failure, raised as GaitError, is the verdict).
    """
    candidates = params.omega * np.geomspace(1e-3, 10.0, samples)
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
        reason = max(set(failures), key=failures.count)
        raise _fail(reason, "no fixed point: no post-impact velocity gives a complete step",
                    u0, t_set, params, model)
    v = values[-1][0] if values[-1][1] > 0 else values[0][0]
    for _ in range(max_steps):
        try:
            nxt = step(v, u0, t_set, params, model).thd_plus
        except GaitError as exc:
            raise _fail(exc.reason, f"no fixed point: walking from the defined velocities, the gait "
                        f"reaches a failed step at thd_plus={v:.4g} rad/s ({exc})", u0, t_set, params, model) from None
        if abs(nxt - v) < 1e-9 * max(1.0, v):
            return float(nxt)
        v = nxt
    raise _fail("NO_FIXED_POINT", f"no fixed point: the step map did not settle in {max_steps} steps",
                u0, t_set, params, model)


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
    _check_model(model)
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
    params = resolve_params(params)
    u0, t_set = _validate_inputs(u0, t_set)
    if params.omega * t_set > MAX_TORQUE_ANGLE:
        raise GaitError("SETTLING_TIME", f"no resolvable gait holds the torque for omega T_set = {params.omega * t_set:.4g} "
                        f"time constants (at most {MAX_TORQUE_ANGLE:g}): the step would have to start within "
                        f"e^-{MAX_TORQUE_ANGLE:g} of the unstable equilibrium's manifold (u0={u0:g}, t_set={t_set:g})")
    v0 = _initial_guess(u0, t_set, params, model) if guess is None else real("guess", guess)
    if integrator == "rk":
        found = _fixed_point_generated(u0, t_set, params, model, v0)
        if found is not None:
            return found
    return _fixed_point_cvodes(u0, t_set, params, model, v0, retry=guess is None)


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
    from rimless import analytic
    fn, fields = _generated_api()
    gait = (ctypes.c_double * len(fields))()
    start = (ctypes.c_double * 2)(*guess)
    status = fn(analytic._cparams(params), _library.manifest()["hybrid"]["models"].index(model),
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


@_serialised
def _fixed_point_cvodes(u0: float, t_set: float, params: Params, model: str, v0: float,
                        retry: bool) -> FixedPoint:
    m = _machinery(model)

    def newton(v_start: float) -> np.ndarray:
        # τ is guessed from this model's own flow (by angle), never from the linear closed form:
        # the nonlinear period can differ from T* by tens of percent near the barrier.
        tau_start = _checked_impact_guess(v_start, u0, t_set, params, model)
        p = _param_vector(params)
        om = float(m["omega"](p))      # Newton works on (θ̇⁺/ω, ωτ): see _machinery
        scaled = np.array(m["fixed_point_scaled"]([v_start / om, tau_start * om], [u0, t_set, *p])).ravel()
        return np.array([scaled[0] * om, scaled[1] / om])

    try:
        sol = newton(v0)
    except (RuntimeError, GaitError) as first:
        if not retry:
            raise _fail("NO_FIXED_POINT", f"Newton on the step map failed from the given guess: "
                        f"{str(first).splitlines()[0]}", u0, t_set, params, model) from None
        # The linear guess can lie outside this model's basin: search the model's own step map.
        try:
            sol = newton(_scan_guess(u0, t_set, params, model))
        except RuntimeError as exc:
            raise _fail("NO_FIXED_POINT", f"Newton on the step map failed: {str(exc).splitlines()[0]}",
                        u0, t_set, params, model) from None
    s = step(sol[0], u0, t_set, params, model, multiplier=True)
    if abs(s.thd_plus - sol[0]) > 1e-9 * max(1.0, sol[0]):
        raise _fail("NO_FIXED_POINT", f"Newton converged to a point that is not a fixed point "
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


@_serialised
def paper_qbar(u0: float, t_set: float, params: Params | None = None, model: str = "nonlinear",
               d0: float = 0.2, steps: int = 5) -> tuple[float, np.ndarray]:
    """Eq. (51): the mean of Q̄_i (50) over the first `steps` steps from θ̇⁺_0 = θ̇⁺_eq + d0.

    Errors are taken about the model's own fixed point (CVODES, like the simulation).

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
    d0 : float
        Initial error of the post-impact velocity [rad/s], non-zero.
    steps : int
        Steps averaged.

    Returns
    -------
    (float, ndarray)
        The mean [1] and the per-step Q̄_i [1].

    Raises
    ------
    GaitError
        Where the walker has no gait or a perturbed step fails.
    """
    params = resolve_params(params)
    d0 = real("d0", d0)
    steps = count("steps", steps, 1, MAX_STEPS)
    if not math.isfinite(d0):
        raise GaitError("NONFINITE_INPUT", f"initial error d0 must be finite, got {d0}")
    if abs(d0) < MIN_RELATIVE_D0 * params.omega:
        raise GaitError("INITIAL_ERROR_UNRESOLVED",
                        f"initial error d0 = {d0:g} rad/s is below what the integrator resolves: |d0| must be at "
                        f"least {MIN_RELATIVE_D0:g} omega = {MIN_RELATIVE_D0 * params.omega:.3g} rad/s")
    # The fixed point from the same CVODES flow as the simulation, so that the errors Q̄_i divide
    # are differences of one integrator's states.
    fp = fixed_point(u0, t_set, params, model, integrator="cvodes")
    sim = simulate(fp.thd_plus + d0, u0, t_set, steps, params, model)
    q_i = (sim.thd_minus - fp.thd_minus) / (sim.thd_plus[:-1] - fp.thd_plus)
    return float(np.mean(q_i)), q_i


@_serialised
def deadbeat_u0(t_set: float, params: Params | None = None, model: str = "nonlinear",
                tol: float = 1e-12, max_iter: int = 20) -> float:
    """The torque u0 with floquet_qbar(u0, t_set) = 0 in the simulated model: a deadbeat gait.

    Newton in u0 from the closed-form deadbeat torque (rimless.analytic.deadbeat_u0_candidate),
    with dQ̄/du0 by CasADi AD through the fixed point; every iterate is a verified gait.

    Parameters
    ----------
    t_set : float
        Settling time [s], > 0.
    params : Params, optional
        The walker (default: the paper's).
    model : {"nonlinear", "linear"}
        The stance dynamics.
    tol : float
        |Q̄| at which Newton stops [1].
    max_iter : int
        Newton iterations at most.

    Returns
    -------
    float
        The deadbeat torque u0 [N·m].

    Raises
    ------
    GaitError
        Where the iteration leaves the feasible gaits or does not converge.
    """
    from rimless import analytic
    _check_model(model)
    params = resolve_params(params)
    t_set = real("t_set", t_set)
    if not math.isfinite(t_set):
        raise GaitError("NONFINITE_INPUT", f"t_set must be finite, got {t_set}")
    tol = real("tol", tol)
    max_iter = count("max_iter", max_iter, 1, 1000)
    if not tol > 0:
        raise ValueError(f"tol must be positive, got {tol}")
    if not math.isfinite(t_set) or t_set <= 0:
        raise GaitError("T_SET_NONNEGATIVE", f"a deadbeat gait needs T_set > 0 (Q̄ = cos α at T_set = 0), got {t_set}")
    u = analytic.deadbeat_u0_candidate(t_set, params)
    m = _machinery(model)
    p = _param_vector(params)
    for _ in range(max_iter):
        fp = fixed_point(u, t_set, params, model)            # checks every failure mode at this u0
        q, dq, _ = m["deadbeat_newton"](u, [fp.thd_plus, fp.period - t_set], t_set, p)
        q, dq = float(q), float(dq)
        if abs(q) <= tol:
            return u
        if not math.isfinite(dq) or dq == 0:
            raise _fail("NO_FIXED_POINT", "deadbeat Newton: zero or non-finite derivative", u, t_set, params, model)
        u -= q / dq
    raise _fail("NO_FIXED_POINT", f"deadbeat Newton did not converge in {max_iter} iterations (Qbar = {q:.3g})",
                u, t_set, params, model)


# ---- The step map by the energy argument, and the basin of attraction (issue #12) -------------
# Once the torque ends the stance is conservative, so the pre-impact velocity follows from the
# state at T_set alone: θ̇⁻ = √(2(E(x(T_set)) - E(θ⁻, 0))), E the derivation's stance energy
# (generated/casadi/stance_energy_*.casadi). Only the torque phase is integrated (CVODES).

BASIN_SEARCH_FACTOR = 2.0      # bracket search: multiply or divide θ̇⁺ by this until a condition fails
BASIN_SEARCH_STEPS = 40        # down to 2^-40 θ̇⁺*, up to 2^40 θ̇⁺*: beyond, the condition does not bound
BASIN_UNSTABLE_GRID = 64       # samples of P(v) - v below the gait, to find an unstable fixed point
BASIN_XTOL = 1e-13             # brentq tolerance on θ̇⁺ [rad/s], relative 4 eps on top


def _torque_end(v: float, u0: float, t_set: float, params: Params, model: str) -> np.ndarray:
    """States at the torque phase's samples (2, TORQUE_SAMPLES) from θ̇⁺ = v; the last is x(T_set)."""
    m = _machinery(model)
    th_plus = _impact(params)[0]
    return np.array(m["flow_grid"](x0=[th_plus, v], p=[t_set, u0, *_param_vector(params)])["xf"])


def _passive_by_energy(x_T: np.ndarray, params: Params, model: str) -> np.ndarray:
    """States (θ, θ̇) at the passive phase's angle samples, θ̇ from the conserved energy."""
    energy = _load(f"stance_energy_{model}")
    p = _param_vector(params)
    th_minus = _impact(params)[1]
    theta = x_T[0] + np.linspace(0, 1, PASSIVE_SAMPLES + 1)[1:] * (th_minus - x_T[0])
    e_T = float(energy(x_T[0], x_T[1], *p))
    rest = np.array(energy.map(theta.size)(theta, np.zeros_like(theta), *p)).ravel()
    return np.vstack([theta, np.sqrt(np.maximum(2 * (e_T - rest), 0.0))])


def _min_normal_reaction(v: float, u0: float, t_set: float, params: Params, model: str) -> float:
    """The smallest slope-normal reaction over the step's samples (those `step` checks) [N]."""
    states = np.hstack([np.array([[_impact(params)[0]], [v]]), _torque_end(v, u0, t_set, params, model)])
    passive = _passive_by_energy(states[:, -1], params, model)
    th, thd = np.hstack([states[0], passive[0]]), np.hstack([states[1], passive[1]])
    u = np.hstack([np.full(states.shape[1], u0), np.zeros(passive.shape[1])])
    normal = _load("normal_reaction").map(th.size)
    return float(np.min(np.array(normal(th, thd, u, *_param_vector(params)))))


def step_map(thd_plus: float, u0: float, t_set: float, params: Params | None = None,
             model: str = "nonlinear") -> float:
    """P(θ̇⁺): the next post-impact velocity, by the energy argument with the torque phase integrated.

    The torque phase is integrated by CVODES; the passive phase is not: the pre-impact velocity
    follows from the stance energy conserved after T_set. The step is checked like `step` (falls
    back, settling time, barrier, and flight in the nonlinear model).

    Parameters
    ----------
    thd_plus : float
        Post-impact velocity θ̇⁺_i [rad/s].
    u0 : float
        Torque [N m].
    t_set : float
        Settling time [s].
    params : Params, optional
    model : {"nonlinear", "linear"}

    Returns
    -------
    float
        θ̇⁺_{i+1} = cos α θ̇⁻_{i+1} [rad/s].

    Raises
    ------
    GaitError
        With the reason `step` would give (FALLS_BACK, SETTLING_TIME, FLIGHT, ...).
    """
    _check_model(model)
    params = resolve_params(params)
    thd_plus = real("thd_plus", thd_plus)
    u0, t_set = _validate_inputs(u0, t_set, thd_plus)
    m = _machinery(model)
    p = _param_vector(params)
    th_plus, th_minus, ratio = _impact(params)
    states = _torque_end(thd_plus, u0, t_set, params, model)
    x_T = states[:, -1]
    if not np.all(np.isfinite(states)):
        raise _fail("NONFINITE_RESULT", "torque phase did not integrate", u0, t_set, params, model)
    if x_T[1] <= 0:
        raise _fail("FALLS_BACK", f"walker falls back during the torque phase (velocity {x_T[1]:.3g} rad/s "
                    "at T_set)", u0, t_set, params, model)
    if x_T[0] >= th_minus:
        raise _fail("SETTLING_TIME", "impact before T_set", u0, t_set, params, model)
    margin = float(m["margin"](x_T[0], x_T[1], *p))
    if margin <= 0:
        raise _fail("FALLS_BACK", f"walker cannot pass the potential barrier after the torque phase "
                    f"(energy margin {margin:.3g})", u0, t_set, params, model)
    passive = _passive_by_energy(x_T, params, model)
    if model == "nonlinear":
        _check_flight(np.hstack([np.array([[th_plus], [thd_plus]]), states]), passive, u0, t_set, params, model)
    return ratio * float(passive[1, -1])


def _bracket(holds, v_star: float, direction: float) -> float | None:
    """The first v = v* · FACTOR^(±k) at which `holds(v)` is False, or None within the search."""
    v = v_star
    for _ in range(BASIN_SEARCH_STEPS):
        v = v * BASIN_SEARCH_FACTOR ** direction
        if not holds(v):
            return v
    return None


def basin(u0: float, t_set: float, params: Params | None = None, model: str = "nonlinear") -> Any:
    """The basin of attraction of the gait: the interval of θ̇⁺ from which the walk converges to it.

    The same energy argument as `rimless.analytic.basin`, with the torque phase integrated
    (CVODES) instead of in closed form. Each end is the root (SciPy's brentq on the integrated
    flow) of the condition that bounds it:

    * below: θ̇(T_set) = 0 (STEP_NO_REVERSAL_TORQUE_PHASE), the energy margin over the barrier after
      T_set = 0 (STEP_BARRIER_AFTER_TORQUE), θ̇⁺ = 0 (FORWARD_POST_IMPACT), or an unstable fixed point
      of `step_map` (BELOW_UNSTABLE_GAIT), whichever is largest;
    * above: θ(T_set) = θ⁻, the impact before T_set (STEP_SETTLING_TIME), or in the nonlinear model
      a zero of the smallest normal reaction (FLIGHT), whichever is smallest; +inf where neither
      bounds it (T_set = 0);
    * then, where the map sends one end beyond the other, that end is pulled back to the
      preimage of the other (`rimless.analytic.invariant_basin`).

    Parameters
    ----------
    u0 : float
        Torque [N m].
    t_set : float
        Settling time [s].
    params : Params, optional
    model : {"nonlinear", "linear"}

    Returns
    -------
    rimless.analytic.Basin
        (low, high) [rad/s] with ``low_reason`` and ``high_reason``.

    Raises
    ------
    GaitError
        Where the model has no gait (the reasons of `fixed_point`).
    """
    brentq = _optional.brentq()
    from rimless.analytic import Basin, invariant_basin
    _check_model(model)
    params = resolve_params(params)
    u0, t_set = _validate_inputs(u0, t_set)
    v_star = fixed_point(u0, t_set, params, model).thd_plus
    m = _machinery(model)
    p = _param_vector(params)
    th_minus = _impact(params)[1]

    def end(v):
        return _torque_end(v, u0, t_set, params, model)[:, -1]

    def root(f, a, b):
        return brentq(f, a, b, xtol=BASIN_XTOL, rtol=4 * np.finfo(float).eps)

    # Lower end. The conditions hold at the gait and are increasing in θ̇⁺.
    low, low_reason = 0.0, "FORWARD_POST_IMPACT"
    reversal = lambda v: float(end(v)[1])
    below = _bracket(lambda v: reversal(v) > 0, v_star, -1)
    if below is not None:
        low, low_reason = root(reversal, below, v_star), "STEP_NO_REVERSAL_TORQUE_PHASE"

    def barrier(v):
        # The margin with θ̇(T_set) clipped at 0: continuous, and ≤ 0 wherever the walker reverses.
        x = end(v)
        return float(m["margin"](x[0], max(x[1], 0.0), *p))

    # The barrier bounds the basin only if the torque phase still ends before θ = 0 at the lower
    # end found so far (else its root lies at or below that end).
    if end(low)[0] < 0 and barrier(low) <= 0:
        v_bar = root(barrier, low, v_star)
        if v_bar > low:
            low, low_reason = v_bar, "STEP_BARRIER_AFTER_TORQUE"
    # An unstable fixed point between the lower end and the gait: P(v) < v somewhere below v*.
    grid = np.linspace(low, v_star, BASIN_UNSTABLE_GRID + 2)[1:-1]
    gaps = []
    for v in grid:
        try:
            gaps.append(step_map(v, u0, t_set, params, model) - v)
        except GaitError:
            gaps.append(math.nan)
    negative = np.flatnonzero(np.array(gaps) < 0)
    if negative.size:
        k = negative[-1]
        upper = grid[k + 1] if k + 1 < grid.size else v_star - 1e-9 * v_star
        low = root(lambda v: step_map(v, u0, t_set, params, model) - v, grid[k], upper)
        low_reason = "BELOW_UNSTABLE_GAIT"

    # Upper end: impact before T_set, or (nonlinear) flight, whichever comes first.
    high, high_reason = math.inf, "STEP_SETTLING_TIME"
    settle = lambda v: th_minus - float(end(v)[0])
    above = _bracket(lambda v: settle(v) > 0, v_star, +1)
    if above is not None:
        high = root(settle, v_star, above)
    if model == "nonlinear":
        top = high if math.isfinite(high) else v_star * BASIN_SEARCH_FACTOR ** BASIN_SEARCH_STEPS
        flight = lambda v: _min_normal_reaction(v, u0, t_set, params, model)
        if flight(top * (1 - 1e-12)) < 0:
            high, high_reason = root(flight, v_star, top * (1 - 1e-12)), "FLIGHT"
    return invariant_basin(Basin(low, high, low_reason, high_reason),
                           lambda v: step_map(v, u0, t_set, params, model), v_star)
