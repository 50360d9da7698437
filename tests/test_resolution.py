"""Resolution guards of the closed forms (#24 item 4) and one verdict per point (#22 part 3).

Scalar, array and C calls read one status, decided once in the generated C (a scalar C call is the
batch's pre + pt on one point), and a gait is reported only where the closed forms resolve it:
ε κ ≤ RESOLUTION_TOLERANCE, κ the condition number of the hyperbolic coordinate's cancellation
(walkers/rimless_wheel/derivation/beyond.py). "Resolved" is checked against the exact expressions at 120 digits
(verify.accuracy's independent mpmath route), not against the C's own output.
"""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import mpmath
import numpy as np
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

import rimless
from rimless import analytic, hybrid
from rimless._binding import _STATUS_NAMES
from rimless.analytic import _batch, _resolve

ROOT = Path(__file__).resolve().parent.parent
PAPER = rimless.Params()
OMEGA = math.sqrt(PAPER.g / PAPER.l)
# The issue's hidden walker (#22 part 3): check said SETTLING_TIME, the scalar qbar BARRIER_AFTER_TORQUE.
HIDDEN = rimless.Params(M=250.59938173269035, l=0.017779432970796174, g=287.81850831099797,
                        alpha=0.06904599238658886, phi=0.02617789842830222)
HIDDEN_POINT = (-5.777906926989775, 1.286316484828264)
# Functions of (u0, t_set) of a steady gait, with the status function whose reason `check` names.
LINEAR = ("qbar", "multiplier", "steady_velocity", "theta_star_tset", "linear_period",
          "steady_post_impact_velocity", "qbar_second_order")
NONLINEAR = ("qbar_nonlinear", "steady_velocity_nonlinear")
# From walkers/rimless_wheel/derivation/beyond.py: reported only where eps * kappa <= 1e-8.
RESOLUTION_TOLERANCE = 1e-8


def _c_scalar(name, params, u0, t_set):
    """(status, value bits) of the scalar C entry point rimless_<name>."""
    b, _, cp = _resolve(name, params)
    out = b.out_type()
    status = b.scalar(cp, float(u0), float(t_set), out)
    return status, np.array(list(out))


def _c_batch(name, params, u0, t_set):
    b, _, cp = _resolve(name, params)
    values, status, _ = _batch(b, (np.asarray(u0, float), np.asarray(t_set, float)), cp)
    return status, values


def _python_scalar(name, params, u0, t_set):
    try:
        value = getattr(analytic, name)(float(u0), float(t_set), params)
    except rimless.GaitError as e:
        return e.reason, None
    return "OK", np.atleast_1d(np.asarray(value, dtype=float))


def _assert_one_verdict(params, u0, t_set):
    """check/status, the scalar Python call, the array call and both C entry points name the same
    reason at every point, and give the same bits where the point is valid."""
    u0, t_set = np.asarray(u0, float), np.asarray(t_set, float)
    verdicts = {"linear": (analytic.check(u0, t_set, params), analytic.status(u0, t_set, params), LINEAR),
                "nonlinear": (analytic.check_nonlinear(u0, t_set, params),
                              analytic.status_nonlinear(u0, t_set, params), NONLINEAR)}
    for model, (reasons, codes, names) in verdicts.items():
        assert [_STATUS_NAMES[int(c)] for c in codes] == list(reasons), model
        for name in names:
            batch_status, batch_values = _c_batch(name, params, u0, t_set)
            if model == "nonlinear":
                # #35 item 8: where the closed form has no forward gait, the walker's refusal
                # (the generated route's, where it decides one) is the reason.
                walker = np.asarray(hybrid.status(u0, t_set, params, "nonlinear"))
                decided = (walker != 0) & ~np.isin([_STATUS_NAMES[int(w)] for w in walker], hybrid.UNDECIDED)
                forwardless = np.isin([_STATUS_NAMES[int(c)] for c in batch_status], ["NO_FIXED_POINT", "FORWARD_VELOCITY"])
                expected = np.where(forwardless & decided, walker, batch_status)
            else:
                expected = batch_status
            array = getattr(analytic, name)(u0, t_set, params)
            array = np.asarray(array, dtype=float).reshape(len(u0), -1)
            for i in range(len(u0)):
                where = (name, float(u0[i]), float(t_set[i]), params)
                status, value = _c_scalar(name, params, u0[i], t_set[i])
                reason, python_value = _python_scalar(name, params, u0[i], t_set[i])
                assert status == batch_status[i] and codes[i] == expected[i], where
                assert reason == reasons[i] == _STATUS_NAMES[int(expected[i])], where
                if status == 0:
                    assert value.tobytes() == batch_values[i].tobytes() == python_value.tobytes(), where
                    assert array[i].tobytes() == value.tobytes(), where
                else:
                    assert python_value is None and np.all(np.isnan(array[i])), where


