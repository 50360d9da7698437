"""Algebraic tools for any walker's derivation: hyperbolic reduction and the stable forms the
generated code evaluates. They know no walker: the hyperbolic argument and the constants are
the caller's (walkers/<name>/algebra.py binds them)."""
from __future__ import annotations

from collections.abc import Set

import sympy as sp

_c, _S = sp.symbols("c_hyp S_hyp", real=True)


def hyper_reduce(expr: sp.Expr, x: sp.Expr) -> sp.Expr:
    """Rewrite `expr` as a polynomial in cosh(x), sinh(x) of degree ≤ 1 in sinh(x).

    cosh(x) → c, sinh(x) → S, then reduce modulo S² = c² - 1 (cosh² - sinh² = 1) and map back.
    This does exactly the identity the paper uses, without SymPy's slower general simplify.
    """
    e = sp.expand(sp.together(expr))
    num, den = sp.fraction(sp.together(e))

    def reduce(part: sp.Expr) -> sp.Expr:
        part = sp.expand(part.subs({sp.cosh(x): _c, sp.sinh(x): _S}))
        poly = sp.Poly(part, _S)
        _, rem = sp.div(poly, sp.Poly(_S**2 - _c**2 + 1, _S))
        return sp.expand(rem.as_expr())

    num, den = reduce(num), reduce(den)
    return sp.factor_terms(sp.cancel(num / den)).subs({_c: sp.cosh(x), _S: sp.sinh(x)})


def stable_form(expr: sp.Expr, x: sp.Expr, constants: Set[sp.Symbol]) -> sp.Expr:
    """The form the generated code evaluates: every hyperbolic function of `x` in terms of
    sh = sinh(x/2) alone, expanded, and gathered per point (`collect_per_point`).

    cosh x = 1 + 2 sh² makes 1 - cosh x cancel exactly (in double precision cosh x - 1 loses all
    digits for x ≲ 1e-8); sinh x = 2 sh ch, e^x = (ch + sh)² and ch = cosh(x/2) = √(1 + sh²)
    (exact to an ulp, ch ≥ 1) leave one transcendental call and square roots per point.
    """
    sh = sp.sinh(x / 2)
    ch = sp.sqrt(1 + sh**2)
    replaced = expr.xreplace({sp.cosh(x): 1 + 2 * sh**2, sp.sinh(x): 2 * sh * ch, sp.exp(x): (ch + sh) ** 2})
    return collect_per_point(replaced, constants)


def collect_per_point(expr: sp.Expr, constants: Set[sp.Symbol]) -> sp.Expr:
    """Expand, then gather the terms with the same per-point monomial under one coefficient of
    the `constants` alone (a walker's parameters): Σ_m c_m(parameters) · m(u0, T_set, ...).

    An expanded sum repeats each monomial once per parameter product (2Mglα u0 sh² and
    -4Mglφ u0 sh² are two terms). Gathered, the generated batch code evaluates each c_m once per
    call and each monomial once per point, so a sum costs one multiply-add per distinct monomial.
    """
    def gather(total: sp.Expr) -> sp.Expr:
        groups: dict[sp.Expr, list[sp.Expr]] = {}
        for term in sp.Add.make_args(total):
            factors = sp.Mul.make_args(term)
            monomial = sp.Mul(*(f for f in factors if not f.free_symbols <= constants))
            coefficient = sp.Mul(*(f for f in factors if f.free_symbols <= constants))
            groups.setdefault(monomial, []).append(coefficient)
        return sp.Add(*(monomial * sp.factor(sp.Add(*cs)) for monomial, cs in groups.items()))

    # Sums under a root or a power (√F in the steady velocity) are gathered the same way, so that
    # equal quantities have one spelling and CSE finds them.
    expanded = sp.expand(expr).replace(lambda e: e.is_Pow and e.base.is_Add and not e.base.free_symbols <= constants,
                                       lambda e: sp.Pow(gather(e.base), e.exp))
    return gather(expanded)
