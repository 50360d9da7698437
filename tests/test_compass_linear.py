"""The linearised compass gait (issue #19 item 4, Asano's reference [5]): its closed-form stance
flow (walkers/compass_gait/derivation/linear.py, serialised as linear_flow_closed_form) against
SymPy's own matrix exponential, mpmath's and CVODES on the same linear ODE; its gait's return-map
Jacobian (AD through the closed form, the impact time implicit) against finite differences of its
own step map; and its eigenvalues against the nonlinear walker's over the slope, converging as the
slope -> 0."""
from __future__ import annotations

import itertools

import casadi as ca
import mpmath
import numpy as np
import pytest
import sympy as sp

import rimless
from rimless import _library

WALKER = "compass_gait"
# Goswami's gait at 3 degrees, the walker's [[gaits]] seed: Newton's start for both models.
SEED = (-0.22, 0.32, 1.09, 0.38)
# The comparison's slopes [rad] (issue #19: the report's Figs. 5 and 6 redrawn for this walker).
SLOPES = tuple(np.linspace(0.01, 0.07, 8))
# Slopes towards 0, each a factor 10 apart, where the linear model's gait must approach the
# nonlinear one's: the gait's angles shrink as phi^(1/3) (Garcia's law, measured here too), so
# the linearisation's neglected terms, of relative order theta^2, as phi^(2/3).
SMALL_SLOPES = (1e-3, 1e-4, 1e-5, 1e-6)


def _matched_gap(first, second) -> float:
    """The largest distance between two sets of eigenvalues, matched to each other at best."""
    return min(max(abs(a - b) for a, b in zip(first, perm)) for perm in itertools.permutations(second))


# ---- the derivation ------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def linear():
    from walkers.compass_gait.derivation import linear
    return linear


@pytest.mark.pipeline   # the second tier: reruns the SymPy linearisation
def test_linearisation_point_and_structure(linear):
    """The upright stance at rest is an equilibrium (no constant input), A = [[0, I], [K, 0]] and
    det K < 0 for every positive parameter (one cosh/sinh, one cos/sin pair)."""
    assert linear.affine_term() == sp.zeros(4, 1)
    assert linear.stiffness().shape == (2, 2)
    assert linear.stiffness_determinant_sign() == -1
    mu_p, mu_m = linear.eigenvalues()
    values = {s: v for s, v in zip(sp.ordered(mu_p.free_symbols), (0.5, 0.5, 9.81, 5.0, 10.0))}
    assert float(mu_p.subs(values)) > 0 > float(mu_m.subs(values))


@pytest.mark.pipeline   # the second tier: reruns the SymPy linearisation
def test_closed_form_is_sympys_matrix_exponential(linear):
    """e^{At} by Sylvester's formula equals SymPy's own Matrix.exp of A t at rational parameters
    (Goswami's walker) and a rational time, to 60 digits."""
    from walkers.compass_gait.derivation.symbols import a, b, g, m, m_h
    at = {m: sp.Integer(5), m_h: sp.Integer(10), a: sp.Rational(1, 2), b: sp.Rational(1, 2), g: sp.Rational(981, 100)}
    time = sp.Rational(7, 10)
    A = linear.system_matrix().subs(at)
    ours = linear.transition(time).subs({k: v.subs(at) for k, v in linear.intermediates().items()})
    theirs = (A * time).exp()
    gap = max(abs(sp.N(ours[i, j] - theirs[i, j], 80)) for i in range(4) for j in range(4))
    assert gap < 1e-60


@pytest.mark.pipeline   # the second tier: reruns the SymPy linearisation
def test_closed_form_against_mpmath_expm(linear):
    """At seeded random parameters and times (up to two steps), the closed form agrees with
    mpmath's expm of A t at 40 digits to 1e-30 (relative to the matrix's size)."""
    mpmath.mp.dps = 40
    rng = np.random.default_rng(19)
    params = sorted(linear.system_matrix().free_symbols, key=str)       # a, b, g, m, m_h
    for _ in range(4):
        at = {s: sp.Rational(int(rng.integers(2, 40)), 10) for s in params}
        time = sp.Rational(int(rng.integers(1, 150)), 100)
        A = linear.system_matrix().subs(at)
        ours = linear.transition(time).subs({k: v.subs(at) for k, v in linear.intermediates().items()})
        ref = mpmath.expm(mpmath.matrix([[sp.N(A[i, j] * time, 45) for j in range(4)] for i in range(4)]))
        ours_mp = mpmath.matrix([[sp.N(ours[i, j], 45) for j in range(4)] for i in range(4)])
        assert mpmath.mnorm(ours_mp - ref, 1) <= 1e-30 * mpmath.mnorm(ref, 1)


