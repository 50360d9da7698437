"""Hostile input everywhere (issue #24): every public function of rimless, the CLI, and Ctrl-C.

The rule under test: only rimless.GaitError, TypeError and ValueError escape a public function
(KeyboardInterrupt passes through untouched); a value that is not what an argument takes (a
string for a number, a boolean, a Decimal, a masked array, a float for a count, …) is refused,
never silently read; the CLI exits 0, 2 or 130 with one line on stderr and no traceback.

The property test replaces one argument of a valid call by a hostile value (Hypothesis,
derandomized) and checks the outcome; the SIGINT cases send Ctrl-C to a subprocess in the middle
of each long command and require exit 130 and one line.
"""
from __future__ import annotations

import decimal
import fractions
import inspect
import io
import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rimless
from rimless import analytic, atlas, design, errors, hybrid, params
from rimless.cli import main

ALLOWED = (rimless.GaitError, TypeError, ValueError)
PAPER = rimless.Params()


class _Opaque:
    def __repr__(self) -> str:
        return "<opaque>"


class _FloatLike:
    """Has __float__ but is no real number: must not be read as one."""

    def __float__(self) -> float:
        return 1.0


# Values no numeric argument may read: refused with an error, whatever the function.
NOT_NUMBERS = ["1.0", "", b"1", True, False, np.bool_(True), 1 + 2j, np.complex128(1j), decimal.Decimal(1),
               {}, _Opaque(), _FloatLike(), np.datetime64("2020-01-01"), np.ma.masked_array([1.0], mask=[True]),
               np.ma.masked_array([1.0, 2.0]), np.ma.masked, np.array(["a"]), np.array([1 + 1j]), [1.0, "x"],
               [[1.0], [2.0, 3.0]], slice(1), "nan", "inf"]
# Real values at the edges: each call either answers or refuses with an allowed error.
EDGES = [10**400, -10**400, 2**63, -(2**63), math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, -5e-324, 0,
         0.0, -0.0, -1, 1, 1e-300, 1e300, 2.5, np.float32(np.inf), np.float32(1.5), np.int64(-7), np.uint8(200),
         fractions.Fraction(1, 3), np.array(0.1), np.array([]), np.array([[0.1, 0.2]]), [0.1, 0.2], (0.1,),
         np.array([math.nan, 0.1]), np.full(3, 1e300), None]
OTHER = ["nonlinear", "linear", "generated", "cvodes", "deadbeat", "qbar=0.3", PAPER, (0.0, 1.0), (1.0, 0.0),
         (0, 1, 2), [math.nan, 1.0], (-1e300, 1e300), "/nonexistent.toml", Path("/dev/null")]
HOSTILE = NOT_NUMBERS + EDGES + OTHER


def _is_not_number(value: Any) -> bool:
    return any(value is v for v in NOT_NUMBERS)


# What each argument takes, as (kind, valid value). Kinds: "real" (a real scalar), "array"
# (real scalars or arrays, broadcast), "count", "counts" (step counts, broadcast), "code" (any
# integer), "model", "params", "flag", "integrator", "optional_real" (a real or None), "goal",
# "bounds", "path", "other" (checked for the escaping-exception rule only).
R, A = "real", "array"


def _spec(fn: Callable, kinds: dict[str, tuple[str, Any]], cost: str = "cheap") -> dict[str, Any]:
    return {"fn": fn, "kinds": kinds, "cost": cost}


ANALYTIC_2 = ["eta", "theta_star_tset", "steady_velocity", "F", "qbar", "multiplier", "qbar_gradient", "linear_period", "status",
              "check", "steady_velocity_nonlinear", "qbar_nonlinear", "status_nonlinear", "check_nonlinear",
              "steady_post_impact_velocity", "qbar_second_order", "basin_arrays"]
ANALYTIC_1 = ["F_coefficients", "F_min", "G", "dG_dtset", "deadbeat_u0", "deadbeat_u0_candidate"]
ANALYTIC_3 = ["step_map", "pre_impact_velocity", "step_multiplier"]
MODEL = ("model", "nonlinear")
PARAMS = ("params", None)

