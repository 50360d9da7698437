"""The stability atlas (rimless.atlas): each map against an independent route, the rescaling
invariance of the dimensionless atlas, the failure vocabulary and the refusals."""
from __future__ import annotations

import numpy as np
import pytest

import rimless
from rimless import analytic, atlas, hybrid

P = rimless.Params()
UNIT = atlas.torque_unit(P)
# A grid across the paper's (u0, T_set) plane that meets gaits and failures of several kinds.
U0 = np.linspace(-0.5, 0.5, 5) * UNIT
T_SET = np.linspace(0.02, 0.42, 5)


def _slopes(params: rimless.Params, n: int) -> np.ndarray:
    lo, hi = analytic.barrier_bounds(params)
    return np.linspace(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo), n)


def _deadbeat_t_sets(params: rimless.Params, n: int) -> np.ndarray:
    t_max = 2.0 * analytic.linear_period(0.0, 0.0, params)
    return np.linspace(t_max / n, t_max, n)


@pytest.fixture(scope="module")
def nonlinear_map() -> atlas.Atlas:
    return atlas.multiplier_map(U0, T_SET, P, "nonlinear")


def test_nonlinear_map_is_the_cvodes_multiplier_and_fails_where_cvodes_fails(nonlinear_map):
    a = nonlinear_map
    assert a.value.shape == a.status.shape == (U0.size, T_SET.size)
    assert 0 < (a.status == 0).sum() < a.status.size       # gaits and failures both met
    for i, j in np.ndindex(a.value.shape):
        u, t = float(U0[i]), float(T_SET[j])
        if a.status[i, j] == 0:
            assert a.value[i, j] == pytest.approx(hybrid.qbar(u, t, P, integrator="cvodes"), abs=1e-9)
        else:
            assert np.isnan(a.value[i, j])
            with pytest.raises(rimless.GaitError):
                hybrid.qbar(u, t, P, integrator="cvodes")


def test_linear_map_is_the_linearised_walkers_simulated_multiplier():
    a = atlas.multiplier_map(U0, T_SET, P, "linear")
    assert (a.status == 0).sum() >= 5
    for i, j in zip(*np.nonzero(a.status == 0)):
        q = hybrid.qbar(float(U0[i]), float(T_SET[j]), P, "linear", integrator="cvodes")
        assert a.value[i, j] == pytest.approx(q, abs=1e-10)
    assert np.all(np.isnan(a.value[a.status != 0]))


def test_failures_carry_the_manifests_codes_and_names(nonlinear_map):
    names = nonlinear_map.reasons()
    assert names and all(analytic.status_message(c) != "unknown status" for c in names)
    assert "SETTLING_TIME" in names.values()
    # A torque too weak to carry the walker over the barrier after the torque phase (-1 N·m for
    # 0.3 s): the atlas gives the code of the reason rimless.hybrid names.
    point = atlas.multiplier_map([-1.0], [0.3], P, "nonlinear")
    assert list(point.reasons().values()) == ["BARRIER_AFTER_TORQUE"] and np.isnan(point.value[0, 0])
    with pytest.raises(rimless.GaitError) as err:
        hybrid.qbar(-1.0, 0.3, P)
    assert err.value.reason == "BARRIER_AFTER_TORQUE"
    # Stronger and longer (-3 N·m for 0.5 s), it turns back before the torque ends, as the
    # closed form (47)'s conditions say too.
    point = atlas.multiplier_map([-3.0], [0.5], P, "nonlinear")
    assert list(point.reasons().values()) == ["NO_REVERSAL_TORQUE_PHASE"] == [analytic.check(-3.0, 0.5, P)]


# One scale in the fast tier, the other two in the broad one (the nonlinear atlas costs ~20 s a scale).
@pytest.mark.parametrize("scale", [(7.0, 0.3, 1.6), pytest.param((1e-2, 1e3, 1e-2), marks=pytest.mark.broad),
                                   pytest.param((1e3, 1e-2, 1e3), marks=pytest.mark.broad)])
