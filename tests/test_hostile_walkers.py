"""Hostile input that escaped (issue #30 item 4): each case of the issue, then Hypothesis.

The cases: a 400-digit integer in a TOML file (OverflowError with a traceback), UFuncTypeErrors
out of invariant_basin, a masked array read as a walker's state, xtol=inf accepted by
period_doubling_slope, on_constraint(nan, 1.0) and design.margins(nan, 0.1) answering NaN, a dict
as a guess read by its keys and failing only after seconds of Newton. Each is now refused with
GaitError, TypeError or ValueError naming the argument, before any simulation; the CLI exits 2
with one line.

The property tests draw masked arrays, huge integers, dicts, sets, NaN and infinite values for
every state, tolerance and scalar these functions take.
"""
from __future__ import annotations

import math
import subprocess
import sys
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rimless
from rimless import analytic, design, hybrid, params

ALLOWED = (rimless.GaitError, TypeError, ValueError)
SIMPLEST = rimless.walker("simplest_walker").hybrid
COMPASS = rimless.walker("compass_gait").hybrid
POSTURE = rimless.walker("compass_posture")
STATE = (0.2, 0.4, -0.2, -0.02)
# A refusal comes before any simulation: well under the shortest step's cost.
FAST = 0.5


def _refused(call, error=ALLOWED, reason=None):
    """Run `call`, require `error` (with `reason` if given) within FAST seconds; return it."""
    start = time.perf_counter()
    with pytest.raises(error) as caught:
        call()
    elapsed = time.perf_counter() - start
    assert elapsed < FAST, f"refused after {elapsed:.2f} s"
    assert type(caught.value).__module__ != "numpy._core._exceptions", caught.value   # no UFuncTypeError
    if reason is not None:
        assert caught.value.reason == reason, caught.value
    return caught.value


# ---- the cases ---------------------------------------------------------------------------
@pytest.mark.parametrize("line, key", [("M = 1.0", "model.M"), ("steps = 5", "experiment.steps"),
                                       ("u0 = 1.0", "control.u0")])
def test_a_400_digit_integer_in_a_params_file_is_refused(tmp_path, line, key):
    """Before: OverflowError (int too large to convert to float) with a traceback."""
    text = params.DEFAULT_PARAMS_FILE.read_text(encoding="utf-8")
    assert line in text
    path = tmp_path / "huge.toml"
    path.write_text(text.replace(line, line.split("=")[0] + "= " + "9" * 400), encoding="utf-8")
    error = _refused(lambda: params.load_experiment(path), rimless.GaitError, "PARAMS_FILE")
    assert key in str(error) and "finite" in str(error) and len(str(error)) < 300
    proc = subprocess.run([sys.executable, "-m", "rimless", "qbar", "1", "0.1", "--params", str(path)],
                          capture_output=True, text=True, timeout=120, check=False)
    # Every section is read (the model's and the experiment's and control's alike): exit 2, one line.
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert proc.stderr.startswith("rimless: PARAMS_FILE: ") and key in proc.stderr, proc.stderr
    assert proc.stdout == ""


@pytest.mark.parametrize("value", [np.array(["x"]), np.array([np.datetime64("2020-01-01")]),
                                   np.array([np.timedelta64(1)]), np.array([b"1"])])
def test_invariant_basins_step_must_return_a_real_number(value):
    """Before: UFuncTypeError (ufunc 'greater' did not contain a loop ...), naming nothing."""
    import scipy.optimize  # noqa: F401  (imported by invariant_basin first: not the refusal's time)
    error = _refused(lambda: analytic.invariant_basin(analytic.Basin(0.9, 7.0, "A", "B"), lambda v: value, 1.2),
                     TypeError)
    assert "step(thd_plus)" in str(error)


@pytest.mark.parametrize("value", [np.timedelta64(1), np.datetime64("2020-01-01")])
def test_numpy_times_are_no_numbers(value):
    """Before: np.timedelta64(1) (a NumPy integer) was read as 1.0 by design.margins, on_constraint, ..."""
    _refused(lambda: design.margins(value, 0.1), TypeError)
    _refused(lambda: POSTURE.hybrid.on_constraint(value, 1.0), TypeError)
    _refused(lambda: design.parse_goal("qbar", value), TypeError)


@pytest.mark.parametrize("method", ["step_map", "fixed_point", "jacobians", "trajectory"])
@pytest.mark.parametrize("hybrid_n", [SIMPLEST, COMPASS], ids=["simplest_walker", "compass_gait"])
def test_a_masked_array_is_no_state(hybrid_n, method):
    """Before: the mask was dropped and the masked entry simulated (17 s on the compass gait)."""
    masked = np.ma.masked_array(STATE, mask=[True, False, False, False])
    error = _refused(lambda: getattr(hybrid_n, method)(masked), TypeError)
    assert "masked" in str(error)