def test_the_issues_c_point_has_one_status():
    """#24.4: qbar(u0=-0.0055, T_set=36 s) had batch status 11 (FORWARD_VELOCITY) and scalar 14."""
    batch, _ = _c_batch("qbar", PAPER, [-0.0055], [36.0])
    scalar, _ = _c_scalar("qbar", PAPER, -0.0055, 36.0)
    assert scalar == batch[0] == analytic.status(-0.0055, 36.0)
    assert _STATUS_NAMES[scalar] == "FORWARD_VELOCITY"


def test_the_hidden_walker_has_one_reason():
    """#22.3: check said SETTLING_TIME and the scalar qbar BARRIER_AFTER_TORQUE. At ωT_set = 164
    neither is resolved: every route says CLOSED_FORM_UNRESOLVED."""
    u0, t_set = HIDDEN_POINT
    assert t_set * HIDDEN.omega > 160
    reason, _ = _python_scalar("qbar", HIDDEN, u0, t_set)
    assert reason == analytic.check(u0, t_set, HIDDEN) == analytic.check([u0], [t_set], HIDDEN)[0]
    assert reason == "CLOSED_FORM_UNRESOLVED"
    _assert_one_verdict(HIDDEN, [u0], [t_set])


def test_no_unresolved_value_is_returned_at_omega_t_36():
    """#24.4: at ωT_set = 36 the scalar qbar returned -1.99e15 as a gait. Now no u0 gives a value:
    each point fails before the guard (no real or forward gait) or at it."""
    reasons = [_python_scalar("qbar", PAPER, u, 36 / OMEGA)[0] for u in np.linspace(-3, 3, 601)]
    assert set(reasons) <= {"F_NONNEGATIVE", "FORWARD_VELOCITY", "CLOSED_FORM_UNRESOLVED"}
    assert reasons.count("CLOSED_FORM_UNRESOLVED") > 100


def test_scalar_array_and_c_agree_up_to_omega_t_40():
    """#24.4's sweep: from ωT ≈ 10 values differed by up to 10 %, some NaN only in the array, and
    the C batch and scalar calls differed in status and bits. Three walkers, ωT_set in [0, 40]."""
    rng = np.random.default_rng(2404)
    for params in (PAPER, rimless.Params(alpha=math.pi / 3, phi=0.3), HIDDEN):
        omega_t = rng.uniform(0, 40, 150)
        u0 = rng.uniform(-4, 4, 150) * params.M * params.g * params.l / 9.81
        _assert_one_verdict(params, u0, omega_t / params.omega)


def test_one_verdict_over_the_issues_nonlinear_sweep():
    """#22.3: over analytic points with ωT_set ≤ 5.12, check_nonlinear and the scalar
    qbar_nonlinear named different reasons at 1.4 % of them."""
    rng = np.random.default_rng(2203)
    omega_t = rng.uniform(0, 5.12, 400)
    u0 = rng.uniform(-6, 6, 400)
    _assert_one_verdict(PAPER, u0, omega_t / OMEGA)


@st.composite
def walkers(draw):
    """Walkers far from SI scales (M, l, g over twelve decades each) on their slope domain (12)."""
    M, l, g = (10.0 ** draw(st.floats(-6, 6)) for _ in range(3))
    # Below pi/2 (four legs), where Eq. (12)'s range closes to the one point pi/4: no slope walks.
    alpha = draw(st.floats(0.02, 1.55))
    low, high = alpha / 2 * math.tan(alpha / 2) ** 2, alpha / 2
    phi = low + draw(st.floats(0.01, 0.99)) * (high - low)
    return rimless.Params(M=M, l=l, g=g, alpha=alpha, phi=phi)


@settings(derandomize=True, max_examples=40, deadline=None)
@given(params=walkers(),
       points=st.lists(st.tuples(st.floats(-3, 3), st.floats(0, 60)), min_size=1, max_size=12))
def test_property_check_status_scalar_array_and_c_agree(params, points):
    """Any walker, u0 in units of M g l, ωT_set from 0 to 60: one reason and one set of bits."""
    u0 = np.array([x for x, _ in points]) * params.M * params.g * params.l
    t_set = np.array([w for _, w in points]) / params.omega
    assert np.all(np.isfinite(t_set))
    _assert_one_verdict(params, u0, t_set)


