"""The compass gait with a torsional hip spring, derived: what is particular to it is its point
masses and its energies; the equations of motion, the heelstrike impact and the heelstrike test
are the derivation base's (derivations/lagrangian.py).

Coordinates and signs are walkers/compass_gait's (symbols.py). The spring acts between the legs
with rest angle 0, so it adds V_k = k/2 (theta_st - theta_sw)^2 to gravity's potential; its
force is finite, so it does not enter the impact.
"""
from __future__ import annotations

import functools

import sympy as sp

from derivations import lagrangian as base
from walkers.compass_hip_spring.derivation.symbols import a, b, g, k, l, m, m_h, phi, thd_st, thd_sw, theta_st, theta_sw

# The generalised coordinates and velocities, as state symbols.
Q = (theta_st, theta_sw)
QD = (thd_st, thd_sw)
# Gravity's acceleration: vertical, so the slope enters the guard only.
GRAVITY = sp.Matrix([0, -g])


def _up(angle: sp.Expr) -> sp.Matrix:
    """The unit foot-to-hip direction of a leg at `angle` from the vertical, positive towards +x."""
    return sp.Matrix([sp.sin(angle), sp.cos(angle)])


def points(q: tuple[sp.Expr, sp.Expr]) -> tuple[tuple[sp.Expr, sp.Matrix], ...]:
    """The point masses (mass, position), the stance foot at the origin, in the base's order:
    stance leg's mass m at a from its foot, the hip's m_h, the swing leg's m at b from the hip."""
    hip = l * _up(q[0])
    return ((m, a * _up(q[0])), (m_h, hip), (m, hip - b * _up(q[1])))


def swing_foot(q: tuple[sp.Expr, sp.Expr]) -> sp.Matrix:
    """The swing foot's position relative to the stance foot."""
    return l * _up(q[0]) - l * _up(q[1])


def kinetic() -> sp.Expr:
    """T of the three point masses, the stance foot a pivot (no slip)."""
    return base.kinetic_energy(points(Q), Q, QD)


def potential() -> sp.Expr:
    """V = gravity's potential of the point masses + the hip spring's k/2 (theta_st - theta_sw)^2."""
    return base.gravity_potential(points(Q), GRAVITY) + k * (theta_st - theta_sw) ** 2 / 2


@functools.cache
def flow() -> sp.Matrix:
    """xdot = f(x): the velocities, then the accelerations of Euler-Lagrange on L = T - V."""
    mass_matrix, rhs = base.euler_lagrange(base.lagrangian(kinetic(), potential()), Q, QD)
    return sp.Matrix([*QD, *base.accelerations(mass_matrix.applyfunc(sp.factor), rhs.applyfunc(sp.factor))])


@functools.cache
def energy() -> sp.Expr:
    """T + V, conserved by the flow (no input, no friction)."""
    return base.energy(kinetic(), potential())


@functools.cache
def guard() -> sp.Expr:
    """h(x) = theta_st + theta_sw - 2 phi: the factor of the swing foot's height above the slope,
    l [cos(theta_st - phi) - cos(theta_sw - phi)] = 2 l sin(h/2) sin((theta_sw - theta_st)/2),
    that vanishes at heelstrike (the other factor vanishes at the mid-stance scuff, ignored)."""
    return theta_st + theta_sw - 2 * phi


@functools.cache
def heelstrike_condition() -> sp.Expr:
    """> 0 exactly at a true heelstrike zero of the guard: the swing foot ahead along the slope and
    moving towards it, min(ahead / l, approach / sqrt(g l)), both dimensionless."""
    height = sp.simplify(swing_foot(Q).dot(sp.Matrix([sp.sin(phi), sp.cos(phi)])))
    ahead = sp.simplify(swing_foot(Q).dot(sp.Matrix([sp.cos(phi), -sp.sin(phi)])))
    return base.heelstrike_condition(ahead / l, base.approach(height, Q, QD) / sp.sqrt(g * l))


@functools.cache
def impact() -> sp.Matrix:
    """x+ = R(x-): the legs swap (theta_st+ = theta_sw-, theta_sw+ = theta_st-) and the velocities
    jump by the base's conservation of angular momentum."""
    q_post = (theta_sw, theta_st)
    return sp.Matrix([*q_post, *base.heelstrike(points, Q, QD, q_post, swing_foot(Q))])
