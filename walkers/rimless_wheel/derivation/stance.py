"""Section III.C: the stance transition of the linearised walker, Eqs. (15)-(34)."""
from __future__ import annotations

import functools

import sympy as sp

from walkers.rimless_wheel.derivation.model import impact_posture, impact_velocity_ratio, linearised_state_space
from walkers.rimless_wheel.derivation.symbols import T_star, s, t, t_set, thd_minus, u0


def _hyperbolic(expr: sp.Expr) -> sp.Expr:
    return sp.simplify(sp.expand(expr.rewrite(sp.cosh)).rewrite(sp.cosh))


@functools.cache
def state_transition() -> sp.Matrix:
    """e^{At} for A of (14), computed by SymPy's matrix exponential and written in cosh/sinh."""
    A, _ = linearised_state_space()
    return (A * t).exp().applyfunc(_hyperbolic)


@functools.cache
def eta() -> sp.Matrix:
    """Eq. (17): η = ∫_0^{T_set} e^{-As} B u0 ds."""
    _, B = linearised_state_space()
    integrand = state_transition().subs(t, -s) * B * u0
    return integrand.applyfunc(lambda e: sp.simplify(sp.integrate(e, (s, 0, t_set))))


@functools.cache
def steady_post_impact_state() -> sp.Matrix:
    """x⁺_eq = [θ⁺_eq, cos α · θ̇⁻_eq]."""
    th_plus, _ = impact_posture()
    return sp.Matrix([th_plus, impact_velocity_ratio() * thd_minus])


@functools.cache
def steady_pre_impact_state() -> sp.Matrix:
    """x⁻_eq = [θ⁻_eq, θ̇⁻_eq]."""
    _, th_minus = impact_posture()
    return sp.Matrix([th_minus, thd_minus])


@functools.cache
def error_transition_matrix() -> sp.Matrix:
    """Eqs. (23)-(29): Q, the first-order map Δx⁻_{i+1} = Q Δx⁺_i.

    The perturbed step is x⁻_{i+1} = e^{A(T* + ΔT)}(x'_eq + Δx⁺) (21). Its first-order expansion
    in (ΔT, Δx⁺) is taken by differentiation (which is what (25) and (27) approximate), with
    x'_eq = e^{-AT*} x⁻_eq from (22). The impact posture is fixed, p Δx⁻_{i+1} = 0 (28), which
    eliminates ΔT.
    """
    dT = sp.Symbol("dT")
    dx = sp.Matrix(sp.symbols("dx1 dx2"))
    x_minus = steady_pre_impact_state()
    x_prime = state_transition().subs(t, -T_star) * x_minus
    perturbed = state_transition().subs(t, T_star + dT) * (x_prime + dx)
    at_zero = {dT: 0, dx[0]: 0, dx[1]: 0}
    d_dT = perturbed.diff(dT).subs(at_zero)
    d_dx = perturbed.jacobian(dx).subs(at_zero)
    # (28): 0 = p (d_dT ΔT + d_dx Δx)  ⇒  ΔT = -(p d_dx Δx)/(p d_dT)
    dT_of_dx = -d_dx[0, :] / d_dT[0]
    Q = d_dx + d_dT * dT_of_dx
    return Q.applyfunc(lambda e: sp.simplify(_hyperbolic(e)))


@functools.cache
def qbar_period_form() -> sp.Expr:
    """Eq. (31): Q̄ = vᵀ Q v with v = [0, 1]ᵀ, in terms of θ̇⁻_eq and T*."""
    v = sp.Matrix([0, 1])
    return sp.simplify((v.T * error_transition_matrix() * v)[0])


@functools.cache
def qbar_velocity_ratio() -> sp.Expr:
    """Eq. (33): θ̇'_eq/θ̇⁻_eq, the second row of x'_eq = e^{-AT*} x⁻_eq (32) over θ̇⁻_eq."""
    x_prime = state_transition().subs(t, -T_star) * steady_pre_impact_state()
    return sp.expand(x_prime[1] / thd_minus)


@functools.cache
def qbar_eta_form() -> sp.Expr:
    """Eq. (34): Q̄ = (θ̇⁺_eq + η2)/θ̇⁻_eq, using θ̇'_eq = θ̇⁺_eq + η2 from (20)."""
    thd_prime = steady_post_impact_state()[1] + eta()[1]
    return sp.expand(thd_prime / thd_minus)
