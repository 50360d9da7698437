"""The walker protocol (issue #26): every walker of rimless.walkers() answers `gait`, `gaits`,
`step_map` and `simulate` with one `rimless.Gait`. The walkers are parametrised from
rimless.walkers(), and each one's inputs come from its own data (`Walker.nominal_inputs`, the
paper's control for a walker with inputs), never from a table keyed by names here."""
from __future__ import annotations

import dataclasses
import math
import pickle
import tomllib
from pathlib import Path

import pytest

import rimless
from rimless.gait import Gait, InputValues
from verify import two_legged_scipy as ref

ROOT = Path(__file__).resolve().parents[1]

WALKERS = rimless.walkers()
# A step from the gait returns to it: the bound. Measured 1.5e-13 to 8e-13 (the generated
# routes against CVODES's or the wheel's one step).
RETURNS_TO_GAIT = 1e-8
# Bhounsule's table is printed to 12-15 digits; its stable eigenvalue pair is 3.5e-12 from the
# 20-digit values (verify/two_legged_scipy.HIGH_PRECISION): ten digits of every number.
TABLE_DIGITS = 1e-10


def _routes(name):
    """(walker, model) for every variant a walker declares."""
    return [(name, model) for model in rimless.walker(name).variants]


def _distance(a, b) -> float:
    return max(abs(x - y) for x, y in zip(a, b, strict=True))


@pytest.mark.parametrize("name", WALKERS)
def test_every_walker_gives_a_gait_that_its_step_map_keeps(name):
    w = rimless.walker(name)
    g = w.gait(**w.nominal_inputs)
    assert isinstance(g, Gait)
    assert (g.walker, g.name, g.model) == (name, w.gait_names[0], w.variants[0])
    assert g.inputs == dict(w.nominal_inputs) and tuple(g.inputs) == w.inputs
    assert g.params == w.Params() and len(g.state) == len(w.state)
    after, period = w.step_map(g.state, **w.nominal_inputs)
    assert _distance(after, g.state) <= RETURNS_TO_GAIT
    assert abs(period - g.period) <= RETURNS_TO_GAIT
    assert g.multiplier == (g.eigenvalues[0].real if g.eigenvalues[0].imag == 0 else g.eigenvalues[0])
    assert g.stable == (abs(g.eigenvalues[0]) < 1)
    assert list(g.eigenvalues) == sorted(g.eigenvalues, key=lambda e: -abs(e))


@pytest.mark.parametrize("name, model", [pair for name in WALKERS for pair in _routes(name)])
def test_every_variant_has_a_route(name, model):
    """Each declared variant: its gait, and one step from it back to it."""
    w = rimless.walker(name)
    g = w.gait(model=model, **w.nominal_inputs)
    assert g.model == model and len(g.state) == len(w.state_of(model))
    after, period = w.step_map(g.state, model=model, **w.nominal_inputs)
    assert _distance(after, g.state) <= RETURNS_TO_GAIT and abs(period - g.period) <= RETURNS_TO_GAIT


def test_the_wheels_multiplier_is_cos_alpha_qbar():
    w = rimless.walker("rimless_wheel")
    g = w.gait(u0=1.0, t_set=0.1)
    assert abs(g.multiplier - math.cos(w.Params().alpha) * rimless.hybrid.qbar(1.0, 0.1)) <= 1e-12
    assert g.qbar == rimless.hybrid.qbar(1.0, 0.1)
    # The impact resets the stance angle whatever the state: the return map's other eigenvalue is 0.
    assert g.eigenvalues[1] == 0 and g.state[0] == pytest.approx(-w.Params().alpha / 2 + w.Params().phi, abs=1e-15)
    assert g.state[1] == rimless.hybrid.fixed_point(1.0, 0.1).thd_plus


@pytest.mark.parametrize("gait, state, eigenvalues", [
    ("long", ref.BHOUNSULE_STABLE_STATE, ref.BHOUNSULE_STABLE_EIGS),
    ("short", ref.BHOUNSULE_UNSTABLE_STATE, ref.BHOUNSULE_UNSTABLE_EIGS)])
def test_simplest_walker_against_bhounsules_table(gait, state, eigenvalues):
    w = rimless.walker("simplest_walker")
    g = w.gait(w.Params(gamma=ref.BHOUNSULE_GAMMA), name=gait)
    assert g.name == gait and g.qbar is None
    assert _distance(g.state, state) <= TABLE_DIGITS
    for e in eigenvalues:
        assert min(abs(found - e) for found in g.eigenvalues) <= TABLE_DIGITS, g.eigenvalues
    assert g.stable == (gait == "long")


