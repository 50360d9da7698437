"""Results the paper does not give: T* in closed form, the validity conditions of the analytic
solution, the energy margins the hybrid simulator checks, and the deadbeat torque u0*(T_set)."""
from __future__ import annotations

import dataclasses
import functools

import sympy as sp

from walkers.rimless_wheel.derivation.algebra import collect_per_point, stable_form
from walkers.rimless_wheel.derivation.analytic import F, F_coefficients, steady_velocity_printed_shape, torque_phase_state
from walkers.rimless_wheel.derivation.model import impact_posture, linearised_state_space
from walkers.rimless_wheel.derivation.passive import potential_linear, potential_nonlinear, slope_domain
from walkers.rimless_wheel.derivation.stance import eta, state_transition, steady_post_impact_state, steady_pre_impact_state
from walkers.rimless_wheel.derivation.symbols import M, alpha, d, g, l, omega, phi, t, t_set, theta, thd, thd_plus, u0, w_torque_end


@functools.cache
def hyperbolic_coordinate() -> sp.Matrix:
    """The left eigenvector w of A for the eigenvalue +ω: w x(t) = e^{ωt} w x(0) on passive flow."""
    A, _ = linearised_state_space()
    for value, _, vectors in A.T.eigenvects():
        if sp.simplify(value - omega) == 0:
            w = vectors[0].T / vectors[0][1]
            if sp.simplify(w * state_transition() - sp.exp(omega * t) * w) != sp.zeros(1, 2):
                raise RuntimeError("left eigenvector does not diagonalise e^{At}")
            return sp.simplify(w)
    raise RuntimeError("A has no eigenvalue +ω")


@functools.cache
def period_growth_factor() -> tuple[sp.Expr, sp.Expr]:
    """(w x⁻_eq, w x'_eq): along e^{At}, w x grows as e^{ωt}, so e^{ωT*} is their ratio."""
    w = hyperbolic_coordinate()
    x_prime = steady_post_impact_state() + eta()
    return (w * steady_pre_impact_state())[0], (w * x_prime)[0]


@functools.cache
def linear_period() -> sp.Expr:
    """T*: the time the virtual passive flow (22) takes from x'_eq = x⁺_eq + η to x⁻_eq.

    T* = log(w x⁻_eq / w x'_eq)/ω, exact (no series), valid while w x'_eq > 0.
    """
    pre, post = period_growth_factor()
    return sp.log(pre / post) / omega


@dataclasses.dataclass(frozen=True)
class Condition:
    """A validity condition: valid iff `expression` `relation` 0. Checked in list order."""

    name: str
    expression: sp.Expr
    relation: str          # ">" or ">="
    scope: str             # "parameters": every function; "gait": functions of a steady gait
    message: str
    equation: str
    numeric: sp.Expr | None = None  # an expression of the same sign, cheaper or stabler to evaluate
    # (symbol, result) pairs for the gait symbols, in dependency order; empty: the linear gait's
    # (generate.CONDITION_BINDINGS)
    bindings: tuple[tuple[str, str], ...] = ()
    # The condition of the same scope this one is checked just before ("": in list order). Codes
    # are positions in the list, so a condition appended later keeps every existing code and is
    # still checked where it belongs (codegen.generate.check_order).
    checked_before: str = ""
    # Whether optimisers get it as a smooth margin (codegen's margins Functions).
    margin: bool = True


@functools.cache
def steady_velocity_positive_part() -> sp.Expr:
    """The numerator of (41), u0 cos α sinh(ωT_set) + √F; θ̇⁻_eq > 0 iff it is positive."""
    offset, _ = steady_velocity_printed_shape()
    return offset + sp.sqrt(F())


@functools.cache
def torque_end_coordinate() -> sp.Expr:
    """w x*(T_set) = ω θ*(T_set) + θ̇*(T_set): the hyperbolic coordinate when the torque ends."""
    return sp.expand((hyperbolic_coordinate() * sp.Matrix(torque_phase_state()))[0])


