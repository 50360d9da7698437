"""The whole step map of the linearised walker in closed form, its second-order term and its basin.

Once the torque ends the stance is passive and conservative: along (14) with u = 0 the quantity
θ̇² - ω²θ² is constant. So the pre-impact velocity follows from the state at T_set alone, with no
integration of the passive phase and no impact time. The torque phase is e^{A T_set}(x⁺ + η), as
in (35), but from an arbitrary post-impact velocity θ̇⁺ instead of the steady one.

Every identity the code generation relies on is proved here by substitution and polynomial
reduction in cosh/sinh(ωT_set) (`_vanishes`); a failed proof raises, so `make derive` stops.
"""
from __future__ import annotations

import functools
from collections.abc import Callable

import sympy as sp

from derivations.algebra import hyper_reduce
from walkers.rimless_wheel.derivation.algebra import stable_form
from walkers.rimless_wheel.derivation.analytic import F, energy_balance_quadratic, qbar, steady_velocity_printed_shape
from walkers.rimless_wheel.derivation.model import impact_posture, impact_velocity_ratio, stance_acceleration_linear
from walkers.rimless_wheel.derivation.passive import potential_linear
from walkers.rimless_wheel.derivation.stance import eta, qbar_eta_form, state_transition
from walkers.rimless_wheel.derivation.symbols import (M, alpha, d0, g, l, n_steps, omega, t, t_set, theta, thd, thd_minus,
                                 thd_plus, u, u0)


def _vanishes(expr: sp.Expr) -> bool:
    """True iff `expr` is identically zero as a function of the model (g = ω²l, sin²α = 1 - cos²α,
    cosh² - sinh² = 1): exact polynomial reduction, no simplify."""
    e = sp.expand(sp.together(expr).subs(g, omega**2 * l))
    e = sp.expand(e.subs(sp.sin(alpha) ** 2, 1 - sp.cos(alpha) ** 2))
    return hyper_reduce(e, omega * t_set) == 0


def _require(holds: bool, what: str) -> None:
    if not holds:
        raise RuntimeError(f"step-map derivation: {what} does not hold")


@functools.cache
def passive_energy_linear() -> sp.Expr:
    """The first integral of the passive linearised stance, θ̇² - ω²θ².

    Twice the energy per unit M l² less its value at rest, from the potential (5):
    θ̇²/2 + P(θ)/(M l²). Its time derivative along (14) with u = 0 is checked to vanish.
    """
    energy = 2 * (thd**2 / 2 + potential_linear() / (M * l**2))
    energy = sp.expand(energy.subs(g, omega**2 * l))
    energy = energy - energy.subs({theta: 0, thd: 0})
    rate = sp.diff(energy, theta) * thd + sp.diff(energy, thd) * stance_acceleration_linear().subs(u, 0)
    _require(sp.expand(rate) == 0, "conservation of θ̇² - ω²θ² on passive (14)")
    return energy


@functools.cache
def stance_energy(model: str) -> sp.Expr:
    """θ̇²/2 + P(θ)/(M l²): the stance energy per unit M l², conserved once the torque ends, with
    the nonlinear potential M g l cos θ or its quadratic (5). The hybrid simulator computes the
    pre-impact velocity from it, and bounds the nonlinear basin with it."""
    from walkers.rimless_wheel.derivation.passive import potential_nonlinear
    potential = {"nonlinear": potential_nonlinear(), "linear": potential_linear()}[model]
    return thd**2 / 2 + potential / (M * l**2)


@functools.cache
def steady_post_impact_velocity() -> sp.Expr:
    """θ̇⁺_eq = cos α θ̇⁻_eq: the fixed point of the step map (`fixed_point_identity`) [rad/s]."""
    return impact_velocity_ratio() * thd_minus


@functools.cache
def torque_end_state() -> sp.Matrix:
    """x(T_set) = e^{A T_set}(x⁺ + η) from the post-impact state x⁺ = [θ⁺, θ̇⁺] (θ̇⁺ = thd_plus).

    (35) with the steady velocity replaced by an arbitrary one; rows (θ(T_set), θ̇(T_set)).
    """
    th_plus, _ = impact_posture()
    x = state_transition().subs(t, t_set) * (sp.Matrix([th_plus, thd_plus]) + eta())
    return x.applyfunc(lambda e: hyper_reduce(e, omega * t_set))


@functools.cache
def virtual_start_state() -> sp.Matrix:
    """x' = x⁺ + η (19): the start of the virtual passive flow that passes through x(T_set)."""
    th_plus, _ = impact_posture()
    return sp.Matrix([th_plus, thd_plus]) + eta()


