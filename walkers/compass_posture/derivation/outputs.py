"""What the derive core (derivations/generate.py) would write of the constrained compass biped: its
alphabet and parameter table, its results (zero dynamics, hip torque, impact ratios, the full
two-degree-of-freedom flow, the proved map to the rimless wheel, guards and resets), its conditions
and its errata.

The same names as every walker's outputs module. Nothing is printed in a paper for this walker,
so comparisons() and errata() are empty; the independent checks are
tests/test_compass_posture_derivation.py (numeric momenta, a SciPy simulation of the full model).
"""
from __future__ import annotations

import dataclasses
import functools

import sympy as sp

from derivations.registry import Result
from walkers.compass_posture.derivation import full, model, reduction
from walkers.compass_posture.derivation.symbols import INPUT_ORDER, PARAMETER_TABLE, ordered_inputs, thd, thd_minus

__all__ = ["INPUT_ORDER", "PARAMETER_TABLE", "comparisons", "condition_bindings", "condition_numeric", "conditions",
           "eliminate", "errata", "ordered_inputs", "results"]


@dataclasses.dataclass(frozen=True)
class Condition:
    """A validity condition: valid iff `expression` `relation` 0 (the fields the derive core reads)."""

    name: str
    expression: sp.Expr
    relation: str
    scope: str
    message: str
    equation: str
    numeric: sp.Expr | None = None
    bindings: tuple[tuple[str, str], ...] = ()


def eliminate(expr: sp.Expr) -> sp.Expr:
    """The identity: the results are already in the walker's parameters and state."""
    return expr


@functools.cache
def results() -> tuple[Result, ...]:
    """Each a function of (parameters, state, torques); the ratios of parameters only.

    The impact ratios are derived per unit pre-impact velocity (thd_minus); the reset multiplies
    the ratio by the state's thd, so no result has thd_minus as an input.
    """
    ratios = (model.constrained_impact_ratio(), model.passive_impact_ratio(), model.hip_impulse_ratio())
    if any(r.has(thd_minus) for r in (ratios[0], ratios[2], *ratios[1])):
        raise RuntimeError("an impact ratio still depends on the pre-impact velocity")
    return (
        Result("zero_dynamics", "(13)", "zero dynamics thdd(theta, u) on the mirror constraint; proved equal to "
               "the rimless wheel's Eq. (13) under `rimless_wheel_map`", r"\ddot{\theta}", model.zero_dynamics()),
        Result("zero_dynamics_linear", "(14)", "the zero dynamics linearised about its upright equilibrium theta0",
               r"\ddot{\theta}_{\mathrm{lin}}", model.zero_dynamics_linear()),
        Result("hip_torque", "", "hip torque tau_hip(theta, thd, u) [N m] that holds the constraint (on the swing "
               "leg, positive in the sense of increasing angle)", r"\tau_{\mathrm{hip}}", model.hip_torque()),
        Result("stance_inertia", "", "the walker's inertia about the stance foot on the constraint, l (2 m a + m_h l) "
               "[kg m^2], constant", r"J", model.stance_inertia()),
        Result("constrained_impact_ratio", "", "thd+/thd- with the impulsive hip torque that keeps the constraint "
               "(whole-walker angular momentum about the new foot)", r"\xi", ratios[0]),
        Result("passive_impact_ratio", "", "(thd_st+, thd_sw+)/thd- with a passive hip (the compass gait's heelstrike): "
               "the constraint is broken after impact", r"\boldsymbol{\xi}_{\mathrm{passive}}", ratios[1]),
        Result("hip_impulse_ratio", "", "the hip's angular impulse on the trailing leg at the constrained impact per "
               "unit thd- [N m s / (rad/s)]", r"\Lambda_{\mathrm{hip}}", ratios[2]),
        Result("full_flow", "", "two-degree-of-freedom flow xdot = f(x, u, tau_hip) of the compass gait's Lagrangian",
               r"\dot{\boldsymbol{x}}", model.full_flow()),
        Result("rimless_wheel_map", "", "the equivalent rimless wheel (M, l, g, alpha, phi, omega) and the angle "
               "shift theta0, proved: zero dynamics = Eq. (13) in theta - theta0, impact ratio = cos(alpha)",
               r"(M, l, g, \alpha, \phi, \omega, \theta_0)", reduction.mapped_parameters()),
        Result("guard", "", "impact guard theta - phi - alpha/2 of the zero dynamics [rad]", r"h",
               model.guard()),
        Result("reset", "", "zero dynamics reset (theta, thd)+ = (2 phi - theta, xi thd)", r"\boldsymbol{x}^+",
               model.reset()),
        Result("full_guard", "", "impact guard theta_st - phi - alpha/2 on the full state [rad]", r"h",
               model.full_guard()),
        Result("full_reset", "", "full reset with the impulsive hip torque: legs swapped, whole-walker momentum "
               "about the new foot, post-impact state on the constraint", r"\boldsymbol{x}^+", model.full_reset()),
        # The `full` variant's closed loop (derivation/full.py).
        Result("closed_loop_hip_torque", "", "computed hip torque tau_hip(x, u, Kp, Kd) [N m] giving y'' = -Kp y - "
               "Kd y' for y = theta_st + theta_sw - 2 phi (the zero dynamics' hip torque on y = y' = 0)",
               r"\tau_{\mathrm{hip}}^{\mathrm{cl}}", full.closed_loop_hip_torque()),
        Result("closed_loop_flow", "", "four-state closed-loop flow xdot = f(x, u, Kp, Kd): the full flow with the "
               "computed hip torque", r"\dot{\boldsymbol{x}}_{\mathrm{cl}}", full.closed_loop_flow()),
        Result("full_heelstrike_condition", "", "> 0 where the guard rises through 0: thd_st sqrt(l/g)",
               r"c_{\mathrm{hs}}", full.heelstrike_condition()),
        Result("full_reset_passive", "", "full reset with a passive hip (the compass gait's heelstrike): the "
               "constraint's velocity is broken", r"\boldsymbol{x}^+_{\mathrm{passive}}", full.passive_reset()),
        Result("full_hip_impulse", "", "the hip's angular impulse on the trailing leg at the constrained impact "
               "[N m s], from the pre-impact state", r"\Lambda_{\mathrm{hip}}", full.hip_impulse()),
        Result("ground_reaction", "", "ground force on the stance foot (F_t downhill along the slope, F_n along its "
               "normal) [N] from the state and the accelerations", r"(F_t, F_n)", full.ground_reaction()),
        Result("swing_foot_height", "", "swing foot's height above the slope [m] (0 on the constraint)",
               r"h_{\mathrm{sw}}", full.swing_foot_height()),
    )


def conditions() -> tuple[Condition, ...]:
    """None yet beyond the parameters' signs (the wheel's conditions reach this walker through the map)."""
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


_ = thd