@pytest.mark.parametrize("guess", [{0: 0.2, 1: 0.4, 2: -0.2, 3: -0.02}, {}, {0.2, 0.4, -0.2, -0.02}, "abcd"])
def test_a_dict_as_a_guess_is_refused_at_once(guess):
    """Before: compass_posture read a dict's keys as the state and ran Newton from it (1.8 s)."""
    _refused(lambda: POSTURE.hybrid.fixed_point(0.0, 0.0, guess=guess), TypeError)
    _refused(lambda: SIMPLEST.fixed_point(guess), TypeError)
    _refused(lambda: COMPASS.period_doubling_slope((0.075, 0.0785), guess), TypeError)


@pytest.mark.parametrize("xtol", [math.inf, math.nan, 0.0, -1e-11, -math.inf])
def test_period_doubling_slope_refuses_a_tolerance_that_is_not_finite_and_positive(xtol):
    """Before: xtol=inf returned the first secant iterate; NaN ran all 200 iterations."""
    error = _refused(lambda: COMPASS.period_doubling_slope((math.radians(4.3), math.radians(4.5)), STATE,
                                                           xtol=xtol), ValueError)
    assert "xtol" in str(error)


@pytest.mark.parametrize("tol", [math.inf, math.nan, 0.0, -1.0])
def test_deadbeat_u0_refuses_a_tolerance_that_is_not_finite_and_positive(tol):
    """Before: tol=inf was accepted (every scanned torque within it)."""
    assert "tol" in str(_refused(lambda: hybrid.deadbeat_u0(0.9, tol=tol), ValueError))


@pytest.mark.parametrize("theta, thd", [(math.nan, 1.0), (0.1, math.nan), (math.inf, 1.0), (0.1, -math.inf)])
def test_on_constraint_refuses_non_finite_values(theta, thd):
    """Before: on_constraint(nan, 1.0) returned (nan, nan, 1.0, -1.0)."""
    _refused(lambda: POSTURE.hybrid.on_constraint(theta, thd), rimless.GaitError, "NONFINITE_INPUT")
    assert POSTURE.hybrid.on_constraint(0.1, 1.0)[1] == pytest.approx(2 * POSTURE.Params().phi - 0.1, abs=1e-15)


@pytest.mark.parametrize("u0, t_set", [(math.nan, 0.1), (1.0, math.nan), (math.inf, 0.1), (1.0, -math.inf),
                                       (10**400, 0.1)])
def test_margins_refuse_non_finite_values(u0, t_set):
    """Before: design.margins(nan, 0.1) returned NaN for every margin."""
    _refused(lambda: design.margins(u0, t_set), rimless.GaitError, "NONFINITE_INPUT")
    _refused(lambda: POSTURE.design.margins(u0, t_set), rimless.GaitError, "NONFINITE_INPUT")


def test_posture_qbar_refuses_a_model_that_is_no_string():
    """Before: model=np.ma.masked compared unequal to nothing and ran the full variant."""
    _refused(lambda: POSTURE.hybrid.qbar(0.0, 0.0, model=np.ma.masked), TypeError)


@pytest.mark.parametrize("slopes", ["", {}, set(), [], [[0.009]], ["x"]])
def test_fixed_points_over_slope_refuses_what_is_no_list_of_slopes(slopes):
    """Before: "", {} and set() returned [] (no gait, no error)."""
    _refused(lambda: SIMPLEST.fixed_points_over_slope(slopes, STATE), ALLOWED)


# ---- Hypothesis ----------------------------------------------------------------------------------
HUGE = st.integers(min_value=10**309, max_value=10**400) | st.integers(min_value=-(10**400), max_value=-(10**309))
NONFINITE = st.sampled_from([math.nan, math.inf, -math.inf, np.float32(np.nan), np.float64(-np.inf)])
MASKED = st.builds(lambda values, mask: np.ma.masked_array(values, mask=mask),
                   st.lists(st.floats(-1, 1), min_size=4, max_size=4),
                   st.lists(st.booleans(), min_size=4, max_size=4))