@functools.cache
def pre_impact_velocity_squared() -> sp.Expr:
    """(θ̇⁻_{i+1})², from θ̇² - ω²θ² conserved between T_set and the impact at θ = θ⁻.

    The conserved quantity is also invariant under e^{At} (the virtual passive flow), so it equals
    its value at x' = x⁺ + η: (θ̇⁺ + η2)² - ω²(θ⁺ + η1)² + ω²(θ⁻)². That shorter form is the one
    returned; its equality with the value at x(T_set) is proved here.
    """
    _, th_minus = impact_posture()
    energy = passive_energy_linear()
    at_torque_end = energy.subs({theta: torque_end_state()[0], thd: torque_end_state()[1]}, simultaneous=True)
    at_start = energy.subs({theta: virtual_start_state()[0], thd: virtual_start_state()[1]}, simultaneous=True)
    _require(_vanishes(at_torque_end - at_start), "invariance of θ̇² - ω²θ² under e^{A T_set}")
    # energy(θ⁻, θ̇⁻) = energy(x(T_set))  ⇒  (θ̇⁻)² = energy(x') + ω²(θ⁻)²
    v2 = sp.Symbol("v2", positive=True)
    balance = sp.expand(energy.subs({theta: th_minus, thd: sp.sqrt(v2)}) - at_start)
    slope = sp.diff(balance, v2)
    _require(v2 not in slope.free_symbols, "the energy balance affine in (θ̇⁻)²")
    square = -balance.subs(v2, 0) / slope
    return sp.expand(hyper_reduce(square, omega * t_set))


@functools.cache
def pre_impact_velocity() -> sp.Expr:
    """θ̇⁻_{i+1}(θ̇⁺_i): the positive root, the walker moving forward at impact [rad/s]."""
    return sp.sqrt(pre_impact_velocity_squared())


@functools.cache
def step_map() -> sp.Expr:
    """P(θ̇⁺_i) = θ̇⁺_{i+1} = cos α · θ̇⁻_{i+1}(θ̇⁺_i): the whole step map of the linearised walker."""
    return impact_velocity_ratio() * pre_impact_velocity()


@functools.cache
def step_multiplier() -> sp.Expr:
    """dθ̇⁻_{i+1}/dθ̇⁺_i of the step map at any θ̇⁺: (θ̇⁺ + η2)/θ̇⁻_{i+1}, the per-step Q̄."""
    d = sp.diff(pre_impact_velocity(), thd_plus)
    short = (thd_plus + eta()[1]) / pre_impact_velocity()
    _require(sp.simplify(d - short) == 0, "dθ̇⁻/dθ̇⁺ = (θ̇⁺ + η2)/θ̇⁻")
    return short


@functools.cache
def fixed_point_identity() -> sp.Expr:
    """k with (θ̇⁻(cos α θ̇⁻_eq))² - (θ̇⁻_eq)² = k (a θ̇⁻_eq² + b θ̇⁻_eq + c), (a, b, c) of (40).

    So the fixed points of the step map are exactly the roots of the energy balance (40), and the
    larger one is (41). Proved by polynomial reduction; k (= -2/(M l²) after cos²α - 1 = -sin²α)
    depends on the parameters only.
    """
    a, b, c = energy_balance_quadratic()
    residual = pre_impact_velocity_squared().subs(thd_plus, impact_velocity_ratio() * thd_minus) - thd_minus**2
    residual = sp.expand(residual)
    k = sp.cancel(sp.Poly(residual, thd_minus).coeff_monomial(thd_minus**2) / a)
    _require(thd_minus not in k.free_symbols and t_set not in k.free_symbols, "a constant ratio to (40)")
    _require(_vanishes(residual - k * (a * thd_minus**2 + b * thd_minus + c)), "fixed points = roots of (40)")
    # (41) is a root of (40): substitute it with √F kept as a symbol and reduce modulo (√F)² = F.
    offset, denominator = steady_velocity_printed_shape()
    root_F = sp.Symbol("root_F", positive=True)
    value = (offset + root_F) / denominator
    numer = sp.numer(sp.together(a * value**2 + b * value + c))
    rem = sp.rem(sp.Poly(sp.expand(numer), root_F), sp.Poly(root_F**2 - F(), root_F)).as_expr()
    _require(_vanishes(rem), "(41) solves (40)")
    return k


