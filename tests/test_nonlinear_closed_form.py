"""The nonlinear walker's closed-form step map (walkers/rimless_wheel/derivation/nonlinear.py, analytic.qbar_nonlinear).

Its accuracy is asserted against the CVODES route of the hybrid simulator (an independent
integration of (13) with the impact), and its perturbation series against direct numerical
integration of the stance ODE: with the nonlinearity switched off it is the linear flow, and in
the bookkeeping parameter ε its error falls as ε^(ORDER+1).
"""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import rimless
from rimless import analytic, hybrid


def cvodes_floquet(u0, t_set, params=None):
    return hybrid.fixed_point(u0, t_set, params, "nonlinear", integrator="cvodes")


# The brief's targets: 1e-6 at the paper's point, 1e-5 for T_set <= 0.3 s (measured: 3e-9 and
# at most 1.3e-7, README), asserted as stated.
@pytest.mark.parametrize("u0, t_set, tolerance", [
    (1.0, 0.1, 1e-6), (1.0, 0.3, 1e-5), (1.5, 0.3, 1e-5), (-0.5, 0.3, 1e-5), (-1.0, 0.1, 1e-5),
    (0.5, 0.2, 1e-5), (0.25, 0.05, 1e-5),
])
def test_qbar_nonlinear_matches_the_cvodes_floquet_multiplier(u0, t_set, tolerance):
    fp = cvodes_floquet(u0, t_set)
    assert abs(analytic.qbar_nonlinear(u0, t_set) - fp.qbar) < tolerance
    # The same step map's fixed point: the steady velocity to the same order.
    assert abs(analytic.steady_velocity_nonlinear(u0, t_set) - fp.thd_minus) < 10 * tolerance


def _steady_velocity_error(u0, t_set, params):
    """|θ̇⁻_eq closed form - CVODES fixed point|, or None where either finds no gait (the
    simulator started from the closed form's gait where its own start finds none, as `make verify`)."""
    try:
        closed = analytic.steady_velocity_nonlinear(u0, t_set, params)
    except rimless.GaitError:
        return None
    for guess in (None, math.cos(params.alpha) * closed):
        try:
            return abs(closed - hybrid.fixed_point(u0, t_set, params, "nonlinear", guess=guess,
                                                   integrator="cvodes").thd_minus)
        except rimless.GaitError:
            continue
    return None


def test_steady_velocity_agrees_as_the_readme_states(root):
    """The docs' bound (docs/nonlinear.md) on the closed form's steady velocity, measured: the Fig. 5 sweep's long
    torque phases (u0 = 1 N·m, T_set 0.30 ... 0.42 s; beyond 0.42 s no gait) reach 9.4e-7, and the
    grids u0 in {-1, -0.5, 0.5, 1, 1.5} x T_set in [0, 0.3] s on the paper's, the 6- and the
    12-legged walkers 1.3e-7. Each bound is asserted, and that it is tight (within 10 %)."""
    readme = (root / "docs" / "nonlinear.md").read_text(encoding="utf-8")   # moved from README.md
    assert "agrees to 1e-6: at most 9.4e-7 (Fig. 5 sweep, T_set = 0.42 s)" in readme
    assert "1.4e-7 for T_set ≤ 0.3 s on the three walkers' grids" in readme
    p = rimless.Params()
    long = [e for t in np.arange(0.30, 0.4201, 0.01) if (e := _steady_velocity_error(1.0, float(t), p)) is not None]
    assert len(long) == 13
    assert 0.9 * 9.4e-7 < max(long) <= 9.45e-7       # the docs' 9.4e-7, within 1e-6
    short = []
    for q in (p, rimless.Params(alpha=math.pi / 3, phi=0.2), rimless.Params(alpha=math.pi / 6, phi=0.1)):
        for u0 in (-1.0, -0.5, 0.5, 1.0, 1.5):
            for t in np.linspace(0.0, 0.3, 13):
                if (e := _steady_velocity_error(u0, float(t), q)) is not None:
                    short.append(e)
    assert len(short) >= 150
    assert 0.9 * 1.4e-7 < max(short) <= 1.4e-7


