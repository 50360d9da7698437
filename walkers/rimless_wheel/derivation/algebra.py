"""The derive core's algebra (derivations/algebra.py) bound to the rimless wheel: its hyperbolic
argument is x = ω T_set and its constants are the parameters and ω."""
from __future__ import annotations

import sympy as sp

from derivations import algebra
from walkers.rimless_wheel.derivation.symbols import PARAMETERS, alpha, omega, t_set

_CONSTANTS = frozenset(PARAMETERS) | {omega}


def stable_form(expr: sp.Expr) -> sp.Expr:
    """`derivations.algebra.stable_form` in x = ω T_set."""
    return algebra.stable_form(expr, omega * t_set, _CONSTANTS)


def collect_per_point(expr: sp.Expr) -> sp.Expr:
    """`derivations.algebra.collect_per_point` over the wheel's parameters and ω."""
    return algebra.collect_per_point(expr, _CONSTANTS)


def on_alpha_domain(expr):
    """Drop |·| around sin α and cos α, which are non-negative for α ∈ (0, π/2] (Params enforces it)."""
    return expr.replace(sp.Abs, lambda x: x if x in (sp.sin(alpha), sp.cos(alpha)) else sp.Abs(x))
