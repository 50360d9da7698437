"""Derived expressions against independent numeric routes (SciPy), at seeded random points."""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad, solve_ivp
from scipy.linalg import expm
from scipy.optimize import brentq

from rimless.params import slope_range
from walkers.rimless_wheel.derivation.results import by_name
from walkers.rimless_wheel.derivation.symbols import M, T_star, alpha, eliminate_omega, g, l, phi, t_set, thd_minus, u0

# The second tier (make check-generated): these rerun the derivation's SymPy results.
pytestmark = pytest.mark.pipeline

PARAMS = (M, l, g, alpha, phi, u0, t_set)


def _f(name: str, *extra):
    exprs = [eliminate_omega(e) for e in _flat(by_name()[name].exact)]
    fn = sp.lambdify(PARAMS + extra, exprs, "math")
    return lambda *args: fn(*args)


def _flat(x):
    from walkers.rimless_wheel.derivation.errata import flatten
    return flatten(x)


def _points(rng, n=12):
    out = []
    while len(out) < n:
        a = rng.uniform(0.4, math.pi / 2)
        lo, hi = slope_range(a)
        p = {"M": rng.uniform(0.5, 2), "l": rng.uniform(0.5, 1.5), "g": rng.uniform(5, 15), "alpha": a,
             "phi": rng.uniform(lo + 0.2 * (hi - lo), hi - 0.1 * (hi - lo)),
             "u0": rng.uniform(-0.3, 1.0), "t_set": rng.uniform(0.01, 0.12)}
        out.append(p)
    return out


def _args(p):
    return (p["M"], p["l"], p["g"], p["alpha"], p["phi"], p["u0"], p["t_set"])


def _linear(p):
    w2 = p["g"] / p["l"]
    A = np.array([[0.0, 1.0], [w2, 0.0]])
    B = np.array([0.0, 1.0 / (p["M"] * p["l"] ** 2)])
    return A, B


def _torque_phase(p, x_plus):
    """x(T_set) by expm and quadrature: e^{AT} x⁺ + ∫ e^{A(T-s)} B u0 ds."""
    A, B = _linear(p)
    T = p["t_set"]
    forced = np.array([quad(lambda s, i=i: (expm(A * (T - s)) @ B)[i] * p["u0"], 0, T, epsabs=1e-15, epsrel=1e-13)[0]
                       for i in range(2)])
    return expm(A * T) @ x_plus + forced


# Gauss-Legendre nodes on [-1, 1]: 30 of them integrate the entire integrand e^{-As} B u0 (ωT_set
# below 1 here) to rounding.
_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(30)


def test_eta_against_quadrature(rng):
    """η = ∫₀^T_set e^{-As} B u0 ds against SciPy's matrix exponential at Gauss-Legendre nodes (one
    stacked expm call per point; adaptive quad over a per-call expm took two minutes)."""
    eta = _f("eta")
    for p in _points(rng):
        A, B = _linear(p)
        half = p["t_set"] / 2
        s = half * (_GAUSS_NODES + 1)
        integrand = expm(-A[None, :, :] * s[:, None, None]) @ B * p["u0"]
        num = half * _GAUSS_WEIGHTS @ integrand
        np.testing.assert_allclose(eta(*_args(p)), num, rtol=1e-10, atol=1e-14)


def test_steady_velocity_against_energy_recurrence(rng):
    """(41) against iterating (37), K_{i+1} = ε K_i + ΔE_i, with ΔE_i from expm/quadrature."""
    velocity = _f("steady_velocity")
    for p in _points(rng, n=8):
        theta_plus = p["phi"] - p["alpha"] / 2
        w = 1.0   # initial pre-impact velocity guess
        for _ in range(200):
            x_plus = np.array([theta_plus, math.cos(p["alpha"]) * w])
            theta_T = _torque_phase(p, x_plus)[0]
            K_minus = 0.5 * p["M"] * p["l"] ** 2 * w**2
            dE = p["u0"] * (theta_T - theta_plus) + p["M"] * p["g"] * p["l"] * p["alpha"] * p["phi"]
            K_next = math.cos(p["alpha"]) ** 2 * K_minus + dE
            w_next = math.sqrt(2 * K_next / (p["M"] * p["l"] ** 2))
            if abs(w_next - w) < 1e-14:
                break
            w = w_next
        assert velocity(*_args(p))[0] == pytest.approx(w, rel=1e-11)


