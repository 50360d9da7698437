"""The global, guess-free search behind `w.gaits()` (issue #27, rimless/_search.py) and the one
acceptance rule of a fixed point (rimless._nstate.NStateHybrid.accept), against independent
models: Bhounsule's table and its 20-digit recomputation, and the hand-typed SciPy models of
verify/two_legged_scipy.py (DOP853 with variational equations; they read no derivation)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import rimless
from rimless import _search
from rimless.errors import GaitError
from verify import two_legged_scipy as ref

# Bhounsule's table (15 digits) and its 20-digit recomputation: ten digits of each number.
TABLE = 1e-10
# DOP853 at rtol 1e-13 against the generated route: both reach about 1e-12 on these gaits
# (tests/test_walker_references.py); 1e-9 in state and eigenvalues, as the issue asks.
REFERENCE = 1e-9
# The compass walkers of the documented range (walker.toml [documented_range]).
# The dense scan's Newton starts per walker (those of least step-map residual on its grid).
SCAN_NEWTONS = 6
WALKERS_PER_KIND = 50
# Gaits of the dense scan the search is known to miss (issue #27, open): (walker, index) -> the
# SciPy gait's period [s]. Both are a third period-one gait of a compass walker, a long step of
# 5-6 time units (three times the others') and strongly unstable, that Newton from 1024 Sobol
# points does not reach (rimless accepts each from a guess): walker 7 (m 8.92, m_h 8.87,
# a 0.617, b 0.348, phi 0.0445), T = 1.578 s, lambda = -35; walker 46 (m 1.14, m_h 7.90, a 0.670,
# b 0.379, phi 0.0249), T = 1.851 s, |lambda| = 25. The test asserts each is still missed, so an
# entry goes when the search finds it.
KNOWN_MISSES = {("compass_gait", 7): 1.578189803012112, ("compass_gait", 46): 1.85084035264985}
COMPASS_RANGE = {"m": (0.5, 10.0), "m_h": (1.0, 25.0), "a": (0.3, 0.7), "b": (0.3, 0.7), "phi": (0.01, 0.08)}


def _closest_distance(found, reference) -> float:
    """The largest distance from an eigenvalue of one set to the closest of the other, both ways."""
    found, reference = np.asarray(found, complex), np.asarray(reference, complex)
    return float(max(max(np.min(np.abs(found - r)) for r in reference),
                     max(np.min(np.abs(reference - f)) for f in found)))


def _scipy_walker(name: str, params):
    if name == "simplest_walker":
        return ref.SimplestWalker(gamma=params.gamma)
    values = {k: getattr(params, k) for k in ("m", "m_h", "a", "b", "g", "phi")}
    # DOP853's horizon in the walker's own time unit (10 of them, as the walker's search_horizon).
    return ref.CompassGait(**values, t_max=10 * math.sqrt((params.a + params.b) / params.g))


def _agrees_with_scipy(name: str, g) -> None:
    """The SciPy model's Newton from the gait's state stays on it: state and every eigenvalue to 1e-9."""
    fp = ref.fixed_point(_scipy_walker(name, g.params), g.state)
    scale = max(1.0, float(np.max(np.abs(fp.state))))
    assert float(np.max(np.abs(np.subtract(g.state, fp.state)))) <= REFERENCE * scale, (g, fp.state)
    assert abs(g.period - fp.period) <= REFERENCE * max(1.0, fp.period), (g.period, fp.period)
    assert _closest_distance(g.eigenvalues, fp.eigenvalues) <= REFERENCE, (g.eigenvalues, fp.eigenvalues)
    assert g.stable == (max(abs(e) for e in fp.eigenvalues) < 1)


def _random_compass(rng) -> dict:
    return {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in COMPASS_RANGE.items()}


# ---- the Sobol sequence ------------------------------------------------------------------------
@pytest.mark.parametrize("dimensions", [1, 2, 3, 4])
def test_sobol_is_scipys_and_the_scrambling_keeps_its_strata(dimensions):
    """Unscrambled, the first 2^k points are SciPy's (Joe and Kuo's numbers, Gray-code order);
    scrambled (a digital shift), each coordinate still puts one point in each of 2^k strata."""
    from scipy.stats import qmc
    plain = _search.sobol(64, dimensions, seed=None)
    assert np.array_equal(plain, qmc.Sobol(dimensions, scramble=False).random(64))
    shifted = _search.sobol(64, dimensions)
    assert not np.array_equal(shifted, plain) and np.all((0 <= shifted) & (shifted < 1))
    for column in shifted.T:
        assert sorted(np.floor(column * 64).astype(int)) == list(range(64))
    assert np.array_equal(shifted, _search.sobol(64, dimensions))          # deterministic
    with pytest.raises(ValueError, match="dimensions must be"):
        _search.sobol(8, 7)


# ---- the gaits, found without a guess --------------------------------------------------------------
def test_the_simplest_walker_at_bhounsules_slope_gives_both_gaits():
    """gamma = 0.009: `long` (stable) and `short` (unstable), each within 1e-10 of Bhounsule's
    table and its 20-digit recomputation, in state, period and eigenvalues."""
    w = rimless.walker("simplest_walker")
    gaits = w.gaits(w.Params(gamma=ref.BHOUNSULE_GAMMA))
    assert [(g.name, g.stable) for g in gaits] == [("long", True), ("short", False)]
    for g, state, eigs in zip(gaits, (ref.BHOUNSULE_STABLE_STATE, ref.BHOUNSULE_UNSTABLE_STATE),
                              (ref.BHOUNSULE_STABLE_EIGS, ref.BHOUNSULE_UNSTABLE_EIGS)):
        exact = ref.HIGH_PRECISION[g.name]
        assert max(abs(a - b) for a, b in zip(g.state, state)) <= TABLE
        assert max(abs(a - float(b)) for a, b in zip(g.state, exact["state"])) <= TABLE
        assert abs(g.period - float(exact["period"])) <= TABLE * float(exact["period"])
        big = sorted(g.eigenvalues, key=abs, reverse=True)[:2]
        assert _closest_distance(big, eigs) <= TABLE
        assert _closest_distance(big, [complex(e) for e in exact["eigenvalues"]]) <= TABLE
        assert g == w.gait(w.Params(gamma=ref.BHOUNSULE_GAMMA), name=g.name)


@pytest.mark.parametrize("gamma", [1e-4, 0.004, 0.019])
def test_the_simplest_walker_over_its_range_against_scipy(gamma):
    """Both gaits, named by step length (the long gait's the longer), each the SciPy model's."""
    w = rimless.walker("simplest_walker")
    gaits = {g.name: g for g in w.gaits(w.Params(gamma=gamma))}
    assert set(gaits) == {"long", "short"}
    assert abs(gaits["long"].state[0]) > abs(gaits["short"].state[0])
    assert gaits["long"].period > gaits["short"].period
    for g in gaits.values():
        _agrees_with_scipy("simplest_walker", g)


def test_compass_walkers_against_scipy():
    """Goswami's walker, the issue's m = 1 walker (whose unstable gait the CLI printed as the gait)
    and three random walkers of the documented range: every gait found is the SciPy model's, the
    stable ones first, named by step length."""
    w = rimless.walker("compass_gait")
    rng = np.random.default_rng(27)
    points = [{}, {"m": 1.0}, *(_random_compass(rng) for _ in range(3))]
    counts = []
    for point in points:
        gaits = w.gaits(w.Params(**point))
        counts.append(len(gaits))
        assert [g.stable for g in gaits] == sorted((g.stable for g in gaits), reverse=True), point
        for g in gaits:
            _agrees_with_scipy("compass_gait", g)
    assert counts[:2] == [2, 2]
    default = w.gaits()
    assert [(g.name, g.stable) for g in default] == [("period_one", True), ("period_one_short", False)]
    assert abs(default[0].period - 0.7343463912) < 1e-9


def test_level_ground_has_no_gait():
    """phi = 0 (compass_gait) and gamma = 0 (simplest walker): no energy input, no gait: gaits()
    is empty and gait() raises NO_FIXED_POINT or DEGENERATE_GAIT, never the zero step."""
    for name, level in (("compass_gait", {"phi": 0.0}), ("simplest_walker", {"gamma": 0.0})):
        w = rimless.walker(name)
        assert w.gaits(w.Params(**level)) == []
        with pytest.raises(GaitError) as caught:
            w.gait(w.Params(**level))
        assert caught.value.reason in ("NO_FIXED_POINT", "DEGENERATE_GAIT")


def test_a_zero_step_is_refused_as_degenerate():
    """The simplest walker standing upright on level ground is a fixed point of every step time,
    and the compass gait with its legs together one whose impact swaps nothing: DEGENERATE_GAIT."""
    w = rimless.walker("simplest_walker")
    with pytest.raises(GaitError) as caught:
        w.hybrid.accept((0.0, 0.0, 0.0, 0.0), 1.0, [0.0])
    assert caught.value.reason == "DEGENERATE_GAIT" and "zero step" in str(caught.value)
    c = rimless.walker("compass_gait")
    p = c.hybrid._params(c.Params())
    phi = c.Params().phi
    with pytest.raises(GaitError) as caught:
        c.hybrid.accept((phi, phi, 0.0, 0.0), 1e-9, p)
    assert caught.value.reason == "DEGENERATE_GAIT"
    assert "DEGENERATE_GAIT" in rimless.errors.reasons()
    # Newton from near the upright stance at gamma = 0 does not return it as a gait.
    with pytest.raises(GaitError) as caught:
        w.gait(w.Params(gamma=0.0), guess=(1e-4, -1e-4, 2e-4, 0.0))
    assert caught.value.reason in ("NO_FIXED_POINT", "DEGENERATE_GAIT", "NO_HEELSTRIKE")


def test_the_acceptance_is_relative_to_the_gaits_scale():
    """A gait's residual is measured against its own scale: the long gait's state moved by 1e-6
    is refused (NO_FIXED_POINT, the residual named), the gait itself accepted."""
    w = rimless.walker("simplest_walker")
    g = w.gait()
    p = [g.params.gamma]
    w.hybrid.accept(g.state, g.period, p)
    moved = (g.state[0], g.state[1] + 1e-6, g.state[2], g.state[3])
    with pytest.raises(GaitError) as caught:
        w.hybrid.accept(moved, g.period, p)
    assert caught.value.reason == "NO_FIXED_POINT" and "scale" in str(caught.value)


# ---- walker time ------------------------------------------------------------------------------------
@pytest.mark.parametrize("s", [1e-2, 1e2])
def test_scaling_gravity_scales_time_and_keeps_every_verdict(s):
    """g -> s^2 g: every period times 1/s, every rate times s, the eigenvalues and the names and
    verdicts as they were (the search runs in the walker's own time unit; g = 9.81e6 at s = 1e3
    would otherwise hang the seconds-long horizon)."""
    w = rimless.walker("compass_gait")
    base = w.gaits()
    scaled = w.gaits(w.Params(g=9.81 * s * s))
    assert [(g.name, g.stable) for g in scaled] == [(g.name, g.stable) for g in base]
    for a, b in zip(base, scaled):
        assert abs(b.period * s - a.period) <= 1e-9 * a.period
        assert max(abs(x - y) for x, y in zip(a.state[:2], b.state[:2])) <= 1e-9
        assert max(abs(x * s - y) for x, y in zip(a.state[2:], b.state[2:])) <= 1e-9 * s
        assert _closest_distance(a.eigenvalues, b.eigenvalues) <= 1e-9


def test_a_stiff_gravity_does_not_hang():
    w = rimless.walker("compass_gait")
    gaits = w.gaits(w.Params(g=9.81e6))
    assert [g.name for g in gaits] == ["period_one", "period_one_short"]
    assert abs(gaits[0].period - 0.7343463912 / 1e3) <= 1e-12


# ---- the second tier: random walkers of the documented range against a dense brute-force scan ----
def _scipy_scan(name: str, params) -> list:
    """Every period-one gait the SciPy model finds from a dense grid of starts (post-impact states
    on a grid of the stance angle and the rates, independent of rimless's section): the step map's
    residual |P(x) - x| on the grid, then the SciPy model's Newton from the SCAN_NEWTONS starts of
    least residual, deduplicated."""
    model = _scipy_walker(name, params)
    if name == "simplest_walker":
        # phid+ = cos 2theta (1 - cos 2theta) thd- ~ -2 theta^3 r: the reset's image (Garcia's rule).
        grid = [(th, -th * r, 2 * th, -2 * th**3 * r) for th in np.geomspace(0.01, 0.5, 60) for r in (0.98, 1.0, 1.02, 1.04)]
    else:
        tau = math.sqrt((params.a + params.b) / params.g)
        grid = [(-th, 2 * params.phi + th, r1 / tau, r2 / tau) for th in np.linspace(0.06, 0.45, 9)
                for r1 in np.linspace(0.15, 0.65, 4) for r2 in np.linspace(-0.3, 0.6, 5)]
    screened = []
    for start in grid:
        try:
            after = ref.step(model, start, jacobian=False).x_plus
        except (ref.GaitError, ValueError):
            continue
        if np.all(np.isfinite(after)):
            screened.append((float(np.max(np.abs(after - start))), start))
    found = []
    for _, start in sorted(screened)[:SCAN_NEWTONS]:
        try:
            fp = ref.fixed_point(model, start, max_iter=12)
        except (ref.GaitError, np.linalg.LinAlgError, ValueError):
            continue
        if not (fp.period > 0 and np.all(np.isfinite(fp.state)) and abs(fp.state[0]) > 1e-3):
            continue
        if not any(np.max(np.abs(fp.state - f.state)) < 1e-6 for f in found):
            found.append(fp)
    return found


@pytest.mark.broad
@pytest.mark.parametrize("index", range(WALKERS_PER_KIND))
@pytest.mark.parametrize("name", ["simplest_walker", "compass_gait"])
def test_every_gait_of_a_dense_scan_is_found_at_random_walkers(name, index):
    """50 random walkers per kind of the documented range (one test each, so that a pool spreads
    them): every gait the SciPy model's dense scan finds is among w.gaits(), to 1e-9 in state and
    eigenvalues, and the scan finds one at least (the check is not empty)."""
    w = rimless.walker(name)
    rng = np.random.default_rng([2027, index])
    point = {"gamma": float(rng.uniform(1e-4, 0.019))} if name == "simplest_walker" else _random_compass(rng)
    params = w.Params(**point)
    gaits = w.gaits(params)
    scanned = _scipy_scan(name, params)
    assert scanned, point
    for fp in scanned:
        near = [g for g in gaits if np.max(np.abs(np.subtract(g.state, fp.state))) <= REFERENCE * max(1, np.max(np.abs(fp.state)))]
        if abs(KNOWN_MISSES.get((name, index), math.inf) - fp.period) <= 1e-9:
            assert not near        # a recorded miss (KNOWN_MISSES says which): still missed
            continue
        assert near, (point, fp.state, [g.state for g in gaits])
        assert _closest_distance(near[0].eigenvalues, fp.eigenvalues) <= REFERENCE, (point, near[0], fp.eigenvalues)