def test_closed_form_beats_eq47_by_orders_at_the_paper_point():
    exact = cvodes_floquet(1.0, 0.1).qbar
    assert abs(analytic.qbar(1.0, 0.1) - exact) > 5e-4          # (47): 6.6e-4
    assert abs(analytic.qbar_nonlinear(1.0, 0.1) - exact) < 1e-8  # measured 2.7e-9


@pytest.mark.parametrize("legs, phi", [(6, 0.2), (12, 0.1)])
@pytest.mark.parametrize("u0, t_set", [(0.5, 0.1), (1.0, 0.15), (-0.5, 0.2), (-0.3, 0.3)])
def test_other_walkers(legs, phi, u0, t_set):
    p = rimless.Params(alpha=2 * math.pi / legs, phi=phi)
    fp = cvodes_floquet(u0, t_set, p)
    assert abs(analytic.qbar_nonlinear(u0, t_set, p) - fp.qbar) < 1e-5


def test_passive_limits_are_the_nonlinear_passive_gait():
    """T_set = 0: the passive wheel exactly (no torque phase, the energy integral is the whole
    stance), Q̄ = cos α and θ̇⁻ from the energy balance (4). u0 = 0 with T_set > 0 is passive too,
    but its 'torque phase' still goes through the truncated series: within its accuracy."""
    p = rimless.Params()
    passive = math.sqrt(2 * p.g / p.l * 2 * math.sin(p.alpha / 2) * math.sin(p.phi)) / math.sin(p.alpha)
    for u0 in (1.0, 0.0, -1.0):
        assert analytic.qbar_nonlinear(u0, 0.0) == pytest.approx(math.cos(p.alpha), abs=1e-14)
        assert analytic.steady_velocity_nonlinear(u0, 0.0) == pytest.approx(passive, rel=1e-14)
    for t_set in (0.05, 0.2):
        assert abs(analytic.qbar_nonlinear(0.0, t_set) - math.cos(p.alpha)) < 1e-6
        assert abs(analytic.steady_velocity_nonlinear(0.0, t_set) - passive) < 1e-6


def test_batch_equals_scalar_with_nan_where_invalid():
    u0 = np.array([1.0, -0.5, 1.0, -2.0, 1.5])
    t_set = np.array([0.1, 0.3, 0.6, 0.15, 0.2])
    batch = analytic.qbar_nonlinear(u0, t_set)
    reasons = analytic.check_nonlinear(u0, t_set)
    for k, (u, t) in enumerate(zip(u0, t_set)):
        if reasons[k] == "OK":
            # The batch path evaluates the hoisted pre/pt pair, in a different operation order
            # (see test_codegen_c): equal to a few ulps.
            scalar = analytic.qbar_nonlinear(u, t)
            assert abs(batch[k] - scalar) <= 4 * np.spacing(abs(scalar))
        else:
            assert math.isnan(batch[k])
            with pytest.raises(rimless.GaitError) as err:
                analytic.qbar_nonlinear(u, t)
            assert err.value.reason == reasons[k]
    assert list(reasons) == ["OK", "OK", "SETTLING_TIME", "BARRIER_AFTER_TORQUE", "OK"]


@pytest.mark.parametrize("u0, t_set, reason, simulated", [
    (1.0, 0.6, "SETTLING_TIME", "SETTLING_TIME"),        # the impact comes before the torque ends
    (-1.0, 0.3, "BARRIER_AFTER_TORQUE", "BARRIER_AFTER_TORQUE"),   # too slow to pass θ = 0 after the torque
    (7.0, 0.1, "FLIGHT", "FLIGHT"),                      # so fast that the stance leg lifts off
])
def test_invalid_gaits_name_the_condition_the_simulator_meets(u0, t_set, reason, simulated):
    assert analytic.check_nonlinear(u0, t_set) == reason
    with pytest.raises(rimless.GaitError) as err:
        analytic.steady_velocity_nonlinear(u0, t_set)
    assert err.value.reason == reason
    with pytest.raises(rimless.GaitError) as err:
        cvodes_floquet(u0, t_set)
    assert err.value.reason == simulated


