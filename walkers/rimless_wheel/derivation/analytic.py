"""Section IV: the analytic solution Q̄(u0, T_set), Eqs. (35)-(49)."""
from __future__ import annotations

import functools

import sympy as sp

from derivations.algebra import hyper_reduce
from walkers.rimless_wheel.derivation.algebra import on_alpha_domain
from walkers.rimless_wheel.derivation.model import impact_posture
from walkers.rimless_wheel.derivation.passive import energy_loss_coefficient, restored_energy_linear
from walkers.rimless_wheel.derivation.stance import eta, qbar_eta_form, state_transition, steady_post_impact_state
from walkers.rimless_wheel.derivation.symbols import M, alpha, g, l, omega, phi, t, t_set, thd_minus, u0

# ω² l = g: the paper writes M g l where the derivation produces M l² ω².
TO_G = {omega: sp.sqrt(g / l)}


@functools.cache
def torque_phase_state() -> sp.Matrix:
    """Eq. (35) at t = T_set: x*(T_set) = e^{A T_set} x⁺_eq + ∫_0^{T_set} e^{A(T_set - s)} B u0 ds.

    The integral is e^{A T_set} η (e^{A(T-s)} = e^{AT} e^{-As}), so x*(T_set) = e^{A T_set}(x⁺_eq + η).
    The first row is θ*(T_set) (36); the second, θ̇*(T_set), is used by the validity checks.
    """
    x = state_transition().subs(t, t_set) * (steady_post_impact_state() + eta())
    return x.applyfunc(lambda e: hyper_reduce(e, omega * t_set))


@functools.cache
def restored_energy_steady() -> sp.Expr:
    """Eq. (39): ΔE* = ∫_0^{T_set} θ̇* u0 ds + M g l α φ.

    ∫_0^{T_set} θ̇* ds = θ*(T_set) - θ⁺_eq; that d θ*(T)/dT is the velocity row of (35) is checked
    here, so the step rests on the derived trajectory rather than on the paper's word.
    """
    th_plus, _ = impact_posture()
    theta_T, thd_T = torque_phase_state()
    if hyper_reduce(sp.diff(theta_T, t_set) - thd_T, omega * t_set) != 0:
        raise RuntimeError("(35): the velocity row is not the derivative of the angle row")
    return (theta_T - th_plus) * u0 + restored_energy_linear()


@functools.cache
def energy_balance_quadratic() -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """Eq. (40), ½Ml²(θ̇⁻)² = ΔE*/(1 - ε), as a θ̇⁻² + b θ̇⁻ + c = 0. Returns (a, b, c)."""
    balance = sp.Rational(1, 2) * M * l**2 * thd_minus**2 - restored_energy_steady() / (1 - energy_loss_coefficient())
    balance = sp.expand(balance * (1 - energy_loss_coefficient()))
    poly = sp.Poly(balance, thd_minus)
    if poly.degree() != 2:
        raise RuntimeError("(40) should be quadratic in the pre-impact velocity")
    a, b, c = (sp.simplify(k) for k in poly.all_coeffs())
    return a, b, c


@functools.cache
def F() -> sp.Expr:
    """Eq. (42): F = ω²(b² - 4ac), the discriminant of (40) scaled so that (41) has the printed shape.

    (41) is (-b + √(b² - 4ac))/(2a); multiplying through by ω puts it over 2aω = M ω l² sin²α.
    """
    a, b, c = energy_balance_quadratic()
    return sp.expand(omega**2 * (b**2 - 4 * a * c))


@functools.cache
def F_coefficients() -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """(C2, C1, C0) of F as a quadratic in u0, Eq. (42)."""
    poly = sp.Poly(F(), u0)
    C2, C1, C0 = (sp.factor(sp.simplify(poly.coeff_monomial(u0**k))) for k in (2, 1, 0))
    return C2, C1, C0


@functools.cache
def steady_velocity() -> sp.Expr:
    """Eq. (41): θ̇⁻_eq, the positive root of (40).

    a > 0, so (-b + √Δ)/(2a) is the larger root. At u0 = 0, c < 0 and the roots have opposite
    signs; the larger one is the only positive root, and it is the one that stays continuous as
    u0 moves away from the passive gait. The other root is never a forward gait there.
    """
    a, b, _ = energy_balance_quadratic()
    F_sym = sp.Symbol("F", nonnegative=True)
    return ((-b * omega + sp.sqrt(F_sym)) / (2 * a * omega)).subs(F_sym, F())


@functools.cache
def steady_velocity_printed_shape() -> tuple[sp.Expr, sp.Expr]:
    """(numerator offset, denominator) of (41) in the shape (offset + √F)/denominator."""
    a, b, _ = energy_balance_quadratic()
    return sp.simplify(-b * omega), sp.simplify(2 * a * omega)


_c = sp.Symbol("c", positive=True)  # c = cosh(ω T_set)


def _in_c(expr: sp.Expr) -> sp.Expr:
    """Write an expression even in sinh(ωT_set) as a rational function of c = cosh(ωT_set)."""
    x = omega * t_set
    # One spelling for each quantity, so that cancellation is purely polynomial:
    # g = ω² l, sin²α = 1 - cos²α, sinh² = c² - 1.
    e = sp.expand(expr.subs(g, omega**2 * l))
    e = sp.expand(e.subs(sp.sin(alpha) ** 2, 1 - sp.cos(alpha) ** 2))
    e = sp.expand(e.subs(sp.sinh(x) ** 2, _c**2 - 1).subs(sp.cosh(x), _c))
    if x in e.free_symbols or t_set in e.free_symbols:
        raise RuntimeError(f"not a function of cosh(ωT_set) alone: {expr}")
    return sp.cancel(e)