SPECS: dict[str, dict[str, Any]] = {
    **{f"analytic.{n}": _spec(getattr(analytic, n), {"u0": (A, 1.0), "t_set": (A, 0.1), "params": PARAMS})
       for n in ANALYTIC_2},
    **{f"analytic.{n}": _spec(getattr(analytic, n), {"t_set": (A, 0.9), "params": PARAMS}) for n in ANALYTIC_1},
    **{f"analytic.{n}": _spec(getattr(analytic, n), {"thd_plus": (A, 1.3), "u0": (A, 1.0), "t_set": (A, 0.1),
                                                     "params": PARAMS}) for n in ANALYTIC_3},
    "analytic.barrier_bounds": _spec(analytic.barrier_bounds, {"params": PARAMS}),
    "analytic.status_message": _spec(analytic.status_message, {"code": ("code", 13)}),
    "analytic.num_threads": _spec(analytic.num_threads, {}),
    "analytic.set_num_threads": _spec(analytic.set_num_threads, {"n": ("count", None)}),
    "analytic.paper_qbar": _spec(analytic.paper_qbar, {"u0": (R, 1.0), "t_set": (R, 0.1), "params": PARAMS,
                                                       "d0": (R, 0.2), "steps": ("count", 5)}),
    "analytic.paper_qbar_second_order": _spec(analytic.paper_qbar_second_order, {
        "u0": (A, 1.0), "t_set": (A, 0.1), "params": PARAMS, "d0": (A, 0.2), "steps": ("counts", 5)}),
    "analytic.basin": _spec(analytic.basin, {"u0": (R, 1.0), "t_set": (R, 0.1), "params": PARAMS}),
    "analytic.invariant_basin": _spec(analytic.invariant_basin, {
        "first": ("other", analytic.Basin(0.9, 7.0, "A", "B")), "step": ("other", lambda v: 0.5 * v + 0.6),
        "v_star": (R, 1.2)}),
    "hybrid.basin": _spec(hybrid.basin, {"u0": (R, 1.0), "t_set": (R, 0.1), "params": PARAMS,
                                         "model": ("model", "linear")}, "dear"),
    "hybrid.check": _spec(hybrid.check, {"u0": (A, 1.0), "t_set": (A, 0.1), "params": PARAMS, "model": MODEL}),
    "hybrid.status": _spec(hybrid.status, {"u0": (A, 1.0), "t_set": (A, 0.1), "params": PARAMS, "model": MODEL}),
    "hybrid.deadbeat_u0": _spec(hybrid.deadbeat_u0, {"t_set": (R, 0.9), "params": PARAMS, "model": MODEL,
                                                     "tol": (R, 1e-12), "max_iter": ("count", 20)}, "dear"),
    "hybrid.fixed_point": _spec(hybrid.fixed_point, {"u0": (A, 1.0), "t_set": (A, 0.1), "params": PARAMS,
                                                     "model": MODEL, "guess": ("optional_real", None),
                                                     "integrator": ("integrator", "generated")}),
    "hybrid.floquet_qbar": _spec(hybrid.floquet_qbar, {"u0": (A, 1.0), "t_set": (A, 0.1), "params": PARAMS,
                                                       "model": MODEL, "integrator": ("integrator", "generated")}),
    "rimless.casadi_function": _spec(rimless.casadi_function, {"name": ("casadi_name", "rimless_cg_qbar")}),
    "rimless.casadi_manifest": _spec(rimless.casadi_manifest, {}),
    "hybrid.qbar": _spec(hybrid.qbar, {"u0": (A, 1.0), "t_set": (A, 0.1), "params": PARAMS,
                                       "model": MODEL, "integrator": ("integrator", "generated")}),
    "hybrid.multiplier": _spec(hybrid.multiplier, {"u0": (A, 1.0), "t_set": (A, 0.1), "params": PARAMS,
                                                   "model": MODEL, "integrator": ("integrator", "generated")}),
    "hybrid.generated_gait": _spec(hybrid.generated_gait, {"u0": (R, 1.0), "t_set": (R, 0.1), "params": PARAMS,
                                                           "model": MODEL, "guess": ("optional_real", None)}),
    "hybrid.paper_qbar": _spec(hybrid.paper_qbar, {"u0": (R, 1.0), "t_set": (R, 0.1), "params": PARAMS,
                                                   "model": ("model", "linear"), "d0": (R, 0.2),
                                                   "steps": ("count", 2)}, "medium"),
    "hybrid.simulate": _spec(hybrid.simulate, {"thd0_plus": (R, 1.3), "u0": (R, 1.0), "t_set": (R, 0.1),
                                               "steps": ("count", 1), "params": PARAMS, "model": MODEL,
                                               "trajectory": ("flag", False)}, "medium"),
    "hybrid.step": _spec(hybrid.step, {"thd_plus": (R, 1.3), "u0": (R, 1.0), "t_set": (R, 0.1), "params": PARAMS,
                                       "model": MODEL, "multiplier": ("flag", False)}, "medium"),
    "hybrid.step_map": _spec(hybrid.step_map, {"thd_plus": (R, 1.3), "u0": (R, 1.0), "t_set": (R, 0.1),
                                               "params": PARAMS, "model": MODEL}, "medium"),
    "atlas.torque_unit": _spec(atlas.torque_unit, {"params": PARAMS}),
    "atlas.multiplier_and_status": _spec(atlas.multiplier_and_status, {
        "u0": (A, np.array([1.0, -3.0])), "t_set": (A, np.array([0.1, 0.1])), "params": ("params", PAPER),
        "model": MODEL}),
    "atlas.multiplier_map": _spec(atlas.multiplier_map, {
        "u0": (A, [0.0, 1.0]), "t_set": (A, [0.05, 0.1]), "params": PARAMS, "model": MODEL,
        "dimensionless": ("flag", False), "progress": ("flag", False), "executor": ("executor", None)}),
    "atlas.deadbeat_map": _spec(atlas.deadbeat_map, {
        "phi": (A, [0.1]), "t_set": (A, [0.9]), "params": PARAMS, "model": ("model", "linear"),
        "dimensionless": ("flag", False), "progress": ("flag", False), "max_iter": ("count", 30),
        "executor": ("executor", None)}),
    # The two-legged walkers over the slope (rimless/_slope_atlas.py): a walker's own Params, not
    # rimless.Params, so "other" for params and gait (a wrong one is a TypeError or ValueError).
    "atlas.gait_names": _spec(atlas.gait_names, {"walker": ("two_legged", "simplest_walker")}),
    "atlas.seeded_gait": _spec(atlas.seeded_gait, {"walker": ("two_legged", "simplest_walker"),
                                                   "params": ("other", None), "gait": ("other", None)}, "dear"),
    "atlas.slope_map": _spec(atlas.slope_map, {
        "walker": ("two_legged", "simplest_walker"), "slopes": (A, [0.009]), "params": ("other", None),
        "gait": ("other", None), "period_two": ("flag", False), "progress": ("flag", False),
        "executor": ("executor", None)}, "dear"),
    "design.margin_table": _spec(design.margin_table, {"model": ("model", "linear")}),
    "design.margins": _spec(design.margins, {"u0": (R, 1.0), "t_set": (R, 0.1), "params": PARAMS,
                                             "model": ("model", "linear")}),
    "design.parse_goal": _spec(design.parse_goal, {"goal": ("goal", "qbar"), "target": ("optional_real", 0.3)}),
    "design.optimize": _spec(design.optimize, {
        "params": PARAMS, "goal": ("goal", "qbar=0.3"), "model": ("model", "linear"),
        "u0_bounds": ("bounds", (-1.0, 1.0)), "t_set_bounds": ("bounds", (0.0, 1.2)),
        "target": ("optional_real", None)}, "dear"),
    "params.Params": _spec(rimless.Params, {**{n: (R, getattr(PAPER, n)) for n in params.PARAMETER_NAMES},
                                            "legs": ("other", None)}),
    "params.alias_value": _spec(params.alias_value, {"alias": ("alias", "legs"), "value": ("other", 8)}),
    "params.walker_at_slope_fraction": _spec(params.walker_at_slope_fraction, {
        "alpha": (R, math.pi / 4), "slope": (R, 0.5), "M": ("optional_real", None), "l": ("optional_real", None),
        "g": ("optional_real", None), "d": ("optional_real", None)}),
    "rimless.walkers": _spec(rimless.walkers, {}),
    "rimless.walker": _spec(rimless.walker, {"name": ("walker_name", "rimless_wheel")}),
    "params.default_params": _spec(params.default_params, {}),
    "params.resolve_params": _spec(params.resolve_params, {"params": PARAMS}),
    "params.load_params": _spec(params.load_params, {"path": ("path", params.DEFAULT_PARAMS_FILE)}),
    "params.load_experiment": _spec(params.load_experiment, {"path": ("path", params.DEFAULT_PARAMS_FILE)}),
    "params.slope_range": _spec(params.slope_range, {"alpha": (R, math.pi / 4)}),
    "params.walker": _spec(params.walker, {"alpha": (R, math.pi / 4), "slope": (R, 0.5), "M": (R, 1.0),
                                           "l": (R, 1.0), "g": (R, 1.0), "d": (R, 0.0)}),
    "errors.reasons": _spec(errors.reasons, {}),
    "rimless.include_dir": _spec(rimless.include_dir, {}),
    "rimless.library_path": _spec(rimless.library_path, {}),
    "rimless.load_params": _spec(rimless.load_params, {"path": ("path", params.DEFAULT_PARAMS_FILE)}),
    "rimless.load_experiment": _spec(rimless.load_experiment, {"path": ("path", params.DEFAULT_PARAMS_FILE)}),
}
MODULES = {"analytic": analytic, "hybrid": hybrid, "atlas": atlas, "design": design, "params": params,
           "errors": errors, "rimless": rimless}


