"""The steady gait of the impacting walker as one generated C function per stance model.

rimless.hybrid finds fixed points with CVODES and CasADi's Newton rootfinder, called from
Python: accurate to 1e-13 but about 45 integrator calls per gait. For the Floquet multiplier
this module builds the same problem from CasADi parts that its code generator supports, so that
one native call does it all:

  * the stance flow: CasADi's explicit RK4 (`simpleRK`), Richardson-extrapolated, that is
    (16 x_{2n} - x_n)/15 from n and 2n steps, which cancels RK4's h⁴ error term. Each phase is
    cut into SEGMENTS pieces, all built from one block of STEPS RK4 steps, so the code stays
    small, and the states between pieces serve the flight check;
  * the fixed point: the unknowns (θ̇⁺, τ) and residuals (θ(τ) - θ⁻, cos α θ̇⁻ - θ̇⁺), as in
    rimless.hybrid, solved by CasADi's `fast_newton` rootfinder (the one that code-generates),
    first on a cheap plain-RK4 flow, then on the accurate one from that answer;
  * the multiplier: from the residual's Jacobian at the solution, by CasADi AD. Along the guard
    θ(τ; v) = θ⁻, dτ/dv = -(∂θ/∂v)/(∂θ/∂τ) by the implicit-function theorem, so
    dθ̇⁻/dv = ∂θ̇⁻/∂v - (∂θ̇⁻/∂τ)(∂θ/∂v)/(∂θ/∂τ): the sensitivity with the event-time correction.

The function also returns what the acceptance check (rimless_hybrid_check_gait, the one check of
the generated route, for C users and rimless.hybrid alike) needs to test every failure mode at
the gait it found: the state when the torque ends, the margin to the impact posture and the
energy margin there, the smallest slope-normal reaction over the sampled states, and the step
angle ωT that bounds the route's accuracy.
"""
from __future__ import annotations

import casadi as ca

from codegen.spec import PARAMETER_NAMES

SEGMENTS = 8          # corrector pieces per phase; their end states are the flight-check samples
STEPS = 10            # RK4 steps per block: a corrector piece takes three blocks (one coarse, two fine)
PREDICTOR_PIECES = 4  # blocks per phase of the predictor flow (within about 1e-7 of the answer)
PREDICTOR_OPTIONS = {"abstol": 1e-8, "max_iter": 30, "error_on_fail": False}
# From the predictor's answer one Newton step on the accurate flow leaves a residual near 1e-14;
# rimless.hybrid checks that residual and takes the CVODES route where it is not below 1e-11.
CORRECTOR_OPTIONS = {"abstol": 1e-13, "max_iter": 1, "error_on_fail": False}
# One output, so that a call converts one vector; its entries, in order, with their units
# (rimless_hybrid.h names them with an enum):
GAIT_FIELDS = (
    ("thd_plus", "rad/s", "post-impact angular velocity of the gait"),
    ("tau", "s", "duration of the passive phase"),
    ("residual_theta", "rad", "residual theta(tau) - theta_minus of the fixed-point equations"),
    ("residual_velocity", "rad/s", "residual cos(alpha) thd_minus - thd_plus"),
    ("multiplier", "1", "the Floquet multiplier d thd_minus_{i+1} / d thd_minus_i, the exact Qbar"),
    ("thd_minus", "rad/s", "pre-impact angular velocity"),
    ("theta_torque_end", "rad", "stance angle when the torque ends"),
    ("thd_torque_end", "rad/s", "angular velocity when the torque ends"),
    ("settling_margin", "rad", "impact posture minus the angle when the torque ends (> 0: impact after T_set)"),
    ("energy_margin", "rad^2/s^2", "energy margin for passing the potential barrier after the torque"),
    ("min_normal_reaction", "N", "smallest slope-normal contact reaction over the sampled states"),
    ("step_angle", "rad", "omega (t_set + tau): the step's length in units of the time constant 1/omega"),
)
# The acceptance thresholds of the generated route, written into rimless_hybrid.h.
# Newton's residual left after the corrector is about 1e-14; above 1e-11 (relative to
# max(1, thd_plus)) the route has not converged and the CVODES route decides.
RESIDUAL_TOLERANCE = 1e-11
# RK4 with Richardson extrapolation at this fixed resolution: its error grows about as (ωT)⁶,
# measured ≤ 1.3e-11 up to ωT = 2.3, 3.6e-11 at 2.9 and 1.6e-10 at 3.6. rimless.hybrid sends a
# step to this route when the linear T* predicts ωT ≤ ROUTE_STEP_ANGLE; the gait found is then
# accepted up to MAX_STEP_ANGLE (a nonlinear step may run a little longer than predicted: 2.54 at
# u0 = -0.3 N m, T_set = 0.1 s, where the two routes agree to 1.1e-11). Longer steps go to CVODES.
ROUTE_STEP_ANGLE = 2.5
MAX_STEP_ANGLE = 2.9


def rk4_block(acceleration: ca.Function) -> ca.Function:
    """(x0, q = [u, M, l, g, α, φ], h) → x(h) by STEPS steps of CasADi's RK4, as straight-line SX."""
    x, q = ca.SX.sym("x", 2), ca.SX.sym("q", 1 + len(PARAMETER_NAMES))
    rhs = ca.Function("stance_rhs", [x, q], [ca.vertcat(x[1], acceleration(x[0], x[1], *ca.vertsplit(q)))])
    return ca.simpleRK(rhs, STEPS, 4).expand()


