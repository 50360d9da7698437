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
    """The form the generated code evaluates: every hyperbolic function of x = ω T_set in terms of
    sh = sinh(x/2) alone, expanded.

    cosh x = 1 + 2 sh² makes 1 - cosh x cancel exactly (in double precision cosh x - 1 loses all
    digits for x ≲ 1e-8); sinh x = 2 sh ch, e^x = (ch + sh)² and ch = cosh(x/2) = √(1 + sh²)
    (exact to an ulp, ch ≥ 1) leave one transcendental call and square roots per point.
    """
    from derivations.symbols import omega, t_set

    x = omega * t_set
    sh = sp.sinh(x / 2)
    ch = sp.sqrt(1 + sh**2)
    replaced = expr.xreplace({sp.cosh(x): 1 + 2 * sh**2, sp.sinh(x): 2 * sh * ch, sp.exp(x): (ch + sh) ** 2})
    return sp.expand(replaced)


def on_alpha_domain(expr):
    """Drop |·| around sin α and cos α, which are non-negative for α ∈ (0, π/2] (Params enforces it)."""
    from derivations.symbols import alpha

    return expr.replace(sp.Abs, lambda x: x if x in (sp.sin(alpha), sp.cos(alpha)) else sp.Abs(x))
