"""The steady gait of the impacting walker as one generated C function per stance model.

The fast route (issue #13): the fixed point is sought in θ̇⁺ = v alone.

  * torque phase: the fixed-time flow of (θ, θ̇) over T_set from (θ⁺, v) with u = u0, by a
    Taylor series of order TAYLOR_ORDER whose coefficients are Lie derivatives of the stance
    field, taken by CasADi AD (`jtimes`), over the fewest equal pieces of PIECE_COUNTS that keep
    ω h ≤ MAX_PIECE_ANGLE. A chain of 2n pieces calls the chain of n twice (torque_chains), so
    the C holds one body per power of two and grows with the logarithm of the piece count; a lean
    chain of (θ, θ̇) alone serves Newton's residual and the multiplier, a full one the extremes;
  * passive phase: no integration. The stance energy E = θ̇²/2 + V(θ) of the derivation
    (stance_energy_<model>) is conserved with u = 0, so θ̇⁻ = sqrt(2 (E(θ_T, θ̇_T) - V(θ⁻)));
  * the fixed point: the scalar residual cos α θ̇⁻(v) - v, by CasADi's `fast_newton` (the
    rootfinder that code-generates) from the nonlinear closed form's gait (rimless_steady_velocity_nonlinear
    through the impact), then the linear closed form's, then FALLBACK_STARTS (the C template);
  * a failure without Newton (issue #23): where Newton finds no gait from the closed-form starts,
    the C route first probes a few steps from chosen v (probe_function: the same torque-phase flow,
    the energy, no Newton). The residual has the sign of A(v) = W(v) - (1 - r²) v², W monotone in v
    with the torque's sign where the flow is monotone in v; a sweep or a bracket of the fixed
    points then shows that every one of them reverses or fails the settling time, and that status
    is returned (certified_failure in the C template, which gives the argument). Else Newton
    runs from the fixed starts as before. Over the report's 400 × 400 atlas it decides 45 552 of
    45 616 NO_REVERSAL_TORQUE_PHASE points and 39 698 of 43 746 SETTLING_TIME points, every one
    with the status Newton from the fixed starts gives;
  * the multiplier: dθ̇⁻/dv = dθ̇⁻_{i+1}/dθ̇⁺_i at the fixed point (rimless.hybrid's and (47)'s Q̄),
    by CasADi AD through the flow and the energy;
  * the period: T_set + τ, τ = ∫ dθ/θ̇(θ) over [θ_T, θ⁻] with θ̇(θ) from the energy, by a
    Gauss–Legendre rule on each side of the potential's top, in a variable that removes the
    near-singularity of a gait that barely passes the barrier (see passive_duration);
  * flight: the slope-normal reaction N(θ) along the passive phase, from normal_reaction with θ̇²
    from the energy: its minimum over [θ_T, θ⁻] is found by safeguarded Newton on dN/dθ = 0 (AD)
    from both ends and the middle, and compared with both ends. In the torque phase N (and θ̇,
    for reversal) is taken at the Taylor pieces' sub-points: sampled, not found.

Every output the acceptance check (rimless_hybrid_check_gait) needs comes with the gait vector.
"""
from __future__ import annotations

import casadi as ca
import numpy as np