def _predictor_flow(block: ca.Function, x0: ca.MX, q: ca.MX, duration: ca.MX) -> list[ca.MX]:
    """PREDICTOR_PIECES blocks of plain RK4: within about 1e-7 of the flow, for the first iterations."""
    states = [x0]
    for _ in range(PREDICTOR_PIECES):
        states.append(block(states[-1], q, duration / PREDICTOR_PIECES))
    return states


def _corrector_flow(block: ca.Function, x0: ca.MX, q: ca.MX, duration: ca.MX) -> list[ca.MX]:
    """SEGMENTS pieces, each (16 x_fine - x_coarse)/15 from one block over the piece and two over
    its halves. RK4's error is c h⁴ + O(h⁵); the combination cancels c h⁴. The pieces' end states
    serve the flight check. One block of code serves every call, which keeps the library small
    enough to stay in cache between calls."""
    states = [x0]
    h = duration / SEGMENTS
    for _ in range(SEGMENTS):
        x = states[-1]
        coarse, fine = block(x, q, h), block(block(x, q, h / 2), q, h / 2)
        states.append((16 * fine - coarse) / 15)
    return states


def fixed_point_function(model: str, dynamics: dict[str, ca.Function]) -> ca.Function:
    """rimless_hybrid_fixed_point_<model>(w_guess, u0, t_set, p) → gait (GAIT_FIELDS)."""
    acceleration = dynamics[f"stance_acceleration_{model}"]
    posture, ratio = dynamics["impact_posture"], dynamics["impact_velocity_ratio"]
    margin, normal = dynamics[f"passive_barrier_margin_{model}"], dynamics["normal_reaction"]
    block = rk4_block(acceleration)
    flows = {"predictor": _predictor_flow, "corrector": _corrector_flow}

    p = ca.MX.sym("p", len(PARAMETER_NAMES))
    params = ca.vertsplit(p)
    u0, t_set = ca.MX.sym("u0"), ca.MX.sym("t_set")
    th_plus, th_minus = ca.vertsplit(posture(*params))
    cos_alpha = ratio(*params)
    control = ca.vertcat(u0, t_set, p)
    w = ca.MX.sym("w", 2)

    def phases(flow) -> tuple[list[ca.MX], list[ca.MX], ca.MX]:
        torque = flow(block, ca.vertcat(th_plus, w[0]), ca.vertcat(u0, p), t_set)
        passive = flow(block, torque[-1], ca.vertcat(0, p), w[1])
        residual = ca.vertcat(passive[-1][0] - th_minus, cos_alpha * passive[-1][1] - w[0])
        return torque, passive, residual

    # Newton in two stages, both CasADi's fast_newton: on the cheap predictor flow from the
    # analytic guess (3-4 iterations), then one iteration on the accurate flow.
    w_guess = ca.MX.sym("w_guess", 2)
    solution = w_guess
    for stage, options in (("predictor", PREDICTOR_OPTIONS), ("corrector", CORRECTOR_OPTIONS)):
        residual = ca.Function(f"{stage}_residual", [w, control], [phases(flows[stage])[2]])
        solution = ca.rootfinder(f"fixed_point_{stage}", "fast_newton", residual, options)(solution, control)

    # ω² = ∂θ̈/∂θ of the linearised dynamics (14): the derivation's own constant, by AD.
    theta = ca.MX.sym("theta")
    omega_squared = ca.jacobian(dynamics["stance_acceleration_linear"](theta, 0, 0, *params), theta)
    omega = ca.sqrt(ca.substitute(omega_squared, theta, 0))
    torque, passive, residual = phases(flows["corrector"])
    at_solution = ca.Function("at_solution", [w, control],
                              [residual, ca.jacobian(residual, w), passive[-1][1], torque[-1],
                               ca.vertcat(*torque), ca.vertcat(*passive[1:])])
    r, J, thd_minus, x_T, torque_states, passive_states = at_solution(solution, control)
    # J = ∂(θ(τ) - θ⁻, cos α θ̇⁻ - v)/∂(v, τ), so ∂θ/∂v = J00, ∂θ/∂τ = J01,
    # cos α ∂θ̇⁻/∂v = J10 + 1 and cos α ∂θ̇⁻/∂τ = J11: the module docstring's formula.
    multiplier = ((J[1, 0] + 1) - J[1, 1] * J[0, 0] / J[0, 1]) / cos_alpha

    def reactions(states: ca.MX, torque_value) -> list[ca.MX]:
        return [normal(states[2 * k], states[2 * k + 1], torque_value, *params) for k in range(states.numel() // 2)]

    samples = reactions(torque_states, u0) + reactions(passive_states, 0)
    gait = ca.vertcat(solution, r, multiplier, thd_minus, x_T, th_minus - x_T[0], margin(x_T[0], x_T[1], *params),
                      ca.mmin(ca.vertcat(*samples)), omega * (t_set + solution[1]))
    if gait.numel() != len(GAIT_FIELDS) or ca.depends_on(gait, theta):
        raise RuntimeError("GAIT_FIELDS does not describe the gait vector")
    return ca.Function(f"rimless_hybrid_fixed_point_{model}", [w_guess, u0, t_set, p], [gait],
                       ["w_guess", "u0", "t_set", "p"], ["gait"])
