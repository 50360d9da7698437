"""The constrained compass biped, derived from the compass gait's two-degree-of-freedom Lagrangian:
the mirror constraint, the zero dynamics and the hip torque that holds it, the impacts with and
without an impulsive hip torque, the guard and the resets.

Nothing is typed from a paper or assumed of the result: the body (the three point masses, their
Lagrangian and Euler-Lagrange equations, the passive heelstrike) is walkers/compass_gait's
derivation, reused; the torques enter through their virtual work; the constraint is derived from
the reflection about the slope normal; every reduced quantity is solved for, not written down.
"""
from __future__ import annotations

import functools

import sympy as sp

from walkers.compass_gait.derivation import model as compass
from walkers.compass_posture.derivation.symbols import (
    alpha,
    phi,
    tau_hip,
    thd,
    thd_minus,
    thd_st,
    thd_sw,
    theta,
    theta_st,
    theta_sw,
    u,
)

Q = (theta_st, theta_sw)
QD = (thd_st, thd_sw)


def _cross_cw(r: sp.Matrix, v: sp.Matrix) -> sp.Expr:
    """The moment of v about the origin of r, positive clockwise (the sense in which the angles grow)."""
    return r[1] * v[0] - r[0] * v[1]


def momentum(masses, q, qd, about: sp.Matrix) -> sp.Expr:
    """Angular momentum of point masses (mass, position in q) about a point, clockwise positive."""
    return sum((mass * _cross_cw(r - about, compass.velocity(r, q, qd)) for mass, r in masses), sp.Integer(0))


@functools.cache
def constraint() -> sp.Expr:
    """h(q) = theta_st + theta_sw - 2 phi = 0: the swing leg is the stance leg mirrored about the slope normal.

    The reflection about the unit normal n = (sin phi, cos phi) is 2 n n^T - I. It maps the stance
    leg's direction (sin theta_st, cos theta_st) to the direction at angle 2 phi - theta_st (checked
    here by simplification), so mirrored legs have theta_sw = 2 phi - theta_st, which is
    theta_sw - phi = -(theta_st - phi): each leg's angle from the slope normal is the other's negated.
    """
    n = sp.Matrix([sp.sin(phi), sp.cos(phi)])
    mirrored = (2 * n * n.T - sp.eye(2)) * sp.Matrix([sp.sin(theta_st), sp.cos(theta_st)])
    image = 2 * phi - theta_st
    if (mirrored - sp.Matrix([sp.sin(image), sp.cos(image)])).applyfunc(lambda e: sp.simplify(sp.expand_trig(e))) \
            != sp.zeros(2, 1):
        raise RuntimeError("the reflection about the slope normal is not the angle 2 phi - theta")
    return sp.expand(theta_sw - image)


def on_constraint() -> dict[sp.Symbol, sp.Expr]:
    """The full state on the constraint, parametrised by the zero dynamics' (theta, thd): h = 0 and dh/dt = 0."""
    h = constraint()
    (sw,) = sp.solve(h.subs(theta_st, theta), theta_sw)
    hd = compass.velocity(sp.Matrix([h]), Q, QD)[0]
    (swd,) = sp.solve(hd.subs(thd_st, thd), thd_sw)
    return {theta_st: theta, theta_sw: sw, thd_st: thd, thd_sw: swd}


@functools.cache
def generalised_forces() -> sp.Matrix:
    """Q = dW/dq of the torques' virtual work dW = u d theta_st + tau_hip (d theta_sw - d theta_st).

    The ankle torque acts between the ground and the stance leg; the hip torque between the legs,
    tau_hip on the swing leg and -tau_hip on the stance leg (symbols.py: signs).
    """
    work = u * theta_st + tau_hip * (theta_sw - theta_st)
    return sp.Matrix([sp.diff(work, qi) for qi in Q])


@functools.cache
def full_accelerations() -> sp.Matrix:
    """(thdd_st, thdd_sw) of M(q) qdd = rhs(q, qd) + Q(u, tau_hip), the compass gait's Euler-Lagrange with the torques."""
    mass_matrix, rhs = compass.equations_of_motion()
    return compass.solve_linear(list(mass_matrix * sp.Matrix(sp.symbols("x_st x_sw")) - rhs - generalised_forces()),
                                sp.symbols("x_st x_sw"))


@functools.cache
def full_flow() -> sp.Matrix:
    """xdot = f(x, u, tau_hip) of the two-degree-of-freedom walker: the velocities, then the accelerations."""
    return sp.Matrix([*QD, *full_accelerations()])


