"""The semi-passive compass gait (walkers/semi_passive_compass, issue #28): compass_gait's biped with
Asano's ankle torque u = u0 for T_set after each heelstrike.

- u0 = 0 is compass_gait, in both variants;
- the walker's [schedule] makes the two-phase stance that the n-state simulator runs;
- the energy balance over a step: the impact's loss is the torque's work plus gravity's;
- the return map's Jacobian (AD through the switch at T_set and the guard) against central
  differences of the step map;
- the refusals: a heelstrike before T_set, a walker that falls back, a negative T_set;
- the paper's method on 2 DOF: the linear walker's closed-form pre-impact state and state-error
  transition (generated/semi_passive_compass/casadi/linear_{pre_impact,transition}.casadi) against
  the simulator's closed-form flow and central differences of the same model's step map.
"""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

import rimless
from rimless import _library

NAME = "semi_passive_compass"
NOMINAL = {"u0": 1.0, "t_set": 0.1}
# u0 = 0 is compass_gait's model. With no torque phase (T_set = 0) the simulator runs exactly
# compass_gait's CVODES computation (measured: 0 apart; 2.5e-13 in the state and 1.5e-13 in the period
# from compass_gait's generated C route, its default). With T_set = 0.1 s CVODES restarts at the
# (empty) switch: measured 1.25e-12 in the state (thd_sw) and 1.8e-13 in the period from its CVODES
# route, 1.5e-12 and 1.5e-13 from its C route; 2e-12 is that restart's rounding with a margin, not a
# model's difference (a lost term moves a gait at the percent level).
SAME_MODEL = 1e-12
SAME_MODEL_RESTARTED = 2e-12
# Central differences with step H of a step map computed to ~1e-14: truncation ~H^2 |P'''| ~ 1e-11,
# rounding ~1e-14 / H ~ 1e-8; the Jacobians' entries are O(1).
H = 1e-6
FD_TOLERANCE = 1e-7


@pytest.fixture(scope="module")
def walker():
    return rimless.walker(NAME)


@pytest.fixture(scope="module")
def nominal(walker):
    return walker.gait(**NOMINAL)


def _phases(u0: float, t_set: float) -> list:
    return [(t_set, [u0]), (None, [0.0])]


def _function(name: str):
    return ca.Function.load(str(_library.casadi_dir(NAME) / f"{name}.casadi"))


def test_the_walker_declares_asanos_inputs_and_both_variants(walker):
    assert walker.inputs == ("u0", "t_set")
    assert walker.variants == ("nonlinear", "linear")
    assert walker.state == rimless.walker("compass_gait").state
    assert [(p["name"], p["default"]) for p in walker.parameters] == \
        [(p["name"], p["default"]) for p in rimless.walker("compass_gait").parameters]


@pytest.mark.parametrize("model,compass_model,t_set,tolerance", [
    ("nonlinear", "passive", 0.0, SAME_MODEL), ("nonlinear", "passive", 0.1, SAME_MODEL_RESTARTED),
    ("linear", "linear", 0.0, SAME_MODEL), ("linear", "linear", 0.1, SAME_MODEL)])
def test_no_torque_is_the_compass_gait(walker, model, compass_model, t_set, tolerance):
    ours = walker.gait(model=model, u0=0.0, t_set=t_set)
    compass = rimless.walker("compass_gait")
    for theirs in (compass.gait(model=compass_model),
                   compass.hybrid.variant(compass_model).fixed_point(ours.state, route="cvodes")):
        assert np.max(np.abs(np.subtract(ours.state, theirs.state))) <= tolerance
        assert abs(ours.period - theirs.period) <= SAME_MODEL
        assert max(min(abs(e - f) for e in ours.eigenvalues) for f in theirs.eigenvalues) <= 1e-10
    assert ours.inputs == {"u0": 0.0, "t_set": t_set}


def test_the_schedule_is_the_torque_for_t_set_then_none(walker, nominal):
    # The protocol's step is the simulator's step over the two phases the [schedule] makes.
    h = walker.hybrid
    state, period = walker.step_map(nominal.state, **NOMINAL)
    direct, direct_period = h.step_map(nominal.state, phases=_phases(**NOMINAL))
    assert state == direct and period == direct_period
    # The torque matters: the same state with no torque steps elsewhere.
    assert np.max(np.abs(np.subtract(h.step_map(nominal.state, phases=_phases(0.0, 0.1))[0], state))) > 1e-3
    assert nominal.period > NOMINAL["t_set"]


