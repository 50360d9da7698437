"""rimless.hybrid: its API, its failure modes, and the CasADi behaviour it relies on."""
from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rimless
from rimless import analytic, hybrid
from rimless.hybrid import _fixed_point, _flow


def test_step_returns_consistent_velocities():
    s = hybrid.step(1.3, 1.0, 0.1)
    assert s.thd_plus == pytest.approx(math.cos(math.pi / 4) * s.thd_minus, rel=1e-15)
    assert 0.1 < s.period < 2.0 and math.isnan(s.multiplier)
    assert not math.isnan(hybrid.step(1.3, 1.0, 0.1, multiplier=True).multiplier)


def test_simulation_converges_to_the_fixed_point_for_both_models():
    import gait_reference
    for model in hybrid.MODELS:
        fp = hybrid.fixed_point(1.0, 0.1, model=model)
        sim = hybrid.simulate(fp.thd_plus + 0.2, 1.0, 0.1, 40, model=model)
        assert sim.thd_minus.shape == (40,) and sim.thd_plus.shape == (41,) and sim.period.shape == (40,)
        assert abs(sim.thd_minus[-1] - fp.thd_minus) < 1e-8


def test_passive_walker_is_u0_or_tset_zero():
    a = hybrid.simulate(1.2, 0.0, 0.3, 3)
    b = hybrid.simulate(1.2, 2.0, 0.0, 3)
    np.testing.assert_allclose(a.thd_minus, b.thd_minus, rtol=1e-12)


def test_dense_trajectory_ends_at_each_impact():
    sim = hybrid.simulate(1.3, 1.0, 0.1, 2, trajectory=True)
    assert sim.t.shape == sim.theta.shape == sim.thd.shape and np.all(np.diff(sim.t) >= 0)
    p = rimless.Params()
    assert np.max(sim.theta) == pytest.approx(p.phi + p.alpha / 2, abs=1e-9)
    assert sim.t[-1] == pytest.approx(sim.period.sum(), rel=1e-12)


def test_linear_fixed_point_matches_closed_form():
    fp = hybrid.fixed_point(0.5, 0.05, model="linear")
    assert fp.thd_minus == pytest.approx(analytic.steady_velocity(0.5, 0.05), abs=1e-10)
    assert fp.qbar == pytest.approx(analytic.qbar(0.5, 0.05), abs=1e-10)


def test_falls_back_during_torque_phase():
    with pytest.raises(rimless.GaitError) as err:
        hybrid.step(1.0, -30.0, 0.1)
    assert err.value.reason == "STEP_NO_REVERSAL_TORQUE_PHASE" and "torque phase" in str(err.value)


def test_falls_back_over_the_barrier():
    """The issue's example: u0 = -2 N m, T_set = 0.15 s on the paper's parameters."""
    for model in hybrid.MODELS:
        with pytest.raises(rimless.GaitError) as err:
            hybrid.fixed_point(-2.0, 0.15, model=model)
        assert err.value.reason == "BARRIER_AFTER_TORQUE"
        assert analytic.check(-2.0, 0.15) == "BARRIER_AFTER_TORQUE"   # the closed form's verdict, same name
    with pytest.raises(rimless.GaitError) as err:
        hybrid.step(0.9, -2.0, 0.15)
    assert err.value.reason == "STEP_BARRIER_AFTER_TORQUE"


def test_impact_before_tset_is_the_settling_time_condition():
    with pytest.raises(rimless.GaitError) as err:
        hybrid.step(1.3, 1.0, 0.7)
    assert err.value.reason == "STEP_SETTLING_TIME"
    with pytest.raises(rimless.GaitError) as err:
        hybrid.fixed_point(1.0, 0.7, model="linear")
    assert err.value.reason == "SETTLING_TIME"


def test_flight_in_the_nonlinear_model():
    p = rimless.Params(alpha=math.pi / 3, phi=0.3)
    with pytest.raises(rimless.GaitError) as err:
        hybrid.fixed_point(0.0, 0.0, p, "nonlinear")
    assert err.value.reason == "FLIGHT" and "contact reaction" in str(err.value)
    # The generated route finds the gait and its own flight check, at the minimum of N along the
    # passive phase, rejects it; the CVODES route, which samples N, names the same condition.
    status, gait = hybrid.generated_gait(0.0, 0.0, p, "nonlinear")
    assert analytic._STATUS_NAMES[status] == "FLIGHT"
    assert abs(gait["residual"]) < 1e-12 and gait["min_normal_reaction"] < 0
    with pytest.raises(rimless.GaitError) as err:
        hybrid.fixed_point(0.0, 0.0, p, "nonlinear", integrator="cvodes")
    assert err.value.reason == "FLIGHT"
    # The linear model has no ground reaction and walks there.
    linear = hybrid.fixed_point(0.0, 0.0, p, "linear")
    assert linear.thd_plus > 0 and linear.integrator == "generated"


