"""The two-legged walkers' SymPy derivations (walkers/simplest_walker, walkers/compass_gait):
the simplest walker against Garcia's printed equations, energy conservation along each flow, and
each walker's passive gait found by simulating the derived hybrid model with SciPy.

The gaits are checked against published numbers, not against another model of this project:
Bhounsule et al. (2014)'s 12-digit post-heelstrike state of the simplest walker's stable gait at
gamma = 0.009, and a reference fixed point of the compass gait at Goswami's parameters.
"""
from __future__ import annotations

import importlib

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

# The second tier (make check-generated): these rerun the two-legged SymPy derivations.
pytestmark = pytest.mark.pipeline

WALKERS = ("simplest_walker", "compass_gait")

# Integration tolerances: the tightest DOP853 honours in double precision (an atol of 1e-14 on
# states of order 0.1-1), so a step map is accurate to about 1e-12 and the Newton fixed points to
# better than the 1e-9 and 1e-8 compared below.
INTEGRATOR = {"method": "DOP853", "rtol": 1e-13, "atol": 1e-14}
# A located event whose guard is farther than this from 0 is where the heelstrike condition
# switched on, not a heelstrike (see `step`).
GUARD_TOLERANCE = 1e-9
# Central differences of the step map: the step balances truncation (h^2) and the map's ~1e-12
# error (1e-12/h), so the Jacobian is good to ~1e-6, ample for Newton's quadratic convergence.
FD_STEP = 1e-6

# Bhounsule et al., "Numerical accuracy of two benchmark models of walking" (2014): the stable
# gait at gamma = 0.009, post-heelstrike (theta, thd, phi, phid).
BHOUNSULE_STABLE = (0.200310900544287, -0.199832473004977, 0.400621801088574, -0.015822999948318)
# The compass gait's passive gait at the defaults (Goswami's m = 5, m_h = 10, a = b = 0.5, g = 9.81,
# phi = 3 deg), post-impact (theta_st, theta_sw, thd_st, thd_sw) in Drake's convention, period 0.734346391158716 s.
COMPASS_REFERENCE = (-0.2186688029389906, 0.3233885580586504, 1.0923835898836036, 0.3773739489071992)
COMPASS_PERIOD = 0.734346391158716


def outputs(walker: str):
    return importlib.import_module(f"walkers.{walker}.derivation.outputs")


def result(walker: str, name: str):
    return next(r.exact for r in outputs(walker).results() if r.name == name)


def state_symbols(walker: str) -> tuple[sp.Symbol, ...]:
    return importlib.import_module(f"walkers.{walker}.derivation.symbols").STATE


def test_simplest_walker_matches_garcia_symbolically():
    """The limit m/M -> 0 of the derived flow and reset is Garcia's printed form, identically
    (the reset on the guard phi = 2 theta, where the printed one holds)."""
    from walkers.simplest_walker.derivation import paper
    from walkers.simplest_walker.derivation.symbols import phi, theta

    flow = result("simplest_walker", "flow")
    assert (flow - paper.PRINTED["flow"]).applyfunc(sp.simplify) == sp.zeros(4, 1)
    reset = result("simplest_walker", "reset").subs(phi, 2 * theta)
    assert (reset - paper.PRINTED["reset"]).applyfunc(sp.simplify) == sp.zeros(4, 1)
    assert {c.result.name: c.status for c in outputs("simplest_walker").comparisons()} == {
        "flow": "proved", "reset": "proved"}
    # No formula erratum; the one erratum is Garcia's Table 1's (walkers/simplest_walker/derivation/errata.py).
    assert [(e["kind"], e["result"]) for e in outputs("simplest_walker").errata()] == [
        ("table value", "long gait Theta1")]


@pytest.mark.parametrize("walker", WALKERS)
def test_energy_is_conserved_by_the_flow(walker):
    """dE/dt = grad E . f vanishes identically: the derived flow is conservative, as a passive
    walker's stance must be."""
    x = sp.Matrix(state_symbols(walker))
    energy, flow = result(walker, "energy"), result(walker, "flow")
    rate = (sp.Matrix([energy]).jacobian(x) * flow)[0]
    assert vanishes(rate)


def vanishes(expr: sp.Expr) -> bool:
    """expr == 0 identically: its numerator, with every sine and cosine expanded down to those of
    single symbols, reduces to 0 modulo sin^2 + cos^2 = 1 (a proof, and seconds where simplify
    takes minutes on the compass gait's rate)."""
    numerator = sp.expand(sp.expand_trig(sp.numer(sp.together(expr))))
    angles = sorted({f.args[0] for f in numerator.atoms(sp.sin, sp.cos)}, key=str)
    assert all(isinstance(angle, sp.Symbol) for angle in angles), angles
    sines = sp.symbols(f"s0:{len(angles)}")
    cosines = sp.symbols(f"c0:{len(angles)}")
    polynomial = numerator.subs({f(angle): v for angle, si, ci in zip(angles, sines, cosines)
                                 for f, v in ((sp.sin, si), (sp.cos, ci))})
    if not angles:
        return sp.expand(polynomial) == 0
    identities = [si**2 + ci**2 - 1 for si, ci in zip(sines, cosines)]
    _, remainder = sp.reduced(polynomial, identities, *sines, *cosines)
    return remainder == 0