# Taylor series of order 10 over pieces of at most ω h = MAX_PIECE_ANGLE: against a
# 400-step Richardson RK4 reference the torque-phase flow of one gait-like state (θ⁺, 1.5 rad/s)
# is within 7e-14 over ω T_set = 0.31 in two such pieces (and with order 14 in 16 pieces the gait
# changes by 2e-16: the route's error is CVODES's, in verify/hybrid_checks.py). The generated C
# holds one chain of pieces per count in PIECE_COUNTS and takes the fewest pieces that keep
# ω h ≤ MAX_PIECE_ANGLE, so a short torque phase costs little and a long one is as accurate.
TAYLOR_ORDER = 10
MAX_PIECE_ANGLE = 0.16
# The chains of pieces the route holds: powers of two, each chain two calls of the one before
# (torque_chains), so the largest count costs log2 of it in code.
PIECE_DOUBLINGS = 5
PIECE_COUNTS = tuple(2 ** k for k in range(PIECE_DOUBLINGS + 1))
# The torque phases of at most these piece counts (the common ones: ω T_set ≤ 0.32) take a
# variant of the route expanded to straight-line SX code, several times faster in C than the graph
# of calls; the others take the chains of torque_chains. AD through a call costs a nominal pass
# more, and the graph's calls cost ~2 µs a gait.
EXPANDED_COUNTS = (1, 2)
# The torque phase this resolution serves, as ω T_set [rad]: 0.16 · 32 = 5.12. Deviations grow
# like e^{ω t}, and so does the multiplier: on the paper's walker at ω T_set = 5 (u0 = -0.3 N·m,
# multiplier -4.10) the route is within 1.1e-11 of CVODES (3e-12 relative) and within 1.7e-11 of
# itself with pieces four times shorter. Beyond, a sixth doubling (64 pieces, ~40 lines of C
# more) keeps the route within 1e-14 of itself and 2e-12 of CVODES relative to the multiplier up
# to ω T_set = 7, but the multiplier is -10 at 5.5 and -47 at 7, so the two routes part by
# 5e-11 to 2e-10 absolutely (CVODES's tolerance, not the route's): the bound stops where that
# passes ~1e-11. Longer torque phases give RIMLESS_ERR_STEP_TOO_LONG (rimless.hybrid then takes
# its CVODES route).
MAX_TORQUE_ANGLE = MAX_PIECE_ANGLE * PIECE_COUNTS[-1]
# Sub-points of each Taylor piece at which the torque phase's reversal and flight are checked
# (the polynomial is evaluated there at the cost of a few multiply-adds).
TORQUE_SUBPOINTS = (0.25, 0.5, 0.75)
# The torque phase's state along its chain of pieces: (θ, θ̇) and its running extremes.
TORQUE_STATE = ("theta", "thd", "min_thd", "max_theta", "min_normal_reaction")
# Gauss–Legendre nodes on each half of passive_duration's variable: QUADRATURE_NODES in the
# expanded variants (ω T_set ≤ 0.32) and LONG_QUADRATURE_NODES in the chained one. A long torque
# phase can end just past the top with a small speed (ω T_set = 4, u0 = -0.5 N·m on the paper's
# walker: θ̇_T = 0.043 rad/s at θ_T = 0.052 rad). The earlier variable, centred on the top clamped
# into the interval, was off there by 1e-5 (12 nodes) to 6e-12 (48) and, nearer the reversal edge
# (θ̇_T = 1e-4 rad/s), by 5e-4 in ωτ with 48; the quadratic-vertex variable is within 1e-12 there
# with 12 nodes (and with 48), against an mpmath quadrature of the same energy. 24 keep a margin.
QUADRATURE_NODES = 12
LONG_QUADRATURE_NODES = 24
BARRIER_NEWTON_STEPS = 6       # Newton steps on dV/dθ = 0 for the potential's top
# The passive duration is a quadrature of 1/θ̇ in the variable of passive_duration, which makes
# the integrand of the energy's quadratic model constant: it has no step-length limit. Against an
# mpmath quadrature of the same energy (tests/test_hybrid_long_steps.py), on the paper's walker
# along its barrier edges (ω(T_set + τ) up to 30), ωτ is within 1e-11 wherever the barrier margin
# m is above 1e-9 ω², and its error beyond is the rounding of m (ε E over 2m ω), not the rule's.
# The route declines no step for its length: a gait that passes the barrier is a gait.
# From the closed-form starts Newton converges in 3 to 5 iterations; 15 bounds the cost of a
# point without a gait.
NEWTON_OPTIONS = {"abstol": 1e-13, "abstolStep": 1e-15, "max_iter": 15, "error_on_fail": False}
# Where Newton finds no gait from the closed-form starts (or neither exists), the nonlinear
# route tries again from these post-impact speeds, in units of ω (gaits of the paper's walker run
# at 0.3 to 0.6 ω; the random walkers of `make verify` at 0.1 to 1).
FALLBACK_STARTS = (0.4, 0.2, 0.8)
# Newton steps on dN/dθ = 0 from each end and the middle of the passive phase (each clamped into it).
FLIGHT_NEWTON_STEPS = 8
# Newton has converged when the residual is at most this, relative to max(1, thd_plus).
RESIDUAL_TOLERANCE = 1e-12

# One output, so that a call converts one vector; its entries, in order, with their units
# (rimless_hybrid.h names them with an enum):
GAIT_FIELDS = (
    ("thd_plus", "rad/s", "post-impact angular velocity of the gait"),
    ("thd_minus", "rad/s", "pre-impact angular velocity"),
    # (The field keeps its name for C callers; it holds Qbar, and the return map's multiplier is
    # cos(alpha) times it: rimless.hybrid.multiplier.)
    ("multiplier", "1", "the exact Qbar = d thd_minus_{i+1} / d thd_plus_i at the gait (the return map's multiplier is cos(alpha) Qbar)"),
    ("period", "s", "step period t_set + tau"),
    ("tau", "s", "duration of the passive phase"),
    ("residual", "rad/s", "residual cos(alpha) thd_minus - thd_plus of the fixed-point equation"),
    ("theta_torque_end", "rad", "stance angle when the torque ends"),
    ("thd_torque_end", "rad/s", "angular velocity when the torque ends"),
    ("min_thd_torque_phase", "rad/s", "smallest angular velocity at the torque phase's sample points"),
    ("settling_margin", "rad", "impact posture minus the largest sampled angle of the torque phase (> 0: impact after T_set)"),
    ("energy_margin", "rad^2/s^2", "energy margin for passing the potential barrier after the torque"),
    ("min_normal_reaction", "N", "smallest slope-normal reaction: found along the passive phase, sampled in the torque phase"),
    ("torque_angle", "rad", "omega t_set: the torque phase in units of the time constant 1/omega"),
    ("step_angle", "rad", "omega (t_set + tau): the step in units of the time constant 1/omega"),
)


