"""Compare every derived result with its printed form; each disagreement is an erratum.

Equality is proved symbolically where SymPy can (simplify of the difference is 0), otherwise
checked at 24 seeded random points of the valid domain at 30 significant digits. A disagreement
gets a numeric counterexample: the first of the paper's point, the paper's point with u0 = 2,
and the random points at which the two forms differ.
"""
from __future__ import annotations

import dataclasses
import functools
import math
import tomllib
from pathlib import Path

import numpy as np
import sympy as sp

from derivations import paper
from derivations.latex import to_latex
from derivations.results import Result, by_name, results
from derivations.symbols import (M, T_star, alpha, eliminate_omega, g, l, phi, t_set, theta,
                                 thd_minus, u, u0)

DIGITS = 30
N_RANDOM = 24
RELATIVE_TOLERANCE = sp.Float("1e-24", DIGITS)
PARAMS_FILE = Path(__file__).resolve().parent.parent / "params" / "paper.toml"


def paper_point(params_file: Path = PARAMS_FILE) -> dict[sp.Symbol, sp.Expr]:
    """The paper's nominal point, read from params/paper.toml (the one place it lives)."""
    data = tomllib.loads(params_file.read_text())
    mdl, ctl = data["model"], data["control"]
    point = {M: sp.nsimplify(mdl["M"]), l: sp.nsimplify(mdl["l"]), g: sp.nsimplify(mdl["g"]),
             alpha: 2 * sp.pi / mdl["legs"], phi: sp.nsimplify(mdl["phi"]),
             u0: sp.nsimplify(ctl["u0"]), t_set: sp.nsimplify(ctl["t_set"])}
    # Gait symbols take the derived steady values at this point.
    velocity = eliminate_omega(by_name()["steady_velocity"].exact).subs(point)
    point[thd_minus] = sp.N(velocity, DIGITS)
    period = eliminate_omega(by_name()["linear_period"].exact).subs(point).subs(thd_minus, point[thd_minus])
    point[T_star] = sp.N(period, DIGITS)
    point[theta] = sp.Rational(-1, 5)
    point[u] = sp.Rational(1, 2)
    return point


def random_points(n: int = N_RANDOM, seed: int = 20131) -> list[dict[sp.Symbol, sp.Expr]]:
    """Seeded points inside the domain (12), with free gait symbols drawn independently."""
    rng = np.random.default_rng(seed)
    points = []
    for _ in range(n):
        a = rng.uniform(0.3, math.pi / 2)
        lower = a / 2 * math.tan(a / 2) ** 2
        points.append({
            M: rng.uniform(0.5, 2.0), l: rng.uniform(0.5, 2.0), g: rng.uniform(5.0, 15.0),
            alpha: a, phi: rng.uniform(lower, a / 2), u0: rng.uniform(-1.0, 2.0),
            t_set: rng.uniform(0.01, 0.3), thd_minus: rng.uniform(0.5, 3.0),
            T_star: rng.uniform(0.1, 0.6), theta: rng.uniform(-0.5, 0.5), u: rng.uniform(-1.0, 1.0),
        })
    return [{k: sp.Float(v, DIGITS) for k, v in p.items()} for p in points]


def flatten(x) -> list[sp.Expr]:
    if isinstance(x, tuple):
        return [e for part in x for e in flatten(part)]
    if isinstance(x, sp.MatrixBase):
        return list(x)
    return [sp.sympify(x)]


@functools.cache
def printed_substitutions() -> dict[sp.Symbol, sp.Expr]:
    return {paper.theta_star_printed: by_name()["theta_star_tset"].exact}


def printed_form(result: Result) -> list[sp.Expr]:
    return [eliminate_omega(e.subs(printed_substitutions())) for e in flatten(paper.PRINTED[result.paper_key])]


def derived_form(result: Result) -> list[sp.Expr]:
    return [eliminate_omega(e) for e in flatten(result.exact)]


def evaluate(expr: sp.Expr, point: dict) -> sp.Expr:
    return sp.N(expr.subs(point), DIGITS)


def differ(a: sp.Expr, b: sp.Expr) -> bool:
    diff = abs(a - b)
    scale = max(abs(a), abs(b), sp.Float(1e-300))
    return bool(diff > RELATIVE_TOLERANCE * scale)


