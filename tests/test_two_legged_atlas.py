"""The two-legged walkers over the slope (issue #19): rimless.atlas.slope_map, its period-two gaits
past the period doubling, and Garcia's small-slope scaling law fitted to the library's gaits."""
from __future__ import annotations

import concurrent.futures
import math

import numpy as np
import pytest

import rimless
from rimless import atlas
from verify import two_legged_scipy as ref

pytestmark = pytest.mark.xdist_group("two_legged_atlas")

# The simulator's gaits are within 5.7e-12 of their 20-digit values (rimless._nstate.TOLERANCE);
# two Newtons from different starts agree to their tolerance, 1e-13 on the residual.
SAME_GAIT = 1e-10


def test_the_map_holds_the_gaits_the_simulator_finds():
    """At Bhounsule's slope the long gait of the map is the simulator's gait from the published
    state; past the doubling the period-two gait is a genuine two-cycle of the step map."""
    hybrid = rimless.walker("simplest_walker").hybrid
    m = atlas.slope_map("simplest_walker", [0.016, 0.009, 0.0155], period_two=True)
    assert m.slopes.tolist() == [0.016, 0.009, 0.0155] and m.reason.tolist() == ["OK"] * 3
    direct = hybrid.fixed_point(ref.BHOUNSULE_STABLE_STATE)
    assert np.max(np.abs(m.state[1] - direct.state)) < SAME_GAIT and abs(m.period[1] - direct.period) < SAME_GAIT
    assert m.stable().tolist() == [False, True, False]
    assert m.period_two_reason.tolist() == ["OK", "BEFORE_PERIOD_DOUBLING", "OK"]
    P = rimless.walker("simplest_walker").Params
    for k in (0, 2):
        first, second = m.period_two_state[k]
        one, t1 = hybrid.step_map(first, P(gamma=m.slopes[k]))
        two, t2 = hybrid.step_map(one, P(gamma=m.slopes[k]))
        assert np.max(np.abs(np.array(one) - second)) < SAME_GAIT and np.max(np.abs(np.array(two) - first)) < SAME_GAIT
        assert abs(t1 - m.period_two_period[k, 0]) < SAME_GAIT and abs(t2 - m.period_two_period[k, 1]) < SAME_GAIT
        assert np.linalg.norm(first - second) > 1e-3          # a two-cycle, not the period-one gait twice
        # Just past the doubling the two-cycle is stable (a supercritical flip).
        assert max(abs(m.period_two_eigenvalues[k])) < 1
    assert np.all(np.isnan(m.period_two_state[1]))


def test_an_executor_gives_the_same_bits_and_the_short_gait_is_unstable():
    slopes = [0.0085, 0.0095]
    here = atlas.slope_map("simplest_walker", slopes, gait="short")
    for pool in (concurrent.futures.ThreadPoolExecutor(2), concurrent.futures.ProcessPoolExecutor(2)):
        with pool:
            there = atlas.slope_map("simplest_walker", slopes, gait="short", executor=pool)
        assert np.array_equal(here.state, there.state) and np.array_equal(here.eigenvalues, there.eigenvalues)
    assert not here.stable().any() and np.all(here.eigenvalues[:, 0].real > 3.9)


def test_compass_gait_eigenvalue_crosses_minus_one_where_the_search_says():
    """The map's eigenvalues over the slope cross -1 between the slopes either side of the
    period-doubling slope the library's search and verify/'s Brent both find (0.0766356315756 rad)."""
    m = atlas.slope_map("compass_gait", [0.0766356315756 - 1e-6, 0.0766356315756 + 1e-6])
    assert m.reason.tolist() == ["OK", "OK"]
    least = m.eigenvalues.real.min(axis=1)
    assert least[0] > -1 > least[1]
    assert m.stable().tolist() == [True, False]


def test_a_lost_branch_names_its_reason():
    """A passive walker has no gait uphill: the long gait, followed down through gamma = 0 (where
    it shrinks to standing, theta* ~ gamma^(1/3)), is lost, and every slope past the first lost one
    says so."""
    m = atlas.slope_map("simplest_walker", [0.0125, -0.01, -0.02])
    assert m.reason[0] == "OK" and m.reason[1] in ("NO_FIXED_POINT", "NO_HEELSTRIKE", "INTEGRATOR_FAILED")
    assert m.reason[2] == "NO_FIXED_POINT"
    assert np.all(np.isnan(m.state[1:])) and not m.stable()[1:].any()


