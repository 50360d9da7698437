"""Small algebraic tools shared by the derivations: hyperbolic reduction and stable forms."""
from __future__ import annotations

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


def stable_form(expr: sp.Expr) -> sp.Expr:
    """Rewrite cosh(x) as 1 + 2 sinh²(x/2) and expand, so that 1 - cosh(x) cancels exactly.

    In double precision cosh(x) - 1 loses all digits for x ≲ 1e-8; the rewritten form keeps them.
    """
    replaced = expr.replace(sp.cosh, lambda arg: 1 + 2 * sp.sinh(arg / 2) ** 2)
    return sp.expand(replaced)


def on_alpha_domain(expr):
    """Drop |·| around sin α and cos α, which are non-negative for α ∈ (0, π/2] (Params enforces it)."""
    from derivations.symbols import alpha

    return expr.replace(sp.Abs, lambda x: x if x in (sp.sin(alpha), sp.cos(alpha)) else sp.Abs(x))
