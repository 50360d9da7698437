"""Beyond the paper: a closed-form step map of the nonlinear walker (13), its fixed point and Q̄.

The stance phase of (13) splits at T_set:

* the passive phase (u = 0) is exact by its energy integral: θ̇²/2 + ω² cos θ is conserved, so the
  pre-impact velocity follows from the state when the torque ends, without the impact time;
* the torque phase is a perturbation of the linear solution (35). With a bookkeeping parameter ε,
  sin θ is replaced by sin_ε θ := sin(√ε θ)/√ε = θ - ε θ³/3! + ε² θ⁵/5! - …, which is the
  linearised model (14) at ε = 0 and the nonlinear model (13) at ε = 1. The flow is expanded in
  powers of ε, θ = θ₀ + ε θ₁ + ε² θ₂ + …, and truncated after ORDER terms: θ₀ is the linear
  solution, and each θ_j solves θ_j'' - ω² θ_j = ω² [ε^j] (sin_ε θ - θ) with zero initial state.
  The term of order ε^j has total degree 2j + 1 in the stance angle, so truncation after order K
  leaves an error of relative size about (θ²/6)^(K+1) with |θ| ≲ 0.5 rad on a stance phase.

The forcing of every order is a sum of terms t^m e^{kωt} (θ₀ = C + A e^{ωt} + B e^{-ωt}), so each
θ_j is an exponential polynomial too, found by undetermined coefficients (resonant k = ±1 terms
raise the power of t). No integral is taken by SymPy's general integrator, which keeps
`make derive` fast.
"""
from __future__ import annotations

import functools

import sympy as sp

from walkers.rimless_wheel.derivation.analytic import torque_phase_state
from walkers.rimless_wheel.derivation.beyond import Condition, passive_barrier_margin
from walkers.rimless_wheel.derivation.model import impact_posture, impact_velocity_ratio
from walkers.rimless_wheel.derivation.passive import potential_nonlinear
from walkers.rimless_wheel.derivation.symbols import (M, l, lin_cosh, lin_offset, omega, t, t_set, theta, thd, thd_minus,
                                 thd_torque_end, theta_torque_end)

# Orders of ε kept after the linear solution. The first neglected order is smaller by about
# θ²/6 ≲ 0.015 than the last kept one: measured against the CVODES Floquet multiplier at the
# paper's parameters, order 1 leaves 7e-8 at T_set = 0.1 s and 4e-6 at 0.3 s, order 2 leaves
# 3e-9 and 1e-7 (README), order 3 adds four times the code for errors below the integrator's.
ORDER = 2

# The perturbation works on the amplitudes of the linear solution θ₀(t) = C + A e^{ωt} + B e^{-ωt}
# (private symbols); the results are then written as polynomials in θ̇⁻ (A and B are affine in it)
# whose coefficients use the θ̇⁻-free amplitudes lin_cosh = A + B = θ⁺ - C and lin_offset = C as
# symbols, bound to their results in derived.json. As polynomials in θ̇⁻ the coefficients do not
# depend on the unknown, so the generated Newton iteration computes them once per point.
AMP_A, AMP_B, AMP_C = sp.symbols("amp_grow amp_decay amp_offset", real=True)

# An exponential polynomial Σ c · t^m e^{kωt} as {(k, m): c}.
ExpPoly = dict


def _clean(p: ExpPoly) -> ExpPoly:
    out = {}
    for key in sorted(p):
        c = sp.expand(p[key])
        if c != 0:
            out[key] = c
    return out


def _add(*ps: ExpPoly) -> ExpPoly:
    out: ExpPoly = {}
    for p in ps:
        for key, c in p.items():
            out[key] = out.get(key, 0) + c
    return _clean(out)


def _scale(p: ExpPoly, c: sp.Expr) -> ExpPoly:
    return _clean({key: c * v for key, v in p.items()})


