"""rimless.design: IPOPT on the closed forms under the generated margins, confirmed by CVODES.

Each design is compared with a route it did not come from: the C library's closed forms and
status codes (rimless.analytic), and the simulator's fixed point called afresh.
"""
from __future__ import annotations

import inspect
import json
import math
import re
import threading

import casadi as ca
import numpy as np
import pytest

import rimless
from rimless import _library, analytic, design, hybrid
from rimless.cli import main

PAPER = rimless.Params()


@pytest.fixture(scope="module")
def deadbeat_linear() -> design.Design:
    return design.optimize(PAPER, goal="deadbeat", model="linear", u0_bounds=(-1.0, 1.0), t_set_bounds=(0.0, 1.2))


@pytest.fixture(scope="module")
def deadbeat_nonlinear() -> design.Design:
    return design.optimize(PAPER, goal="deadbeat", model="nonlinear", u0_bounds=(-1.0, 1.0), t_set_bounds=(0.0, 1.2))


def test_deadbeat_on_the_papers_slope_lies_in_the_deadbeat_window(deadbeat_linear):
    d = deadbeat_linear
    assert 0.78 <= d.t_set <= 1.09 and d.status == "OK" and d.model == "linear"
    assert abs(d.qbar) <= 1e-9
    # The closed form (C library, Eq. 47) agrees with the design's CVODES multiplier.
    assert abs(analytic.qbar(d.u0, d.t_set)) <= 1e-9
    assert analytic.check(d.u0, d.t_set) == "OK"
    # The closed-form deadbeat torque at the design's T_set is the design's torque.
    assert d.u0 == pytest.approx(analytic.deadbeat_u0(d.t_set), abs=1e-9)


def test_deadbeat_of_the_nonlinear_walker_is_confirmed_by_the_simulator(deadbeat_nonlinear):
    d = deadbeat_nonlinear
    assert d.status == "OK" and abs(d.qbar) <= 1e-9
    assert analytic.check_nonlinear(d.u0, d.t_set) == "OK"
    assert all(v >= design.MARGIN_FLOOR * 0.999 for name, v in d.margins.items()
               if name not in design.CHECK_ONLY_MARGINS)
    # The simulator's own deadbeat torque at that T_set is the design's.
    assert d.u0 == pytest.approx(hybrid.deadbeat_u0(d.t_set, model="nonlinear"), abs=1e-9)


def test_design_carries_basin_and_margins(deadbeat_linear):
    d = deadbeat_linear
    low, high = d.basin
    b = analytic.basin(d.u0, d.t_set)
    assert (low, high) == (b.low, b.high) and d.basin_reasons == (b.low_reason, b.high_reason)
    fp = hybrid.fixed_point(d.u0, d.t_set, model="linear", integrator="cvodes")
    assert low < fp.thd_plus < high
    assert set(d.margins) == {rec["name"] for rec in design.margin_table("linear")}
    assert json.loads(json.dumps(d.to_dict()))["margins"] == dict(d.margins)


def test_unconstrained_minimum_of_qbar_squared_is_a_fall_and_min_qbar_avoids_it():
    # Minimising Q̄² of (47) alone, from (-1 N·m, 1 s), IPOPT ends where the walker falls back.
    f = ca.Function.load(str(_library.casadi_dir() / "rimless_cg_qbar.casadi"))
    x = ca.SX.sym("x", 2)
    q = f(*(getattr(PAPER, n) for n in rimless.params.PARAMETER_NAMES), x[0], x[1])[0]
    solver = ca.nlpsol("plain", "ipopt", {"x": x, "f": q**2}, {"ipopt.print_level": 0, "print_time": False,
                                                                 "ipopt.sb": "yes"})
    trap = solver(x0=[-1.0, 1.0])["x"].full().ravel()
    assert analytic.check(*trap) == "NO_REVERSAL_TORQUE_PHASE"
    d = design.optimize(PAPER, goal="min_qbar", model="linear", u0_bounds=(-1.0, 1.0), t_set_bounds=(0.0, 1.2))
    assert d.status == "OK" and analytic.check(d.u0, d.t_set) == "OK" and abs(d.qbar) <= 1e-9
    assert min(d.margins.values()) >= design.MARGIN_FLOOR * 0.999