@functools.cache
def constrained_dynamics() -> tuple[sp.Expr, sp.Expr]:
    """(thdd, tau_hip): the stance acceleration and the hip torque that keep h = 0, as functions of (theta, thd, u).

    On the constraint, q = q(theta) with dq/dtheta = T (constant: h is linear), so qdd = T thdd.
    Euler-Lagrange reads M(q) T thdd = rhs + Q(u, tau_hip). Its combination along n, the left null
    vector of the hip torque's column dQ/dtau_hip = (-1, 1), is free of tau_hip: n = (1, 1), the
    whole walker's angular momentum balance about the stance foot (the hip torque is internal).
    It gives thdd; the swing leg's row (where tau_hip enters alone) then gives tau_hip.
    """
    mass_matrix, rhs = compass.equations_of_motion()
    on = on_constraint()
    tangent = sp.Matrix([sp.diff(on[qi], theta) for qi in Q])
    column = generalised_forces().diff(tau_hip)
    (null,) = sp.Matrix([column.T]).nullspace()
    thdd = sp.Symbol("thdd", real=True)
    residual = (mass_matrix * tangent * thdd - rhs - generalised_forces()).subs(on)
    along = (null.T * residual)[0]
    if along.has(tau_hip):
        raise RuntimeError("the balance along the null vector still holds the hip torque")
    (accel,) = sp.solve(sp.expand(along), thdd)
    accel = sp.simplify(sp.expand_trig(accel))
    (torque,) = sp.solve(residual[1], tau_hip)
    # Kept in the swing row's form, -m b [(l cos 2(theta - phi) + b) thdd - l thd^2 sin 2(theta - phi)
    # - g sin(2 phi - theta)] up to SymPy's ordering, with thdd the zero dynamics substituted.
    torque = sp.factor(sp.trigsimp(sp.expand(torque))).subs(thdd, accel)
    return accel, torque


def zero_dynamics() -> sp.Expr:
    """thdd = f(theta, u) on the constraint (it does not depend on thd: see `stance_inertia`)."""
    return constrained_dynamics()[0]


def hip_torque() -> sp.Expr:
    """tau_hip(theta, thd, u) that holds the mirror constraint along the stance (symbols.py: its sign)."""
    return constrained_dynamics()[1]


@functools.cache
def zero_dynamics_linear() -> sp.Expr:
    """The zero dynamics linearised about its equilibrium theta0 (where thdd = 0 at u = 0): thdd = omega^2 (theta - theta0) + u/J.

    The wheel's (14) linearises about theta = 0, its upright equilibrium; here the upright
    equilibrium is theta0 (reduction.py), so the linearisation is about it, the same point in the
    wheel's shifted angle.
    """
    f = zero_dynamics()
    f0 = f.subs(u, 0)
    # f0 = P sin(theta) + Q cos(theta) (reduction.py proves it), = c sin(theta - theta0) with
    # c = sqrt(P^2 + Q^2) = d f0/d theta at theta0 and theta0 = atan2(-Q, P).
    P, Qc = sp.simplify(f0.subs(theta, sp.pi / 2)), sp.simplify(f0.subs(theta, 0))
    if sp.simplify(sp.expand_trig(f0 - P * sp.sin(theta) - Qc * sp.cos(theta))) != 0:
        raise RuntimeError("the zero dynamics at u = 0 is not a sinusoid of theta")
    return sp.sqrt(sp.factor(P**2 + Qc**2)) * (theta - sp.atan2(-Qc, P)) + sp.diff(f, u) * u


@functools.cache
def stance_inertia() -> sp.Expr:
    """J: the walker's angular momentum about the stance foot on the constraint, divided by thd.

    In general the inertia about the stance foot depends on the posture; on the mirror constraint
    the swing leg's term m b l cos(theta_st - theta_sw) enters the momentum twice with opposite
    signs (through thd_st and thd_sw = -thd_st) and cancels, so J is constant. Raises if it is not.
    """
    momentum_st = momentum(compass.points(Q), Q, QD, sp.zeros(2, 1)).subs(on_constraint())
    inertia = sp.factor(sp.simplify(momentum_st / thd))
    if inertia.has(theta) or inertia.has(thd):
        raise RuntimeError(f"inertia about the stance foot depends on the state: {inertia}")
    return inertia


@functools.cache
def impact_posture() -> tuple[sp.Expr, sp.Expr]:
    """(theta-, theta+): the stance angle before and after the impact, in the mirrored posture.

    The inter-leg angle theta_st - theta_sw is alpha at impact; on the constraint that is
    2 theta - 2 phi = alpha, so theta- = phi + alpha/2, and after the impact the stance leg is the
    old swing leg, theta+ = 2 phi - theta- = phi - alpha/2. In the mirrored posture both feet are
    on the slope at every instant (`swing_foot_height_on_constraint`), so the impact is not where the
    swing foot reaches the ground: it is where the inter-leg angle reaches alpha.
    """
    on = on_constraint()
    (before,) = sp.solve((theta_st - theta_sw - alpha).subs(on), theta)
    after = on[theta_sw].subs(theta, before)
    return sp.expand(before), sp.expand(after)


@functools.cache
def swing_foot_height_on_constraint() -> sp.Expr:
    """The swing foot's height above the slope on the constraint: identically 0 (simplified).

    The compass gait's height is 2 l sin(h/2) sin((theta_sw - theta_st)/2), with h its guard, which
    is this walker's constraint: mirrored legs keep both feet on the slope. The swing foot scuffs
    along the whole stance unless it is retracted (a prismatic knee or foot retraction, as the
    standard compass gait assumes at mid-stance); this derivation, as Goswami's, ignores it.
    """
    return sp.simplify(compass.swing_foot_height().subs(on_constraint()))


