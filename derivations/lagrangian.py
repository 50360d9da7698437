"""The derivation base of the planar point-mass walkers: the Lagrangian from the point masses, the
equations of motion by Euler-Lagrange, the heelstrike impact by conservation of angular momentum
and the heelstrike test at the guard's zeros. It knows no walker: a walker's derivation
(walkers/<name>/derivation/model.py) gives its coordinates, its point masses (mass, position as a
function of the coordinates), its potential energy and its guard, and calls these.

A walker's point masses come in one order, the one `heelstrike` relies on: the stance leg's
masses, the hip, then the swing leg's masses (as many as the stance leg's), the stance foot at
the origin. The legs swap at heelstrike, so the stance leg's masses before the impact are the
swing leg's after it.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence

import sympy as sp

#: A walker's point masses: (mass, position) for each, positions as functions of the coordinates.
PointMasses = Sequence[tuple[sp.Expr, sp.Matrix]]


def cross(r: sp.Matrix, v: sp.Matrix) -> sp.Expr:
    """The planar cross product r x v (its z component): the moment of v about the origin of r."""
    return r[0] * v[1] - r[1] * v[0]


def tidy(expr: sp.Expr) -> sp.Expr:
    """A rational function of the state, cancelled and with trigonometric products gathered into
    functions of the angle differences (cheaper than simplify, and as short here)."""
    return sp.factor(sp.trigsimp(sp.cancel(expr)))


def velocity(position: sp.Matrix, q: Sequence[sp.Expr], qd: Sequence[sp.Expr]) -> sp.Matrix:
    """d/dt of a position that depends on the coordinates q only: its Jacobian times qd."""
    return position.jacobian(sp.Matrix(q)) * sp.Matrix(qd)


def solve_linear(equations: Sequence[sp.Expr], unknowns: Sequence[sp.Symbol]) -> sp.Matrix:
    """The unknowns of equations linear in them (each expression = 0), by an exact LU solve of the
    factored matrix and right-hand side (shorter pivots), each entry then `tidy`."""
    matrix, rhs = sp.linear_eq_to_matrix([sp.trigsimp(sp.expand(e)) for e in equations], unknowns)
    return matrix.applyfunc(sp.factor).LUsolve(rhs.applyfunc(sp.factor)).applyfunc(tidy)


def kinetic_energy(masses: PointMasses, q: Sequence[sp.Expr], qd: Sequence[sp.Expr]) -> sp.Expr:
    """T = sum of m |v|^2 / 2 over the point masses, the velocities by `velocity`."""
    return sum((mass * velocity(r, q, qd).dot(velocity(r, q, qd)) / 2 for mass, r in masses), sp.Integer(0))


def gravity_potential(masses: PointMasses, gravity: sp.Matrix) -> sp.Expr:
    """V = -sum of m gravity . r: the potential of a uniform gravity field (gravity the
    acceleration vector in the walker's frame: (0, -g) upright, (g sin gamma, -g cos gamma) in a
    slope's frame)."""
    return sum((-mass * gravity.dot(r) for mass, r in masses), sp.Integer(0))


def lagrangian(kinetic: sp.Expr, potential: sp.Expr) -> sp.Expr:
    """L = T - V, expanded and with its trigonometric products gathered."""
    return sp.trigsimp(sp.expand(kinetic - potential))


def energy(kinetic: sp.Expr, potential: sp.Expr) -> sp.Expr:
    """E = T + V, expanded and with its trigonometric products gathered (the flow conserves it
    where the walker has no input and no friction)."""
    return sp.trigsimp(sp.expand(kinetic + potential))


def euler_lagrange(L: sp.Expr, q: Sequence[sp.Symbol], qd: Sequence[sp.Symbol]) -> tuple[sp.Matrix, sp.Matrix]:
    """(mass matrix, right-hand side) of Euler-Lagrange, d/dt dL/dqd - dL/dq = 0, written as
    M(q) qdd = rhs(q, qd): the total time derivative is taken by the chain rule over (q, qd), each
    row expanded and its trigonometric products gathered, then read as linear in qdd."""
    qdd = sp.symbols(f"qdd_0:{len(q)}", real=True)
    rows = []
    for qi, qdi in zip(q, qd):
        p = sp.diff(L, qdi)
        dp_dt = sum((sp.diff(p, qj) * qdj + sp.diff(p, qdj) * qddj for qj, qdj, qddj in zip(q, qd, qdd)),
                    sp.Integer(0))
        rows.append(sp.trigsimp(sp.expand(dp_dt - sp.diff(L, qi))))
    return sp.linear_eq_to_matrix(rows, qdd)


def accelerations(mass_matrix: sp.Matrix, rhs: sp.Matrix) -> sp.Matrix:
    """qdd = M^-1 rhs by an exact LU solve (M is positive definite for positive masses), each entry `tidy`."""
    return mass_matrix.LUsolve(rhs).applyfunc(tidy)


def angular_momentum(masses: PointMasses, q: Sequence[sp.Expr], qd: Sequence[sp.Expr], about: sp.Matrix) -> sp.Expr:
    """The point masses' angular momentum about a point (counter-clockwise positive)."""
    return sum((mass * cross(r - about, velocity(r, q, qd)) for mass, r in masses), sp.Integer(0))


def heelstrike(points: Callable[[Sequence[sp.Expr]], PointMasses], q: Sequence[sp.Symbol],
               qd: Sequence[sp.Symbol], q_post: Sequence[sp.Expr], contact: sp.Matrix) -> tuple[sp.Expr, ...]:
    """The post-impact velocities qd+ of a two-legged walker's heelstrike, by conservation of
    angular momentum over the instantaneous impact (positions fixed, gravity and springs finite).

    The impulse acts at the new stance foot (`contact`, the old swing foot, which sticks) and the
    old stance foot lifts off without one, so two momenta are conserved:
    - the whole walker's about the new stance foot (the ground's impulse acts there);
    - the trailing leg's (old stance, new swing) about the hip, the only impulse on it being the
      hip's (the hip moves, but v_hip x p integrates to 0 over an instant).
    `points(q)` lists the masses stance leg, hip, swing leg (the module's order); q_post are the
    coordinates just after the impact as expressions of q (the legs swapped), in whose frame the
    new stance foot is the origin. Returns qd+ in q's order. The two laws fix two velocities: the
    walker has two coordinates, one per leg.
    """
    if len(q) != 2 or len(qd) != 2 or len(q_post) != 2:
        raise ValueError("heelstrike: a two-legged walker has two coordinates and two velocities (one per "
                         f"leg), got q = {tuple(q)}, qd = {tuple(qd)}, q_post = {tuple(q_post)}")
    w = sp.symbols(f"w_0:{len(q)}", real=True)        # the unknowns qd+
    pre = points(q)
    leg = (len(pre) - 1) // 2                         # the masses of one leg
    hip_pre = pre[leg][1]
    # The momenta after the impact are written in fresh coordinates, whose rates are w, then
    # evaluated at q_post.
    fresh = sp.symbols(f"q_post_0:{len(q)}", real=True)
    at_post = dict(zip(fresh, q_post))
    post = points(fresh)
    whole_post = angular_momentum(post, fresh, w, sp.zeros(2, 1)).subs(at_post)
    trailing_post = angular_momentum(post[leg + 1:], fresh, w, points(q_post)[leg][1]).subs(at_post)
    whole = whole_post - angular_momentum(pre, q, qd, contact)
    # The old stance leg's masses pre[:leg] are the new swing leg's post[leg + 1:].
    trailing = trailing_post - angular_momentum(pre[:leg], q, qd, hip_pre)
    return tuple(solve_linear([whole, trailing], w))


def approach(height: sp.Expr, q: Sequence[sp.Symbol], qd: Sequence[sp.Symbol]) -> sp.Expr:
    """-d height/dt: the rate at which the swing foot approaches the ground (positive moving towards it)."""
    return -velocity(sp.Matrix([height]), q, qd)[0]


def heelstrike_condition(ahead: sp.Expr, approaching: sp.Expr) -> sp.Expr:
    """> 0 exactly at a true heelstrike zero of the guard: min(ahead, approaching), the swing foot
    ahead of the stance foot and moving towards the ground (each made dimensionless by the caller,
    where the walker has units). At the guard's other zeros it is <= 0: at a step's start and at a
    mid-stance scuff the foot is behind or leaves the ground; with the legs together ahead = 0."""
    return sp.Min(ahead, approaching)