def test_status_codes_are_shared_with_the_linear_conditions():
    """One vocabulary: a name has one code, whichever closed form reports it."""
    assert analytic.status_nonlinear(1.0, 0.6) == analytic.status(1.0, 0.6)
    assert analytic.status_message(int(analytic.status_nonlinear(7.0, 0.1))).startswith("the stance leg")


def test_nonfinite_inputs():
    for bad in (math.nan, math.inf):
        with pytest.raises(rimless.GaitError) as err:
            analytic.qbar_nonlinear(bad, 0.1)
        assert err.value.reason == "NONFINITE_INPUT"
    assert math.isnan(analytic.qbar_nonlinear(np.array([math.nan]), 0.1)[0])


# ---- The perturbation series against numerical integration of the stance ODE -----------------

@functools.cache
def _series_functions(order: int, nonlinearity: str):
    """Numeric θ_j(T), θ̇_j(T) of the derivation's ε-expansion, as functions of (A, B, C, ω, T)."""
    from walkers.rimless_wheel.derivation import nonlinear as nl
    from walkers.rimless_wheel.derivation.symbols import omega, t_set, theta
    restoring = {"sin": None, "linear": theta}[nonlinearity]
    series = nl.torque_phase_series(order, restoring)
    args = (nl.AMP_A, nl.AMP_B, nl.AMP_C, omega, t_set)
    return [(sp.lambdify(args, nl._evaluate(p, t_set)), sp.lambdify(args, nl._evaluate(nl._derivative(p), t_set)))
            for p in series]


def _integrate(theta0, thd0, b, omega, T, eps):
    """θ̈ = ω² sin(√ε θ)/√ε + b by DOP853 at tight tolerances (ε = 0: the linear model)."""
    def rhs(_, x):
        restoring = x[0] if eps == 0 else math.sin(math.sqrt(eps) * x[0]) / math.sqrt(eps)
        return [x[1], omega**2 * restoring + b]
    sol = solve_ivp(rhs, (0, T), [theta0, thd0], method="DOP853", rtol=1e-13, atol=1e-15)
    return sol.y[:, -1]


def _amplitudes(theta0, thd0, b, omega):
    """θ₀(t) = C + A e^{ωt} + B e^{-ωt} with θ₀(0) = θ0, θ̇₀(0) = thd0 and constant forcing b."""
    C = -b / omega**2
    return (theta0 - C + thd0 / omega) / 2, (theta0 - C - thd0 / omega) / 2, C


def _series(order, nonlinearity, theta0, thd0, b, omega, T, eps):
    A, B, C = _amplitudes(theta0, thd0, b, omega)
    terms = [(f(A, B, C, omega, T), df(A, B, C, omega, T)) for f, df in _series_functions(order, nonlinearity)]
    return np.array([sum(eps**j * x[0] for j, x in enumerate(terms)), sum(eps**j * x[1] for j, x in enumerate(terms))])


@pytest.fixture
def random_states(rng):
    return [(rng.uniform(-0.45, 0.0), rng.uniform(0.5, 2.5), rng.uniform(-2.0, 2.0), rng.uniform(2.0, 4.0),
             rng.uniform(0.02, 0.3)) for _ in range(6)]


def test_series_without_the_nonlinearity_is_the_linear_flow(random_states):
    """The restoring term θ (the linearised model (14)): the series is the linear flow, to DOP853's
    accuracy (1e-12 here), and so is order 0 of the sin θ series."""
    for theta0, thd0, b, omega, T in random_states:
        linear = _integrate(theta0, thd0, b, omega, T, eps=0)
        assert np.max(np.abs(_series(2, "linear", theta0, thd0, b, omega, T, 1.0) - linear)) < 1e-11
        assert np.max(np.abs(_series(0, "sin", theta0, thd0, b, omega, T, 1.0) - linear)) < 1e-11


