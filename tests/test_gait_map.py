"""The gait map written once over the walker protocol (rimless._gait_map, issue #26): on the
walkers with a map of their own it gives that map's numbers, and it needs nothing of a walker but
the protocol."""
from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import rimless
from rimless._gait_map import ProtocolAtlas, gait_map

U0 = np.linspace(-1.0, 3.0, 5)
T_SET = np.array([0.05, 0.1, 0.3])
# The two maps run the same generated route at each point: they agree to rounding. 1e-12 leaves
# room for a different order of the same operations.
SAME_ROUTE = 1e-12


def _reasons(atlas) -> np.ndarray:
    names = atlas.reasons()
    return np.vectorize(lambda code: "OK" if code == 0 else names[int(code)])(atlas.status)


def _has_atlas(name: str) -> bool:
    """Whether the walker's atlas is a route of its own (the wheel's closed-form route, or the
    wheel's through compass_posture's proved map), not the generic ProtocolAtlas, which *is*
    gait_map: comparing the two would compare a route with itself."""
    return not isinstance(rimless.walker(name).atlas, ProtocolAtlas)


@pytest.mark.parametrize("name", [n for n in rimless.walkers() if rimless.walker(n).inputs and _has_atlas(n)])
def test_a_walker_with_inputs_gets_its_atlas(name):
    """Over (u0, t_set): the multiplier and the reasons of the walker's own atlas (rimless.atlas
    for the wheel, the wheel's at the equivalent wheel for compass_posture)."""
    w = rimless.walker(name)
    m = gait_map(w, {"u0": U0, "t_set": T_SET})
    atlas = w.atlas.multiplier_map(U0, T_SET)
    assert m.names == ("u0", "t_set") and m.multiplier.shape == (5, 3) and m.eigenvalues.shape == (5, 3, 2)
    assert np.array_equal(m.reason, _reasons(atlas))
    ok = m.reason == "OK"
    assert ok.sum() >= 12 and np.all(np.isnan(m.period[~ok]))
    assert np.max(np.abs(m.multiplier[ok].real - atlas.multiplier()[ok])) <= SAME_ROUTE
    assert np.array_equal(m.stable, ok & (np.abs(atlas.multiplier()) < 1))


def test_a_passive_walker_over_its_slope_is_its_slope_map():
    slopes = [0.005, 0.009, 0.012]
    m = gait_map("simplest_walker", {"gamma": slopes}, gait="short")
    sm = rimless.atlas.slope_map("simplest_walker", slopes, gait="short")
    assert m.gait == "short" and m.model == "passive" and list(m.reason) == ["OK"] * 3
    assert np.max(np.abs(m.eigenvalues - sm.eigenvalues)) <= 1e-9
    assert np.max(np.abs(m.period - sm.period)) <= 1e-9 and not m.stable.any()


def test_a_parameter_axis_with_inputs_held():
    w = rimless.walker("rimless_wheel")
    phis = [0.05, 0.1, 0.15]   # 0.05: below the slope range of Eq. (12), which Params refuses
    m = gait_map(w, {"phi": phis}, u0=1.0, t_set=0.1)
    with pytest.raises(rimless.GaitError) as scope:
        w.Params(phi=0.05)
    assert m.reason[0] == scope.value.reason and math.isnan(m.multiplier[0].real)
    for k, phi in enumerate(phis[1:], start=1):
        assert m.multiplier[k] == w.gait(w.Params(phi=phi), u0=1.0, t_set=0.1).multiplier


def test_an_executor_gives_the_same_map():
    here = gait_map("rimless_wheel", {"u0": U0, "t_set": T_SET})
    with ThreadPoolExecutor(2) as pool:
        there = gait_map("rimless_wheel", {"u0": U0, "t_set": T_SET}, executor=pool)
    assert np.array_equal(here.reason, there.reason)
    assert np.array_equal(here.multiplier, there.multiplier, equal_nan=True)


def test_bad_maps_are_refused_by_name():
    with pytest.raises(ValueError, match="neither an input"):
        gait_map("simplest_walker", {"u0": [1.0]})
    with pytest.raises(ValueError, match="an axis and a keyword input"):
        gait_map("rimless_wheel", {"u0": [1.0]}, u0=1.0, t_set=0.1)
    with pytest.raises(TypeError, match="missing t_set"):
        gait_map("rimless_wheel", {"u0": [1.0]})
    with pytest.raises(ValueError, match="one or two"):
        gait_map("rimless_wheel", {"u0": [1.0], "t_set": [0.1], "phi": [0.1]})
    with pytest.raises(ValueError, match="non-empty 1-D"):
        gait_map("rimless_wheel", {"u0": [], "t_set": [0.1]})
    with pytest.raises(TypeError, match="walker must be"):
        gait_map(3, {"u0": [1.0]})
    with pytest.raises(rimless.GaitError) as nan:
        gait_map("rimless_wheel", {"u0": [math.nan], "t_set": [0.1]})
    assert nan.value.reason == "NONFINITE_INPUT"