@pytest.mark.parametrize("args, reason", [
    ((math.nan, 1.0, 0.1), "NONFINITE_INPUT"), ((1.3, 1.0, -0.1), "T_SET_NONNEGATIVE"),
    ((-1.0, 1.0, 0.1), "FORWARD_POST_IMPACT"),
])
def test_bad_step_inputs(args, reason):
    with pytest.raises(rimless.GaitError) as err:
        hybrid.step(*args)
    assert err.value.reason == reason


def test_unknown_model_is_an_error():
    with pytest.raises(ValueError, match="model must be one of"):
        hybrid.step(1.3, 1.0, 0.1, model="quadratic")


def test_paper_qbar_returns_five_step_values():
    mean, per_step = hybrid.paper_qbar(1.0, 0.1, model="linear")
    assert per_step.shape == (5,) and mean == pytest.approx(per_step.mean())
    assert mean > analytic.qbar(1.0, 0.1)


def test_casadi_rootfinder_derivative_is_the_event_time_correction():
    """What hybrid relies on: d/dv of the rootfinder's τ(v) is -(∂θ/∂v)/θ̇ at the event."""
    m = _flow.machinery("linear")
    p = _flow.param_vector(rimless.Params())
    v = ca.MX.sym("v")
    out = m.step_sensitivity(v, 0.45, 1.0, 0.1, p)
    period = ca.Function("period", [v], [out[1]])
    dperiod = ca.Function("dperiod", [v], [ca.jacobian(out[1], v)])
    v0, h = 1.3, 1e-6
    fd = (float(period(v0 + h)) - float(period(v0 - h))) / (2 * h)
    assert float(dperiod(v0)) == pytest.approx(fd, rel=1e-6)
    # and the same derivative is negative: a faster start reaches the impact sooner
    assert float(dperiod(v0)) < 0


def test_generated_route_serves_the_paper_gait_and_matches_cvodes():
    for model in hybrid.MODELS:
        fast = hybrid.fixed_point(1.0, 0.1, model=model)
        reference = hybrid.fixed_point(1.0, 0.1, model=model, integrator="cvodes")
        assert (fast.integrator, reference.integrator) == ("generated", "cvodes")
        assert abs(fast.qbar - reference.qbar) < 1e-11
        assert abs(fast.thd_plus - reference.thd_plus) < 1e-11 and abs(fast.period - reference.period) < 1e-11
        assert hybrid.qbar(1.0, 0.1, model=model) == fast.qbar


def test_long_steps_and_failures_go_to_cvodes():
    """A torque phase beyond the generated route's reach takes CVODES; a failing gait raises the
    same reason on both routes."""
    p = rimless.Params()
    u, t = -0.35, 1.756   # omega t_set = 5.5: a gait, found by CVODES
    assert hybrid.check(u, t) == "STEP_TOO_LONG" and p.omega * t > _fixed_point._HYBRID["max_torque_angle"]
    assert hybrid.fixed_point(u, t, model="nonlinear").integrator == "cvodes"
    for integrator in hybrid.INTEGRATORS:
        with pytest.raises(rimless.GaitError) as err:
            hybrid.fixed_point(-2.0, 0.15, integrator=integrator)
        assert err.value.reason == "BARRIER_AFTER_TORQUE"


