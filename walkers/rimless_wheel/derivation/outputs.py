"""What the derive core (derivations/generate.py) writes of the rimless wheel: its alphabet and
parameter table, its results, its validity conditions and its errata.

The core loads this module by name (walkers.<name>.derivation.outputs), so every walker offers
the same names: PARAMETER_TABLE, INPUT_ORDER, ordered_inputs, eliminate, results, conditions,
condition_bindings, condition_numeric, comparisons and errata.
"""
from __future__ import annotations

import sympy as sp

from walkers.rimless_wheel.derivation import beyond
from walkers.rimless_wheel.derivation.algebra import stable_form
from walkers.rimless_wheel.derivation.errata import comparisons, errata
from walkers.rimless_wheel.derivation.results import results
from walkers.rimless_wheel.derivation.symbols import INPUT_ORDER, PARAMETER_TABLE, ordered_inputs
from walkers.rimless_wheel.derivation.symbols import eliminate_omega as eliminate

__all__ = ["INPUT_ORDER", "PARAMETER_TABLE", "comparisons", "condition_bindings", "condition_numeric", "conditions",
           "eliminate", "errata", "ordered_inputs", "results"]


def conditions() -> tuple[beyond.Condition, ...]:
    """Every validity condition: the linear analytic solution's, then the nonlinear closed form's,
    then the closed forms' resolution guards (appended last so that the codes before them keep their
    values; each is checked before the condition it names in `checked_before`)."""
    from walkers.rimless_wheel.derivation.nonlinear import GAIT_BINDINGS, validity_conditions_nonlinear
    return (beyond.validity_conditions() + validity_conditions_nonlinear()
            + beyond.resolution_conditions(GAIT_BINDINGS[:1]))


def condition_bindings(condition: beyond.Condition, free: set[str]) -> dict[str, str]:
    """The results a condition's intermediate symbols stand for: its own bindings, or else those of
    the linear gait (θ̇⁻_eq, and the hyperbolic coordinate at the end of the torque phase)."""
    if condition.bindings:
        return dict(condition.bindings)
    linear_gait = {"thd_minus": "steady_velocity", "w_torque_end": "torque_end_coordinate"}
    return {symbol: result for symbol, result in linear_gait.items() if symbol in free}


def condition_numeric(condition: beyond.Condition) -> sp.Expr:
    """The form generated code evaluates. The nonlinear closed form's conditions have no hyperbolic
    function of ωT_set for stable_form to rewrite (its series is written in e^{kωT_set} and bound
    through symbols), and expanding its sampled flight check would only lengthen it."""
    numeric = condition.numeric if condition.numeric is not None else condition.expression
    return numeric if condition.scope == "nonlinear_gait" else stable_form(numeric)