@functools.cache
def multiplier_at_fixed_point_proof() -> bool:
    """The step map's derivative at its fixed point is (47), symbolically.

    At θ̇⁺ = cos α θ̇⁻_eq, θ̇⁻_{i+1} = θ̇⁻_eq by `fixed_point_identity` (the positive root), so the
    derivative (θ̇⁺ + η2)/θ̇⁻_{i+1} becomes (cos α θ̇⁻_eq + η2)/θ̇⁻_eq, which is (34); with (41)
    for θ̇⁻_eq it is (47): that last step is checked with √F as a symbol, reduced modulo (√F)² = F.
    """
    fixed_point_identity()
    at_fixed = (thd_plus + eta()[1]).subs(thd_plus, impact_velocity_ratio() * thd_minus) / thd_minus
    _require(_vanishes(at_fixed - qbar_eta_form()), "step multiplier at the fixed point = (34)")
    root_F = sp.Symbol("root_F", positive=True)
    offset, denominator = steady_velocity_printed_shape()
    printed = qbar().subs(sp.sqrt(F()), root_F)
    _require(sp.sqrt(F()) not in printed.atoms(sp.Pow), "(47) written in √F")
    via_34 = at_fixed.subs(thd_minus, (offset + root_F) / denominator)
    numer = sp.numer(sp.together(printed - via_34))
    rem = sp.rem(sp.Poly(sp.expand(numer), root_F), sp.Poly(root_F**2 - F(), root_F)).as_expr()
    _require(_vanishes(rem), "step multiplier at the fixed point = (47)")
    return True


@functools.cache
def return_map_multiplier() -> sp.Expr:
    """λ = dθ̇⁺_{i+1}/dθ̇⁺_i, the multiplier of the return map P at its fixed point: R̄ Q̄.

    Q̄ is the stance phase's transition dθ̇⁻_{i+1}/dθ̇⁺_i; a step is that stance phase and then the
    impact, θ̇⁺ = R̄ θ̇⁻ with R̄ = cos α, which depends on no velocity. So dP/dθ̇⁺ = R̄ dθ̇⁻_{i+1}/dθ̇⁺,
    proved on the map itself, and at the fixed point dθ̇⁻_{i+1}/dθ̇⁺ is (34) = (47)
    (`multiplier_at_fixed_point_proof`). The eigenvalue that decides stability is λ, not Q̄: the
    passive wheel has Q̄ = cos α and λ = cos²α, as the paper's introduction says (Q̄R̄ = cos²α).
    Returned in the form of (34), R̄ times `qbar_eta_form`, with θ̇⁻ bound to the steady velocity.
    """
    multiplier_at_fixed_point_proof()
    ratio = impact_velocity_ratio()
    _require(thd_plus not in ratio.free_symbols and thd_minus not in ratio.free_symbols,
             "the impact ratio R̄ depends on no velocity")
    _require(sp.expand(sp.diff(step_map(), thd_plus) - ratio * sp.diff(pre_impact_velocity(), thd_plus)) == 0,
             "dP/dθ̇⁺ = R̄ dθ̇⁻_{i+1}/dθ̇⁺")
    lam = ratio * qbar_eta_form()
    passive = lam.subs(u0, 0)
    _require(_vanishes(sp.simplify(passive) - sp.cos(alpha) ** 2), "λ = cos²α for the passive wheel")
    return lam


@functools.cache
def second_order_coefficient() -> sp.Expr:
    """R of Δθ̇⁻_{i+1} = Q̄ Δθ̇⁺_i + R (Δθ̇⁺_i)² + …: half the second derivative of θ̇⁻_{i+1}(θ̇⁺) at
    the fixed point, in terms of θ̇⁻_eq (bound to (41))."""
    multiplier_at_fixed_point_proof()
    r = sp.diff(pre_impact_velocity(), thd_plus, 2) / 2
    # At the fixed point √(θ̇⁻²) = θ̇⁻_eq (fixed_point_identity): replace the root, then θ̇⁺.
    root = sp.Symbol("root_v", positive=True)
    r = r.subs(pre_impact_velocity_squared(), root**2).subs(root, thd_minus)
    r = sp.expand(r.subs(thd_plus, impact_velocity_ratio() * thd_minus))
    return r


@functools.cache
def second_order_coefficient_short() -> sp.Expr:
    """R = (1 - Q̄²)/(2 θ̇⁻_eq), with Q̄ of (34): (θ̇⁻)² is quadratic in θ̇⁺ with leading
    coefficient 1, so (θ̇⁻)'' = (1 - (θ̇⁻)'²)/θ̇⁻. Proved equal to `second_order_coefficient`."""
    short = (1 - qbar_eta_form()**2) / (2 * thd_minus)
    _require(_vanishes(sp.together(second_order_coefficient() - short)), "R = (1 - Q̄²)/(2 θ̇⁻_eq)")
    return short


