"""What the derive core (derivations/generate.py) writes of the simplest walker: its alphabet and
parameter table, its results (the hybrid model: flow, guard, heelstrike condition, reset,
energy), its conditions, and the comparison of the derivation with Garcia's printed equations.

The core loads this module by name (walkers.<name>.derivation.outputs), so every walker offers
the same names: PARAMETER_TABLE, INPUT_ORDER, ordered_inputs, eliminate, results, conditions,
condition_bindings, condition_numeric, comparisons and errata.
"""
from __future__ import annotations

import dataclasses
import functools

import numpy as np
import sympy as sp

from derivations import comparison
from derivations.comparison import DIGITS
from derivations.registry import Result, flatten
from walkers.simplest_walker.derivation import model, paper
from walkers.simplest_walker.derivation.symbols import (
    INPUT_ORDER,
    PARAMETER_TABLE,
    gamma,
    ordered_inputs,
    phi,
    phid,
    thd,
    theta,
)

__all__ = ["INPUT_ORDER", "PARAMETER_TABLE", "comparisons", "condition_bindings", "condition_numeric", "conditions",
           "eliminate", "errata", "ordered_inputs", "results"]

N_RANDOM = 24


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
    """The identity: the results are already in gamma and the state (beta is gone in the limit)."""
    return expr


@functools.cache
def results() -> tuple[Result, ...]:
    """The hybrid model of the simplest walker, each a function of (gamma, state), nondimensional."""
    return (
        Result("flow", "", "stance flow xdot = f(x): the limit m/M -> 0 of Euler-Lagrange",
               r"\dot{\boldsymbol{x}}", model.flow(), paper_key="flow"),
        Result("guard", "", "heelstrike guard phi - 2 theta [rad]", r"h", model.guard()),
        Result("heelstrike_condition", "", "> 0 exactly at a true heelstrike zero of the guard: the swing foot "
               "ahead and moving towards the slope (scuffing ignored)", r"c_{\mathrm{hs}}",
               model.heelstrike_condition()),
        Result("reset", "", "heelstrike reset x+ = R(x-), legs swapped: the limit m/M -> 0 of conservation of "
               "angular momentum", r"\boldsymbol{x}^+", model.impact(), paper_key="reset"),
        Result("energy", "", "mechanical energy per hip mass, the limit m/M -> 0 of (T + V)/M", r"E/M",
               model.energy()),
    )


def conditions() -> tuple[Condition, ...]:
    """None: the one parameter, the slope, may take any real value."""
    return ()


def condition_bindings(condition: Condition, free: set[str]) -> dict[str, str]:
    """No condition has intermediate symbols."""
    return {}


def condition_numeric(condition: Condition) -> sp.Expr:
    """The form generated code evaluates: the expression itself."""
    return condition.expression


def paper_point() -> dict[sp.Symbol, sp.Expr]:
    """A pre-heelstrike state near Bhounsule et al.'s stable gait at gamma = 0.009 (phi = 2 theta)."""
    values = {gamma: "0.009", theta: "-0.2003", thd: "-0.2", phi: "-0.4006", phid: "0.1"}
    return {s: sp.Float(v, DIGITS) for s, v in values.items()}


def random_points(n: int = N_RANDOM, seed: int = 19981) -> list[dict[sp.Symbol, sp.Expr]]:
    """Seeded states and slopes, drawn independently (the flow and reset hold at any state)."""
    rng = np.random.default_rng(seed)
    return [{gamma: sp.Float(rng.uniform(0.0, 0.02), DIGITS), theta: sp.Float(rng.uniform(-0.5, 0.5), DIGITS),
             thd: sp.Float(rng.uniform(-1.0, 1.0), DIGITS), phi: sp.Float(rng.uniform(-1.0, 1.0), DIGITS),
             phid: sp.Float(rng.uniform(-1.0, 1.0), DIGITS)} for _ in range(n)]


def derived_form(result: Result) -> list[sp.Expr]:
    """The derived result, restricted where the printed one is (the reset: to the guard, phi = 2 theta)."""
    on = paper.PRINTED_ON.get(result.paper_key, {})
    return [sp.sympify(e).subs(on) for e in flatten(result.exact)]


def printed_form(result: Result) -> list[sp.Expr]:
    return flatten(paper.PRINTED[result.paper_key])


@functools.cache
def comparisons() -> tuple[comparison.Comparison, ...]:
    """Each result with a printed form against it (derivations.comparison): proved where SymPy can."""
    return tuple(comparison.compare(r, printed_form(r), derived_form(r), [paper_point()], random_points)
                 for r in results() if r.paper_key)


def errata() -> list[dict]:
    """Every disagreement of the derivation with the printed form, with its counterexample; then
    those of Garcia's Table 1 (errata.py)."""
    from walkers.simplest_walker.derivation import errata as table_errata
    return [{"equation": r.result.paper_key, "result": r.result.name, "kind": r.kind,
             "printed": [sp.sstr(e) for e in printed_form(r.result)],
             "derived": [sp.sstr(e) for e in derived_form(r.result)],
             "counterexample": r.counterexample}
            for r in comparisons() if r.status == "erratum"] + table_errata.errata()