def _n_parameters(f: ca.Function) -> int:
    """How many walker parameters a dynamics Function takes: its inputs after the stance state and
    the torque (the derivation's parameter table, whatever its length)."""
    return sum(1 for name in f.name_in() if name not in ("theta", "thd", "u"))


def omega_function(dynamics: dict[str, ca.Function]) -> ca.Function:
    """omega(p) [rad/s]: ω² = ∂θ̈/∂θ of the linearised dynamics (14) at θ = 0, by AD."""
    p = ca.SX.sym("p", _n_parameters(dynamics["stance_acceleration_linear"]))
    theta = ca.SX.sym("theta")
    omega_squared = ca.jacobian(dynamics["stance_acceleration_linear"](theta, 0, 0, *ca.vertsplit(p)), theta)
    return ca.Function("omega", [p], [ca.sqrt(ca.substitute(omega_squared, theta, 0))], ["p"], ["omega"])


def taylor_piece(acceleration: ca.Function, normal: ca.Function | None = None) -> ca.Function:
    """(s, q = [u, M, l, g, α, φ], h) → s after one Taylor piece of length h.

    The k-th time derivative of the state is the k-th Lie derivative of the field f, by AD:
    x⁽ᵏ⁺¹⁾ = (∂x⁽ᵏ⁾/∂x) f. With `normal`, s = TORQUE_STATE: the running extremes are updated at
    h·TORQUE_SUBPOINTS and at h, so that a chain of pieces carries them in a fixed-size state.
    Without, s = (θ, θ̇) alone: the lean piece of Newton's residual, which needs only x(T_set).
    """
    size = 2 if normal is None else len(TORQUE_STATE)
    s, q, h = ca.SX.sym("s", size), ca.SX.sym("q", 1 + _n_parameters(acceleration)), ca.SX.sym("h")
    x = s[:2]
    field = ca.vertcat(x[1], acceleration(x[0], x[1], *ca.vertsplit(q)))
    derivatives = [x]
    for _ in range(TAYLOR_ORDER):
        derivatives.append(ca.jtimes(derivatives[-1], x, field))

    def at(t: ca.SX) -> ca.SX:  # Horner in t = time from the piece's start
        value = derivatives[-1]
        for k in range(TAYLOR_ORDER - 1, -1, -1):
            value = derivatives[k] + (t / (k + 1)) * value
        return value

    if normal is None:
        return ca.Function("taylor_piece_lean", [s, q, h], [at(h)], ["s", "q", "h"], ["s_end"], {"cse": True})
    min_thd, max_theta, min_normal = s[2], s[3], s[4]
    for fraction in (*TORQUE_SUBPOINTS, 1.0):
        point = at(fraction * h)
        min_thd = ca.fmin(min_thd, point[1])
        max_theta = ca.fmax(max_theta, point[0])
        min_normal = ca.fmin(min_normal, normal(point[0], point[1], *ca.vertsplit(q)))
    return ca.Function("taylor_piece", [s, q, h], [ca.vertcat(point, min_thd, max_theta, min_normal)],
                       ["s", "q", "h"], ["s_end"], {"cse": True})


def torque_chains(piece: ca.Function) -> list[ca.Function]:
    """The chains of PIECE_COUNTS[k] pieces: (s, q, h) → s after them, each of length h.

    The chain of 2n pieces is a Function that calls the chain of n twice, so the generated C holds
    one body per power of two, log2(PIECE_COUNTS[-1]) + 1 in all, each calling the one before:
    the code grows with the logarithm of the piece count, not with it (an unrolled graph, or
    CasADi's fold/mapaccum, which emits one call per piece, grows linearly). CasADi AD keeps
    that structure: the derivative of a chain calls the derivatives of its halves.
    """
    chains = [piece]
    s, q, h = (ca.MX.sym(n, piece.size1_in(k)) for k, n in enumerate(("s", "q", "h")))
    while len(chains) < len(PIECE_COUNTS):
        half = chains[-1]
        chains.append(ca.Function(f"{piece.name()}_chain_{2 ** len(chains)}", [s, q, h],
                                  [half(half(s, q, h), q, h)], ["s", "q", "h"], ["s_end"]))
    return chains