def _from_c(expr: sp.Expr) -> sp.Expr:
    return expr.subs(_c, sp.cosh(omega * t_set))


@functools.cache
def cosh_minus_one_factor() -> sp.Expr:
    """D = C2/(cosh(ωT_set) - 1) = 2 + cos²α (cosh(ωT_set) - 1), the positive factor of C2."""
    C2, _, _ = F_coefficients()
    q, r = sp.div(sp.Poly(_in_c(C2), _c), sp.Poly(_c - 1, _c))
    if not r.is_zero:
        raise RuntimeError(f"C2 is not divisible by cosh - 1: remainder {r}")
    return sp.collect(sp.factor_terms(sp.expand(sp.trigsimp(q.as_expr()))), _c).subs(_c, sp.cosh(omega * t_set))


@functools.cache
def F_min() -> sp.Expr:
    """Eq. (43): the vertex value of the parabola F(u0), F(-C1/(2C2)) = C0 - C1²/(4C2)."""
    C2, C1, _ = F_coefficients()
    vertex = sp.cancel(_in_c(F().subs(u0, -C1 / (2 * C2))))
    return _from_c(sp.factor(vertex))


@functools.cache
def G() -> sp.Expr:
    """Eq. (44): G := 8 D F_min / (M²g²l² sin²α), with D the positive factor of C2.

    The normalisation is the paper's (43); it makes G(0) = 32αφ. In c = cosh(ωT_set) the factor
    (c - 1) of C2 cancels against C1², leaving G affine in c.
    """
    g_value = omega**2 * l
    expr = sp.cancel(_in_c(8 * cosh_minus_one_factor() * F_min() / (M**2 * (g_value * l) ** 2 * sp.sin(alpha) ** 2)))
    if sp.Poly(sp.numer(expr), _c).degree() != 1 or _c in sp.denom(expr).free_symbols:
        raise RuntimeError(f"G should be affine in cosh(ωT_set): {expr}")
    # Affine in c: G = G(0) + (c - 1) k, the shape in which (44)-(46) are read.
    k = sp.Poly(sp.expand(expr), _c).coeff_monomial(_c)
    at_zero = sp.expand(expr.subs(_c, 1))
    return at_zero + sp.factor_terms(sp.expand(sp.trigsimp(k))) * (sp.cosh(omega * t_set) - 1)


@functools.cache
def F_min_in_G() -> sp.Expr:
    """(43) for display: F_min = M²g²l² sin²α G / (8 D), with G and D symbols (both derived above)."""
    G_sym, D_sym = sp.Symbol("G"), sp.Symbol("D")
    return M**2 * g**2 * l**2 * sp.sin(alpha) ** 2 * G_sym / (8 * D_sym)


@functools.cache
def dG_dtset() -> sp.Expr:
    """Eq. (45): ∂G/∂T_set."""
    return sp.factor(sp.diff(G(), t_set))


@functools.cache
def dG_sign_factor() -> sp.Expr:
    """The T_set-independent factor of (45), whose sign is that of ∂G/∂T_set for T_set > 0."""
    return sp.simplify(dG_dtset() / (omega * sp.sinh(omega * t_set)))


@functools.cache
def dG_positive_bounds() -> tuple[sp.Expr, sp.Expr]:
    """Eq. (46): the slopes where (45)'s sign factor vanishes (it is positive between them)."""
    factor = sp.expand(dG_sign_factor().rewrite(sp.cos))
    roots = sp.solve(sp.expand(sp.expand_trig(factor)), phi)
    roots = sorted(roots, key=lambda r: float(r.subs(alpha, sp.pi / 4)))
    return tuple(sp.simplify(r.replace(sp.Abs, lambda x: x)) for r in roots)


@functools.cache
def qbar() -> sp.Expr:
    """Eq. (47): Q̄(u0, T_set), (34) with θ̇⁻_eq of (41) substituted and cleared of fractions."""
    numerator_offset, denominator = steady_velocity_printed_shape()
    F_sym = sp.Symbol("F", nonnegative=True)
    velocity = (numerator_offset + sp.sqrt(F_sym)) / denominator
    expr = sp.together(qbar_eta_form().subs(thd_minus, velocity))
    num, den = sp.fraction(sp.factor(expr))
    common = sp.gcd(sp.expand(num), sp.expand(den))
    num, den = sp.simplify(sp.expand(num) / common), sp.simplify(sp.expand(den) / common)
    # Normalise so that the denominator's √F term has coefficient 1, as in the printed form.
    k = sp.expand(den).coeff(sp.sqrt(F_sym))
    num, den = sp.expand(sp.simplify(num / k)), sp.expand(sp.simplify(den / k))
    return (num / den).subs(F_sym, F())


@functools.cache
def qbar_in_F() -> sp.Expr:
    """(47) with F kept as a symbol, for display."""
    F_sym = sp.Symbol("F", nonnegative=True)
    return qbar().subs(F(), F_sym)


@functools.cache
def qbar_limits() -> tuple[sp.Expr, sp.Expr]:
    """Q̄(0, T_set) and Q̄(u0, 0): both should be the passive value cos α."""
    return sp.simplify(qbar().subs(u0, 0)), sp.simplify(qbar().subs(t_set, 0))


@functools.cache
def qbar_slope_tset_at_zero() -> sp.Expr:
    """Eq. (48): ∂Q̄/∂T_set at T_set = 0."""
    return on_alpha_domain(sp.simplify(sp.diff(qbar(), t_set).subs(t_set, 0)))


@functools.cache
def qbar_slope_u0_at_zero() -> sp.Expr:
    """Eq. (49): ∂Q̄/∂u0 at u0 = 0."""
    return on_alpha_domain(sp.simplify(sp.diff(qbar(), u0).subs(u0, 0)))
