"""The compass biped that holds its impact posture, `full` variant (issue #20): the four-state
hybrid simulation (rimless.walker("compass_posture").hybrid, rimless/_posture.py) against the zero
dynamics, and what the reduction does not see.

Independent routes: the zero dynamics' gait and exact Q̄ come from the rimless wheel's own
simulator (rimless.hybrid, a one-state CVODES route with its own Newton) at the equivalent wheel
of the proved map; the full walker's come from the n-state simulator over the derived four-state
closed loop, Q̄ as the pre-impact Jacobian along the constraint. The hip torque on the constraint
is compared with the zero dynamics' (derived by the null space of the hip's column, not by
computed torque); the ground reaction with finite differences of the masses' momentum along the
simulated step; the hip impulse with the trailing leg's momenta typed here from the geometry.
"""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

import rimless
from rimless import _library
from rimless.errors import GaitError

WALKER = "compass_posture"
NAMES = ("m", "m_h", "a", "b", "g", "alpha", "phi")
# The acceptance of issue #20: the full simulation's Q̄ is the zero dynamics' to 1e-9 (measured:
# about 1.3e-12 at the points below).
QBAR_TOLERANCE = 1e-9
# The nonlinear closed form's documented accuracy against the exact nonlinear walker (README).
CLOSED_FORM_TOLERANCE = 3e-9
POINTS = [(0.0, 0.0), (2.0, 0.1), (-1.0, 0.2), (1.0, 0.05)]


@pytest.fixture(scope="module")
def walker():
    return rimless.walker(WALKER)


def _wheel(params):
    wheel_map = ca.Function.load(str(_library.casadi_dir(WALKER) / "rimless_wheel_map.casadi"))
    M, l, g, alpha, phi, _omega, _theta0 = (float(v) for v in ca.vertsplit(
        wheel_map(*(getattr(params, n) for n in NAMES))))
    return rimless.Params(M=M, l=l, g=g, alpha=alpha, phi=phi)


@pytest.mark.parametrize("u0, t_set", POINTS)
def test_full_qbar_is_the_zero_dynamics(walker, u0, t_set):
    """Under the ideal constraint the four-state walk has the zero dynamics' gait and Q̄ (to 1e-9),
    the closed form's within its accuracy, and λ = cos α Q̄ is the largest eigenvalue."""
    params = walker.Params()
    gait = walker.hybrid.fixed_point(u0, t_set)
    zero = rimless.hybrid.fixed_point(u0, t_set, _wheel(params))
    assert abs(gait.qbar - zero.qbar) <= QBAR_TOLERANCE
    assert abs(gait.state[2] - zero.thd_plus) <= 1e-9 and abs(gait.thd_minus - zero.thd_minus) <= 1e-9
    assert abs(gait.period - zero.period) <= 1e-9
    assert gait.state[0] == pytest.approx(params.phi - params.alpha / 2, abs=1e-12)
    assert abs(gait.state[2] + gait.state[3]) <= 1e-12 and abs(gait.state[0] + gait.state[1] - 2 * params.phi) <= 1e-12
    assert abs(walker.functions["qbar_nonlinear"](u0, t_set) - gait.qbar) <= CLOSED_FORM_TOLERANCE
    assert abs(gait.eigenvalues[0] - np.cos(params.alpha) * gait.qbar) <= 1e-9


def test_qbar_does_not_depend_on_the_gains(walker):
    """The constraint manifold is invariant: the gains change the constraint's eigenvalue, not Q̄."""
    a = walker.hybrid.fixed_point(2.0, 0.1, gains=(100.0, 20.0))
    b = walker.hybrid.fixed_point(2.0, 0.1, gains=(400.0, 10.0))
    assert abs(a.qbar - b.qbar) <= 1e-10 and abs(a.period - b.period) <= 1e-10
    assert abs(abs(a.eigenvalues[1]) - abs(b.eigenvalues[1])) > 1e-3