def test_min_qbar_where_deadbeat_is_out_of_reach_sits_on_a_constraint():
    # |u0| <= 0.2 N·m: the deadbeat torques (-0.6 to -0.22 N·m) are outside.
    d = design.optimize(PAPER, goal="min_qbar", model="linear", u0_bounds=(-0.2, 0.2), t_set_bounds=(0.0, 1.2))
    assert d.status == "OK" and analytic.check(d.u0, d.t_set) == "OK"
    assert abs(d.qbar - analytic.qbar(d.u0, d.t_set)) <= 1e-9
    # No valid point of a grid over the box beats it.
    u, t = np.meshgrid(np.linspace(-0.2, 0.2, 41), np.linspace(0.0, 1.2, 61))
    q = analytic.qbar(u.ravel(), t.ravel())
    assert np.nanmin(np.abs(q)) >= abs(d.qbar) - 1e-6
    assert d.binding in ("U0_BOUNDS", "T_SET_BOUNDS") or d.binding in {r["reason"] for r in design.margin_table("linear")}


@pytest.mark.parametrize("model", ["linear", "nonlinear"])
def test_target_qbar_is_reached(model):
    d = design.optimize(PAPER, goal="qbar=0.3", model=model)
    assert abs(d.qbar - 0.3) <= design.QBAR_TOLERANCE and d.goal == "qbar=0.3"
    assert abs(hybrid.fixed_point(d.u0, d.t_set, model=model, integrator="cvodes").qbar - 0.3) <= 1e-9
    closed = analytic.qbar(d.u0, d.t_set) if model == "linear" else analytic.qbar_nonlinear(d.u0, d.t_set)
    assert closed == pytest.approx(0.3, abs=1e-9 if model == "linear" else 1e-3)


@pytest.mark.parametrize("model", ["linear", "nonlinear"])
def test_target_speed_is_reached(model):
    d = design.optimize(PAPER, goal="speed", target=0.7, model=model)
    assert abs(d.speed - 0.7) <= 1e-9 * 0.7 and d.status == "OK"
    if model == "linear":
        # The period is the closed form's T* as well as the simulator's.
        assert d.period == pytest.approx(analytic.linear_period(d.u0, d.t_set), rel=1e-10)
    # Speed times period is the step length, the same for every gait of the walker.
    other = design.optimize(PAPER, goal="speed", target=0.75, model=model)
    assert d.speed * d.period == pytest.approx(other.speed * other.period, rel=1e-12)


@pytest.mark.parametrize("kwargs, reason", [
    ({"goal": "deadbeat", "t_set_bounds": (0.0, 0.5)}, "BARRIER_AFTER_TORQUE"),
    ({"goal": "deadbeat", "t_set_bounds": (0.0, 0.5), "model": "nonlinear"}, "BARRIER_AFTER_TORQUE"),
    ({"goal": "deadbeat", "u0_bounds": (0.0, 1.0)}, "U0_BOUNDS"),
    ({"goal": "speed=9"}, "U0_BOUNDS"),
    ({"goal": "min_qbar", "u0_bounds": (-1.0, -0.7), "t_set_bounds": (0.6, 0.75)}, "BARRIER_AFTER_TORQUE"),
])
def test_unreachable_goal_names_the_binding_condition(kwargs, reason):
    with pytest.raises(rimless.GaitError) as info:
        design.optimize(PAPER, **kwargs)
    assert info.value.reason == reason


def test_deadbeat_out_of_reach_just_below_the_window_names_the_barrier():
    # On the paper's slope deadbeat gaits need T_set >= 0.78 s; below, the torque that would make
    # Q̄ vanish lets the walker fall back (the C library says so at the closed-form torque).
    with pytest.raises(rimless.GaitError) as info:
        design.optimize(PAPER, goal="deadbeat", t_set_bounds=(0.5, 0.75))
    assert info.value.reason in ("BARRIER_AFTER_TORQUE", "NO_REVERSAL_TORQUE_PHASE")
    assert analytic.check(analytic.deadbeat_u0_candidate(0.75), 0.75) == "NO_REVERSAL_TORQUE_PHASE"