def symbolically_equal(a: sp.Expr, b: sp.Expr) -> bool:
    """Try to prove a == b with cheap normalisations; False means "not proved", not "different".

    Full simplify() is reserved for small differences: on the large ones it costs tens of
    seconds and the 24-point check at 30 digits is the documented fallback.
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


def _fmt(x: sp.Expr) -> str:
    return sp.sstr(sp.N(x, 15))


def _point_record(point: dict) -> dict[str, str]:
    return {str(k): _fmt(v) for k, v in point.items()}


def _first_difference(printed, derived, with_random: bool) -> dict | None:
    paper_u0_2 = {**paper_point(), u0: sp.Integer(2)}
    for point in [paper_point(), paper_u0_2] + (random_points() if with_random else []):
        for i, (p, d) in enumerate(zip(printed, derived)):
            vp, vd = evaluate(p, point), evaluate(d, point)
            if differ(vp, vd):
                free = sorted(p.free_symbols | d.free_symbols, key=str)
                return {"component": i, "point": _point_record({s: point[s] for s in free}),
                        "printed": _fmt(vp), "derived": _fmt(vd)}
    return None


def compare(result: Result) -> Comparison:
    printed, derived = printed_form(result), derived_form(result)
    if len(printed) != len(derived):
        raise RuntimeError(f"{result.name}: printed and derived shapes differ")
    undefined = sorted({str(s) for e in printed for s in e.free_symbols if s in paper.UNDEFINED})
    if undefined:
        sym = next(s for s in paper.UNDEFINED if str(s) == undefined[0])
        point = paper_point()
        k = next(i for i, e in enumerate(printed) if sym in e.free_symbols)
        resolves = sp.solve(sp.Eq(printed[k], derived[k]), sym)
        return Comparison(result, "erratum", "undefined symbol", {
            "point": _point_record({s: point[s] for s in sorted(derived[k].free_symbols, key=str)}),
            "derived": _fmt(evaluate(derived[k], point)),
            "printed": f"{sp.sstr(evaluate(printed[k], point))} (depends on the undefined symbol {sym})",
            "printed_equals_derived_only_if": [f"{sym} = {sp.sstr(r)}" for r in resolves],
        })
    # Two cheap evaluations screen out disagreements before any symbolic work; where no proof
    # is found, the 24 random points decide.
    counterexample = _first_difference(printed, derived, with_random=False)
    if counterexample is None and all(symbolically_equal(p, d) for p, d in zip(printed, derived)):
        return Comparison(result, "proved")
    if counterexample is None:
        counterexample = _first_difference(printed, derived, with_random=True)
    if counterexample is not None:
        return Comparison(result, "erratum", "formula", counterexample)
    return Comparison(result, "numeric")


@functools.cache
def comparisons() -> tuple[Comparison, ...]:
    return tuple(compare(r) for r in results() if r.paper_key)


def text_errata() -> list[dict]:
    """Claims of the running text that the derivation contradicts, with counterexamples."""
    entries = []
    lower46, upper46 = (eliminate_omega(e) for e in by_name()["dG_positive_bounds"].exact)
    lower12, upper12 = (eliminate_omega(e) for e in by_name()["slope_domain"].exact)
    a = sp.pi / 4
    phi_ce = sp.nsimplify((upper12.subs(alpha, a) + upper46.subs(alpha, a)) / 2)
    in46 = bool(lower46.subs(alpha, a) < phi_ce < upper46.subs(alpha, a))
    in12 = bool(lower12.subs(alpha, a) < phi_ce < upper12.subs(alpha, a))
    if in46 and not in12:
        entries.append({
            "equation": "sentence after (46)",
            "kind": "reversed inclusion",
            "printed": paper.TEXT_CLAIMS["after 46"],
            "derived": "(12) is included in (46): (46) has the upper bound (alpha/2) cot^2(alpha/2) > alpha/2",
            "counterexample": {"point": {"alpha": _fmt(a), "phi": _fmt(phi_ce)},
                               "in (46)": in46, "in (12)": in12},
        })
    G0 = sp.simplify(by_name()["G"].exact.subs(t_set, 0))
    if sp.simplify(G0 - 32 * alpha * phi) != 0:
        entries.append({"equation": "sentence after (46)", "kind": "formula",
                        "printed": "G(0) = 32 alpha phi", "derived": sp.sstr(G0), "counterexample": None})
    entries.append({
        "equation": "Section V.A, text before Fig. 4",
        "kind": "units",
        "printed": paper.TEXT_CLAIMS["V.A, Fig. 4 text"],
        "derived": "u0 is a torque (Eq. (16), Fig. 4 caption): u0 = 1.0 [N m]",
        "counterexample": {"dimension of u0 in (13)": "u/(M l^2) is an angular acceleration, so [u] = N m",
                           "printed unit": "s"},
    })
    return entries


def errata() -> list[dict]:
    """All errata, formula ones first in equation order."""
    out = []
    for c in comparisons():
        if c.status != "erratum":
            continue
        printed = [sp.sstr(e) for e in flatten(paper.PRINTED[c.result.paper_key])]
        derived = [sp.sstr(e) for e in flatten(c.result.exact)]
        out.append({
            "equation": f"({c.result.equation})",
            "result": c.result.name,
            "kind": c.kind,
            "printed": printed if len(printed) > 1 else printed[0],
            "derived": derived if len(derived) > 1 else derived[0],
            "printed_latex": to_latex(paper.PRINTED[c.result.paper_key]),
            "derived_latex": to_latex(c.result.exact),
            "lhs_latex": c.result.lhs_latex,
            "counterexample": c.counterexample,
        })
    return out + text_errata()