def _linear_step_thd_minus(p, thd_plus):
    """One linear stance phase from θ̇⁺: θ⁻ reached by brentq on the expm flow after T_set."""
    A, _ = _linear(p)
    theta_minus = p["phi"] + p["alpha"] / 2
    x_T = _torque_phase(p, np.array([p["phi"] - p["alpha"] / 2, thd_plus]))
    tau = brentq(lambda s: (expm(A * s) @ x_T)[0] - theta_minus, 0.0, 5.0, xtol=1e-15, rtol=1e-15)
    return (expm(A * tau) @ x_T)[1], p["t_set"] + tau


def test_period_against_linear_stance(rng):
    period = _f("linear_period", thd_minus)
    velocity = _f("steady_velocity")
    for p in _points(rng, n=8):
        v = velocity(*_args(p))[0]
        _, T = _linear_step_thd_minus(p, math.cos(p["alpha"]) * v)
        assert period(*_args(p), v)[0] == pytest.approx(T, rel=1e-10)


def test_period_against_solve_ivp_event(rng):
    """T* against integrating (14) with an event at the impact posture."""
    period = _f("linear_period", thd_minus)
    velocity = _f("steady_velocity")
    for p in _points(rng, n=4):
        v = velocity(*_args(p))[0]
        w2 = p["g"] / p["l"]
        c = p["u0"] / (p["M"] * p["l"] ** 2)
        rhs = lambda t, x, w2=w2, c=c, p=p: [x[1], w2 * x[0] + (c if t < p["t_set"] else 0.0)]
        first = solve_ivp(rhs, (0, p["t_set"]), [p["phi"] - p["alpha"] / 2, math.cos(p["alpha"]) * v],
                          rtol=1e-12, atol=1e-14, method="DOP853")
        hit = lambda t, x, p=p: x[0] - (p["phi"] + p["alpha"] / 2)
        hit.terminal = True
        second = solve_ivp(rhs, (p["t_set"], 10), first.y[:, -1], rtol=1e-12, atol=1e-14, method="DOP853", events=hit)
        assert period(*_args(p), v)[0] == pytest.approx(second.t_events[0][0], rel=1e-9)
        assert second.y_events[0][0][1] == pytest.approx(v, rel=1e-9)


def test_Q_against_finite_difference_jacobian(rng):
    """(31) and (47) against a central finite difference of the linear step map."""
    qbar = _f("qbar")
    qbar31 = _f("qbar_period_form", thd_minus, T_star)
    period = _f("linear_period", thd_minus)
    velocity = _f("steady_velocity")
    for p in _points(rng, n=6):
        v = velocity(*_args(p))[0]
        v_plus = math.cos(p["alpha"]) * v
        h = 1e-5
        up, _ = _linear_step_thd_minus(p, v_plus + h)
        down, _ = _linear_step_thd_minus(p, v_plus - h)
        fd = (up - down) / (2 * h)
        assert qbar(*_args(p))[0] == pytest.approx(fd, rel=1e-7, abs=1e-8)
        assert qbar31(*_args(p), v, period(*_args(p), v)[0])[0] == pytest.approx(fd, rel=1e-7, abs=1e-8)