@functools.cache
def settling_margin() -> sp.Expr:
    """w x⁻_eq - w x*(T_set), with w x*(T_set) as the symbol w_torque_end: positive iff T* > T_set,
    given w x*(T_set) > 0.

    T* > T_set ⟺ e^{ωT*} = w x⁻/w x' > e^{ωT_set}, log being increasing. Multiplying by w x' > 0
    (the condition checked before this one) keeps the sign, and e^{ωT_set} w x' = w x*(T_set)
    because the virtual passive flow (22) from x' reaches x*(T_set) at T_set. So the check is
    that the hyperbolic coordinate has not yet passed its impact value when the torque ends:
    no log, no division, and the generated code shares w x*(T_set) with the barrier condition.
    """
    pre, post = period_growth_factor()
    if sp.simplify(stable_form(post * sp.exp(omega * t_set)) - stable_form(torque_end_coordinate())) != 0:
        raise RuntimeError("e^{ωT_set} w x' is not w x*(T_set)")
    return pre - w_torque_end


@functools.cache
def validity_conditions() -> tuple[Condition, ...]:
    """Every condition under which the analytic solution describes a real linearised gait.

    Parameters: the domain the paper assumes ((12) for φ). Gait, in the order a step fails:
    F ≥ 0 so that (41) is real; θ̇⁻_eq > 0 (a forward gait); no reversal in the torque phase
    (in (14) θ̇ = a cosh + b sinh has at most one zero, so θ̇*(T_set) > 0 suffices); the barrier
    at θ = 0 is passed after the torque phase (w x'_eq = ωθ*(T_set) + θ̇*(T_set) > 0, the
    hyperbolic coordinate of passive flow); and the settling-time condition T* > T_set.
    """
    lower, upper = slope_domain()
    theta_T, thd_T = torque_phase_state()
    w = hyperbolic_coordinate()
    return (
        Condition("mass_positive", M, ">", "parameters", "mass M must be positive", ""),
        Condition("length_positive", l, ">", "parameters", "leg length l must be positive", ""),
        Condition("gravity_positive", g, ">", "parameters", "gravity g must be positive", ""),
        Condition("alpha_positive", alpha, ">", "parameters", "inter-leg angle alpha must be positive", ""),
        Condition("alpha_at_most_right_angle", sp.pi / 2 - alpha, ">=", "parameters",
                  "inter-leg angle alpha must be at most pi/2", ""),
        Condition("slope_above_barrier_bound", phi - lower, ">", "parameters",
                  "slope phi must exceed alpha/2 tan^2(alpha/2) (Eq. 12)", "12"),
        Condition("slope_below_half_alpha", upper - phi, ">", "parameters",
                  "slope phi must be below alpha/2 (Eq. 12)", "12"),
        Condition("spacing_nonnegative", d, ">=", "parameters",
                  "contact spacing d must be >= 0 (0: not given)", ""),
        Condition("t_set_nonnegative", t_set, ">=", "parameters", "settling time T_set must be >= 0", "16"),
        Condition("F_nonnegative", F(), ">=", "gait", "F(u0, T_set) >= 0: no real steady velocity", "42"),
        Condition("forward_velocity", steady_velocity_positive_part(), ">", "gait",
                  "steady pre-impact velocity must be positive", "41"),
        Condition("no_reversal_torque_phase", thd_T, ">", "gait",
                  "walker falls back during the torque phase: velocity at T_set <= 0", "35"),
        Condition("barrier_after_torque", torque_end_coordinate(), ">", "gait",
                  "walker cannot pass the potential barrier after the torque phase", "10",
                  numeric=w_torque_end),
        Condition("settling_time", linear_period() - t_set, ">", "gait",
                  "settling-time condition T* > T_set violated", "16",
                  numeric=settling_margin()),
        *step_conditions(),
    )


def condition_code(name: str) -> int:
    """The status code of a validity condition: its position in `validity_conditions`, from 1."""
    names = [c.name for c in validity_conditions()]
    return names.index(name) + 1


# The unit roundoff of the generated code's arithmetic (IEEE double: 2^-52 between 1 and the next
# double), and the relative resolution a closed form must keep to be reported: the hyperbolic
# coordinate at T_set to 1e-8 of its range (half the digits of a double survive).
DOUBLE_EPSILON = sp.Integer(2) ** -52
RESOLUTION_TOLERANCE = sp.Rational(1, 10**8)