def _check_energy_form(energy: ca.Function) -> None:
    """θ̇⁻ = sqrt(2 (E_T - E(θ⁻, 0))) needs E = θ̇²/2 + V(θ): check ∂²E/∂θ̇² = 1 and ∂²E/∂θ∂θ̇ = 0."""
    theta, thd = ca.SX.sym("theta"), ca.SX.sym("thd")
    p = [ca.SX.sym(n) for n in energy.name_in() if n not in ("theta", "thd")]
    hess, _ = ca.hessian(energy(theta, thd, *p), ca.vertcat(theta, thd))
    probe = ca.Function("probe", [theta, thd, *p], [hess[1, 1], hess[0, 1]])
    # Any state and any positive parameters: the form is an identity.
    for state, low, high in (((0.3, 1.7), 0.05, 9.81), ((-0.2, 0.4), 0.2, 3.0)):
        curvature, coupling = (float(v) for v in probe(*state, *np.linspace(low, high, len(p))))
        if abs(curvature - 1) > 1e-14 or abs(coupling) > 1e-14:
            raise RuntimeError("stance_energy is not thd^2/2 + V(theta): the fast route's passive phase needs that form")


def passive_duration(energy: ca.Function, nodes_per_side: int = QUADRATURE_NODES) -> ca.Function:
    """(θ_a, θ_b, E, ω, p) → τ = ∫ dθ / sqrt(2 (E - V(θ))) over [θ_a, θ_b], V(θ) = E(θ, 0).

    1/θ̇ peaks where E - V is least: at the potential's top θ_c (Newton on dV/dθ = 0 by AD, from
    the middle, clamped into the interval), or at the end nearest to it where the top lies outside
    (a torque phase that ends past the top). There E - V is modelled by its Taylor quadratic
    Q(θ) = m + κ (θ - θ*)²/2 (κ = -V''(θ_c), θ* the quadratic's vertex, m its value there; m is
    the barrier margin E - V(θ_c) where the top is inside, and can be negative where it is not).
    The substitution θ = θ* + w sinh s (m > 0) or θ = θ* ± w cosh s (m < 0), w = sqrt(2 |m| / κ),
    makes the model integrand constant, so the Gauss–Legendre rule (nodes_per_side on each half
    of the s interval) stays accurate however close m is to zero and however long the step: the
    linearised model's integrand is that quadratic, and its τ is exact. What remains is the
    conditioning of τ on the margin itself, δτ ≈ δm / (2 m ω) (m's rounding is ε E).
    """
    a, b, e, om, th = (ca.SX.sym(n) for n in ("a", "b", "e", "omega", "theta"))
    p = ca.SX.sym("p", _n_parameters(energy))
    v_pot = energy(th, 0, *ca.vertsplit(p))
    dv = ca.gradient(v_pot, th)
    d2v = ca.gradient(dv, th)
    top = ca.Function("top_step", [th, p, a, b], [ca.fmin(ca.fmax(th - ca.if_else(d2v < 0, dv / d2v, 0), a), b)])
    potential = ca.Function("potential", [th, p], [v_pot, dv, d2v])
    centre = (a + b) / 2
    for _ in range(BARRIER_NEWTON_STEPS):
        centre = top(centre, p, a, b)
    v_c, dv_c, d2v_c = potential(centre, p)
    # A floor on κ (a hundredth of ω², the linear model's curvature) where V has no top inside.
    kappa = ca.fmax(-d2v_c, 1e-2 * om ** 2)
    # Q(θ) = (E - V_c) - V'_c (θ - θ_c) + κ (θ - θ_c)²/2 = m + κ (θ - θ*)²/2.
    vertex = centre + dv_c / kappa
    m = (e - v_c) - dv_c ** 2 / (2 * kappa)
    width = ca.sqrt(2 * ca.fabs(m) / kappa)
    over = m > 0
    # Where m < 0 the interval lies on one side of the vertex (Q > 0 on it): that side's sign.
    side = ca.sign((a + b) / 2 - vertex)

    def s_of(theta: ca.SX) -> ca.SX:
        x = (theta - vertex) / width
        return ca.if_else(over, ca.asinh(x), ca.acosh(ca.fmax(side * x, 1)))

    def theta_of(s: ca.SX) -> tuple[ca.SX, ca.SX]:   # θ(s) and dθ/ds
        return (ca.if_else(over, vertex + width * ca.sinh(s), vertex + side * width * ca.cosh(s)),
                ca.if_else(over, width * ca.cosh(s), side * width * ca.sinh(s)))

    s_a, s_b = s_of(a), s_of(b)
    # Split at the vertex where it is inside (s = 0 of the sinh variable), else at the middle.
    s_mid = ca.if_else(ca.logic_and(over, ca.logic_and(s_a < 0, s_b > 0)), 0, (s_a + s_b) / 2)
    nodes, weights = np.polynomial.legendre.leggauss(nodes_per_side)
    tau = 0
    for lo, hi in ((s_a, s_mid), (s_mid, s_b)):
        for node, weight in zip(nodes, weights):
            theta, dtheta = theta_of(lo + (hi - lo) * (node + 1) / 2)
            tau += weight * (hi - lo) / 2 * dtheta / ca.sqrt(2 * (e - potential(theta, p)[0]))
    return ca.Function("passive_duration", [a, b, e, om, p], [tau], {"cse": True})


