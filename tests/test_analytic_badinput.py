"""Property test: over the whole input space the API never crashes and never returns a finite
number for an invalid gait; every finite answer comes with status OK."""
from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import rimless
from rimless import analytic

anything = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                     st.floats(min_value=-10, max_value=10), st.sampled_from([0.0, -0.0, 1e-300, 1e300]))
NAMES_2 = ["eta", "theta_star_tset", "steady_velocity", "F", "qbar", "qbar_gradient", "linear_period"]
NAMES_1 = ["F_coefficients", "F_min", "G", "dG_dtset", "deadbeat_u0"]


def _check_every_function(params, u0, t_set) -> int:
    """Every analytic function at (u0, t_set): a finite answer, or GaitError (and NaN from the
    batch form). Returns how many answered."""
    answered = 0
    for name in NAMES_2 + NAMES_1:
        args = (u0, t_set) if name in NAMES_2 else (t_set,)
        try:
            value = analytic._call(name, args, params, vector=True)
        except rimless.GaitError as err:
            assert err.reason != "OK"
            batch = analytic._call(name, tuple(np.array([a]) for a in args), params, vector=True)
            assert all(math.isnan(b[0]) for b in batch)
            continue
        assert all(math.isfinite(v) for v in value), (name, args, value)
        if name in ("qbar", "steady_velocity", "linear_period"):
            assert analytic.check(u0, t_set, params) == "OK"
        answered += 1
    return answered


@settings(max_examples=200, deadline=None, derandomize=True)
@given(M=anything, l=anything, g=anything, alpha=anything, phi=anything)
def test_hostile_parameters_are_refused_by_name(M, l, g, alpha, phi):
    """Any parameters: a valid walker, or GaitError naming the violated condition."""
    try:
        rimless.Params(M=M, l=l, g=g, alpha=alpha, phi=phi)
    except rimless.GaitError as err:
        assert err.reason in rimless.errors.reasons() and str(err)


# Hostile inputs on valid walkers: almost no draw of `anything` above is a valid walker (none of
# 400 was), so the functions are reached through walkers that are valid by construction
# (rimless.params.walker_at_slope_fraction, conftest's sampler), with the hostile values in u0
# and T_set: every example calls every function.
WALKERS = st.builds(lambda legs, slope, M, l, g: rimless.params.walker_at_slope_fraction(
    2 * math.pi / legs, slope, M=M, l=l, g=g),
    st.integers(5, 16), st.floats(0.1, 0.9), st.floats(0.1, 10), st.floats(0.1, 10), st.floats(0.5, 20))


@settings(max_examples=300, deadline=None, derandomize=True)
@given(params=WALKERS, u0=anything, t_set=anything)
def test_never_crashes_never_silent(params, u0, t_set):
    _check_every_function(params, u0, t_set)


def test_finite_inputs_on_the_papers_walker_are_answered():
    """The property's functions answer at the paper's point (all but the deadbeat torque at
    T_set = 0.1 s, which has no gait: NO_REVERSAL_TORQUE_PHASE), so the property checks answers too."""
    assert _check_every_function(rimless.Params(), 1.0, 0.1) == len(NAMES_2 + NAMES_1) - 1