@functools.cache
def hyperbolic_coordinate_terms() -> tuple[sp.Expr, ...]:
    """The terms of w x'_eq = ω θ⁺ + ω η1 + θ̇⁺ + η2: the hyperbolic coordinate the closed forms
    resolve, as the physical sum it is (post-impact state and torque impulse, row by row)."""
    w = hyperbolic_coordinate()
    post, impulse = steady_post_impact_state(), eta()
    return tuple(sp.expand(w[k] * x[k]) for k in range(2) for x in (post, impulse))


@functools.cache
def hyperbolic_condition_number() -> sp.Expr:
    """κ = e^{ωT_set} Σ|terms of w x'_eq| / w x⁻_eq: how much the closed forms' cancellation
    amplifies rounding.

    Along the passive flow (22) w x grows as e^{ωt}; a gait with T* > T_set has
    0 < w x*(T_set) = e^{ωT_set} w x'_eq < w x⁻_eq. Every closed form of the gait decides or uses
    that coordinate (the barrier and settling conditions, T* = T_set + log(w x⁻/w x*(T_set))/ω,
    θ*(T_set)), and it is a sum of terms of size Σ|terms| e^{ωT_set} that cancel to at most w x⁻:
    its rounding error relative to its range [0, w x⁻_eq] is about ε κ. The denominator is a sum
    of positive terms and the numerator a sum of magnitudes, so κ itself is computed without
    cancellation, where the coordinate is not.
    """
    w = hyperbolic_coordinate()
    magnitude = sp.Add(*(sp.Abs(term) for term in hyperbolic_coordinate_terms()))
    impact_value = sp.expand((w * steady_pre_impact_state())[0])
    return sp.exp(omega * t_set) * magnitude / impact_value


@functools.cache
def resolution_margin() -> sp.Expr:
    """TOL w x⁻_eq - ε e^{ωT_set} Σ|terms|: non-negative iff ε κ ≤ TOL (RESOLUTION_TOLERANCE)."""
    w = hyperbolic_coordinate()
    impact_value = sp.expand((w * steady_pre_impact_state())[0])
    kappa = hyperbolic_condition_number()
    return RESOLUTION_TOLERANCE * impact_value - DOUBLE_EPSILON * sp.factor_terms(kappa * impact_value)


@functools.cache
def step_coordinate_terms() -> tuple[sp.Expr, ...]:
    """The terms of ω θ(T_set) and θ̇(T_set) on the step from an arbitrary θ̇⁺, as the physical sum
    x(T_set) = e^{A T_set} x⁺ + e^{A T_set} η: the free response to θ⁺ and to θ̇⁺ entry by entry, and
    the torque's response (one term a row, u0 times a positive function of T_set), each row weighted
    by w = (ω, 1). Their sum is the hyperbolic coordinate at T_set that the step conditions decide
    (ωθ + θ̇ for the barrier, its rows for the reversal and settling conditions); proved equal to
    `step_map.torque_end_state` here."""
    from walkers.rimless_wheel.derivation import step_map
    th_plus, _ = impact_posture()
    transition = state_transition().subs(t, t_set)
    response = (transition * eta()).applyfunc(stable_form)
    w = hyperbolic_coordinate()
    terms = tuple(sp.expand(w[k] * e) for k in range(2)
                  for e in (transition[k, 0] * th_plus, transition[k, 1] * thd_plus, response[k]))
    end = step_map.torque_end_state()
    for k in range(2):
        whole = sum(terms[3 * k:3 * k + 3], sp.Integer(0))
        if sp.simplify(stable_form(whole) - stable_form(w[k] * end[k])) != 0:
            raise RuntimeError("the step's coordinate terms do not add up to w x(T_set)")
    return terms


def rounding_bound(terms: tuple[sp.Expr, ...]) -> sp.Expr:
    """(m + n) Σ|terms|: the forward error bound, in units of ε, of a sum of m terms each evaluated
    with at most n roundings (n: the most operations of one term, `sympy.count_ops`, functions
    included), to first order in ε (Higham, Accuracy and Stability, §3.1 and §4.2)."""
    roundings = len(terms) + max(sp.count_ops(term) for term in terms)
    return roundings * sp.Add(*(sp.Abs(term) for term in terms))