def test_numeric_forms_equal_exact_forms(rng):
    """The cancellation-free forms written for codegen equal the exact ones (30 digits)."""
    from walkers.rimless_wheel.derivation.errata import DIGITS, random_points
    from walkers.rimless_wheel.derivation.symbols import d0, n_steps, thd_plus
    # The step-map inputs, drawn apart so that the errata's seeded points stay as they are.
    step_rng = np.random.default_rng(12)
    pts = [{**pt, thd_plus: sp.Float(step_rng.uniform(0.8, 3.0), DIGITS), d0: sp.Float(step_rng.uniform(-0.2, 0.5), DIGITS),
            n_steps: sp.Integer(int(step_rng.integers(1, 8)))} for pt in random_points(n=6, seed=7)]
    import mpmath
    symbols = sorted({s for pt in pts for s in pt}, key=str)
    # Both forms evaluated by mpmath at 60 digits (lambdified once; SymPy's subs and N per point
    # took a minute and a half): 30 digits of margin for the cancellation the exact forms carry.
    with mpmath.workdps(60):
        for r in by_name().values():
            if r.numeric is None:
                continue
            for e, n in zip(_flat(r.exact), _flat(r.numeric)):
                exact = sp.lambdify(symbols, eliminate_omega(e), "mpmath")
                numeric = sp.lambdify(symbols, eliminate_omega(n), "mpmath")
                for pt in pts:
                    args = [mpmath.mpf(str(pt[s])) for s in symbols]
                    ve, vn = mpmath.mpmathify(exact(*args)), mpmath.mpmathify(numeric(*args))
                    assert abs(ve - vn) <= 1e-25 * max(1, abs(ve)), (r.name, pt)


def test_deadbeat_root_zeroes_qbar():
    """u0*(T_set) makes (47) vanish; the leading coefficient of the quadratic is negative."""
    from walkers.rimless_wheel.derivation.beyond import deadbeat_quadratic
    from walkers.rimless_wheel.derivation.errata import random_points
    qbar = eliminate_omega(by_name()["qbar"].exact)
    u_star = eliminate_omega(by_name()["deadbeat_u0"].exact)
    a = eliminate_omega(deadbeat_quadratic()[0])
    for pt in random_points(n=8, seed=11):
        us = sp.N(u_star.subs(pt), 30)
        assert us < 0
        assert sp.N(a.subs(pt), 30) < 0
        assert abs(sp.N(qbar.subs({**pt, u0: us}), 30)) < 1e-25


def test_display_forms_equal_exact_forms():
    """The shorter forms shown in the report are the derived results, with named parts substituted."""
    from walkers.rimless_wheel.derivation import analytic, beyond
    from walkers.rimless_wheel.derivation.errata import DIGITS, random_points
    subs_for = {
        "F_min": {sp.Symbol("G"): by_name()["G"].exact, sp.Symbol("D"): analytic.cosh_minus_one_factor()},
        "deadbeat_u0": dict(zip(sp.symbols("a b c"), (stable_form_of(e) for e in beyond.deadbeat_quadratic()))),
        "steady_velocity": {sp.Symbol("F", nonnegative=True): analytic.F()},
        "qbar": {sp.Symbol("F", nonnegative=True): analytic.F()},
    }
    from walkers.rimless_wheel.derivation import step_map
    from walkers.rimless_wheel.derivation.model import impact_velocity_ratio
    from walkers.rimless_wheel.derivation.stance import qbar_eta_form
    from walkers.rimless_wheel.derivation.symbols import d0, n_steps, thd_plus
    for name in ("pre_impact_velocity", "step_map", "step_multiplier"):
        subs_for[name] = step_map.display_substitutions()
    qb, R, lam = sp.symbols(r"\bar{Q} R \lambda", real=True)
    subs_for["paper_qbar_second_order"] = {qb: qbar_eta_form(), R: step_map.second_order_coefficient_short(),
                                           lam: impact_velocity_ratio() * qbar_eta_form()}
    subs_for["qbar_second_order"] = {}
    step_inputs = {thd_plus: sp.Float("1.3", DIGITS), d0: sp.Float("0.2", DIGITS), n_steps: sp.Integer(5)}
    for name, subs in subs_for.items():
        r = by_name()[name]
        shown = r.display.subs(subs)
        for pt in ({**q, **step_inputs} for q in random_points(n=4, seed=3)):
            ve = sp.N(eliminate_omega(r.exact).subs(pt), DIGITS)
            vs = sp.N(eliminate_omega(shown).subs(pt), DIGITS)
            assert abs(ve - vs) <= 1e-25 * max(1, abs(ve)), (name, pt)


