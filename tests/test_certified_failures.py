"""Issue #23 part 1: failures decided without Newton, with Newton's verdict.

Where Newton finds no gait from the closed-form starts, the C route probes a few steps and, where
they show that every fixed point of its residual reverses or fails the settling time, returns that
status (certified_failure, codegen/templates/fast_route.c.j2). These tests hold the certificate to
the route it replaces, Newton from the fixed starts (rimless_hybrid_gait_guess runs that Newton and
no certificate), point by point, and the probe's flow to an independent SciPy integration.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import rimless
from rimless import atlas, hybrid
from verify.rimless_wheel_scipy import RimlessWheel

ROOT = Path(__file__).resolve().parent.parent
MANIFEST = json.loads((ROOT / "generated/rimless_wheel/c/manifest.json").read_text())
HYBRID = MANIFEST["hybrid"]
REASONS = {0: "OK", **{s["code"]: s["name"] for s in MANIFEST["statuses"]}}
NO_FIXED_POINT = next(code for code, name in REASONS.items() if name == "NO_FIXED_POINT")
CERTIFIED = ("NO_REVERSAL_TORQUE_PHASE", "SETTLING_TIME")


def _newton_verdict(u0: float, t_set: float, p: rimless.Params) -> int:
    """The status the route gave before the certificate: Newton from each fixed start in turn
    (the closed-form starts come first in both and are unchanged), the first that decides."""
    for start in HYBRID["fallback_starts"]:
        status, _ = hybrid.generated_gait(u0, t_set, p, "nonlinear", guess=start * p.omega)
        if status != NO_FIXED_POINT:
            return status
    return NO_FIXED_POINT


def _certified(gait: dict[str, float]) -> bool:
    return math.isnan(gait["thd_plus"]) and not math.isnan(gait["torque_angle"])


# Each walker with the span of u0/(M g l) that holds both kinds of failure: the report's ±0.4 for
# the paper's walker; another slope and inter-leg angle, whose faster gait needs more braking to
# fall back (the certificate reads the walker, not the paper's numbers).
WALKERS = {
    "paper": (rimless.Params(), 0.4),
    "steep": (rimless.Params(alpha=math.pi / 5, phi=0.2), 1.0),
}


@pytest.mark.parametrize("name", WALKERS)
def test_every_certified_verdict_is_newtons(name):
    """Over the report's atlas axes (ω T_set up to 1.1 passive periods) on a 36 × 36 grid, every
    point the certificate decides has the status Newton from the fixed starts gives, and the
    certificate decides most of the points of both kinds (so the test bites)."""
    p, span = WALKERS[name]
    period = rimless.analytic.linear_period(0.0, 0.0, p)
    u0s = np.linspace(-span, span, 36) * atlas.torque_unit(p)
    t_sets = np.linspace(0.0, 1.1 * period, 36)
    certified = {reason: 0 for reason in CERTIFIED}
    failing = {reason: 0 for reason in CERTIFIED}
    for u0 in u0s:
        for t_set in t_sets:
            status, gait = hybrid.generated_gait(float(u0), float(t_set), p, "nonlinear")
            reason = REASONS[status]
            if reason in failing:
                failing[reason] += 1
            if _certified(gait):
                assert reason in CERTIFIED, (u0, t_set, reason)
                assert _newton_verdict(float(u0), float(t_set), p) == status, (u0, t_set, reason)
                certified[reason] += 1
    for reason in CERTIFIED:
        assert failing[reason] >= 50, (name, failing)
        assert certified[reason] >= 0.7 * failing[reason], (name, reason, certified, failing)
    print(name, "certified", certified, "of", failing)


def test_the_scalar_refusal_says_no_fixed_point_was_computed():
    """A certified failure is a GaitError of its reason whose message says how it was decided
    (there is no gait to quote), and the batch gives the same status."""
    p = rimless.Params()
    u0, t_set = -0.3 * atlas.torque_unit(p), 2.0 / p.omega      # braking, long: the wheel falls back
    status, gait = hybrid.generated_gait(u0, t_set, p, "nonlinear")
    assert _certified(gait) and REASONS[status] == "NO_REVERSAL_TORQUE_PHASE"
    with pytest.raises(rimless.GaitError) as refused:
        hybrid.fixed_point(u0, t_set, p)
    assert refused.value.reason == "NO_REVERSAL_TORQUE_PHASE"
    assert "every fixed point of the step map fails this check" in str(refused.value)
    assert int(hybrid.status(np.array([u0]), np.array([t_set]), p)[0]) == status


def _probe() -> ca.Function:
    manifest = json.loads((ROOT / "generated/rimless_wheel/casadi/MANIFEST.json").read_text())
    (name, record), = manifest["probes"].items()
    assert record["model"] == "nonlinear"
    return ca.Function.load(str(ROOT / f"generated/rimless_wheel/casadi/{name}.casadi")), record["fields"]


@pytest.mark.parametrize("v_over_omega, u0_unit, torque_angle", [
    (0.4, -0.3, 2.0), (0.1, -0.3, 2.0), (0.6, 0.3, 1.2), (0.3, 0.05, 0.2), (0.0, 0.2, 2.4), (1.1, 0.35, 0.9)])
def test_the_probe_is_the_step_scipy_integrates(v_over_omega, u0_unit, torque_angle):
    """The probe's fields against a hand-typed SciPy integration of the same torque phase
    (verify/rimless_wheel_scipy.py's model, DOP853 at rtol 1e-13), sampled where the route samples:
    at a quarter, half, three quarters and the end of each of its pieces."""
    from scipy.integrate import solve_ivp
    probe, fields = _probe()
    p = rimless.Params()
    wheel = RimlessWheel(p.M, p.l, p.g, p.alpha, p.phi)
    omega = p.omega
    v, u0, t_set = v_over_omega * omega, u0_unit * atlas.torque_unit(p), torque_angle / omega
    pieces = next(n for n in HYBRID["piece_counts"] if torque_angle <= n * HYBRID["max_piece_angle"])
    h = t_set / pieces
    times = sorted({round(k * h + f * h, 15) for k in range(pieces) for f in (0.25, 0.5, 0.75, 1.0)})
    times[-1] = t_set
    theta_plus, theta_minus = p.phi - p.alpha / 2, p.phi + p.alpha / 2
    ode = solve_ivp(lambda _t, x: [x[1], wheel.acceleration(x[0], u0)], (0.0, t_set), [theta_plus, v],
                    method="DOP853", rtol=1e-13, atol=1e-14, t_eval=times)
    theta, thd = ode.y
    r2 = math.cos(p.alpha) ** 2
    energy_end = thd[-1] ** 2 / 2 + omega**2 * math.cos(theta[-1])
    potential_minus = omega**2 * math.cos(theta_minus)
    expected = {
        "sign_residual": r2 * 2 * (energy_end - potential_minus) - v**2,
        "min_thd": min(v, thd.min()),
        "settling_margin": theta_minus - max(theta_plus, theta.max()),
        "min_stiffness": omega**2 * min(math.cos(theta_plus), np.cos(theta).min()),
        "torque_acceleration": u0 / (p.M * p.l**2),
        "speed_loss": 1 - r2,
    }
    expected["work_term"] = expected["sign_residual"] + (1 - r2) * v**2
    got = dict(zip(fields, np.array(probe(v, u0, t_set, [p.M, p.l, p.g, p.alpha, p.phi, 0.0])).ravel()))
    for field, value in expected.items():
        assert got[field] == pytest.approx(value, rel=1e-9, abs=1e-10 * omega**2), field
    # The stance's own stiffness: ω² cos θ at its ends and middle, the least of the three.
    assert got["stance_stiffness"] == pytest.approx(
        omega**2 * min(math.cos(theta_plus), math.cos(p.phi), math.cos(theta_minus)), rel=1e-12)


def test_random_walkers_get_the_verdict_the_route_or_cvodes_gave():
    """Over seeded random walkers (α, φ across their whole range, M and l too) and controls
    (u0/(M g l) within ±1.2, T_set up to 1.5 passive periods), every certified failure is the
    verdict a scalar call gave before the certificate: Newton's from the fixed starts, or, where
    Newton converged from none of them (the route said NO_FIXED_POINT and a scalar call went on to
    CVODES), the CVODES search's. Measured on 30 such walkers × 150 points: 2 335 certified
    verdicts equal Newton's, and 30 more, where Newton converged from no start, equal CVODES's
    (two of them are test_where_newton_found_none_the_certificate_is_cvodes_verdict's)."""
    from rimless.hybrid._fixed_point import _fixed_point_cvodes, _initial_guess, gait_failure
    rng = np.random.default_rng(20261217)
    certified, by_cvodes, walkers = 0, 0, 0
    while walkers < 10:
        alpha = rng.uniform(0.2, math.pi / 2)
        low = alpha / 2 * math.tan(alpha / 2) ** 2
        phi = rng.uniform(low + 0.05 * (alpha / 2 - low), alpha / 2 - 0.02 * (alpha / 2 - low))
        p = rimless.Params(M=rng.uniform(0.2, 5), l=rng.uniform(0.3, 2), g=9.81, alpha=alpha, phi=phi)
        walkers += 1
        period = rimless.analytic.linear_period(0.0, 0.0, p)
        for _ in range(80):
            u0, t_set = rng.uniform(-1.2, 1.2) * atlas.torque_unit(p), rng.uniform(0, 1.5 * period)
            status, gait = hybrid.generated_gait(u0, t_set, p, "nonlinear")
            if not (_certified(gait) and REASONS[status] in CERTIFIED):
                continue
            certified += 1
            newton = _newton_verdict(u0, t_set, p)
            if newton != NO_FIXED_POINT:
                assert newton == status, (p, u0, t_set)
                continue
            by_cvodes += 1
            with pytest.raises(rimless.GaitError) as search:
                _fixed_point_cvodes(u0, t_set, p, "nonlinear", _initial_guess(u0, t_set, p, "nonlinear"), retry=True)
            assert gait_failure(search.value).reason == REASONS[status], (p, u0, t_set)
    assert certified >= 300, certified
    print("certified", certified, "of which by CVODES", by_cvodes)


# Two of the 30 points of 30 random walkers where Newton converged from none of the fixed starts
# and the certificate says SETTLING_TIME: before it, the route said NO_FIXED_POINT and a scalar
# call took the CVODES route, whose search says SETTLING_TIME too.
NEWTON_FOUND_NONE = [
    ((3.3610391759688967, 1.8164179198902968, 0.45299431352210257, 0.05419032543541031), 71.40658692974769, 0.507968430827469),
    ((0.7446596625962942, 1.5325308727449078, 0.3429310313561079, 0.016825314477441084), 9.554518512630144, 0.6910887430105048),
]


@pytest.mark.parametrize("walker, u0, t_set", NEWTON_FOUND_NONE)
def test_where_newton_found_none_the_certificate_is_cvodes_verdict(walker, u0, t_set):
    from rimless.hybrid._fixed_point import _fixed_point_cvodes, _initial_guess, gait_failure
    M, l, alpha, phi = walker
    p = rimless.Params(M=M, l=l, g=9.81, alpha=alpha, phi=phi)
    status, gait = hybrid.generated_gait(u0, t_set, p, "nonlinear")
    assert _certified(gait) and REASONS[status] == "SETTLING_TIME"
    assert _newton_verdict(u0, t_set, p) == NO_FIXED_POINT
    with pytest.raises(rimless.GaitError) as search:
        _fixed_point_cvodes(u0, t_set, p, "nonlinear", _initial_guess(u0, t_set, p, "nonlinear"), retry=True)
    assert gait_failure(search.value).reason == "SETTLING_TIME"
    # The scalar call's verdict, by either integrator.
    for integrator in ("generated", "cvodes"):
        with pytest.raises(rimless.GaitError) as refused:
            hybrid.fixed_point(u0, t_set, p, integrator=integrator)
        assert refused.value.reason == "SETTLING_TIME"