def _mul(p: ExpPoly, q: ExpPoly) -> ExpPoly:
    out: ExpPoly = {}
    for (k1, m1), c1 in sorted(p.items()):
        for (k2, m2), c2 in sorted(q.items()):
            key = (k1 + k2, m1 + m2)
            out[key] = out.get(key, 0) + c1 * c2
    return _clean(out)


def _derivative(p: ExpPoly) -> ExpPoly:
    """d/dt of t^m e^{kωt} is m t^{m-1} e^{kωt} + kω t^m e^{kωt}."""
    out: ExpPoly = {}
    for (k, m), c in p.items():
        if m:
            out[(k, m - 1)] = out.get((k, m - 1), 0) + m * c
        if k:
            out[(k, m)] = out.get((k, m), 0) + k * omega * c
    return _clean(out)


def _evaluate(p: ExpPoly, time: sp.Expr) -> sp.Expr:
    return sp.Add(*(c * time**m * sp.exp(k * omega * time) for (k, m), c in sorted(p.items())))


def _polynomial_solve(m: int, lower: sp.Expr, first: sp.Expr, second: sp.Expr) -> dict[int, sp.Expr]:
    """The polynomial p(t) = Σ p_i t^i of degree m with second·p'' + first·p' + lower·p = t^m.

    lower ≠ 0; solved from the top degree down (p' and p'' only involve higher coefficients).
    """
    p: dict[int, sp.Expr] = {}
    for i in range(m, -1, -1):
        rhs = sp.Integer(1 if i == m else 0)
        rhs -= first * (i + 1) * p.get(i + 1, 0) + second * (i + 2) * (i + 1) * p.get(i + 2, 0)
        p[i] = sp.expand(rhs / lower)
    return p


def _particular(k: int, m: int) -> ExpPoly:
    """A particular solution of y'' - ω² y = t^m e^{kωt}, as e^{kωt} p(t).

    y'' - ω² y = e^{kωt} (p'' + 2kω p' + (k² - 1) ω² p). Off resonance (k² ≠ 1) p has degree m;
    at k = ±1 the p-term vanishes and q = p' solves q' + 2kω q = t^m, p = ∫ q.
    """
    if k * k != 1:
        p = _polynomial_solve(m, (k * k - 1) * omega**2, 2 * k * omega, sp.Integer(1))
        return _clean({(k, i): c for i, c in p.items()})
    q = _polynomial_solve(m, 2 * k * omega, sp.Integer(1), sp.Integer(0))
    return _clean({(k, i + 1): c / (i + 1) for i, c in q.items()})


def _solve_zero_state(forcing: ExpPoly) -> ExpPoly:
    """y'' - ω² y = forcing with y(0) = y'(0) = 0: particular part plus c₊ e^{ωt} + c₋ e^{-ωt}."""
    y = _add(*(_scale(_particular(k, m), c) for (k, m), c in sorted(forcing.items())))
    y0 = sp.expand(_evaluate(y, sp.Integer(0)))
    dy0 = sp.expand(_evaluate(_derivative(y), sp.Integer(0)))
    # c₊ + c₋ = -y(0), ω (c₊ - c₋) = -y'(0)
    c_plus = sp.expand(-(y0 + dy0 / omega) / 2)
    c_minus = sp.expand(-(y0 - dy0 / omega) / 2)
    return _add(y, {(1, 0): c_plus, (-1, 0): c_minus})


def _series_power(series: list[ExpPoly], n: int, order: int) -> list[ExpPoly]:
    """(Σ_j ε^j θ_j)^n truncated after ε^order, from the coefficients known so far."""
    result: list[ExpPoly] = [{(0, 0): sp.Integer(1)}] + [{} for _ in range(order)]
    for _ in range(n):
        nxt: list[ExpPoly] = [{} for _ in range(order + 1)]
        for i, a in enumerate(result):
            for j, b in enumerate(series):
                if i + j <= order and a and b:
                    nxt[i + j] = _add(nxt[i + j], _mul(a, b))
        result = nxt
    return result