@pytest.mark.parametrize("u0, t_set", [(0.0, 0.0), (2.0, 0.1)])
def test_constraint_directions_are_contracting(walker, u0, t_set):
    """The four eigenvalues: λ = cos α Q̄, the decay of y over a step, y(T)/y(0) = e^{-ωT}(1 + ωT)
    (y'' = -ω² y - 2ω y', y'(0) = 0: the hip impulse resets y'), and two zeros (y' and the posture)."""
    omega = 10.0
    gait = walker.hybrid.fixed_point(u0, t_set, gains=(omega**2, 2 * omega))
    e = gait.eigenvalues
    decay = np.exp(-omega * gait.period) * (1 + omega * gait.period)
    assert abs(e[1] - decay) <= 1e-9
    assert abs(e[2]) <= 1e-12 and abs(e[3]) <= 1e-12
    assert all(abs(v) <= 1 for v in e[1:]) and gait.stable


def test_passive_impact_with_pd_tends_to_the_constraint(walker):
    """A passive hip at impact, the constraint re-established by the output-following law: the
    eigenvalues are not the reduction's, and tend to them as the gains grow (measured at u0 = 2,
    T_set = 0.1: |Δλ| = 4.4e-4, 1.2e-4, 3.3e-5 at ω = 80, 160, 320 rad/s)."""
    u0, t_set = 2.0, 0.1
    ideal = walker.hybrid.fixed_point(u0, t_set).eigenvalues[0]
    omegas = (80.0, 160.0, 320.0)
    eig = walker.hybrid.eigenvalues_over_gains([(w * w, 2 * w) for w in omegas], u0, t_set)
    gaps = [abs(e[0] - ideal) for e in eig]
    assert gaps[0] > 1e-4                      # the reduction is not exact here
    assert gaps[0] > gaps[1] > gaps[2] and gaps[2] < 5e-5
    assert all(max(abs(v) for v in e) < 1 for e in eig)


def test_step_map_and_simulate(walker):
    """From the constraint the step stays on it; a walk converges to the gait at the rate λ."""
    h = walker.hybrid
    gait = h.fixed_point()
    start = h.on_constraint(gait.state[0], gait.state[2] + 0.01)
    after, _ = h.step_map(start)
    assert abs(after[2] + after[3]) <= 1e-12
    assert after[2] - gait.state[2] == pytest.approx(gait.eigenvalues[0].real * 0.01, rel=2e-2)
    walk = h.simulate(start, 3)
    assert walk[0][0] == pytest.approx(after, abs=1e-13)
    assert abs(walk[-1][0][2] - gait.state[2]) < abs(walk[0][0][2] - gait.state[2])


def test_profile_on_the_constraint(walker):
    """Hip torque = the zero dynamics' (an independent derivation); impulse = trailing leg's momentum
    change typed here; the swing foot on the slope; ground reaction = d(momentum)/dt + weight."""
    params = walker.Params()
    p = [getattr(params, n) for n in NAMES]
    u0, t_set = 2.0, 0.1
    prof = walker.hybrid.profile(u0, t_set, samples=400)
    hip = ca.Function.load(str(_library.casadi_dir(WALKER) / "hip_torque.casadi"))
    reference = [float(hip(x[0], x[2], u, *p)) for x, u in zip(prof.state.T, prof.ankle_torque)]
    assert np.max(np.abs(prof.hip_torque - reference)) <= 1e-9 * np.max(np.abs(reference))
    assert abs(prof.min_swing_height) <= 1e-12 and np.max(np.abs(prof.swing_height)) <= 1e-12
    assert prof.min_normal_force > 0 and 0 < prof.required_friction < 1
    # The impulse: trailing leg's angular momentum about the hip, before and after (clockwise +).
    m, a, b, phi = params.m, params.a, params.b, params.phi
    length = a + b
    x = prof.state[:, -1]
    after = walker.hybrid.step_map(walker.hybrid.fixed_point(u0, t_set).state, u0, t_set)[0]

    def e(t):
        return np.array([np.sin(t), np.cos(t)])

    def de(t):
        return np.array([np.cos(t), -np.sin(t)])

    # Before: the old stance leg's mass at a from its foot; after: the same leg (the new swing leg),
    # its mass b below the hip. Positions relative to the hip, absolute velocities (the hip moves,
    # but v_hip x p integrates to 0 over the instant); the joint force acts at the hip.
    r_pre, v_pre = (a - length) * e(x[0]), a * de(x[0]) * x[2]
    r_post, v_post = -b * e(after[1]), length * de(after[0]) * after[2] - b * de(after[1]) * after[3]
    cw = lambda r, v: r[1] * v[0] - r[0] * v[1]
    assert r_pre == pytest.approx(r_post, abs=1e-12)       # the leg does not move over the instant
    typed = m * (cw(r_post, v_post) - cw(r_pre, v_pre))
    assert prof.hip_impulse == pytest.approx(typed, rel=1e-10)
    # Ground reaction: total linear momentum by finite differences over the free phase's samples.
    t, xs = prof.time, prof.state
    masses = (m, params.m_h, m)

    def momentum(x):
        hip_v = length * de(x[0]) * x[2]
        return m * a * de(x[0]) * x[2] + params.m_h * hip_v + m * (hip_v - b * de(x[1]) * x[3])

    free = slice(401, 802)                      # the second phase (u = 0): samples 401 .. 801
    tt, pp = t[free], np.array([momentum(c) for c in xs[:, free].T])
    dp = np.gradient(pp, tt, axis=0, edge_order=2)
    weight = sum(masses) * params.g * np.array([0.0, 1.0])
    force = dp + weight
    ft = force @ np.array([np.cos(phi), -np.sin(phi)])
    fn = force @ np.array([np.sin(phi), np.cos(phi)])
    inner = slice(2, -2)
    assert np.max(np.abs(ft[inner] - prof.tangential_force[free][inner])) <= 1e-4 * np.max(np.abs(fn))
    assert np.max(np.abs(fn[inner] - prof.normal_force[free][inner])) <= 1e-4 * np.max(np.abs(fn))