def stable_form_of(e):
    from walkers.rimless_wheel.derivation.algebra import stable_form
    return stable_form(e)


def test_condition_numeric_forms_decide_like_the_exact_ones():
    """Each condition's generated form (no log, no division, shared intermediate results) has the
    sign of the exact condition wherever the conditions before it hold, on both sides of each
    boundary: 500 seeded points with u0 in [-5, 3] and T_set up to 1.2 s, at 30 digits."""
    import mpmath

    from walkers.rimless_wheel.derivation.beyond import validity_conditions
    from walkers.rimless_wheel.derivation.results import by_name
    from walkers.rimless_wheel.derivation.symbols import w_torque_end

    args = PARAMS
    velocity = sp.lambdify(args, eliminate_omega(by_name()["steady_velocity"].exact), "mpmath")
    coordinate = sp.lambdify(args + (thd_minus,), eliminate_omega(by_name()["torque_end_coordinate"].exact),
                             "mpmath")
    gait = [c for c in validity_conditions() if c.scope == "gait"]
    extra = (thd_minus, w_torque_end)
    exact = [sp.lambdify(args + extra, eliminate_omega(c.expression), "mpmath") for c in gait]
    numeric = [sp.lambdify(args + extra, eliminate_omega(c.numeric if c.numeric is not None else c.expression),
                           "mpmath") for c in gait]
    rng = np.random.default_rng(5)
    decided = {c.name: [0, 0] for c in gait}  # [held, violated]
    with mpmath.workdps(30):
        for _ in range(500):
            _decide_one(rng, gait, velocity, coordinate, exact, numeric, decided)
    # Each condition was decided both ways, so none is tested vacuously (seeded: 147, 6 and 154
    # violations). F ≥ 0 and the forward velocity cannot fail on (12) (F_min > 0), so only their
    # held side is reached; the barrier fails only in a thin band behind θ = 0.
    assert all(held >= 50 for held, _ in decided.values()), decided
    assert all(decided[name][1] >= 5 for name in ("no_reversal_torque_phase", "barrier_after_torque",
                                                    "settling_time")), decided


def _decide_one(rng, gait, velocity, coordinate, exact, numeric, decided) -> None:
    """One random point: check the gait conditions in order until one fails."""
    import mpmath

    a = rng.uniform(0.3, math.pi / 2)
    lo, hi = slope_range(a)
    p = [mpmath.mpf(x) for x in (rng.uniform(0.5, 2), rng.uniform(0.5, 1.5), rng.uniform(5, 15), a,
                                 rng.uniform(lo, hi), rng.uniform(-5, 3), rng.uniform(0, 1.2))]
    try:
        v = velocity(*p)
    except (ValueError, ZeroDivisionError):
        v = mpmath.mpf("nan")
    v = mpmath.re(v) if isinstance(v, mpmath.mpc) else v
    w = coordinate(*p, v) if mpmath.isfinite(v) else mpmath.mpf("nan")
    for c, fe, fn in zip(gait, exact, numeric):
        try:
            e = fe(*p, v, w)
        except (ValueError, ZeroDivisionError):
            break  # an earlier quantity is undefined: the earlier condition has failed
        if isinstance(e, mpmath.mpc) or not mpmath.isfinite(e):
            break
        n = fn(*p, v, w)
        holds = e > 0 if c.relation == ">" else e >= 0
        assert holds == (n > 0 if c.relation == ">" else n >= 0), (c.name, p)
        decided[c.name][0 if holds else 1] += 1
        if not holds:
            break
