"""The linearised semi-passive compass gait and the paper's method on two degrees of freedom: the
transition of the state error over one step in closed form, with no numerical integration.

The linear model (Asano's reference [5]). About the upright stance at rest, x_e = 0, u = 0 (an
equilibrium of model.flow), the first-order model is

    x' = A x + B u,   A = [[0, I], [K, 0]],   B = [0; beta],   beta = M0^-1 (1, 0)^T,

A = df/dx and B = df/du at x_e, both by differentiation of model.flow (A is compass_gait's: the
torque enters the accelerations as M(q)^-1 (u, 0), whose x-derivative at u = 0 vanishes). So
M0 qdd = G0 q + (u, 0): the walker's nonlinear guard and heelstrike are kept, as compass_gait's
linear variant keeps them.

The flow with a piecewise-constant input. Over a phase of constant u the state augmented by the
input, z = (x, u), has z' = [[A, B], [0, 0]] z, whose flow is

    e^{[[A, B], [0, 0]] t} = [[e^{At}, Gamma(t)], [0, 1]],   Gamma(t) = int_0^t e^{As} ds B.

e^{At} = [[C, S], [K S, C]] by Sylvester's formula over K's eigenvalues mu_p > 0 > mu_m
(walkers/compass_gait/derivation/linear.py: cosh/sinh of omega_1 t for the inverted stance leg,
cos/sin of omega_2 t for the hanging swing leg), and with B = [0; beta]

    Gamma(t) = [I(t) beta; S(t) beta],
    I(t) = int_0^t S = [P (cosh(omega_1 t) - 1)/omega_1^2 + N (cos(omega_2 t) - 1)/omega_2^2],

P = (K - mu_m I)/(mu_p - mu_m), N = (K - mu_p I)/(mu_p - mu_m) the projectors of Sylvester's
formula (so S = P sinh(omega_1 t)/omega_1 - N sin(omega_2 t)/omega_2). A step from x0 is then, in
closed form, x1 = e^{A T_set} x0 + Gamma(T_set) u0 at the end of the torque, and
x- = e^{A tau} x1 after the free flow of duration tau, tau the root of the guard h(x-) = 0.

The transition of the state error over one step (the paper's Q-bar on 2 DOF). The switch at T_set
is at a fixed time, so it adds no saltation term: the flow's Jacobian over the stance is
e^{A tau} e^{A T_set}. The heelstrike's time depends on the state, which the guard's saltation
matrix accounts for, and the heelstrike's Jacobian follows:

    dP/dx0 = R_x(x-) [I - f(x-) h_x / (h_x f(x-))] e^{A tau} e^{A T_set},   f(x-) = A x-,

h_x = dh/dx (the guard is linear: theta_st + theta_sw - 2 phi) and R_x the Jacobian of
model.impact at x-. The only numerical steps left are the scalar root for tau and Newton for the
fixed point.
"""
from __future__ import annotations

import functools

import sympy as sp

from walkers.compass_gait.derivation import linear as compass_linear
from walkers.semi_passive_compass.derivation import model, symbols
from walkers.semi_passive_compass.derivation.symbols import PRE_IMPACT, STATE, t, t_set, tau, u, u0

# The linearisation point: the upright stance at rest, no torque.
EQUILIBRIUM = {**{s: sp.Integer(0) for s in STATE}, u: sp.Integer(0)}


@functools.cache
def affine_term() -> sp.Matrix:
    """f(x_e, 0): zero, the upright stance at rest is an equilibrium."""
    return model.flow().subs(EQUILIBRIUM).applyfunc(sp.simplify)


@functools.cache
def system_matrix() -> sp.Matrix:
    """A = df/dx at (x_e, 0), from model.flow by differentiation; it is compass_gait's (checked)."""
    A = model.flow().jacobian(sp.Matrix(STATE)).subs(EQUILIBRIUM).applyfunc(sp.factor)
    if (A - compass_linear.system_matrix()).applyfunc(sp.simplify) != sp.zeros(4, 4):
        raise ValueError("the torque changes the linearised flow's A, which compass_gait's closed form assumes")
    return A


@functools.cache
def input_matrix() -> sp.Matrix:
    """B = df/du at (x_e, 0), from model.flow by differentiation: [0; beta], beta = M0^-1 (1, 0)."""
    B = model.flow().jacobian(sp.Matrix([u])).subs(EQUILIBRIUM).applyfunc(sp.factor)
    if B[:2, :] != sp.zeros(2, 1):
        raise ValueError(f"the torque enters the velocities' rates only, but B = {B}")
    return B