@pytest.mark.parametrize("kwargs, error", [
    ({"goal": 1}, TypeError),
    ({"goal": "fastest"}, ValueError),
    ({"goal": "qbar"}, ValueError),
    ({"goal": "qbar=x"}, ValueError),
    ({"goal": "deadbeat", "target": 0.1}, ValueError),
    ({"goal": "speed=-1"}, ValueError),
    ({"goal": "speed", "target": True}, TypeError),
    ({"model": "quadratic"}, ValueError),
    ({"model": None}, TypeError),
    ({"u0_bounds": "ab"}, TypeError),
    ({"u0_bounds": (1.0,)}, ValueError),
    ({"u0_bounds": (1.0, 0.0)}, ValueError),
    ({"u0_bounds": (0.0, math.inf)}, ValueError),
    ({"u0_bounds": (None, 1.0)}, TypeError),
    ({"t_set_bounds": (-1.0, 1.0)}, ValueError),
    ({"params": "paper"}, TypeError),
])
def test_bad_arguments_raise_type_or_value_errors(kwargs, error):
    with pytest.raises(error):
        design.optimize(**kwargs)


def test_margins_agree_with_the_c_librarys_status(rng):
    # The first negative margin, in the table's order, is the reason the C library gives.
    u = rng.uniform(-3.0, 3.0, 300)
    t = rng.uniform(0.0, 1.5, 300)
    for model, check in (("linear", analytic.check), ("nonlinear", analytic.check_nonlinear)):
        table = design.margin_table(model)
        for ui, ti in zip(u, t):
            m = design.margins(ui, ti, PAPER, model)
            failing = [rec["reason"] for rec in table
                       if not (m[rec["name"]] > 0 if rec["relation"] == ">" else m[rec["name"]] >= 0)]
            expected = {failing[0] if failing else "OK"}
            if failing[:1] == ["NO_FIXED_POINT"] and abs(m["no_fixed_point"]) < 1e-9:
                # Newton's residual at its tolerance, where the C's evaluation order rounds it
                # to the other side: then the C names the next condition that fails.
                expected.add(failing[1] if len(failing) > 1 else "OK")
            if model == "nonlinear" and failing[:1] in (["NO_FIXED_POINT"], ["FORWARD_VELOCITY"]):
                # #35 item 8: where the closed form has no forward gait, the walker's refusal
                # (the generated route's, where it decides one) is the reason.
                walker = hybrid.check(ui, ti)
                if walker not in ("OK", *hybrid.UNDECIDED):
                    expected = {walker}
            assert check(ui, ti) in expected, (model, ui, ti, m)


def test_margin_codes_are_the_c_status_codes():
    statuses = {s["name"]: s["code"] for s in _library.manifest()["statuses"]}
    for model in design.MODELS:
        for rec in design.margin_table(model):
            assert statuses[rec["reason"]] == rec["code"]


@pytest.mark.parametrize("model", ["linear", "nonlinear"])
def test_margins_are_dimensionless(model):
    # Rescaling M, l, g (u0 with M g l, T_set with sqrt(l/g)) leaves every margin.
    base = design.margins(1.0, 0.1, PAPER, model)
    k_M, k_l, k_g = 3.0, 0.01, 50.0
    other = rimless.Params(M=PAPER.M * k_M, l=PAPER.l * k_l, g=PAPER.g * k_g, alpha=PAPER.alpha, phi=PAPER.phi)
    scaled = design.margins(1.0 * k_M * k_l * k_g, 0.1 * math.sqrt(k_l / k_g), other, model)
    for name, value in base.items():
        tol = 1e-3 if name in design.CHECK_ONLY_MARGINS else 1e-9   # a Newton residual: rounding
        assert scaled[name] == pytest.approx(value, rel=tol), name