def _integrate_mp(theta0, thd0, b, omega, T, eps):
    """θ̈ = ω² sin(√ε θ)/√ε + b by mpmath's Taylor-series integrator at 20 digits: exact to far
    below the series' errors (the smallest here 7e-14, under DOP853's 1e-13 floor)."""
    import mpmath
    with mpmath.workdps(20):
        r = mpmath.sqrt(eps)
        flow = mpmath.odefun(lambda _, x: [x[1], omega**2 * mpmath.sin(r * x[0]) / r + b], 0,
                             [mpmath.mpf(theta0), mpmath.mpf(thd0)])
        return np.array([float(x) for x in flow(mpmath.mpf(T))])


def test_series_error_falls_as_eps_to_the_order_plus_one(random_states):
    """θ(T; ε) for θ̈ = ω² sin(√ε θ)/√ε + b: the order-K series misses by O(ε^(K+1)), so a tenfold
    smaller ε shrinks the error 10^(K+1)-fold (asserted: more than 10^K, i.e. the next order).
    Every state is compared: the reference is mpmath at 20 digits, so no error is too small to
    resolve (each is asserted above 1e-15, the series' own rounding)."""
    from walkers.rimless_wheel.derivation.nonlinear import ORDER
    assert len(random_states) == 6
    for theta0, thd0, b, omega, T in random_states:
        errors = []
        for eps in (1.0, 0.1):
            exact = _integrate_mp(theta0, thd0, b, omega, T, eps)
            errors.append(np.max(np.abs(_series(ORDER, "sin", theta0, thd0, b, omega, T, eps) - exact)))
        assert errors[1] > 1e-15, errors
        assert errors[0] / errors[1] > 10**ORDER * 3, errors
        assert errors[0] < 1e-6  # ε = 1, the nonlinear model itself, on these short torque phases


# ---- The generated C against the derivation, at 50 digits ------------------------------------

@functools.cache
def _exact_nonlinear():
    """mpmath functions of (M, l, g, α, φ, u0, T_set, θ̇⁻) for R and Q̄, from derived.json's exact
    srepr with the bindings substituted (the root itself left to mpmath.findroot)."""
    import json
    from pathlib import Path

    from walkers.rimless_wheel.derivation.symbols import INPUT_ORDER
    derived = Path(__file__).resolve().parent.parent / "generated" / "rimless_wheel" / "derived.json"
    records = {r["name"]: r for r in json.loads(derived.read_text())["results"]}
    S = {str(s): s for s in INPUT_ORDER}

    def exact(name, skip=()):
        rec = records[name]
        (expr,) = [sp.sympify(e) for e in rec["srepr"]]
        subs = {S[sym]: exact(target) for sym, target in rec["bindings"].items() if sym not in skip}
        return expr.xreplace(subs)

    residual = exact("steady_velocity_nonlinear")
    qbar = exact("qbar_nonlinear", skip=("thd_minus",))
    args = [S[n] for n in ("M", "l", "g", "alpha", "phi", "u0", "t_set", "thd_minus")]
    return sp.lambdify(args, residual, "mpmath"), sp.lambdify(args, qbar, "mpmath")


@pytest.mark.parametrize("u0, t_set, params", [
    (1.0, 0.1, rimless.Params()), (-0.7, 0.25, rimless.Params()), (2.0, 0.05, rimless.Params(alpha=math.pi / 3, phi=0.2)),
    (0.3, 0.3, rimless.Params(M=2.0, l=0.7, g=3.7, alpha=2 * math.pi / 10, phi=0.06)),
])
def test_generated_newton_and_qbar_match_the_derivation_at_50_digits(u0, t_set, params):
    """The C Newton iteration converges to the derived residual's root, and Q̄ there is the derived
    one, to double precision (1e-13 relative: rounding in a few hundred operations)."""
    import mpmath
    f_residual, f_qbar = _exact_nonlinear()
    with mpmath.workdps(50):
        x = [mpmath.mpf(v) for v in (params.M, params.l, params.g, params.alpha, params.phi, u0, t_set)]
        v_c = analytic.steady_velocity_nonlinear(u0, t_set, params)
        root = mpmath.findroot(lambda v: f_residual(*x, v), mpmath.mpf(v_c))
        assert abs(v_c - root) / root < 1e-13
        q = f_qbar(*x, root)
        assert abs(analytic.qbar_nonlinear(u0, t_set, params) - q) < 1e-13