@functools.cache
def step_condition_number() -> sp.Expr:
    """κ of the step from θ̇⁺: the cancellations of the step closed forms (scope "step"), relative
    to the range of what they decide.

    The step conditions read ωθ(T_set) and θ̇(T_set), sums of terms of size up to e^{ωT_set}
    (`step_coordinate_terms`) that cancel, on a step that completes, to a hyperbolic coordinate in
    [0, ωθ⁻ + θ̇⁻_{i+1}] (positive after the barrier, below its impact value before the impact):
    Σ|terms| / (ωθ⁻ + θ̇⁻) is that cancellation's condition number. The value, (θ̇⁻_{i+1})² of
    `step_map.pre_impact_velocity_squared` in the form the generated code evaluates, is a second
    sum whose terms grow like e^{ωT_set} (with u0) and cancel to (θ̇⁻)²; its Σ|terms| is taken
    relative to the square of the same range. κ is the sum of the two, each Σ|terms| weighted by
    the roundings its evaluation makes (`rounding_bound`): with Σ|terms| alone, steps at
    ωT_set ≈ 16 were reported 1.35e-8 from their exact value. The range uses
    √max((θ̇⁻)², 0), so κ is finite where the step fails a later condition and its velocity is not
    real; it is ≥ ωθ⁻ > 0, so κ is computed without cancellation. At the steady gait this is not
    `hyperbolic_condition_number`: that one counts the terms of w x'_eq before the factor e^{ωT_set}
    (ωη1 and η2 each of size e^{ωT_set}), these the ones the step's generated code adds.
    """
    from walkers.rimless_wheel.derivation import step_map
    _, th_minus = impact_posture()
    square = stable_form(step_map.pre_impact_velocity_squared())
    coordinate = rounding_bound(step_coordinate_terms())
    energy = rounding_bound(sp.Add.make_args(sp.expand(square)))
    impact_range = omega * th_minus + sp.sqrt(sp.Max(square, 0))
    return coordinate / impact_range + energy / impact_range**2


@functools.cache
def step_resolution_margin() -> sp.Expr:
    """TOL - ε κ (`step_condition_number`): non-negative iff ε κ ≤ RESOLUTION_TOLERANCE."""
    return RESOLUTION_TOLERANCE - DOUBLE_EPSILON * step_condition_number()


def resolution_conditions(nonlinear_gait_bindings: tuple[tuple[str, str], ...]) -> tuple[Condition, ...]:
    """CLOSED_FORM_UNRESOLVED: ε κ ≤ RESOLUTION_TOLERANCE (`hyperbolic_condition_number`), for the
    linear gait and for the nonlinear closed form (whose torque phase is the linear one corrected,
    so its leading terms cancel alike; κ at its own θ̇⁻_eq), and for a step from any θ̇⁺
    (`step_condition_number`, checked after θ̇⁺ > 0 and before the conditions that read the state
    at T_set).

    Checked after F ≥ 0 and θ̇⁻_eq > 0, which are computed without this cancellation (κ needs
    θ̇⁻_eq), and before the conditions that read the coordinate. Listed after every other
    condition, so that the existing codes keep their values. Not an optimiser margin: its |·|
    terms are not smooth, and it bounds the arithmetic, not the gait. `nonlinear_gait_bindings`
    binds θ̇⁻_eq to the nonlinear closed form's gait (nonlinear.GAIT_BINDINGS, given by the caller:
    nonlinear.py builds on this module, not the other way round).
    """
    message = ("the closed form does not resolve this gait in double precision: "
               "its cancellation (condition number e^(omega T_set) x terms) exceeds 1e-8/eps")
    margin = resolution_margin()
    return (
        Condition("closed_form_unresolved", margin, ">=", "gait", message, "",
                  checked_before="no_reversal_torque_phase", margin=False),
        Condition("closed_form_unresolved", margin, ">=", "nonlinear_gait", message, "",
                  bindings=nonlinear_gait_bindings, checked_before="no_reversal_torque_phase", margin=False),
        # A step from any θ̇⁺ (step_map, pre_impact_velocity, step_multiplier): κ of that step.
        Condition("closed_form_unresolved", step_resolution_margin(), ">=", "step", message, "",
                  checked_before="step_no_reversal_torque_phase", margin=False),
    )


