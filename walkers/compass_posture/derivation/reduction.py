"""Item 4 of issue #20, proved: the constrained compass biped's zero dynamics and impact ARE the
rimless wheel's Eq. (13) and impact law, in a shifted angle, under a change of parameters.

What the derivation finds (model.py), and what is proved here by symbolic identity:
- The walker's inertia about the stance foot is constant on the mirror constraint,
  J = l (2 m a + m_h l) (model.stance_inertia): the swing leg's posture-dependent term cancels.
  So the ankle torque enters as u / J with J independent of theta, and the zero dynamics does not
  depend on thd (no velocity-squared term). No effective inertia J(theta) is needed.
- The gravity term is P sin(theta) + Q cos(theta) with constant P, Q: a single sinusoid
  c1 sin(theta - theta0), c1 = sqrt(P^2 + Q^2), theta0 = atan(-Q / P) (P > 0).
- The impact ratio with the impulsive hip torque is exactly cos(alpha), the wheel's (model.py).

The map, wheel symbol <- walker expression (the wheel's g is kept equal to the walker's; Eq. (13)
fixes only omega^2 and M l^2, so (M, l) is one choice of a one-parameter family M l^2 = J,
g / l = c1 at any g):
    theta_wheel = theta - theta0,   omega^2 = c1 = g sqrt(A^2 + B^2 + 2 A B cos 2 phi) / J,
    M l^2 = J,   l_wheel = g / c1,   M = J c1^2 / g^2,   g_wheel = g,
    alpha_wheel = alpha,   phi_wheel = phi - theta0,
with A = m a + (m + m_h) l and B = m b (SymPy's expanded form: `parameter_map`); at phi = 0,
theta0 = 0 and M l_wheel = A + B. Each function raises
`ReductionError` if its identity fails, so the map is never returned unproved.
"""
from __future__ import annotations

import functools

import sympy as sp

from walkers.compass_posture.derivation import model
from walkers.compass_posture.derivation.symbols import alpha, g, phi, thd, theta, u
from walkers.rimless_wheel.derivation import model as wheel
from walkers.rimless_wheel.derivation import symbols as wheel_symbols


class ReductionError(RuntimeError):
    """An identity of the reduction failed: the zero dynamics is not the wheel's under the map."""


def _zero(expr: sp.Expr) -> bool:
    """True if `expr` simplifies to 0 (trigonometric functions expanded first)."""
    return sp.simplify(sp.expand_trig(expr)) == 0


@functools.cache
def sinusoid() -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """(c1, theta0, c2) with zero dynamics thdd = c1 sin(theta - theta0) + c2 u, all three constant.

    Proves: d thdd / d thd = 0; c2 = d thdd / d u free of theta (else the inertia would be J(theta)
    and the map not exact); the rest P sin(theta) + Q cos(theta) exactly, with P > 0.
    """
    f = model.zero_dynamics()
    if not _zero(sp.diff(f, thd)):
        raise ReductionError(f"the zero dynamics depends on thd: {sp.diff(f, thd)}")
    c2 = sp.simplify(sp.diff(f, u))
    if c2.has(theta) or c2.has(u):
        raise ReductionError(f"the torque's gain depends on the state, an inertia J(theta): 1/c2 = {1 / c2}")
    f0 = sp.simplify(f - c2 * u)
    P, Q = sp.factor(sp.expand_trig(f0.subs(theta, sp.pi / 2))), sp.factor(sp.expand_trig(f0.subs(theta, 0)))
    if not _zero(f0 - P * sp.sin(theta) - Q * sp.cos(theta)):
        raise ReductionError(f"the gravity term is not a sinusoid of theta: {f0}")
    # Written with cos(phi)^2 (SymPy gives -2 b m sin(phi)^2 + 2 b m), a sum of positive terms.
    P = sp.factor(sp.expand(P.subs(sp.sin(phi) ** 2, 1 - sp.cos(phi) ** 2)))
    if not P.is_positive:
        raise ReductionError(f"the sin(theta) coefficient is not positive for positive parameters: {P}")
    c1 = sp.sqrt(sp.factor(sp.expand(P**2 + Q**2)))
    return c1, sp.atan(-Q / P), c2