def test_compass_gait_period():
    """Goswami's walker at 3 degrees: 0.7343463912 s, the issue's figure, which is verify/'s
    hand-typed SciPy model's period (two_legged_scipy.compass_fixed_point) to ten digits."""
    g = rimless.walker("compass_gait").gait()
    assert abs(g.period - 0.7343463912) <= 1e-9 and g.stable
    assert abs(g.period - ref.compass_fixed_point().period) <= 1e-9


def test_compass_posture_eigenvalue():
    """0.77794154 = cos(alpha) Q̄ at u0 = 2 N m, T_set = 0.1 s (the zero dynamics, the default
    variant), and an eigenvalue of the four-state walker's return map too."""
    from verify import compass_posture_scipy
    w = rimless.walker("compass_posture")
    g = w.gait(u0=2.0, t_set=0.1)
    assert abs(g.multiplier - 0.77794154) <= 5e-9
    # The independent source: the hand-typed SciPy biped's dominant eigenvalue, to 1e-9.
    typed = compass_posture_scipy.fixed_point(2.0, 0.1)
    assert abs(g.multiplier - typed.eigenvalues[0].real) <= 1e-9
    assert abs(g.multiplier - math.cos(w.Params().alpha) * g.qbar) <= 1e-12
    full = w.gait(u0=2.0, t_set=0.1, model="full")
    assert len(full.state) == 4 and min(abs(e - 0.77794154) for e in full.eigenvalues) <= 5e-9


def test_inputs_are_read_from_the_manifests():
    assert rimless.walker("rimless_wheel").inputs == ("u0", "t_set")
    assert rimless.walker("compass_posture").inputs == ("u0", "t_set")
    for name in WALKERS:
        w = rimless.walker(name)
        if w.capabilities.get("hybrid_n"):   # its [schedule]'s inputs, none for a passive walker
            schedule = tomllib.loads((ROOT / "walkers" / name / "walker.toml").read_text()).get("schedule", {})
            assert w.inputs == tuple(schedule.get("inputs", ()))
            assert w.inputs or w.nominal_inputs == {}
        else:   # the inputs of its Q̄ function, its own or the wheel's through the proved map
            assert w.inputs == tuple(rimless.walker("rimless_wheel").functions["qbar"].__signature__.parameters)[:2]


@pytest.mark.parametrize("name", WALKERS)
def test_gaits_are_named_and_the_stable_ones_first(name):
    w = rimless.walker(name)
    gaits = w.gaits(**w.nominal_inputs)
    assert gaits and {g.name for g in gaits} <= set(w.gait_names)
    for stable in (True, False):   # within the stable and the unstable ones, the walker's order
        names = [g.name for g in gaits if g.stable == stable]
        assert names == sorted(names, key=w.gait_names.index)
    assert [g.stable for g in gaits] == sorted((g.stable for g in gaits), reverse=True)
    for g in gaits:
        assert g == w.gait(name=g.name, **w.nominal_inputs)


def test_the_simplest_walkers_two_gaits():
    gaits = rimless.walker("simplest_walker").gaits()
    assert [(g.name, g.stable) for g in gaits] == [("long", True), ("short", False)]
    assert _distance(gaits[0].state, gaits[1].state) > 1e-3


def test_a_guess_starts_newton():
    w = rimless.walker("simplest_walker")
    g = w.gait(guess=ref.BHOUNSULE_UNSTABLE_STATE)
    assert g.name == "guess" and _distance(g.state, ref.BHOUNSULE_UNSTABLE_STATE) <= TABLE_DIGITS
    assert w.gait(guess=ref.BHOUNSULE_UNSTABLE_STATE, name="mine").name == "mine"
    wheel = rimless.walker("rimless_wheel")
    main = wheel.gait(u0=1.0, t_set=0.1)
    near = wheel.gait(guess=(main.state[0], 1.3), u0=1.0, t_set=0.1)
    assert abs(near.state[1] - main.state[1]) <= 1e-10
    with pytest.raises(ValueError, match="impact posture"):
        wheel.gait(guess=(0.0, 1.3), u0=1.0, t_set=0.1)