@functools.cache
def paper_qbar_second_order() -> sp.Expr:
    """The second-order estimate of (51): the mean of Q̄_i (50) over the first N steps from Δθ̇⁺_0 = d0.

    Q̄_i = Δθ̇⁻_{i+1}/Δθ̇⁺_i = Q̄ + R Δθ̇⁺_i + O(Δ²), and to first order Δθ̇⁺_i solves
    Δθ̇⁺_{i+1} = cos α Q̄ Δθ̇⁺_i (rsolve), so the mean is Q̄ + R d0 Σ_{i<N} (cos α Q̄)^i / N
    (summation), with an error O(d0²). Q̄ and R as functions of θ̇⁻_eq.
    """
    i = sp.Symbol("i", integer=True, nonnegative=True)
    qb, R, lam = sp.symbols("Qbar R lambda", real=True)
    delta = sp.Function("Delta")
    error = sp.rsolve(delta(i + 1) - lam * delta(i), delta(i), {delta(0): d0})
    total = sp.summation(qb + R * error, (i, 0, n_steps - 1))
    # The general branch of the geometric sum (λ ≠ 1; |λ| < 1 at every stable gait).
    total = total.replace(lambda e: isinstance(e, sp.Piecewise), lambda e: e.args[-1][0])
    mean = sp.collect(sp.expand(total / n_steps), [qb, R])
    return mean.subs({qb: qbar_eta_form(), R: second_order_coefficient_short(),
                      lam: impact_velocity_ratio() * qbar_eta_form()})


@functools.cache
def paper_qbar_second_order_in_symbols() -> sp.Expr:
    """The estimate with Q̄, R and λ = cos α Q̄ kept as symbols, for display."""
    qb, R, lam = sp.symbols(r"\bar{Q} R \lambda", real=True)
    return qb + R * d0 * (1 - lam**n_steps) / (n_steps * (1 - lam))


# ---- the per-step validity conditions and the basin ---------------------------------------------

@functools.cache
def step_condition_expressions() -> dict[str, sp.Expr]:
    """Each condition on a step from θ̇⁺ (positive iff it holds), in the order a step fails.

    forward: θ̇⁺ > 0. no reversal: in (14) θ̇ = a cosh + b sinh vanishes at most once, so with
    θ̇⁺ > 0 the torque phase has no reversal iff θ̇(T_set) > 0. settling: θ is increasing, so the
    impact posture θ⁻ is not reached before T_set iff θ(T_set) < θ⁻. barrier: after T_set the
    walker passes θ = 0 iff ωθ(T_set) + θ̇(T_set) > 0 (the hyperbolic coordinate; with θ̇ > 0 this is
    θ̇² - ω²θ² > 0 when θ < 0, and automatic when θ ≥ 0). Each is increasing in θ̇⁺, so the steps
    that complete form an interval of θ̇⁺.
    """
    _, th_minus = impact_posture()
    theta_T, thd_T = torque_end_state()
    out = {
        "forward": thd_plus,
        "no_reversal": thd_T,
        "settling": th_minus - theta_T,
        "barrier": sp.expand(omega * theta_T + thd_T),
    }
    for name, e in out.items():
        slope = hyper_reduce(sp.diff(e, thd_plus), omega * t_set)
        _require(thd_plus not in slope.free_symbols, f"condition {name} affine in θ̇⁺")
    return out


@functools.cache
def step_condition_roots() -> dict[str, sp.Expr]:
    """The θ̇⁺ at which each step condition's expression vanishes (each is affine in θ̇⁺)."""
    out = {}
    for name, e in step_condition_expressions().items():
        slope = hyper_reduce(sp.diff(e, thd_plus), omega * t_set)
        offset = hyper_reduce(e.subs(thd_plus, 0), omega * t_set)
        out[name] = -offset / slope
    return out


@functools.cache
def unstable_fixed_point() -> sp.Expr:
    """cos α θ̇₂, with θ̇₂ the smaller root of (40): the other fixed point of the step map
    (`fixed_point_identity`). Vieta, θ̇₂ θ̇⁻_eq = c/a, gives it without cancellation."""
    a, b, c = energy_balance_quadratic()
    A, B, C, x = sp.symbols("A B C x", nonzero=True)
    larger, smaller = (-B + sp.sqrt(B**2 - 4 * A * C)) / (2 * A), (-B - sp.sqrt(B**2 - 4 * A * C)) / (2 * A)
    _require(all(sp.expand(A * r**2 + B * r + C) == 0 for r in (larger, smaller)), "the two roots of (40)")
    _require(sp.simplify(larger * smaller - C / A) == 0, "Vieta: their product is c/a")
    return impact_velocity_ratio() * (C / (A * x)).subs({A: a, C: c, x: thd_minus})