def intermediates() -> dict[sp.Symbol, sp.Expr]:
    """The closed form's intermediate symbols (symbols.LINEAR_INTERMEDIATES) and their values in the
    parameters: compass_gait's (K, mu_p, mu_m, omega_1, omega_2), then beta = B's lower block."""
    B = input_matrix()
    return {**compass_linear.intermediates(), symbols.beta_st: B[2, 0], symbols.beta_sw: B[3, 0]}


def _projectors() -> tuple[sp.Matrix, sp.Matrix]:
    K = sp.Matrix([[symbols.K_11, symbols.K_12], [symbols.K_21, symbols.K_22]])
    eye = sp.eye(2)
    return (K - symbols.mu_m * eye) / (symbols.mu_p - symbols.mu_m), (K - symbols.mu_p * eye) / (symbols.mu_p - symbols.mu_m)


def input_response(time: sp.Expr) -> sp.Matrix:
    """Gamma(time) = int_0^time e^{As} ds B, 4 x 1, in closed form in the intermediates (the
    module's docstring): the augmented flow's input column."""
    P, N = _projectors()
    w1, w2 = symbols.omega_1, symbols.omega_2
    integral_of_S = P * (sp.cosh(w1 * time) - 1) / w1**2 + N * (sp.cos(w2 * time) - 1) / w2**2
    _, S = compass_linear.blocks(time)
    beta = sp.Matrix([symbols.beta_st, symbols.beta_sw])
    return sp.Matrix([*(integral_of_S * beta), *(S * beta)])


def augmented_transition(time: sp.Expr) -> sp.Matrix:
    """e^{[[A, B], [0, 0]] time}, 5 x 5, in the intermediates: [[e^{A time}, Gamma(time)], [0, 1]]."""
    top = compass_linear.transition(time).row_join(input_response(time))
    return top.col_join(sp.Matrix([[0, 0, 0, 0, 1]]))


@functools.cache
def linear_flow() -> sp.Matrix:
    """x' = A x + B u: the linearised stance flow, in the parameters."""
    if affine_term() != sp.zeros(4, 1):
        raise ValueError(f"the upright stance is not an equilibrium: f(x_e, 0) = {affine_term()}")
    return system_matrix() * sp.Matrix(STATE) + input_matrix() * u


@functools.cache
def linear_flow_closed_form() -> sp.Matrix:
    """x(t) = e^{At} x0 + Gamma(t) u over a phase of constant u (x0 the state symbols), in the
    intermediates."""
    linear_flow()
    return (augmented_transition(t) * sp.Matrix([*STATE, u]))[:4, :]


@functools.cache
def pre_impact() -> sp.Matrix:
    """x- = e^{A tau} (e^{A T_set} x0 + Gamma(T_set) u0): the linear step's state at the heelstrike,
    tau after the torque's end, in the intermediates."""
    after_torque = (augmented_transition(t_set) * sp.Matrix([*STATE, u0]))[:4, :]
    return compass_linear.transition(tau) * after_torque


@functools.cache
def reset_jacobian() -> sp.Matrix:
    """R_x = d model.impact / dx, at the pre-impact symbols (symbols.PRE_IMPACT)."""
    R_x = model.impact().jacobian(sp.Matrix(STATE))
    return R_x.subs(dict(zip(STATE, PRE_IMPACT)), simultaneous=True)


@functools.cache
def step_transition() -> sp.Matrix:
    """dP/dx0 over one step of the linear walker (the module's docstring), 4 x 4, in the
    intermediates and the pre-impact symbols: R_x(x-) [I - f(x-) h_x / (h_x f(x-))] e^{A tau} e^{A T_set}."""
    K = sp.Matrix([[symbols.K_11, symbols.K_12], [symbols.K_21, symbols.K_22]])
    A = sp.zeros(2, 2).row_join(sp.eye(2)).col_join(K.row_join(sp.zeros(2, 2)))
    x_minus = sp.Matrix(PRE_IMPACT)
    f_minus = A * x_minus
    h_x = sp.Matrix([model.guard()]).jacobian(sp.Matrix(STATE))
    if h_x.free_symbols:
        raise ValueError(f"the guard is not linear in the state: h_x = {h_x}")
    saltation = sp.eye(4) - f_minus * h_x / (h_x * f_minus)[0, 0]
    flow_jacobian = compass_linear.transition(tau) * compass_linear.transition(t_set)
    return reset_jacobian() * saltation * flow_jacobian


def step_transition_display() -> sp.Expr:
    """`step_transition`'s factors as named matrices, for the report (its entries run to pages):
    R_x(x-) Sigma(x-) e^{A tau} e^{A T_set}, Sigma the guard's saltation matrix."""
    names = ("R_{x}(x^{-})", r"\Sigma(x^{-})", r"e^{A \tau}", r"e^{A T_{\mathrm{set}}}")
    return sp.MatMul(*(sp.MatrixSymbol(name, 4, 4) for name in names), evaluate=False)