def test_garcias_scaling_law():
    """Garcia et al.'s Appendix: theta* = Theta0 gamma^(1/3) + Theta1 gamma + ... at small slopes.
    Fitted by least squares to the library's gaits at six slopes in [1e-6, 1e-5] (where the next
    term, of order gamma^(5/3), is below 1e-10 and the fit's residual is 1.4e-10): the long gait's
    Theta0 = 0.9709561, Theta1 = -0.18655; the short gait's Theta0 = 0.9439761, Garcia's 0.943976."""
    gammas = np.geomspace(1e-6, 1e-5, 6)
    fits = {}
    for gait in ("long", "short"):
        m = atlas.slope_map("simplest_walker", gammas, gait=gait)
        assert m.reason.tolist() == ["OK"] * 6
        A = np.column_stack([gammas ** (1 / 3), gammas])
        fits[gait], *_ = np.linalg.lstsq(A, m.state[:, 0], rcond=None)
        assert np.max(np.abs(A @ fits[gait] - m.state[:, 0])) < 1e-9
    assert abs(fits["long"][0] - 0.9709561) < 2e-7 and abs(fits["long"][1] + 0.18655) < 5e-4
    assert round(fits["short"][0], 6) == 0.943976 and abs(fits["short"][1] + 0.2647) < 1e-3
    # The leading order in closed form, Theta0 = tanh(tau0/2)^(2/3) with the linearised gait's step
    # time tau0 (verify/two_legged_scipy.small_slope_theta0): measured 3e-10 (long) and 1.5e-8
    # (short) from the fits, whose next term shifts Theta0 by about 1e-8.
    for gait in ("long", "short"):
        assert abs(fits[gait][0] - ref.small_slope_theta0(gait)) < 1e-7, gait


@pytest.mark.parametrize("call, error", [
    (lambda: atlas.slope_map("simplest_walker", [math.nan]), rimless.GaitError),
    (lambda: atlas.slope_map("simplest_walker", [[0.009]]), ValueError),
    (lambda: atlas.slope_map("simplest_walker", []), ValueError),
    (lambda: atlas.slope_map("simplest_walker", "0.009"), TypeError),
    (lambda: atlas.slope_map("rimless_wheel", [0.1]), ValueError),
    (lambda: atlas.slope_map("compass_posture", [0.1]), ValueError),
    (lambda: atlas.slope_map(3, [0.1]), TypeError),
    (lambda: atlas.slope_map("simplest_walker", [0.009], gait="bogus"), ValueError),
    (lambda: atlas.slope_map("simplest_walker", [0.009], gait=1), TypeError),
    (lambda: atlas.slope_map("simplest_walker", [0.009], params=rimless.Params()), TypeError),
    (lambda: atlas.slope_map("simplest_walker", [0.009], period_two="yes"), TypeError),
    (lambda: atlas.slope_map("simplest_walker", [0.009], executor=object()), TypeError),
    (lambda: atlas.seeded_gait("simplest_walker", rimless.walker("simplest_walker").Params(gamma=1e-300)),
     rimless.GaitError),
])
def test_bad_input_is_refused(call, error):
    with pytest.raises(error):
        call()


def test_the_continuation_stays_on_its_branch():
    """Two ways the continuation left its gait, both after the C route became the default: a full
    first step from the simplest walker's long-gait seed (0.009 -> 0.0135) converged to the short
    gait (period 3.08 against the long gait's 3.91, an eigenvalue 4.6 against a complex pair); and
    a requested 3 degrees an ulp from the compass gait's seed at pi/60 made a secant of two slopes
    1e-17 apart, which refused every step beyond. Now each stays on its gait."""
    m = atlas.slope_map("simplest_walker", [0.0135])
    assert m.reason.tolist() == ["OK"] and abs(m.period[0] - 3.905) < 1e-3
    assert abs(m.eigenvalues[0][0].imag) > 0.1          # the long gait's complex pair, not the short one's 4.6
    c = atlas.slope_map("compass_gait", np.radians([3.0, 3.5, 4.0]))
    assert c.reason.tolist() == ["OK"] * 3
    direct = rimless.walker("compass_gait").hybrid.fixed_point(c.state[2], rimless.walker("compass_gait").Params(
        phi=float(np.radians(4.0))))
    assert np.max(np.abs(np.array(direct.state) - c.state[2])) < 1e-10
