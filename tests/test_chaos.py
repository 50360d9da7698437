"""rimless.chaos: the basin of attraction (against the hand-typed SciPy models of verify/ and a
loop over w.simulate), the period-doubling cascade and the bifurcation diagram (issue #29)."""
from __future__ import annotations

import concurrent.futures
import dataclasses
import math

import numpy as np
import pytest

import rimless
from rimless import chaos
from verify import basin_scipy, cascade_scipy
from verify import two_legged_scipy as models

# Schwab & Wisse's slope, and a box of their slice (theta, thd just after heelstrike) around the
# basin (the box of the report's figure).
SW_GAMMA = 0.004
SW_BOX = ((0.05, 0.35), (-0.45, -0.05))


def simplest_grid(n: int, box=SW_BOX) -> np.ndarray:
    """Schwab & Wisse's slice: phi = 2 theta, phid = (1 - cos 2 theta) thd; cells (i, j) = (theta_i, thd_j)."""
    theta, thd = np.meshgrid(np.linspace(*box[0], n), np.linspace(*box[1], n), indexing="ij")
    return np.stack([theta, thd, 2 * theta, (1 - np.cos(2 * theta)) * thd], axis=-1)


def compass_grid(n: int, gait) -> np.ndarray:
    """A slice of the compass gait through its gait: (theta_st, thd_st) varied, theta_sw on the
    guard (theta_st + theta_sw = 2 phi), thd_sw the gait's."""
    x = gait.state
    phi = gait.params.phi
    a, b = np.meshgrid(np.linspace(x[0] - 0.15, x[0] + 0.15, n), np.linspace(x[2] - 0.8, x[2] + 0.8, n), indexing="ij")
    return np.stack([a, 2 * phi - a, b, np.full_like(a, x[3])], axis=-1)


def cases():
    sw = rimless.walker("simplest_walker")
    cg = rimless.walker("compass_gait")
    p_sw, p_cg = sw.Params(gamma=SW_GAMMA), cg.Params()
    return {"simplest_walker": (sw, p_sw, lambda n: simplest_grid(n), models.SimplestWalker(gamma=SW_GAMMA)),
            "compass_gait": (cg, p_cg, lambda n: compass_grid(n, cg.gait(p_cg)),
                             models.CompassGait(m=p_cg.m, m_h=p_cg.m_h, a=p_cg.a, b=p_cg.b, g=p_cg.g, phi=p_cg.phi))}


def compare_with_scipy(name: str, n: int, others: int, seed: int) -> tuple[int, list]:
    """Every converging cell and `others` random other cells of an n x n basin, by the SciPy model:
    (cells compared, the disagreeing cells with their verdicts). A disagreement must lie on the
    edge between two verdicts (a cell with a neighbour of another verdict)."""
    walker, params, grid_of, model = cases()[name]
    grid = grid_of(n)
    b = chaos.basin(walker, params, grid, steps=200)
    names = chaos.verdict_names(walker)
    converging = np.argwhere(b.verdict == chaos.CONVERGES)
    rest = np.argwhere(b.verdict != chaos.CONVERGES)
    rng = np.random.default_rng(seed)
    sample = list(converging) + list(rest[rng.choice(len(rest), min(others, len(rest)), replace=False)])
    differ = []
    for i, j in sample:
        verdict, steps = basin_scipy.verdict(model, grid[i, j], b.gait.state, 200, chaos.CONVERGENCE)
        if (verdict, steps) != (names[int(b.verdict[i, j])], int(b.steps[i, j])):
            near = b.verdict[max(i - 1, 0):i + 2, max(j - 1, 0):j + 2]
            assert np.any(near != b.verdict[i, j]), (f"cell ({i}, {j}) at {grid[i, j, :2]} inside a region of "
                                                     f"{names[int(b.verdict[i, j])]}: SciPy says {verdict} at step {steps}")
            differ.append(((int(i), int(j)), names[int(b.verdict[i, j])], int(b.steps[i, j]), verdict, steps))
    assert len(converging) >= 5
    return len(sample), differ