def _public_functions(name: str, module: Any) -> set[str]:
    """The functions (and Params) a module offers: public, defined in rimless, not imported helpers."""
    own = module.__name__
    found = set()
    for attr in getattr(module, "__all__", None) or dir(module):
        value = getattr(module, attr, None)
        if attr.startswith("_") or not callable(value):
            continue
        where = getattr(value, "__module__", "") or ""
        if inspect.isclass(value):
            if value is rimless.Params and name == "params":
                found.add(f"{name}.Params")
            continue
        if name == "rimless" or where == own or where.startswith(own + "."):
            found.add(f"{name}.{attr}")
    return found


def test_the_table_covers_every_public_function():
    """Each public function of each module is in SPECS with every one of its parameters."""
    expected = set().union(*(_public_functions(n, m) for n, m in MODULES.items()))
    assert expected - set(SPECS) == set()
    for name, spec in SPECS.items():
        signature = inspect.signature(spec["fn"])
        assert list(spec["kinds"]) == list(signature.parameters), name


def _shipped_casadi_names() -> set[str]:
    manifest = rimless.casadi_manifest()
    return {n for group in ("analytic", "dynamics", "hybrid", "margins") for n in manifest[group]}


def _must_refuse(kind: str, value: Any) -> bool:
    """Whether an argument of `kind` must refuse `value` (raise, not answer)."""
    if kind in ("real", "array", "optional_real", "count"):
        if _is_not_number(value):
            return True
        if kind == "real" and (np.ndim(value) > 0 if not isinstance(value, (dict, str)) else False):
            return True                     # a scalar-only argument given an array
        if kind == "count":
            if value is None:
                return False                # set_num_threads(None): the default
            ok = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
            return not ok or value < 0
        return value is None and kind != "optional_real"
    if kind == "counts":                # step counts, broadcast: each an integer in [1, MAX_STEPS]
        if _is_not_number(value) or value is None or isinstance(value, (bool, np.bool_)):
            return True
        try:
            counts = np.asarray(value, dtype=float)
        except (TypeError, ValueError, OverflowError):
            return True
        if np.ndim(value) == 0 and not isinstance(value, (int, np.integer)):
            return True                 # a scalar count is an integer, not 5.0
        return bool(np.any(~((counts >= 1) & (counts <= 10_000) & (counts == np.floor(counts)))))
    if kind == "code":                  # any integer is a code ("unknown status" if unused)
        return not isinstance(value, (int, np.integer)) or isinstance(value, (bool, np.bool_))
    if kind == "model":
        return value not in hybrid.MODELS if isinstance(value, str) else True
    if kind == "integrator":
        return value not in hybrid.INTEGRATORS if isinstance(value, str) else True
    if kind == "params":
        return not (value is None or isinstance(value, rimless.Params))
    if kind == "flag":
        return not isinstance(value, (bool, np.bool_))
    if kind == "goal":
        return not isinstance(value, str)
    if kind == "two_legged":            # a walker whose gaits rimless.atlas seeds, by name
        from rimless._slope_atlas import GAIT_SEEDS
        return not (isinstance(value, str) and value in GAIT_SEEDS)
    if kind == "walker_name":           # a walker the library holds
        return not (isinstance(value, str) and value in rimless.walkers())
    if kind == "alias":                 # a parameter's other name
        return not (isinstance(value, str) and value in params.ALIASES)
    if kind == "casadi_name":           # a shipped Function's name
        return not (isinstance(value, str) and value in _shipped_casadi_names())
    if kind == "executor":              # None (here), or anything with a submit(fn, *args)
        return value is not None and not callable(getattr(value, "submit", None))
    return False


