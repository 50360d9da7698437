"""The linearised compass gait (Asano's reference [5]: the paper's method carried to two degrees
of freedom), derived from model.py's equations of motion, never typed from a paper.

Linearisation point: the upright stance at rest, x_e = (theta_st, theta_sw, thd_st, thd_sw) =
(0, 0, 0, 0), both legs vertical. It is an equilibrium of the nonlinear flow (f(x_e) = 0,
`affine_term`), so the first-order model is x' = f(x_e) + A (x - x_e) = A x with no constant
input: gravity is vertical in these absolute coordinates, so the slope does not enter the flow at
all (model.lagrangian) and there is no "slope term" to keep; the slope enters only through the
guard, which is already linear in the state (model.guard: theta_st + theta_sw - 2 phi), so the
linear model's guard is the nonlinear one, exactly. What the linearisation drops: the
configuration dependence of the mass matrix (M(q) -> M0 = M(0)), the velocity-squared
(centripetal) terms and gravity's terms of order theta^3.

A = df/dx at x_e has the block form [[0, I], [K, 0]] (`stiffness`, K = M0^-1 G, G gravity's
Hessian), and det K < 0 for every positive parameter (`stiffness_determinant_sign`): K has one
positive eigenvalue mu_p (the inverted stance leg) and one negative mu_m (the hanging swing leg),
so A's eigenvalues are +-omega_1 = +-sqrt(mu_p) and +-i omega_2, omega_2 = sqrt(-mu_m). The flow
e^{At} is written by Sylvester's formula over K's eigenvalues (its eigen-decomposition, the two
projectors (K - mu I)/(mu' - mu)):

    C(t) = [(K - mu_m I) cosh(omega_1 t) - (K - mu_p I) cos(omega_2 t)] / (mu_p - mu_m)
    S(t) = [(K - mu_m I) sinh(omega_1 t)/omega_1 - (K - mu_p I) sin(omega_2 t)/omega_2] / (mu_p - mu_m)
    e^{At} = [[C, S], [K S, C]],   x(t) = e^{At} x0  (+ the integral of e^{A(t-s)} b, b = f(x_e) = 0)

(C = cosh(sqrt(K) t) and S = sinh(sqrt(K) t)/sqrt(K) as power series in K; tests check it
against SymPy's own Matrix.exp, mpmath's expm at 40 digits and CVODES on A x.)

The step of the linear walker (walker.toml [variant.linear]): this flow, the nonlinear guard (it
is linear already) and the nonlinear heelstrike reset (model.impact), applied at the linear
flow's pre-impact state. The reset is not linearised: with the guard exact already, keeping
the impact (where the walker loses its energy) exact makes the linear walker differ from the
nonlinear one in its stance flow only, so the comparison of their eigenvalues measures the
flow's linearisation alone; and the impact is far from the linearisation point (the legs
alpha = 0.31 to 0.60 rad apart over the slopes 0.01 to 0.07 rad, where cos(alpha) is 5 to 17 %
below its upright value 1).
"""
from __future__ import annotations

import functools

import sympy as sp

from walkers.compass_gait.derivation import model, symbols
from walkers.compass_gait.derivation.symbols import STATE, t

# The linearisation point: the upright stance at rest.
EQUILIBRIUM = {s: sp.Integer(0) for s in STATE}


@functools.cache
def affine_term() -> sp.Matrix:
    """b = f(x_e), the nonlinear flow at the upright stance: zero (an equilibrium), so the linear
    model has no constant input."""
    return model.flow().subs(EQUILIBRIUM).applyfunc(sp.simplify)


@functools.cache
def system_matrix() -> sp.Matrix:
    """A = df/dx at the upright stance, from model.flow() by differentiation."""
    return model.flow().jacobian(sp.Matrix(STATE)).subs(EQUILIBRIUM).applyfunc(sp.factor)