@functools.cache
def linear_torque_phase_amplitudes() -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """(A, B, C) of the linear torque-phase solution (35), θ₀(t) = C + A e^{ωt} + B e^{-ωt}.

    Read off the derived x*(t) of the steady gait (analytic.torque_phase_state at T_set = t),
    written in exponentials; the reconstruction is checked to be that solution.
    """
    theta_linear = torque_phase_state()[0].subs(t_set, t)
    z = sp.Symbol("z_exp", positive=True)  # z = e^{ωt}
    x = omega * t
    in_z = sp.expand(theta_linear.xreplace({sp.cosh(x): (z + 1 / z) / 2, sp.sinh(x): (z - 1 / z) / 2}))
    poly = sp.Poly(sp.expand(in_z * z), z)
    if poly.degree() != 2 or t in sp.Tuple(*poly.all_coeffs()).free_symbols:
        raise RuntimeError(f"(35) is not C + A e^(wt) + B e^(-wt): {theta_linear}")
    A, C, B = (sp.factor_terms(sp.expand(poly.coeff_monomial(z**k))) for k in (2, 1, 0))
    rebuilt = (C + A * z + B / z).xreplace({z: sp.exp(x)})
    if sp.expand((rebuilt - theta_linear).rewrite(sp.exp)) != 0:
        raise RuntimeError("the amplitudes do not rebuild (35)")
    return A, B, C


@functools.cache
def torque_phase_series(order: int = ORDER, nonlinearity: sp.Expr | None = None) -> tuple[ExpPoly, ...]:
    """θ₀, θ₁, …, θ_order of the ε-expansion of the torque phase, in the amplitudes A, B, C.

    The stance acceleration is that of the model with sin θ replaced by sin_ε θ: from (13) its
    restoring term is ω² sin θ, so the nonlinear remainder is ω² (sin_ε θ - θ) (its Taylor
    coefficients come from `nonlinearity`, default sin θ as read off (13) at u = 0).
    """
    if nonlinearity is None:
        from walkers.rimless_wheel.derivation.model import stance_acceleration_nonlinear
        from walkers.rimless_wheel.derivation.symbols import u
        nonlinearity = sp.expand(stance_acceleration_nonlinear().subs(u, 0) / omega**2)
    # sin θ = Σ_n a_n θ^(2n+1); the term θ^(2n+1) carries ε^n in sin_ε.
    taylor = sp.Poly(sp.series(nonlinearity, theta, 0, 2 * order + 2).removeO(), theta)
    if sp.expand(taylor.as_expr().subs(theta, 0)) != 0 or taylor.coeff_monomial(theta) != 1:
        raise RuntimeError(f"restoring term is not theta + O(theta^3): {nonlinearity}")
    theta0: ExpPoly = _clean({(0, 0): AMP_C, (1, 0): AMP_A, (-1, 0): AMP_B})
    series: list[ExpPoly] = [theta0]
    for j in range(1, order + 1):
        forcing: ExpPoly = {}
        for n in range(1, j + 1):
            a_n = taylor.coeff_monomial(theta ** (2 * n + 1))
            if a_n == 0:
                continue
            # [ε^j] ε^n a_n θ^(2n+1) = a_n [ε^(j-n)] θ^(2n+1), which only needs θ_0 … θ_(j-n).
            power = _series_power(series, 2 * n + 1, j - n)
            forcing = _add(forcing, _scale(power[j - n], a_n * omega**2))
        series.append(_solve_zero_state(forcing))
    return tuple(series)


@functools.cache
def linear_amplitude_results() -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """(A + B, C, (A - B)/θ̇⁻) of (35): the two θ̇⁻-free amplitudes and the slope of A - B = θ̇⁺/ω."""
    A, B, C = linear_torque_phase_amplitudes()
    slope = sp.simplify(sp.diff(A - B, thd_minus))
    even = sp.factor_terms(sp.expand(A + B))
    if thd_minus in (slope.free_symbols | even.free_symbols | C.free_symbols) or \
            sp.expand(A - B - slope * thd_minus) != 0:
        raise RuntimeError("(35): A + B and C should be free of the velocity, A - B proportional to it")
    return even, C, slope