def _call(spec: dict[str, Any], replaced: str, value: Any) -> Any:
    kwargs = {name: v for name, (_, v) in spec["kinds"].items()}
    kwargs[replaced] = value
    if spec["fn"] is analytic.set_num_threads:
        previous = analytic.num_threads()
        try:
            return spec["fn"](**kwargs)
        finally:
            analytic.set_num_threads(previous)
    return spec["fn"](**kwargs)


def _check_outcome(name: str, spec: dict[str, Any], replaced: str, value: Any) -> None:
    kind = spec["kinds"][replaced][0]
    try:
        _call(spec, replaced, value)
    except ALLOWED:
        return
    except BaseException as exc:     # noqa: BLE001 - the point of the test
        pytest.fail(f"{name}({replaced}={value!r:.60}) let {type(exc).__name__} escape: {exc!s:.200}")
    assert not _must_refuse(kind, value), f"{name}({replaced}={value!r:.60}) silently accepted a {kind} it must refuse"


HOSTILE_VALUES = st.one_of(st.sampled_from(HOSTILE), st.floats(), st.integers(min_value=-(10**400), max_value=10**400),
                           st.text(max_size=4), st.lists(st.floats(), max_size=3))
EXAMPLES = {"cheap": 40, "medium": 12, "dear": 6}
CASES = [(name, spec) for name, spec in SPECS.items() if spec["kinds"]]


# A call that simulates draws no arbitrary integers: a valid count of 10 000 steps is a minute's walk.
SIMULATED_VALUES = st.one_of(st.sampled_from(HOSTILE), st.floats())