@functools.cache
def stiffness() -> sp.Matrix:
    """K = M0^-1 G, A's lower-left block (its other blocks are checked to be 0, I and 0)."""
    A = system_matrix()
    if A[:2, :2] != sp.zeros(2, 2) or A[:2, 2:] != sp.eye(2) or A[2:, 2:] != sp.zeros(2, 2):
        raise ValueError(f"the linearised flow is not of the form [[0, I], [K, 0]]: {A}")
    return A[2:, :2]


@functools.cache
def stiffness_determinant_sign() -> int:
    """The sign of det K, proved for every positive parameter: det K is a ratio of products of
    positive symbols times -1, which SymPy's assumptions decide."""
    det = sp.factor(stiffness().det())
    if det.is_negative:
        return -1
    raise ValueError(f"det K = {det} is not provably negative for positive parameters")


@functools.cache
def eigenvalues() -> tuple[sp.Expr, sp.Expr]:
    """(mu_p, mu_m), K's eigenvalues, mu_p > 0 > mu_m: (tr K +- sqrt(tr^2 - 4 det K)) / 2."""
    stiffness_determinant_sign()
    K = stiffness()
    tr, det = sp.factor(K.trace()), sp.factor(K.det())
    root = sp.sqrt(sp.factor(tr**2 - 4 * det))
    return (tr + root) / 2, (tr - root) / 2


@functools.cache
def frequencies() -> tuple[sp.Expr, sp.Expr]:
    """(omega_1, omega_2): A's eigenvalues are +-omega_1 (real) and +-i omega_2."""
    mu_p, mu_m = eigenvalues()
    return sp.sqrt(mu_p), sp.sqrt(-mu_m)


def intermediates() -> dict[sp.Symbol, sp.Expr]:
    """The intermediate symbols of the closed form (symbols.LINEAR_INTERMEDIATES) and their values
    in the parameters: K's entries, mu_p, mu_m, omega_1, omega_2."""
    K = stiffness()
    mu_p, mu_m = eigenvalues()
    w1, w2 = frequencies()
    values = (K[0, 0], K[0, 1], K[1, 0], K[1, 1], mu_p, mu_m, w1, w2)
    return dict(zip(symbols.LINEAR_INTERMEDIATES, values))


def blocks(time: sp.Expr) -> tuple[sp.Matrix, sp.Matrix]:
    """(C(time), S(time)) of Sylvester's formula (the module's docstring), in the intermediate symbols."""
    K = sp.Matrix([[symbols.K_11, symbols.K_12], [symbols.K_21, symbols.K_22]])
    mu_p, mu_m, w1, w2 = symbols.mu_p, symbols.mu_m, symbols.omega_1, symbols.omega_2
    eye = sp.eye(2)
    P, N = (K - mu_m * eye) / (mu_p - mu_m), (K - mu_p * eye) / (mu_p - mu_m)
    C = P * sp.cosh(w1 * time) - N * sp.cos(w2 * time)
    S = P * sp.sinh(w1 * time) / w1 - N * sp.sin(w2 * time) / w2
    return C, S


def transition(time: sp.Expr) -> sp.Matrix:
    """e^{A time}, 4 x 4, in closed form: [[C, S], [K S, C]], in the intermediate symbols
    (substitute `intermediates()` for its value in the parameters)."""
    C, S = blocks(time)
    K = sp.Matrix([[symbols.K_11, symbols.K_12], [symbols.K_21, symbols.K_22]])
    return sp.Matrix(sp.BlockMatrix([[C, S], [K * S, C]]))


@functools.cache
def linear_flow() -> sp.Matrix:
    """x' = A x + b (b = 0): the linearised stance flow, in the parameters."""
    if affine_term() != sp.zeros(4, 1):
        raise ValueError(f"the upright stance is not an equilibrium: f(x_e) = {affine_term()}")
    return system_matrix() * sp.Matrix(STATE) + affine_term()


@functools.cache
def linear_flow_closed_form() -> sp.Matrix:
    """x(t) = e^{At} x0 (x0 the state symbols, t the time since the step's start), in the
    intermediate symbols."""
    linear_flow()          # b = 0 checked: no integral term
    return transition(t) * sp.Matrix(STATE)