def test_the_impact_loss_is_the_torque_work_plus_gravitys(walker, nominal):
    energy = _function("energy")
    p = [getattr(walker.Params(), n["name"]) for n in walker.parameters]

    def E(x):
        return float(energy(*x, *p))

    def V(x):
        return E([x[0], x[1], 0.0, 0.0])

    (_, torque_phase), (_, free_phase) = walker.hybrid.trajectory(nominal.state, phases=_phases(**NOMINAL), samples=4)
    x0, x_switch, x_minus = nominal.state, torque_phase[:, -1], free_phase[:, -1]
    x_plus = np.asarray(_function("reset")(*x_minus, *p)).ravel()
    assert np.max(np.abs(x_plus - np.asarray(x0))) <= 1e-12        # a gait: the step returns to x0
    loss = (E(x_minus) - V(x_minus)) - (E(x_plus) - V(x_plus))    # T(x-) - T(x+), the impact's loss
    torque_work = NOMINAL["u0"] * (x_switch[0] - x0[0])
    gravity_work = V(x0) - V(x_minus)
    assert torque_work > 0 and loss > 0
    assert abs(loss - (torque_work + gravity_work)) <= 1e-12 * loss
    # Over the stance alone, the torque is the only non-conservative force.
    assert abs((E(x_minus) - E(x0)) - torque_work) <= 1e-12 * max(1.0, abs(E(x0)))