@pytest.mark.parametrize("name, spec", CASES, ids=[c[0] for c in CASES])
def test_one_hostile_argument_is_refused_or_answered(name, spec):
    @settings(max_examples=EXAMPLES[spec["cost"]], derandomize=True, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(replaced=st.sampled_from(list(spec["kinds"])),
           value=HOSTILE_VALUES if spec["cost"] == "cheap" else SIMULATED_VALUES)
    def run(replaced, value):
        _check_outcome(name, spec, replaced, value)
    run()


CHEAP = [(name, spec) for name, spec in CASES if spec["cost"] == "cheap"]


@pytest.mark.parametrize("name, spec", CHEAP, ids=[c[0] for c in CHEAP])
def test_every_non_number_is_refused_by_every_numeric_argument(name, spec):
    """The deterministic half, for the calls that cost no simulation: each value of NOT_NUMBERS
    in each numeric argument (the others meet them through the property test)."""
    for replaced, (kind, _) in spec["kinds"].items():
        if kind in ("real", "array", "optional_real", "count", "counts", "code"):
            for value in NOT_NUMBERS:
                _check_outcome(name, spec, replaced, value)


# ---- the cases of issue #24, each once ----------------------------------------------------------

@pytest.mark.parametrize("call, error", [
    (lambda: analytic.basin(10**400, 0.1), rimless.GaitError),
    (lambda: analytic.status_message(math.inf), TypeError),
    (lambda: analytic.status_message("13"), TypeError),
    (lambda: analytic.status_message(True), TypeError),
    (lambda: analytic.basin("1.0", 0.1), TypeError),
    (lambda: analytic.basin(True, 0.1), TypeError),
    (lambda: analytic.basin(decimal.Decimal(1), 0.1), TypeError),
    (lambda: analytic.paper_qbar("1.0", 0.1), TypeError),
    (lambda: analytic.paper_qbar(True, 0.1), TypeError),
    (lambda: analytic.paper_qbar(decimal.Decimal(1), 0.1), TypeError),
    (lambda: analytic.paper_qbar_second_order(1.0, 0.1, steps=-1), ValueError),
    (lambda: analytic.paper_qbar_second_order(1.0, 0.1, steps=2.5), TypeError),
    (lambda: analytic.paper_qbar_second_order(1.0, 0.1, steps=[5, 2.5]), ValueError),
    (lambda: analytic.qbar(np.ma.masked_array([1.0, 2.0], mask=[True, False]), 0.1), TypeError),
    (lambda: hybrid.generated_gait("1", 0.1, PAPER, "nonlinear"), TypeError),
    (lambda: hybrid.generated_gait(np.array([1.0, 2.0]), 0.1, PAPER, "nonlinear"), TypeError),
    (lambda: hybrid.generated_gait(1.0, 0.1, {}, "nonlinear"), TypeError),
    (lambda: hybrid.generated_gait(1.0, 0.1, PAPER, "nonlinear", guess="1"), TypeError),
    (lambda: hybrid.step(1.3, 1.0, 0.1, multiplier="no"), TypeError),
    (lambda: design.optimize(goal="qbar=1e300"), rimless.GaitError),
])
def test_the_issues_cases_are_refused(call, error):
    with pytest.raises(error) as err:
        call()
    assert type(err.value) in (rimless.GaitError, TypeError, ValueError)


def test_zero_division_and_overflow_cases_now_answer_or_refuse():
    with pytest.raises(rimless.GaitError) as err:
        analytic.paper_qbar(1.0, 0.1, steps=60)
    assert err.value.reason == "INITIAL_ERROR_UNRESOLVED"
    d = design.optimize(model="nonlinear", t_set_bounds=(0, 8))      # was an OverflowError
    assert d.status == "OK" and 0 <= d.t_set <= 8
    code, gait = hybrid.generated_gait(math.nan, 0.1, None, "nonlinear")
    assert analytic._STATUS_NAMES[code] == "NONFINITE_INPUT" and set(gait) == set(hybrid.GAIT_FIELDS)


def test_masked_arrays_can_be_filled_with_nan_instead():
    masked = np.ma.masked_array([1.0, 2.0], mask=[True, False])
    values = analytic.qbar(np.ma.filled(masked, np.nan), 0.1)
    assert math.isnan(values[0]) and values[1] == analytic.qbar(2.0, 0.1)


# ---- Eq. (51) beyond the resolution ---------------------------------------------------------------

@pytest.mark.parametrize("paper_qbar", [analytic.paper_qbar,
                                        lambda *a, **k: hybrid.paper_qbar(*a, model="linear", **k),
                                        hybrid.paper_qbar], ids=["closed form", "linear", "nonlinear"])
def test_eq51_is_refused_where_the_error_reaches_the_resolution(paper_qbar):
    """At the paper's point the error shrinks by cos α Q̄ ≈ 0.54 a step: from d0 = 0.2 rad/s it is
    3.0e-6 rad/s after 18 steps, below 1e-6 ω = 3.13e-6 rad/s. 18 steps answer near (47)'s 0.7608;
    19 and 60 (which gave 0.00626 with per-step values from -45.6 to 4.4) are refused."""
    mean, per_step = paper_qbar(1.0, 0.1, steps=18)
    assert per_step.shape == (18,) and abs(mean - 0.7608) < 0.01 and np.all(np.abs(per_step - 0.76) < 0.03)
    for steps in (19, 60, 10000):
        with pytest.raises(rimless.GaitError, match="after 18 steps") as err:
            paper_qbar(1.0, 0.1, steps=steps)
        assert err.value.reason == "INITIAL_ERROR_UNRESOLVED"


def test_a_smaller_d0_is_resolved_for_fewer_steps():
    analytic.paper_qbar(1.0, 0.1, d0=1e-4, steps=6)
    with pytest.raises(rimless.GaitError, match="after 6 steps"):
        analytic.paper_qbar(1.0, 0.1, d0=1e-4, steps=7)


def _gate(root: Path, path: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "report.check_params", str(path)], cwd=root, capture_output=True,
                          text=True, timeout=600, check=False)


