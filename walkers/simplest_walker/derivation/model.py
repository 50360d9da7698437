"""Garcia's simplest walker, derived: the point-mass walker with hip mass M and a mass m at each
foot (g = l = 1), its Lagrangian, Euler-Lagrange and the heelstrike impact by conservation of
angular momentum, each at finite beta = m/M, then the limit beta -> 0 taken by SymPy.

Coordinates are Garcia's (symbols.py). The walker is written in the slope's frame, so the slope
enters through gravity, (sin gamma, -cos gamma). Every energy and momentum is divided by M, so
the hip has mass 1 and each foot beta. Nothing here is typed from the paper: paper.py holds the
printed equations, and the tests compare them with these.
"""
from __future__ import annotations

import functools

import sympy as sp

from derivations import lagrangian as base
from walkers.simplest_walker.derivation.symbols import beta, gamma, phi, phid, thd, theta

Q = (theta, phi)
QD = (thd, phid)
GRAVITY = sp.Matrix([sp.sin(gamma), -sp.cos(gamma)])   # g = 1, in the slope's frame


def hip(q: tuple[sp.Expr, sp.Expr]) -> sp.Matrix:
    """The hip relative to the stance foot: one leg length (l = 1) up the stance leg."""
    return sp.Matrix([-sp.sin(q[0]), sp.cos(q[0])])


def swing_foot(q: tuple[sp.Expr, sp.Expr]) -> sp.Matrix:
    """The swing foot relative to the stance foot: down the swing leg, at theta - phi from the normal."""
    return hip(q) + sp.Matrix([sp.sin(q[0] - q[1]), -sp.cos(q[0] - q[1])])


def points(q: tuple[sp.Expr, sp.Expr]) -> tuple[tuple[sp.Expr, sp.Matrix], ...]:
    """The point masses (mass / M, position) for q = (theta, phi), the stance foot at the origin:
    stance foot, hip, swing foot. The stance foot's mass never moves during a step, but it is
    the new swing foot after an impact."""
    return ((beta, sp.zeros(2, 1)), (sp.Integer(1), hip(q)), (beta, swing_foot(q)))


def _kinetic() -> sp.Expr:
    return base.kinetic_energy(points(Q), Q, QD)


def _potential() -> sp.Expr:
    return base.gravity_potential(points(Q), GRAVITY)


@functools.cache
def lagrangian() -> sp.Expr:
    """L/M = (T - V)/M of the finite-foot-mass walker, the stance foot a pivot (no slip)."""
    return base.lagrangian(_kinetic(), _potential())


@functools.cache
def accelerations_finite() -> sp.Matrix:
    """(thetadd, phidd) at finite beta: Euler-Lagrange, d/dt dL/dqd - dL/dq = 0, solved exactly.

    The total time derivative is taken by the chain rule over (q, qd); the mass matrix is
    [[1 + O(beta), O(beta)], [O(beta), beta]], so the solve keeps beta until the limit.
    """
    return base.accelerations(*base.euler_lagrange(lagrangian(), Q, QD))


def limit(expr: sp.Expr) -> sp.Expr:
    """The limit beta = m/M -> 0 (Garcia's simplest walker), by SymPy's limit."""
    return sp.trigsimp(sp.expand(sp.limit(expr, beta, 0)))


@functools.cache
def accelerations() -> sp.Matrix:
    """(thetadd, phidd) of the simplest walker: the finite-beta accelerations' limit beta -> 0."""
    return accelerations_finite().applyfunc(limit)


@functools.cache
def flow() -> sp.Matrix:
    """xdot = f(x) for x = (theta, thd, phi, phid): the velocities and the limit accelerations."""
    thdd, phidd = accelerations()
    return sp.Matrix([thd, thdd, phid, phidd])


@functools.cache
def energy() -> sp.Expr:
    """lim (T + V)/M as beta -> 0: the hip's energy, thd^2/2 + its height against gravity. The
    massless swing leg carries none, so this is what the limit flow conserves."""
    return limit(sp.expand(_kinetic() + _potential()))


@functools.cache
def guard() -> sp.Expr:
    """h(x) = phi - 2 theta, Garcia's heelstrike condition: the factor of the swing foot's height
    cos(theta) - cos(theta - phi) = 2 sin(h/2) sin(phi/2) that vanishes with the legs symmetric
    about the slope normal; the other factor vanishes with the legs together (the scuff). With the
    swing foot ahead (phi < 0) it is above the slope while h < 0, and reaches it as h rises
    through 0. It is the compass gait's theta_st + theta_sw - 2 phi in these coordinates.
    """
    return phi - 2 * theta


@functools.cache
def swing_foot_height() -> sp.Expr:
    """The swing foot's height above the slope (its normal coordinate)."""
    return swing_foot(Q)[1]


@functools.cache
def heelstrike_condition() -> sp.Expr:
    """> 0 exactly at a true heelstrike zero of the guard: the swing foot is ahead of the stance
    foot and moving towards the slope, min(ahead, -d height/dt). At the guard's other zeros it is
    <= 0: at the start of a step and where the swing leg passes the stance leg near mid-stance
    the foot is behind (ahead < 0) or leaves the ground; with the legs together ahead = 0. The
    swing foot's scuffing near mid-stance is ignored, as Garcia et al. do.
    """
    ahead = swing_foot(Q)[0]
    approaching = sp.trigsimp(sp.expand(base.approach(swing_foot_height(), Q, QD)))
    return base.heelstrike_condition(sp.trigsimp(ahead), approaching)


@functools.cache
def impact_finite() -> sp.Matrix:
    """x+ = R(x-) at finite beta: the legs swap, the velocities from conservation of angular momentum.

    Over the instantaneous impact (positions fixed, gravity finite) the impulse acts at the new
    stance foot (the old swing foot, which sticks) and the old stance foot lifts off without one:
    - the whole walker's angular momentum about the new stance foot is conserved;
    - so is the trailing leg's (old stance, new swing: its foot mass) about the hip, the only
      impulse on it being the hip's (the hip moves, but v_hip x p integrates to 0 over an instant).
    The new stance leg is the old swing leg, at theta - phi from the normal, and the new swing leg
    the old stance leg, so theta+ = theta - phi and phi+ = theta+ - theta = -phi.
    """
    q_post = (theta - phi, -phi)
    thd_post, phid_post = base.heelstrike(points, Q, QD, q_post, swing_foot(Q))
    # In the state's order (theta, thd, phi, phid).
    return sp.Matrix([q_post[0], thd_post, q_post[1], phid_post])


@functools.cache
def impact() -> sp.Matrix:
    """The simplest walker's reset: the finite-beta impact's limit beta -> 0, component by component.

    It holds at any state; on the guard phi = 2 theta it is Garcia's printed reset."""
    return impact_finite().applyfunc(limit)