def test_arrays_broadcast_and_agree_with_scalar_calls():
    """The array form: one batch call, the scalar call's bits where it finds a gait, and where it
    does not, the scalar call's reason, unless the reason is UNDECIDED (then the scalar call asks
    CVODES, which may find a gait)."""
    import gait_reference
    u0 = np.array([[1.0], [0.5], [-0.3], [-2.0], [3.8], [-0.35]])
    t_set = np.array([0.1, 0.05, 0.25, 1.756])   # the last beyond the fast route's omega t_set = 5.12
    for model in hybrid.MODELS:
        fp = hybrid.fixed_point(u0, t_set, model=model)
        q = hybrid.qbar(u0, t_set, model=model)
        codes, names = hybrid.status(u0, t_set, model=model), hybrid.check(u0, t_set, model=model)
        assert q.shape == fp.thd_plus.shape == codes.shape == names.shape == (6, 4)
        np.testing.assert_array_equal(q, fp.qbar)
        assert np.array_equal(np.isnan(q), codes != 0) and (codes == 0).sum() >= 8
        undecided = decided_gaits = 0
        for i, j in np.ndindex(q.shape):
            u, t = float(u0[i, 0]), float(t_set[j])
            if codes[i, j] == 0:
                scalar = hybrid.fixed_point(u, t, model=model)
                assert (scalar.qbar, scalar.thd_plus, scalar.period) == (q[i, j], fp.thd_plus[i, j], fp.period[i, j])
                continue
            if names[i, j] in hybrid.UNDECIDED:
                # The scalar call decides by CVODES: a gait, checked against the closed forms
                # (linear) or the independent reference (tests/gait_reference.py), or a reason
                # that is a decision, where the closed form (linear) finds no gait either.
                undecided += 1
                try:
                    scalar = hybrid.fixed_point(u, t, model=model)
                except rimless.GaitError as err:
                    if err.reason in hybrid.UNDECIDED:
                        # CVODES does not decide either (issue #22 part 3, open): then the
                        # independent reference's scan must find no gait there.
                        assert gait_reference.gait(u, t, rimless.Params(), model) is None, (model, u, t, err.reason)
                    if model == "linear":
                        assert analytic.check(u, t) != "OK"
                    continue
                assert scalar.integrator == "cvodes"
                if model == "linear":
                    v, qbar = analytic.steady_post_impact_velocity(u, t), analytic.qbar(u, t)
                else:
                    # The reference's own step from the gait CVODES found (its scan can miss a
                    # window narrower than its grid): the step completes, returns to the same
                    # post-impact velocity, and its variational equation gives the same Q̄.
                    p = rimless.Params()
                    step = gait_reference._pre_impact(scalar.thd_plus, u, t, p, model)
                    assert step is not None, (model, u, t)
                    v, qbar = math.cos(p.alpha) * step[0], step[1]
                assert abs(scalar.thd_plus - v) <= 1e-10 and abs(scalar.qbar - qbar) <= 1e-10 * max(1, abs(qbar))
                decided_gaits += 1
                continue
            with pytest.raises(rimless.GaitError) as err:
                hybrid.fixed_point(u, t, model=model)
            assert err.value.reason == names[i, j]
        assert undecided >= 1 and decided_gaits >= 1     # u0 = -0.35, T_set = 1.756 s: Q̄ near -8.5
    assert hybrid.check(1.0, 0.1) == "OK" and hybrid.status(1.0, 0.1) == 0
    assert hybrid.check(1.0, math.nan) == "NONFINITE_INPUT"


@pytest.mark.parametrize("bad", ["rk4", "", None])
def test_unknown_integrator_is_refused(bad):
    with pytest.raises(ValueError, match="integrator must be one of"):
        hybrid.fixed_point(1.0, 0.1, integrator=bad)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.floats(-1.0, 3.0), st.floats(0.0, 0.4), st.sampled_from(hybrid.MODELS))
def test_array_point_is_the_scalar_call(u0, t_set, model):
    """Any point of an array call: the scalar call's bits where it finds a gait, its reason where
    the fast route decided a failure (UNDECIDED points are where the scalar call asks CVODES)."""
    q = hybrid.qbar(np.array([u0, 1.0]), np.array([t_set, 0.1]), model=model)
    reason = hybrid.check(np.array([u0]), np.array([t_set]), model=model)[0]
    assert q[1] == hybrid.qbar(1.0, 0.1, model=model)
    if reason == "OK":
        assert hybrid.qbar(u0, t_set, model=model) == q[0]
    elif reason not in hybrid.UNDECIDED:
        assert math.isnan(q[0])
        with pytest.raises(rimless.GaitError) as err:
            hybrid.qbar(u0, t_set, model=model)
        assert err.value.reason == reason


def test_array_calls_from_threads_give_the_serial_bits():
    """Array calls of the fast route from 4 Python threads at once, each batch on the C library's
    threads: the serial bits, NaN at the same points."""
    from concurrent.futures import ThreadPoolExecutor
    rng = np.random.default_rng(5)
    batches = [(rng.uniform(-1, 3, 700), rng.uniform(0, 0.3, 700)) for _ in range(8)]
    serial = [hybrid.qbar(u, t) for u, t in batches]
    with ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(lambda b: hybrid.qbar(*b), batches))
    for a, b in zip(serial, threaded):
        np.testing.assert_array_equal(a, b)
    assert all(np.isfinite(a).sum() > 100 for a in serial)