def _as_velocity_polynomial(expr: sp.Expr) -> sp.Poly:
    """An expression in (A, B, C) as a polynomial in θ̇⁻ over (lin_cosh, lin_offset, parameters)."""
    _, _, slope = linear_amplitude_results()
    amplitudes = {AMP_A: (lin_cosh + slope * thd_minus) / 2, AMP_B: (lin_cosh - slope * thd_minus) / 2,
                  AMP_C: lin_offset}
    return sp.Poly(sp.expand(expr.xreplace(amplitudes)), thd_minus)


def _gather_time(coefficient: sp.Expr) -> sp.Expr:
    """Σ over the distinct T_set-dependent factors t^m e^{kωt} of (their coefficients' sum) · factor.

    What sp.collect does on these sums, without its general machinery (a single pass)."""
    groups: dict[sp.Expr, list[sp.Expr]] = {}
    for term in sp.Add.make_args(coefficient):
        factors = sp.Mul.make_args(term)
        key = sp.Mul(*(f for f in factors if t_set in f.free_symbols))
        groups.setdefault(key, []).append(sp.Mul(*(f for f in factors if t_set not in f.free_symbols)))
    return sp.Add(*(key * sp.Add(*rest) for key, rest in groups.items()))


@functools.cache
def _end_state_polynomials(order: int) -> tuple[tuple[tuple[int, sp.Expr], ...], ...]:
    """For θ(T_set) and θ̇(T_set): the (power of θ̇⁻, gathered coefficient) pairs."""
    total = _add(*torque_phase_series(order))
    out = []
    for p in (total, _derivative(total)):
        poly = _as_velocity_polynomial(_evaluate(p, t_set))
        out.append(tuple((n, _gather_time(c)) for (n,), c in zip(poly.monoms(), poly.coeffs())))
    return tuple(out)


@functools.cache
def torque_phase_end_series(order: int = ORDER) -> tuple[sp.Expr, sp.Expr]:
    """(θ, θ̇) at T_set of the steady gait's torque phase (θ̇⁺ = cos α θ̇⁻), to order ε^order.

    Σ_j θ_j(T_set) and its time derivative, as polynomials in θ̇⁻ of degree 2·order + 1. At
    order = 0 this is the linear x*(T_set) of (35).
    """
    return tuple(sp.Add(*(c * thd_minus**n for n, c in terms)) for terms in _end_state_polynomials(order))


@functools.cache
def torque_phase_end_sensitivity(order: int = ORDER) -> tuple[sp.Expr, sp.Expr]:
    """(∂θ/∂θ̇⁻, ∂θ̇/∂θ̇⁻) at T_set along the steady gait's family θ̇⁺ = cos α θ̇⁻: the polynomials'
    derivatives, with the same coefficient expressions (so generated code shares them)."""
    return tuple(sp.Add(*(n * c * thd_minus ** (n - 1) for n, c in terms if n))
                 for terms in _end_state_polynomials(order))


def _specific_potential() -> sp.Expr:
    """P(θ)/(M l²) of Section II, the potential per unit inertia."""
    return potential_nonlinear() / (M * l**2)


@functools.cache
def pre_impact_energy_nonlinear() -> sp.Expr:
    """θ̇⁻² after the passive phase, from the energy integral of (13) with u = 0.

    E = θ̇²/2 + P(θ)/(M l²) is conserved when u = 0, so from the torque-phase end state
    (theta_torque_end, thd_torque_end): θ̇⁻² = θ̇(T_set)² + 2 (P(θ(T_set)) - P(θ⁻))/(M l²).
    Exact: no integration of the passive phase and no impact time.
    """
    _, th_minus = impact_posture()
    V = _specific_potential()
    return thd_torque_end**2 + 2 * (V.subs(theta, theta_torque_end) - V.subs(theta, th_minus))