@pytest.mark.parametrize("name", WALKERS)
def test_simulate_walks_to_a_stable_gait(name):
    """From the gait with its last velocity moved by 1e-3, each state just after an impact, the
    distance to the gait shrinking as |λ| a step (every walker's main gait is stable at its nominal
    inputs): after eight steps below 2 |λ|^8 of the start's (2: room for the faster modes'
    transient; |λ|^8 is 0.13 at the slowest walker, compass_posture's 0.774)."""
    w = rimless.walker(name)
    g = w.gait(**w.nominal_inputs)
    assert g.stable
    start = (*g.state[:-1], g.state[-1] + 1e-3)
    walk = w.simulate(start, 8, **w.nominal_inputs)
    assert len(walk) == 8 and all(len(s) == len(w.state) for s in walk)
    assert _distance(walk[-1], g.state) < 2 * abs(g.multiplier) ** 8 * _distance(start, g.state)
    assert walk[0] == w.step_map(start, **w.nominal_inputs)[0]


def test_simulate_raises_the_falls_reason():
    wheel = rimless.walker("rimless_wheel")
    theta = wheel.gait(u0=1.0, t_set=0.1).state[0]
    with pytest.raises(rimless.GaitError, match="step 1 of 3") as fall:
        wheel.simulate((theta, 0.05), 3, u0=1.0, t_set=0.1)
    assert fall.value.reason == "STEP_NO_REVERSAL_TORQUE_PHASE"
    with pytest.raises(rimless.GaitError, match="step 1 of 3") as fall:
        rimless.walker("simplest_walker").simulate((0.2, -0.8, 0.4, 0.5), 3)
    assert fall.value.reason == "FALLS_FORWARD"


def test_wrong_inputs_are_refused_by_name():
    wheel, simplest = rimless.walker("rimless_wheel"), rimless.walker("simplest_walker")
    with pytest.raises(TypeError, match="missing t_set"):
        wheel.gait(u0=1.0)
    with pytest.raises(TypeError, match="takes no input 'gamma'"):
        wheel.gait(u0=1.0, t_set=0.1, gamma=0.009)
    with pytest.raises(TypeError, match="passive: it takes no inputs"):
        simplest.gait(u0=1.0, t_set=0.1)
    with pytest.raises(TypeError, match="missing u0, t_set"):
        wheel.step_map((0.0, 1.0))
    with pytest.raises(rimless.GaitError) as nan:
        wheel.gait(u0=math.nan, t_set=0.1)
    assert nan.value.reason == "NONFINITE_INPUT"
    with pytest.raises(TypeError, match="SimplestWalkerParams"):
        simplest.gait(rimless.Params())
    with pytest.raises(ValueError, match="names no gait 'medium'"):
        simplest.gait(name="medium")
    with pytest.raises(ValueError, match="no variant 'full'"):
        wheel.gait(model="full", u0=1.0, t_set=0.1)
    with pytest.raises(ValueError, match="between 1 and 10000"):
        wheel.simulate((0.0, 1.0), 0, u0=1.0, t_set=0.1)


def test_no_gait_is_a_gait_error():
    with pytest.raises(rimless.GaitError):
        rimless.walker("rimless_wheel").gait(u0=-5.0, t_set=0.1)
    assert rimless.walker("rimless_wheel").gaits(u0=-5.0, t_set=0.1) == []


@pytest.mark.parametrize("name", WALKERS)
def test_walkers_pickle_by_name(name):
    w = rimless.walker(name)
    assert pickle.loads(pickle.dumps(w)) is w


@pytest.mark.parametrize("name", WALKERS)
def test_gaits_pickle_compare_and_print(name):
    w = rimless.walker(name)
    g = w.gait(**w.nominal_inputs)
    assert repr(g).startswith(f"Gait(walker={name!r}, name={g.name!r}") and "multiplier=" in repr(g)
    assert g == w.gait(**w.nominal_inputs)
    assert g != dataclasses.replace(g, name="other") and g != dataclasses.replace(g, period=g.period * 2)
    back = pickle.loads(pickle.dumps(g))
    assert back == g and back.multiplier == g.multiplier and back.stable == g.stable
    assert hash(back) == hash(g)