def _central_difference(step, x: np.ndarray) -> np.ndarray:
    J = np.zeros((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = H
        J[:, j] = (np.asarray(step(x + e)) - np.asarray(step(x - e))) / (2 * H)
    return J


@pytest.mark.parametrize("model", ["nonlinear", "linear"])
def test_the_return_map_jacobian_is_the_step_maps_derivative(walker, model):
    h = walker.hybrid.variant(model)
    gait = walker.gait(model=model, **NOMINAL)
    x = np.asarray(gait.state)
    _, jacobian = h.jacobians(x, phases=_phases(**NOMINAL))
    fd = _central_difference(lambda y: h.step_map(y, phases=_phases(**NOMINAL))[0], x)
    assert np.max(np.abs(jacobian - fd)) <= FD_TOLERANCE
    # The gait's eigenvalues, at Newton's impact time rather than the one re-solved from the state
    # (1e-13 apart, times the Jacobian's rate in T, ~100 per s at this gait).
    eig = np.linalg.eigvals(jacobian)
    assert max(min(abs(e - f) for e in eig) for f in gait.eigenvalues) <= 1e-10


def test_a_heelstrike_before_t_set_is_refused(walker, nominal):
    with pytest.raises(rimless.GaitError) as info:
        walker.step_map(nominal.state, u0=1.0, t_set=1.0)     # the step lasts 0.73 s
    assert info.value.reason == "STEP_SETTLING_TIME"


def test_a_stance_leg_that_falls_back_is_refused(walker, nominal):
    # A backward ankle torque stops the stance leg before the slope normal: it falls back.
    with pytest.raises(rimless.GaitError) as info:
        walker.step_map(nominal.state, u0=-40.0, t_set=0.3)
    assert info.value.reason == "NO_HEELSTRIKE"


def test_a_negative_t_set_is_refused(walker, nominal):
    with pytest.raises(ValueError, match="t_set must be >= 0"):
        walker.step_map(nominal.state, u0=1.0, t_set=-0.1)


@pytest.fixture(scope="module")
def linear_gait(walker):
    return walker.gait(model="linear", **NOMINAL)


def test_the_closed_form_pre_impact_state_is_the_linear_step(walker, linear_gait):
    p = [getattr(walker.Params(), n["name"]) for n in walker.parameters]
    tau = linear_gait.period - NOMINAL["t_set"]
    x_minus = np.asarray(_function("linear_pre_impact")(*linear_gait.state, NOMINAL["u0"], NOMINAL["t_set"], tau, *p)).ravel()
    (_, _), (_, free_phase) = walker.hybrid.variant("linear").trajectory(linear_gait.state, phases=_phases(**NOMINAL),
                                                                         samples=2)
    assert np.max(np.abs(x_minus - free_phase[:, -1])) <= 1e-12
    # It is on the guard: theta_st + theta_sw = 2 phi.
    assert abs(x_minus[0] + x_minus[1] - 2 * walker.Params().phi) <= 1e-12


def _free_flow_time(x, u0: float, t_set: float, p: list[float], start: float) -> float:
    """The method's one scalar root: tau with h(x-(tau)) = theta_st + theta_sw - 2 phi = 0 over the
    closed-form pre-impact state, by Newton (dh/dtau = thd_st + thd_sw, the linear flow's velocities)."""
    pre_impact, phi, tau = _function("linear_pre_impact"), p[-1], start
    for _ in range(20):
        xm = np.asarray(pre_impact(*x, u0, t_set, tau, *p)).ravel()
        step = (xm[0] + xm[1] - 2 * phi) / (xm[2] + xm[3])
        tau -= step
        if abs(step) <= 1e-15 * max(1.0, tau):
            return tau
    raise AssertionError(f"Newton on the heelstrike time did not converge from {start}")


# The linear walker's level-ground gait at u0 = 2 N m, T_set = 0.1 s, rounded (found by lowering the
# slope in steps from compass_gait's gait at 3 degrees): Newton's start.
LINEAR_LEVEL_SEED = (-0.0927, 0.0927, 0.4695, 0.4438)


@pytest.mark.parametrize("phi,u0,t_set,guess", [(np.pi / 60, 1.0, 0.1, None), (np.pi / 60, 0.0, 0.0, None),
                                                (0.04, 2.0, 0.15, None), (0.0, 2.0, 0.1, LINEAR_LEVEL_SEED)])
def test_the_closed_form_transition_is_the_linear_step_maps_derivative(walker, phi, u0, t_set, guess):
    params = walker.Params(phi=phi)
    p = [getattr(params, n["name"]) for n in walker.parameters]
    h = walker.hybrid.variant("linear")
    gait = walker.gait(params, model="linear", guess=guess, u0=u0, t_set=t_set)
    x = np.asarray(gait.state)
    tau = _free_flow_time(x, u0, t_set, p, gait.period - t_set)
    assert abs(tau - (gait.period - t_set)) <= 1e-12
    transition = np.asarray(_function("linear_transition")(*x, u0, t_set, tau, *p)).reshape(4, 4)  # row by row
    fd = _central_difference(lambda y: h.step_map(y, params, phases=_phases(u0, t_set))[0], x)
    assert np.max(np.abs(transition - fd)) <= FD_TOLERANCE
    # And the simulator's AD of the same closed-form flow. Measured 5e-15 apart at the same tau; but
    # the simulator re-solves tau by CasADi's Newton, which stops once a step is below its abstolStep
    # (1e-12) without taking it (tau up to 1e-12 off: measured 9.9e-13 at u0 = 0), and the transition
    # moves by 115 per second of tau here: 1.2e-10, so 5e-10.
    _, ad = h.jacobians(x, params, phases=_phases(u0, t_set))
    assert np.max(np.abs(transition - ad)) <= 5e-10
    eig = np.linalg.eigvals(transition)
    assert max(min(abs(e - f) for e in eig) for f in gait.eigenvalues) <= 1e-10


@pytest.mark.parametrize("schedule,message", [
    ({"inputs": [], "phase": [{"flow_inputs": {"u": 0.0}}]}, "names its inputs"),
    ({"inputs": ["u0", "t_set"], "phase": [{"duration": "t_set", "flow_inputs": {"u": "u0"}},
                                           {"duration": "t_set", "flow_inputs": {"u": 0.0}}]}, "the last none"),
    ({"inputs": ["u0", "t_set"], "phase": [{"flow_inputs": {"u": "u0"}}, {"flow_inputs": {"u": 0.0}}]},
     "every phase but the last lasts"),
    ({"inputs": ["u0", "t_set"], "phase": [{"duration": "t_hold", "flow_inputs": {"u": "u0"}},
                                           {"flow_inputs": {"u": 0.0}}]}, "lasts an input's time"),
    ({"inputs": ["u0", "t_set"], "phase": [{"duration": "t_set", "flow_inputs": {"u": "u1"}},
                                           {"flow_inputs": {"u": 0.0}}]}, "names no input"),
    ({"inputs": ["u0", "t_set"], "phase": [{"duration": "t_set", "flow_inputs": {"tau_hip": "u0"}},
                                           {"flow_inputs": {"u": 0.0}}]}, "must give the flow's inputs"),
])
def test_a_bad_schedule_is_refused_by_its_condition(walker, schedule, message):
    from rimless._routes import NStateRoute
    with pytest.raises(ValueError, match=message):
        NStateRoute(walker.hybrid, [], schedule)


def test_the_schedule_of_the_table_is_read(walker):
    from rimless._routes import NStateRoute
    table = {"inputs": ["u0", "t_set"], "phase": [{"duration": "t_set", "flow_inputs": {"u": "u0"}},
                                                  {"flow_inputs": {"u": 0.0}}]}
    route = NStateRoute(walker.hybrid, [], table)
    assert route.inputs == ("u0", "t_set")
    assert route._phases({"u0": 1.5, "t_set": 0.2}) == [(0.2, [1.5]), (None, [0.0])]


@pytest.mark.parametrize("model", ["nonlinear", "linear"])
def test_gaits_names_the_period_one_gait_of_each_variant(walker, model):
    (gait,) = walker.gaits(model=model, **NOMINAL)
    assert gait.name == "period_one" and gait.model == model and dict(gait.inputs) == NOMINAL
    assert gait.stable


def test_a_perturbed_walk_returns_to_the_gait_at_its_multipliers_rate(walker, linear_gait):
    # The protocol's simulate over the two-phase stance, on the linear walker (its closed-form flow: a
    # fraction of a second for the walk). |lambda|max = 0.433 at the paper's control: after 12 steps an
    # error shrinks by about 0.433^12 = 4.4e-5 (times the eigenvectors' conditioning); 1e-3 leaves
    # room for that, not for divergence.
    start = np.add(linear_gait.state, [0.0, 0.0, 0.02, -0.02])   # the velocities: theta_st + theta_sw stays 2 phi
    states = walker.simulate(start, 12, model="linear", **NOMINAL)
    error0 = np.max(np.abs(np.subtract(start, linear_gait.state)))
    error = np.max(np.abs(np.subtract(states[-1], linear_gait.state)))
    rho = max(abs(e) for e in linear_gait.eigenvalues)
    assert 1e-3 * rho ** 12 * error0 <= error <= 1e-3 * error0     # and no faster than the multipliers allow
