"""Section III.A-B: the combined rimless wheel, its reduced dynamics (13)-(14) and its impact.

All angles are measured from the vertical (the direction of gravity), positive forward; the slope
descends at angle φ in the walking direction.
"""
from __future__ import annotations

import functools

import sympy as sp

from walkers.rimless_wheel.derivation.symbols import M, alpha, d, g, l, omega, phi, theta, thd, u


@functools.cache
def combined_wheel_lagrangian() -> tuple[sp.Expr, tuple[sp.Symbol, ...], sp.Symbol, sp.Symbol]:
    """Lagrangian of the planar combined rimless wheel (Fig. 2), before synchronisation.

    Two wheels with hub masses m (massless legs of length l) stand on contact points a distance d
    apart; the body (mass m_b) is the rigid link between the hubs, with its centre of mass at their
    midpoint. With θ1 ≡ θ2 the mechanism is a parallelogram (four-bar linkage).

    Returns (L, (θ1, θ2, θ̇1, θ̇2), m, m_b).
    """
    m, m_b, d = sp.symbols("m m_b d", positive=True)
    th1, th2, thd1, thd2 = sp.symbols("theta1 theta2 thd1 thd2", real=True)
    tt = sp.Symbol("tau_time")
    q1, q2 = sp.Function("q1")(tt), sp.Function("q2")(tt)
    hub1 = sp.Matrix([l * sp.sin(q1), l * sp.cos(q1)])
    hub2 = sp.Matrix([d + l * sp.sin(q2), l * sp.cos(q2)])
    body = (hub1 + hub2) / 2
    kinetic = sp.Rational(1, 2) * sum(
        (mass * v.diff(tt).dot(v.diff(tt)) for mass, v in ((m, hub1), (m, hub2), (m_b, body))),
        sp.Integer(0),
    )
    potential = g * (m * hub1[1] + m * hub2[1] + m_b * body[1])
    lagrangian = (kinetic - potential).subs(
        {q1.diff(tt): thd1, q2.diff(tt): thd2}).subs({q1: th1, q2: th2})
    return sp.simplify(lagrangian), (th1, th2, thd1, thd2), m, m_b


@functools.cache
def stance_acceleration_nonlinear() -> sp.Expr:
    """Eq. (13): θ̈ = ω² sin θ + u/(M l²), from the Lagrangian with θ1 ≡ θ2 and M = m_b + 2m.

    The synchronisation is a holonomic constraint, so it is substituted into the Lagrangian; the
    ankle torque u does virtual work u δθ (the body frame only translates when θ1 ≡ θ2).
    """
    lagrangian, (th1, th2, thd1, thd2), m, m_b = combined_wheel_lagrangian()
    reduced = lagrangian.subs({th2: theta, th1: theta, thd2: thd, thd1: thd})
    # Euler-Lagrange for one coordinate, L = L(θ, θ̇): d/dt ∂L/∂θ̇ - ∂L/∂θ = u.
    p = sp.diff(reduced, thd)
    thdd = sp.Symbol("thdd")
    # d/dt p(θ, θ̇) = ∂p/∂θ θ̇ + ∂p/∂θ̇ θ̈
    euler_lagrange = sp.Eq(sp.diff(p, theta) * thd + sp.diff(p, thd) * thdd - sp.diff(reduced, theta), u)
    accel = sp.solve(euler_lagrange, thdd)[0]
    accel = sp.simplify(accel.subs(m_b, M - 2 * m))
    return sp.expand(accel.subs(g, omega**2 * l))


@functools.cache
def linearised_state_space() -> tuple[sp.Matrix, sp.Matrix]:
    """Eq. (14): A and B of ẋ = Ax + Bu, the Jacobians of (13) at θ = θ̇ = u = 0."""
    f = sp.Matrix([thd, stance_acceleration_nonlinear()])
    x = sp.Matrix([theta, thd])
    at_rest = {theta: 0, thd: 0, u: 0}
    A = f.jacobian(x).subs(at_rest)
    B = f.jacobian(sp.Matrix([u])).subs(at_rest)
    return sp.simplify(A), sp.simplify(B)


@functools.cache
def stance_acceleration_linear() -> sp.Expr:
    """The second row of (14): θ̈ = ω² θ + u/(M l²)."""
    A, B = linearised_state_space()
    return sp.expand((A * sp.Matrix([theta, thd]) + B * u)[1])


@functools.cache
def impact_posture() -> tuple[sp.Expr, sp.Expr]:
    """θ± = φ ∓ α/2: both leg tips on the slope, legs α apart.

    Write the two legs about their bisector β: θ⁻ = β + α/2, θ⁺ = β - α/2. The chord between the
    tips, l(sin θ⁻ - sin θ⁺, cos θ⁻ - cos θ⁺), must be parallel to the slope (cos φ, -sin φ), i.e.
    orthogonal to its normal (sin φ, cos φ). SymPy reduces that residual to a product; its
    β-dependent factor is sin(β - φ), whose walking root (|β| < π/2) is β = φ.
    """
    beta = sp.Symbol("beta", real=True)
    th_minus, th_plus = beta + alpha / 2, beta - alpha / 2
    chord = sp.Matrix([sp.sin(th_minus) - sp.sin(th_plus), sp.cos(th_minus) - sp.cos(th_plus)])
    residual = sp.simplify(chord.dot(sp.Matrix([sp.sin(phi), sp.cos(phi)])))
    (factor,) = [f for f in sp.Mul.make_args(residual) if beta in f.free_symbols]
    if factor.func is not sp.sin:
        raise RuntimeError(f"impact posture: unexpected residual factor {factor}")
    (bisector,) = sp.solve(factor.args[0], beta)
    return th_plus.subs(beta, bisector), th_minus.subs(beta, bisector)