# ---- the generated Functions ---------------------------------------------------------------------
def _load(name: str) -> ca.Function:
    return ca.Function.load(str(_library.casadi_dir(WALKER) / f"{name}.casadi"))


def test_generated_closed_form_against_cvodes():
    """The serialised linear_flow_closed_form (x0, t) against CVODES on the serialised linear_flow,
    the same linear ODE: within 1e-12 at seeded random states and times up to one and a half steps
    of Goswami's walker. CVODES runs Adams at 3e-15: measured against mpmath's expm at 40 digits its
    error is 4.1e-13 here (BDF at 1e-14, the simulator's other setting, misses by 4.4e-11), the
    closed form's 1.4e-14 (the states reach ~30: cosh(omega_1 t) ~ 22)."""
    closed, flow = _load("linear_flow_closed_form"), _load("linear_flow")
    params = [5.0, 10.0, 0.5, 0.5, 9.81, np.pi / 60]
    x, tt = ca.SX.sym("x", 4), ca.SX.sym("t")
    f = flow(*ca.vertsplit(x), *params)
    cvodes = ca.integrator("linear", "cvodes", {"x": x, "p": tt, "ode": tt * f}, 0.0, 1.0,
                           {"abstol": 3e-15, "reltol": 3e-15, "max_num_steps": 1000000,
                            "linear_multistep_method": "adams"})
    rng = np.random.default_rng(4)
    worst = 0.0
    for _ in range(12):
        x0 = rng.uniform(-1, 1, 4) * [0.3, 0.3, 1.5, 1.5]
        time = float(rng.uniform(0.05, 1.1))
        ours = np.asarray(closed(*x0, time, *params), dtype=float).ravel()
        theirs = np.asarray(cvodes(x0=x0, p=time)["xf"], dtype=float).ravel()
        worst = max(worst, float(np.max(np.abs(ours - theirs))))
    assert worst < 1e-12, worst


def test_linear_variant_is_listed():
    w = rimless.walker(WALKER)
    assert w.variants == ("passive", "linear")
    assert w.hybrid.variant("passive") is w.hybrid
    with pytest.raises(ValueError, match="no variant"):
        w.hybrid.variant("full")
    assert w.hybrid.variant("linear").model == "linear" and w.hybrid.model is None


def test_generated_c_route_against_the_closed_form_in_casadi(over_slope):
    """The linear variant's generated C route (rimless_compass_linear_fixed_point: the closed form
    in place of DOP853) against the same Newton and saltation Jacobian by CasADi over the closed
    form, at the eight slopes: state and period to 1e-11, eigenvalues to 1e-10 (measured 9.7e-13,
    8.8e-13 and 1.1e-11: both Newtons stop at a residual of 1e-13)."""
    h = rimless.walker(WALKER).hybrid.variant("linear")
    _, linear = over_slope
    for slope, gait in zip(SLOPES, linear):
        p = rimless.walker(WALKER).Params(phi=float(slope))
        other = h.fixed_point(gait.state, p, route="cvodes")
        assert np.max(np.abs(np.subtract(other.state, gait.state))) < 1e-11
        assert abs(other.period - gait.period) < 1e-11
        assert _matched_gap(other.eigenvalues, gait.eigenvalues) < 1e-10


# ---- the gait and its multipliers ----------------------------------------------------------------
def test_multipliers_against_finite_differences_of_the_step_map():
    """At the linear model's gait (3 degrees), the return map's Jacobian by AD through the closed
    form (the saltation term included) against central differences of its own step map (each a
    first-heelstrike search and the impact-time Newton): to 1e-7 (step 1e-6: truncation ~1e-12
    times the third derivative, rounding ~1e-16/1e-6 times the Newton's 1e-13 residual; measured
    1.3e-9 in the matrix, 5.0e-9 in the eigenvalues), and its eigenvalues so too."""
    h = rimless.walker(WALKER).hybrid.variant("linear")
    gait = h.fixed_point(SEED)
    step, _ = h.step_map(gait.state)
    # A fixed point of its step map: the step map re-finds the impact time by its own Newton (to
    # 1e-15 in the guard) from a sampled search, so it agrees to rounding over the step (measured 4e-12).
    assert np.max(np.abs(np.subtract(step, gait.state))) < 1e-10
    _, jac = h.jacobians(gait.state)
    delta = 1e-6
    fd = np.empty((4, 4))
    for j in range(4):
        up, down = np.array(gait.state), np.array(gait.state)
        up[j] += delta
        down[j] -= delta
        fd[:, j] = (np.subtract(h.step_map(up)[0], h.step_map(down)[0])) / (2 * delta)
    assert np.max(np.abs(fd - jac)) < 1e-7, np.max(np.abs(fd - jac))
    assert _matched_gap(np.linalg.eigvals(fd), gait.eigenvalues) < 1e-7
    # jacobians() re-finds the impact time as step_map does (measured 1e-11 from fixed_point's).
    assert _matched_gap(np.linalg.eigvals(jac), gait.eigenvalues) < 1e-10