@pytest.mark.parametrize("steps, after", [(60, 18), (10000, 18), (7, 6)])
def test_the_params_gate_refuses_unresolvable_steps_in_one_line(root, tmp_path, steps, after):
    """steps = 10000 ran past 300 s in the gate; it is refused at the first unresolved step. 7 steps
    pass at d0 = 0.2 but not at the report's smallest d0, 1e-4 rad/s, which the gate runs too."""
    text = (root / "params" / "paper.toml").read_text(encoding="utf-8")
    path = tmp_path / "steps.toml"
    path.write_text(text.replace("steps = 5 ", f"steps = {steps} "), encoding="utf-8")
    proc = _gate(root, path)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert proc.stderr.rstrip().endswith("[INITIAL_ERROR_UNRESOLVED]") and f"after {after} steps" in proc.stderr


def test_the_params_gate_refuses_a_negative_initial_error(root, tmp_path):
    text = (root / "params" / "paper.toml").read_text(encoding="utf-8")
    path = tmp_path / "negative.toml"
    path.write_text(text.replace("initial_error = 0.2 ", "initial_error = -0.2 "), encoding="utf-8")
    proc = _gate(root, path)
    assert proc.returncode == 2 and proc.stderr.rstrip().endswith("[PARAMS_FILE]"), proc.stderr


# ---- the CLI ------------------------------------------------------------------------------------

def _cli(capsys, argv: list[str]) -> tuple[int, str, str]:
    try:
        code = main(argv)
    except SystemExit as exc:          # argparse's --help and --version
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def _assert_cli_outcome(code: int, out: str, err: str, argv: list[str]) -> None:
    assert code in (0, 2), (argv, code, err)
    assert "Traceback" not in err and "Traceback" not in out, (argv, err)
    if code == 2:
        assert err.count("\n") == 1 and err.startswith("rimless: "), (argv, err)
    if "--json" in argv and out.strip() and code in (0, 2):
        assert "Infinity" not in out and "NaN" not in out, (argv, out)
        json.loads(out.splitlines()[-1] if code == 2 else out)


VALUE_TOKENS = ["1", "0.1", "-2", "0", "-0", "nan", "inf", "-inf", "1e400", "1e-400", "1e300", "x", "", "0x10",
                "1:2:3", "-1:1:3", "1:2:0", "1:2:-1", "1:2:1e9", "1:2:2.5", "nan:1:2", "::", "1:2", "0:0.68:2",
                "٣", "1_0", " 1", "1e", "--", "-", "True"]
OPTION_TOKENS = [[], ["--json"], ["--model", "linear"], ["--model", "nonlinear"], ["--model", "bogus"],
                 ["--phi", "0.5"], ["--phi", "nan"], ["--M", "1e400"], ["--M", "-1"], ["--legs", "3"],
                 ["--legs", "99999999999999999999"], ["--legs", "x"], ["--alpha", "2"], ["--d", "0.1"],
                 ["--params", "/nonexistent.toml"], ["--params", "/dev/null"], ["--no-progress"],
                 ["--points", "/nonexistent.csv"]]
COMMANDS = ["qbar", "check", "floquet", "fixed-point", "deadbeat"]


@settings(max_examples=60, derandomize=True, deadline=None, database=None, suppress_health_check=list(HealthCheck))
@given(command=st.sampled_from(COMMANDS), values=st.lists(st.sampled_from(VALUE_TOKENS), max_size=3),
       options=st.lists(st.sampled_from(OPTION_TOKENS), max_size=2))
def test_cli_hostile_arguments_exit_0_or_2_with_one_line(capsys, command, values, options):
    argv = [command, *values, *(t for o in options for t in o)]
    if command == "deadbeat" and "nonlinear" in argv:
        argv = [t for t in argv if t != "nonlinear"] + ["--model", "linear"]   # keep simulator Newton out
    _assert_cli_outcome(*_cli(capsys, argv), argv)


