"""Global dynamics of the two-legged passive walkers at C speed (issue #29): the basin of
attraction of a gait, the bifurcation diagram over the slope and where walking ends, all on the
generated C step map's threaded batch (rimless._batch), and the period-doubling cascade.

Every analysis is written against the protocol (`walker.gait`, the walker's `Params`) and the
batch step map; none asks which walker it has.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any, NamedTuple

import casadi as ca
import numpy as np

from rimless import _batch, _library, _tasks, _two_legged_route
from rimless._inputs import count, tolerance
from rimless.errors import GaitError

__all__ = ["CONVERGES", "FEIGENBAUM_DELTA", "UNDECIDED", "Basin", "Bifurcation", "Cascade", "WalkingLimit", "basin",
           "bifurcation", "period_doublings", "verdict_names", "walking_limit"]

# A cell converges where its state comes within this distance (the largest coordinate's) of the
# gait's: far below any cell's size, far above the step map's rounding (1e-12 a step).
CONVERGENCE = 1e-6
# The verdicts that are not a failing step's status (those are the step map's codes, > 0).
CONVERGES = 0
UNDECIDED = -1
# Cells a task of a distributed basin holds (rimless._tasks: an executor's unit of work).
CHUNK_CELLS = 65_536


class Basin(NamedTuple):
    """A basin map: per cell, the `verdict` (CONVERGES; the status code of the step that fails,
    FALLS_FORWARD, FALLS_BACKWARD, ...; UNDECIDED where it walks `steps` steps without coming
    within CONVERGENCE of the gait; `verdict_names`) and `steps`, after how many steps it
    converged or fell; the `gait`; the basin's area `fraction` of the grid and its uncertainty
    `fraction_error` (half the cells on the basin's edge, over all cells); `boundary`, those cells."""

    verdict: np.ndarray
    steps: np.ndarray
    gait: Any
    fraction: float
    fraction_error: float
    boundary: np.ndarray


def verdict_names(walker: Any) -> dict[int, str]:
    """The basin's verdicts by code: CONVERGES, UNDECIDED and the step map's failing statuses."""
    names = {code: name for code, name in _batch.status_names(walker.name).items() if code != 0}
    return {CONVERGES: "CONVERGES", UNDECIDED: "UNDECIDED", **names}


def _basin_chunk(name: str, states: np.ndarray, p: np.ndarray, target: np.ndarray, steps: int,
                 closeness: float) -> tuple[np.ndarray, np.ndarray]:
    """The verdicts and step counts of one chunk of cells: one C batch step at a time over the
    cells still walking (each cell's steps are the same C calls whatever the chunking)."""
    n = states.shape[0]
    verdict = np.full(n, UNDECIDED, dtype=np.int32)
    taken = np.full(n, steps, dtype=np.int32)
    alive = np.arange(n)
    x = np.ascontiguousarray(states)
    for k in range(1, steps + 1):
        if alive.size == 0:
            break
        out = _batch.run(name, x, p, 1)
        failed = out.status != 0
        verdict[alive[failed]] = out.status[failed]
        taken[alive[failed]] = k
        near = ~failed & (np.max(np.abs(out.states - target), axis=1) < closeness)
        verdict[alive[near]] = CONVERGES
        taken[alive[near]] = k
        keep = ~failed & ~near
        alive, x = alive[keep], np.ascontiguousarray(out.states[keep])
    return verdict, taken


def basin(walker: Any, params: Any, grid: Any, *, steps: int = 200, gait: Any = None,
          closeness: float = CONVERGENCE, executor: Any = None) -> Basin:
    """The basin of attraction of a gait over a grid of states just after heelstrike.

    Parameters
    ----------
    walker : rimless walker
        A two-legged walker with a generated step map (rimless._batch).
    params : walker.Params or None
        The walker (None: its defaults).
    grid : array_like, shape (..., n_state)
        The cells' states just after heelstrike (e.g. the simplest walker on Schwab & Wisse's
        slice: theta, thd, phi = 2 theta, phid = (1 - cos 2 theta) thd).
    steps : int
        The steps a cell may take to converge, 1 to rimless._batch.MAX_STEPS.
    gait : rimless.Gait, str or None
        The gait (a Gait, a gait's name, or None: the walker's main gait at params).
    closeness : float
        A cell converges where its state comes this close to the gait's (CONVERGENCE).
    executor : None, or an executor with submit (concurrent.futures, dask.distributed.Client)
        None: here, on the library's threads; else chunks of CHUNK_CELLS cells there, the same bits.

    Returns
    -------
    Basin
    """
    name = walker.name
    steps = count("steps", steps, 1, _batch.MAX_STEPS)
    closeness = tolerance("closeness", closeness)
    executor = _tasks.executor_of(executor)
    p = _batch.param_vector(walker, params)
    if gait is None or isinstance(gait, str):
        gait = walker.gait(params, name=gait)
    target = np.asarray(gait.state, dtype=float)
    cells = np.asarray(grid, dtype=float)
    n_state = target.size
    if cells.ndim < 2 or cells.shape[-1] != n_state:
        raise ValueError(f"{name}: grid must have shape (..., {n_state}) (a state per cell), got {cells.shape}")
    shape = cells.shape[:-1]
    flat = np.ascontiguousarray(cells.reshape(-1, n_state))
    tasks = [(name, flat[i:i + CHUNK_CELLS], p, target, steps, closeness) for i in range(0, len(flat), CHUNK_CELLS)]
    parts = _tasks.run(executor, _basin_chunk, tasks, "basin", False)
    verdict = np.concatenate([v for v, _ in parts]).reshape(shape) if parts else np.empty(shape, np.int32)
    taken = np.concatenate([t for _, t in parts]).reshape(shape) if parts else np.empty(shape, np.int32)
    inside = verdict == CONVERGES
    boundary = _edge(inside)
    total = max(inside.size, 1)
    return Basin(verdict, taken, gait, float(inside.sum()) / total, 0.5 * float(boundary.sum()) / total, boundary)


def _edge(inside: np.ndarray) -> np.ndarray:
    """The cells of the basin with a neighbour along a grid axis that is not in it."""
    edge = np.zeros(inside.shape, dtype=bool)
    for axis in range(inside.ndim):
        if inside.shape[axis] < 2:
            continue
        a = [slice(None)] * inside.ndim
        b = [slice(None)] * inside.ndim
        a[axis], b[axis] = slice(1, None), slice(None, -1)
        differs = inside[tuple(a)] != inside[tuple(b)]
        edge[tuple(a)] |= differs & inside[tuple(a)]
        edge[tuple(b)] |= differs & inside[tuple(b)]
    return edge


# ---- the period-doubling cascade ------------------------------------------------------------------
# Feigenbaum's constant, the limit of the ratios δ_k of successive period-doubling intervals.
FEIGENBAUM_DELTA = 4.669201609102990
# The slope march towards the next doubling: the first step a tenth of the way already come (the
# last level's interval over Feigenbaum's ratio), at most this many steps, each halved at most
# MARCH_HALVINGS times where Newton fails on the predicted orbit.
MARCH_FRACTION = 0.1
MARCH_STEPS = 400
MARCH_HALVINGS = 6
# Newton on an orbit: at most this many iterations (from a secant prediction it takes 2 to 4).
ORBIT_ITERATIONS = 40
# The refinement of each crossing stops where the slope's bracket is this narrow (relative), or
# det(I + M) is 0.
SLOPE_RTOL = 1e-15
# The orbit's step times must be the first heelstrikes from its states: the C step map's (a search
# of its own, at C speed) agrees with Newton's to rounding; this bound tells another zero of the guard.
FIRST_HEELSTRIKE = 1e-8
# The period-doubled orbit is sought at amplitudes (of the flip eigenvector, unit max-norm) from
# these, times the square root of the slope's distance past the doubling (the flip's normal form).
BRANCH_AMPLITUDES = (1.0, 3.0, 0.3, 10.0, 0.1)


class Cascade(NamedTuple):
    """The period-doubling cascade of a gait over the slope (`period_doublings`).

    `slopes[k - 1]` is γ_k, where the period-2^(k-1) orbit's multiplier crosses -1; `orbits[k - 1]`
    that orbit at γ_k (2^(k-1) states just after heelstrike, one a row) with its step times
    `periods[k - 1]` and the multipliers `multipliers[k - 1]` (every eigenvalue of its return map,
    one of them -1); `born[k - 1]` the multipliers of the period-2^k orbit born there, on the other
    branch, at the first slope past γ_k where Newton found it (`born_slopes`). `ratios` are
    δ_k = (γ_k - γ_(k-1)) / (γ_(k+1) - γ_k), k = 2 .. levels - 1, to compare with `feigenbaum`."""

    slope_parameter: str
    slopes: tuple[float, ...]
    orbits: tuple[np.ndarray, ...]
    periods: tuple[np.ndarray, ...]
    multipliers: tuple[np.ndarray, ...]
    born: tuple[np.ndarray, ...]
    born_slopes: tuple[float, ...]
    ratios: tuple[float, ...]
    feigenbaum: float = FEIGENBAUM_DELTA


class _Orbits:
    """Newton on a period-N orbit of one walker by the generated route's residual
    G(x, T) = [R(Phi(x, T)) - x; h(Phi(x, T))] and its Jacobian (the serialised CasADi Function the
    step map's record names), the return map's Jacobian as the route's: (A + I) - a c / d."""

    def __init__(self, walker: Any):
        self.walker = walker
        self.name = walker.name
        manifest = _library.manifest(self.name)
        record = manifest.get("step_map_route")
        if not record:
            raise ValueError(f"the walker {self.name!r} has no generated step map (capability generated_route): "
                             "no orbit Newton for its cascade")
        self.residual = ca.Function.load(str(_library.casadi_dir(self.name) / f"{record['orbit_residual']}.casadi"))
        self.n = len(manifest["walker"]["state"])
        self.slope = manifest["walker"].get("slope_parameter")
        if self.slope is None:
            raise ValueError(f"the walker {self.name!r} names no slope parameter: no cascade over the slope")
        self.slope_index = manifest["parameters"].index(self.slope)
        self.tolerance = float(manifest["generated_route"]["newton_tolerance"])

    def _blocks(self, xs: np.ndarray, ts: np.ndarray, p: np.ndarray) -> tuple[list, list]:
        gs, gzs = [], []
        for x, t in zip(xs, ts):
            g, gz = self.residual(np.append(x, t), p)
            gs.append(np.asarray(g).ravel())
            gzs.append(np.asarray(gz))
        return gs, gzs

    def solve(self, xs: np.ndarray, ts: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The orbit near (xs, ts) of the walker p by Newton on the cyclic system
        x_(i+1) = R(Phi(x_i, T_i)), h(Phi(x_i, T_i)) = 0: (states, step times, its return map's Jacobian)."""
        n, count_ = self.n, len(xs)
        xs, ts = np.array(xs, dtype=float), np.array(ts, dtype=float)
        size = n + 1
        for _ in range(ORBIT_ITERATIONS + 1):
            gs, gzs = self._blocks(xs, ts, p)
            e = np.concatenate([np.append(g[:n] + x - xs[(i + 1) % count_], g[n]) for i, (g, x) in enumerate(zip(gs, xs))])
            if not np.all(np.isfinite(e)):
                break
            if np.max(np.abs(e)) < self.tolerance:
                self._check_first_heelstrikes(xs, ts, p)
                return xs, ts, self._monodromy(gzs)
            jac = np.zeros((count_ * size, count_ * size))
            for i, gz in enumerate(gzs):
                block = gz.copy()
                block[:n, :n] += np.eye(n)
                jac[i * size:(i + 1) * size, i * size:(i + 1) * size] += block
                j = (i + 1) % count_
                jac[i * size:i * size + n, j * size:j * size + n] -= np.eye(n)
            try:
                dz = np.linalg.solve(jac, -e).reshape(count_, size)
            except np.linalg.LinAlgError:
                break
            xs, ts = xs + dz[:, :n], ts + dz[:, n]
            if not (np.all(np.isfinite(xs)) and np.all(ts > 0)):
                break
        raise GaitError("NO_FIXED_POINT", f"{self.name}: Newton found no period-{count_} orbit near {xs[0].tolist()} "
                                          f"at {self.slope} = {p[self.slope_index]!r}")

    def _monodromy(self, gzs: list) -> np.ndarray:
        n = self.n
        m = np.eye(n)
        for gz in gzs:
            a_, a, c, d = gz[:n, :n], gz[:n, n], gz[n, :n], gz[n, n]
            m = ((a_ + np.eye(n)) - np.outer(a, c) / d) @ m
        return m

    def jacobians(self, xs: np.ndarray, ts: np.ndarray, p: np.ndarray) -> list[np.ndarray]:
        """Each step's return-map Jacobian along the orbit."""
        n = self.n
        return [((gz[:n, :n] + np.eye(n)) - np.outer(gz[:n, n], gz[n, :n]) / gz[n, n])
                for gz in self._blocks(xs, ts, p)[1]]

    def _check_first_heelstrikes(self, xs: np.ndarray, ts: np.ndarray, p: np.ndarray) -> None:
        out = _batch.run(self.name, np.ascontiguousarray(xs), p, 1)
        if np.any(out.status != 0) or np.max(np.abs(out.times - ts)) > FIRST_HEELSTRIKE * max(1.0, float(ts.max())):
            raise GaitError("NO_FIXED_POINT", f"{self.name}: the orbit's steps are not the first heelstrikes from its states")

    def with_slope(self, p: np.ndarray, slope: float) -> np.ndarray:
        q = p.copy()
        q[self.slope_index] = slope
        return q


def _crossing(m: np.ndarray) -> float:
    """det(I + M): zero where a multiplier is -1 (a complex pair never makes it change sign)."""
    return float(np.linalg.det(np.eye(len(m)) + m))


def period_doublings(walker: Any, params: Any = None, *, gait: str | None = None, levels: int = 4) -> Cascade:
    """The period-doubling cascade of a gait as the slope grows: each γ_k, where the period-2^(k-1)
    orbit's multiplier crosses -1, as a root of det(I + M) over the slope (Illinois' regula falsi),
    every orbit by Newton with its exact Jacobian (the generated route's residual and its AD
    Jacobian); then the period-2^k orbit is sought along the flip eigenvector past γ_k, and
    followed to the next crossing.

    Parameters
    ----------
    walker : rimless walker
        A two-legged walker with a generated step map and a slope parameter.
    params : walker.Params or None
        The walker at the slope the march starts from (its gait must not have doubled yet).
    gait : str or None
        The gait's name (None: the walker's main gait).
    levels : int
        How many doublings, 1 to 8.

    Returns
    -------
    Cascade
    """
    levels = count("levels", levels, 1, 8)
    orbits = _Orbits(walker)
    p = _batch.param_vector(walker, params)
    g = walker.gait(params, name=gait)
    xs, ts = np.array([g.state], dtype=float), np.array([g.period], dtype=float)
    start = float(p[orbits.slope_index])
    xs, ts, m = orbits.solve(xs, ts, p)
    found: list[float] = []
    kept_orbits, kept_periods, kept_multipliers, born, born_slopes = [], [], [], [], []
    step = None
    for level in range(1, levels + 1):
        last = start if not found else found[-1]
        if step is None:
            step = MARCH_FRACTION * max(abs(start), 1e-3)
        gamma, (xs, ts, m), _ = _march(orbits, p, start, xs, ts, m, step)
        found.append(gamma)
        kept_orbits.append(xs)
        kept_periods.append(ts)
        kept_multipliers.append(np.linalg.eigvals(m))
        if level == levels:
            break
        interval = gamma - last if found[:-1] else (gamma - start)
        past = interval / FEIGENBAUM_DELTA * MARCH_FRACTION
        start, (xs, ts, m) = _branch(orbits, p, gamma, xs, ts, m, past)
        born.append(np.linalg.eigvals(m))
        born_slopes.append(start)
        step = past
    ratios = tuple((found[k] - found[k - 1]) / (found[k + 1] - found[k]) for k in range(1, len(found) - 1))
    return Cascade(orbits.slope, tuple(found), tuple(kept_orbits), tuple(kept_periods), tuple(kept_multipliers),
                   tuple(born), tuple(born_slopes), ratios)


def _march(orbits: _Orbits, p: np.ndarray, start: float, xs: np.ndarray, ts: np.ndarray, m: np.ndarray,
           step: float) -> tuple[float, tuple, tuple[float, float]]:
    """From the orbit at `start`, up the slope by `step` (each Newton from the secant of the last
    two orbits) to the first sign change of det(I + M), then Illinois' regula falsi to SLOPE_RTOL."""
    history = [(start, xs, ts)]
    f_low, low, at_low = _crossing(m), start, (xs, ts, m)
    for _ in range(MARCH_STEPS):
        for halving in range(MARCH_HALVINGS + 1):
            slope = low + step
            try:
                at = orbits.solve(*_predict(history, slope), orbits.with_slope(p, slope))
                break
            except GaitError:
                if halving == MARCH_HALVINGS:
                    raise
                step /= 2
        f = _crossing(at[2])
        if np.sign(f) != np.sign(f_low):
            return _refine(orbits, p, (low, f_low, at_low), (slope, f, at))
        history = [*history[-1:], (slope, at[0], at[1])]
        f_low, low, at_low = f, slope, at
        step *= 1.5
    raise GaitError("NO_FIXED_POINT", f"{orbits.name}: no multiplier of the period-{len(xs)} orbit crosses -1 "
                                      f"within {MARCH_STEPS} steps of the slope from {start!r}")


def _predict(history: list, slope: float) -> tuple[np.ndarray, np.ndarray]:
    if len(history) < 2:
        return history[-1][1], history[-1][2]
    (s0, x0, t0), (s1, x1, t1) = history[-2:]
    w = (slope - s1) / (s1 - s0)
    return x1 + w * (x1 - x0), t1 + w * (t1 - t0)


def _refine(orbits: _Orbits, p: np.ndarray, lo: tuple, hi: tuple) -> tuple[float, tuple, tuple[float, float]]:
    (low, f_low, at_low), (high, f_high, at_high) = lo, hi
    side, mid, at = 0, low, at_low
    for _ in range(200):
        mid = (low * f_high - high * f_low) / (f_high - f_low)
        if not low < mid < high:
            mid = 0.5 * (low + high)
        near = at_low if mid - low < high - mid else at_high
        at = orbits.solve(near[0], near[1], orbits.with_slope(p, mid))
        f_mid = _crossing(at[2])
        if f_mid == 0:
            return mid, at, (mid, mid)
        if np.sign(f_mid) == np.sign(f_low):
            low, f_low, at_low = mid, f_mid, at
            if side == -1:
                f_high /= 2
            side = -1
        else:
            high, f_high, at_high = mid, f_mid, at
            if side == 1:
                f_low /= 2
            side = 1
        if high - low <= SLOPE_RTOL * abs(mid):
            break
    return mid, at, (low, high)


def _branch(orbits: _Orbits, p: np.ndarray, gamma: float, xs: np.ndarray, ts: np.ndarray, m: np.ndarray,
            past: float) -> tuple[float, tuple]:
    """The period-2N orbit born at the doubling γ: at γ + past, Newton from the period-N orbit
    twice round, displaced along the flip eigenvector (+v on the first round, -v on the second)."""
    values, vectors = np.linalg.eig(m)
    k = int(np.argmin(np.abs(values + 1)))
    v = np.real(vectors[:, k])
    v = v / np.max(np.abs(v))
    js = orbits.jacobians(xs, ts, orbits.with_slope(p, gamma))
    vs = [v]
    for j in js[:-1]:
        vs.append(j @ vs[-1])
    flip = np.array(vs)
    slope = gamma + past
    q = orbits.with_slope(p, slope)
    for amplitude in BRANCH_AMPLITUDES:
        eps = amplitude * np.sqrt(abs(past))
        guess = np.vstack([xs + eps * flip, xs - eps * flip])
        try:
            at = orbits.solve(guess, np.concatenate([ts, ts]), q)
        except GaitError:
            continue
        n = len(xs)
        if np.max(np.abs(at[0][:n] - at[0][n:])) > 1e3 * orbits.tolerance:   # not the period-N orbit again
            return slope, at
    raise GaitError("NO_FIXED_POINT", f"{orbits.name}: no period-{2 * len(xs)} orbit found past the doubling at "
                                      f"{orbits.slope} = {gamma!r}")


# ---- the bifurcation diagram and where walking ends ------------------------------------------------
# Each slope's walk starts at its period-one gait (the generated route's Newton, continued from
# the slope before) displaced by this much (max-norm) along its return map's dominant eigenvector:
# past the first doubling the gait is unstable along it and the walk leaves for the attractor.
NUDGE = 1e-6
# Slopes a task of a distributed diagram holds (rimless._tasks).
CHUNK_SLOPES = 256


class Bifurcation(NamedTuple):
    """A bifurcation diagram (`bifurcation`): per slope, the `kept` states just after heelstrike
    (slopes x keep x n_state, NaN after a fall), the `status` of the step that failed (0: none),
    the steps `completed` before it, and the `starts`."""

    slope_parameter: str
    slopes: np.ndarray
    kept: np.ndarray
    status: np.ndarray
    completed: np.ndarray
    starts: np.ndarray


def _gait_starts(walker: Any, p: np.ndarray, slopes: np.ndarray, index: int,
                 guess: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The period-one gait at each slope (in the given order, each Newton from the last found),
    and its return map's dominant eigenvector (max-norm 1); NaN where Newton fails."""
    n = guess.size
    states, vectors = np.full((len(slopes), n), np.nan), np.full((len(slopes), n), np.nan)
    last = guess
    for i, slope in enumerate(slopes):
        q = p.copy()
        q[index] = slope
        try:
            state, _, jacobian = _two_legged_route.fixed_point(walker.name, last.tolist(), q.tolist())
        except GaitError:
            continue
        values, vecs = np.linalg.eig(jacobian)
        v = np.real(vecs[:, int(np.argmax(np.abs(values)))])
        states[i], vectors[i], last = state, v / np.max(np.abs(v)), np.asarray(state)
    return states, vectors


def _walk_chunk(name: str, starts: np.ndarray, ps: np.ndarray, transient: int,
                keep: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`transient` steps from each start (its own parameter row), then `keep` steps kept."""
    n_state = starts.shape[1]
    kept = np.full((len(starts), keep, n_state), np.nan)
    out = _batch.run(name, np.ascontiguousarray(starts), ps, transient) if transient else \
        _batch.Batch(starts.copy(), np.zeros(len(starts)), np.zeros(len(starts), np.intc), np.zeros(len(starts), np.intc))
    status, completed = out.status.copy(), out.completed.copy()
    x = out.states
    for k in range(keep):
        alive = status == 0
        if not alive.any():
            break
        step = _batch.run(name, np.ascontiguousarray(x[alive]), ps[alive], 1)
        idx = np.flatnonzero(alive)
        ok = step.status == 0
        kept[idx[ok], k] = step.states[ok]
        status[idx[~ok]] = step.status[~ok]
        completed[idx[ok]] += 1
        x = x.copy()
        x[idx[ok]] = step.states[ok]
    return kept, status, completed


def _slope_rows(walker: Any, params: Any, slopes: Any) -> tuple[_Orbits, np.ndarray, np.ndarray, np.ndarray]:
    orbits = _Orbits(walker)
    p = _batch.param_vector(walker, params)
    values = np.asarray(slopes, dtype=float)
    if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
        raise ValueError(f"slopes must be a non-empty 1-D array of finite slopes, got shape {values.shape}")
    ps = np.repeat(p[None, :], values.size, axis=0)
    ps[:, orbits.slope_index] = values
    return orbits, p, values, ps


def _starts(walker: Any, params: Any, orbits: _Orbits, p: np.ndarray, values: np.ndarray,
            gait: str | None) -> np.ndarray:
    """Each slope's start: its period-one gait nudged (NUDGE) along the dominant eigenvector. The
    gait at the lowest slope (and at the highest below params' slope) is the walker's own (its
    continuation from the gait's seed), the others continued from it over the sorted slopes."""
    order = np.argsort(values)
    origin = float(p[orbits.slope_index])
    n = orbits.n
    states, vectors = np.full((values.size, n), np.nan), np.full((values.size, n), np.nan)
    for part in (order[values[order] >= origin], order[values[order] < origin][::-1]):
        if not part.size:
            continue
        first = dataclasses.replace(walker.Params() if params is None else params,
                                    **{orbits.slope: float(values[part[0]])})
        g = walker.gait(first, name=gait)
        s, v = _gait_starts(walker, p, values[part], orbits.slope_index, np.asarray(g.state, dtype=float))
        states[part], vectors[part] = s, v
    # Where Newton lost the gait, the nearest slope's start.
    have = np.flatnonzero(np.isfinite(states[:, 0]))
    if have.size == 0:
        raise GaitError("NO_FIXED_POINT", f"{walker.name}: no period-one gait at any of the slopes")
    for i in np.flatnonzero(~np.isfinite(states[:, 0])):
        j = have[np.argmin(np.abs(values[have] - values[i]))]
        states[i], vectors[i] = states[j], vectors[j]
    return states + NUDGE * vectors


def bifurcation(walker: Any, params: Any, slopes: Any, *, transient: int = 1000, keep: int = 200,
                gait: str | None = None, starts: Any = None, executor: Any = None) -> Bifurcation:
    """The bifurcation diagram over the slope: at each slope, `transient` steps from its start,
    then the next `keep` states just after heelstrike, all slopes in threaded C batches (one
    parameter row per slope).

    Parameters
    ----------
    walker : rimless walker
        A two-legged walker with a generated step map and a slope parameter.
    params : walker.Params or None
        The walker's other parameters, and the slope its named gait is continued from.
    slopes : array_like, 1-D
        The slopes.
    transient, keep : int
        Steps dropped, then steps kept (0 to rimless._batch.MAX_STEPS; keep at least 1).
    gait : str or None
        The gait the starts are continued from (None: the main one).
    starts : array_like (len(slopes), n_state), or None
        Each slope's start; None: its period-one gait nudged along its dominant eigenvector (NUDGE).
    executor : None, or an executor with submit
        None: here; else chunks of CHUNK_SLOPES slopes there, the same bits.

    Returns
    -------
    Bifurcation
    """
    transient = count("transient", transient, 0, _batch.MAX_STEPS)
    keep = count("keep", keep, 1, _batch.MAX_STEPS)
    executor = _tasks.executor_of(executor)
    orbits, p, values, ps = _slope_rows(walker, params, slopes)
    if starts is None:
        x0 = _starts(walker, params, orbits, p, values, gait)
    else:
        x0 = np.asarray(starts, dtype=float)
        if x0.shape != (values.size, orbits.n):
            raise ValueError(f"starts must have shape ({values.size}, {orbits.n}), got {x0.shape}")
    tasks = [(walker.name, x0[i:i + CHUNK_SLOPES], ps[i:i + CHUNK_SLOPES], transient, keep)
             for i in range(0, values.size, CHUNK_SLOPES)]
    parts = _tasks.run(executor, _walk_chunk, tasks, "bifurcation", False)
    return Bifurcation(orbits.slope, values, np.concatenate([k for k, _, _ in parts]),
                       np.concatenate([s for _, s, _ in parts]), np.concatenate([c for _, _, c in parts]), x0)


class WalkingLimit(NamedTuple):
    """Where walking ends (`walking_limit`): for each horizon, the largest slope of the grid at which
    some start walks that many steps (`limits`, NaN where none does), and per slope and start the
    steps walked (`walked`, capped at the largest horizon)."""

    slope_parameter: str
    horizons: tuple[int, ...]
    limits: tuple[float, ...]
    slopes: np.ndarray
    walked: np.ndarray


def walking_limit(walker: Any, params: Any, slopes: Any, *, horizons: tuple[int, ...] = (1000, 5000),
                  starts: int = 4, spread: float = 1e-4, seed: int = 0, gait: str | None = None) -> WalkingLimit:
    """The slope above which no walk survives a horizon (a crisis: the estimate grows with the
    horizon's shortness), from `starts` starts a slope: its period-one gait nudged (NUDGE) and
    displaced at random by `spread` (max-norm, numpy's default_rng(seed)) for the others."""
    if isinstance(horizons, (int, np.integer)) or not horizons:
        raise TypeError(f"horizons must be a non-empty sequence of step counts, got {horizons!r}")
    hs = tuple(sorted(count("horizon", h, 1, _batch.MAX_STEPS) for h in horizons))
    k = count("starts", starts, 1, 1000)
    spread = tolerance("spread", spread)
    orbits, p, values, ps = _slope_rows(walker, params, slopes)
    base = _starts(walker, params, orbits, p, values, gait)
    rng = np.random.default_rng(seed)
    offsets = np.vstack([np.zeros((1, orbits.n)), rng.uniform(-spread, spread, (k - 1, orbits.n))])
    x0 = (base[:, None, :] + offsets[None, :, :]).reshape(-1, orbits.n)
    out = _batch.run(walker.name, np.ascontiguousarray(x0), np.repeat(ps, k, axis=0), hs[-1])
    walked = out.completed.reshape(values.size, k)
    best = walked.max(axis=1)
    limits = tuple(float(values[best >= h].max()) if np.any(best >= h) else math.nan for h in hs)
    return WalkingLimit(orbits.slope, hs, limits, values, walked)