@pytest.mark.parametrize("model", atlas.MODELS)
def test_rescaling_mass_length_and_gravity_leaves_the_dimensionless_atlas_unchanged(scale, model):
    M, l, g = scale
    other = rimless.Params(M=P.M * M, l=P.l * l, g=P.g * g, alpha=P.alpha, phi=P.phi)
    x = U0 / UNIT                      # u0/(M g l)
    y = T_SET * P.omega                # ω T_set
    ref, new = (atlas.multiplier_map(x, y, w, model, dimensionless=True) for w in (P, other))
    np.testing.assert_array_equal(new.status, ref.status)
    np.testing.assert_allclose(new.value, ref.value, rtol=0, atol=1e-10)
    assert ref.x_name == "u0/(Mgl)" and ref.y_name == "omega*t_set"
    phis, wt = _slopes(P, 2), _deadbeat_t_sets(P, 4) * P.omega
    ref, new = (atlas.deadbeat_map(phis, wt, w, model, dimensionless=True) for w in (P, other))
    np.testing.assert_array_equal(new.status, ref.status)
    assert (ref.status == 0).any()
    np.testing.assert_allclose(new.value, ref.value, rtol=0, atol=1e-10)


def test_nonlinear_deadbeat_torques_make_the_cvodes_multiplier_vanish_and_match_newton():
    phis, t_sets = _slopes(P, 3), _deadbeat_t_sets(P, 8)
    a = atlas.deadbeat_map(phis, t_sets, P, "nonlinear")
    found = list(zip(*np.nonzero(a.status == 0)))
    assert len(found) >= 3
    assert np.all(np.isnan(a.value[a.status != 0]))
    for i, j in found[:4]:
        p = rimless.Params(phi=float(phis[i]))
        u = float(a.value[i, j])
        assert abs(hybrid.qbar(u, float(t_sets[j]), p, integrator="cvodes")) < 1e-9
        # Newton with the derivative by AD through the fixed point: another root-finder.
        assert u == pytest.approx(hybrid.deadbeat_u0(float(t_sets[j]), p), abs=1e-8)


def test_linear_deadbeat_torques_are_deadbeat_gaits_of_the_linearised_walker():
    phis, t_sets = _slopes(P, 3), _deadbeat_t_sets(P, 5)
    a = atlas.deadbeat_map(phis, t_sets, P, "linear")
    found = list(zip(*np.nonzero(a.status == 0)))
    assert len(found) >= 3 and (a.status != 0).any()
    for i, j in found:
        p = rimless.Params(phi=float(phis[i]))
        assert abs(hybrid.qbar(float(a.value[i, j]), float(t_sets[j]), p, "linear", integrator="cvodes")) < 1e-9
    # Where the closed form refuses, the atlas names the generated function's reason.
    for i, j in zip(*np.nonzero(a.status != 0)):
        with pytest.raises(rimless.GaitError) as err:
            analytic.deadbeat_u0(float(t_sets[j]), rimless.Params(phi=float(phis[i])))
        assert err.value.reason == a.reasons()[int(a.status[i, j])]


def test_the_progress_bar_goes_to_stderr_only_when_asked(capsys, monkeypatch):
    atlas.multiplier_map(U0[:2], T_SET[:2], P, "linear")
    assert capsys.readouterr().err == ""
    # stderr is not a terminal here: the progress is a few lines (rimless._progress), the first
    # after FIRST_LINE_AFTER seconds; a clock of 100 s a reading makes this short map a long run.
    from rimless import _progress
    ticks = iter(range(0, 10**6, 100))
    monkeypatch.setattr(_progress, "_clock", lambda: float(next(ticks)))
    atlas.multiplier_map(U0[:2], T_SET[:2], P, "linear", progress=True)
    captured = capsys.readouterr()
    assert "rimless: progress: multiplier map" in captured.err and captured.out == ""


@pytest.mark.parametrize("call, error", [
    (lambda: atlas.multiplier_map("1.0", T_SET), TypeError),
    (lambda: atlas.multiplier_map(U0, None), TypeError),
    (lambda: atlas.multiplier_map(np.ones((2, 2)), T_SET), ValueError),
    (lambda: atlas.multiplier_map([], T_SET), ValueError),
    (lambda: atlas.multiplier_map(U0, T_SET, model="rigid"), ValueError),
    (lambda: atlas.multiplier_map(U0, T_SET, params="paper"), TypeError),
    (lambda: atlas.deadbeat_map([0.1], [0.2], max_iter=0), ValueError),
])
def test_refusals(call, error):
    with pytest.raises(error):
        call()


@pytest.mark.parametrize("call, reason", [
    (lambda: atlas.multiplier_map([np.nan], T_SET), "NONFINITE_INPUT"),
    (lambda: atlas.deadbeat_map([0.1, np.inf], [0.2]), "NONFINITE_INPUT"),
    (lambda: atlas.deadbeat_map([0.1, 1.0], [0.2]), "SLOPE_BELOW_HALF_ALPHA"),
])
def test_bad_values_are_gait_errors_naming_the_condition(call, reason):
    with pytest.raises(rimless.GaitError) as err:
        call()
    assert err.value.reason == reason