def _resolved_sample():
    """Valid linear gaits (status OK) over ωT_set in [0, 40] on two walkers."""
    rng = np.random.default_rng(2440)
    out = []
    for params in (PAPER, rimless.Params(alpha=math.pi / 3, phi=0.3)):
        omega_t = rng.uniform(0, 40, 40000)
        u0 = rng.uniform(-4, 4, 40000)
        t_set = omega_t / params.omega
        ok = np.flatnonzero(analytic.status(u0, t_set, params) == 0)
        # Up to 12 points per unit of ωT_set, so that the long settling times are represented.
        for w in range(40):
            chosen = ok[(omega_t[ok] >= w) & (omega_t[ok] < w + 1)][:12]
            out += [(params, float(u0[i]), float(t_set[i])) for i in chosen]
    return out


def test_every_reported_gait_is_resolved_against_mpmath():
    """Where a gait is reported, T* is within RESOLUTION_TOLERANCE of its exact (120-digit) value,
    and Q̄, θ̇⁻ and θ*(T_set) too: the exact period is real (the exact gait passes the barrier) and
    close. Before the guard, points up to ωT_set = 40 were reported with T* complex or off by 1."""
    from verify import accuracy
    sample = _resolved_sample()
    assert len(sample) > 150 and max(t * p.omega for p, _, t in sample) > 9
    worst = {}
    with mpmath.workdps(120):
        for params, u0, t_set in sample:
            for name in ("linear_period", "qbar", "steady_velocity", "theta_star_tset"):
                value = getattr(analytic, name)(u0, t_set, params)
                (exact,) = accuracy.reference(name)(*(mpmath.mpf(getattr(params, q)) for q in accuracy.PARAMETERS),
                                                    mpmath.mpf(u0), mpmath.mpf(t_set))
                assert isinstance(exact, mpmath.mpf), (name, u0, t_set, exact)   # a real gait
                scale = max(abs(exact), params.alpha / 2) if name == "theta_star_tset" else abs(exact)
                error = float(abs(mpmath.mpf(value) - exact) / scale)
                worst[name] = max(worst.get(name, 0.0), error)
    assert max(worst.values()) <= RESOLUTION_TOLERANCE, worst


def test_the_documented_order_is_the_generated_order():
    """the guide's "Which reason comes first" lists the order of the generated status, per model."""
    from codegen.generate import check_order
    text = (ROOT / "docs" / "usage.md").read_text()   # the guide, moved from README.md
    paragraph = text[text.index("**Which reason comes first.**"):]
    paragraph = paragraph[:paragraph.index("\n\n")]
    linear, nonlinear = (re.findall(r"`([A-Z_]+)`", part)
                         for part in paragraph.split("The order, ")[1].split("for the nonlinear closed form"))
    conditions = json.loads((ROOT / "generated" / "rimless_wheel" / "derived.json").read_text())["conditions"]
    for scope, documented in (("gait", linear), ("nonlinear_gait", nonlinear)):
        generated = [c["name"].upper() for c in check_order([c for c in conditions if c["scope"] == scope])]
        # The README lists the gait conditions after "the parameter conditions" (the table's order).
        assert documented[:len(generated)] == generated, scope
        assert "CLOSED_FORM_UNRESOLVED" in generated


def test_the_guard_comes_before_the_conditions_that_read_the_coordinate():
    """Where the coordinate is unresolved and a later condition fails too, the guard is named:
    at ωT_set = 36 every u0 that passes F >= 0 and the forward velocity is CLOSED_FORM_UNRESOLVED."""
    u0 = np.linspace(-3, 3, 601)
    reasons = analytic.check(u0, 36 / OMEGA)
    forward = ~np.isin(reasons, ["F_NONNEGATIVE", "FORWARD_VELOCITY"])
    assert forward.sum() > 100 and set(reasons[forward]) == {"CLOSED_FORM_UNRESOLVED"}


# ---- a step from any post-impact velocity (scope "step") ----------------------------------------

STEP_FUNCTIONS = ("step_map", "pre_impact_velocity", "step_multiplier")
STEP_WALKERS = (PAPER, rimless.Params(alpha=math.pi / 3, phi=0.3),
                rimless.Params(M=2.0, l=0.7, g=3.7, alpha=2 * math.pi / 10, phi=0.06), HIDDEN)
STEP_ORDER = ("forward_post_impact", "step_no_reversal_torque_phase", "step_settling_time",
              "step_barrier_after_torque")


