"""Compare a derived result with its printed form: the errata machinery of every walker that has
a paper (walkers/<name>/errata.py supplies the printed forms and the points).

Equality is proved symbolically where SymPy can (simplify of the difference is 0), otherwise
checked at seeded random points of the valid domain at 30 significant digits. A disagreement
gets a numeric counterexample: the first of the walker's paper points, then of its random points,
at which the two forms differ.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence

import sympy as sp

from derivations.registry import Result

DIGITS = 30
RELATIVE_TOLERANCE = sp.Float("1e-24", DIGITS)

Point = dict[sp.Symbol, sp.Expr]


def evaluate(expr: sp.Expr, point: dict) -> sp.Expr:
    return sp.N(expr.subs(point), DIGITS)


def differ(a: sp.Expr, b: sp.Expr) -> bool:
    diff = abs(a - b)
    scale = max(abs(a), abs(b), sp.Float(1e-300))
    return bool(diff > RELATIVE_TOLERANCE * scale)


def symbolically_equal(a: sp.Expr, b: sp.Expr) -> bool:
    """Try to prove a == b with cheap normalisations; False means "not proved", not "different".

    Full simplify() is reserved for small differences: on the large ones it costs tens of
    seconds and the check at random points at 30 digits is the documented fallback.
    """
    d = a - b
    if d == 0:
        return True
    for normalise in (sp.expand, lambda e: sp.cancel(sp.expand(sp.expand_trig(e))),
                      lambda e: sp.cancel(sp.expand(sp.expand_trig(e)).rewrite(sp.exp))):
        if normalise(d) == 0:
            return True
    return sp.count_ops(d) <= 80 and sp.simplify(d) == 0


@dataclasses.dataclass
class Comparison:
    result: Result
    status: str              # "proved", "numeric", "erratum"
    kind: str = ""
    counterexample: dict | None = None


def fmt(x: sp.Expr) -> str:
    return sp.sstr(sp.N(x, 15))


def point_record(point: dict) -> dict[str, str]:
    return {str(k): fmt(v) for k, v in point.items()}


def first_difference(printed: Sequence[sp.Expr], derived: Sequence[sp.Expr], points: Sequence[Point]) -> dict | None:
    """The first point (and component) at which the printed and derived forms differ, or None."""
    for point in points:
        for i, (p, d) in enumerate(zip(printed, derived)):
            vp, vd = evaluate(p, point), evaluate(d, point)
            if differ(vp, vd):
                free = sorted(p.free_symbols | d.free_symbols, key=str)
                return {"component": i, "point": point_record({s: point[s] for s in free}),
                        "printed": fmt(vp), "derived": fmt(vd)}
    return None


def compare(result: Result, printed: Sequence[sp.Expr], derived: Sequence[sp.Expr], paper_points: Sequence[Point],
            random_points: Callable[[], Sequence[Point]], undefined: Sequence[sp.Symbol] = ()) -> Comparison:
    """Proved equal, equal at every random point ("numeric"), or an erratum with a counterexample.

    `paper_points` are tried first (the paper's own point is the most telling counterexample);
    `undefined` are symbols the printed form uses but the paper never defines."""
    if len(printed) != len(derived):
        raise RuntimeError(f"{result.name}: printed and derived shapes differ")
    used = sorted({str(s) for e in printed for s in e.free_symbols if s in undefined})
    if used:
        sym = next(s for s in undefined if str(s) == used[0])
        point = paper_points[0]
        k = next(i for i, e in enumerate(printed) if sym in e.free_symbols)
        resolves = sp.solve(sp.Eq(printed[k], derived[k]), sym)
        return Comparison(result, "erratum", "undefined symbol", {
            "point": point_record({s: point[s] for s in sorted(derived[k].free_symbols, key=str)}),
            "derived": fmt(evaluate(derived[k], point)),
            "printed": f"{sp.sstr(evaluate(printed[k], point))} (depends on the undefined symbol {sym})",
            "printed_equals_derived_only_if": [f"{sym} = {sp.sstr(r)}" for r in resolves],
        })
    # Two cheap evaluations screen out disagreements before any symbolic work; where no proof
    # is found, the random points decide.
    counterexample = first_difference(printed, derived, paper_points)
    if counterexample is None and all(symbolically_equal(p, d) for p, d in zip(printed, derived)):
        return Comparison(result, "proved")
    if counterexample is None:
        counterexample = first_difference(printed, derived, [*paper_points, *random_points()])
    if counterexample is not None:
        return Comparison(result, "erratum", "formula", counterexample)
    return Comparison(result, "numeric")
