"""The two-legged walkers' generated C route (issue #19; codegen/two_legged_route.py,
rimless._two_legged_route): the gait and the return map's eigenvalues from the C library against
the 20-digit recomputation of Bhounsule's table, CVODES (rimless._nstate, route="cvodes") and the
hand-typed SciPy model (verify/two_legged_scipy.py); its statuses; a C program that calls it."""
from __future__ import annotations

import ctypes
import math
import subprocess

import numpy as np
import pytest

import rimless
from rimless import _library, _two_legged_route
from verify import two_legged_scipy as ref

# Ten digits of every number, as issue #19 asks of the route. CVODES at 3e-15 is itself within
# 5.7e-12 of the 20-digit eigenvalues, and the route (DOP853 at 32 fixed steps) within 1e-12 of
# them: 1e-10 leaves a factor 10 over the two errors together.
AGREE = 1e-10
GAITS = [("long", ref.BHOUNSULE_STABLE_STATE), ("short", ref.BHOUNSULE_UNSTABLE_STATE)]


def _closest(eigenvalues, target: complex) -> complex:
    return min(eigenvalues, key=lambda e: abs(e - target))


def _eigenvalue_distance(found, reference) -> float:
    """The largest distance from a reference eigenvalue to the closest found one, both ways."""
    return max(max(abs(_closest(found, complex(e)) - complex(e)) for e in reference),
               max(abs(_closest(reference, e) - e) for e in found))


@pytest.mark.parametrize("name", rimless.walkers())
def test_every_walker_that_declares_the_route_ships_it(name):
    """A walker whose table declares the generated route has it under its C prefix, with its header
    installed; one that does not, has none."""
    w = rimless.walker(name)
    assert _two_legged_route.available(name) == bool(w.capabilities.get("generated_route"))
    if w.capabilities.get("generated_route"):
        route = _library.manifest(name)["generated_route"]
        assert route["fixed_point"] == f"{w.c_prefix}_fixed_point" and route["header"] == f"{w.c_prefix}_route.h"
        assert (rimless.include_dir() / route["header"]).is_file()


@pytest.mark.parametrize("gait, start", GAITS)
def test_simplest_walker_against_the_20_digit_gaits_and_cvodes(gait, start):
    """Bhounsule's gaits at gamma = 0.009: the C route's state, period and eigenvalues within
    1e-10 of the 20-digit values (verify/two_legged_scipy.HIGH_PRECISION) and of CVODES."""
    hybrid = rimless.walker("simplest_walker").hybrid
    found = hybrid.fixed_point(start)                      # the default: the C route
    cvodes = hybrid.fixed_point(start, route="cvodes")
    exact = ref.HIGH_PRECISION[gait]
    exact_state = np.array([float(v) for v in exact["state"]])
    assert np.max(np.abs(np.array(found.state) - exact_state)) <= AGREE
    assert abs(found.period - float(exact["period"])) <= AGREE
    exact_eigs = [complex(e) for e in exact["eigenvalues"]]
    assert max(abs(_closest(found.eigenvalues, e) - e) for e in exact_eigs) <= AGREE
    assert np.max(np.abs(np.array(found.state) - cvodes.state)) <= AGREE
    assert abs(found.period - cvodes.period) <= AGREE
    assert _eigenvalue_distance(found.eigenvalues, cvodes.eigenvalues) <= AGREE
    assert sorted(abs(e) for e in found.eigenvalues)[:2] < [1e-12, 1e-12]   # the reset's null directions
    assert found.stable == (gait == "long")


def test_compass_gait_against_cvodes_and_the_hand_typed_model():
    """Goswami's walker at 3 degrees: the C route within 1e-10 of CVODES and of verify/'s SciPy
    model (DOP853, rtol 1e-13, with the variational equations), every eigenvalue."""
    hybrid = rimless.walker("compass_gait").hybrid
    found = hybrid.fixed_point(ref.COMPASS_DEFAULT_GUESS)
    cvodes = hybrid.fixed_point(ref.COMPASS_DEFAULT_GUESS, route="cvodes")
    scipy = ref.compass_fixed_point()
    for other_state, other_period in ((cvodes.state, cvodes.period), (scipy.state, scipy.period)):
        assert np.max(np.abs(np.array(found.state) - np.array(other_state))) <= AGREE
        assert abs(found.period - other_period) <= AGREE
    assert _eigenvalue_distance(found.eigenvalues, cvodes.eigenvalues) <= AGREE
    for e in scipy.eigenvalues[:3]:
        assert abs(_closest(found.eigenvalues, complex(e)) - complex(e)) <= AGREE
    assert found.stable