DICTS = st.dictionaries(st.integers(0, 3) | st.text(max_size=2), st.floats(allow_nan=True), max_size=4)
SETS = st.frozensets(st.floats(-1, 1), min_size=4, max_size=4) | st.sets(st.floats(-1, 1), min_size=4, max_size=4)
NOT_A_NUMBER = st.sampled_from(["1.0", b"1", True, None, 1j, np.timedelta64(3, "s"), np.datetime64("2020-01-01"), np.ma.masked])
# A state that must be refused: every one of these has a value no state may hold.
BAD_STATES = st.one_of(
    MASKED, DICTS, SETS, st.text(max_size=4),
    st.lists(st.floats(-1, 1), min_size=0, max_size=3), st.lists(st.floats(-1, 1), min_size=5, max_size=6),
    st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1), NONFINITE | HUGE | NOT_A_NUMBER).map(
        lambda t: t[3:] + t[:3]),
)
BAD_TOLERANCES = st.one_of(NONFINITE, HUGE, NOT_A_NUMBER, st.floats(max_value=0.0), MASKED)
BAD_SCALARS = st.one_of(NONFINITE, HUGE, NOT_A_NUMBER, MASKED, DICTS, SETS)
PROPERTY = settings(max_examples=60, derandomize=True, deadline=None, database=None,
                    suppress_health_check=list(HealthCheck))


@PROPERTY
@given(state=BAD_STATES, method=st.sampled_from(["step_map", "fixed_point", "jacobians", "trajectory", "simulate"]),
       walker=st.sampled_from([SIMPLEST, COMPASS]))
def test_every_bad_state_is_refused_before_simulating(state, method, walker):
    call = getattr(walker, method)
    _refused(lambda: call(state, 1) if method == "simulate" else call(state))


@PROPERTY
@given(guess=BAD_STATES)
def test_every_bad_guess_of_the_posture_walker_is_refused(guess):
    _refused(lambda: POSTURE.hybrid.fixed_point(0.0, 0.0, guess=guess))


@PROPERTY
@given(xtol=BAD_TOLERANCES)
def test_every_bad_tolerance_is_refused(xtol):
    _refused(lambda: COMPASS.period_doubling_slope((math.radians(4.3), math.radians(4.5)), STATE, xtol=xtol))
    _refused(lambda: hybrid.deadbeat_u0(0.9, tol=xtol))


@PROPERTY
@given(value=BAD_SCALARS, where=st.integers(0, 1))
def test_every_bad_scalar_is_refused_by_margins_and_on_constraint(value, where):
    args = [1.0, 0.1]
    args[where] = value
    _refused(lambda: design.margins(*args))
    args = [0.1, 1.0]
    args[where] = value
    _refused(lambda: POSTURE.hybrid.on_constraint(*args))


PHI_BOUNDS = analytic.barrier_bounds(rimless.Params())   # Eq. (12) at the file's alpha
# Within this of a bound, the library's own evaluation of Eq. (12) (another operation order than
# barrier_bounds's) may round either way: the bound's reason or the value read, both named below.
BOUND_ROUNDING = 1e-15


@PROPERTY
@given(value=st.one_of(HUGE, NONFINITE, st.floats(), st.floats(*PHI_BOUNDS, exclude_min=True, exclude_max=True)))
def test_any_number_in_a_params_file_is_read_or_refused_in_one_line(tmp_path_factory, value):
    """phi read from the file: a value beyond a double or not finite is PARAMS_FILE; a finite one
    outside Eq. (12) is refused by that bound's condition; one inside is read as itself."""
    text = params.DEFAULT_PARAMS_FILE.read_text(encoding="utf-8")
    path = tmp_path_factory.mktemp("toml") / "p.toml"
    number = repr(value) if isinstance(value, int) else {"nan": "nan", "inf": "inf", "-inf": "-inf"}.get(
        repr(float(value)), repr(float(value)))
    path.write_text(text.replace("phi = 0.1", f"phi = {number}"), encoding="utf-8")
    low, high = PHI_BOUNDS
    if isinstance(value, int) or not math.isfinite(value):
        expected = {"PARAMS_FILE"}
    elif value < low + BOUND_ROUNDING:
        expected = {"SLOPE_ABOVE_BARRIER_BOUND"} | ({None} if value > low - BOUND_ROUNDING else set())
    elif value > high - BOUND_ROUNDING:
        expected = {"SLOPE_BELOW_HALF_ALPHA"} | ({None} if value < high + BOUND_ROUNDING else set())
    else:
        expected = {None}
    try:
        read = params.load_experiment(path).params.phi
    except rimless.GaitError as error:
        assert error.reason in expected - {None}, (value, error.reason)
        assert "\n" not in str(error) and len(str(error)) < 400
    else:
        assert None in expected and read == float(value), (value, read)