def gait_function(prefix: str, model: str, dynamics: dict[str, ca.Function]) -> ca.Function:
    """<prefix>_hybrid_gait_<model>(v_guess, u0, t_set, p) → gait (GAIT_FIELDS), prefix the walker's C prefix.

    The torque phase takes the fewest of PIECE_COUNTS pieces that keep ω h ≤ MAX_PIECE_ANGLE. A
    Switch (Function.conditional) picks the variant: expanded for EXPANDED_COUNTS, the chains else.
    """
    variants = [_gait_variant(model, dynamics, n) for n in EXPANDED_COUNTS] + [_gait_variant(model, dynamics, None)]
    route = ca.Function.conditional(f"gait_{model}_variants", variants, variants[-1])
    p, u0, t_set, v_guess = ca.MX.sym("p", _n_parameters(dynamics["impact_posture"])), ca.MX.sym("u0"), ca.MX.sym("t_set"), ca.MX.sym("v_guess")
    torque_angle = omega_function(dynamics)(p) * t_set
    index = sum(torque_angle > n * MAX_PIECE_ANGLE for n in EXPANDED_COUNTS)
    return ca.Function(f"{prefix}_hybrid_gait_{model}", [v_guess, u0, t_set, p], [route(index, v_guess, u0, t_set, p)],
                       ["v_guess", "u0", "t_set", "p"], ["gait"])


def _piece_choice(torque_angle: ca.MX) -> tuple[ca.MX, ca.MX]:
    """The chain's index and piece count: the fewest pieces with ω h ≤ MAX_PIECE_ANGLE (the last
    chain beyond, where rimless_hybrid_check_gait refuses the gait)."""
    index, pieces = len(PIECE_COUNTS) - 1, PIECE_COUNTS[-1]
    for k in range(len(PIECE_COUNTS) - 2, -1, -1):
        fits = torque_angle <= PIECE_COUNTS[k] * MAX_PIECE_ANGLE
        index, pieces = ca.if_else(fits, k, index), ca.if_else(fits, PIECE_COUNTS[k], pieces)
    return index, pieces