def test_passive_impact_breaks_the_constraint(walker):
    """After a passive-hip impact the swing foot leaves the slope's surface (below it: a
    penetration the scuff assumption hides), and the gait needs more hip torque."""
    ideal = walker.hybrid.profile(2.0, 0.1)
    passive = walker.hybrid.profile(2.0, 0.1, gains=(400.0, 40.0), impact="passive")
    assert passive.min_swing_height < -1e-5 and passive.hip_impulse == 0.0
    assert passive.peak_hip_torque > ideal.peak_hip_torque


def test_bad_inputs(walker):
    h = walker.hybrid
    with pytest.raises(GaitError) as info:
        h.fixed_point(1.0, 5.0)                 # the impact comes before T_set ends
    assert info.value.reason == "STEP_SETTLING_TIME"
    with pytest.raises(ValueError):
        h.fixed_point(gains=(0.0, 20.0))
    with pytest.raises(ValueError):
        h.fixed_point(impact="elastic")
    with pytest.raises(ValueError):
        h.fixed_point(1.0, -0.1)
    with pytest.raises(TypeError):
        h.fixed_point("1.0", 0.1)
    with pytest.raises(TypeError):
        h.fixed_point(params=rimless.Params())
    with pytest.raises(GaitError) as info:
        h.fixed_point(float("inf"), 0.1)
    assert info.value.reason == "NONFINITE_INPUT"


def _load(name: str) -> ca.Function:
    return ca.Function.load(str(_library.casadi_dir(WALKER) / f"{name}.casadi"))


def test_closed_loop_is_the_output_law_and_the_hand_typed_flow(walker):
    """At seeded random states off the constraint: y'' = -Kp y - Kd y' in the derived closed loop,
    which equals the hand-typed SciPy flow (verify/compass_posture_scipy.py) and the open-loop
    full flow driven by the derived hip torque; on the constraint that torque is the zero dynamics'."""
    from verify import compass_posture_scipy as ref

    flow, torque, open_loop = _load("closed_loop_flow"), _load("closed_loop_hip_torque"), _load("full_flow")
    hip = _load("hip_torque")
    rng = np.random.default_rng(2026)
    for _ in range(20):
        params = walker.Params(m=rng.uniform(0.5, 10), m_h=rng.uniform(0.5, 20), a=rng.uniform(0.1, 1),
                               b=rng.uniform(0.1, 1), alpha=rng.uniform(0.1, 1.2), phi=rng.uniform(-0.2, 0.2))
        p = [getattr(params, n) for n in NAMES]
        x = [rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-2, 2), rng.uniform(-2, 2)]
        u, kp, kd = rng.uniform(-5, 5), rng.uniform(1, 500), rng.uniform(1, 50)
        f = np.asarray(flow(*x, u, kp, kd, *p), dtype=float).ravel()
        y, yd = x[0] + x[1] - 2 * params.phi, x[2] + x[3]
        scale = max(1.0, abs(kp * y), abs(kd * yd))
        assert abs(f[2] + f[3] + kp * y + kd * yd) <= 1e-12 * scale
        typed = ref.Biped(**{n: getattr(params, n) for n in NAMES}, Kp=kp, Kd=kd)
        assert np.max(np.abs(f - typed.flow(np.array(x), u))) <= 1e-11 * max(1.0, np.max(np.abs(f)))
        tau = float(torque(*x, u, kp, kd, *p))
        assert np.max(np.abs(f - np.asarray(open_loop(*x, u, tau, *p), dtype=float).ravel())) <= 1e-11 * scale
        on = walker.hybrid.on_constraint(x[0], x[2], params)
        assert float(torque(*on, u, kp, kd, *p)) == pytest.approx(float(hip(x[0], x[2], u, *p)), rel=1e-11, abs=1e-11)