def test_design_is_deterministic_and_thread_safe():
    serial = design.optimize(PAPER, goal="qbar=0.3")
    results: list[design.Design] = []
    threads = [threading.Thread(target=lambda: results.append(design.optimize(PAPER, goal="qbar=0.3")))
               for _ in range(3)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert len(results) == 3 and all(r == serial for r in results)


def test_without_scipy_the_design_says_so(monkeypatch):
    from rimless import _optional

    def missing():
        raise ImportError("no scipy")
    monkeypatch.setattr(_optional, "brentq", missing)
    d = design.optimize(PAPER, goal="qbar=0.3")
    assert d.basin is None and "SciPy" in d.basin_reasons[0] and d.status == "OK"


def test_cli_design_prints_the_librarys_design(capsys):
    code = main(["design", "--goal", "qbar=0.3", "--json"])
    out = capsys.readouterr().out
    assert code == 0
    assert json.loads(out) == json.loads(json.dumps(design.optimize(PAPER, goal="qbar=0.3").to_dict()))
    code = main(["design", "--goal", "deadbeat", "--u0-bounds", "0:1"])
    captured = capsys.readouterr()
    assert code == 2 and captured.err.startswith("rimless: U0_BOUNDS: ") and captured.err.count("\n") == 1
    code = main(["design", "--goal", "deadbeat", "--u0-bounds", "0:1", "--json"])
    captured = capsys.readouterr()
    assert code == 2 and json.loads(captured.out)["reason"] == "U0_BOUNDS"
    code = main(["design", "--u0-bounds", "x"])
    assert code == 2 and capsys.readouterr().err.startswith("rimless: USAGE: ")


def test_cli_design_text_lists_the_design(capsys):
    code = main(["design", "--goal", "deadbeat", "--phi", "0.12"])
    lines = dict(line.split(" ", 1) for line in capsys.readouterr().out.splitlines())
    d = design.optimize(rimless.Params(phi=0.12), goal="deadbeat")
    assert code == 0 and float(lines["u0"]) == d.u0 and float(lines["qbar"]) == d.qbar and lines["status"] == "OK"


def test_public_functions_have_numpydoc_with_units_and_type_hints():
    for name, fn in inspect.getmembers(design, inspect.isfunction):
        if name.startswith("_") or fn.__module__ != design.__name__:
            continue
        doc = inspect.getdoc(fn) or ""
        sig = inspect.signature(fn)
        assert "Returns\n-------" in doc and "Parameters\n----------" in doc, name
        assert re.search(r"\[(N·m|s|rad|rad/s|1|m/s)\]", doc), name
        assert all(p.annotation is not inspect.Parameter.empty for p in sig.parameters.values()), name
        assert sig.return_annotation is not inspect.Signature.empty, name


def test_a_design_the_simulator_does_not_confirm_is_refused(monkeypatch):
    # A check whose Q̄ differs from the one the torque was polished on (the polish keeps the true
    # simulator): the deadbeat goal is then not confirmed, and no design is returned.
    real = design._simulate

    def polished_on(u0, t_set, params, model):
        return float(real(u0, t_set, params, model).qbar)

    def biased(u0, t_set, params, model, integrator="generated"):
        fp = real(u0, t_set, params, model, integrator)
        import dataclasses
        return dataclasses.replace(fp, qbar=fp.qbar + 1e-6)
    monkeypatch.setattr(design, "_simulated_qbar", polished_on)
    monkeypatch.setattr(design, "_simulate", biased)
    with pytest.raises(rimless.GaitError) as info:
        design.optimize(PAPER, goal="deadbeat")
    assert info.value.reason == design.GOAL_UNREACHED


def test_a_gait_the_simulator_refuses_is_not_returned(monkeypatch):
    def refuses(u0, t_set, params, model, integrator="generated"):
        raise rimless.GaitError("FLIGHT", "the simulated stance leg leaves the ground")
    monkeypatch.setattr(design, "_simulate", refuses)
    with pytest.raises(rimless.GaitError) as info:
        design.optimize(PAPER, goal="qbar=0.3")
    assert info.value.reason == "FLIGHT"


# A spread of slopes across Eq. (12)'s range for the paper's wheel (fractions 0.3 ... 0.98 of it),
# with the issue's walker (phi = 0.0803894): each has a nonlinear deadbeat design in these bounds.
# The walker at fraction 0.02 has one too, but only the generated route sees it: the test below.
SPREAD = ("0.02", "0.3", "0.6", "0.98", "phi=0.0803894")


def test_the_cvodes_route_finds_the_narrow_window_of_a_long_torque_phase():
    """Issue #22 part 3: at 0.02 of the slope range, u0 = -0.0406 N·m, T_set = 1.6215 s (ωT_set =
    5.08), the steps that complete form a window 2 % wide in θ̇⁺ (slower ones fall back, faster
    ones reach the impact before T_set), narrower than the CVODES route's scan grid, which refused
    the gait as NO_REVERSAL_TORQUE_PHASE. It now bisects for the window between a slow and a fast
    failure, and finds the gait the generated route finds, which the independent reference's step
    confirms."""
    import gait_reference

    from rimless.params import slope_range
    lo, hi = slope_range(PAPER.alpha)
    p = rimless.Params(phi=lo + 0.02 * (hi - lo))
    fast = hybrid.fixed_point(-0.040591, 1.6215, p, "nonlinear")
    cvodes = hybrid.fixed_point(-0.040591, 1.6215, p, "nonlinear", integrator="cvodes")
    assert fast.integrator == "generated" and cvodes.integrator == "cvodes"
    assert abs(cvodes.thd_plus - fast.thd_plus) < 1e-10 and abs(cvodes.qbar - fast.qbar) < 1e-9
    step = gait_reference._pre_impact(cvodes.thd_plus, -0.040591, 1.6215, p, "nonlinear")
    assert step is not None and abs(math.cos(p.alpha) * step[0] - cvodes.thd_plus) < 1e-10
    # The window's edges are the basin's: the gait lies inside, 2 % wide.
    basin = hybrid.basin(-0.040591, 1.6215, p, "nonlinear")
    assert basin.low < cvodes.thd_plus < basin.high and (basin.high - basin.low) / cvodes.thd_plus < 0.02


@pytest.mark.parametrize("slope", SPREAD)
def test_nonlinear_deadbeat_design_over_a_spread_of_slopes(slope, capfd):
    """Found, silent (nothing on stdout or stderr, CasADi's inputs included), and deadbeat by an
    independent reference: tests/gait_reference.py's Q̄ (DOP853 with the variational equation)
    at the design's (u0, T_set), its gait found by brentq near the design's θ̇⁺."""
    import gait_reference

    from rimless.params import slope_range
    lo, hi = slope_range(PAPER.alpha)
    phi = float(slope[4:]) if slope.startswith("phi=") else lo + float(slope) * (hi - lo)
    p = rimless.Params(phi=phi)
    d = design.optimize(p, goal="deadbeat", model="nonlinear", u0_bounds=(-5, 5), t_set_bounds=(0, 2.4))
    out, err = capfd.readouterr()
    assert out == "" and err == ""
    assert abs(d.qbar) <= design.DEADBEAT_TOLERANCE and -5 <= d.u0 <= 5 and 0 < d.t_set <= 2.4
    v = math.cos(p.alpha) * d.thd_minus
    _, qbar = gait_reference.gait(d.u0, d.t_set, p, bracket=(v - 1e-4, v + 1e-4))
    assert abs(qbar) <= 1e-9


def test_the_returned_design_is_the_cvodes_routes_gait():
    """The polish runs on the generated route; the design returned is checked on CVODES, and its
    numbers are CVODES's own (bit for bit), not the generated route's."""
    d = design.optimize(PAPER, goal="deadbeat", model="nonlinear")
    fp = hybrid.fixed_point(d.u0, d.t_set, PAPER, "nonlinear", integrator="cvodes")
    assert fp.integrator == "cvodes"
    assert (d.qbar, d.period, d.thd_minus) == (fp.qbar, fp.period, fp.thd_minus)
    assert abs(d.qbar) <= design.DEADBEAT_TOLERANCE