def _step_conditions():
    """The exact step conditions of derived.json (their srepr, not the generated form), as mpmath
    functions of (parameters, thd_plus, u0, t_set), in the order a step fails."""
    from verify import accuracy
    symbols = accuracy._symbols()
    args = [symbols[n] for n in (*accuracy.PARAMETERS, "thd_plus", "u0", "t_set")]
    conditions = json.loads((ROOT / "generated" / "rimless_wheel" / "derived.json").read_text())["conditions"]
    exprs = {c["name"]: sympy.sympify(c["srepr"]) for c in conditions if c["scope"] == "step"}
    return [sympy.lambdify(args, exprs[name], "mpmath") for name in STEP_ORDER]


def _step_sample(count_per_walker: int, seed: int):
    """Steps on the exact interval where one completes (each condition is affine in θ̇⁺: its root at
    120 digits), 5 % beyond either end, over ωT_set in [0, 40] and u0 in [-4, 4] M g l."""
    from verify import accuracy
    conditions = _step_conditions()
    rng = np.random.default_rng(seed)
    out = []
    with mpmath.workdps(120):
        for params in STEP_WALKERS:
            pv = [mpmath.mpf(getattr(params, q)) for q in accuracy.PARAMETERS]
            for _ in range(count_per_walker):
                omega_t = rng.uniform(0, 40)
                u0 = float(rng.uniform(-4, 4) * params.M * params.g * params.l)
                t_set = omega_t / params.omega
                low, high = mpmath.mpf(0), mpmath.inf
                for c in conditions:
                    at0, at1 = c(*pv, 0, u0, t_set), c(*pv, 1, u0, t_set)
                    root = -at0 / (at1 - at0)
                    low, high = (max(low, root), high) if at1 > at0 else (low, min(high, root))
                if high > low:
                    s = rng.uniform(-0.05, 1.05)
                    out.append((params, float(low + s * (high - low)), u0, t_set))
    return out


def test_every_reported_step_is_resolved_against_mpmath():
    """Where step_map, pre_impact_velocity or step_multiplier report a value, the exact step
    (120 digits) completes and the value is within RESOLUTION_TOLERANCE of its exact value. Before
    the step guard this sample's worst was 9 % (step_multiplier); a larger sample of the same kind
    found 170 of 490 reported step_map values off by more than 1e-8, from ωT_set ≈ 16, up to 34 %."""
    from verify import accuracy
    conditions = _step_conditions()
    sample = _step_sample(700, 2441)
    worst, reported, by_omega_t = {}, 0, []
    with mpmath.workdps(120):
        for params, v, u0, t_set in sample:
            pv = [mpmath.mpf(getattr(params, q)) for q in accuracy.PARAMETERS]
            for name in STEP_FUNCTIONS:
                reason, value = _python_scalar_step(name, params, v, u0, t_set)
                if reason != "OK":
                    continue
                reported += 1
                by_omega_t.append(t_set * params.omega)
                assert all(c(*pv, v, u0, t_set) > 0 for c in conditions), (name, params, v, u0, t_set)
                (exact,) = accuracy.reference(name)(*pv, mpmath.mpf(v), mpmath.mpf(u0), mpmath.mpf(t_set))
                assert isinstance(exact, mpmath.mpf), (name, v, u0, t_set, exact)
                error = float(abs(mpmath.mpf(value[0]) - exact) / abs(exact))
                worst[name] = max(worst.get(name, 0.0), error)
    assert reported > 400 and max(by_omega_t) > 12
    assert max(worst.values()) <= RESOLUTION_TOLERANCE, worst


def _python_scalar_step(name, params, v, u0, t_set):
    try:
        value = getattr(analytic, name)(float(v), float(u0), float(t_set), params)
    except rimless.GaitError as e:
        return e.reason, None
    return "OK", np.atleast_1d(np.asarray(value, dtype=float))


def _c_step(name, params, v, u0, t_set):
    """(scalar C status and bits at each point, batch status, batch values)."""
    b, _, cp = _resolve(name, params)
    v, u0, t_set = (np.asarray(x, float) for x in (v, u0, t_set))
    values, status, _ = _batch(b, (v, u0, t_set), cp)
    scalars = []
    for i in range(len(v)):
        out = b.out_type()
        scalars.append((b.scalar(cp, float(v[i]), float(u0[i]), float(t_set[i]), out), np.array(list(out))))
    return scalars, status, values