def _gait_variant(model: str, dynamics: dict[str, ca.Function], fixed: int | None) -> ca.Function:
    """The route with the torque phase in `fixed` pieces, expanded to SX, or (None) in the fewest
    of PIECE_COUNTS pieces that keep ω h ≤ MAX_PIECE_ANGLE, by a Switch over the chains."""
    acceleration = dynamics[f"stance_acceleration_{model}"]
    energy = dynamics[f"stance_energy_{model}"]
    _check_energy_form(energy)
    posture, ratio = dynamics["impact_posture"], dynamics["impact_velocity_ratio"]
    margin, normal = dynamics[f"passive_barrier_margin_{model}"], dynamics["normal_reaction"]
    full_chains, lean_chains = (torque_chains(taylor_piece(acceleration, n)) for n in (normal, None))
    omega = omega_function(dynamics)

    p = ca.MX.sym("p", _n_parameters(posture))
    params = ca.vertsplit(p)
    u0, t_set, v = ca.MX.sym("u0"), ca.MX.sym("t_set"), ca.MX.sym("v")
    th_plus, th_minus = ca.vertsplit(posture(*params))
    cos_alpha = ratio(*params)
    control = ca.vertcat(u0, t_set, p)
    q = ca.vertcat(u0, p)
    torque_angle = omega(p) * t_set
    index, pieces = _piece_choice(torque_angle)
    if fixed is None:
        flows = [ca.Function.conditional(f"{c[0].name()}_flow", c, c[-1]) for c in (full_chains, lean_chains)]

        def flow(which: int, s: ca.MX, h: ca.MX) -> ca.MX:
            return flows[which](index, s, q, h)
    else:
        pieces = fixed
        expanded = [c[PIECE_COUNTS.index(fixed)].expand() for c in (full_chains, lean_chains)]

        def flow(which: int, s: ca.MX, h: ca.MX) -> ca.MX:
            return expanded[which](s, q, h)

    def torque_phase(velocity: ca.MX) -> ca.MX:
        """TORQUE_STATE at T_set, its extremes over the start and every piece's sample points."""
        start = ca.vertcat(th_plus, velocity, velocity, th_plus, normal(th_plus, velocity, u0, *params))
        return flow(0, start, t_set / pieces)

    # After the torque: θ̇⁻ from the energy, in SX (the passive phase has no loop to keep).
    xs, ps = ca.SX.sym("x", 2), ca.SX.sym("p", _n_parameters(posture))
    th_minus_s = posture(*ca.vertsplit(ps))[1]
    pre_impact = ca.Function("pre_impact_velocity", [xs, ps], [ca.sqrt(2 * (
        energy(xs[0], xs[1], *ca.vertsplit(ps)) - energy(th_minus_s, 0, *ca.vertsplit(ps))))])

    def torque_end(velocity: ca.MX) -> ca.MX:
        """(θ, θ̇) at T_set by the lean chain: the same operations as torque_phase's first two rows."""
        return flow(1, ca.vertcat(th_plus, velocity), t_set / pieces)

    x_v = torque_end(v)
    residual = ca.Function("fixed_point_residual", [v, control], [cos_alpha * pre_impact(x_v, p) - v])
    if fixed is not None:
        residual = residual.expand()
    v_guess = ca.MX.sym("v_guess")
    v_star = ca.rootfinder("fixed_point", "fast_newton", residual, NEWTON_OPTIONS)(v_guess, control)

    # Everything else at the fixed point, as a Function of v so that AD gives dθ̇⁻/dv.
    state = torque_phase(v)
    x_end = torque_end(v)
    thd_minus = pre_impact(x_end, p)
    multiplier = ca.jacobian(thd_minus, v)

    # The passive phase's outputs, from (x_end, p) alone, as one SX Function.
    e_s = energy(xs[0], xs[1], *ca.vertsplit(ps))
    nodes = QUADRATURE_NODES if fixed is not None else LONG_QUADRATURE_NODES
    tau_s = passive_duration(energy, nodes)(xs[0], th_minus_s, e_s, omega(ps), ps)
    # Flight along the passive phase: N(θ) with θ̇² from the energy; its smallest value on
    # [θ_T, θ⁻] is at an end or at an interior minimum, where dN/dθ = 0.
    th, e, lo, hi = ca.SX.sym("theta"), ca.SX.sym("e"), ca.SX.sym("lo"), ca.SX.sym("hi")
    n_passive = normal(th, ca.sqrt(2 * (e - energy(th, 0, *ca.vertsplit(ps)))), 0, *ca.vertsplit(ps))
    dn = ca.gradient(n_passive, th)
    d2n = ca.gradient(dn, th)
    n_fn = ca.Function("n_passive", [th, e, ps], [n_passive])
    # One safeguarded Newton step: towards dN/dθ = 0 where N is convex there, clamped into [lo, hi].
    step = ca.if_else(d2n > 0, -dn / d2n, 0)
    newton_step = ca.Function("flight_newton_step", [th, e, ps, lo, hi], [ca.fmin(ca.fmax(th + step, lo), hi)])
    # From both ends and the middle, so that an interior minimum near either end is found too.
    passive_min = ca.fmin(n_fn(xs[0], e_s, ps), n_fn(th_minus_s, e_s, ps))
    for begin in (xs[0], (xs[0] + th_minus_s) / 2, th_minus_s):
        candidate = begin
        for _ in range(FLIGHT_NEWTON_STEPS):
            candidate = newton_step(candidate, e_s, ps, xs[0], th_minus_s)
        passive_min = ca.fmin(passive_min, n_fn(candidate, e_s, ps))
    passive = ca.Function("passive_phase", [xs, ps], [ca.vertcat(tau_s, passive_min, margin(xs[0], xs[1], *ca.vertsplit(ps)))],
                          {"cse": True})
    tau, min_passive_reaction, energy_margin = ca.vertsplit(passive(x_end, p))

    min_normal = ca.fmin(state[TORQUE_STATE.index("min_normal_reaction")], min_passive_reaction)
    gait = ca.vertcat(v, thd_minus, multiplier, t_set + tau, tau, residual(v, control),
                      x_end[0], x_end[1], state[TORQUE_STATE.index("min_thd")],
                      th_minus - state[TORQUE_STATE.index("max_theta")],
                      energy_margin, min_normal, torque_angle, omega(p) * (t_set + tau))
    if gait.numel() != len(GAIT_FIELDS):
        raise RuntimeError("GAIT_FIELDS does not describe the gait vector")
    at_v = ca.Function("gait_at", [v, control], [gait], {"cse": True})
    if fixed is not None:
        at_v = at_v.expand()
    return ca.Function(f"gait_{model}_{fixed or 'chained'}", [v_guess, u0, t_set, p], [at_v(v_star, control)],
                       ["v_guess", "u0", "t_set", "p"], ["gait"])


