"""The `full` variant of the constrained compass biped: the four-state closed loop, derived from the
two-degree-of-freedom equations of model.py.

- The hip holds the mirror constraint by computed torque (input-output linearisation) on the
  output y = theta_st + theta_sw - 2 phi (model.constraint): tau_hip is solved from the flow's
  y'' = thdd_st + thdd_sw so that y'' = -Kp y - Kd y' (`closed_loop_hip_torque`). On the
  constraint (y = y' = 0) it is the hip torque of the zero dynamics (model.hip_torque, a test
  checks it), so the constraint manifold is invariant and the closed loop there IS the zero
  dynamics; off it, y decays by the gains. The same law, after a passive-hip impact that breaks
  the constraint, is Asano's output-following control that re-establishes it during the stance.
- The ankle torque u enters as in model.generalised_forces.
- The impacts: with the impulsive hip torque that keeps the constraint (model.full_reset) and
  with a passive hip (the compass gait's heelstrike, walkers/compass_gait model.impact).
- What the reduction does not see, each a function of the full state: the hip torque, the hip's
  impulse at the constrained impact, the ground reaction at the stance foot and the swing foot's
  height above the slope.

The impact is the guard model.full_guard, theta_st = phi + alpha/2 (the posture the constraint
fixes), rising. On the constraint the swing foot is on the slope at every instant
(model.swing_foot_height_on_constraint): the swing foot's scuff along the stance is ignored, the
standard compass gait's assumption (the foot is taken to be retracted, e.g. by a prismatic knee or
foot, and placed at the impact posture), and the impact is where the inter-leg angle reaches alpha.
"""
from __future__ import annotations

import functools

import sympy as sp

from walkers.compass_gait.derivation import model as compass
from walkers.compass_posture.derivation import model
from walkers.compass_posture.derivation.symbols import (
    Kd,
    Kp,
    a,
    b,
    g,
    phi,
    tau_hip,
    thd_st,
    thd_sw,
    thdd_st,
    thdd_sw,
    theta_st,
    theta_sw,
)

Q, QD = model.Q, model.QD


@functools.cache
def output() -> tuple[sp.Expr, sp.Expr]:
    """(y, y'): the constraint's value theta_st + theta_sw - 2 phi and its time derivative."""
    y = model.constraint()
    return y, compass.velocity(sp.Matrix([y]), Q, QD)[0]


@functools.cache
def closed_loop_hip_torque() -> sp.Expr:
    """tau_hip(x, u, Kp, Kd) with y'' = -Kp y - Kd y' (computed torque on the two-DOF flow).

    y is linear in q, so y'' = thdd_st + thdd_sw, affine in tau_hip: y'' = c0 + c1 tau_hip with
    c1 = (1, 1) M^-1 (-1, 1)^T, which is nonzero (M positive definite, (1, 1) and (-1, 1)
    independent), checked here.
    """
    y, yd = output()
    acc = model.full_accelerations()
    ydd = acc[0] + acc[1]
    c1 = sp.factor(sp.cancel(sp.diff(ydd, tau_hip)))
    if c1 == 0 or c1.has(tau_hip):
        raise RuntimeError(f"the hip torque does not enter y'' affinely with a nonzero gain: {c1}")
    c0 = sp.factor(sp.cancel(ydd.subs(tau_hip, 0)))
    return sp.factor(sp.cancel((-Kp * y - Kd * yd - c0) / c1))


@functools.cache
def closed_loop_flow() -> sp.Matrix:
    """xdot = f(x, u, Kp, Kd): model.full_flow with the computed hip torque."""
    return model.full_flow().subs(tau_hip, closed_loop_hip_torque())


@functools.cache
def heelstrike_condition() -> sp.Expr:
    """> 0 where the guard theta_st - phi - alpha/2 rises through 0: d(guard)/dt = thd_st, per sqrt(g/l)."""
    return thd_st * sp.sqrt((a + b) / g)


@functools.cache
def passive_reset() -> sp.Matrix:
    """x+ with a passive hip: the compass gait's heelstrike (whole-walker momentum about the new
    foot, trailing leg's about the hip), which breaks the constraint's velocity (model.passive_constraint_break)."""
    return compass.impact()


@functools.cache
def hip_impulse() -> sp.Expr:
    """The hip's angular impulse [N m s] on the trailing leg at the constrained impact, from any pre-impact state.

    The trailing leg (old stance, new swing) gets only the hip's impulse, so it is the change of
    that leg's angular momentum about the hip under model.full_reset (clockwise positive, the
    sense of tau_hip on the new swing leg); on the constraint it is model.hip_impulse_ratio thd-.
    """
    q_pre, q_post, _, pre, post = model._impact_states()
    w = tuple(model.full_reset()[2:4])
    change = (model.momentum(post[2:], q_post, w, post[1][1]) - model.momentum(pre[:1], q_pre, QD, pre[1][1]))
    return sp.simplify(change)


@functools.cache
def ground_reaction() -> sp.Matrix:
    """(F_t, F_n) [N]: the ground's force on the stance foot along the slope (downhill) and along its
    normal, as a function of the state and the accelerations (thdd_st, thdd_sw).

    Only gravity and the ground act on the walker from outside (the hip torque is internal, the
    ankle torque a couple), so F = sum m_i a_i + (sum m_i) g e_y, a_i the masses' accelerations.
    Downhill t = (cos phi, -sin phi), normal n = (sin phi, cos phi). rimless evaluates it at the
    closed-loop flow's accelerations (kept as inputs, not substituted, so the expression stays short).
    """
    qdd = (thdd_st, thdd_sw)
    force = sp.zeros(2, 1)
    for mass, r in compass.points(Q):
        v = compass.velocity(r, Q, QD)
        acc = v.jacobian(sp.Matrix([*Q, *QD])) * sp.Matrix([*QD, *qdd])
        force += mass * (acc + sp.Matrix([0, g]))
    tangent, normal = sp.Matrix([sp.cos(phi), -sp.sin(phi)]), sp.Matrix([sp.sin(phi), sp.cos(phi)])
    return sp.Matrix([sp.trigsimp(sp.expand(force.dot(tangent))), sp.trigsimp(sp.expand(force.dot(normal)))])


@functools.cache
def swing_foot_height() -> sp.Expr:
    """The swing foot's height above the slope [m] (walkers/compass_gait): 0 on the constraint, negative below the slope."""
    return compass.swing_foot_height()


__all__ = ["closed_loop_flow", "closed_loop_hip_torque", "ground_reaction", "heelstrike_condition", "hip_impulse",
           "output", "passive_reset", "swing_foot_height"]
_ = theta_st, theta_sw, thd_sw, Kp, Kd