def test_gait_checks_its_fields():
    good = {"walker": "w", "name": "n", "params": None, "inputs": {}, "model": "m", "state": (0.0, 1.0),
            "period": 1.0, "eigenvalues": (0.5, -0.9)}
    g = Gait(**good)
    assert g.eigenvalues == (-0.9 + 0j, 0.5 + 0j) and g.multiplier == -0.9 and g.stable
    assert Gait(**{**good, "eigenvalues": (1.5j, 0.1)}).multiplier == 1.5j
    assert not Gait(**{**good, "eigenvalues": (1.0,)}).stable
    for bad in ({"state": (math.nan, 1.0)}, {"state": ()}, {"period": 0.0}, {"period": math.inf},
                {"eigenvalues": ()}, {"eigenvalues": (math.nan,)}):
        with pytest.raises(ValueError):
            Gait(**{**good, **bad})
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.period = 2.0   # type: ignore[misc]


def test_input_values_are_an_immutable_mapping():
    v = InputValues({"u0": 1, "t_set": 0.1})
    assert list(v) == ["u0", "t_set"] and v["u0"] == 1.0 and v == {"u0": 1.0, "t_set": 0.1}
    assert v != {"u0": 1.0} and hash(v) == hash(InputValues({"u0": 1.0, "t_set": 0.1}))
    assert pickle.loads(pickle.dumps(v)) == v and repr(v) == "{'u0': 1.0, 't_set': 0.1}"
    with pytest.raises(KeyError):
        v["phi"]
    with pytest.raises(AttributeError):
        v.x = 1   # type: ignore[attr-defined]


def test_the_simulators_gaits_are_gaits():
    """The old gait types are rimless.Gait: the n-state simulator's (its NStateGait an alias that
    warns), the posture's PostureGait a Gait with what the posture adds, the slope map's seeded gait
    named by its seed."""
    simplest = rimless.walker("simplest_walker")
    g = simplest.hybrid.fixed_point(ref.BHOUNSULE_STABLE_STATE)
    assert isinstance(g, Gait) and (g.walker, g.name, g.model, g.inputs) == ("simplest_walker", "guess", "passive", {})
    assert g.state == simplest.gait(guess=ref.BHOUNSULE_STABLE_STATE).state
    from rimless import _nstate
    with pytest.warns(DeprecationWarning, match="rimless.Gait"):
        assert _nstate.NStateGait is Gait
    linear = rimless.walker("compass_gait").hybrid.variant("linear").fixed_point((-0.22, 0.32, 1.09, 0.38))
    assert linear.model == "linear"
    seeded = rimless.atlas.seeded_gait("simplest_walker", gait="short")
    assert seeded.name == "short" and seeded == simplest.gait(name="short")
    posture = rimless.walker("compass_posture")
    full = posture.hybrid.fixed_point(2.0, 0.1)
    assert isinstance(full, Gait) and (full.name, full.model, full.inputs) == ("period_one", "full", {"u0": 2.0, "t_set": 0.1})
    assert full.impact == "constrained" and full.thd_minus > full.state[2] and full.qbar == posture.gait(
        model="full", u0=2.0, t_set=0.1).qbar
    assert repr(full).startswith("PostureGait(walker='compass_posture'")


def test_the_reduced_walkers_closed_forms_take_params_by_position():
    """compass_posture's analytic.qbar(u0, t_set, params), as the wheel's takes it."""
    w = rimless.walker("compass_posture")
    p = w.Params(alpha=0.45)
    assert w.analytic.qbar(2.0, 0.1, p) == w.analytic.qbar(2.0, 0.1, params=p) != w.analytic.qbar(2.0, 0.1)
    assert rimless.walker("rimless_wheel").functions["qbar"](1.0, 0.1, rimless.Params(phi=0.12)) == \
        rimless.analytic.qbar(1.0, 0.1, rimless.Params(phi=0.12))
    with pytest.raises(TypeError, match="got 3 and params"):
        w.analytic.qbar(2.0, 0.1, p, params=p)
    with pytest.raises(TypeError, match="unexpected keyword argument 'u0'"):
        w.analytic.qbar(2.0, 0.1, u0=p)


# ---- the analyses the facade binds (rimless._facade) ------------------------------------------