def test_verify_check_passes_on_short_sweeps():
    """The `make verify` check (verify/hybrid_checks.check_nonlinear_closed_form) on 7-point sweeps."""
    from verify import hybrid_checks as hc
    experiment = rimless.load_experiment(rimless.params.DEFAULT_PARAMS_FILE)
    fig5 = hc.sweep(np.linspace(0.0, 0.42, 7), "t_set", experiment.u0)
    fig6 = hc.sweep(np.linspace(-1.0, 6.0, 7), "u0", experiment.t_set)
    records = hc.check_nonlinear_closed_form(fig5, fig6, experiment)
    assert len(records) == 9
    for rec in records:
        assert rec["passed"], rec

_anything = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                      st.floats(min_value=-10, max_value=10), st.sampled_from([0.0, -0.0, 1e-300, 1e300]))


@settings(max_examples=200, deadline=None, derandomize=True)
@given(alpha=st.floats(min_value=0.2, max_value=math.pi / 2), phi_fraction=st.floats(min_value=0.0, max_value=1.0),
       u0=_anything, t_set=_anything)
def test_never_crashes_never_silent(walker, alpha, phi_fraction, u0, t_set):
    """Over the whole input space: a finite answer comes with status OK, an invalid point raises
    with a named reason and gives NaN in the batch form."""
    try:
        params = walker(alpha, phi_fraction)
    except rimless.GaitError:
        return
    for name in ("qbar_nonlinear", "steady_velocity_nonlinear"):
        try:
            value = analytic._call(name, (u0, t_set), params)
        except rimless.GaitError as err:
            assert err.reason not in ("OK", "UNKNOWN")
            assert math.isnan(analytic._call(name, (np.array([u0]), np.array([t_set])), params)[0])
            continue
        assert math.isfinite(value)
        assert analytic.check_nonlinear(u0, t_set, params) == "OK"


@functools.cache
def _linearised_step_map():
    """The closed form's construction with the linearised model's ingredients: order 0 of the
    series (the linear torque phase) and the quadratic potential (5) in the energy integral."""
    from walkers.rimless_wheel.derivation import nonlinear as nl
    from walkers.rimless_wheel.derivation.model import impact_posture, impact_velocity_ratio
    from walkers.rimless_wheel.derivation.passive import potential_linear
    from walkers.rimless_wheel.derivation.symbols import (
        M,
        alpha,
        eliminate_omega,
        g,
        l,
        lin_cosh,
        lin_offset,
        phi,
        t_set,
        thd_minus,
        theta,
        u0,
    )
    even, offset, _ = nl.linear_amplitude_results()
    angle, velocity = (e.xreplace({lin_cosh: even, lin_offset: offset}) for e in nl.torque_phase_end_series(0))
    V = potential_linear() / (M * l**2)
    _, th_minus = impact_posture()
    energy = velocity**2 + 2 * (V.subs(theta, angle) - V.subs(theta, th_minus))
    residual = energy - thd_minus**2
    qbar = sp.diff(energy, thd_minus) / (2 * impact_velocity_ratio() * thd_minus)
    args = (M, l, g, alpha, phi, u0, t_set, thd_minus)
    return [sp.lambdify(args, eliminate_omega(e)) for e in (residual, sp.diff(residual, thd_minus), qbar)]


@pytest.mark.parametrize("u0, t_set", [(1.0, 0.1), (-0.5, 0.2), (2.0, 0.05), (0.5, 0.3)])
def test_with_the_linear_model_the_construction_gives_eq41_and_eq47(u0, t_set):
    """Switched to the linearised model, the step map's route (energy integral of the passive
    phase) reproduces (41) and (47), which come from the energy balance (39)-(40) instead."""
    f, df, q = _linearised_step_map()
    p = rimless.Params()
    args = (p.M, p.l, p.g, p.alpha, p.phi, u0, t_set)
    v = 1.0
    for _ in range(50):
        v -= f(*args, v) / df(*args, v)
    assert abs(v - analytic.steady_velocity(u0, t_set)) < 1e-12
    assert abs(q(*args, v) - analytic.qbar(u0, t_set)) < 1e-12
