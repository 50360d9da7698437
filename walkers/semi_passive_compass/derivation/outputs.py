"""What the derive core (derivations/generate.py) writes of the semi-passive compass gait: its
alphabet and parameter table, its results (the hybrid model: flow with the ankle torque, guard,
heelstrike condition, reset, energy; the linearised walker's flow, its closed form with the
piecewise-constant input and the closed-form transition of the state error over a step), its
conditions and its errata.

The core loads this module by name (walkers.<name>.derivation.outputs), so every walker offers
the same names: PARAMETER_TABLE, INPUT_ORDER, ordered_inputs, eliminate, results, conditions,
condition_bindings, condition_numeric, comparisons and errata. The compass gait has no printed
closed form here to compare with, so comparisons() and errata() are empty; its independent
check is verify/semi_passive_compass_scipy.py (walkers/semi_passive_compass/reference.py).
"""
from __future__ import annotations

import dataclasses
import functools

import sympy as sp

from derivations.registry import Result
from walkers.semi_passive_compass.derivation import linear, model, symbols
from walkers.semi_passive_compass.derivation.symbols import INPUT_ORDER, PARAMETER_TABLE, ordered_inputs

__all__ = ["INPUT_ORDER", "PARAMETER_TABLE", "comparisons", "condition_bindings", "condition_numeric", "conditions",
           "eliminate", "errata", "ordered_inputs", "results"]


@dataclasses.dataclass(frozen=True)
class Condition:
    """A validity condition: valid iff `expression` `relation` 0 (the fields the derive core reads)."""

    name: str
    expression: sp.Expr
    relation: str          # ">" or ">="
    scope: str
    message: str
    equation: str
    numeric: sp.Expr | None = None
    bindings: tuple[tuple[str, str], ...] = ()


def eliminate(expr: sp.Expr) -> sp.Expr:
    """The identity: the results are already in the walker's parameters (no auxiliary symbol)."""
    return expr


@functools.cache
def results() -> tuple[Result, ...]:
    """The hybrid model of the semi-passive compass gait, each a function of (state, u, parameters)."""
    if model.energy_rate_residual() != 0:
        raise ValueError(f"dE/dt - u thd_st = {model.energy_rate_residual()} along the flow: the torque's "
                         "generalised force is not the only non-conservative force")
    return (
        Result("flow", "", "stance flow xdot = f(x, u), Euler-Lagrange of the three point masses with the ankle "
               "torque's generalised force (u, 0)", r"\dot{\boldsymbol{x}}", model.flow()),
        Result("guard", "", "heelstrike guard theta_st + theta_sw - 2 phi, the heelstrike factor of the swing "
               "foot's height above the slope [rad]", r"h", model.guard()),
        Result("heelstrike_condition", "", "> 0 exactly at a true heelstrike zero of the guard: the swing foot "
               "ahead and moving towards the slope (scuffing ignored)", r"c_{\mathrm{hs}}",
               model.heelstrike_condition()),
        Result("reset", "", "heelstrike reset x+ = R(x-), legs swapped, from conservation of angular momentum "
               "(the finite torque does not enter it)", r"\boldsymbol{x}^+", model.impact()),
        Result("energy", "", "total mechanical energy T + V [J]; dE/dt = u thd_st along the flow", r"E",
               model.energy()),
        *linear_results(),
    )