@pytest.mark.parametrize("walker", WALKERS)
def test_guard_is_the_heelstrike_factor_of_the_foot_height(walker):
    """The swing foot's height above the slope, from the kinematics, is 2 l sin(h/2) times a factor
    that vanishes with the legs together (the scuff): the guard is its heelstrike factor."""
    model = importlib.import_module(f"walkers.{walker}.derivation.model")
    h = result(walker, "guard")
    if walker == "compass_gait":
        from walkers.compass_gait.derivation.symbols import l, theta_st, theta_sw
        factored = 2 * l * sp.sin(h / 2) * sp.sin((theta_sw - theta_st) / 2)
    else:
        from walkers.simplest_walker.derivation.symbols import phi
        factored = 2 * sp.sin(h / 2) * sp.sin(phi / 2)
    assert sp.simplify(sp.expand_trig(model.swing_foot_height() - factored)) == 0


def numeric_model(walker: str):
    """The derived flow, guard, heelstrike condition and reset as NumPy functions of the state,
    at the walker's default parameters (walker.toml)."""
    table = outputs(walker).PARAMETER_TABLE
    values = {symbol: default for symbol, _, _, default in table}
    x = state_symbols(walker)

    def compile_(name):
        expr = result(walker, name)
        expr = expr.subs(values) if isinstance(expr, sp.MatrixBase) else sp.sympify(expr).subs(values)
        f = sp.lambdify([x], expr, modules="numpy")
        if isinstance(expr, sp.MatrixBase):
            return lambda state: np.asarray(f(state), dtype=float).ravel()
        return lambda state: float(f(state))

    return {name: compile_(name) for name in ("flow", "guard", "heelstrike_condition", "reset")}


def step(model, x0) -> tuple[np.ndarray, float]:
    """One step from the post-impact state x0: the flow to the first true heelstrike, then the reset.

    The event is the guard where the heelstrike condition holds and -1 elsewhere (before a
    heelstrike the guard is negative, so it rises through 0 there): the start of the step and a
    mid-stance crossing are no events. Where the condition switches on with the guard positive
    the located point is not on the guard; the integration then goes on from it.
    """
    def event(t, x):
        return model["guard"](x) if model["heelstrike_condition"](x) > 0 else -1.0
    event.terminal, event.direction = True, 1.0

    t0, x = 0.0, np.asarray(x0, dtype=float)
    for _ in range(5):
        sol = solve_ivp(lambda t, y: model["flow"](y), (t0, t0 + 20.0), x, events=event, **INTEGRATOR)
        assert sol.status == 1, f"no heelstrike within 20 time units from {x0}"
        t0, x = sol.t_events[0][0], sol.y_events[0][0]
        if abs(model["guard"](x)) < GUARD_TOLERANCE and model["heelstrike_condition"](x) > 0:
            return model["reset"](x), t0
    raise AssertionError(f"no heelstrike found from {x0}")


def fixed_point(model, guess, iterations: int = 12) -> tuple[np.ndarray, float]:
    """Newton on P(x) - x, the Jacobian of the step map P by central differences."""
    x = np.asarray(guess, dtype=float)
    for _ in range(iterations):
        nxt, _ = step(model, x)
        residual = nxt - x
        if np.max(np.abs(residual)) < 1e-13:
            break
        jac = np.empty((x.size, x.size))
        for j in range(x.size):
            e = np.zeros(x.size)
            e[j] = FD_STEP
            jac[:, j] = (step(model, x + e)[0] - step(model, x - e)[0]) / (2 * FD_STEP)
        x = x - np.linalg.solve(jac - np.eye(x.size), residual)
    nxt, period = step(model, x)
    assert np.max(np.abs(nxt - x)) < 1e-11, f"Newton did not converge: residual {nxt - x}"
    return x, period


def test_simplest_walker_stable_gait_is_bhounsules():
    model = numeric_model("simplest_walker")
    guess = np.array(BHOUNSULE_STABLE) + np.array([2e-3, -1e-3, 4e-3, 1e-3])
    x, _ = fixed_point(model, guess)
    np.testing.assert_allclose(x, BHOUNSULE_STABLE, rtol=0, atol=1e-9)


def test_compass_gait_passive_gait_is_the_reference():
    model = numeric_model("compass_gait")
    guess = np.array(COMPASS_REFERENCE) + np.array([1e-3, -1e-3, 5e-3, -5e-3])
    x, period = fixed_point(model, guess)
    np.testing.assert_allclose(x, COMPASS_REFERENCE, rtol=0, atol=1e-8)
    assert abs(period - COMPASS_PERIOD) < 1e-8