def _assert_one_step_verdict(params, v, u0, t_set):
    """The scalar Python call, the array call and both C entry points of each step function give
    the same reason and, where valid, the same bits."""
    v, u0, t_set = (np.asarray(x, float) for x in (v, u0, t_set))
    for name in STEP_FUNCTIONS:
        scalars, batch_status, batch_values = _c_step(name, params, v, u0, t_set)
        array = np.asarray(getattr(analytic, name)(v, u0, t_set, params), dtype=float).reshape(len(v), -1)
        for i, (status, value) in enumerate(scalars):
            where = (name, float(v[i]), float(u0[i]), float(t_set[i]), params)
            reason, python_value = _python_scalar_step(name, params, v[i], u0[i], t_set[i])
            assert status == batch_status[i], where
            assert reason == _STATUS_NAMES[status], where
            if status == 0:
                assert value.tobytes() == batch_values[i].tobytes() == python_value.tobytes() == array[i].tobytes(), where
            else:
                assert python_value is None and np.all(np.isnan(array[i])), where


def test_step_functions_scalar_array_and_c_agree_up_to_omega_t_40():
    """The step sample (inside, at and beyond the ends of the interval where a step completes):
    one reason and one set of bits per point, CLOSED_FORM_UNRESOLVED included."""
    sample = _step_sample(150, 2442)
    reasons = set()
    for params in STEP_WALKERS:
        points = [(v, u, t) for p, v, u, t in sample if p is params]
        v, u0, t_set = (np.array(c) for c in zip(*points))
        _assert_one_step_verdict(params, v, u0, t_set)
        reasons |= {_python_scalar_step("step_map", params, *x)[0] for x in points}
    assert {"OK", "CLOSED_FORM_UNRESOLVED"} <= reasons


def test_unresolved_steps_are_refused_at_large_omega_t():
    """At ωT_set = 25 on the paper's walker no step is reported, for any θ̇⁺ or torque: it is refused
    as CLOSED_FORM_UNRESOLVED, or fails a step condition that is resolved there (a torque that
    drives the impact far before T_set), or θ̇⁺ ≤ 0."""
    reasons = {_python_scalar_step("step_map", PAPER, v, u, 25 / OMEGA)[0]
               for v in np.geomspace(1e-3, 1e3, 61) for u in np.linspace(-3, 3, 61)}
    assert "OK" not in reasons and "CLOSED_FORM_UNRESOLVED" in reasons, reasons
    assert _python_scalar_step("step_map", PAPER, -0.1, 1.0, 25 / OMEGA)[0] == "FORWARD_POST_IMPACT"


def test_the_step_guard_is_checked_after_the_forward_condition():
    """The step order: FORWARD_POST_IMPACT, CLOSED_FORM_UNRESOLVED, then the conditions on the state
    at T_set, as the guide's "Which reason comes first" says; its code is the gait guard's (22)."""
    from codegen.generate import check_order
    conditions = json.loads((ROOT / "generated" / "rimless_wheel" / "derived.json").read_text())["conditions"]
    order = [c["name"].upper() for c in check_order([c for c in conditions if c["scope"] == "step"])]
    assert order == ["FORWARD_POST_IMPACT", "CLOSED_FORM_UNRESOLVED", "STEP_NO_REVERSAL_TORQUE_PHASE",
                     "STEP_SETTLING_TIME", "STEP_BARRIER_AFTER_TORQUE"]
    assert {c["code"] for c in conditions if c["name"] == "closed_form_unresolved"} == {22}
    text = (ROOT / "docs" / "usage.md").read_text()   # the guide, moved from README.md
    paragraph = text[text.index("**Which reason comes first.**"):]
    paragraph = paragraph[:paragraph.index("\n\n")]
    documented = re.findall(r"`([A-Z_]+)`", paragraph.split("for the step map")[1])
    assert documented[:len(order)] == order


@settings(derandomize=True, max_examples=40, deadline=None)
@given(params=walkers(),
       points=st.lists(st.tuples(st.floats(0.01, 10), st.floats(-3, 3), st.floats(0, 60)), min_size=1, max_size=12))
def test_property_step_scalar_array_and_c_agree(params, points):
    """Any walker, θ̇⁺ in units of ω, u0 in units of M g l, ωT_set from 0 to 60: one reason and one
    set of bits for each step function."""
    v = np.array([x for x, _, _ in points]) * params.omega
    u0 = np.array([u for _, u, _ in points]) * params.M * params.g * params.l
    t_set = np.array([w for _, _, w in points]) / params.omega
    assert np.all(np.isfinite(v)) and np.all(np.isfinite(t_set))
    _assert_one_step_verdict(params, v, u0, t_set)