def test_exported_casadi_function_is_the_fast_route_and_differentiates():
    """generated/rimless_wheel/casadi/hybrid_gait_<model>.casadi, (u0, t_set, p) → gait, for graphs such as an
    nlpsol: the C route's gait (the same chain of Taylor pieces, chosen inside the graph), and a
    derivative through its Newton by CasADi AD that matches a central difference of the C route."""
    p = rimless.Params()
    pv = _flow.param_vector(p)
    k = hybrid.GAIT_FIELDS.index("multiplier")
    for model in hybrid.MODELS:
        f = ca.Function.load(str(rimless._library.casadi_dir() / f"hybrid_gait_{model}.casadi"))
        for u0, t_set in ((1.0, 0.1), (-0.3, 0.25)):
            exported = np.array(f(u0, t_set, pv)).ravel()
            _, gait = hybrid.generated_gait(u0, t_set, p, model)
            np.testing.assert_allclose(exported, list(gait.values()), rtol=0, atol=1e-12)
        u = ca.MX.sym("u")
        slope = ca.Function("slope", [u], [ca.jacobian(f(u, 0.1, pv)[k], u)])
        h = 1e-5
        central = (hybrid.qbar(1.0 + h, 0.1, model=model) - hybrid.qbar(1.0 - h, 0.1, model=model)) / (2 * h)
        assert abs(float(slope(1.0)) - central) < 1e-8


def test_long_torque_phases_match_cvodes_and_the_closed_forms():
    """omega T_set from 1.5 up to 5 (the route's bound 5.12): the fast route's gait against CVODES
    (nonlinear) and the closed forms (47), T* (linearised), relative to max(1, |multiplier|)."""
    from verify import hybrid_checks as hc
    records = hc.check_long_torque_phases()
    assert len(records) == 8
    for rec in records:
        assert rec["passed"], rec


def test_long_torque_phase_at_the_bound():
    """One gait at omega T_set = 5, its multiplier -4.1 (deviations grow like e^5): the fast route
    decides it and agrees with CVODES; just beyond the bound the route declines."""
    p = rimless.Params()
    t = 5.0 / p.omega
    fast = hybrid.fixed_point(-0.3, t)
    reference = hybrid.fixed_point(-0.3, t, guess=fast.thd_plus, integrator="cvodes")
    assert fast.integrator == "generated" and reference.integrator == "cvodes"
    assert fast.qbar < -4
    assert abs(fast.qbar - reference.qbar) <= 1e-11 * abs(reference.qbar)
    assert abs(fast.thd_plus - reference.thd_plus) <= 1e-11 and abs(fast.period - reference.period) <= 1e-11
    bound = _fixed_point._HYBRID["max_torque_angle"]
    assert bound >= 5
    assert hybrid.check(-0.3, 1.001 * bound / p.omega) == "STEP_TOO_LONG"


def test_narrow_window_next_to_the_barrier():
    """A gait in a narrow window next to the barrier, as the array and the scalar calls see it.
    Reference: tests/gait_reference.py (SciPy DOP853 at rtol 1e-13 with the variational equation,
    the passive phase by its energy integral, brentq), which finds the gait by its own scan; it
    agrees with mpmath's Taylor integrator at 30 digits to 2e-16. Measured: the fast route within
    3e-15 (θ̇⁺) and 8e-15 (Q̄) of it; CVODES's multiplier is off by 3.6e-10 on this long step
    (omega (T_set + tau) = 6.9), which the old golden value, CVODES's own output, carried."""
    import gait_reference
    u, t = -2.5042968, 0.07366003408779061
    thd_plus, qbar = gait_reference.gait(u, t, rimless.Params())
    assert 1.08 < thd_plus < 1.09 and 0.5 < qbar < 0.6      # the gait this test is about
    fast = hybrid.fixed_point(u, t)
    assert fast.integrator == "generated"
    assert abs(fast.thd_plus - thd_plus) <= 1e-12
    assert abs(fast.qbar - qbar) <= 1e-12
    assert float(hybrid.qbar(np.array([u]), np.array([t]))[0]) == fast.qbar