DESIGN_ARGS = [["--goal", "qbar=1e300"], ["--goal", "qbar=nan"], ["--goal", "speed=-1"], ["--goal", "speed=1e300"],
               ["--goal", "bogus"], ["--goal", "qbar"], ["--u0-bounds", "1:-1"], ["--u0-bounds", "nan:1"],
               ["--t-set-bounds", "-1:1"], ["--t-set-bounds", "0:1e300"], ["--u0-bounds", "x"], ["--json"],
               ["--goal", "qbar=0.3", "--json"], ["--goal", "speed=1e300", "--json"]]


@pytest.mark.parametrize("args", DESIGN_ARGS, ids=" ".join)
def test_cli_design_hostile_arguments(capsys, args):
    argv = ["design", *args]
    _assert_cli_outcome(*_cli(capsys, argv), argv)


def test_cli_json_has_no_infinity(capsys):
    """JSON has no NaN or infinity: every non-finite number is null (an unbounded basin end too)."""
    from rimless import cli
    assert cli._json({"a": math.inf, "b": [math.nan, -math.inf, 1.5], "c": {"d": math.inf}}) == (
        '{"a": null, "b": [null, null, 1.5], "c": {"d": null}}')
    code, out, _ = _cli(capsys, ["qbar", "-1:1:3", "inf", "--json"])
    rows = json.loads(out)
    assert code == 0 and [r["t_set"] for r in rows] == [None] * 3 and "Infinity" not in out
    assert [r["reason"] for r in rows] == ["NONFINITE_INPUT"] * 3
    code, out, _ = _cli(capsys, ["fixed-point", "-1:1:2", "inf", "--json"])
    assert code == 0 and "Infinity" not in out and all(r["t_set"] is None for r in json.loads(out))


def test_the_array_sweep_writes_what_the_row_by_row_writer_wrote(monkeypatch):
    """The fast writer of array sweeps gives the text the generic row writer gives, in any chunks."""
    from rimless import cli
    command = cli._commands(PAPER, "linear")["qbar"]
    points, _ = cli._points(cli.parser().parse_args(["qbar", "-3:2:7", "0:0.8:5"]), command.inputs)
    for as_json in (False, True):
        fast, chunked, slow = io.StringIO(), io.StringIO(), io.StringIO()
        table = command.table(points)
        cli._write_table(iter([table]), as_json, fast)
        with monkeypatch.context() as m:
            m.setattr(cli, "SWEEP_CHUNK", 4)
            m.setattr(cli, "TABLE_CHUNK", 3)
            cli._write_table(command.tables(points), as_json, chunked)
        rows = ({k: (str(v[i]) if k == "reason" else float(v[i])) for k, v in table.items()}
                for i in range(len(table["reason"])))
        cli._write(rows, True, as_json, command.fields, slow)
        assert fast.getvalue() == chunked.getvalue() == slow.getvalue()
        assert fast.getvalue().count("nan" if not as_json else "null") > 0


def test_cli_deep_toml_big_csv_and_full_stdout_are_one_line(tmp_path):
    deep = tmp_path / "deep.toml"
    deep.write_text("[model]\nM = " + "[" * 5000 + "]" * 5000 + "\n", encoding="utf-8")
    big = tmp_path / "big.csv"
    big.write_text("u0,t_set\n" + "1" * 200_000 + ",0.1\n", encoding="utf-8")
    cases = [(["qbar", "1", "0.1", "--params", str(deep)], "PARAMS_FILE", None),
             (["qbar", "--points", str(big)], "USAGE", None),
             (["qbar", "1", "0.1"], "OUTPUT", "/dev/full"),
             (["qbar", "-1:1:50000", "0.1"], "OUTPUT", "/dev/full"),
             (["fixed-point", "1", "0.1", "--json"], "OUTPUT", "/dev/full")]
    for args, reason, stdout in cases:
        if stdout:
            with open(stdout, "w") as sink:
                proc = subprocess.run([sys.executable, "-m", "rimless", *args], stdout=sink, stderr=subprocess.PIPE,
                                      text=True, timeout=600, check=False)
        else:
            proc = subprocess.run([sys.executable, "-m", "rimless", *args], capture_output=True, text=True,
                                  timeout=600, check=False)
        assert proc.returncode == 2, (args, proc.stderr)
        assert proc.stderr.count("\n") == 1 and proc.stderr.startswith(f"rimless: {reason}: "), (args, proc.stderr)


# ---- Ctrl-C -----------------------------------------------------------------------------------------
# Each case runs a workload that does not end by itself (a sweep of millions of simulated points,
# or a loop of long calls), waits for it to say it has started, sends SIGINT, and requires exit
# 130 with one line on stderr. The wait is generous (a hang is the failure, not slowness); the
# measured latencies are in the report of issue #24 (0.02 to 0.4 s).

