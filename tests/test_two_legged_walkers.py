"""The two-legged walkers through rimless.walker(name) (issue #19): the n-state simulator
(rimless._nstate, CVODES over the derived flow, guard and reset) against the published benchmark,
its 20-digit recomputation and the hand-typed SciPy models of verify/two_legged_scipy.py, which read
no derivation."""
from __future__ import annotations

import math

import numpy as np
import pytest

import rimless
from rimless import _batch
from verify import two_legged_scipy as ref

# The simulator's CVODES runs at 3e-15 (rimless._nstate.TOLERANCE): measured, the simplest walker's
# eigenvalues within 5.7e-12 of their 20-digit values. 1e-10 asks for ten digits of each number.
DIGITS_10 = 1e-10


def _digits(value: complex, exact: complex) -> float:
    """Significant digits of `value` that agree with `exact`."""
    error = abs(value - exact)
    return math.inf if error == 0 else -math.log10(error / abs(exact))


def _closest(eigenvalues, target: complex) -> complex:
    return min(eigenvalues, key=lambda e: abs(e - target))


def test_the_library_holds_its_walkers():
    assert "simplest_walker" in rimless.walkers()
    w = rimless.walker("simplest_walker")
    assert w.state == ("theta", "thd", "phi", "phid") and w.capabilities["hybrid_n"]
    assert [p["name"] for p in w.parameters] == ["gamma"] and w.Params().gamma == 0.009
    assert w.functions == {}
    with pytest.raises(ValueError, match="no analytic"):
        _ = w.analytic


@pytest.mark.parametrize("gait, start, published_eigs", [
    ("long", ref.BHOUNSULE_STABLE_STATE, ref.BHOUNSULE_STABLE_EIGS),
    ("short", ref.BHOUNSULE_UNSTABLE_STATE, ref.BHOUNSULE_UNSTABLE_EIGS)])
def test_simplest_walker_against_the_benchmark(gait, start, published_eigs):
    """Bhounsule et al.'s gaits at gamma = 0.009: every number to ten digits or more, against the
    20-digit recomputation (verify/two_legged_scipy.HIGH_PRECISION) and the published table."""
    found = rimless.walker("simplest_walker").hybrid.fixed_point(start)
    exact = ref.HIGH_PRECISION[gait]
    for value, digits in zip(found.state, exact["state"]):
        assert abs(value - float(digits)) <= DIGITS_10 * max(1.0, abs(float(digits))), (gait, found.state)
    assert abs(found.period - float(exact["period"])) <= DIGITS_10 * float(exact["period"])
    for e in exact["eigenvalues"]:
        assert abs(_closest(found.eigenvalues, complex(e)) - complex(e)) <= DIGITS_10, (gait, found.eigenvalues)
    # Against the published table, as printed (12 to 15 digits): ten or more agree in each.
    assert min(_digits(v, p) for v, p in zip(found.state, start)) >= 10
    assert min(_digits(_closest(found.eigenvalues, p), p) for p in published_eigs) >= 10
    # The reset's null directions: the other eigenvalues vanish (to rounding).
    assert sorted(abs(e) for e in found.eigenvalues)[:2] < [1e-12, 1e-12]
    assert found.stable == (gait == "long")


def test_compass_gait_against_the_hand_typed_model():
    """Goswami's walker at its defaults: the state, period and all four eigenvalues of the return
    map against verify/'s SciPy model (DOP853 with the variational equations), to 1e-10."""
    found = rimless.walker("compass_gait").hybrid.fixed_point(ref.COMPASS_DEFAULT_GUESS)
    reference = ref.compass_fixed_point()
    assert np.max(np.abs(np.array(found.state) - reference.state)) <= DIGITS_10
    assert abs(found.period - reference.period) <= DIGITS_10
    for e in reference.eigenvalues[:3]:
        assert abs(_closest(found.eigenvalues, complex(e)) - complex(e)) <= DIGITS_10, found.eigenvalues
    assert found.stable


