"""The semi-passive compass gait, derived: walkers/compass_gait's Lagrangian and Euler-Lagrange
equations with the ankle torque's generalised force, and compass_gait's guard, heelstrike
condition, impact and energy, reused (the torque is finite, so it does not change the impulsive
impact).

With the ankle torque u of the ground on the stance leg (symbols.py), the virtual work is
u d theta_st: the generalised force is (u, 0) in (theta_st, theta_sw), and Euler-Lagrange reads
M(q) qdd = rhs(q, qd) + (u, 0).
"""
from __future__ import annotations

import functools

import sympy as sp

from derivations import lagrangian as lagrangian_base
from walkers.compass_gait.derivation import model as compass
from walkers.semi_passive_compass.derivation.symbols import thd_st, theta_st, u

Q, QD = compass.Q, compass.QD


@functools.cache
def generalised_force() -> sp.Matrix:
    """(Q_st, Q_sw) of the ankle torque: it turns the stance leg's absolute angle theta_st against
    the ground, so its virtual work is u d theta_st and Q = u (d theta_st / dq)^T."""
    return sp.Matrix([theta_st]).jacobian(sp.Matrix(Q)).T * u


@functools.cache
def accelerations() -> sp.Matrix:
    """(thdd_st, thdd_sw) of M(q) qdd = rhs(q, qd) + Q(u), by an exact LU solve."""
    mass_matrix, rhs = compass.equations_of_motion()
    return lagrangian_base.accelerations(mass_matrix, rhs + generalised_force())


@functools.cache
def flow() -> sp.Matrix:
    """xdot = f(x, u): the velocities, then the accelerations with the torque."""
    return sp.Matrix([*QD, *accelerations()])


@functools.cache
def torque_power() -> sp.Expr:
    """dE/dt along the flow: the torque's power u thd_st (the energy balance's integrand)."""
    return u * thd_st


@functools.cache
def energy_rate_residual() -> sp.Expr:
    """dE/dt - u thd_st along the flow, which must vanish identically (the torque is the only
    non-conservative force): a check of the generalised force, simplified to 0 by derive."""
    E = compass.energy()
    x = (*Q, *QD)
    rate = sum((sp.diff(E, s) * fs for s, fs in zip(x, flow())), sp.Integer(0))
    return sp.simplify(rate - torque_power())


guard = compass.guard
heelstrike_condition = compass.heelstrike_condition
impact = compass.impact
energy = compass.energy