def test_ground_reaction_at_rest_is_the_weight(walker):
    """Standing still (no velocity, no acceleration), the ground carries the weight: (F_t, F_n) = M g (-sin phi, cos phi)."""
    params = walker.Params()
    p = [getattr(params, n) for n in NAMES]
    ft, fn = (float(v) for v in ca.vertsplit(_load("ground_reaction")(0.3, -0.2, 0.0, 0.0, 0.0, 0.0, *p)))
    weight = (2 * params.m + params.m_h) * params.g
    assert ft == pytest.approx(-weight * np.sin(params.phi), rel=1e-13)
    assert fn == pytest.approx(weight * np.cos(params.phi), rel=1e-13)


@pytest.mark.parametrize("u0, t_set", [(2.0, 0.1)])
def test_against_the_hand_typed_model(walker, u0, t_set):
    """The gait, period, Q̄ and eigenvalues of the hand-typed SciPy model (no derivation read), to 1e-9."""
    from verify import compass_posture_scipy as ref

    full = walker.hybrid.fixed_point(u0, t_set)
    typed = ref.fixed_point(u0, t_set)
    assert np.max(np.abs(np.array(full.state) - typed.state)) <= 1e-9
    assert abs(full.period - typed.period) <= 1e-9 and abs(full.qbar - typed.qbar) <= 1e-9
    assert abs(full.thd_minus - typed.thd_minus) <= 1e-9
    for r in typed.eigenvalues:
        assert min(abs(e - r) for e in full.eigenvalues) <= 1e-9


def test_the_schedule_is_generic():
    """The n-state simulator's phase schedule on another walker: the passive compass gait split into
    a phase of fixed duration and the rest is the same gait (state, period, eigenvalues), and a
    heelstrike inside the fixed phase is STEP_SETTLING_TIME."""
    compass = rimless.walker("compass_gait").hybrid
    guess = (-0.22, 0.32, 1.09, 0.38)          # verify/two_legged_scipy.py COMPASS_DEFAULT_GUESS
    whole = compass.fixed_point(guess)
    split = compass.fixed_point(guess, phases=[(0.3, []), (None, [])])
    assert np.max(np.abs(np.array(whole.state) - split.state)) <= 1e-10
    assert abs(whole.period - split.period) <= 1e-10
    assert max(abs(a - b) for a, b in zip(whole.eigenvalues, split.eigenvalues)) <= 1e-9
    with pytest.raises(GaitError) as info:
        compass.step_map(whole.state, phases=[(whole.period + 0.1, []), (None, [])])
    assert info.value.reason == "STEP_SETTLING_TIME"


# ---- the "done when": analytic, qbar for every variant, and design, on the walker -------

@pytest.mark.parametrize("u0, t_set", [(2.0, 0.1), (-1.0, 0.2)])
def test_every_variant_qbar_from_the_walker(u0, t_set):
    """w.hybrid.qbar for the three variants: the linear zero dynamics simulated (the wheel's
    route at the equivalent wheel) against w.analytic's closed form (47); the full walk against
    the nonlinear zero dynamics, to 1e-9 as the issue asks."""
    w = rimless.walker("compass_posture")
    linear, nonlinear, full = (w.hybrid.qbar(u0, t_set, model=m) for m in ("linear", "nonlinear", "full"))
    assert abs(linear - w.analytic.qbar(u0, t_set)) < 1e-10
    assert abs(full - nonlinear) <= 1e-9
    assert abs(full - linear) > 1e-6        # the linearisation is a different walker
    with pytest.warns(DeprecationWarning):
        assert w.hybrid.floquet_qbar(u0, t_set, model="nonlinear") == nonlinear
    with pytest.raises(ValueError, match="model must be one of"):
        w.hybrid.qbar(u0, t_set, model="zero")