@functools.cache
def basin_lower_candidates() -> tuple[tuple[str, sp.Expr], ...]:
    """The post-impact velocities that can bound the basin from below, with the condition each one
    marks: a step condition fails below its root, and below the unstable fixed point the walker
    slows step by step until one fails. The basin's lower end is the largest of them."""
    roots = step_condition_roots()
    return (("forward_post_impact", roots["forward"]),
            ("step_no_reversal_torque_phase", roots["no_reversal"]),
            ("step_barrier_after_torque", roots["barrier"]),
            ("below_unstable_gait", unstable_fixed_point()))


@functools.cache
def basin_upper() -> sp.Expr:
    """The basin's upper end: above it the impact comes before T_set (settling-time condition).

    P(θ̇⁺) < θ̇⁺ above the stable fixed point (θ̇⁻(θ̇⁺)² is a quadratic with leading coefficient 1, so
    P is increasing there with slope below cos α < 1 for large θ̇⁺ and crosses the identity once
    above θ̇⁺*), so every θ̇⁺ below this end but above θ̇⁺* steps down towards the gait."""
    return step_condition_roots()["settling"]


def _basin(candidates: tuple[tuple[str, sp.Expr], ...], high: sp.Expr,
           condition_code: Callable[[str], int]) -> tuple[sp.Expr, ...]:
    values = [v for _, v in candidates]
    low = sp.Max(*values, evaluate=False)
    # The code of the first candidate that is not below any other (one flat Piecewise: nesting
    # them makes SymPy fold and simplify the conditions).
    pieces = []
    for k, (name, value) in enumerate(candidates[:-1]):
        others = [v for j, v in enumerate(values) if j != k]
        pieces.append((condition_code(name), sp.GreaterThan(value, sp.Max(*others, evaluate=False), evaluate=False)))
    code = sp.Piecewise(*pieces, (condition_code(candidates[-1][0]), True), evaluate=False)
    return low, high, code, sp.Integer(condition_code("step_settling_time"))


@functools.cache
def basin(condition_code: Callable[[str], int]) -> tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr]:
    """(low, high, code of the condition at low, code at high): the basin of attraction of the
    linearised gait, the interval of θ̇⁺ from which the walk converges to it.

    low is the largest lower candidate (`basin_lower_candidates`); its code is that of the first
    candidate at least as large as every other. high is `basin_upper`. θ̇⁻_eq is bound to (41).
    The codes are those of the validity conditions (`condition_code`, from derivations.beyond,
    which numbers them: passed in, so that this module does not import the one importing it).
    """
    return _basin(basin_lower_candidates(), basin_upper(), condition_code)


@functools.cache
def basin_numeric(condition_code: Callable[[str], int]) -> tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr]:
    """`basin` with every candidate in the stable form of the generated code."""
    return _basin(tuple((n, stable_form(v)) for n, v in basin_lower_candidates()), stable_form(basin_upper()),
                  condition_code)


@functools.cache
def basin_display() -> tuple[sp.Expr, sp.Expr]:
    """The basin's ends with the candidates as named symbols, for the report."""
    names = [sp.Symbol(r"\dot\theta^+_{\mathrm{" + k + "}}") for k in ("rev", "bar", "unst")]
    return sp.Max(0, *names), sp.Symbol(r"\dot\theta^+_{\mathrm{settle}}")


# ---- display forms for the report -------------------------------------------------------------

_ETA1, _ETA2 = sp.symbols(r"\eta_1 \eta_2", real=True)
_TH_PLUS, _TH_MINUS = sp.symbols(r"\theta^+ \theta^-", real=True)


def display_substitutions() -> dict[sp.Symbol, sp.Expr]:
    """What the named parts of the display forms stand for: η (17) and the impact posture."""
    th_plus, th_minus = impact_posture()
    return {_ETA1: eta()[0], _ETA2: eta()[1], _TH_PLUS: th_plus, _TH_MINUS: th_minus}


@functools.cache
def step_map_display() -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """(θ̇⁻_{i+1}, P, dθ̇⁻_{i+1}/dθ̇⁺_i) with η1, η2, θ⁺, θ⁻ as named symbols, for the report."""
    pre = sp.sqrt((thd_plus + _ETA2) ** 2 - omega**2 * (_TH_PLUS + _ETA1) ** 2 + omega**2 * _TH_MINUS**2)
    return pre, impact_velocity_ratio() * pre, (thd_plus + _ETA2) / pre
