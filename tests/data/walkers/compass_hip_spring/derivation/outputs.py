"""What the derive core (derivations/generate.py) writes of the hip-spring compass gait: its
alphabet and parameter table, its results (the hybrid model: flow, guard, heelstrike condition,
reset, energy), its conditions and its errata.

The core loads this module by name (walkers.<name>.derivation.outputs), so every walker offers
the same names: PARAMETER_TABLE, INPUT_ORDER, ordered_inputs, eliminate, results, conditions,
condition_bindings, condition_numeric, comparisons and errata. No printed form of this walker is
transcribed, so comparisons() and errata() are empty; its independent check is reference.py.
"""
from __future__ import annotations

import dataclasses
import functools

import sympy as sp

from derivations.registry import Result
from walkers.compass_hip_spring.derivation import model
from walkers.compass_hip_spring.derivation.symbols import INPUT_ORDER, PARAMETER_TABLE, ordered_inputs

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
    """The hybrid model of the hip-spring compass gait, each a function of (parameters, state)."""
    return (
        Result("flow", "", "stance flow xdot = f(x), Euler-Lagrange of the three point masses and the hip spring",
               r"\dot{\boldsymbol{x}}", model.flow()),
        Result("guard", "", "heelstrike guard theta_st + theta_sw - 2 phi, the heelstrike factor of the swing "
               "foot's height above the slope [rad]", r"h", model.guard()),
        Result("heelstrike_condition", "", "> 0 exactly at a true heelstrike zero of the guard: the swing foot "
               "ahead and moving towards the slope (scuffing ignored)", r"c_{\mathrm{hs}}",
               model.heelstrike_condition()),
        Result("reset", "", "heelstrike reset x+ = R(x-), legs swapped, from conservation of angular momentum",
               r"\boldsymbol{x}^+", model.impact()),
        Result("energy", "", "total mechanical energy T + V, the spring's included [J]", r"E", model.energy()),
    )


def conditions() -> tuple[Condition, ...]:
    """None beyond the parameters' signs (k >= 0 among them), which walker.toml's table states."""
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