@functools.cache
def step_conditions() -> tuple[Condition, ...]:
    """The conditions on one step of the linearised walker from an arbitrary θ̇⁺ (scope "step",
    see derivations.step_map), and the one that bounds the basin from below at an unstable gait
    (scope "basin": no function's status checks it; it names that end of the basin)."""
    from walkers.rimless_wheel.derivation import step_map
    e = step_map.step_condition_expressions()
    return (
        Condition("forward_post_impact", e["forward"], ">", "step",
                  "post-impact velocity must be positive", ""),
        Condition("step_no_reversal_torque_phase", e["no_reversal"], ">", "step",
                  "walker falls back during the torque phase of this step: velocity at T_set <= 0", "35"),
        Condition("step_settling_time", e["settling"], ">", "step",
                  "impact before T_set: the stance leg reaches the impact posture during the torque phase", "16"),
        Condition("step_barrier_after_torque", e["barrier"], ">", "step",
                  "walker cannot pass the potential barrier after the torque phase of this step", "10"),
        Condition("below_unstable_gait", thd_plus - step_map.unstable_fixed_point(), ">", "basin",
                  "post-impact velocity below the unstable gait: the walker slows step by step until it falls", ""),
    )


@functools.cache
def passive_barrier_margin(model: str) -> sp.Expr:
    """Energy above the highest potential still ahead on passive flow, per unit M l².

    E = θ̇²/2 + P(θ)/(Ml²) is conserved when u = 0. Between θ and the impact posture θ⁻_eq > 0
    the potential (nonlinear cos θ, or its quadratic (5)) peaks at max(θ, 0), so the walker
    reaches θ⁻_eq without reversing iff this margin is positive.
    """
    potential = {"nonlinear": potential_nonlinear(), "linear": potential_linear()}[model]
    V = potential / (M * l**2)
    return sp.Rational(1, 2) * thd**2 + V - V.subs(theta, sp.Max(theta, 0))


@functools.cache
def deadbeat_quadratic() -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """Q̄ = 0 in (47): u0 sinh(ωT) = -cos α √F. Squared: (cos²α C2 - sinh²) u0² + cos²α C1 u0
    + cos²α C0 = 0. Returns its coefficients (a, b, c)."""
    C2, C1, C0 = F_coefficients()
    S = sp.sinh(omega * t_set)
    ca2 = sp.cos(alpha) ** 2
    return ca2 * C2 - S**2, ca2 * C1, ca2 * C0


@functools.cache
def deadbeat_u0() -> sp.Expr:
    """u0*(T_set): the root of the squared deadbeat condition that satisfies the unsquared one.

    Unsquared, u0 sinh(ωT) = -cos α √F ≤ 0 needs u0 ≤ 0 (T_set > 0). The leading coefficient a is
    negative (a = 4 sinh²(ωT/2) sin²α (cos²α - cosh²(ωT/2)(1 + cos²α)) after the stable rewrite) and
    c = cos²α C0 > 0, so the roots have opposite signs: the physical root is the negative one,
    (-b + √(b² - 4ac))/(2a). With b ≤ 0 on (12) the numerator adds two non-negative terms, so the
    form does not cancel.
    """
    a, b, c = (stable_form(k) for k in deadbeat_quadratic())
    a = sp.factor(a)
    return (-b + sp.sqrt(b**2 - 4 * a * c)) / (2 * a)


@functools.cache
def deadbeat_u0_in_abc() -> sp.Expr:
    """u0* with the quadratic's coefficients kept as symbols, for display."""
    a, b, c = sp.symbols("a b c")
    return (-b + sp.sqrt(b**2 - 4 * a * c)) / (2 * a)


@functools.cache
def steady_velocity_stable() -> sp.Expr:
    """(41) in a form without cancellation for either sign of u0.

    For u0 < 0 the numerator u0 cos α S + √F cancels; multiplying by its conjugate gives
    (F - u0² cos²α S²)/(√F - u0 cos α S), whose numerator is a sum of non-negative terms on (12).
    The branch picks the numerator and the denominator, so that one division serves both (generated
    code evaluates both branches of a Piecewise).
    """
    offset, denominator = (stable_form(k) for k in steady_velocity_printed_shape())
    F_stable = stable_form(F())
    conjugate_numerator = collect_per_point(F_stable - offset**2)
    forward = u0 >= 0
    return (sp.Piecewise((offset + sp.sqrt(F_stable), forward), (conjugate_numerator, True))
            / sp.Piecewise((denominator, forward), ((sp.sqrt(F_stable) - offset) * denominator, True)))