@functools.cache
def steady_velocity_residual_nonlinear() -> sp.Expr:
    """R(θ̇⁻) = θ̇⁻²_{i+1} - θ̇⁻²_i of the step map with θ̇⁺_i = cos α θ̇⁻_i: zero at the steady gait.

    The energy form avoids a square root; its positive root near (41) is the nonlinear θ̇⁻_eq.
    In the linearised model (order 0 with the quadratic potential (5)) R is the quadratic (40).
    """
    return pre_impact_energy_nonlinear() - thd_minus**2


@functools.cache
def qbar_nonlinear(order: int = ORDER) -> sp.Expr:
    """Q̄ = dθ̇⁻_{i+1}/dθ̇⁺_i of the closed-form step map at its fixed point.

    θ̇⁻_{i+1} = √E(θ̇⁺_i) with θ̇⁺_i = cos α θ̇⁻_i, so dθ̇⁻_{i+1}/dθ̇⁺_i = (dE/dθ̇⁻_i)/(2 cos α θ̇⁻_{i+1}),
    and θ̇⁻_{i+1} = θ̇⁻_i at the fixed point. dE/dθ̇⁻ by the chain rule through the torque-phase end
    state; the impact-time correction is in the energy integral already.
    """
    energy = pre_impact_energy_nonlinear()
    d_angle, d_velocity = torque_phase_end_sensitivity(order)
    d_energy = sp.diff(energy, theta_torque_end) * d_angle + sp.diff(energy, thd_torque_end) * d_velocity
    return d_energy / (2 * impact_velocity_ratio() * thd_minus)


@functools.cache
def torque_end_barrier_margin_nonlinear() -> sp.Expr:
    """The nonlinear passive barrier margin at the torque-phase end state (positive: θ = 0 passed)."""
    return passive_barrier_margin("nonlinear").xreplace({theta: theta_torque_end, thd: thd_torque_end})


# Newton's residual after the generated iterations, relative to θ̇⁻² + g/l (the size of the terms
# of R): rounding leaves about 1e-15; an unconverged iteration leaves far more. A point whose
# iteration has not converged to this level is reported, never returned.
NEWTON_TOLERANCE = sp.Rational(1, 10**10)

# The bindings of every quantity evaluated at the nonlinear steady gait, in dependency order: the
# root first, then the end state, whose amplitudes take that root.
GAIT_BINDINGS = (("thd_minus", "steady_velocity_nonlinear"),
                 ("theta_torque_end", "theta_star_tset_nonlinear"),
                 ("thd_torque_end", "thd_star_tset_nonlinear"))
AMPLITUDE_BINDINGS = (("lin_cosh", "linear_amplitude_cosh"), ("lin_offset", "linear_amplitude_offset"))


# Passive-phase angles at which the flight check samples the normal reaction, as
# rimless.hybrid.PASSIVE_SAMPLES does along θ (the velocity there is exact, from the energy integral).
FLIGHT_SAMPLES = 16


@functools.cache
def normal_reaction_samples() -> tuple[sp.Expr, ...]:
    """The slope-normal reaction N (model.normal_reaction) at sampled stance states of the gait.

    The torque phase at its two ends, (θ⁺, cos α θ̇⁻, u0) and (θ(T_set), θ̇(T_set), u0); the
    passive phase at FLIGHT_SAMPLES angles evenly spaced from θ(T_set) to θ⁻, each with
    θ̇² = θ̇⁻² + 2 (P(θ⁻) - P(θ))/(M l²) from the energy integral.
    """
    from walkers.rimless_wheel.derivation.model import normal_reaction
    from walkers.rimless_wheel.derivation.symbols import u, u0
    th_plus, th_minus = impact_posture()
    N = normal_reaction()
    V = _specific_potential()
    samples = [N.xreplace({theta: th_plus, thd: impact_velocity_ratio() * thd_minus, u: u0}),
               N.xreplace({theta: theta_torque_end, thd: thd_torque_end, u: u0})]
    for k in range(1, FLIGHT_SAMPLES + 1):
        angle = theta_torque_end + sp.Rational(k, FLIGHT_SAMPLES) * (th_minus - theta_torque_end)
        speed_squared = thd_minus**2 + 2 * (V.subs(theta, th_minus) - V.subs(theta, angle))
        samples.append(N.subs(u, 0).xreplace({theta: angle}).subs(thd**2, speed_squared))
    if any(thd in e.free_symbols for e in samples):
        raise RuntimeError("the normal reaction should depend on the velocity through its square")
    return tuple(samples)