LOOP = textwrap.dedent("""
    import sys
    import numpy as np
    import rimless
    from rimless import analytic, atlas, design, hybrid
    from rimless.cli import main
    work = {{
        "floquet_qbar": lambda: hybrid.floquet_qbar(1e6, 0.1),
        "fixed_point_cvodes": lambda: hybrid.fixed_point(1.0, 0.1, integrator="cvodes"),
        "paper_qbar": lambda: hybrid.paper_qbar(1.0, 0.1, steps=18),
        "basin": lambda: hybrid.basin(1.0, 0.1),
        "deadbeat": lambda: hybrid.deadbeat_u0(0.9),
        "atlas": lambda: atlas.multiplier_map(np.linspace(-4, 4, 40), np.linspace(0, 0.68, 40)),
        "design": lambda: design.optimize(model="nonlinear", goal="speed=0.7"),
        "cli design": lambda: main(["design", "--model", "nonlinear", "--goal", "speed=0.7"]),
    }}[{what!r}]
    warm = {{"floquet_qbar": lambda: hybrid.step(1.3, 1.0, 0.1)}}.get({what!r}, work)
    try:
        warm()                             # builds what the calls need
    except rimless.GaitError:
        pass
    print(flush=True)                      # after whatever the first call printed
    print("started", flush=True)
    while True:
        try:
            result = work()
        except rimless.GaitError:
            continue
        if isinstance(result, int) and result == 130:   # the CLI's own answer to Ctrl-C
            sys.exit(130)
""")
STREAMS = {
    "cli floquet sweep": ["floquet", "-4:4:3000", "0:0.68:3000"],
    "cli fixed-point sweep": ["fixed-point", "-4:4:3000", "0:0.68:3000"],
    "cli deadbeat sweep": ["deadbeat", "0.1:1.0:1000000", "--model", "nonlinear"],
    "cli qbar sweep": ["qbar", "-1:2:2000", "0.05:0.3:2000"],
}
# (The CLI's scalar floquet runs the call of "floquet_qbar" through the path of "cli design".)
LOOPS = ["floquet_qbar", "fixed_point_cvodes", "paper_qbar", "basin", "deadbeat", "atlas", "design", "cli design"]


def _interrupt(cmd: list[str], started: str | None = None) -> tuple[int, str]:
    """Run cmd, wait for its line `started` (any first line if None), send SIGINT: (status, stderr)."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "RIMLESS_NUM_THREADS": "1"})
    try:
        assert proc.stdout is not None
        while True:                                    # until the work has started
            line = proc.stdout.readline()
            assert line, proc.stderr.read() if proc.stderr else ""
            if started is None or line.rstrip("\n") == started:
                break
        if started is not None:
            # "started" is printed between two calls of the loop: a moment later the next call is
            # under way (each lasts a second or more), so the interrupt lands inside one.
            time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return proc.returncode, err


@pytest.mark.parametrize("what", LOOPS)
def test_ctrl_c_stops_a_python_call(what):
    code, err = _interrupt([sys.executable, "-c", LOOP.format(what=what)], started="started")
    if what.startswith("cli"):      # the loop's earlier refusals, each one line, then the interrupt's
        assert code == 130 and err.splitlines()[-1] == "rimless: INTERRUPTED: stopped by Ctrl-C (SIGINT)", err
        assert all(line.startswith("rimless: ") for line in err.splitlines()), err
    else:       # KeyboardInterrupt, untouched: Python's exit status for it and its traceback
        assert code in (1, -signal.SIGINT, 130) and err.rstrip().endswith("KeyboardInterrupt"), (code, err)
        # (No GaitError raised on the way, chained or not: a traceback's source lines may name one.)
        assert "rimless.errors.GaitError:" not in err and "rhs failed" not in err, err


QUIET_HANDLER = textwrap.dedent("""
    import os, signal, threading
    from rimless import hybrid
    def walk():
        return [hybrid.fixed_point(1.0, 0.1 + 1e-3 * k, integrator="cvodes") for k in range(40)]
    quiet = walk()                          # about a second of CVODES, uninterrupted
    seen = []
    signal.signal(signal.SIGINT, lambda signum, frame: seen.append(signum))
    threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGINT)).start()
    print(walk() == quiet, seen == [signal.SIGINT], signal.getsignal(signal.SIGINT).__name__)
""")


def test_a_handler_that_raises_nothing_changes_nothing():
    """SIGINT with the caller's own handler, which only records it: the call answers as it would
    have (the guard records only what a handler raises), and the caller's handler is back after."""
    proc = subprocess.run([sys.executable, "-c", QUIET_HANDLER], capture_output=True, text=True, timeout=600,
                          check=False)
    assert proc.returncode == 0 and proc.stdout == "True True <lambda>\n" and proc.stderr == "", proc


@pytest.mark.parametrize("what", list(STREAMS))
def test_ctrl_c_stops_every_long_cli_command_with_exit_130(what):
    code, err = _interrupt([sys.executable, "-m", "rimless", *STREAMS[what]])
    assert code == 130 and err == "rimless: INTERRUPTED: stopped by Ctrl-C (SIGINT)\n", (code, err)