@functools.cache
def parameter_map() -> dict[sp.Symbol, sp.Expr]:
    """Wheel symbol -> walker expression: (theta, omega, M, l, g, alpha, phi) of walkers/rimless_wheel.

    alpha and phi are solved from the impact posture, not assumed: the wheel's posture
    theta_w-+ = phi_w +- alpha_w/2 must equal the walker's shifted posture theta-+ - theta0. The
    wheel's theta symbol is the walker's theta (same name and assumption), so the map is applied
    with xreplace (simultaneously): theta -> theta - theta0.
    """
    c1, theta0, c2 = sinusoid()
    w = wheel_symbols
    before, after = model.impact_posture()
    # The wheel's alpha is the walker's symbol (same name and sign), so it is renamed before solving.
    alpha_w, phi_w = sp.symbols("alpha_wheel phi_wheel", real=True)
    rename = {w.alpha: alpha_w, w.phi: phi_w}
    w_after, w_before = (e.xreplace(rename) for e in wheel.impact_posture())
    solution = sp.solve([w_before - (before - theta0), w_after - (after - theta0)], [alpha_w, phi_w], dict=True)
    if len(solution) != 1 or set(solution[0]) != {alpha_w, phi_w}:
        raise ReductionError(f"the impact posture does not fix (alpha, phi) of the wheel: {solution}")
    l_wheel = g / c1
    return {w.theta: theta - theta0, w.omega: sp.sqrt(c1), w.M: sp.factor(1 / (c2 * l_wheel**2)), w.l: l_wheel,
            w.g: g, w.alpha: sp.simplify(solution[0][alpha_w]), w.phi: sp.simplify(solution[0][phi_w])}


@functools.cache
def prove_stance() -> sp.Expr:
    """0, the simplified difference of the zero dynamics and the wheel's Eq. (13) under the map; raises otherwise.

    Eq. (13) comes from the wheel's own derivation (rimless_wheel.model.stance_acceleration_nonlinear,
    in omega), so omega, M and l are all substituted, and omega^2 = g / l is checked separately.
    """
    mapping = parameter_map()
    w = wheel_symbols
    eq13 = wheel.stance_acceleration_nonlinear().xreplace(mapping)
    difference = sp.simplify(sp.expand_trig(eq13 - model.zero_dynamics()))
    if difference != 0:
        raise ReductionError(f"zero dynamics - Eq. (13) under the map = {difference}")
    consistency = sp.simplify(mapping[w.omega] ** 2 - (w.OMEGA_VALUE ** 2).xreplace(mapping))
    if consistency != 0:
        raise ReductionError(f"omega^2 != g/l under the map: {consistency}")
    return difference


@functools.cache
def impact_mismatch() -> sp.Expr:
    """xi - (the wheel's impact ratio under the map): 0 when the impacts agree, which they do; raises otherwise."""
    wheel_ratio = wheel.impact_velocity_ratio().xreplace(parameter_map())
    mismatch = sp.simplify(model.constrained_impact_ratio() - wheel_ratio)
    if mismatch != 0:
        raise ReductionError(f"constrained impact ratio - wheel's under the map = {mismatch}")
    return mismatch


@functools.cache
def prove() -> dict[sp.Symbol, sp.Expr]:
    """The parameter map, returned only after the stance identity and the impact identity both hold."""
    prove_stance()
    impact_mismatch()
    return parameter_map()


def mapped_parameters() -> sp.Matrix:
    """(M, l, g, alpha, phi, omega, theta0) of the equivalent wheel, as walker expressions (a Result's value)."""
    mapping = prove()
    w = wheel_symbols
    _, theta0, _ = sinusoid()
    return sp.Matrix([mapping[w.M], mapping[w.l], mapping[w.g], mapping[w.alpha], mapping[w.phi],
                      mapping[w.omega], theta0])


__all__ = ["ReductionError", "impact_mismatch", "mapped_parameters", "parameter_map", "prove", "prove_stance",
           "sinusoid"]
_ = alpha, phi  # the walker's posture symbols enter through model.impact_posture