# The probe of a step (probe_function): the fields of one step from θ̇⁺ = v, without Newton, for
# the C route's certificate of a failure (fast_route.c.j2, certified_failure).
PROBE_FIELDS = (
    ("sign_residual", "rad^2/s^2", "A(v) = r^2 2 (E_T - V(theta_minus)) - v^2: the sign of the residual r thd_minus(v) - v (r = the impact's velocity ratio)"),
    ("work_term", "rad^2/s^2", "W(v) = A(v) + (1 - r^2) v^2 = r^2 (2 (V(theta_plus) - V(theta_minus)) + 2 b (theta_T - theta_plus)): monotone in v with the sign of b"),
    ("min_thd", "rad/s", "smallest angular velocity at the torque phase's sample points (the route's reversal check)"),
    ("settling_margin", "rad", "impact posture minus the largest sampled angle of the torque phase (the route's settling check)"),
    ("min_stiffness", "1/s^2", "smallest d(theta_dd)/d(theta) at the torque phase's sample points (>= 0: the flow is monotone in v there)"),
    ("stance_stiffness", "1/s^2", "smallest d(theta_dd)/d(theta) at the ends and middle of [theta_plus, theta_minus]"),
    ("torque_acceleration", "1/s^2", "b = theta_dd + V'(theta): the torque's acceleration, constant over the stance"),
    ("speed_loss", "1", "1 - r^2"),
)
# Certificates of a failure try at most this many probes a point before Newton takes over, and
# decide only on margins of this much (relative to omega^2, omega and 1 rad): the probe's flow is
# the route's (the same pieces, the same sample points) to ~1e-14.
PROBE_BUDGET = 10
PROBE_TOLERANCE = 1e-9
# The sweep (b >= 0) gives up after this many successive steps that complete (neither reverse nor
# reach the impact posture): it is closing in on a fixed point in the window of complete steps,
# which is Newton's to find. On 300 SETTLING_TIME points of the report's atlas, 2, 3 and 4 such
# steps certified 248, 270 and 275, at 3.4, 3.9 and 4.5 probes on the way to a gait.
PROBE_WINDOW_NODES = 3
# Where the model's closed form names one of these (checks after the settling time's, which the
# certificate cannot give), the route does not probe but goes to Newton. On the report's atlas the
# nonlinear closed form names them at every BARRIER_AFTER_TORQUE and FLIGHT point, where the
# probes spent 4.5 steps to find a fixed point in the window of complete steps.
PROBE_PASSES_FOR = ("BARRIER_AFTER_TORQUE", "FLIGHT")


def _check_torque_form(acceleration: ca.Function, energy: ca.Function) -> None:
    """The certificate needs dE/dt = b θ̇ with b constant over the stance (the torque a generalised
    force of the stance angle): check that θ̈ + V'(θ) depends on neither θ nor θ̇."""
    theta, thd, u = ca.SX.sym("theta"), ca.SX.sym("thd"), ca.SX.sym("u")
    p = [ca.SX.sym(n) for n in acceleration.name_in() if n not in ("theta", "thd", "u")]
    v_pot = energy(theta, 0, *p)
    force = acceleration(theta, thd, u, *p) + ca.gradient(v_pot, theta)
    probe = ca.Function("probe", [theta, thd, u, *p], [ca.gradient(force, ca.vertcat(theta, thd))])
    for state, low, high in (((0.3, 1.7, 0.8), 0.05, 9.81), ((-0.2, 0.4, -1.1), 0.2, 3.0)):
        if float(ca.norm_inf(probe(*state, *np.linspace(low, high, len(p))))) > 1e-12:
            raise RuntimeError("the stance acceleration is not -V'(theta) + b(u): the certificate needs the torque as a constant generalised force")


def probe_function(prefix: str, model: str, dynamics: dict[str, ca.Function]) -> ca.Function:
    """<prefix>_hybrid_probe_<model>(v, u0, t_set, p) → PROBE_FIELDS of the step from θ̇⁺ = v.

    The torque phase is the route's flow (the same pieces and sample points, taylor_piece with the
    stance stiffness ∂θ̈/∂θ in place of the normal reaction), the rest the energy: no Newton, no
    passive-phase quadrature. The C route's certified_failure reads it (fast_route.c.j2).
    """
    variants = [_probe_variant(model, dynamics, n) for n in EXPANDED_COUNTS] + [_probe_variant(model, dynamics, None)]
    route = ca.Function.conditional(f"probe_{model}_variants", variants, variants[-1])
    p, u0, t_set, v = (ca.MX.sym("p", _n_parameters(dynamics["impact_posture"])), ca.MX.sym("u0"),
                       ca.MX.sym("t_set"), ca.MX.sym("v"))
    torque_angle = omega_function(dynamics)(p) * t_set
    index = sum(torque_angle > n * MAX_PIECE_ANGLE for n in EXPANDED_COUNTS)
    return ca.Function(f"{prefix}_hybrid_probe_{model}", [v, u0, t_set, p], [route(index, v, u0, t_set, p)],
                       ["v", "u0", "t_set", "p"], ["probe"])