@pytest.mark.parametrize("name, n", [("simplest_walker", 32), ("compass_gait", 12)])
def test_basin_agrees_with_the_scipy_model(name, n):
    compared, differ = compare_with_scipy(name, n, 40, 1)
    # Measured: none differ on these grids (the boundary cells are named by the assertion).
    assert differ == [], differ
    assert compared >= 44


@pytest.mark.broad
@pytest.mark.parametrize("name, n", [("simplest_walker", 100), ("compass_gait", 40)])
def test_basin_agrees_with_the_scipy_model_broad(name, n):
    compared, differ = compare_with_scipy(name, n, 300, 2)
    # Boundary cells (named in `differ`) may differ within rounding: at most 1 % of the sample.
    assert len(differ) <= compared // 100, differ
    assert compared >= 320


def test_basin_agrees_with_a_loop_over_simulate():
    """Every cell of a small grid around the simplest walker's gait: a cell that converges in the
    basin ends within CONVERGENCE of the gait after w.simulate's steps; one that falls at step k
    makes w.simulate raise at step k with the basin's reason (FALLS_FORWARD, FALLS_BACKWARD: one
    fall test on both routes). No cell is left to another model: where CVODES's noise kept the
    impact-time Newton from 1e-15, rimless._nstate accepts its end at |h| <= IMPACT_TOLERANCE."""
    walker, params, _, _ = cases()["simplest_walker"]
    g = walker.gait(params)
    box = ((g.state[0] - 0.01, g.state[0] + 0.01), (g.state[1] - 0.03, g.state[1] + 0.03))
    grid = simplest_grid(4, box)
    b = chaos.basin(walker, params, grid, steps=60)
    names = chaos.verdict_names(walker)
    kinds = set()
    for (i, j), verdict in np.ndenumerate(b.verdict):
        steps = int(b.steps[i, j])
        try:
            walk = walker.simulate(tuple(grid[i, j]), steps, params)
        except rimless.GaitError as exc:
            assert verdict > 0, f"cell ({i}, {j}) converges in the basin, w.simulate says {exc}"
            assert exc.reason == names[int(verdict)], (i, j, exc.reason, names[int(verdict)])
            assert f"step {steps} of" in str(exc)
            kinds.add("falls")
            continue
        assert verdict == chaos.CONVERGES, f"cell ({i}, {j}): {names[int(verdict)]}, but w.simulate walks {steps} steps"
        assert np.max(np.abs(np.subtract(walk[-1], g.state))) < chaos.CONVERGENCE
        if steps > 1:
            assert np.max(np.abs(np.subtract(walk[-2], g.state))) >= chaos.CONVERGENCE
        kinds.add("converges")
    assert kinds == {"converges", "falls"}


def test_basin_result_and_executor_bits():
    walker, params, grid_of, _ = cases()["simplest_walker"]
    grid = grid_of(20)
    here = chaos.basin(walker, params, grid, steps=100)
    assert here.verdict.shape == here.steps.shape == (20, 20)
    inside = here.verdict == chaos.CONVERGES
    assert here.fraction == inside.mean() and 0 < here.fraction < 0.2
    assert 0 < here.fraction_error <= here.fraction and here.boundary.sum() <= inside.sum()
    names = {chaos.verdict_names(walker)[int(v)] for v in np.unique(here.verdict)}
    assert {"CONVERGES", "FALLS_FORWARD", "FALLS_BACKWARD"} <= names
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        old = chaos.CHUNK_CELLS
        chaos.CHUNK_CELLS = 64      # several tasks
        try:
            there = chaos.basin(walker, params, grid, steps=100, executor=pool)
        finally:
            chaos.CHUNK_CELLS = old
    assert np.array_equal(here.verdict, there.verdict) and np.array_equal(here.steps, there.steps)
    with pytest.raises(ValueError, match=r"grid must have shape \(\.\.\., 4\)"):
        chaos.basin(walker, params, grid[..., :3])
    with pytest.raises(ValueError, match="steps must be between 1"):
        chaos.basin(walker, params, grid, steps=0)
    with pytest.raises(TypeError, match="executor must have a submit"):
        chaos.basin(walker, params, grid, executor=object())


