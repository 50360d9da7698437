"""Section II: passive walking of the rimless wheel, Eqs. (1)-(12)."""
from __future__ import annotations

import functools

import sympy as sp

from walkers.rimless_wheel.derivation.model import impact_posture, impact_velocity_ratio
from walkers.rimless_wheel.derivation.symbols import M, alpha, g, l, phi, theta


@functools.cache
def potential_nonlinear() -> sp.Expr:
    """P(θ) = M g l cos θ: height of the mass point above the contact (the Lagrangian's V)."""
    return M * g * l * sp.cos(theta)


@functools.cache
def potential_linear() -> sp.Expr:
    """Eq. (5): P = Mgl(1 - θ²/2), the second-order Taylor expansion of P(θ) about θ = 0."""
    return sp.series(potential_nonlinear(), theta, 0, 3).removeO()


@functools.cache
def energy_loss_coefficient() -> sp.Expr:
    """ε = K⁺/K⁻ = (θ̇⁺/θ̇⁻)² = cos²α, Eq. (2)."""
    return impact_velocity_ratio() ** 2


def _restored_energy(potential: sp.Expr) -> sp.Expr:
    th_plus, th_minus = impact_posture()
    return potential.subs(theta, th_plus) - potential.subs(theta, th_minus)


@functools.cache
def restored_energy_nonlinear() -> sp.Expr:
    """Eq. (4): ΔE = P⁺ - P⁻ for the nonlinear potential (3)."""
    return sp.simplify(sp.expand_trig(_restored_energy(potential_nonlinear())))


@functools.cache
def restored_energy_linear() -> sp.Expr:
    """Eq. (7): ΔE = P⁺ - P⁻ for the linearised potential (6)."""
    return sp.factor(sp.expand(_restored_energy(potential_linear())))


@functools.cache
def steady_kinetic_energy_linear() -> sp.Expr:
    """Eq. (8): the fixed point of K⁻_{i+1} = ε K⁻_i + ΔE (2) with the linearised ΔE (7)."""
    K = sp.Symbol("K")
    (fixed,) = sp.solve(sp.Eq(K, energy_loss_coefficient() * K + restored_energy_linear()), K)
    return sp.simplify(sp.trigsimp(fixed))


@functools.cache
def barrier_margin() -> sp.Expr:
    """Eq. (10): E_eq - P_max = K⁻_eq + P⁻ - P_max, positive when the barrier at θ = 0 is passed."""
    _, th_minus = impact_posture()
    p_max = potential_linear().subs(theta, 0)
    return steady_kinetic_energy_linear() + potential_linear().subs(theta, th_minus) - p_max


@functools.cache
def barrier_bounds() -> tuple[sp.Expr, sp.Expr]:
    """Eq. (11): the two slopes φ where (10) vanishes; (10) > 0 strictly between them.

    (10)·sin²α/(Mgl) is a quadratic in φ with negative leading coefficient, so it is positive
    between its roots.
    """
    quadratic = sp.expand(barrier_margin() * sp.sin(alpha) ** 2 / (M * g * l))
    lead = sp.Poly(quadratic, phi).LC()
    if not (lead.is_negative or sp.simplify(lead + sp.sin(alpha) ** 2 / 2) == 0):
        raise RuntimeError(f"(10): unexpected leading coefficient {lead}")
    roots = sp.solve(quadratic, phi)
    # Order the roots at a sample α; the ordering holds on all of (0, π/2] (product > 0, sum > 0).
    roots = sorted(roots, key=lambda r: float(r.subs(alpha, sp.pi / 4)))
    # α ∈ (0, π/2] (Params enforces it), so |cos α| = cos α.
    return tuple(sp.simplify(r.replace(sp.Abs, lambda x: x)) for r in roots)


@functools.cache
def barrier_existence_bound() -> sp.Expr:
    """Eq. (9): a barrier exists while θ⁺_eq = φ - α/2 < 0, i.e. for φ below this value."""
    th_plus, _ = impact_posture()
    (bound,) = sp.solve(th_plus, phi)
    return bound


@functools.cache
def slope_domain() -> tuple[sp.Expr, sp.Expr]:
    """Eq. (12): lower bound of (11), upper bound of (9)."""
    return barrier_bounds()[0], barrier_existence_bound()


@functools.cache
def passive_fixed_point_nonlinear() -> tuple[sp.Expr, sp.Expr]:
    """Nonlinear passive gait: (θ̇⁻*, θ̇⁺*) from K⁻ = ΔE/(1 - ε) with the nonlinear ΔE (4)."""
    K = restored_energy_nonlinear() / (1 - energy_loss_coefficient())
    thd_minus = sp.sqrt(2 * K / (M * l**2))
    thd_plus = impact_velocity_ratio() * thd_minus
    return sp.simplify(thd_minus), sp.simplify(thd_plus)


@functools.cache
def passive_multipliers_nonlinear() -> tuple[sp.Expr, sp.Expr]:
    """Stance multiplier dθ̇⁻_{i+1}/dθ̇⁺_i and return-map multiplier dθ̇⁺_{i+1}/dθ̇⁺_i.

    Energy is conserved in the passive stance: θ̇⁻_{i+1}² = θ̇⁺_i² + 2ΔE/(Ml²). Differentiate and
    evaluate at the fixed point.
    """
    w = sp.Symbol("w", positive=True)
    stance_map = sp.sqrt(w**2 + 2 * restored_energy_nonlinear() / (M * l**2))
    _, thd_plus = passive_fixed_point_nonlinear()
    stance = sp.simplify(sp.diff(stance_map, w).subs(w, thd_plus))
    return stance, sp.simplify(impact_velocity_ratio() * stance)