@functools.cache
def guard() -> sp.Expr:
    """h_impact(theta) = theta - phi - alpha/2: the stance angle reaches the impact posture, rising through 0."""
    before, _ = impact_posture()
    return theta - before


@functools.cache
def full_guard() -> sp.Expr:
    """The guard on the full state: theta_st - phi - alpha/2 (on the constraint, `guard`)."""
    return guard().subs(theta, theta_st)


def _impact_states() -> tuple[tuple, tuple, sp.Matrix, list, list]:
    """Pre- and post-impact coordinates (legs swapped), the contact point and the mass lists."""
    q_pre, q_post = Q, (theta_sw, theta_st)
    contact = compass.swing_foot(q_pre)
    return q_pre, q_post, contact, compass.points(q_pre), compass.points(q_post)


@functools.cache
def full_reset() -> sp.Matrix:
    """x+ from any pre-impact full state, with the impulsive hip torque that puts the walker on the constraint.

    Over the instant, the ground's impulse acts at the new stance foot and the hip's impulse is
    internal, so the whole walker's angular momentum about the new stance foot is conserved
    whatever the hip does; the hip impulse is what makes the post-impact velocities satisfy
    dh/dt = 0. Those two equations give (thd_st+, thd_sw+). The legs swap roles.
    """
    w = sp.symbols("w_st w_sw", real=True)
    q_pre, q_post, contact, pre, post = _impact_states()
    whole = momentum(post, q_post, w, sp.zeros(2, 1)) - momentum(pre, q_pre, QD, contact)
    # dh/dt = 0 after the impact, solved for the swing velocity, then the momentum for the stance one.
    (w_sw,) = sp.solve(compass.velocity(sp.Matrix([constraint()]), Q, w)[0], w[1])
    (w_st,) = sp.solve(sp.expand(whole.subs(w[1], w_sw)), w[0])
    w_st = sp.cancel(w_st)
    return sp.Matrix([*q_post, w_st, w_sw.subs(w[0], w_st)])


def _at_constrained_impact(expr):
    """`expr` at the pre-impact state on the constraint in the impact posture, stance velocity thd_minus."""
    before, _ = impact_posture()
    on = {k: v.subs({theta: before, thd: thd_minus}) for k, v in on_constraint().items()}
    return expr.subs(on)


@functools.cache
def constrained_impact_ratio() -> sp.Expr:
    """xi = thd+/thd-: the stance velocity's jump with the impulsive hip torque (the constraint kept).

    The full reset at the constrained pre-impact state; raises unless the post-impact velocities
    keep dh/dt = 0 (they must, by construction).
    """
    post = _at_constrained_impact(full_reset())
    if sp.simplify(post[2] + post[3]) != 0:
        raise RuntimeError("constrained impact does not keep thd_st + thd_sw = 0")
    return sp.simplify(sp.expand_trig(post[2] / thd_minus))


@functools.cache
def hip_impulse_ratio() -> sp.Expr:
    """The hip's angular impulse on the trailing leg at the constrained impact, divided by thd-.

    The change of the trailing leg's (old stance, new swing) angular momentum about the hip, whose
    only impulse is the hip's (clockwise positive: tau_hip's sense on the new swing leg).
    """
    q_pre, q_post, _, pre, post = _impact_states()
    xi = constrained_impact_ratio()
    w = (xi * thd_minus, -xi * thd_minus)
    change = momentum(post[2:], q_post, w, post[1][1]) - momentum(pre[:1], q_pre, QD, pre[1][1])
    return sp.simplify(sp.expand_trig(_at_constrained_impact(change) / thd_minus))


@functools.cache
def passive_impact_ratio() -> sp.Matrix:
    """(thd_st+/thd-, thd_sw+/thd-) with a passive hip: the compass gait's heelstrike at the constrained pre-state.

    Angular momentum of the whole walker about the new foot and of the trailing leg about the hip,
    both conserved (walkers/compass_gait/derivation/model.impact). The two ratios do not sum to 0:
    the constraint is broken after the impact (the difference is `passive_constraint_break`).
    """
    post = _at_constrained_impact(compass.impact())
    return sp.Matrix([sp.simplify(sp.expand_trig(post[k] / thd_minus)) for k in (2, 3)])


@functools.cache
def passive_constraint_break() -> sp.Expr:
    """(dh/dt)+ / thd- after a passive-hip impact: the sum of the two passive ratios (nonzero)."""
    ratio = passive_impact_ratio()
    return sp.simplify(ratio[0] + ratio[1])


@functools.cache
def reset() -> sp.Matrix:
    """(theta, thd)+ of the zero dynamics: theta+ = 2 phi - theta- (the old swing leg), thd+ = xi thd-."""
    return sp.Matrix([on_constraint()[theta_sw], constrained_impact_ratio() * thd])