def test_each_analysis_is_what_the_walker_declares():
    """The wheel's atlas and design are its own fast paths (capabilities atlas, design);
    compass_posture's are the wheel's through its declared map; a passive walker has none, and says
    which three ways there were."""
    wheel, posture = rimless.walker("rimless_wheel"), rimless.walker("compass_posture")
    assert wheel.atlas is rimless.atlas and wheel.design is rimless.design
    assert posture.reduction is not None and posture.reduction.target == "rimless_wheel"
    assert sorted(n for n in vars(posture.atlas) if not n.startswith("_")) == ["multiplier_map"]
    equivalent = posture.reduction.params(posture.Params(alpha=0.45))
    assert isinstance(equivalent, rimless.Params) and equivalent.alpha == pytest.approx(0.45, abs=1e-15)
    got = posture.atlas.multiplier_map([2.0], [0.1], posture.Params(alpha=0.45))
    assert got.value[0, 0] == rimless.atlas.multiplier_map([2.0], [0.1], equivalent).value[0, 0]
    for name in ("simplest_walker", "compass_gait"):
        with pytest.raises(ValueError, match="no atlas analysis: no capability 'atlas', no parameter map"):
            rimless.walker(name).analysis("atlas")
    with pytest.raises(ValueError, match="analysis must be one of"):
        wheel.analysis("basin")
    assert isinstance(wheel, rimless._walkers.Walker) and pickle.loads(pickle.dumps(posture)) is posture


def test_a_walker_with_inputs_and_no_analysis_of_its_own_gets_the_protocols():
    """compass_posture without its map is a walker with inputs and no atlas or design: it gets the
    ones written over the protocol, and they agree with the wheel's through the map (λ = cos α Q̄
    at each point; the deadbeat torque of the wheel's design, an NLP, from a compass search)."""
    posture = rimless.walker("compass_posture")
    bare = dataclasses.replace(posture, reduction=None)
    from rimless._gait_map import ProtocolAtlas
    from rimless._input_design import ProtocolDesign
    assert isinstance(bare.atlas, ProtocolAtlas) and isinstance(bare.design, ProtocolDesign)
    u0, t_set = [-1.0, 2.0], [0.1, 0.2]
    generic = bare.atlas.multiplier_map(u0, t_set)
    wheel_map = posture.atlas.multiplier_map(u0, t_set, model="nonlinear")
    cos_alpha = math.cos(posture.reduction.params(None).alpha)
    assert generic.names == ("u0", "t_set") and (generic.reason == "OK").all()
    assert abs(generic.multiplier - cos_alpha * wheel_map.value).max() < 1e-12
    deadbeat = posture.design.optimize(goal="deadbeat", model="nonlinear", u0_bounds=(-10.0, 10.0))
    found = bare.design.optimize(bounds={"u0": (-10.0, 10.0)}, t_set=deadbeat.t_set)
    assert isinstance(found, Gait) and abs(found.multiplier) < 1e-8
    assert found.inputs["u0"] == pytest.approx(deadbeat.u0, abs=1e-6) and found.inputs["t_set"] == deadbeat.t_set


def test_the_protocols_design_refuses_bad_bounds_by_name():
    design = rimless.walker("rimless_wheel").analysis("design")
    from rimless._input_design import least_multiplier
    w = rimless.walker("rimless_wheel")
    assert design is rimless.design
    with pytest.raises(ValueError, match="not an input of the walker"):
        least_multiplier(w, {"phi": (0.0, 0.1)}, t_set=0.1)
    with pytest.raises(ValueError, match="low < high"):
        least_multiplier(w, {"u0": (1.0, 0.0)}, t_set=0.1)
    with pytest.raises(ValueError, match="one or two"):
        least_multiplier(w, {}, t_set=0.1)
    with pytest.raises(TypeError, match="needs the inputs"):
        least_multiplier(w, {"u0": (0.0, 1.0)})
    with pytest.raises(rimless.GaitError) as info:      # every gait of the box falls back
        least_multiplier(w, {"u0": (-40.0, -30.0)}, t_set=0.1, grid=3)
    assert info.value.reason == "GOAL_UNREACHED"


def test_the_analyses_over_the_protocol_are_the_walkers_methods():
    """`w.gait_map(axes, **inputs)` is rimless._gait_map.gait_map of the walker itself."""
    w = rimless.walker("compass_posture")
    m = w.gait_map({"u0": [2.0, 1.0]}, t_set=0.1)
    assert (m.walker, m.names, m.reason.tolist()) == ("compass_posture", ("u0",), ["OK", "OK"])
    assert m.multiplier[0] == w.gait(u0=2.0, t_set=0.1).multiplier == pytest.approx(0.77794154, abs=1e-8)
    passive = rimless.walker("simplest_walker").gait_map({"gamma": [0.009]})
    assert passive.multiplier[0] == rimless.walker("simplest_walker").gait(rimless.walker("simplest_walker").Params(
        gamma=0.009)).multiplier
