"""The simulated walker answers the same in any units: its CVODES route integrates in the walker's
own time and velocity scales (1/ω, ω), so rescaling M, l and g leaves every dimensionless result."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rimless
from rimless import analytic, hybrid

PAPER = rimless.Params()
U0, T_SET = 1.0, 0.1


def _rescaled(M: float, l: float, g: float) -> tuple[rimless.Params, float, float, float]:
    """The paper's walker in other units: (params, u0, t_set, ω ratio) with u0/(Mgl), ωT_set kept."""
    p = rimless.Params(M=M, l=l, g=g)
    torque, rate = (p.M * p.g * p.l) / (PAPER.M * PAPER.g * PAPER.l), p.omega / PAPER.omega
    return p, U0 * torque, T_SET / rate, rate


@pytest.mark.parametrize("M, l, g", [(1e-3, 1.0, 1.0), (1e3, 1e3, 1e-3), (1e-3, 1e-3, 1e3), (1.0, 1e3, 1e3),
                                     (1.0, 2200.0, 9.81), (50.0, 0.02, 1.6)])
@pytest.mark.parametrize("model", hybrid.MODELS)
def test_cvodes_fixed_point_is_the_same_in_any_units(M, l, g, model):
    reference = hybrid.fixed_point(U0, T_SET, PAPER, model, integrator="cvodes")
    p, u0, t_set, rate = _rescaled(M, l, g)
    fp = hybrid.fixed_point(u0, t_set, p, model, integrator="cvodes")
    assert fp.integrator == "cvodes"
    assert abs(fp.qbar - reference.qbar) < 2e-11
    assert fp.thd_plus / rate == pytest.approx(reference.thd_plus, rel=1e-12)
    assert fp.period * rate == pytest.approx(reference.period, rel=1e-12)


def test_a_slow_walker_with_a_29_second_step_walks():
    """l = 2200 m: T* ≈ 29 s, where integrating in SI units with absolute tolerances failed."""
    p, u0, t_set, _ = _rescaled(1.0, 2200.0, 9.81)
    assert 25 < analytic.linear_period(u0, t_set, p) < 35
    for integrator in hybrid.INTEGRATORS:
        fp = hybrid.fixed_point(u0, t_set, p, "linear", integrator=integrator)
        assert abs(fp.qbar - analytic.qbar(u0, t_set, p)) < 2e-11


@pytest.mark.parametrize("M, l, g", [(1e-3, 1e3, 1.0), (1e3, 1e-3, 1e3)])
def test_failure_reasons_do_not_depend_on_units(M, l, g):
    p, _, _, rate = _rescaled(M, l, g)
    torque = (p.M * p.g * p.l) / (PAPER.M * PAPER.g * PAPER.l)
    for u0, t_set in ((-2.0, 0.15), (1.0, 0.7)):
        with pytest.raises(rimless.GaitError) as si:
            hybrid.fixed_point(u0, t_set, PAPER, integrator="cvodes")
        with pytest.raises(rimless.GaitError) as scaled:
            hybrid.fixed_point(u0 * torque, t_set / rate, p, integrator="cvodes")
        assert scaled.value.reason == si.value.reason


@settings(max_examples=2500, deadline=None, derandomize=True)
@given(legs=st.integers(5, 16), slope=st.floats(0.02, 0.98), u=st.floats(-3, 3), wt=st.floats(0, 2.5),
       logs=st.tuples(*[st.floats(-6, 6)] * 3))
def test_property_analytic_verdict_and_qbar_in_any_units(walker, legs, slope, u, wt, logs):
    """Q̄ depends only on (α, φ, u0/(Mgl), ωT_set): M, l, g over 10^-6..10^6 give the same Q̄, the
    same verdict and the same reason from check, the scalar call and the array call."""
    base = walker(2 * math.pi / legs, slope)
    p = walker(2 * math.pi / legs, slope, *(10.0 ** s for s in logs))
    u0, t_set = u * p.M * p.g * p.l, wt / p.omega
    reason = analytic.check(u0, t_set, p)
    assert reason == analytic.check(u, wt, base)
    array = analytic.qbar(np.array([u0]), t_set, p)[0]
    if reason == "OK":
        assert abs(analytic.qbar(u0, t_set, p) - analytic.qbar(u, wt, base)) < 1e-12
        assert abs(array - analytic.qbar(u0, t_set, p)) < 1e-15
    else:
        assert math.isnan(array)
        with pytest.raises(rimless.GaitError) as err:
            analytic.qbar(u0, t_set, p)
        assert err.value.reason == reason


@settings(max_examples=120, deadline=None, derandomize=True)
@given(legs=st.integers(5, 16), slope=st.floats(0.05, 0.95), u=st.floats(-1.5, 1.5), wt=st.floats(0, 1.5),
       logs=st.tuples(*[st.floats(-3, 3)] * 3))
def test_property_linear_walker_walks_where_the_closed_form_says_in_any_units(walker, legs, slope, u, wt, logs):
    """The rescaled linear walker has a gait exactly where the closed form says, and its multiplier
    is the unit walker's (M = l = g = 1) to 1e-11, on either route. (Against (47) itself the
    simulator is held to 1e-10 in make verify; on long steps, ωT* near 5, it is 8e-11 off.)"""
    unit = walker(2 * math.pi / legs, slope)
    p = walker(2 * math.pi / legs, slope, *(10.0 ** s for s in logs))
    u0, t_set = u * p.M * p.g * p.l, wt / p.omega
    reason = analytic.check(u0, t_set, p)
    assert reason == analytic.check(u, wt, unit)
    if reason == "OK":
        scaled, reference = hybrid.fixed_point(u0, t_set, p, "linear"), hybrid.fixed_point(u, wt, unit, "linear")
        assert abs(scaled.qbar - reference.qbar) < 1e-11
        assert abs(scaled.qbar - analytic.qbar(u0, t_set, p)) < 1e-10
    else:
        with pytest.raises(rimless.GaitError):
            hybrid.fixed_point(u0, t_set, p, "linear")