# The linearised walker's intermediates (linear.intermediates): (symbol, description, LaTeX).
_INTERMEDIATES = (
    ("K_11", "K = M0^-1 G, row 1 column 1 (the linearised flow's stiffness block) [1/s^2]", r"K_{11}"),
    ("K_12", "K = M0^-1 G, row 1 column 2 [1/s^2]", r"K_{12}"),
    ("K_21", "K = M0^-1 G, row 2 column 1 [1/s^2]", r"K_{21}"),
    ("K_22", "K = M0^-1 G, row 2 column 2 [1/s^2]", r"K_{22}"),
    ("mu_p", "K's positive eigenvalue (the inverted stance leg) [1/s^2]", r"\mu_+"),
    ("mu_m", "K's negative eigenvalue (the hanging swing leg) [1/s^2]", r"\mu_-"),
    ("omega_1", "sqrt(mu_p): A's real eigenvalues are +-omega_1 [1/s]", r"\omega_1"),
    ("omega_2", "sqrt(-mu_m): A's imaginary eigenvalues are +-i omega_2 [1/s]", r"\omega_2"),
    ("beta_st", "B = M0^-1 (1, 0)^T, the stance leg's acceleration per unit torque [1/(kg m^2)]", r"\beta_{\mathrm{st}}"),
    ("beta_sw", "B = M0^-1 (1, 0)^T, the swing leg's acceleration per unit torque [1/(kg m^2)]", r"\beta_{\mathrm{sw}}"),
)


def linear_results() -> tuple[Result, ...]:
    """The linearised semi-passive compass gait (linear.py): its flow A x + B u, its closed-form flow
    over a phase of constant u, the closed-form pre-heelstrike state and transition of the state
    error over a step, and the intermediates they are bound to."""
    values = {str(k): v for k, v in linear.intermediates().items()}
    bindings = tuple((name, f"linear_{name}") for name, _, _ in _INTERMEDIATES)
    pre_impact = tuple((str(s), f"linear_pre_impact_{name}") for s, name in zip(symbols.PRE_IMPACT, symbols.WALKER["state"]))
    x_minus = linear.pre_impact()
    return (
        Result("linear_flow", "", "stance flow linearised about the upright stance at rest, xdot = A x + B u "
               "(the slope enters only the guard)", r"\dot{\boldsymbol{x}}_{\mathrm{lin}}", linear.linear_flow()),
        Result("linear_flow_closed_form", "", "the linearised stance flow over a phase of constant u in closed form, "
               "x(t) = e^{At} x0 + Gamma(t) u (the augmented state (x, u)'s flow; cosh/sinh and cos/sin terms)",
               r"\boldsymbol{x}_{\mathrm{lin}}(t)", linear.linear_flow_closed_form(), bindings=bindings),
        *(Result(f"linear_pre_impact_{name}", "", f"the linear step's {name} at the heelstrike, tau after the "
                 "torque's end: e^{A tau} (e^{A T_set} x0 + Gamma(T_set) u0)", rf"{name}^-",
                 x_minus[i], bindings=bindings) for i, name in enumerate(symbols.WALKER["state"])),
        Result("linear_pre_impact", "", "the linear step's state at the heelstrike, tau after the torque's end: "
               "e^{A tau} (e^{A T_set} x0 + Gamma(T_set) u0)", r"\boldsymbol{x}^-_{\mathrm{lin}}", x_minus,
               bindings=bindings),
        Result("linear_transition", "", "the closed-form transition of the state error over one step of the linear "
               "walker, dP/dx0 = R_x(x-) [I - f(x-) h_x / (h_x f(x-))] e^{A tau} e^{A T_set}, row by row",
               r"\bar{Q}_{\mathrm{lin}}", linear.step_transition(), bindings=bindings + pre_impact,
               display=linear.step_transition_display()),
        *(Result(f"linear_{name}", "", description, latex, values[name]) for name, description, latex in _INTERMEDIATES),
    )


def conditions() -> tuple[Condition, ...]:
    """None beyond the parameters' signs, which walker.toml's table already states."""
    return ()


def condition_bindings(condition: Condition, free: set[str]) -> dict[str, str]:
    """No condition has intermediate symbols."""
    return {}


def condition_numeric(condition: Condition) -> sp.Expr:
    """The form generated code evaluates: the expression itself."""
    return condition.expression


def comparisons() -> tuple:
    """No printed form of this walker's equations is transcribed, so nothing to compare."""
    return ()


def errata() -> list[dict]:
    """No printed form compared, so no erratum."""
    return []