@functools.cache
def step_length() -> sp.Expr:
    """Distance along the slope between successive contact points [m] (the walker's step).

    At impact the new contact point lies at l(sin θ⁻ - sin θ⁺, cos θ⁻ - cos θ⁺) from the old one
    (the chord of `impact_posture`); its component along the slope's downhill direction
    (cos φ, -sin φ) is the distance the wheel advances per step.
    """
    th_plus, th_minus = impact_posture()
    chord = l * sp.Matrix([sp.sin(th_minus) - sp.sin(th_plus), sp.cos(th_minus) - sp.cos(th_plus)])
    length = sp.simplify(sp.trigsimp(chord.dot(sp.Matrix([sp.cos(phi), -sp.sin(phi)]))))
    if length.has(phi):
        raise RuntimeError(f"step length should not depend on the slope: {length}")
    return length


@functools.cache
def impact_velocity_ratio() -> sp.Expr:
    """θ̇⁺/θ̇⁻ from conservation of angular momentum about the new contact point (inelastic impact).

    The mass point sits at r = l(sin θ⁺, cos θ⁺) from the new contact. Before impact it moves about
    the old contact with v⁻ = lθ̇⁻(cos θ⁻, -sin θ⁻); after, about the new one with
    v⁺ = lθ̇⁺(cos θ⁺, -sin θ⁺).
    """
    th_plus, th_minus = impact_posture()
    w_minus, w_plus = sp.symbols("w_minus w_plus", real=True)
    r = sp.Matrix([l * sp.sin(th_plus), l * sp.cos(th_plus)])

    def moment(vel: sp.Matrix) -> sp.Expr:
        return M * (r[0] * vel[1] - r[1] * vel[0])

    before = moment(sp.Matrix([l * w_minus * sp.cos(th_minus), -l * w_minus * sp.sin(th_minus)]))
    after = moment(sp.Matrix([l * w_plus * sp.cos(th_plus), -l * w_plus * sp.sin(th_plus)]))
    w_after = sp.solve(sp.Eq(before, after), w_plus)[0]
    return sp.simplify(sp.trigsimp(w_after / w_minus))


@functools.cache
def contact_reactions() -> tuple[sp.Expr, sp.Expr]:
    """(N_rear, N_fore): the slope-normal reactions at the combined wheel's two contacts.

    The two identical wheels carry the total reaction N (`total_normal_reaction`) between them;
    the torque u acts between the rear stance leg and the body frame, which joins the hubs a
    distance d apart along the slope and, with θ₁ ≡ θ₂, does not rotate. Its moment balance: the
    torque's reaction is carried by the couple of the two contacts' reactions, (N_rear - N_fore)
    d/2 = u (u > 0 drives the wheel forward and pitches the frame up at the front). Two linear
    equations, solved here.
    """
    n_rear, n_fore = sp.symbols("N_rear N_fore", real=True)
    total = total_normal_reaction()
    solution = sp.solve([sp.Eq(n_rear + n_fore, total), sp.Eq((n_rear - n_fore) * d / 2, u)], [n_rear, n_fore],
                        dict=True)[0]
    return sp.simplify(solution[n_rear]), sp.simplify(solution[n_fore])


@functools.cache
def normal_reaction() -> sp.Expr:
    """The smallest slope-normal contact reaction, the quantity the flight check tests (≥ 0).

    With the contact spacing d given (d > 0), the smaller of the two contacts' reactions
    (`contact_reactions`): the torque moves load from the fore to the rear contact, so the fore
    wheel can lift off while the total stays positive. With d = 0 (not given), the total reaction
    N of the single contact of the paper's model. In the passive phase (u = 0) both are N/2 or N:
    the sign, and so the verdict, is the same.
    """
    rear, fore = contact_reactions()
    return sp.Piecewise((sp.Min(rear, fore), d > 0), (total_normal_reaction(), True))


@functools.cache
def total_normal_reaction() -> sp.Expr:
    """Slope-normal ground reaction on the stance leg in the nonlinear model, N(θ, θ̇, u).

    Newton on the mass point at l(sin θ, cos θ) from the contact: R = M(a - g_vec), projected on
    the slope normal (sin φ, cos φ). Flight starts where N < 0 (the paper's remark after (12)).
    """
    tt = sp.Symbol("tau_time")
    q = sp.Function("q")(tt)
    pos = sp.Matrix([l * sp.sin(q), l * sp.cos(q)])
    acc = pos.diff(tt, 2)
    thdd = stance_acceleration_nonlinear().subs(omega, sp.sqrt(g / l))
    acc = acc.subs({q.diff(tt, 2): thdd, q.diff(tt): thd}).subs(q, theta)
    force = M * (acc - sp.Matrix([0, -g]))
    return sp.simplify(force.dot(sp.Matrix([sp.sin(phi), sp.cos(phi)])))
