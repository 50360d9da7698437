"""The compass gait of Goswami, Thuilot & Espiau (1998), derived: its Lagrangian, the equations of
motion by Euler-Lagrange, and the heelstrike impact by conservation of angular momentum.

Coordinates and signs are those of symbols.py (Drake's CompassGaitContinuousState): x horizontal
in the walking direction (downhill), y vertical up, each leg's foot-to-hip direction at angle
theta from the vertical, positive towards +x. Nothing here is typed from a paper: every equation
comes from the point masses' positions below.
"""
from __future__ import annotations

import functools

import sympy as sp

from derivations import lagrangian as lagrangian_base
from walkers.compass_gait.derivation.symbols import a, b, g, l, m, m_h, phi, thd_st, thd_sw, theta_st, theta_sw

# The generalised coordinates and velocities, as state symbols.
Q = (theta_st, theta_sw)
QD = (thd_st, thd_sw)
# Gravity's acceleration: vertical, so the slope does not enter the Lagrangian (only the guard knows it).
GRAVITY = sp.Matrix([0, -g])

# The derivation base's tools, by the names the walkers built on this one use (compass_posture).
velocity = lagrangian_base.velocity
solve_linear = lagrangian_base.solve_linear


def _up(angle: sp.Expr) -> sp.Matrix:
    """The unit foot-to-hip direction of a leg at `angle` from the vertical, positive towards +x."""
    return sp.Matrix([sp.sin(angle), sp.cos(angle)])


def points(q: tuple[sp.Expr, sp.Expr]) -> tuple[tuple[sp.Expr, sp.Matrix], ...]:
    """The point masses (mass, position) for leg angles q = (stance, swing), the stance foot at the
    origin, in the base's order stance leg's mass, hip, swing leg's mass: Goswami's model, mass m at a
    from each foot (b from the hip) and m_h at the hip."""
    hip = l * _up(q[0])
    return ((m, a * _up(q[0])), (m_h, hip), (m, hip - b * _up(q[1])))


def swing_foot(q: tuple[sp.Expr, sp.Expr]) -> sp.Matrix:
    """The swing foot's position relative to the stance foot: hip, then one leg length down the swing leg."""
    return l * _up(q[0]) - l * _up(q[1])


def kinetic() -> sp.Expr:
    """T of the three point masses, the stance foot fixed (a pivot, no slip)."""
    return lagrangian_base.kinetic_energy(points(Q), Q, QD)


def potential() -> sp.Expr:
    """V of the three point masses in vertical gravity."""
    return lagrangian_base.gravity_potential(points(Q), GRAVITY)


@functools.cache
def lagrangian() -> sp.Expr:
    """L = T - V of the three point masses, the stance foot fixed (a pivot, no slip).

    Gravity is vertical, so the slope does not enter the Lagrangian: only the guard knows it.
    """
    return lagrangian_base.lagrangian(kinetic(), potential())


@functools.cache
def equations_of_motion() -> tuple[sp.Matrix, sp.Matrix]:
    """(mass matrix, right-hand side) of Euler-Lagrange (the base's), M(q) qdd = rhs(q, qd), each entry factored."""
    mass_matrix, rhs = lagrangian_base.euler_lagrange(lagrangian(), Q, QD)
    return mass_matrix.applyfunc(sp.factor), rhs.applyfunc(sp.factor)


@functools.cache
def accelerations() -> sp.Matrix:
    """(thdd_st, thdd_sw): the equations of motion solved for the accelerations (the 2x2 mass
    matrix is positive definite for positive masses and lengths, so the solve is exact)."""
    return lagrangian_base.accelerations(*equations_of_motion())


@functools.cache
def flow() -> sp.Matrix:
    """xdot = f(x): the velocities, then the accelerations of Euler-Lagrange."""
    return sp.Matrix([*QD, *accelerations()])


@functools.cache
def energy() -> sp.Expr:
    """T + V, the Lagrangian's kinetic plus potential energy (conserved by the flow: no input, no friction)."""
    return lagrangian_base.energy(kinetic(), potential())


@functools.cache
def swing_foot_height() -> sp.Expr:
    """The swing foot's height above the slope (along the slope normal (sin phi, cos phi), the
    stance foot on the slope): zero at every contact of the swing foot with the ground."""
    return sp.simplify(swing_foot(Q).dot(sp.Matrix([sp.sin(phi), sp.cos(phi)])))


@functools.cache
def swing_foot_ahead() -> sp.Expr:
    """The swing foot's position along the slope, downhill (cos phi, -sin phi), relative to the
    stance foot: positive where the swing foot leads."""
    return sp.simplify(swing_foot(Q).dot(sp.Matrix([sp.cos(phi), -sp.sin(phi)])))


@functools.cache
def guard() -> sp.Expr:
    """h(x) = theta_st + theta_sw - 2 phi, the factor of the swing foot's height that vanishes at heelstrike.

    The height is l [cos(theta_st - phi) - cos(theta_sw - phi)]
    = 2 l sin(h/2) sin((theta_sw - theta_st)/2): its other factor vanishes when the legs are
    together (the mid-stance scuff, which Goswami ignores), so the angle condition h = 0 is the
    heelstrike zero of the height without the scuff's. It is also Garcia's phi - 2 theta mapped
    into these coordinates (simplest_walker), and minus Drake's 2 slope - stance - swing. The
    swing foot approaches the ground ahead from above as h rises through 0.
    """
    return theta_st + theta_sw - 2 * phi


@functools.cache
def heelstrike_condition() -> sp.Expr:
    """> 0 exactly at a true heelstrike zero of the guard: the swing foot is ahead of the stance
    foot and moving towards the slope, min(ahead / l, -(d height/dt) / sqrt(g l)) (both
    dimensionless). At the guard's other zeros it is <= 0: at the start of a step and at a
    mid-stance scuff the foot is behind (ahead < 0) or leaves the ground (d height/dt > 0); with
    the legs together ahead = 0. Scuffing itself is ignored, as Goswami (and Garcia) do.
    """
    return lagrangian_base.heelstrike_condition(
        swing_foot_ahead() / l, lagrangian_base.approach(swing_foot_height(), Q, QD) / sp.sqrt(g * l))


@functools.cache
def impact() -> sp.Matrix:
    """x+ = R(x-): the legs swap roles and the velocities jump, from conservation of angular momentum.

    The impulse at the new stance foot (the old swing foot, which sticks) and the old stance foot's
    lift-off without impulse give two conservation laws over the instantaneous impact (positions
    fixed, gravity finite):
    - the whole walker's angular momentum about the new stance foot (the ground impulse acts there);
    - the trailing leg's (old stance, new swing) about the hip (the only impulse on it is the hip's).
    After the impact the new stance angle is the old swing angle and vice versa (the same legs,
    each angle that of its foot-to-hip direction).
    """
    q_post = (theta_sw, theta_st)
    return sp.Matrix([*q_post, *lagrangian_base.heelstrike(points, Q, QD, q_post, swing_foot(Q))])
