"""The compass biped that holds its impact posture (issue #20) through rimless.walker: its closed
forms are the rimless wheel's at the equivalent wheel its derivation proves (rimless_wheel_map).

The check is independent of that map: the walker's own zero dynamics (its derivation's Function,
linear and nonlinear), integrated here by SciPy with the variational equation from its impact
posture, gives the gait and Q̄ that the wheel's closed form and the wheel's simulator give at the
mapped parameters."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import rimless
from rimless import _library

WALKER = "compass_posture"


def _zero_dynamics_gait(name: str, u0: float, t_set: float, params) -> tuple[float, float]:
    """(θ̇⁺, Q̄) of the gait of the walker's zero dynamics `name` (zero_dynamics or
    zero_dynamics_linear): the impact at θ = φ + α/2 onto θ = φ - α/2 with θ̇⁺ = cos α θ̇⁻ (the
    derivation's reset), Newton on the step map with the variational equation."""
    f = ca.Function.load(str(_library.casadi_dir(WALKER) / f"{name}.casadi"))
    theta, thd, u = ca.SX.sym("theta"), ca.SX.sym("thd"), ca.SX.sym("u")
    p = [getattr(params, n) for n in ("m", "m_h", "a", "b", "g", "alpha", "phi")]
    acc = f(theta, thd, u, *p)
    rhs = ca.Function("rhs", [theta, thd, u], [acc, ca.jacobian(acc, theta), ca.jacobian(acc, thd)])
    th_minus, th_plus = params.phi + params.alpha / 2, params.phi - params.alpha / 2
    ratio = float(np.cos(params.alpha))

    def flow(torque):
        def g(_t, x):
            a, da, dv = (float(v) for v in rhs(x[0], x[1], torque))
            return [x[1], a, x[3], da * x[2] + dv * x[3]]
        return g

    def reach(_t, x):
        return x[0] - th_minus
    reach.terminal, reach.direction = True, 1.0

    def step(v):
        x = [th_plus, v, 0.0, 1.0]
        if t_set > 0:
            x = solve_ivp(flow(u0), (0, t_set), x, method="DOP853", rtol=1e-13, atol=1e-14).y[:, -1]
        sol = solve_ivp(flow(0.0), (t_set, t_set + 50), x, method="DOP853", rtol=1e-13, atol=1e-14, events=reach)
        th, w, d_th, d_w = sol.y_events[0][0]
        return w, d_w - float(rhs(th, w, 0.0)[0]) * d_th / w

    v = 1.0
    for _ in range(40):
        w, q = step(v)
        v_new = v - (ratio * w - v) / (ratio * q - 1)
        if abs(v_new - v) < 1e-14:
            break
        v = v_new
    return v, step(v)[1]


@pytest.fixture(scope="module")
def walker():
    return rimless.walker(WALKER)


def test_the_walker_offers_the_wheels_closed_forms(walker):
    assert walker.capabilities["reduces_to_rimless_wheel"] and walker.Params().alpha == 0.5
    assert {"qbar", "qbar_nonlinear", "steady_post_impact_velocity", "deadbeat_u0"} <= set(walker.functions)
    assert "theta_star_tset" not in walker.functions     # an absolute angle: the map shifts it


@pytest.mark.parametrize("u0, t_set", [(0.0, 0.0), (2.0, 0.1), (-1.0, 0.2)])
def test_linear_closed_form_is_the_linearised_zero_dynamics(walker, u0, t_set):
    """Eq. (47) at the equivalent wheel against the walker's own linearised zero dynamics."""
    params = walker.Params()
    thd_plus, qbar = _zero_dynamics_gait("zero_dynamics_linear", u0, t_set, params)
    assert walker.functions["qbar"](u0, t_set) == pytest.approx(qbar, rel=1e-9, abs=1e-12)
    assert walker.functions["steady_post_impact_velocity"](u0, t_set) == pytest.approx(thd_plus, rel=1e-9)


@pytest.mark.parametrize("u0, t_set", [(0.0, 0.0), (2.0, 0.1)])
def test_the_wheels_simulator_at_the_map_is_the_nonlinear_zero_dynamics(walker, u0, t_set):
    """The exact nonlinear Q̄: the wheel's simulator at the mapped parameters against the walker's
    own nonlinear zero dynamics; the nonlinear closed form within its documented accuracy."""
    import casadi  # noqa: F401 - the wheel's simulator is CasADi's

    params = walker.Params()
    thd_plus, qbar = _zero_dynamics_gait("zero_dynamics", u0, t_set, params)
    wheel_map = ca.Function.load(str(_library.casadi_dir(WALKER) / "rimless_wheel_map.casadi"))
    M, l, g, alpha, phi, omega, _theta0 = (float(v) for v in ca.vertsplit(
        wheel_map(*(getattr(params, n) for n in ("m", "m_h", "a", "b", "g", "alpha", "phi")))))
    gait = rimless.hybrid.fixed_point(u0, t_set, rimless.Params(M=M, l=l, g=g, alpha=alpha, phi=phi))
    assert gait.qbar == pytest.approx(qbar, rel=1e-9) and gait.thd_plus == pytest.approx(thd_plus, rel=1e-9)
    assert omega == pytest.approx(np.sqrt(g / l), rel=1e-15)
    assert walker.functions["qbar_nonlinear"](u0, t_set) == pytest.approx(qbar, rel=1e-6)


def test_params_of_the_walker_only(walker):
    with pytest.raises(TypeError):
        walker.functions["qbar"](1.0, 0.1, params=rimless.Params())
    with pytest.raises(TypeError):
        walker.functions["qbar"](1.0)
