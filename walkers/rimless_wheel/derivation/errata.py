"""The rimless wheel's errata: every derived result compared with its printed form in the paper
(derivations.comparison, the machinery), and the claims of its running text.

The comparison is tried at the paper's point, at it with u0 = 2, and at 24 seeded random points
of the valid domain (at 30 significant digits).
"""
from __future__ import annotations

import functools
import math
import tomllib
from pathlib import Path

import numpy as np
import sympy as sp

from derivations import comparison
from derivations.comparison import DIGITS, fmt as _fmt
from derivations.latex import to_latex
from derivations.registry import Result, flatten
from walkers.rimless_wheel.derivation import paper
from walkers.rimless_wheel.derivation.results import by_name, results
from walkers.rimless_wheel.derivation.symbols import (WALKER, M, T_star, alpha, eliminate_omega, g, l, phi, t_set,
                                                     theta, thd_minus, u, u0)

N_RANDOM = 24
# The paper's point, named by the walker's table (walker.toml), relative to the checkout.
PARAMS_FILE = Path(__file__).resolve().parents[3] / WALKER["paper_point"]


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


@functools.cache
def printed_substitutions() -> dict[sp.Symbol, sp.Expr]:
    return {paper.theta_star_printed: by_name()["theta_star_tset"].exact}


def printed_form(result: Result) -> list[sp.Expr]:
    return [eliminate_omega(e.subs(printed_substitutions())) for e in flatten(paper.PRINTED[result.paper_key])]


def derived_form(result: Result) -> list[sp.Expr]:
    return [eliminate_omega(e) for e in flatten(result.exact)]


def compare(result: Result) -> comparison.Comparison:
    """The derived result against its printed form (derivations.comparison), tried first at the
    paper's point and at it with u0 = 2, then at the random points."""
    return comparison.compare(result, printed_form(result), derived_form(result),
                              [paper_point(), {**paper_point(), u0: sp.Integer(2)}], random_points, paper.UNDEFINED)


@functools.cache
def comparisons() -> tuple[comparison.Comparison, ...]:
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