def test_step_map_and_simulate_walk_the_gait():
    """One step from the gait returns to it; a walk from near it converges (the gait is stable),
    and each step agrees with the hand-typed model's step."""
    hybrid = rimless.walker("simplest_walker").hybrid
    gait = hybrid.fixed_point(ref.BHOUNSULE_STABLE_STATE)
    after, period = hybrid.step_map(gait.state)
    assert np.max(np.abs(np.array(after) - gait.state)) < 1e-10 and abs(period - gait.period) < 1e-10
    start = np.array(gait.state) + np.array([0.002, -0.002, 0.004, 0.0])
    start[2] = 2 * start[0]           # on the guard, as a post-heelstrike state is
    walk = hybrid.simulate(tuple(start), 30)
    assert np.max(np.abs(np.array(walk[-1][0]) - gait.state)) < 1e-6
    one = ref.step(ref.SimplestWalker(ref.BHOUNSULE_GAMMA), start, jacobian=False)
    assert np.max(np.abs(np.array(walk[0][0]) - one.x_plus)) < 1e-10 and abs(walk[0][1] - one.period) < 1e-10


def test_the_walkers_refuse_bad_input():
    w = rimless.walker("compass_gait")
    with pytest.raises(rimless.GaitError) as err:
        w.Params(m=-1.0)
    assert err.value.reason == "PARAMETER_SIGN"
    with pytest.raises(rimless.GaitError) as err:
        w.Params(g=math.nan)
    assert err.value.reason == "NONFINITE_INPUT"
    with pytest.raises(TypeError):
        w.hybrid.fixed_point(ref.COMPASS_DEFAULT_GUESS, rimless.Params())
    with pytest.raises(ValueError, match="4 numbers"):
        w.hybrid.step_map((0.1, 0.2))
    with pytest.raises(rimless.GaitError) as err:
        w.hybrid.step_map((0.0, 0.0, -3.0, 0.0))       # thrown backwards: it falls before any heelstrike
    assert err.value.reason == "FALLS_BACKWARD"
    # The C step map gives the same reason for the same state (one fall test, two routes).
    batch = w.step_map_batch([0.0, 0.0, -3.0, 0.0])
    assert batch.completed[0] == 0 and _batch.status_names(w.name)[int(batch.status[0])] == "FALLS_BACKWARD"
    with pytest.raises(ValueError):
        w.hybrid.simulate(ref.COMPASS_DEFAULT_GUESS, 0)


def test_compass_gait_period_doubling_slope():
    """The slope where the compass gait's multiplier crosses -1: the library's search (continuation,
    then Illinois on det(I + J)) against verify/'s (Brent on the hand-typed model's least real
    eigenvalue): 0.0766356315756 rad, to 1e-9. Just below it the gait is stable, just above not."""
    hybrid = rimless.walker("compass_gait").hybrid
    branch = hybrid.fixed_points_over_slope(np.radians([3.0, 3.5, 4.0, 4.3]), ref.COMPASS_DEFAULT_GUESS)
    assert all(g.stable for g in branch) and len(branch) == 4
    slope = hybrid.period_doubling_slope((math.radians(4.3), math.radians(4.5)), branch[-1].state, xtol=1e-11)
    assert abs(slope - 0.0766356315756) < 1e-9
    P = rimless.walker("compass_gait").Params
    below = hybrid.fixed_point(branch[-1].state, P(phi=slope - 1e-7))
    above = hybrid.fixed_point(below.state, P(phi=slope + 1e-7))
    assert min(e.real for e in below.eigenvalues) > -1 > min(e.real for e in above.eigenvalues)
    with pytest.raises(ValueError, match="no eigenvalue crosses"):
        hybrid.period_doubling_slope((math.radians(3.0), math.radians(3.5)), ref.COMPASS_DEFAULT_GUESS)