def test_the_route_over_the_slope_follows_cvodes():
    """Continuation over the compass gait's slope up to near period doubling: each gait within
    1e-10 of CVODES's (the route's fixed steps resolve the whole stable branch)."""
    hybrid = rimless.walker("compass_gait").hybrid
    P = rimless.walker("compass_gait").Params
    slopes = np.radians([3.0, 4.0, 4.38])
    for found, slope in zip(hybrid.fixed_points_over_slope(slopes, ref.COMPASS_DEFAULT_GUESS), slopes):
        cvodes = hybrid.fixed_point(found.state, P(phi=slope), route="cvodes")
        assert np.max(np.abs(np.array(found.state) - cvodes.state)) <= AGREE
        assert _eigenvalue_distance(found.eigenvalues, cvodes.eigenvalues) <= AGREE


def test_route_statuses_are_gait_errors_with_the_library_reasons():
    p = [rimless.walker("compass_gait").Params().phi]
    params = [getattr(rimless.walker("compass_gait").Params(), n) for n in _library.manifest("compass_gait")["parameters"]]
    with pytest.raises(rimless.GaitError) as err:      # past rimless's own input check, straight to C
        _two_legged_route.fixed_point("compass_gait", [math.nan, 0.3, 1.0, 0.4], params)
    assert err.value.reason == "NONFINITE_INPUT"
    with pytest.raises(rimless.GaitError) as err:
        _two_legged_route.fixed_point("compass_gait", ref.COMPASS_DEFAULT_GUESS, [*params[:-1], math.inf])
    assert err.value.reason == "NONFINITE_INPUT"
    for i in range(5):   # m, m_h, a, b, g: positive by the walker's table, checked in C as well
        with pytest.raises(rimless.GaitError) as err:  # past rimless's own Params check, straight to C
            _two_legged_route.fixed_point("compass_gait", ref.COMPASS_DEFAULT_GUESS,
                                          [-1.0 if j == i else v for j, v in enumerate(params)])
        assert err.value.reason == "PARAMETER_SIGN", i
    with pytest.raises(rimless.GaitError) as err:      # thrown backwards: it falls before any heelstrike
        rimless.walker("compass_gait").hybrid.fixed_point((0.0, 0.0, -3.0, 0.0))
    assert err.value.reason == "FALLS_BACKWARD"      # the generated step map's fall test, on CVODES too
    with pytest.raises(ValueError, match="takes 4 state values and 6 parameters"):
        _two_legged_route.fixed_point("compass_gait", ref.COMPASS_DEFAULT_GUESS, p)
    with pytest.raises(ValueError, match="no generated route"):
        _two_legged_route.fixed_point("rimless_wheel", (0.1, 0.1), [1.0])
    with pytest.raises(ValueError, match="route must be"):
        rimless.walker("compass_gait").hybrid.fixed_point(ref.COMPASS_DEFAULT_GUESS, route="scipy")
    lib = ctypes.CDLL(str(rimless.library_path()))
    lib.rimless_compass_fixed_point.restype = ctypes.c_int
    null_status = lib.rimless_compass_fixed_point(None, None, None, None, None)
    codes = {s["name"]: s["code"] for s in _library.manifest("compass_gait")["generated_route"]["statuses"]}
    assert null_status == codes["NULL_POINTER"]


# Starts off the long gait in the swing leg's rate (measured: Newton from -0.4 finds no gait of
# the first heelstrike, from +0.2 the short gait, from the others the long one).
SWING_RATE_OFFSETS = (-0.4, -0.1, 0.05, 0.2, 2.0)


def test_the_route_never_returns_a_later_heelstrike():
    """Guesses near the simplest walker's gait but with the swing leg's rate off: each is either a
    gait of the first heelstrike (CVODES's step from it returns to it, in the same period) or a
    refusal that names why (NO_FIXED_POINT; FALLS_FORWARD where the start falls before any
    heelstrike: the 2.0 rad/s one), never a step past it; both outcomes occur among the starts, so
    neither branch passes untested. (Where the C route's Newton fails, CVODES's decides, #27: the
    four near starts all find a first-heelstrike gait.)"""
    hybrid = rimless.walker("simplest_walker").hybrid
    outcomes = []
    for offset in SWING_RATE_OFFSETS:
        start = np.array(ref.BHOUNSULE_STABLE_STATE) + [0.0, 0.0, 0.0, offset]
        try:
            found = hybrid.fixed_point(tuple(start))
        except rimless.GaitError as err:
            assert err.reason in ("NO_FIXED_POINT", "FALLS_FORWARD"), (offset, err.reason)
            outcomes.append("refused")
            continue
        after, period = hybrid.step_map(found.state)           # CVODES's step from the route's gait
        assert np.max(np.abs(np.array(after) - found.state)) < 1e-10 and abs(period - found.period) < 1e-10, offset
        outcomes.append("gait")
    assert set(outcomes) == {"gait", "refused"}, outcomes