# ---- the period-doubling cascade --------------------------------------------------------------------
def scipy_model(name: str, params, slope: float):
    if name == "simplest_walker":
        return models.SimplestWalker(gamma=slope)
    return models.CompassGait(m=params.m, m_h=params.m_h, a=params.a, b=params.b, g=params.g, phi=slope)


def check_cascade(name: str, bracket: tuple[float, float]):
    walker = rimless.walker(name)
    params = walker.Params()
    c = chaos.period_doublings(walker, params, levels=4)
    assert len(c.slopes) == 4 and all(a < b for a, b in zip(c.slopes, c.slopes[1:]))
    # γ1 is the library's own period-doubling slope (det(I + J) over the slope, by the C route).
    start = walker.gait(dataclasses.replace(params, **{c.slope_parameter: bracket[0]}))
    library = walker.hybrid.period_doubling_slope(bracket, start.state, params, xtol=1e-14)
    assert abs(c.slopes[0] - library) <= 1e-12
    for k, (orbit, multipliers) in enumerate(zip(c.orbits, c.multipliers)):
        assert orbit.shape == (2 ** k, len(walker.state)) and c.periods[k].shape == (2 ** k,)
        assert np.min(np.abs(multipliers + 1)) < 1e-9
        assert np.max(np.abs(multipliers)) <= 1 + 1e-9          # the orbit is stable up to its doubling
    for born in c.born:
        assert np.max(np.abs(born)) < 1                           # the orbit born there is stable
    assert len(c.ratios) == 2 and all(abs(d - chaos.FEIGENBAUM_DELTA) < 0.7 for d in c.ratios)
    # γ2..γ4 by an independent route: the SciPy model's period-2^(k-1) orbit has its multiplier
    # cross -1 (by finite differences of P^(2^(k-1))) within 1e-6 (relative) of γ_k.
    for k in range(1, 4):
        gamma, n = c.slopes[k], 2 ** k
        low = cascade_scipy.flip_margin(scipy_model(name, params, gamma * (1 - 1e-6)), c.orbits[k][0], n)
        high = cascade_scipy.flip_margin(scipy_model(name, params, gamma * (1 + 1e-6)), c.orbits[k][0], n)
        assert low > 0 > high, (k + 1, gamma, low, high)
    return c


def test_cascade_of_the_simplest_walker():
    c = check_cascade("simplest_walker", (0.0150, 0.0152))
    # Measured: δ2 = 4.687, δ3 = 4.661 (Feigenbaum: 4.669).
    assert abs(c.ratios[1] - chaos.FEIGENBAUM_DELTA) < 0.05


@pytest.mark.broad
def test_cascade_of_the_compass_gait():
    check_cascade("compass_gait", (math.radians(4.3), math.radians(4.5)))


def test_cascade_refuses():
    walker = rimless.walker("simplest_walker")
    with pytest.raises(ValueError, match="levels must be between 1 and 8"):
        chaos.period_doublings(walker, levels=0)
    with pytest.raises(ValueError, match="no generated step map|names no slope"):
        chaos.period_doublings(rimless.walker("rimless_wheel"))


