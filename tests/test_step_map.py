"""The closed-form step map of the linearised walker, its R, the predicted (51) and the basin
(issue #12): derivation proofs, C against the simulator, and bad input."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rimless
from rimless import analytic, hybrid
from verify import step_map_checks as smc

PAPER = (1.0, 0.1)


def test_derivative_at_the_fixed_point_is_eq47_symbolically():
    # The proofs raise RuntimeError when an identity fails; they return True/the constant k.
    from walkers.rimless_wheel.derivation import step_map
    assert step_map.multiplier_at_fixed_point_proof() is True
    k = step_map.fixed_point_identity()
    assert k != 0 and not k.free_symbols & {step_map.thd_minus, step_map.t_set}
    assert step_map.second_order_coefficient_short() is not None


# verify's step-map checks (map vs simulator, R, Eq. (51), basin) run in test_verify.py, once.


def test_fixed_point_and_multiplier_of_the_map():
    u, t = PAPER
    v = analytic.steady_post_impact_velocity(u, t)
    assert abs(analytic.step_map(v, u, t) - v) < 1e-14
    assert abs(analytic.pre_impact_velocity(v, u, t) - analytic.steady_velocity(u, t)) < 1e-14
    assert abs(analytic.step_multiplier(v, u, t) - analytic.qbar(u, t)) < 1e-14


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.floats(1.2, 2.3), st.floats(-1.0, 2.0), st.floats(0.01, 0.3))
def test_step_multiplier_is_the_derivative_of_the_c_map(v, u, t):
    """Every drawn step completes (measured on a 301 x 291 grid of (u0, T_set): from θ̇⁺ in
    1.15 … 2.35 every step does), so every example compares; a step that fails raises here."""
    h = 1e-5
    up, down = analytic.pre_impact_velocity(v + h, u, t), analytic.pre_impact_velocity(v - h, u, t)
    # Central difference: truncation h²|f'''|/6 < 1e-9 here, rounding 1e-16/h = 1e-11.
    assert abs((up - down) / (2 * h) - analytic.step_multiplier(v, u, t)) < 1e-8


def test_step_map_matches_one_simulated_step_at_random_points(rng):
    """12 random gaits (points without a gait are drawn again, at most 60 draws), one step each
    from a random θ̇⁺ of the basin: all 12 compared."""
    worst, compared = 0.0, 0
    for _ in range(60):
        u, t = rng.uniform(-1, 2), rng.uniform(0.0, 0.3)
        if analytic.check(u, t) != "OK" or t == 0:
            continue
        low, high = analytic.basin(u, t)
        v = rng.uniform(low, min(high, 3.0))
        worst = max(worst, abs(analytic.step_map(v, u, t) - hybrid.step(v, u, t, model="linear").thd_plus))
        compared += 1
        if compared == 12:
            break
    assert compared == 12
    assert worst < 1e-10


def test_energy_step_map_matches_full_step_both_models():
    u, t = PAPER
    for model in ("linear", "nonlinear"):
        for v in (0.9, 1.3, 2.0):
            assert abs(hybrid.step_map(v, u, t, model=model) - hybrid.step(v, u, t, model=model).thd_plus) < 1e-10


def test_R_is_half_the_second_derivative_of_the_c_map():
    u, t = PAPER
    v = analytic.steady_post_impact_velocity(u, t)
    fd = smc.second_difference(lambda x: analytic.pre_impact_velocity(x, u, t), v, 1e-3)
    assert abs(fd - analytic.qbar_second_order(u, t)) < 1e-7
    # R = (1 - Q̄²)/(2 θ̇⁻_eq) > 0 wherever |Q̄| < 1.
    assert analytic.qbar_second_order(u, t) > 0


def test_paper_qbar_closed_form_equals_simulation_at_the_paper_point():
    u, t = PAPER
    mean, per_step = analytic.paper_qbar(u, t)
    sim_mean, sim_steps = hybrid.paper_qbar(u, t, model="linear")
    assert per_step.shape == (5,)
    assert abs(mean - sim_mean) < 1e-10
    assert np.max(np.abs(per_step - sim_steps)) < 1e-9
    assert mean > analytic.qbar(u, t)        # the paper's "slightly above (47)"


def test_second_order_estimate_error_is_quadratic_in_d0():
    u, t = PAPER
    errs = [abs(analytic.paper_qbar_second_order(u, t, d0=d) - analytic.paper_qbar(u, t, d0=d)[0])
            for d in (0.02, 0.01)]
    # O(d0²): halving d0 divides the error by about 4.
    assert 3.5 < errs[0] / errs[1] < 4.5
    # And the first-order term is what the estimate adds to (47).
    assert abs(analytic.paper_qbar_second_order(u, t, d0=1e-9) - analytic.qbar(u, t)) < 1e-9


def test_basin_paper_point_ends_and_reasons():
    b = analytic.basin(*PAPER)
    low, high = b
    assert 0 < low < analytic.steady_post_impact_velocity(*PAPER) < high
    assert (b.low_reason, b.high_reason) == ("STEP_BARRIER_AFTER_TORQUE", "STEP_SETTLING_TIME")
    nl = hybrid.basin(*PAPER, model="nonlinear")
    assert nl.high_reason == "FLIGHT" and nl.high < high
    lin = hybrid.basin(*PAPER, model="linear")
    assert abs(lin.low - low) < 1e-10 and abs(lin.high - high) < 1e-10


def test_basin_arrays_match_scalar_calls():
    u = np.array([1.0, -0.5, 2.0])
    t = np.array([0.1, 0.2, 0.2])
    low, high = analytic.basin_arrays(u, t)
    for k in range(3):
        b = analytic.basin(u[k], t[k])
        # The batch form hoists parameter-only terms, so the last bits may differ.
        assert abs(low[k] - b.low) < 1e-14 * b.low and abs(high[k] - b.high) < 1e-14 * b.high


@pytest.mark.parametrize("v, reason", [(-0.1, "FORWARD_POST_IMPACT"), (0.5, "STEP_BARRIER_AFTER_TORQUE"),
                                       (20.0, "STEP_SETTLING_TIME")])
def test_step_map_bad_steps_name_the_condition(v, reason):
    with pytest.raises(rimless.GaitError) as err:
        analytic.step_map(v, *PAPER)
    assert err.value.reason == reason


def test_step_map_reversal_and_edges():
    with pytest.raises(rimless.GaitError) as err:
        analytic.step_map(0.3, -30.0, 0.1)
    assert err.value.reason == "STEP_NO_REVERSAL_TORQUE_PHASE"
    with pytest.raises(rimless.GaitError) as err:
        analytic.step_map(math.nan, *PAPER)
    assert err.value.reason == "NONFINITE_INPUT"
    with pytest.raises(rimless.GaitError) as err:
        analytic.step_map(1.0, 1.0, -0.1)
    assert err.value.reason == "T_SET_NONNEGATIVE"
    out = analytic.step_map(np.array([-0.1, 1.3, 20.0]), *PAPER)
    assert np.isnan(out[0]) and np.isnan(out[2]) and np.isfinite(out[1])
    # T_set = 0: the passive walker, P(θ̇⁺) = cos α √(θ̇⁺² + 2αφω²) for any θ̇⁺ > 0.
    p = rimless.Params()
    v = 1.2
    passive = math.cos(p.alpha) * math.sqrt(v**2 + 2 * p.alpha * p.phi * p.omega**2)
    assert abs(analytic.step_map(v, 1.0, 0.0) - passive) < 1e-14


def test_basin_and_paper_qbar_bad_input():
    with pytest.raises(rimless.GaitError) as err:
        analytic.basin(1.0, 0.7)
    assert err.value.reason == "SETTLING_TIME"
    with pytest.raises(rimless.GaitError) as err:
        analytic.basin(1.0, 0.0)
    assert err.value.reason == "NONFINITE_RESULT"
    with pytest.raises(rimless.GaitError) as err:
        analytic.paper_qbar(1.0, 0.1, d0=0.0)
    assert err.value.reason == "NONFINITE_INPUT"
    with pytest.raises(ValueError):
        analytic.paper_qbar(1.0, 0.1, steps=0)
    with pytest.raises(rimless.GaitError) as err:
        analytic.paper_qbar(1.0, 0.1, d0=-1.0)   # the walk starts below the basin
    assert err.value.reason == "STEP_BARRIER_AFTER_TORQUE"


def test_totter_mode_basin_pulls_back_an_end():
    # Q̄ < 0 in the nonlinear model at (-0.5, 0.9): the map is decreasing, and the upper end is the
    # preimage of the lower one; a walk from just above it fails on its second step.
    b = hybrid.basin(-0.5, 0.9, model="nonlinear")
    assert hybrid.qbar(-0.5, 0.9) < 0
    assert b.high_step == 2 and b.high_reason == b.low_reason
    assert abs(hybrid.step_map(b.high, -0.5, 0.9) - b.low) < 1e-8


def test_return_map_multiplier_is_the_step_maps_slope_not_qbar():
    """λ = R̄ Q̄ (proved in walkers/rimless_wheel/derivation/step_map.py): the central difference of the closed-form step
    map at its fixed point is analytic.multiplier (0.5379392294 at the paper's point), not
    analytic.qbar (0.7607609540); the passive wheel's is cos²α (0.5 for 4 legs); and the simulated
    walker's hybrid.multiplier is the central difference of its own step map."""
    import sympy as sp

    from walkers.rimless_wheel.derivation import step_map as derived_step_map
    from walkers.rimless_wheel.derivation.model import impact_velocity_ratio
    from walkers.rimless_wheel.derivation.stance import qbar_eta_form
    lam = derived_step_map.return_map_multiplier()
    assert sp.simplify(lam - impact_velocity_ratio() * qbar_eta_form()) == 0
    v, h = analytic.steady_post_impact_velocity(1.0, 0.1), 1e-5
    fd = (analytic.step_map(v + h, 1.0, 0.1) - analytic.step_map(v - h, 1.0, 0.1)) / (2 * h)
    assert abs(fd - analytic.multiplier(1.0, 0.1)) < 1e-8
    assert abs(fd - 0.5379392294) < 1e-9 and abs(analytic.qbar(1.0, 0.1) - 0.7607609540) < 1e-9
    alpha = rimless.Params().alpha
    assert abs(analytic.multiplier(0.0, 0.1) - math.cos(alpha) ** 2) < 1e-14
    assert abs(hybrid.multiplier(0.0, 0.1, model="nonlinear") - math.cos(alpha) ** 2) < 1e-10
    for model in ("linear", "nonlinear"):
        fp = hybrid.fixed_point(1.0, 0.1, model=model)
        w = fp.thd_plus
        fdn = (hybrid.step_map(w + h, 1.0, 0.1, model=model) - hybrid.step_map(w - h, 1.0, 0.1, model=model)) / (2 * h)
        assert abs(fdn - fp.multiplier) < 1e-7, model
        assert fp.multiplier == hybrid.multiplier(1.0, 0.1, model=model)
        assert fp.qbar == hybrid.qbar(1.0, 0.1, model=model)
        assert abs(fp.multiplier - math.cos(alpha) * fp.qbar) < 1e-15