def _probe_variant(model: str, dynamics: dict[str, ca.Function], fixed: int | None) -> ca.Function:
    """The probe with the torque phase in `fixed` pieces (expanded to SX), or (None) in the fewest
    of PIECE_COUNTS pieces that keep ω h ≤ MAX_PIECE_ANGLE (a Switch over the chains), as the route."""
    acceleration, energy = dynamics[f"stance_acceleration_{model}"], dynamics[f"stance_energy_{model}"]
    _check_energy_form(energy)
    _check_torque_form(acceleration, energy)
    posture, ratio = dynamics["impact_posture"], dynamics["impact_velocity_ratio"]
    th, thd, u = ca.SX.sym("theta"), ca.SX.sym("thd"), ca.SX.sym("u")
    ps = ca.SX.sym("p", _n_parameters(posture))
    stiffness = ca.Function("stance_stiffness", [th, thd, u, *ca.vertsplit(ps)],
                            [ca.jacobian(acceleration(th, thd, u, *ca.vertsplit(ps)), th)])
    chains = torque_chains(taylor_piece(acceleration, stiffness))
    omega = omega_function(dynamics)

    p = ca.MX.sym("p", _n_parameters(posture))
    params = ca.vertsplit(p)
    u0, t_set, v = ca.MX.sym("u0"), ca.MX.sym("t_set"), ca.MX.sym("v")
    th_plus, th_minus = ca.vertsplit(posture(*params))
    r2 = ratio(*params) ** 2
    q = ca.vertcat(u0, p)
    index, pieces = _piece_choice(omega(p) * t_set)
    start = ca.vertcat(th_plus, v, v, th_plus, stiffness(th_plus, v, u0, *params))
    if fixed is None:
        state = ca.Function.conditional(f"{chains[0].name()}_probe_flow", chains, chains[-1])(index, start, q, t_set / pieces)
    else:
        state = chains[PIECE_COUNTS.index(fixed)].expand()(start, q, t_set / fixed)
    e_end = energy(state[0], state[1], *params)
    v_minus = energy(th_minus, 0, *params)
    sign_residual = r2 * 2 * (e_end - v_minus) - v ** 2
    stance = [stiffness(angle, 0, u0, *params) for angle in (th_plus, (th_plus + th_minus) / 2, th_minus)]
    v_plus = energy(th, 0, *ca.vertsplit(ps))
    force = ca.Function("torque_acceleration", [th, u, ps],
                        [acceleration(th, 0, u, *ca.vertsplit(ps)) + ca.gradient(v_plus, th)])
    probe = ca.vertcat(sign_residual, sign_residual + (1 - r2) * v ** 2, state[TORQUE_STATE.index("min_thd")],
                       th_minus - state[TORQUE_STATE.index("max_theta")], state[TORQUE_STATE.index("min_normal_reaction")],
                       ca.fmin(ca.fmin(stance[0], stance[1]), stance[2]), force(th_plus, u0, p), 1 - r2)
    if probe.numel() != len(PROBE_FIELDS):
        raise RuntimeError("PROBE_FIELDS does not describe the probe vector")
    f = ca.Function(f"probe_{model}_{fixed or 'chained'}", [v, u0, t_set, p], [probe], ["v", "u0", "t_set", "p"], ["probe"],
                    {"cse": True})
    return f.expand() if fixed is not None else f


def impact_function(prefix: str, dynamics: dict[str, ca.Function]) -> ca.Function:
    """post_impact(p, thd_minus) [rad/s]: θ̇⁺ = cos α θ̇⁻ (impact_velocity_ratio), for the C route's
    Newton start from the nonlinear closed form's pre-impact velocity."""
    p, thd_minus = ca.SX.sym("p", _n_parameters(dynamics["impact_velocity_ratio"])), ca.SX.sym("thd_minus")
    return ca.Function(f"{prefix}_hybrid_post_impact", [p, thd_minus],
                       [dynamics["impact_velocity_ratio"](*ca.vertsplit(p)) * thd_minus], ["p", "thd_minus"], ["thd_plus"])