# ---- the bifurcation diagram and where walking ends -------------------------------------------------
def test_bifurcation_lands_on_the_newton_orbits():
    """Between γ1 and γ2 the diagram's kept states are the period-two orbit Newton finds, below γ1
    the gait; the batch over slopes is each slope's own walk, bit for bit, here or on an executor."""
    walker = rimless.walker("simplest_walker")
    params = walker.Params()
    slopes = np.array([0.012, 0.0165])
    b = chaos.bifurcation(walker, params, slopes, transient=400, keep=8)
    assert b.kept.shape == (2, 8, 4) and np.all(b.status == 0) and np.all(b.completed == 408)
    gait = walker.gait(walker.Params(gamma=0.012))
    assert np.max(np.abs(b.kept[0] - gait.state)) < 1e-9
    orbits = chaos._Orbits(walker)
    p = chaos._batch.param_vector(walker, walker.Params(gamma=0.0165))
    times = np.array([chaos._batch.step_map(walker, x, walker.Params(gamma=0.0165))[1] for x in b.kept[1, :2]])
    xs, _, m = orbits.solve(b.kept[1, :2], times, p)
    assert np.max(np.abs(xs[0] - xs[1])) > 1e-3                      # a period-two orbit, not the gait
    assert np.max(np.abs(np.linalg.eigvals(m))) < 1
    assert np.max(np.abs(b.kept[1, 0::2] - xs[0])) < 1e-9 and np.max(np.abs(b.kept[1, 1::2] - xs[1])) < 1e-9
    # One slope's walk by the single C step map, from the same start.
    x = b.starts[1]
    for _ in range(408):
        x, _ = chaos._batch.step_map(walker, x, walker.Params(gamma=0.0165))
    assert np.array_equal(x, b.kept[1, -1])
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        old = chaos.CHUNK_SLOPES
        chaos.CHUNK_SLOPES = 1
        try:
            there = chaos.bifurcation(walker, params, slopes, transient=400, keep=8, executor=pool)
        finally:
            chaos.CHUNK_SLOPES = old
    assert np.array_equal(there.kept, b.kept) and np.array_equal(there.status, b.status)


def test_bifurcation_refuses():
    walker = rimless.walker("simplest_walker")
    with pytest.raises(ValueError, match="slopes must be a non-empty 1-D"):
        chaos.bifurcation(walker, None, [[0.01]])
    with pytest.raises(ValueError, match="keep must be between 1"):
        chaos.bifurcation(walker, None, [0.01], keep=0)
    with pytest.raises(ValueError, match=r"starts must have shape \(1, 4\)"):
        chaos.bifurcation(walker, None, [0.01], starts=np.zeros((2, 4)))


def test_walking_ends_near_garcias_slope():
    """Garcia et al.: no walking above about γ = 0.019. From four starts a slope: measured, every
    start walks 5000 steps at 0.0190 and none at 0.01905 (1345 steps at most); a shorter horizon
    gives a higher slope (the crisis' transients)."""
    walker = rimless.walker("simplest_walker")
    slopes = np.array([0.0189, 0.0190, 0.01905, 0.0193, 0.0196])
    r = chaos.walking_limit(walker, None, slopes, horizons=(100, 5000), starts=4)
    assert r.walked.shape == (5, 4) and r.horizons == (100, 5000)
    assert r.limits[1] == 0.0190 and np.all(r.walked[:2] == 5000)
    assert r.limits[0] >= r.limits[1]
    assert np.all(r.walked[-1] < 100)


def test_the_analyses_are_the_walkers_methods():
    """rimless.walker(name) carries them (rimless._facade): w.basin(...) is chaos.basin(w, ...),
    w.step_map_batch(...) is rimless._batch.step_map_batch(w, ...), bit for bit."""
    walker, params, grid_of, _ = cases()["simplest_walker"]
    grid = grid_of(6)
    by_method, by_function = walker.basin(params, grid, steps=60), chaos.basin(walker, params, grid, steps=60)
    assert np.array_equal(by_method.verdict, by_function.verdict) and np.array_equal(by_method.steps, by_function.steps)
    g = walker.gait(params)
    batch = walker.step_map_batch(np.array([g.state, g.state]), params, steps=3)
    assert batch.states.shape == (2, 4) and np.array_equal(batch.completed, [3, 3])
    assert np.max(np.abs(batch.states - np.array(g.state))) < 1e-9       # the gait returns to itself
    assert np.max(np.abs(batch.times - 3 * g.period)) < 1e-9
    c = walker.period_doublings(levels=1)
    assert len(c.slopes) == 1 and abs(c.slopes[0] - chaos.period_doublings(walker, levels=1).slopes[0]) == 0
    with pytest.raises(ValueError, match="levels must be between 1 and 8"):
        walker.period_doublings(levels=0)