def test_both_routes_accept_a_gait_by_the_one_check():
    """The CVODES route's gait passes through rimless_hybrid_accept_gait, the generated route's
    conditions without its resolution bounds: the same verdict, named the same, from both routes;
    and the generated route's check is that one plus its bounds."""
    import ctypes
    from rimless import _library
    from rimless.hybrid import _fixed_point
    p = rimless.Params(alpha=math.pi / 3, phi=0.3)                 # a gait that lifts off (FLIGHT)
    for integrator in hybrid.INTEGRATORS:
        with pytest.raises(rimless.GaitError) as err:
            hybrid.fixed_point(0.0, 0.0, p, "nonlinear", integrator=integrator)
        assert err.value.reason == "FLIGHT"
    gait = _fixed_point._cvodes_gait(*(lambda fp: (fp.thd_plus,))(
        hybrid.fixed_point(1.0, 0.1, integrator="cvodes")), 1.0, 0.1, rimless.Params(), "nonlinear")
    buf = (ctypes.c_double * len(gait))(*gait)
    lib = _library.load()
    assert lib.rimless_hybrid_accept_gait(0, buf) == 0 and lib.rimless_hybrid_check_gait(0, buf) == 0
    buf[hybrid.GAIT_FIELDS.index("torque_angle")] = 1e3             # beyond the generated route's resolution
    assert lib.rimless_hybrid_accept_gait(0, buf) == 0
    assert analytic._STATUS_NAMES[lib.rimless_hybrid_check_gait(0, buf)] == "STEP_TOO_LONG"
    buf[hybrid.GAIT_FIELDS.index("energy_margin")] = -1e-3
    assert analytic._STATUS_NAMES[lib.rimless_hybrid_accept_gait(0, buf)] == "BARRIER_AFTER_TORQUE"


def test_a_failed_integration_is_an_error_and_prints_nothing(capfd):
    """CVODES fails on a torque of -1e308 N·m: a GaitError, and CasADi prints no nested call's
    inputs (the flows are called directly, the nested rootfinder reports instead of raising)."""
    with pytest.raises(rimless.GaitError):
        hybrid.qbar(-1e308, 0.1)
    with pytest.raises(rimless.GaitError):
        hybrid.step(1.5, 1.0, 1000.0)
    captured = capfd.readouterr()
    assert "Input 0" not in captured.err + captured.out


def test_fixed_point_is_a_gait_the_protocols_in_every_field():
    """The wheel's fixed_point gives a rimless.Gait (issue #26): the protocol's gait of the wheel
    in every field of rimless.Gait, with theta_dot^- and the route taken besides."""
    import dataclasses
    import pickle
    import warnings
    p = rimless.Params(phi=0.12)
    for integrator in hybrid.INTEGRATORS:
        g = hybrid.fixed_point(1.0, 0.1, p, "linear", integrator=integrator)
        protocol = rimless.walker().gait(p, model="linear", u0=1.0, t_set=0.1)
        assert isinstance(g, rimless.Gait) and g.integrator == integrator
        if integrator == "generated":
            assert all(getattr(g, f.name) == getattr(protocol, f.name) for f in dataclasses.fields(rimless.Gait))
        assert g.state == (_flow.impact(p)[0], g.thd_plus) and g.eigenvalues == (complex(g.multiplier), 0j)
        assert g.multiplier == math.cos(p.alpha) * g.qbar and g.stable and g.inputs == {"u0": 1.0, "t_set": 0.1}
        assert g.thd_plus == pytest.approx(math.cos(p.alpha) * g.thd_minus, rel=1e-12)
        copy = pickle.loads(pickle.dumps(g))
        assert copy == g and type(copy) is hybrid.WheelGait and copy.thd_minus == g.thd_minus
        assert repr(g).startswith("WheelGait(walker='rimless_wheel', name='period_one', model='linear', u0=1.0")
    batch = hybrid.fixed_point([1.0, 2.0], 0.1, p)
    assert isinstance(batch, hybrid.GaitArrays) and batch.thd_plus.shape == (2,)
    assert batch.thd_plus[0] == hybrid.fixed_point(1.0, 0.1, p).thd_plus
    with pytest.warns(DeprecationWarning, match="rimless.hybrid.FixedPoint is deprecated"):
        assert hybrid.FixedPoint is hybrid.WheelGait
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert hybrid.fixed_point(1.0, 0.1).thd_minus > 0    # the old fields read without a warning
    with pytest.raises(AttributeError, match="no attribute 'FixedPoints'"):
        getattr(hybrid, "FixedPoints")  # noqa: B009