@pytest.fixture(scope="module")
def over_slope():
    """Both models' gaits at SLOPES, each followed by continuation from the last."""
    w = rimless.walker(WALKER)
    nonlinear, linear = [], []
    start_n = start_l = SEED
    for slope in SLOPES:
        p = w.Params(phi=float(slope))
        nonlinear.append(w.hybrid.fixed_point(start_n, p))
        linear.append(w.hybrid.fixed_point(start_l, p, model="linear"))
        start_n, start_l = nonlinear[-1].state, linear[-1].state
    return nonlinear, linear


def test_linear_against_nonlinear_over_the_slope(over_slope):
    """Over 0.01 to 0.07 rad the two models' gaits differ, and measurably: the linear model's state
    within 0.13 of the nonlinear one's (measured 0.021 at 0.01 rad to 0.103 at 0.07, the stance
    velocity's gap growing with the slope), its eigenvalues within 0.4 and more than 1e-3 apart
    (measured 0.145 to 0.374, 0.246 at 0.01 rad), both stable over the range and the reset's null
    direction 0 in both."""
    nonlinear, linear = over_slope
    for n, lin in zip(nonlinear, linear):
        assert np.max(np.abs(np.subtract(n.state, lin.state))) < 0.13
        gap = _matched_gap(n.eigenvalues, lin.eigenvalues)
        assert 1e-3 < gap < 0.4, gap
        assert n.stable and lin.stable
        assert min(abs(e) for e in lin.eigenvalues) < 1e-12


def test_linear_and_nonlinear_converge_as_the_slope_vanishes():
    """Towards phi -> 0 (SMALL_SLOPES, a factor 10 apart) the eigenvalue gap shrinks each decade
    and as phi^(2/3) (the exponent per decade within 0.6 to 0.8; measured 0.76, 0.68, 0.67), from
    1.0e-2 at 1e-3 to under 1e-4 at 1e-6 (measured 1.8e-3 at 1e-4, 3.7e-4 at 1e-5, 8.0e-5 at 1e-6)."""
    w = rimless.walker(WALKER)
    gaps, start_n, start_l = [], SEED, SEED
    # From the 3-degree seed down to 0.01 by continuation, then the small slopes.
    path = (*np.linspace(0.05, 0.01, 5)[:-1], *np.geomspace(1e-2, 1e-6, 17))
    found = {}
    for slope in path:
        p = w.Params(phi=float(slope))
        n = w.hybrid.fixed_point(start_n, p)
        lin = w.hybrid.fixed_point(start_l, p, model="linear")
        start_n, start_l = n.state, lin.state
        found[float(slope)] = (n, lin)
    for slope in SMALL_SLOPES:
        n, lin = min(found.items(), key=lambda kv: abs(kv[0] - slope))[1]
        gaps.append(_matched_gap(n.eigenvalues, lin.eigenvalues))
    assert all(later < earlier for earlier, later in itertools.pairwise(gaps)), gaps
    exponents = np.diff(np.log10(gaps)) / np.diff(np.log10(SMALL_SLOPES))
    assert np.all((exponents > 0.6) & (exponents < 0.8)), exponents
    assert gaps[-1] < 1e-4, gaps


def test_the_linear_routes_refuse_what_they_cannot_walk():
    """Both routes of the linear variant refuse a stance leg falling backwards: the CVODES route
    names the fall (FALLS_BACKWARD, the step map's fall test), the C fixed-point route, which has no
    fall test, reaches no heelstrike (NO_HEELSTRIKE); the default (route "c", then CVODES where C
    refuses) names the fall. A NaN parameter is NONFINITE_INPUT in C."""
    from rimless import _two_legged_route

    w = rimless.walker(WALKER)
    h = w.hybrid.variant("linear")
    for route, reason in (("c", "NO_HEELSTRIKE"), ("cvodes", "FALLS_BACKWARD")):
        with pytest.raises(rimless.GaitError) as caught:
            h.fixed_point((0.0, 0.0, -1.0, 0.0), route=route)
        assert caught.value.reason == reason, route
    with pytest.raises(rimless.GaitError) as caught:
        h.fixed_point((0.0, 0.0, -1.0, 0.0))
    assert caught.value.reason == "FALLS_BACKWARD"
    params = [5.0, 10.0, 0.5, 0.5, float("nan"), 0.05]
    with pytest.raises(rimless.GaitError) as caught:
        _two_legged_route.fixed_point(WALKER, SEED, params, "linear")
    assert caught.value.reason == "NONFINITE_INPUT"