def test_a_deadbeat_design_of_the_walker_is_deadbeat_in_the_full_walk():
    """w.design is the wheel's design at the equivalent wheel; its deadbeat torque, held for its
    settling time, makes the four-state walk's Q̄ vanish too."""
    w = rimless.walker("compass_posture")
    d = w.design.optimize(goal="deadbeat", model="nonlinear", u0_bounds=(-10, 10), t_set_bounds=(0, 1.5))
    assert d.status == "OK" and abs(d.qbar) <= 1e-10 and -10 <= d.u0 <= 10 and 0 < d.t_set <= 1.5
    assert abs(w.hybrid.qbar(d.u0, d.t_set)) <= 1e-9
    assert w.design.margins(d.u0, d.t_set, model="nonlinear")["forward_velocity"] > 0
    assert w.analytic.qbar.__name__ == "qbar" and not hasattr(w.analytic, "theta_star_tset")


def test_the_walkers_atlas_is_the_wheels_at_its_equivalent_wheel():
    """A multiplier map of the walker: each point the walker's own Q̄ (its hybrid's, nonlinear)."""
    w = rimless.walker("compass_posture")
    a = w.atlas.multiplier_map([-1.0, 2.0], [0.1, 0.2])
    for i, u0 in enumerate([-1.0, 2.0]):
        for j, t_set in enumerate([0.1, 0.2]):
            assert a.value[i, j] == pytest.approx(w.hybrid.qbar(u0, t_set, model="nonlinear"), abs=1e-9)


# Issue #27: the full walk's Newton accepts by the one rule (a residual small against the gait's
# own scale), where the absolute 1e-13 on rad/s refused real gaits. |lambda| = |cos(alpha) Q̄| of
# the closed form to 1e-8 (the closed form's own error there is 1.3e-8 in Q̄, times cos(alpha)), and
# to 1e-9 of the zero dynamics' exact Q̄ (rimless.hybrid at the equivalent wheel).
LAMBDA_TOLERANCE = 1e-8


def _full_against_the_closed_form(walker, params, u0, t_set) -> None:
    g = walker.gait(params, model="full", u0=u0, t_set=t_set)
    closed = walker.functions["qbar_nonlinear"](u0, t_set, params)
    exact = walker.hybrid.qbar(u0, t_set, params, model="nonlinear")
    lam = abs(g.eigenvalues[0])
    assert abs(lam - abs(np.cos(params.alpha) * closed)) <= LAMBDA_TOLERANCE, (params, u0, t_set, lam, closed)
    assert abs(lam - abs(np.cos(params.alpha) * exact)) <= 1e-9, (params, u0, t_set, lam, exact)


def test_the_full_walk_finds_the_gait_the_absolute_tolerance_refused(walker):
    """phi = 0.1, alpha = pi/4, u0 = -2, T_set = 0.15: the gait, with the closed form's multiplier."""
    _full_against_the_closed_form(walker, walker.Params(phi=0.1, alpha=np.pi / 4), -2.0, 0.15)


def test_the_full_walk_over_the_closed_forms_region(walker):
    """Random points where the closed form has a gait (it raises GaitError elsewhere): the full walk
    has it too, |lambda| = |cos(alpha) Q̄|."""
    rng = np.random.default_rng(27)
    checked = 0
    while checked < 3:
        params = walker.Params(alpha=float(rng.uniform(0.3, 0.9)), phi=float(rng.uniform(0.02, 0.12)))
        u0, t_set = float(rng.uniform(-2.0, 2.0)), float(rng.uniform(0.02, 0.2))
        try:
            walker.functions["qbar_nonlinear"](u0, t_set, params)
        except GaitError:
            continue
        _full_against_the_closed_form(walker, params, u0, t_set)
        checked += 1
