"""A derived result as every walker's derivation registers it (walkers/<name>/results.py).

Each Result pairs the exact derived expression (shown in the report, compared with the paper)
with the form the generated code evaluates (the same function, rewritten to avoid cancellation in
double precision), and names the other results its free symbols are bound to.
"""
from __future__ import annotations

import dataclasses

import sympy as sp


@dataclasses.dataclass(frozen=True)
class Result:
    name: str
    equation: str          # paper equation label ("" where the paper has none)
    description: str
    lhs_latex: str         # what the left-hand side is called in the report
    exact: object          # sp.Expr, tuple of sp.Expr or sp.Matrix
    numeric: object = None  # the form for generated code; defaults to `exact`
    bindings: tuple[tuple[str, str], ...] = ()  # (symbol name, result name)
    paper_key: str = ""    # key in the walker's paper.PRINTED ("" = not in the paper)
    display: object = None  # a shorter, equal form for the report (e.g. with F kept as a symbol)
    # (unknown, guess result): the result is the root in `unknown` of `exact` = 0, found by Newton
    # in the generated code from the guess result's value ("" = an explicit expression)
    root: tuple[str, str] | tuple[()] = ()

    @property
    def numeric_form(self) -> object:
        return self.exact if self.numeric is None else self.numeric


def flatten(x) -> list[sp.Expr]:
    """The scalar expressions of a result's value (an expression, a tuple of them or a matrix)."""
    if isinstance(x, tuple):
        return [e for part in x for e in flatten(part)]
    if isinstance(x, sp.MatrixBase):
        return list(x)
    return [sp.sympify(x)]