@functools.cache
def validity_conditions_nonlinear() -> tuple[Condition, ...]:
    """The conditions under which the nonlinear closed form describes a real gait, in the order a
    step fails; names (and so status codes) are those of `beyond.validity_conditions` where the
    meaning is the same.

    Newton found the root of R; the gait walks forward; no reversal in the torque phase (with
    |θ| < π/2 and a constant torque, once θ̇ = 0 the walker accelerates backwards, so θ̇(T_set) > 0
    suffices); the impact comes after T_set (θ rises monotonically, so θ(T_set) < θ⁻); the barrier
    at θ = 0 of the nonlinear potential is passed after the torque phase (energy margin > 0); the
    stance leg stays on the ground (normal reaction ≥ 0 at the states `normal_reaction_samples`,
    the name and samples of rimless.hybrid's flight check).
    """
    _, th_minus = impact_posture()
    scale = thd_minus**2 + omega**2
    bindings = GAIT_BINDINGS
    return (
        Condition("no_fixed_point", NEWTON_TOLERANCE * scale - sp.Abs(steady_velocity_residual_nonlinear()),
                  ">=", "nonlinear_gait",
                  "no steady gait of the step map: Newton from the linear gait (41) did not converge", "",
                  bindings=bindings),
        Condition("forward_velocity", thd_minus, ">", "nonlinear_gait",
                  "steady pre-impact velocity must be positive", "41", bindings=bindings[:1]),
        Condition("no_reversal_torque_phase", thd_torque_end, ">", "nonlinear_gait",
                  "walker falls back during the torque phase: velocity at T_set <= 0", "35",
                  bindings=bindings),
        Condition("settling_time", th_minus - theta_torque_end, ">", "nonlinear_gait",
                  "settling-time condition T* > T_set violated", "16", bindings=bindings),
        Condition("barrier_after_torque", torque_end_barrier_margin_nonlinear(), ">", "nonlinear_gait",
                  "walker cannot pass the potential barrier after the torque phase", "10",
                  bindings=bindings),
        Condition("flight", sp.Min(*normal_reaction_samples(), evaluate=False), ">=", "nonlinear_gait",
                  "the stance leg would leave the ground: normal reaction < 0 at a sampled stance state", "",
                  bindings=bindings),
    )


@functools.cache
def display_forms() -> dict[str, sp.Expr]:
    """Short equal forms for the report: the series as a sum of its orders, Q̄ by the chain rule."""
    j = sp.Symbol("j", integer=True, nonnegative=True)
    term = sp.Function(r"\theta_{j}")
    angle = sp.Sum(term(t_set), (j, 0, ORDER))
    velocity = sp.Sum(sp.Derivative(term(t), t).subs(t, t_set), (j, 0, ORDER))
    end_angle = sp.Function(r"\theta_{T}")(thd_minus)
    end_velocity = sp.Function(r"\dot\theta_{T}")(thd_minus)
    energy = pre_impact_energy_nonlinear().xreplace({theta_torque_end: end_angle, thd_torque_end: end_velocity})
    qbar = sp.diff(energy, thd_minus) / (2 * impact_velocity_ratio() * thd_minus)
    return {"angle": angle, "velocity": velocity, "qbar": qbar}
