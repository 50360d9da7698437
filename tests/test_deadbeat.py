"""Deadbeat gaits: the closed form u0*(T_set), its nonlinear correction, and their convergence."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import rimless
from rimless import analytic, hybrid

T_SET = 0.9   # inside the range where the paper's slope φ = 0.1 admits a deadbeat gait


def test_paper_slope_admits_deadbeat_only_for_long_torque_phases():
    t = np.linspace(0.01, 1.3, 130)
    feasible = t[np.isfinite(analytic.deadbeat_u0(t))]
    assert feasible.size > 0 and feasible.min() > 0.5 and feasible.max() < 1.2
    with pytest.raises(rimless.GaitError) as err:
        analytic.deadbeat_u0(0.1)          # the paper's T_set: the walker falls back
    assert err.value.reason == "NO_REVERSAL_TORQUE_PHASE"


def test_closed_form_root_is_negative_and_zeroes_qbar():
    u = analytic.deadbeat_u0(T_SET)
    assert u < 0
    assert abs(analytic.qbar(u, T_SET)) < 1e-12
    assert analytic.deadbeat_u0_candidate(T_SET) == u


def test_linear_floquet_vanishes_at_closed_form_u0():
    u = analytic.deadbeat_u0(T_SET)
    assert abs(hybrid.qbar(u, T_SET, model="linear")) <= 1e-9


def test_nonlinear_correction_makes_the_nonlinear_multiplier_vanish():
    u_lin = analytic.deadbeat_u0(T_SET)
    residual = hybrid.qbar(u_lin, T_SET, model="nonlinear")
    assert abs(residual) > 1e-4                     # the closed form is not deadbeat for (13)
    u_nl = hybrid.deadbeat_u0(T_SET, model="nonlinear")
    assert abs(hybrid.qbar(u_nl, T_SET, model="nonlinear")) <= 1e-9
    assert u_nl != u_lin and abs(u_nl - u_lin) < 0.05


@pytest.mark.parametrize("call, reason", [
    (lambda: hybrid.deadbeat_u0(0.0), "T_SET_NONNEGATIVE"),
    (lambda: hybrid.deadbeat_u0(0.1), "NO_REVERSAL_TORQUE_PHASE"),   # analytic.check at its candidate says the same
    (lambda: analytic.deadbeat_u0(-0.1), "T_SET_NONNEGATIVE"),
    (lambda: analytic.deadbeat_u0(0.5, rimless.Params(phi=0.09)), "NO_REVERSAL_TORQUE_PHASE"),
])
def test_infeasible_deadbeat_raises(call, reason):
    with pytest.raises(rimless.GaitError) as err:
        call()
    assert err.value.reason == reason


def _errors(u0, model, d0=1e-3, steps=4):
    # The fixed point from CVODES, the integrator `simulate` uses, so that the errors measure the
    # walk's convergence and not the 1e-12 between the two routes to the fixed point.
    fp = hybrid.fixed_point(u0, T_SET, model=model, integrator="cvodes")
    sim = hybrid.simulate(fp.thd_plus + d0, u0, T_SET, steps, model=model)
    return np.abs(sim.thd_minus - fp.thd_minus)


def test_linear_deadbeat_converges_quadratically():
    e = _errors(analytic.deadbeat_u0(T_SET), "linear")
    assert e[1] <= 1e-12, e                     # two steps from an initial error of 1e-3 rad/s


def test_nonlinear_deadbeat_converges_faster_than_linearly():
    e = _errors(hybrid.deadbeat_u0(T_SET, model="nonlinear"), "nonlinear")
    d0 = 1e-3
    # A linear contraction would keep e[i+1]/e[i] near the multiplier; here the first step already
    # removes 99 % and the second is bounded by the square of the first (quadratic convergence).
    assert e[0] / d0 < 0.01, e
    assert e[1] / e[0] < e[0] / d0, e
    assert e[1] <= 10 * e[0] ** 2, e


def test_deadbeat_torque_unresolvable_in_double_is_refused():
    """At ωT_set near 1e-160 the closed form loses every digit (u0* = -0.0, Qbar = cos α): the
    scalar call raises ROOT_UNRESOLVED and the array call gives NaN, where Qbar would not vanish."""
    p = rimless.Params(alpha=2 * math.pi / 16, phi=0.11866796828841492, M=0.08281134105296178,
                       l=0.013336635887488534, g=10.843258304138939)
    t = 1.6465961279707369e-161 / p.omega
    with pytest.raises(rimless.GaitError) as err:
        analytic.deadbeat_u0(t, p)
    assert err.value.reason == "ROOT_UNRESOLVED"
    assert math.isnan(analytic.deadbeat_u0(np.array([t]), p)[0])
    assert analytic.qbar(analytic.deadbeat_u0_candidate(t, p), t, p) > 0.5     # what was returned before


@settings(max_examples=300, deadline=None, derandomize=True)
@given(legs=st.integers(5, 19), slope=st.floats(0.01, 0.99), log_scale=st.tuples(*[st.floats(-3, 3)] * 3),
       # Over the whole range of omega T_set, deadbeat gaits are rare (2 of 600 seeded draws): half
       # the draws come from omega T_set in [10^-0.5, 10^0.5], where about 40 % of them are gaits.
       log_wt=st.one_of(st.floats(-200, 0.5), st.floats(-0.5, 0.5)))
@example(legs=8, slope=0.1, log_scale=(0.0, 0.0, 0.0), log_wt=0.45)        # a deadbeat gait
@example(legs=16, slope=0.5, log_scale=(0.0, 0.0, 0.0), log_wt=-161.0)     # ROOT_UNRESOLVED
@example(legs=8, slope=0.1, log_scale=(0.0, 0.0, 0.0), log_wt=0.3)         # NO_REVERSAL_TORQUE_PHASE
def test_property_every_returned_deadbeat_torque_zeroes_qbar(walker, legs, slope, log_scale, log_wt):
    """A returned torque zeroes Q-bar to rounding (scalar and array forms); a refused one is NaN in
    the array form, and its reason is the closed-form candidate's own: ROOT_UNRESOLVED where the
    candidate's Q-bar does not vanish to rounding, else the reason Q-bar at the candidate gives
    (or no finite candidate, where F < 0 leaves no real root)."""
    p = walker(2 * math.pi / legs, slope, *(10.0 ** s for s in log_scale))
    t = 10.0 ** log_wt / p.omega

    def resolved(torque: float) -> bool:
        q = analytic.qbar(torque, t, p)
        du, dt = analytic.qbar_gradient(torque, t, p)
        return abs(q) <= 64 * np.finfo(float).eps * (1 + abs(torque * du) + abs(t * dt))

    try:
        u = analytic.deadbeat_u0(t, p)
    except rimless.GaitError as err:
        assert math.isnan(analytic.deadbeat_u0(np.array([t]), p)[0])
        try:
            candidate = analytic.deadbeat_u0_candidate(t, p)
        except rimless.GaitError as no_candidate:
            assert no_candidate.reason == "NONFINITE_RESULT" and err.reason == "F_NONNEGATIVE", (err.reason,
                                                                                                no_candidate.reason)
        else:
            if err.reason == "ROOT_UNRESOLVED":
                assert not resolved(candidate), candidate
            else:
                with pytest.raises(rimless.GaitError) as at_candidate:
                    analytic.qbar(candidate, t, p)
                assert at_candidate.value.reason == err.reason
    else:
        # The scalar and the array forms evaluate the same formula in another operation order (full
        # function against the pre/pt split): both give a torque, and each zeroes Qbar to rounding.
        for torque in (u, float(analytic.deadbeat_u0(np.array([t]), p)[0])):
            assert resolved(torque), (torque, analytic.qbar(torque, t, p))


@pytest.mark.parametrize("row", [100, 180])
def test_deadbeat_map_finds_every_root_the_bracketing_search_finds(row):
    """Issue #22 part 2: the map's secant starts from the closed form's torque, which at the edges
    of the region of deadbeat gaits is not a gait of the nonlinear walker; it now continues from
    a found neighbour. On rows of the report's 200 x 200 map it misses nothing that the slow
    bracketing search over the valid u0 interval (hybrid's deadbeat_bracketed) finds, and before
    the continuation it missed 2 (row 100) and 1 (row 180) of them."""
    import dataclasses

    from report import atlas_data
    from rimless import atlas
    from rimless.hybrid._analyses import deadbeat_bracketed
    axes = atlas_data.axes(rimless.Params())
    phi, t = float(axes["phi"][row]), axes["deadbeat_t_set"][:100]   # every root of these rows lies here
    mapped = atlas.deadbeat_map([phi], t, rimless.Params(), "nonlinear").value[0]
    bracketed, _ = deadbeat_bracketed(t, dataclasses.replace(rimless.Params(), phi=phi), "nonlinear", atlas.DEADBEAT_TOL)
    assert np.isfinite(bracketed).sum() >= 50
    assert np.array_equal(np.isfinite(mapped), np.isfinite(bracketed))
    both = np.isfinite(mapped)
    assert np.max(np.abs(mapped[both] - bracketed[both])) < 1e-8
    # Every torque is a gait whose Q̄ vanishes, by the scalar route.
    for u, tt in list(zip(mapped[both], t[both]))[::10]:
        assert abs(hybrid.qbar(u, tt, dataclasses.replace(rimless.Params(), phi=phi))) <= 1e-9