DRIVER = r"""
#include <stdio.h>
#include "rimless_compass_route.h"
#include "rimless_simplest_route.h"

int main(void) {
  const double guess[RIMLESS_COMPASS_N_STATE] = {-0.22, 0.32, 1.09, 0.38};
  const double p[RIMLESS_COMPASS_N_PARAMETERS] = {5.0, 10.0, 0.5, 0.5, 9.81, 0.05235987755982988};
  const double simplest_guess[RIMLESS_SIMPLEST_N_STATE] = {0.2003, -0.1998, 0.4006, -0.0158};
  const double gamma[RIMLESS_SIMPLEST_N_PARAMETERS] = {0.009};
  double state[RIMLESS_COMPASS_N_STATE], period, jacobian[RIMLESS_COMPASS_N_STATE * RIMLESS_COMPASS_N_STATE];
  int k, status = rimless_compass_fixed_point(guess, p, state, &period, jacobian);
  printf("status %d\n", status);
  for (k = 0; k < RIMLESS_COMPASS_N_STATE; ++k) printf("%.17g\n", state[k]);
  printf("%.17g\n", period);
  for (k = 0; k < RIMLESS_COMPASS_N_STATE * RIMLESS_COMPASS_N_STATE; ++k) printf("%.17g\n", jacobian[k]);
  printf("null %d\n", rimless_compass_fixed_point(guess, p, NULL, &period, jacobian) == RIMLESS_COMPASS_ERR_NULL_POINTER);
  printf("simplest %d\n", rimless_simplest_fixed_point(simplest_guess, gamma, state, &period, jacobian));
  return 0;
}
"""


def test_a_c_program_gets_the_gait_and_jacobian(tmp_path):
    """A C program (strict flags) against the installed headers and library: the compass gait's
    state, period and row-major Jacobian, the same numbers Python gets; NULL_POINTER by name."""
    source = tmp_path / "route_driver.c"
    source.write_text(DRIVER)
    libdir = rimless.library_path().parent
    exe = tmp_path / "route_driver"
    subprocess.run(["gcc", "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-I", str(rimless.include_dir()),
                    "-o", str(exe), str(source), f"-L{libdir}", f"-l:{rimless.library_path().name}",
                    f"-Wl,-rpath,{libdir}", "-lm"], check=True)
    lines = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split("\n")
    assert lines[0] == "status 0" and lines[22] == "null 1" and lines[23] == "simplest 0"
    values = np.array([float(v) for v in lines[1:22]])
    params = [getattr(rimless.walker("compass_gait").Params(), n) for n in _library.manifest("compass_gait")["parameters"]]
    state, period, jacobian = _two_legged_route.fixed_point("compass_gait", ref.COMPASS_DEFAULT_GUESS, params)
    assert np.array_equal(values[:4], state) and values[4] == period
    assert np.array_equal(values[5:].reshape(4, 4), jacobian)


def test_simplest_walker_over_the_slope_follows_the_hand_typed_model():
    """The long gait continued over gamma from 0.009 down to 0.004 and up to 0.015 by the C route:
    each within 1e-10 of verify/'s SciPy model started from it, so that the fixed steps resolve the
    branch, not only gamma = 0.009. (CVODES's Newton, at abstol 1e-13, finds no gait at 0.012.)"""
    hybrid = rimless.walker("simplest_walker").hybrid
    P = rimless.walker("simplest_walker").Params
    for branch in ([0.009, 0.006, 0.004], [0.009, 0.012, 0.015]):
        start = ref.BHOUNSULE_STABLE_STATE
        for slope in branch:
            found = hybrid.fixed_point(start, P(gamma=slope))
            scipy = ref.fixed_point(ref.SimplestWalker(slope), found.state)
            assert np.max(np.abs(np.array(found.state) - scipy.state)) <= AGREE, slope
            assert abs(found.period - scipy.period) <= AGREE, slope
            assert _eigenvalue_distance(found.eigenvalues, [complex(e) for e in scipy.eigenvalues]) <= AGREE, slope
            start = found.state


def test_the_integration_check_trips_where_the_steps_are_too_few():
    """The criterion behind STEP_TOO_LONG, on the route's own Functions (codegen's): at the
    compass gait, |G_2N - G_N| is far below ROUTE_TOLERANCE at the walker's declared steps and
    far above it at 4 steps, where the C route would refuse the gait."""
    import casadi as ca

    from codegen import two_legged_route

    gait = rimless.walker("compass_gait").hybrid.fixed_point(ref.COMPASS_DEFAULT_GUESS)
    params = [getattr(rimless.walker("compass_gait").Params(), n) for n in _library.manifest("compass_gait")["parameters"]]
    folder = _library.casadi_dir("compass_gait")
    dynamics = {n: ca.Function.load(str(folder / f"{n}.casadi")) for n in ("flow", "guard", "heelstrike_condition", "reset")}
    route = _library.manifest("compass_gait")["generated_route"]
    z = [*gait.state, gait.period]

    def check(steps: int) -> float:
        _, residual, residual_check = two_legged_route.route_functions(dynamics, 4, len(params), steps,
                                                                       route["search_horizon"], "check")
        return float(np.max(np.abs(np.array(residual_check(z, params)) - np.array(residual(z, params)[0]))))

    assert check(route["steps"]) < 1e-3 * route["route_tolerance"]
    assert check(4) > 10 * route["route_tolerance"]
